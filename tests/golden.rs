//! Every shipped scene renders bit for bit the image recorded in
//! `tests/golden/hashes.txt`, for each estimator (the photon gather, path
//! cuts' gather, adaptive refinement, the light-side splat, the light
//! tracer), at 48x48: a refactor of the transport or the integrators that
//! changes a single bit of one pixel fails here.
//!
//! A change that is meant to alter images re-records the file with
//! `PATHCUTS_BLESS=1 cargo test --release --test golden` and says why in
//! its commit.

use std::path::Path;

use pathcuts::render::adaptive::Adaptive;
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::integrators::{Integrator, LightTracer};
use pathcuts::render::reference::{self, ReferenceOptions};
use pathcuts::render::schedule::Schedule;
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, Film, RenderOptions, World};
use pathcuts::scene;
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

const SCENES: &[&str] = &["slab", "pool", "ring", "sphere", "plates"];
const SIZE: u32 = 48;

/// FNV-1a over the bits of every channel of every pixel.
fn hash(film: &Film) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in &film.pixels {
        for c in p.0 {
            for b in c.to_bits().to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    h
}

fn photons() -> TupleFinder {
    TupleFinder::Photons(PhotonOptions {
        photons: 1 << 15,
        ..Default::default()
    })
}

fn gather(scene: &scene::Scene, tuples: TupleFinder) -> RenderOptions {
    RenderOptions {
        caustics: Some(CausticSettings {
            chains: scene.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples,
        }),
        ..RenderOptions::default()
    }
}

/// The estimators recorded per scene, by name.
fn images(name: &str, scene: &scene::Scene) -> Vec<(&'static str, Film)> {
    let world = World::new(scene);
    let run = |o: &RenderOptions| render::render(&world, o, &|_| {}).0;
    let mut out = vec![("gather", run(&gather(scene, photons())))];
    // Path cuts cost a second or more per point on the closed glass meshes
    // (slab, sphere) and on T^30 (plates): their gather is recorded where it
    // is cheap.
    if matches!(name, "pool" | "ring") {
        let pc = gather(
            scene,
            TupleFinder::PathCuts(pathcuts::interval::Variant::Specialized),
        );
        out.push(("pathcuts", run(&pc)));
        let refined = RenderOptions {
            adaptive: Some(Adaptive {
                levels: 2,
                ..Adaptive::default()
            }),
            ..pc
        };
        out.push(("adaptive_pathcuts", run(&refined)));
    }
    let adaptive = RenderOptions {
        adaptive: Some(Adaptive {
            levels: 2,
            ..Adaptive::default()
        }),
        ..gather(scene, photons())
    };
    out.push(("adaptive", run(&adaptive)));
    let splat = RenderOptions {
        splat: Some(SplatOptions {
            max_depth: 6,
            ..SplatOptions::default()
        }),
        ..gather(scene, photons())
    };
    out.push(("splat", run(&splat)));
    let light = ReferenceOptions {
        photons: 1 << 16,
        ..ReferenceOptions::default()
    };
    // The light tracer behind the integrators' seam: the same image as
    // calling it directly.
    let direct = reference::light_trace(&world, &light, &|_| {}).0;
    let tracer = LightTracer {
        world: &world,
        options: light,
    };
    let mut exact = render::exact_film(&world);
    let mut stats = render::RenderStats::default();
    tracer.render_into(
        &Schedule::new(1, None, None),
        &mut exact,
        &mut stats,
        &|_| {},
    );
    let film = exact.to_film();
    assert_eq!(film, direct);
    assert_eq!(stats.samples, 1 << 16);
    out.push(("light_tracer", film));
    out
}

#[test]
fn shipped_scenes_render_the_recorded_images() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/hashes.txt");
    let mut lines = Vec::new();
    for name in SCENES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        let mut loaded = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        loaded.scene.camera.set_resolution(SIZE, SIZE).unwrap();
        for (estimator, film) in images(name, &loaded.scene) {
            assert!(film.is_valid(), "{name} {estimator}: invalid pixel");
            lines.push(format!("{name} {estimator} {:016x}", hash(&film)));
        }
    }
    let got = lines.join("\n") + "\n";
    if std::env::var_os("PATHCUTS_BLESS").is_some() {
        std::fs::write(&file, &got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&file).expect("tests/golden/hashes.txt");
    let diff: Vec<_> = got
        .lines()
        .zip(want.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("got {a}, recorded {b}"))
        .collect();
    assert!(
        diff.is_empty() && got.lines().count() == want.lines().count(),
        "images differ from the recorded ones:\n{}",
        diff.join("\n")
    );
}
