//! The default render against Mitsuba 3's own images of the same scene
//! files: `tests/mitsuba_refs/NAME/` holds a scene as `pathcuts export
//! --mitsuba` wrote it (64x64, `ptracer`, `max_depth` 8) and Mitsuba's
//! image of it, the mean of two independent halves with its noise
//! (`reference.json`), made by `bench/mitsuba/references.sh`. pathcuts
//! reads the XML as a user's scene and renders it by default, with the
//! camera's own bounces off (what `ptracer` renders), so a change of
//! convention (depth, Fresnel, the adjoint, a missing class of paths,
//! the importer's reading of a plugin) fails here.
//!
//! The tolerance is derived: the two images differ by relMSE about the sum
//! of their noises, Mitsuba's from its halves and pathcuts' from two
//! renders with independent seeds of their indirect light (the rest of the
//! default, beams and shadow rays, has no noise of its own to speak of):
//! `relMSE(A, B) / 2` for either.

mod common;

use std::path::{Path, PathBuf};

use common::pathcuts_ok as run;

use pathcuts::render::compare::compare;
use pathcuts::render::output::read_exr;

/// The scene `name` rendered with `args` (the default's flags that keep it
/// to what Mitsuba's integrator renders, or to a test's time) against its
/// reference; returns the default's own noise.
fn check_with(name: &str, args: &[&str]) -> f64 {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/mitsuba_refs")
        .join(name);
    let scene = dir.join("scene.xml");
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("reference.json")).unwrap())
            .unwrap();
    let mitsuba_noise = record["noise"].as_f64().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let at = |f: &str| -> PathBuf { tmp.path().join(f) };
    let s = scene.to_str().unwrap();
    let render = |seed: &str, out: &str| {
        let out = at(out);
        let mut all = vec![
            "render",
            s,
            "--indirect-seed",
            seed,
            "--exr",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        run(&all);
        read_exr(&out).unwrap()
    };
    let (a, b) = (render("1", "a.exr"), render("2", "b.exr"));
    let own_noise = compare(&a, &b, 0.0).unwrap().relmse / 2.0;
    let reference = read_exr(&dir.join("reference.exr")).unwrap();
    let m = compare(&a, &reference, 0.0).unwrap();
    eprintln!(
        "{name}: default relMSE {:.3e} bias {:+.3}%; noise: Mitsuba {mitsuba_noise:.3e}, default {own_noise:.3e}",
        m.relmse,
        100.0 * m.bias,
    );
    let bound = 2.0 * (mitsuba_noise + own_noise);
    assert!(m.relmse < bound, "{name}: relMSE {} > {bound}", m.relmse);
    assert!(m.bias.abs() < 0.01, "{name}: bias {}", m.bias);
    own_noise
}

/// [`check_with`] the camera's own bounces off, what `ptracer` renders.
fn check(name: &str) -> f64 {
    check_with(name, &["--camera-specular-depth", "0"])
}

/// The box is a closed room: the light tracer takes its diffuse
/// interreflection, with as many photons as its pilot predicts for a relMSE
/// of `Indirect::NOISE` (1e-3; at most 1,024 per pixel). With the default
/// 64 photons per pixel its noise was 1.4e-2.
#[test]
fn closed_box_renders_as_mitsuba_renders_it() {
    let noise = check("box");
    let target = pathcuts::render::indirect::Indirect::NOISE;
    assert!(noise < 1.5 * target, "own noise {noise}");
}

#[test]
fn glass_slab_over_a_floor_renders_as_mitsuba_renders_it() {
    check("slab");
}

/// A floor and a box under a rotated, scaled latitude-longitude map with a
/// sun (Mitsuba's `path`, made by `bench/mitsuba/environment.py`): the
/// envmap's coordinates, where its texels sit (texel centres a half texel
/// off in both axes gave a bias of -1.7%), its rotation and scale.
#[test]
fn an_environment_map_lights_as_in_mitsuba() {
    check("env");
}

/// The pool seen from above under a sphere light (Mitsuba's `path`): the
/// floor is seen only through the water, so nearly all of its light is
/// caustics gathered behind the camera's bounce and, a third of the image,
/// caustics that land and reflect on before they leave through the water
/// (the caustic photon map; without it the bias was -35%); the sphere is
/// seen in the water. The caustics see the sphere as 16 points, and the
/// gather traces 2^18 photon tuples per point instead of 2^21, for time
/// (the same image here; the default's 64 points in BENCHMARKS.md).
#[test]
fn a_pool_seen_from_above_under_a_sphere_light_renders_as_in_mitsuba() {
    check_with(
        "pool",
        &["--area-light-points", "16", "--photons", "262144"],
    );
}

/// Rough materials (Mitsuba's `path`, made by `bench/mitsuba/rough.py`): a
/// rough plastic floor (GGX), cubes of rough gold (GGX), rough glass
/// (Beckmann), smooth plastic and anisotropic rough aluminium under a
/// small area light: the microfacet lobes, the plastics' coating tables,
/// the shading frame of an anisotropic roughness and the paths through
/// them. The light stands as 16 points for the caustics and the paths
/// are 16 per pixel, for time (the bound is derived from the noise, so it
/// holds for any count; the default's 64 in BENCHMARKS.md).
#[test]
fn rough_materials_render_as_in_mitsuba() {
    check_with(
        "rough",
        &[
            "--area-light-points",
            "16",
            "--photons",
            "262144",
            "--indirect-paths",
            "16",
        ],
    );
}
