//! Light with more than one diffuse vertex, each class counted once: the
//! camera-side path tracer against the light tracer restricted to the same
//! class, and the default render against the light tracer of every path,
//! on a coarse closed box (coloured walls, a glass and a gold ball, a
//! point light), where most of the light has two or more diffuse vertices.
//!
//! Each side's noise is estimated from two independent halves
//! (`relMSE(A, B) / 4` for their mean): two estimates of the same image
//! differ by relMSE about the sum of their noises, and a missing or
//! doubled class shows as a bias of several per cent.

mod common;

use pathcuts::math::Float;
use pathcuts::render::compare::compare;
use pathcuts::render::indirect::{self, Indirect};
use pathcuts::render::integrator::{self, PathSettings};
use pathcuts::render::reference::{LaterLandings, ReferenceOptions, light_trace_halves};
use pathcuts::render::{Film, World, sampling};
use pathcuts::scene::Scene;

/// The camera's path-traced indirect light at every diffuse point it sees
/// directly, `spp` stratified samples per pixel.
fn path_traced(scene: &Scene, settings: &Indirect, spp: u32) -> Film {
    let world = World::new(scene);
    let cam = &scene.camera;
    let mut film = Film::new(cam.width, cam.height);
    let path = PathSettings {
        max_depth: 0,
        ..Default::default()
    };
    for y in 0..cam.height {
        for x in 0..cam.width {
            let mut sum = pathcuts::math::Rgb::ZERO;
            for s in 0..spp {
                let (dx, dy) = sampling::pixel_sample(s, spp);
                let ray = cam.ray(x as Float + dx, y as Float + dy);
                sum += integrator::radiance(&world, &ray, &path, &mut |dp| {
                    indirect::path_traced(&world, dp, settings)
                });
            }
            *film.get_mut(x, y) = sum / spp as Float;
        }
    }
    film
}

/// The mean of two path-traced halves (seeds 1 and 2) and its noise.
fn path_traced_halves(scene: &Scene, paths: u32, spp: u32, max_vertices: u32) -> (Film, Float) {
    let half = |seed| {
        path_traced(
            scene,
            &Indirect {
                photons: 0,
                paths,
                max_vertices,
                seed,
            },
            spp,
        )
    };
    let (a, b) = (half(1), half(2));
    let noise = compare(&a, &b, 0.0).unwrap().relmse / 4.0;
    let mut mean = a;
    for (p, q) in mean.pixels.iter_mut().zip(&b.pixels) {
        *p = (*p + *q) * 0.5;
    }
    (mean, noise)
}

/// The path tracer renders exactly the light tracer's landings after a
/// diffuse vertex of photons whose first vertex is diffuse (the class of
/// paths whose vertex next to the light is diffuse): the images agree to
/// their noise, and in total to 1%.
#[test]
fn camera_paths_render_the_light_tracers_diffuse_class() {
    let (scene, _d) = common::coarse("box", 12, 24);
    // Mitsuba's max_depth 6: five scattering vertices.
    let max_vertices = 5;
    let (pt, pt_noise) = path_traced_halves(&scene, 16, 16, max_vertices);
    let world = World::new(&scene);
    let (lt, s) = light_trace_halves(
        &world,
        &ReferenceOptions {
            photons: 1 << 21,
            seed: 7,
            chains: Some(Vec::new()),
            later: LaterLandings::LightDiffuse,
            max_depth: max_vertices - 1,
            ..ReferenceOptions::default()
        },
        &|_| {},
    );
    let lt_noise = s.noise.unwrap();
    let m = compare(&pt, &lt, 0.0).unwrap();
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<Float>();
    let ratio = total(&pt) / total(&lt);
    eprintln!(
        "box 24x24: relMSE {:.3e}, noise {:.3e} + {:.3e}, totals' ratio {ratio:.4}",
        m.relmse, pt_noise, lt_noise
    );
    assert!(total(&lt) > 0.0);
    assert!(
        m.relmse < 1.5 * (pt_noise + lt_noise),
        "relMSE {} against noises {} + {}",
        m.relmse,
        pt_noise,
        lt_noise
    );
    assert!((ratio - 1.0).abs() < 0.01, "totals' ratio {ratio}");
}

/// The default `pathcuts render` (light-side splat, light-traced indirect
/// light, direct light) against `pathcuts reference` of every path, with
/// the camera's own bounces off (what a light tracer sees): every class of
/// path is there once, so the bias is within the noise (|bias| < 1%) and
/// the relMSE is the two images' noise.
#[test]
fn the_default_render_has_every_path_once() {
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::generate("box", Some(12)).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    let scene = dir.path().join("box.toml");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_pathcuts"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out
    };
    let path = |f: &str| dir.path().join(f).to_str().unwrap().to_string();
    let s = scene.to_str().unwrap();
    run(&[
        "render",
        s,
        "--size",
        "24x24",
        "--camera-specular-depth",
        "0",
        "--exr",
        &path("render.exr"),
    ]);
    let r = run(&[
        "reference",
        s,
        "--size",
        "24x24",
        "--photons",
        "4000000",
        "--halves",
        "--json",
        "--exr",
        &path("reference.exr"),
    ]);
    let stats: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let noise = stats["noise"].as_f64().unwrap();
    let load =
        |f: &str| pathcuts::render::output::read_exr(std::path::Path::new(&path(f))).unwrap();
    let (a, b) = (load("render.exr"), load("reference.exr"));
    let m = compare(&a, &b, 0.0).unwrap();
    eprintln!(
        "box 24x24: relMSE {:.3e} against reference noise {noise:.3e}, bias {:+.3}%",
        m.relmse,
        100.0 * m.bias
    );
    // The default's light trace has 4M photons, as many as the reference.
    assert!(m.relmse < 3.0 * noise, "relMSE {} noise {noise}", m.relmse);
    assert!(m.bias.abs() < 0.01, "bias {}", m.bias);
}
