//! The hybrid finder: its union contains every tuple that photons or path
//! cuts solve (and, with brute force over all tuples as the oracle, every
//! tuple that holds a solution: recall 1.0); path cuts seeded by photons
//! find exactly the solutions of path cuts; both are deterministic; the
//! command line prints the same fields for every method.

mod common;

use common::in_pool;

use std::collections::BTreeSet;
use std::process::Command;

use pathcuts::interval::Variant;
use pathcuts::math::{Pcg32, Vec3};
use pathcuts::render::caustics::{
    CausticSettings, CausticStats, Caustics, HybridOptions, TupleFinder,
};
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::{self, ChainType, Scene};
use pathcuts::solve::{Problem, SolveOptions};
use pathcuts::tuples::{HybridMode, PhotonOptions};

fn coarse(name: &str, res: u32) -> (Scene, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let g = scene::generate::generate(name, Some(res)).unwrap();
    scene::generate::write(&g, dir.path()).unwrap();
    let s = scene::load(&dir.path().join(format!("{name}.toml")))
        .unwrap()
        .scene;
    (s, dir)
}

fn photons() -> PhotonOptions {
    PhotonOptions {
        photons: 1 << 16,
        seed: 11,
        ..Default::default()
    }
}

/// Too few photons in too small a radius: photons miss tuples.
fn sparse() -> PhotonOptions {
    PhotonOptions {
        photons: 4096,
        radius: Some(0.01),
        seed: 11,
        ..Default::default()
    }
}

fn hybrid(mode: HybridMode, photons: PhotonOptions) -> TupleFinder {
    TupleFinder::Hybrid(HybridOptions {
        photons,
        variant: Variant::Plain,
        mode,
    })
}

fn finder<'w, 's>(
    world: &'w World<'s>,
    chain: &ChainType,
    tuples: TupleFinder,
) -> Caustics<'w, 's> {
    Caustics::new(
        world,
        CausticSettings {
            chains: vec![chain.clone()],
            solve: SolveOptions {
                seed_grid: 3,
                ..SolveOptions::default()
            },
            tuples,
        },
    )
}

/// One accepted solution: its tuple and its vertices rounded to 1e-6.
type Solved = (Vec<u32>, Vec<[i64; 3]>);

/// The solutions of every candidate tuple at `x`, and the counts.
fn solutions(
    c: &Caustics,
    chain: &ChainType,
    light: Vec3,
    x: Vec3,
) -> (BTreeSet<Solved>, CausticStats) {
    let mut stats = CausticStats::default();
    let mut out = BTreeSet::new();
    let (mut problem, mut materials) = (Problem::default(), Vec::new());
    for (ids, start) in c.tuples_at(0, chain, x, &mut stats) {
        c.build_problem(chain, &ids, light, x, &mut problem, &mut materials);
        for s in c.solve_candidate(&problem, start.as_deref(), &mut stats) {
            let pts = s
                .points
                .iter()
                .map(|p| [p.x, p.y, p.z].map(|v| (v * 1e6).round() as i64))
                .collect();
            out.insert((ids.clone(), pts));
        }
    }
    (out, stats)
}

fn tuples_of(s: &BTreeSet<Solved>) -> BTreeSet<Vec<u32>> {
    s.iter().map(|(t, _)| t.clone()).collect()
}

/// At seeded random floor points: hybrid's solved tuples contain those of
/// photons, of path cuts and of brute force; seeded path cuts solve the
/// same tuples as path cuts, to the same points. Returns the number of
/// solved tuples that photons missed.
fn check(name: &str, res: u32, points: usize, opts: PhotonOptions) -> usize {
    let (scene, _dir) = coarse(name, res);
    let world = World::new(&scene);
    let chain = scene.render.chains[0].clone();
    let light = scene.lights[0].points()[0].position;
    let brute = finder(&world, &chain, TupleFinder::Brute);
    let cuts = finder(&world, &chain, TupleFinder::PathCuts(Variant::Plain));
    let phot = finder(&world, &chain, TupleFinder::Photons(opts.clone()));
    let union = finder(&world, &chain, hybrid(HybridMode::Union, opts.clone()));
    let seeded = finder(&world, &chain, hybrid(HybridMode::Seeded, opts.clone()));
    let mut rng = Pcg32::new(31, name.len() as u64);
    let (mut n_truth, mut n_photons, mut n_seeded, mut n_shared) = (0, 0, 0, 0);
    let mut missed = 0;
    for _ in 0..points {
        let x = Vec3::new(4.0 * rng.uniform() - 2.0, 0.0, 4.0 * rng.uniform() - 2.0);
        let truth = tuples_of(&solutions(&brute, &chain, light, x).0);
        let (by_cuts, _) = solutions(&cuts, &chain, light, x);
        let by_photons = tuples_of(&solutions(&phot, &chain, light, x).0);
        let (by_union, us) = solutions(&union, &chain, light, x);
        let (by_seeded, ss) = solutions(&seeded, &chain, light, x);
        let union_tuples = tuples_of(&by_union);
        for t in truth.iter().chain(&by_photons).chain(&tuples_of(&by_cuts)) {
            assert!(
                union_tuples.contains(t),
                "{name}: union lost {t:?} at {x:?}"
            );
        }
        assert_eq!(
            by_seeded, by_cuts,
            "{name}: seeded path cuts differ at {x:?}"
        );
        // Counts: every shared tuple is handed out once; seeded mode hands
        // out exactly the path-cut tuples.
        let h = &us.hybrid;
        assert_eq!(h.handed_out, h.photon_tuples + h.path_cut_tuples - h.shared);
        assert_eq!(h.photon_only, h.photon_tuples - h.shared);
        assert_eq!(ss.hybrid.handed_out, ss.hybrid.path_cut_tuples);
        assert_eq!(ss.hybrid.seeded, ss.hybrid.shared);
        assert_eq!(us.photons.tuples, h.photon_tuples);
        assert_eq!(us.photons.converged + us.photons.fallbacks, h.seeded);
        missed += union_tuples.difference(&by_photons).count();
        n_truth += truth.len();
        n_photons += by_photons.len();
        n_seeded += ss.hybrid.seeded;
        n_shared += (ss.photons.converged > 0) as usize;
    }
    eprintln!(
        "{name} ({chain}, {} photons): {n_truth} solved tuples over {points} points, photons \
         solved {n_photons} (missed {missed}), {n_seeded} seeded, {n_shared} points with a \
         converged photon start",
        opts.photons
    );
    assert!(
        n_truth > 0,
        "{name}: no solution at all: the test is vacuous"
    );
    assert!(
        n_seeded > 0,
        "{name}: no tuple was seeded: the seeded mode is untested"
    );
    missed
}

