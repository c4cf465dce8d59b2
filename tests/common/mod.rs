//! Helpers shared by the integration tests (each test file that uses them
//! declares `mod common;`).

#![allow(dead_code)]

pub mod cli;
pub mod mitsuba;

use pathcuts::scene::{self, Scene};

/// The shipped scene `name` generated at tessellation `res`, at `size`^2
/// pixels; the directory holding its files lives as long as the scene is
/// used.
pub fn coarse(name: &str, res: u32, size: u32) -> (Scene, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let g = scene::generate::generate(name, Some(res)).unwrap();
    scene::generate::write(&g, dir.path()).unwrap();
    let mut s = scene::load(&dir.path().join(format!("{name}.toml")))
        .unwrap()
        .scene;
    s.camera.set_resolution(size, size).unwrap();
    (s, dir)
}

/// The shipped `ring` scene generated at tessellation 32, at `size`^2 pixels.
pub fn ring(size: u32) -> (Scene, tempfile::TempDir) {
    coarse("ring", 32, size)
}

/// The caustics of `scene`'s chains alone, gathered at the camera's
/// samples with `photons` photon tuples per light, without direct light
/// and with the camera's own bounces off (what a light tracer restricted
/// to the chains renders).
pub fn caustics_only(scene: &Scene, photons: u64) -> pathcuts::render::RenderOptions {
    use pathcuts::render::{self, caustics};
    render::RenderOptions {
        caustics: Some(caustics::CausticSettings {
            chains: scene.render.chains.clone(),
            solve: pathcuts::solve::SolveOptions::default(),
            tuples: caustics::TupleFinder::Photons(pathcuts::tuples::PhotonOptions {
                photons,
                ..Default::default()
            }),
        }),
        direct_light: false,
        path: render::camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        },
        ..render::RenderOptions::default()
    }
}

/// Runs `f` on a rayon pool of `threads` threads.
pub fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// Runs the `pathcuts` binary with `args` and returns its output, failing
/// the test (with its stderr) unless it succeeds.
pub fn pathcuts_ok(args: &[&str]) -> std::process::Output {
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
}

/// The diffuse point (albedo 1) at `x` as a camera path reaches it along
/// a ray from `from` (which must hit it there) after `depth` specular
/// bounces.
pub fn diffuse_point(
    world: &pathcuts::render::World,
    from: pathcuts::math::Vec3,
    x: pathcuts::math::Vec3,
    depth: u32,
) -> pathcuts::render::camera_paths::DiffusePoint {
    let ray = pathcuts::math::Ray::new(from, (x - from).normalize());
    let hit = world.intersect(&ray).unwrap();
    assert!((hit.p - x).norm() < 1e-9, "{:?} vs {x:?}", hit.p);
    let fc = hit.facing(ray.dir);
    pathcuts::render::camera_paths::DiffusePoint {
        hit,
        wo: -fc.d,
        ng: fc.ng,
        ns: fc.ns,
        albedo: pathcuts::math::Rgb::ONE,
        depth,
        glossy: false,
    }
}

/// The irradiance the renderer's direct light gives (albedo 1: `E = pi
/// L_o`) at the point `x` seen by a ray from `from` (which must hit it).
pub fn direct_irradiance(
    world: &pathcuts::render::World,
    from: pathcuts::math::Vec3,
    x: pathcuts::math::Vec3,
) -> pathcuts::math::Float {
    let dp = diffuse_point(world, from, x, 0);
    pathcuts::render::camera_paths::direct_light(world, &dp).0[0] * std::f64::consts::PI
}

/// The scene of the Mitsuba XML `xml`, written as `s.xml` into a folder
/// that lives as long as the returned guard, and loaded with the default
/// options.
pub fn mitsuba_scene(xml: &str) -> (tempfile::TempDir, Scene) {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.xml");
    std::fs::write(&p, xml).unwrap();
    let s = scene::mitsuba::load_mitsuba(&p, &scene::mitsuba::MitsubaOptions::default())
        .unwrap()
        .scene;
    (d, s)
}
