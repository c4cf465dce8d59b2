//! Hard chains from the seeded generator (`solve::testing::hard_chain`):
//! tilted plates with perturbed normals, thin curved shells whose vertices
//! nearly meet, paths that leave the glass near the critical angle, and
//! mirrors mixed in. Each is traced forward, so convergence is judged
//! against the known path, not by a small residual alone.

use pathcuts::math::Float;
use pathcuts::solve::testing::{Hard, hard_chains};
use pathcuts::solve::{Cost, LeastSquares, Method, Problem, SolveOptions, Workspace};

/// Solves each chain from `(1/3, 1/3)` at every vertex: how many were
/// accepted, and how many equal the traced path (every vertex within
/// `1e-7` of the chain's extent).
fn rate(chains: &[(Problem, Vec<[Float; 2]>)], cost: Cost, method: Method) -> (usize, usize) {
    let mut ws = Workspace::new();
    let (mut ok, mut matched) = (0, 0);
    for (p, truth) in chains {
        let o = SolveOptions {
            cost,
            method,
            solver: LeastSquares::Banded,
            length_scale: p.extent(),
            ..SolveOptions::default()
        };
        let init = vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()];
        if let Ok(s) = ws.solve_from(p, &init, &o) {
            ok += 1;
            matched += usize::from(is_traced(p, truth, &s.points));
        }
    }
    (ok, matched)
}

/// Whether `points` are the traced path of `truth`: every vertex within
/// `1e-7` of the chain's extent.
fn is_traced(p: &Problem, truth: &[[Float; 2]], points: &[pathcuts::math::Vec3]) -> bool {
    let traced = p.points(truth);
    points
        .iter()
        .zip(&traced)
        .all(|(a, b)| (a - b).norm() < 1e-7 * p.extent())
}

/// 1,000 chains of 30 refractions (plates, shells, near-TIR): the default
/// solver finds the traced path of at least 99.5% from the centroid alone
/// (998 of 1,000 when this was written, with the walk back from the last
/// vertex; 990 without it; full-path Newton alone 740).
#[test]
fn thirty_refractions_converge_from_the_centroid() {
    let families = [
        hard_chains(1, 30, Hard::Plates, 334),
        hard_chains(2, 30, Hard::Shells, 333),
        hard_chains(3, 30, Hard::NearTir, 333),
    ];
    // The default per family (summed, the default's whole rate).
    let mut default = (0, 0);
    for (name, f) in ["plates", "shells", "near-TIR"].iter().zip(&families) {
        let (ok, matched) = rate(f, Cost::default(), Method::default());
        println!("T^30 {name}, default: {matched}/{}", f.len());
        default = (default.0 + ok, default.1 + matched);
    }
    let chains: Vec<_> = families.into_iter().flatten().collect();
    for method in Method::ALL {
        for cost in Cost::ALL {
            let (ok, matched) = if (method, cost) == (Method::default(), Cost::default()) {
                default
            } else {
                rate(&chains, cost, method)
            };
            println!(
                "T^30, {} / {}: {ok}/{} accepted, {matched} equal to the traced path",
                method.name(),
                cost.name(),
                chains.len()
            );
        }
    }
    assert!(
        default.1 * 1000 >= 995 * chains.len(),
        "default solver: {} of {} traced paths found",
        default.1,
        chains.len()
    );
}

/// Chains of 1 to 30 vertices with mirrors mixed in: the default solver
/// finds the traced path of at least 99% at every length.
#[test]
fn mixed_chains_of_every_length_converge() {
    for (seed, k) in [1usize, 2, 5, 10, 30].into_iter().enumerate() {
        let chains = hard_chains(10 + seed as u64, k, Hard::Mixed, 200);
        let (ok, matched) = rate(&chains, Cost::default(), Method::default());
        let (fp, _) = rate(&chains, Cost::default(), Method::FullPath);
        println!("k = {k}: {matched}/{ok}/200 (full path alone: {fp})");
        assert!(
            matched * 100 >= 99 * chains.len(),
            "k = {k}: {matched} of 200"
        );
    }
}

/// Solves each chain from its traced path with every barycentric moved by
/// up to `off` (a photon's start: the photon lands near the path, not on
/// it): how many equal the traced path.
fn rate_near(chains: &[(Problem, Vec<[Float; 2]>)], off: Float, seed: u64) -> usize {
    let mut rng = pathcuts::solve::testing::Rng::new(seed);
    let mut ws = Workspace::new();
    let mut matched = 0;
    for (p, truth) in chains {
        let o = SolveOptions {
            solver: LeastSquares::Banded,
            length_scale: p.extent(),
            ..SolveOptions::default()
        };
        let init: Vec<[Float; 2]> = truth
            .iter()
            .map(|q| [q[0] + rng.range(-off, off), q[1] + rng.range(-off, off)])
            .collect();
        if let Ok(s) = ws.solve_from(p, &init, &o) {
            matched += usize::from(is_traced(p, truth, &s.points));
        }
    }
    matched
}

