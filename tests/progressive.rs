//! Progressive passes, time budgets, the stop flag and per-pixel counts of
//! `render::render`.

mod common;

use common::ring;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::{self, FalseColor, Film, RenderOptions, RenderStats, World};
use pathcuts::scene::Scene;
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

fn run(scene: &Scene, options: &RenderOptions) -> (Film, RenderStats) {
    let world = World::new(scene);
    render::render(&world, options, &|_| {})
}

fn with_caustics(scene: &Scene) -> RenderOptions {
    RenderOptions {
        caustics: Some(CausticSettings {
            chains: scene.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples: TupleFinder::Photons(PhotonOptions {
                photons: 1 << 16,
                ..Default::default()
            }),
        }),
        ..RenderOptions::default()
    }
}

/// Shifted passes sample new sub-pixel positions: 8 passes of 1 spp are
/// much closer to a 256-spp image than one pass (direct light: the error
/// left is aliasing at the shadow and light edges).
#[test]
fn passes_converge_to_the_supersampled_image() {
    let (s, _d) = ring(32);
    let direct = |spp, passes| RenderOptions {
        spp,
        passes,
        ..RenderOptions::default()
    };
    let truth = run(&s, &direct(256, 1)).0;
    let one = compare(&run(&s, &direct(1, 1)).0, &truth, 0.0).unwrap();
    let (eight, stats) = run(&s, &direct(1, 8));
    assert_eq!(stats.passes, 8);
    let eight = compare(&eight, &truth, 0.0).unwrap();
    eprintln!(
        "relMSE: 1 pass {:.3e}, 8 passes {:.3e}",
        one.relmse, eight.relmse
    );
    assert!(one.relmse > 0.0);
    assert!(eight.relmse < 0.25 * one.relmse);
}

/// A time budget ends the render after its first whole pass: spent at
/// once, exactly one pass, the same image as a one-pass render. A stop
/// flag raised before the start stops in the setup: nothing is rendered,
/// and the stop point says so.
#[test]
fn a_spent_budget_gives_one_whole_pass_and_a_stop_none() {
    let (s, _d) = ring(16);
    let single = run(&s, &with_caustics(&s)).0;
    let mut o = with_caustics(&s);
    o.passes = u32::MAX;
    o.seconds = Some(1e-9);
    let (f, st) = run(&s, &o);
    assert_eq!(st.passes, 1);
    assert_eq!(f, single);
    let mut o = with_caustics(&s);
    o.passes = 1000;
    o.stop = Some(Arc::new(AtomicBool::new(true)));
    let (f, st) = run(&s, &o);
    assert_eq!(st.passes, 0);
    assert!(st.stopped.is_some_and(|p| p.setup));
    assert!(f.pixels.iter().all(|p| p.is_black()));
}

/// The per-pixel counts add up to the render's own totals.
#[test]
fn counts_per_pixel_add_up_to_the_totals() {
    let (s, _d) = ring(24);
    for (what, spp, passes) in [
        (FalseColor::Solutions, 2, 2),
        (FalseColor::Iterations, 3, 1),
    ] {
        let mut o = with_caustics(&s);
        o.spp = spp;
        o.passes = passes;
        o.count = Some(what);
        let (_, st) = run(&s, &o);
        let counts = st.counts.as_ref().unwrap();
        let sum: f64 = counts.counts.iter().sum::<f64>() * (spp * passes) as f64;
        let want = match what {
            FalseColor::Solutions => st.caustics.accepted,
            FalseColor::Iterations => st.caustics.solve.iterations,
        };
        assert!(want > 100, "{what:?}: too little work ({want}) to test");
        assert!(
            (sum - want as f64).abs() < 1e-6 * want as f64,
            "{what:?}: pixels sum to {sum}, the render counted {want}"
        );
    }
}
