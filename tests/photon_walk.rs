//! The photon finder's walk to neighbouring triangles and its second start
//! per tuple: on a small glass slab (TT), every solution the photons find is
//! one that brute force over all tuples finds too (no spurious path, none
//! counted twice), and the walk finds solutions that the photons' own tuples
//! miss.

use pathcuts::math::{Float, Vec3};
use pathcuts::render::World;
use pathcuts::render::caustics::{CausticSettings, CausticStats, Caustics, TupleFinder};
use pathcuts::scene::{self, Scene};
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::{PhotonOptions, PhotonTuples};
use rayon::prelude::*;

fn slab() -> (Scene, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let g = scene::generate::generate("slab", Some(6)).unwrap();
    scene::generate::write(&g, dir.path()).unwrap();
    let s = scene::load(&dir.path().join("slab.toml")).unwrap().scene;
    (s, dir)
}

/// The solutions at `x`: (tuple, vertex positions).
fn solutions(
    c: &Caustics,
    s: &Scene,
    x: Vec3,
    stats: &mut CausticStats,
) -> Vec<(Vec<u32>, Vec<Vec3>)> {
    let chain = s.render.chains[0].clone();
    let found = c.tuples_at(0, &chain, x, stats);
    let mut out = Vec::new();
    for (ids, sols) in c.solve_candidates(&chain, s.lights[0].points()[0].position, x, found, stats)
    {
        for sol in sols {
            out.push((ids.clone(), sol.points));
        }
    }
    out
}

fn same(a: &(Vec<u32>, Vec<Vec3>), b: &(Vec<u32>, Vec<Vec3>)) -> bool {
    a.0 == b.0 && a.1.iter().zip(&b.1).all(|(p, q)| (p - q).norm() < 1e-7)
}

#[test]
fn walked_solutions_are_real_and_recover_missed_tuples() {
    let (s, _d) = slab();
    let world = World::new(&s);
    let chain = s.render.chains[0].clone();
    let mk = |tuples, seed_grid| {
        Caustics::new(
            &world,
            CausticSettings {
                chains: vec![chain.clone()],
                solve: SolveOptions {
                    seed_grid,
                    ..SolveOptions::default()
                },
                tuples,
            },
        )
    };
    // Few photons and a small radius, so that many shading points see only
    // photons of neighbouring tuples.
    let photons = |walk| PhotonOptions {
        photons: 1 << 12,
        radius: Some(0.05),
        walk,
        ..Default::default()
    };
    let walking = mk(TupleFinder::Photons(photons(4)), 1);
    let still = mk(TupleFinder::Photons(photons(0)), 1);
    // The oracle: every tuple, 15 starts each (fold pairs share a tuple).
    let brute = mk(TupleFinder::Brute, 5);
    // Shading points where the caustic lands: photons of a larger map.
    let map = PhotonTuples::trace(
        &world,
        &s.render.chains,
        &PhotonOptions {
            photons: 1 << 14,
            ..Default::default()
        },
    );
    let g = &map.groups[0];
    let (mut n_walk, mut n_still, mut n_brute, mut points) = (0, 0, 0, 0);
    let mut stats = CausticStats::default();
    let at: Vec<Vec3> = (0..g.len())
        .step_by((g.len() / 24).max(1))
        .map(|i| {
            let p = g.positions[i];
            Vec3::new(p[0] as Float, p[1] as Float, p[2] as Float)
        })
        .collect();
    // The oracle is the cost (every tuple of two triangles, 15 starts
    // each): on every core.
    let oracle: Vec<_> = at
        .par_iter()
        .map(|&x| solutions(&brute, &s, x, &mut CausticStats::default()))
        .collect();
    for (&x, want) in at.iter().zip(oracle) {
        let got = solutions(&walking, &s, x, &mut stats);
        let plain = solutions(&still, &s, x, &mut CausticStats::default());
        for (j, a) in got.iter().enumerate() {
            assert!(
                want.iter().any(|b| same(a, b)),
                "at {x:?}: {a:?} is not a brute-force solution"
            );
            assert!(
                !got[..j].iter().any(|b| same(a, b)),
                "at {x:?}: {a:?} counted twice"
            );
        }
        // Walking only adds: every solution found without it is found with it.
        for a in &plain {
            assert!(got.iter().any(|b| same(a, b)), "at {x:?}: walk lost {a:?}");
        }
        n_walk += got.len();
        n_still += plain.len();
        n_brute += want.len();
        points += 1;
    }
    eprintln!(
        "{points} points: walk {n_walk} solutions ({} walked), no walk {n_still}, brute force {n_brute}",
        stats.photons.walked
    );
    assert!(points >= 20, "{points} shading points");
    assert!(stats.photons.walked > 0, "no walk succeeded");
    assert!(
        n_walk > n_still,
        "walk found {n_walk} solutions, no walk {n_still} (brute force {n_brute})"
    );
}
