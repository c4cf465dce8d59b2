//! The solver's restarts in the gather: on the shipped scenes, the default
//! method (full-path Newton restarted by Levenberg-Marquardt and the walk
//! where it ends rejected) finds every path full-path Newton alone finds;
//! where it finds no more, it renders the same image within `1e-6` relMSE;
//! its rejected starts do not rise.

use std::path::Path;

use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene;
use pathcuts::solve::{Method, SolveOptions};
use pathcuts::tuples::PhotonOptions;

#[test]
fn restarts_keep_the_images_and_cut_rejections() {
    for name in ["ring", "sphere", "pool"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        let mut loaded = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        loaded.scene.camera.set_resolution(48, 48).unwrap();
        let s = &loaded.scene;
        let world = World::new(s);
        let run = |method: Method, cuts: bool| {
            let tuples = if cuts {
                TupleFinder::PathCuts(pathcuts::interval::Variant::Specialized)
            } else {
                TupleFinder::Photons(PhotonOptions {
                    photons: 1 << 15,
                    ..Default::default()
                })
            };
            let o = RenderOptions {
                caustics: Some(CausticSettings {
                    chains: s.render.chains.clone(),
                    solve: SolveOptions {
                        method,
                        ..SolveOptions::default()
                    },
                    tuples,
                }),
                ..RenderOptions::default()
            };
            render::render(&world, &o, &|_| {})
        };
        // Path cuts' tuples where they are cheap (as in tests/golden.rs).
        for cuts in [false, true] {
            if cuts && name == "sphere" {
                continue;
            }
            let (full, fs) = run(Method::FullPath, cuts);
            let (auto, st) = run(Method::Auto, cuts);
            let m = compare(&auto, &full, 1e-3).unwrap();
            let (rf, ra) = (
                fs.caustics.solve.total_rejected(),
                st.caustics.solve.total_rejected(),
            );
            eprintln!(
                "{name} (path cuts: {cuts}): relmse {:.2e}; rejected starts {rf} -> {ra}; {} restarts, {} found a path",
                m.relmse, st.caustics.solve.restarts, st.caustics.solve.restarted
            );
            // Where both find the same paths, the same image; a path only a
            // restart finds adds its light.
            let (nf, na) = (fs.caustics.solve.solutions, st.caustics.solve.solutions);
            assert!(na >= nf, "{name}: solutions fell from {nf} to {na}");
            if na == nf {
                assert!(m.relmse <= 1e-6, "{name}: relmse {}", m.relmse);
            }
            assert!(ra <= rf, "{name}: rejections rose from {rf} to {ra}");
        }
    }
}
