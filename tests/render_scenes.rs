//! Every shipped scene renders at 64x64, caustics included, with finite,
//! non-negative pixels,
//! bit for bit the same with 1, 2 and 7 threads, and the shipped meshes are
//! what `pathcuts generate` makes.

use std::path::Path;

use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::{self, Film, RenderOptions, World};
use pathcuts::scene;
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

const SCENES: &[&str] = &["glass", "slab", "pool", "ring", "sphere", "plates"];

fn render_with_threads(scene: &scene::Scene, threads: usize) -> Film {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let world = World::new(scene);
        let options = RenderOptions {
            caustics: Some(CausticSettings {
                chains: scene.render.chains.clone(),
                solve: SolveOptions::default(),
                tuples: TupleFinder::Photons(PhotonOptions {
                    photons: 1 << 16,
                    ..Default::default()
                }),
            }),
            ..RenderOptions::default()
        };
        render::render(&world, &options, &|_| {}).0
    })
}

#[test]
fn shipped_scenes_render_finite_and_thread_independent() {
    for name in SCENES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        let mut loaded = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        loaded.scene.camera.set_resolution(64, 64).unwrap();
        let one = render_with_threads(&loaded.scene, 1);
        let two = render_with_threads(&loaded.scene, 2);
        let seven = render_with_threads(&loaded.scene, 7);
        assert!(one.is_valid(), "{name}: NaN, Inf or negative pixel");
        let lit = one.pixels.iter().filter(|p| p.max_channel() > 0.0).count();
        assert!(lit > 64 * 64 / 10, "{name}: only {lit} lit pixels");
        let bits = |f: &Film| -> Vec<u64> {
            f.pixels
                .iter()
                .flat_map(|p| p.0.map(f64::to_bits))
                .collect()
        };
        assert_eq!(bits(&one), bits(&two), "{name}: 1 and 2 threads differ");
        assert_eq!(bits(&one), bits(&seven), "{name}: 1 and 7 threads differ");
    }
}

#[test]
fn shipped_meshes_match_the_generator() {
    for name in SCENES {
        let g = scene::generate::generate(name, None).unwrap();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let toml = std::fs::read_to_string(dir.join(format!("{name}.toml"))).unwrap();
        assert_eq!(
            toml, g.toml,
            "{name}.toml differs from `pathcuts generate {name}`"
        );
        for (file, mesh) in &g.meshes {
            let shipped = std::fs::read_to_string(dir.join(name).join(file)).unwrap();
            let lines = shipped.lines().filter(|l| !l.starts_with('#'));
            let made = mesh.to_obj("");
            assert!(
                lines.eq(made.lines()),
                "{name}/{file} differs from `pathcuts generate {name}`"
            );
        }
    }
}