#[test]
fn hybrid_contains_both_finders_slab() {
    check("slab", 4, 24, photons());
}

#[test]
fn hybrid_contains_both_finders_pool() {
    check("pool", 6, 24, photons());
}

/// With sparse photons the union still solves every tuple: it recovers
/// those that photons missed from path cuts.
#[test]
fn hybrid_recovers_what_sparse_photons_miss() {
    let missed = check("pool", 6, 24, sparse());
    assert!(
        missed > 0,
        "sparse photons missed nothing: the test is vacuous"
    );
}

/// The same image, bit for bit, and the same counts on 1 and 2 threads.
#[test]
fn hybrid_render_is_deterministic() {
    let (mut scene, _dir) = coarse("pool", 6);
    scene.camera.set_resolution(12, 12).unwrap();
    let world = World::new(&scene);
    for mode in [HybridMode::Union, HybridMode::Seeded] {
        let options = RenderOptions {
            spp: 1,
            caustics: Some(CausticSettings {
                chains: scene.render.chains.clone(),
                solve: SolveOptions::default(),
                tuples: hybrid(mode, photons()),
            }),
            ..RenderOptions::default()
        };
        let run = |t| in_pool(t, || render::render(&world, &options, &|_| {}));
        let (a, sa) = run(1);
        let (b, sb) = run(2);
        let bits = |f: &render::Film| -> Vec<u64> {
            f.pixels
                .iter()
                .flat_map(|p| p.0.map(f64::to_bits))
                .collect()
        };
        assert_eq!(bits(&a), bits(&b), "{mode:?}");
        let (ca, cb) = (&sa.caustics, &sb.caustics);
        assert_eq!(ca.hybrid, cb.hybrid);
        assert_eq!(ca.path_cuts, cb.path_cuts);
        assert_eq!(ca.accepted, cb.accepted);
        // Every pixel sees a diffuse point, some through the water too.
        assert!(ca.shading_points >= 144, "{}", ca.shading_points);
        assert!(ca.photons.stored > 0 && ca.photons.gathers == ca.shading_points);
        assert!(ca.accepted > 0, "{mode:?}: no caustic in the image");
    }
}

fn pathcuts(args: &[&str]) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// `pathcuts tuples --method M` prints the same fields for every method,
/// and the hybrid's solved tuples contain path cuts'; `render --stats`
/// reports the photon and hybrid counts.
#[test]
fn cli_hybrid_methods() {
    let (_, dir) = coarse("pool", 6);
    let f = dir.path().join("pool.toml").display().to_string();
    let mut out = Vec::new();
    for m in ["pathcuts", "photons", "hybrid", "seeded", "brute"] {
        let v = pathcuts(&[
            "tuples",
            &f,
            "--chain",
            "T",
            "--at",
            "0.3,0,0.2",
            "--method",
            m,
            "--photons",
            "65536",
        ]);
        out.push(v);
    }
    let keys =
        |v: &serde_json::Value| -> Vec<String> { v.as_object().unwrap().keys().cloned().collect() };
    for v in &out {
        assert_eq!(keys(v), keys(&out[0]));
    }
    let solved = |v: &serde_json::Value| v["solved"].as_array().unwrap().clone();
    assert!(!solved(&out[0]).is_empty(), "no solution under the pool");
    for t in solved(&out[0]).iter().chain(&solved(&out[1])) {
        assert!(solved(&out[2]).contains(t), "hybrid lost {t}");
    }
    assert_eq!(solved(&out[3]), solved(&out[0]));
    assert_eq!(out[2]["method"], "hybrid");
    assert!(out[2]["photons"]["stored"].as_u64().unwrap() > 0);
    assert!(out[3]["hybrid"]["seeded"].as_u64().unwrap() > 0);
    let stats = dir.path().join("stats.json");
    let exr = dir.path().join("img.exr");
    let st = Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args([
            "render",
            &f,
            "--size",
            "8x8",
            "--spp",
            "1",
            "--tuples",
            "seeded",
            "--photons",
            "65536",
        ])
        .arg("--exr")
        .arg(&exr)
        .arg("--stats")
        .arg(&stats)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    assert!(v["photons"]["stored"].as_u64().unwrap() > 0);
    assert!(v["photons"]["bytes"].as_u64().unwrap() > 0);
    assert!(v["shading_points"].as_u64().unwrap() > 0);
    assert_eq!(v["hybrid"]["handed_out"], v["hybrid"]["path_cut_tuples"]);
    assert_eq!(v["tuples_admitted"], v["hybrid"]["handed_out"]);
}