/// The families that stand for real meshes (perturbed interpolated
/// normals, curved faces, a grazing entry, R and T mixed on curved faces),
/// 2 to 30 vertices, 100 chains of each, on the reported seed (the tuning
/// seed was 100 + k): from the centroid the default solver accepts a
/// specular path for at least 99.5% (the traced one, or on curved mirrors
/// another through the same triangles: such a chain has several), and
/// from a photon's start (within 0.01 in each barycentric) it finds the
/// traced path of at least 99.9%.
#[test]
fn real_mesh_chains_converge() {
    let mut short: Vec<String> = Vec::new();
    for family in Hard::MESHES {
        let (mut accepted, mut traced, mut near, mut all) = (0, 0, 0, 0);
        for k in [2usize, 3, 5, 10, 15, 30] {
            let chains = hard_chains(200 + k as u64, k, family, 100);
            let (ok, matched) = rate(&chains, Cost::default(), Method::default());
            let n = rate_near(&chains, 0.01, k as u64);
            println!(
                "{} k = {k}: from the centroid {ok}/100 accepted ({matched} the traced path), from a photon {n}/100",
                family.name()
            );
            accepted += ok;
            traced += matched;
            near += n;
            all += chains.len();
        }
        println!(
            "{}: from the centroid {accepted}/{all} ({traced} traced), from a photon {near}/{all}",
            family.name()
        );
        if accepted * 1000 < 995 * all || near * 1000 < 999 * all {
            short.push(format!(
                "{}: {accepted}/{all} from the centroid, {near}/{all} from a photon",
                family.name()
            ));
        }
    }
    assert!(short.is_empty(), "{short:?}");
}

/// The solver's counts account for every start: each ends a solution or a
/// rejection, and the starts rescued by restarts are counted by restart.
/// Chains with a grazing entry need them from the centroid.
#[test]
fn every_start_is_counted_by_how_it_ended() {
    use pathcuts::solve::SolveStats;
    use pathcuts::solve::method::Restart;
    let mut ws = Workspace::new();
    let mut stats = SolveStats::default();
    for (p, _) in hard_chains(7, 10, Hard::Grazing, 100)
        .iter()
        .chain(&hard_chains(8, 30, Hard::NearTir, 100))
    {
        let o = SolveOptions {
            solver: LeastSquares::Banded,
            length_scale: p.extent(),
            seed_grid: 2,
            ..SolveOptions::default()
        };
        ws.solve(p, &o, &mut stats);
    }
    assert_eq!(
        stats.starts,
        stats.solutions + stats.total_rejected(),
        "{stats:?}"
    );
    assert_eq!(
        stats.rescued.iter().sum::<u64>(),
        stats.restarted,
        "{stats:?}"
    );
    assert!(
        stats.restarted > 0 && stats.restarts >= stats.restarted,
        "{stats:?}"
    );
    // (A rescued root may still be a duplicate of one found before.)
    let duplicates = stats.rejected(pathcuts::solve::RejectReason::Duplicate);
    assert!(stats.restarted <= stats.solutions + duplicates, "{stats:?}");
    println!(
        "{} starts, {} solutions; rescued: {:?}",
        stats.starts,
        stats.solutions,
        Restart::ALL.map(|r| (r.name(), stats.rescued[r.index()]))
    );
}

/// The stall rule ([`SolveOptions::stall_trials`]) loses no root: of the
/// full-path starts from the centroid that end `Stalled` (every hard
/// family, k = 5 to 30), run again without the rule, at most 2% reach an
/// accepted root. `seed` 100 + k is the tuning seed the default was chosen on, 200 + k the
/// reported one.
fn stalls_on(seed_base: u64) -> (usize, usize) {
    let mut ws = Workspace::new();
    let (mut stalled, mut rescued) = (0, 0);
    for family in Hard::ALL {
        for k in [5usize, 10, 15, 30] {
            for (p, _) in hard_chains(seed_base + k as u64, k, family, 50) {
                let o = SolveOptions {
                    method: Method::FullPath,
                    length_scale: p.extent(),
                    ..SolveOptions::default()
                };
                let init = vec![[1.0 / 3.0, 1.0 / 3.0]; p.len()];
                if ws.solve_from(&p, &init, &o) != Err(pathcuts::solve::RejectReason::Stalled) {
                    continue;
                }
                stalled += 1;
                let unstalled = SolveOptions {
                    stall_trials: 0,
                    ..o
                };
                rescued += usize::from(ws.solve_from(&p, &init, &unstalled).is_ok());
            }
        }
    }
    (stalled, rescued)
}

#[test]
fn a_stalled_start_would_not_have_converged() {
    for base in [100, 200] {
        let (stalled, rescued) = stalls_on(base);
        println!(
            "seeds {base} + k: {stalled} full-path starts stalled, {rescued} of them converge without the rule"
        );
        assert!(stalled >= 5, "the rule never fires: {stalled}");
        assert!(rescued * 50 <= stalled, "{rescued} of {stalled}");
    }
}
