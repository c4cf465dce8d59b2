//! Numerical hygiene: random perturbations of the shipped scenes (moved
//! lights, scaled meshes, grazing cameras, lights inside glass, lights and
//! shading points exactly on triangle edges and vertices) render at tiny
//! resolutions with every pixel finite and non-negative, with each tuple
//! finder.

mod common;

use pathcuts::math::{Float, Pcg32, Vec3};
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::{Camera, Scene};
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;
use rayon::prelude::*;

/// A shipped scene at a coarse tessellation, 12x12 pixels (its files are
/// loaded, so their directory may go).
fn coarse(name: &str, res: u32) -> Scene {
    common::coarse(name, res, 12).0
}

fn specular_vertices(s: &Scene) -> Vec<Vec3> {
    s.triangles
        .iter()
        .filter(|t| s.materials[t.material as usize].is_specular())
        .flat_map(|t| [t.p[0], 0.5 * (t.p[0] + t.p[1]), t.p[2]])
        .collect()
}

/// One random perturbation of `s`; returns what it did.
fn perturb(s: &mut Scene, rng: &mut Pcg32) -> String {
    let b = s.bounds();
    let (c, d) = (b.center(), b.diagonal());
    let u = |rng: &mut Pcg32| Vec3::new(rng.uniform(), rng.uniform(), rng.uniform());
    let kind = (rng.uniform() * 6.0) as u32;
    match kind {
        0 => {
            let p = c + (u(rng) - Vec3::repeat(0.5)) * 2.0 * d;
            s.lights[0].as_point_mut().unwrap().position = p;
            format!("light moved to {p:?}")
        }
        1 => {
            let k = 0.25 + 3.0 * rng.uniform();
            for t in &mut s.triangles {
                for p in &mut t.p {
                    *p = c + (*p - c) * k;
                }
            }
            format!("meshes scaled by {k}")
        }
        2 => {
            // Grazing: the camera just above the lowest point, looking
            // along the floor.
            let eye = Vec3::new(b.min.x - 0.3 * d, b.min.y + 1e-3 * d, c.z);
            let target = Vec3::new(b.max.x, b.min.y, c.z + 0.1 * d * (rng.uniform() - 0.5));
            s.camera =
                Camera::look_at(eye, target, Vec3::y(), 60.0, s.camera.fov_axis, 12, 12).unwrap();
            "grazing camera".into()
        }
        3 => {
            // Inside the specular objects' box (inside the glass for the
            // slab, sphere and plates).
            let sb = s
                .triangles
                .iter()
                .filter(|t| s.materials[t.material as usize].is_specular())
                .fold(pathcuts::math::Aabb::EMPTY, |a, t| a.union(&t.bounds()));
            let p = sb.min
                + (sb.max - sb.min).component_mul(&(0.25 * Vec3::repeat(1.0) + 0.5 * u(rng)));
            s.lights[0].as_point_mut().unwrap().position = p;
            format!("light inside the specular box at {p:?}")
        }
        4 => {
            let vs = specular_vertices(s);
            let p = vs[(rng.uniform() * vs.len() as Float) as usize % vs.len()];
            s.lights[0].as_point_mut().unwrap().position = p;
            format!("light exactly on a specular vertex or edge {p:?}")
        }
        _ => {
            // The camera looks straight at a specular vertex, so that camera
            // rays (and shading points behind) meet edges exactly.
            let vs = specular_vertices(s);
            let p = vs[(rng.uniform() * vs.len() as Float) as usize % vs.len()];
            let eye = p + Vec3::new(0.3, 1.0, 0.2) * d;
            s.camera = Camera::look_at(eye, p, Vec3::y(), 30.0, s.camera.fov_axis, 12, 12).unwrap();
            format!("camera centred on vertex {p:?}")
        }
    }
}

fn render_with(s: &Scene, tuples: TupleFinder) -> render::Film {
    let world = World::new(s);
    let options = RenderOptions {
        spp: 2,
        caustics: Some(CausticSettings {
            chains: s.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples,
        }),
        ..RenderOptions::default()
    };
    render::render(&world, &options, &|_| {}).0
}

#[test]
fn perturbed_scenes_render_finite_non_negative_pixels() {
    let mut rng = Pcg32::new(2026, 12);
    let bases: Vec<(&str, Scene)> = vec![
        ("slab", coarse("slab", 4)),
        ("pool", coarse("pool", 4)),
        ("ring", coarse("ring", 16)),
        ("sphere", coarse("sphere", 8)),
        ("plates", coarse("plates", 1)),
    ];
    // The perturbations drawn in a fixed order, the renders on every core.
    let mut cases = Vec::new();
    for round in 0..6 {
        for (name, base) in &bases {
            let mut s = base.clone();
            let what = perturb(&mut s, &mut rng);
            cases.push((round, *name, what, s));
        }
    }
    assert_eq!(cases.len(), 30);
    cases.par_iter().for_each(|(round, name, what, s)| {
        let photons = TupleFinder::Photons(PhotonOptions {
            photons: 1 << 13,
            ..Default::default()
        });
        let film = render_with(s, photons);
        if let Some((i, p)) = film
            .pixels
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.is_finite() && p.0.iter().all(|&c| c >= 0.0)))
        {
            panic!("{name}, round {round}, {what}: pixel {i} is {p:?}");
        }
        // Brute force on the one-vertex and two-vertex chains of the
        // small scenes: every tuple, so every degenerate one too.
        if s.render.chains.iter().all(|c| c.len() <= 2) && s.triangles.len() < 400 {
            let film = render_with(s, TupleFinder::Brute);
            assert!(
                film.is_valid(),
                "{name}, round {round}, {what}: brute force"
            );
        }
    });
}

/// A non-finite value is caught where it arises and named: a NaN light
/// intensity reaches the caustic contribution (stage, tuple) and the pixel.
#[test]
fn the_first_non_finite_value_is_reported() {
    let mut s = coarse("ring", 16);
    s.lights[0].as_point_mut().unwrap().intensity = pathcuts::math::Rgb([Float::NAN, 1.0, 1.0]);
    let world = World::new(&s);
    let mut options = RenderOptions {
        caustics: Some(CausticSettings {
            chains: s.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples: TupleFinder::Photons(PhotonOptions {
                photons: 1 << 14,
                ..Default::default()
            }),
        }),
        ..RenderOptions::default()
    };
    let (_, stats) = render::render(&world, &options, &|_| {});
    let what = stats.first_invalid.expect("the NaN went unnoticed");
    assert!(what.contains("stage contribution"), "{what}");
    assert!(what.contains("tuple"), "{what}");
    options.caustics = None;
    let (_, stats) = render::render(&world, &options, &|_| {});
    let what = stats.first_invalid.expect("the NaN pixel went unnoticed");
    assert!(what.starts_with("pixel ("), "{what}");
    // A clean scene reports nothing.
    let clean = coarse("ring", 16);
    let (_, stats) = render::render(&World::new(&clean), &options, &|_| {});
    assert_eq!(stats.first_invalid, None);
}
