//! Each pixel's textured reflectance, as a ratio to the texture's mean: a
//! texture seen directly, filtered over the pixel.
//!
//! A texture finer than a pixel's samples aliases: one camera sample per
//! pixel (the default) reads one texel of a tile's grout or of its face,
//! and the stratified pattern, the same in every pixel, does not average
//! that out. And a splat beam's corners may lie tiles apart, so their
//! albedos say nothing of the texture between them. So the reflectance at
//! a point the camera sees directly is the texture's mean times the pixel's
//! factor `r = (1/N) sum_k rho(uv_k) / mean(rho)` over the `N` of its
//! `SUB x SUB` camera probes that see a textured diffuse surface directly
//! (`World::seen_albedo`; the beams carry the mean and their pixels take
//! `r`). The pixel's value `mean(rho E) / pi` becomes `mean(rho) mean(E) /
//! pi` (Mitsuba's image, the pixel's mean of `rho E / pi`, where the light
//! `E` is constant over the pixel): off by the covariance of `rho` and `E`
//! within one pixel where a shadow's or a caustic's edge crosses a
//! texture's edge in the same pixel. Points reached behind the camera's
//! bounces, and every light-traced photon, read the texture at the point.
//! A scene without textures builds nothing.

use rayon::prelude::*;

use crate::math::{Float, Rgb};

use super::world::World;

/// Probes per side of a pixel.
const SUB: u32 = 4;

/// The ratio `rho(uv) / mean(rho)` per pixel, row by row; `None` when no
/// material of the scene is textured.
pub(crate) fn ratios(world: &World) -> Option<Vec<Rgb>> {
    let scene = world.scene;
    if !scene.materials.iter().any(|m| m.is_textured()) {
        return None;
    }
    let cam = &scene.camera;
    let (w, h) = (cam.width, cam.height);
    let s = 1.0 / SUB as Float;
    let pixel = |i: u32, j: u32| {
        let (mut sum, mut n) = (Rgb::ZERO, 0u32);
        for b in 0..SUB {
            for a in 0..SUB {
                let ray = cam.ray(
                    i as Float + (a as Float + 0.5) * s,
                    j as Float + (b as Float + 0.5) * s,
                );
                let Some(hit) = world.intersect(&ray) else {
                    continue;
                };
                let material = world.material(&hit);
                if !material.is_textured() {
                    continue;
                }
                let front = hit.facing(ray.dir).front;
                let (Some(rho), Some(mean)) =
                    (world.albedo(&hit, front), material.mean_albedo(front))
                else {
                    continue;
                };
                sum += Rgb::new(
                    ratio(rho.0[0], mean.0[0]),
                    ratio(rho.0[1], mean.0[1]),
                    ratio(rho.0[2], mean.0[2]),
                );
                n += 1;
            }
        }
        if n == 0 { Rgb::ONE } else { sum / n as Float }
    };
    Some(
        (0..h)
            .into_par_iter()
            .flat_map_iter(|j| (0..w).map(move |i| (i, j)))
            .map(|(i, j)| pixel(i, j))
            .collect(),
    )
}

/// `a / b`, or 1 where the mean is zero (the weight it scales is zero).
fn ratio(a: Float, b: Float) -> Float {
    if b > 0.0 { a / b } else { 1.0 }
}
