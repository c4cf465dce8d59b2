//! Direct light integrated over the pixels where it has an edge: shadow
//! boundaries, object silhouettes, the rims of what the camera sees through
//! its own specular bounces.
//!
//! A point light's direct light is smooth inside a surface and jumps at its
//! edges, so one sample per pixel is exact up to second order except where
//! an edge crosses the pixel; there it aliases (the error floor of a
//! one-pass render against a pixel-integrated reference). A pixel is on an
//! edge when its direct light at the centre differs from a 4-neighbour's by
//! more than `threshold` of the larger. There the pixel's direct light is
//! the mean of a `per_side x per_side` stratified grid of camera rays, the
//! box-filtered pixel integral of `L_direct` (radiance units), instead of
//! the mean of its samples:
//!
//! `L_pixel = mean_samples(L) - mean_samples(L_direct) + mean_grid(L_direct)`,
//!
//! so the caustics the samples gathered stay as they were. Under a budget,
//! the grid's rays share an area light's samples at the diffuse points
//! behind the camera's own bounces ([`super::emitters::Share`]: together
//! they take the light's set once, not once each), where a grid ray's tree
//! of Fresnel branches would otherwise cost `M` shadow rays at each of its
//! points; and each grid ray follows its specular tree by Russian roulette
//! ([`camera_paths::radiance_rouletted`]: about one path, not the tree's
//! every faint reflection; unbiased, its noise averaged by the passes). The
//! centres are
//! traced for every pixel of a tile and its one-pixel border, so the test
//! reads no other tile's result: a part renders the same pixels as the
//! whole.

use crate::math::{Float, Pcg32, Rgb};

use super::camera_paths::DiffusePoint;
use super::emitters::Share;
use super::{RenderOptions, World, camera_paths};

/// Settings of the edge integration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectEdges {
    /// Rays per pixel side on an edge (`per_side^2` rays).
    pub per_side: u32,
    /// Relative difference of the centres' direct light (luminance) that
    /// makes an edge.
    pub threshold: Float,
}

impl Default for DirectEdges {
    /// 8 x 8 rays on an edge: a straight edge's coverage then errs by at
    /// most about 1/8 of the pixel's jump. 16 x 16 took the shipped slab's
    /// one-pass 256x256 render from 3.7 to 12.9 s, 8 x 8 to 5.4 s. Edges
    /// are at a 5% step, the adaptive refinement's threshold. Chosen for
    /// cost, not tuned for error on any scene.
    fn default() -> Self {
        DirectEdges {
            per_side: 8,
            threshold: 0.05,
        }
    }
}

/// The direct light (alone) of the camera ray through film position
/// `(x, y)` (pixel units), after the camera's own specular bounces.
/// With `share`, an area light's samples at the diffuse points behind the
/// camera's own bounces are those of one of the rays that integrate the
/// pixel together ([`super::emitters::Share`]).
/// With `rng`, the camera's specular tree is played by Russian roulette
/// ([`camera_paths::radiance_rouletted`]).
fn direct_at(
    world: &World,
    options: &RenderOptions,
    (x, y): (Float, Float),
    share: Option<Share>,
    rng: Option<&mut Pcg32>,
) -> Rgb {
    if !options.direct_light {
        return Rgb::ZERO;
    }
    let ray = world.scene.camera.ray(x, y);
    let shade = &mut |dp: &DiffusePoint| {
        camera_paths::direct_light_shared(world, dp, share.filter(|_| dp.depth > 0))
    };
    match rng {
        Some(rng) => {
            camera_paths::radiance_rouletted(world, &ray, &options.seen_path(), rng, shade)
        }
        None => camera_paths::radiance(world, &ray, &options.seen_path(), shade),
    }
}

/// The stream of pixel `(x, y)`'s rotation of the area lights' sets under
/// the pass's `offset` ([`Share`]): a hash of the three and the seed.
fn pixel_stream(world: &World, (x, y): (u32, u32), offset: (Float, Float)) -> (u64, u64) {
    let mix = crate::render::sampling::mix64;
    let h = [
        u64::from(x),
        u64::from(y),
        offset.0.to_bits(),
        offset.1.to_bits(),
    ]
    .into_iter()
    .fold(mix(world.seed ^ 0x6564_6765), |h, v| mix(h ^ v));
    (h, mix(h ^ 0x2545_f491_4f6c_dd1d))
}

