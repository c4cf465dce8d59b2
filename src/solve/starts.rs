//! Several solutions per tuple: starting points, and de-duplication of what
//! they converge to.
//!
//! The talk assumes one solution per tuple and starts from `(1/3, 1/3)`; a
//! tuple of curved triangles can hold several, so a grid of `n(n+1)/2`
//! barycentric starts may be used instead (start s puts every vertex at the
//! grid's point s). Two accepted solutions are the same when every vertex
//! moved less than `dedup_tolerance` times its triangle's size (the original
//! used an L1 distance of 0.1 in barycentrics, field notes "Pitfalls").

use super::accept::{Attempt, RejectReason, SolveStats};
use super::chain::Problem;
use super::newton::{Solution, SolveOptions, Workspace};
use crate::math::Float;

/// The `n(n+1)/2` grid points `((a + 1/3)/n, (b + 1/3)/n)`, `a + b < n`:
/// the centroids of the lower sub-triangles of an n-fold subdivision
/// (`n = 1`: the centroid `(1/3, 1/3)`).
pub fn seed_grid(n: u32) -> Vec<[Float; 2]> {
    let n = n.max(1);
    let s = Float::from(n);
    let mut out = Vec::with_capacity((n * (n + 1) / 2) as usize);
    for a in 0..n {
        for b in 0..n - a {
            out.push([
                (Float::from(a) + 1.0 / 3.0) / s,
                (Float::from(b) + 1.0 / 3.0) / s,
            ]);
        }
    }
    out
}

/// True when `a` and `b` put every vertex at the same place (relative to
/// the triangle's size).
fn same(problem: &Problem, a: &Solution, b: &Solution, tol: Float) -> bool {
    problem
        .vertices
        .iter()
        .zip(a.points.iter().zip(&b.points))
        .all(|(vx, (p, q))| (p - q).norm() <= tol * vx.size())
}

impl Workspace {
    /// Solves from every start of `options.seed_grid`; see [`Workspace::solve_starts`].
    pub fn solve(
        &mut self,
        problem: &Problem,
        options: &SolveOptions,
        stats: &mut SolveStats,
    ) -> Vec<Solution> {
        let grid = seed_grid(options.seed_grid);
        let k = problem.len();
        let mut starts = Vec::with_capacity(grid.len() * k);
        for g in &grid {
            starts.extend(std::iter::repeat_n(*g, k));
        }
        self.solve_starts(problem, &starts, options, stats)
    }

    /// Solves from each start in `starts` (consecutive chunks of k `[u, v]`),
    /// counting every start and rejection in `stats`; returns the distinct
    /// accepted solutions.
    pub fn solve_starts(
        &mut self,
        problem: &Problem,
        starts: &[[Float; 2]],
        options: &SolveOptions,
        stats: &mut SolveStats,
    ) -> Vec<Solution> {
        let mut out = Vec::new();
        self.solve_starts_with(problem, starts, options, stats, &mut out, |_, _| {});
        out
    }

    /// [`Workspace::solve_starts`] that also reports each rejected attempt.
    pub(crate) fn solve_starts_with(
        &mut self,
        problem: &Problem,
        starts: &[[Float; 2]],
        options: &SolveOptions,
        stats: &mut SolveStats,
        out: &mut Vec<Solution>,
        mut rejected: impl FnMut(&[[Float; 2]], &Attempt),
    ) {
        let k = problem.len();
        let chunks: Vec<&[[Float; 2]]> = if k == 0 {
            vec![&[]]
        } else {
            starts.chunks(k).collect()
        };
        for init in chunks {
            match self.solve_one(problem, init, options, stats, out) {
                Ok(sol) => out.push(sol),
                Err(a) => rejected(init, &a),
            }
        }
    }

    /// One counted start: Newton from `init`, acceptance, and a check that
    /// the solution is not one of `found`. The start, its trial steps and
    /// its rejection (a duplicate included) are counted in `stats`; on a
    /// rejection the attempt tells why and where Newton ended (the walk to a
    /// neighbouring triangle starts there).
    pub(crate) fn solve_one(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
        stats: &mut SolveStats,
        found: &[Solution],
    ) -> Result<Solution, Attempt> {
        stats.starts += 1;
        let mut a = self.attempt_by_method(problem, init, options, stats);
        stats.iterations += u64::from(a.iterations);
        if a.result.is_ok() {
            let sol = Solution {
                points: problem.points(&a.uv),
                uv: a.uv.clone(),
                iterations: a.iterations,
                residual: a.residual,
            };
            if !found
                .iter()
                .any(|s| same(problem, s, &sol, options.dedup_tolerance))
            {
                stats.solutions += 1;
                return Ok(sol);
            }
            a.result = Err(RejectReason::Duplicate);
        }
        if let Err(r) = a.result {
            stats.reject(r);
        }
        Err(a)
    }
}

/// All distinct solutions of `problem` from the starts of `options.seed_grid`
/// (a temporary [`Workspace`]; keep one per thread in a hot loop).
pub fn solve(problem: &Problem, options: &SolveOptions, stats: &mut SolveStats) -> Vec<Solution> {
    Workspace::new().solve(problem, options, stats)
}
