//! Adaptive refinement (`render --adaptive L`): against a supersampled
//! image of the same renderer (the brute-force oracle of a pixel's
//! integral), across thread counts, and with path cuts' per-tile traversal.

mod common;

use common::{in_pool, ring};

use pathcuts::interval::Variant;
use pathcuts::render::adaptive::Adaptive;
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::{self, Film, RenderOptions, RenderStats, World};
use pathcuts::scene::Scene;
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

fn run(scene: &Scene, options: &RenderOptions) -> (Film, RenderStats) {
    let world = World::new(scene);
    render::render(&world, options, &|_| {})
}

/// The ring's caustic (folds, a cusp, the ring's shadow) and direct light,
/// diffuse points seen directly.
fn options(scene: &Scene, spp: u32, adaptive: Option<Adaptive>) -> RenderOptions {
    RenderOptions {
        spp,
        adaptive,
        caustics: Some(CausticSettings {
            chains: scene.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples: TupleFinder::Photons(PhotonOptions {
                photons: 1 << 18,
                ..Default::default()
            }),
        }),
        path: render::camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        },
        ..RenderOptions::default()
    }
}

/// One pass of 1 spp refined to cells of 1/16 pixel is at least 5x closer
/// to a 1024-spp image than 32 spp everywhere, with fewer samples: the
/// samples go to the edges and folds, where the fixed pattern aliases.
#[test]
fn refinement_beats_the_fixed_pattern_at_fewer_samples() {
    let (s, _d) = ring(32);
    let (oracle, _) = run(&s, &options(&s, 1024, None));
    let (fixed, fs) = run(&s, &options(&s, 32, None));
    let (adaptive, st) = run(&s, &options(&s, 1, Some(Adaptive::default())));
    let e_fixed = compare(&fixed, &oracle, 0.01).unwrap().relmse;
    let e_adaptive = compare(&adaptive, &oracle, 0.01).unwrap().relmse;
    eprintln!(
        "32 spp: relmse {e_fixed:.3e} ({} samples); adaptive: {e_adaptive:.3e} ({} samples, {:?})",
        fs.samples, st.samples, st.adaptive
    );
    assert!(st.adaptive.pixels > 0 && st.adaptive.splits > 0);
    assert!(st.samples < fs.samples, "{} >= {}", st.samples, fs.samples);
    assert!(
        e_adaptive < e_fixed / 5.0,
        "adaptive {e_adaptive} vs fixed {e_fixed}"
    );
}

/// The same image, bit for bit, on 1 and 3 threads, over two passes (the
/// second shifts every cell's sample).
#[test]
fn refined_images_do_not_depend_on_threads() {
    let (s, _d) = ring(24);
    let mut o = options(&s, 1, Some(Adaptive::default()));
    o.passes = 2;
    let (a, sa) = in_pool(1, || run(&s, &o));
    let (b, sb) = in_pool(3, || run(&s, &o));
    assert_eq!(sa.adaptive, sb.adaptive);
    assert!(sa.adaptive.pixels > 0);
    assert_eq!(a, b);
}

/// With path cuts, each level of a tile's quadtrees is one traversal over
/// the box of its points: the image agrees with the photon finder's.
#[test]
fn path_cuts_tiles_refine_like_photons() {
    let (s, _d) = ring(16);
    let a = Some(Adaptive {
        levels: 3,
        ..Adaptive::default()
    });
    let (photons, sp) = run(&s, &options(&s, 1, a));
    let mut o = options(&s, 1, a);
    o.caustics.as_mut().unwrap().tuples = TupleFinder::PathCuts(Variant::Plain);
    let (cuts, sc) = run(&s, &o);
    assert!(sc.caustics.path_cuts.nodes_visited > 0);
    assert!(sp.adaptive.pixels > 0);
    let m = compare(&cuts, &photons, 0.01).unwrap();
    assert!(m.relmse < 1e-6, "{m:?}");
}
