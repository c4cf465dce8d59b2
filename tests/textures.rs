//! A textured receiver in every estimator. The caustic of a glass slab
//! (chain TT) lands on a checkerboard floor: the splat, whose beams carry
//! the texture's mean and whose pixels take the texture's ratio to it,
//! against the light tracer of the same chain, which reads the texture at
//! each photon's landing. Per colour of the checkerboard (pixels whose
//! centre sees one colour) the two agree to the light tracer's noise, and
//! the checkerboard's image is the white floor's times each colour.

mod common;

use pathcuts::math::{Float, Ray, Rgb};
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, Film, RenderOptions, World};
use pathcuts::scene::texture::{Texture, UvMap};
use pathcuts::scene::{Material, Scene};

const C0: Rgb = Rgb::new(0.9, 0.8, 0.7);
const C1: Rgb = Rgb::new(0.1, 0.3, 0.2);

/// The slab's scene with its floor's albedo `albedo` and planar UVs
/// `(x, z)` on every triangle.
fn with_floor(scene: &Scene, albedo: Texture) -> Scene {
    let mut s = scene.clone();
    for m in &mut s.materials {
        if let Material::Diffuse { albedo: a, .. } = m {
            *a = albedo.clone();
        }
    }
    s.texcoords = s
        .triangles
        .iter()
        .map(|t| t.p.map(|p| [p.x, p.z]))
        .collect();
    s
}

fn splat(scene: &Scene) -> Film {
    let world = World::new(scene);
    let photons = pathcuts::tuples::PhotonOptions::default().photons;
    let options = RenderOptions {
        splat: Some(SplatOptions::default()),
        ..common::caustics_only(scene, photons)
    };
    render::render(&world, &options, &|_| {}).0
}

/// Per pixel, the checkerboard's colour index (0, 1) seen at its centre
/// and at its four corners alike, or `None` (an edge, or no floor).
fn colour_of(scene: &Scene, board: &Texture) -> Vec<Option<usize>> {
    let world = World::new(scene);
    let cam = &scene.camera;
    let at = |x: Float, y: Float| -> Option<usize> {
        let ray: Ray = cam.ray(x, y);
        let hit = world.intersect(&ray)?;
        if !world.material(&hit).is_textured() {
            return None;
        }
        let c = board.eval(scene.uv(hit.tri, hit.u, hit.v));
        Some(usize::from(c != C0))
    };
    (0..cam.height)
        .flat_map(|j| (0..cam.width).map(move |i| (i, j)))
        .map(|(i, j)| {
            let (x, y) = (i as Float, j as Float);
            let c = at(x + 0.5, y + 0.5)?;
            let corners = [(0.02, 0.02), (0.98, 0.02), (0.02, 0.98), (0.98, 0.98)];
            corners
                .iter()
                .all(|&(a, b)| at(x + a, y + b) == Some(c))
                .then_some(c)
        })
        .collect()
}

#[test]
fn a_checkerboard_floor_shades_the_splat_and_the_light_tracer_alike() {
    let (scene, _d) = common::coarse("slab", 4, 32);
    let board = Texture::Checkerboard {
        color0: C0,
        color1: C1,
        to_uv: UvMap([[1.5, 0.0, 0.0], [0.0, 1.5, 0.0]]),
    };
    let white = with_floor(&scene, Texture::Constant(Rgb::ONE));
    let checked = with_floor(&scene, board.clone());
    let classes = colour_of(&checked, &board);
    let n = [0, 1].map(|c| classes.iter().filter(|&&k| k == Some(c)).count());
    assert!(n[0] > 50 && n[1] > 50, "pixels per colour: {n:?}");

    // The splat: inside one check the image is the white floor's times
    // that check's colour (the beams' corners may lie checks apart).
    let (w, c) = (splat(&white), splat(&checked));
    let (mut lit, mut worst, mut mean) = (0, 0.0 as Float, 0.0 as Float);
    for (k, class) in classes.iter().enumerate() {
        let Some(class) = class else { continue };
        let want = w.pixels[k] * [C0, C1][*class];
        if want.max_channel() <= 1e-9 {
            continue;
        }
        lit += 1;
        for ch in 0..3 {
            let d = (c.pixels[k].0[ch] - want.0[ch]).abs() / want.0[ch];
            worst = worst.max(d);
            mean += d / 3.0;
        }
    }
    mean /= lit.max(1) as Float;
    eprintln!(
        "{lit} lit pixels inside checks: relative difference mean {mean:.2e}, worst {worst:.2e}"
    );
    assert!(lit > 50, "{lit} lit pixels inside checks");
    // (The beams' refinement reads their weights, the mean against the
    // white floor's one: the two splats differ to its tolerance.)
    assert!(
        mean < 2e-3 && worst < 2e-2,
        "relative difference mean {mean}, worst {worst}"
    );

    // The light tracer reads the texture per photon: per colour, the
    // splat's total of each channel is the light tracer's to its noise.
    let world = World::new(&checked);
    let ro = ReferenceOptions {
        photons: 1 << 21,
        seed: 5,
        chains: Some(checked.render.chains.clone()),
        ..ReferenceOptions::default()
    };
    let (r, _) = light_trace_halves(&world, &ro, &|_| {});
    for class in 0..2 {
        let sum = |f: &Film, ch: usize| -> Float {
            classes
                .iter()
                .zip(&f.pixels)
                .filter(|(k, _)| **k == Some(class))
                .map(|(_, p)| p.0[ch])
                .sum()
        };
        for ch in 0..3 {
            let (a, b) = (sum(&c, ch), sum(&r, ch));
            eprintln!("colour {class} channel {ch}: splat {a:.5e}, light tracer {b:.5e}");
            assert!(b > 0.0);
            assert!(
                (a / b - 1.0).abs() < 0.015,
                "colour {class} channel {ch}: {a} vs {b}"
            );
        }
    }
}