/// With [`RenderOptions::direct_edges`], replaces, in `out` (the tile
/// `[x0, x1) x [y0, y1)`, row by row, each pixel the mean of its samples in
/// `positions`, `per_pixel` of them), the direct light of the pixels on an
/// edge by its pixel integral (the grid's strata shifted by the pass's
/// `offset`, a fraction of a stratum); returns the
/// pixels integrated and the rays traced, or `None` once `stop` says so
/// (checked between pixels).
#[allow(clippy::too_many_arguments)]
pub(crate) fn integrate(
    world: &World,
    options: &RenderOptions,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    positions: &[(Float, Float)],
    per_pixel: usize,
    offset: (Float, Float),
    out: &mut [Rgb],
    stop: &dyn Fn() -> bool,
) -> Option<(u64, u64)> {
    let Some(edges) = options.direct_edges.filter(|_| options.direct_light) else {
        return Some((0, 0));
    };
    let cam = &world.scene.camera;
    // The centres of the tile and of its border inside the image.
    let (bx0, by0) = (x0.saturating_sub(1), y0.saturating_sub(1));
    let (bx1, by1) = ((x1 + 1).min(cam.width), (y1 + 1).min(cam.height));
    let bw = (bx1 - bx0) as usize;
    let mut centre = Vec::with_capacity(bw * (by1 - by0) as usize);
    for y in by0..by1 {
        for x in bx0..bx1 {
            let l = direct_at(
                world,
                options,
                (x as Float + 0.5, y as Float + 0.5),
                None,
                None,
            );
            centre.push(l.luminance());
        }
    }
    let mut rays = centre.len() as u64;
    let at = |x: u32, y: u32| centre[(y - by0) as usize * bw + (x - bx0) as usize];
    let differs = |a: Float, b: Float| {
        let hi = a.max(b);
        hi > 0.0 && (a - b).abs() > edges.threshold * hi
    };
    let n = edges.per_side.max(1);
    let mut pixels = 0;
    let mut i = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            if stop() {
                return None;
            }
            let c = at(x, y);
            let mut neighbours = [
                (x.wrapping_sub(1), y),
                (x + 1, y),
                (x, y.wrapping_sub(1)),
                (x, y + 1),
            ]
            .into_iter()
            .filter(|&(nx, ny)| nx >= bx0 && nx < bx1 && ny >= by0 && ny < by1);
            if neighbours.any(|(nx, ny)| differs(c, at(nx, ny))) {
                let samples = &positions[i * per_pixel..(i + 1) * per_pixel];
                let mut base = Rgb::ZERO;
                for &p in samples {
                    base += direct_at(world, options, p, None, None);
                }
                let mut grid = Rgb::ZERO;
                // Under a budget the grid's rays share an area light's
                // samples behind the camera's bounces (the passes average
                // their noise); the points seen directly, and every point
                // without a budget, take them all.
                let stream = options.seconds.map(|_| pixel_stream(world, (x, y), offset));
                for j in 0..n {
                    for k in 0..n {
                        let share = stream.map(|stream| Share {
                            stream,
                            ray: j * n + k,
                            rays: n * n,
                        });
                        // Under a budget each grid ray follows its
                        // specular tree by roulette, from its own stream.
                        let mut rng = stream.map(|(a, b)| {
                            let ray = u64::from(j * n + k);
                            Pcg32::new(crate::render::sampling::mix64(a ^ ray), b)
                        });
                        // The grid's strata shifted by the pass's offset
                        // (cyclically): over passes the mean converges to
                        // the pixel integral; the first pass (no shift) is
                        // the centred grid.
                        let p = (
                            x as Float + ((k as Float + 0.5 + offset.0) / n as Float).fract(),
                            y as Float + ((j as Float + 0.5 + offset.1) / n as Float).fract(),
                        );
                        grid += direct_at(world, options, p, share, rng.as_mut());
                    }
                }
                // (Clamped: the samples' own direct light cancels to rounding.)
                let v = out[i] + grid / (n * n) as Float + base * (-1.0 / per_pixel as Float);
                out[i] = v.map(|c| c.max(0.0));
                pixels += 1;
                rays += (samples.len() + (n * n) as usize) as u64;
            }
            i += 1;
        }
    }
    Some((pixels, rays))
}
