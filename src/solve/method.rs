//! How one start is solved (a closed set): Newton on the whole path, the
//! walk from the first vertex ([`super::reduced`]), or the whole path with
//! the walk as its restart.
//!
//! The normalization-free cost has roots that are no specular path: a
//! vertex outside its triangle, on the wrong side, or two consecutive
//! vertices that meet (`w_t x (x_{i+1} - x_i)` vanishes with the segment).
//! Gauss-Newton can slide into them from `(1/3, 1/3)` (its steps keep every
//! segment above a thousandth of its starting length, which turns the slide
//! into a stall), and near total internal reflection its steps overshoot.
//! A start that ends rejected is restarted: by Levenberg-Marquardt from the
//! same start ([`super::lm`]), whose damped steps turn where Newton's stall,
//! then by the walk, whose iterates are specular paths but for the last
//! segment, from the start's first vertex, from where Newton and
//! Levenberg-Marquardt left it, and from three points spread over the
//! first triangle (near total internal reflection the walk's basin is a
//! few hundredths of the triangle wide); then by the walk back from the
//! last vertex (the chain reversed: what leaves a face near the critical
//! angle forward enters it near grazing backward), from the same kinds of
//! start; last by full-path Newton on the other cost from the start (near
//! grazing entry one cost's basin can hold the start where the other's
//! does not).

use super::accept::{Attempt, RejectReason, SolveStats};
use super::chain::Problem;
use super::cost::Cost;
use super::lm::solve_lm;
use super::newton::{SolveOptions, Workspace};
use super::reduced::{solve_reduced, solve_reduced_back};
use crate::math::Float;

/// The solver of each start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Method {
    /// Gauss-Newton on all `2k` barycentrics; a start that ends rejected is
    /// restarted by Levenberg-Marquardt, then by the walk from the first
    /// vertex (from the start, from where the others ended, and from
    /// [`SPREAD`]), then by the walk back from the last vertex (the same),
    /// then by full-path Newton on the other cost.
    #[default]
    Auto,
    /// Gauss-Newton on all `2k` barycentrics only (the talk's solver).
    FullPath,
    /// The walk from the first vertex only: 2 unknowns for any chain.
    Reduced,
}

impl Method {
    /// Every method, for benchmarks and tests.
    pub const ALL: [Method; 3] = [Method::Auto, Method::FullPath, Method::Reduced];

    /// The name used in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Method::Auto => "auto",
            Method::FullPath => "full-path",
            Method::Reduced => "reduced",
        }
    }

    /// The method named `name` (see [`Method::name`]).
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The restarts of [`Method::Auto`], in the order they are tried: what
/// `--stats` counts each rescued start by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Restart {
    /// Levenberg-Marquardt from the same start.
    LevenbergMarquardt,
    /// The walk from the first vertex, from the start or from where Newton
    /// or Levenberg-Marquardt ended.
    Walk,
    /// The walk from the first vertex, from one of [`SPREAD`].
    WalkSpread,
    /// The walk back from the last vertex (any of its starts).
    WalkBack,
    /// Full-path Newton from the start on the other cost (the path-cuts
    /// cost where the normalization-free one failed, and the reverse):
    /// where one cost converges and the other does not, `auto` takes the
    /// one that works.
    OtherCost,
}

impl Restart {
    /// Every restart, in the order tried.
    pub const ALL: [Restart; 5] = [
        Restart::LevenbergMarquardt,
        Restart::Walk,
        Restart::WalkSpread,
        Restart::WalkBack,
        Restart::OtherCost,
    ];

    /// The name used in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Restart::LevenbergMarquardt => "levenberg-marquardt",
            Restart::Walk => "walk",
            Restart::WalkSpread => "walk-spread",
            Restart::WalkBack => "walk-back",
            Restart::OtherCost => "other-cost",
        }
    }

    /// The position in [`Restart::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl Workspace {
    /// One start by `options.method`, counting restarts in `stats`.
    pub(crate) fn attempt_by_method(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
        stats: &mut SolveStats,
    ) -> Attempt {
        match options.method {
            Method::FullPath => self.attempt(problem, init, options),
            Method::Reduced => match init.first() {
                Some(&q) if init.len() == problem.len() => solve_reduced(problem, q, options),
                _ => self.attempt(problem, init, options),
            },
            Method::Auto => {
                let a = self.attempt(problem, init, options);
                let restart = matches!(a.result, Err(r) if r != RejectReason::InvalidStart);
                if !restart || problem.is_empty() {
                    return a;
                }
                // Levenberg-Marquardt from the same start, then the walk
                // from the start's first vertex and from where Newton and
                // Levenberg-Marquardt left it (pulled back into its
                // triangle).
                let mut iterations = a.iterations;
                let mut rescued = |b: Attempt, by: Restart, stats: &mut SolveStats| {
                    stats.restarts += 1;
                    iterations += b.iterations;
                    b.result.is_ok().then(|| {
                        stats.restarted += 1;
                        stats.rescued[by.index()] += 1;
                        Attempt { iterations, ..b }
                    })
                };
                let lm = solve_lm(problem, init, options);
                let end = |a: &Attempt, i: usize| {
                    a.uv.get(i)
                        .copied()
                        .filter(|q| q.iter().all(|c| c.is_finite()))
                        .map(into_triangle)
                };
                let last = problem.len() - 1;
                let forward = [Some(init[0]), end(&a, 0), end(&lm, 0)];
                let back = [Some(init[last]), end(&a, last), end(&lm, last)];
                if let Some(b) = rescued(lm, Restart::LevenbergMarquardt, stats) {
                    return b;
                }
                // The walk from the first vertex, then back from the last
                // (on the reversed chain, made once).
                for (reversed, starts) in [(None, forward), (Some(problem.reversed()), back)] {
                    let first = starts[0];
                    let starts = starts
                        .into_iter()
                        .flatten()
                        .map(|q| (q, Restart::Walk))
                        .chain(SPREAD.map(|q| (q, Restart::WalkSpread)));
                    for (n, (q, by)) in starts.enumerate() {
                        if n > 0 && Some(q) == first {
                            continue;
                        }
                        let (b, by) = match &reversed {
                            None => (solve_reduced(problem, q, options), by),
                            Some(r) => (
                                solve_reduced_back(problem, r, q, options),
                                Restart::WalkBack,
                            ),
                        };
                        if let Some(b) = rescued(b, by, stats) {
                            return b;
                        }
                    }
                }
                // Last, the other cost from the start (its roots differ:
                // near grazing incidence one cost's basin holds the start
                // where the other's does not).
                let other = SolveOptions {
                    cost: match options.cost {
                        Cost::NormalizationFree => Cost::PathCuts,
                        Cost::PathCuts => Cost::NormalizationFree,
                    },
                    ..*options
                };
                let b = self.attempt(problem, init, &other);
                if let Some(b) = rescued(b, Restart::OtherCost, stats) {
                    return b;
                }
                Attempt { iterations, ..a }
            }
        }
    }
}

/// Further first-vertex starts of the walk, spread over the triangle
/// (barycentrics `(u, v)`): one towards each corner, at weight 0.6, a
/// fixed pattern so renders stay deterministic. Only starts that every other restart lost come here.
pub const SPREAD: [[Float; 2]; 3] = [[0.6, 0.2], [0.2, 0.6], [0.2, 0.2]];

/// The closest point of the triangle to barycentrics `q` (in barycentric
/// coordinates, near enough for a start).
fn into_triangle(q: [Float; 2]) -> [Float; 2] {
    let (mut u, mut v) = (q[0].max(0.0), q[1].max(0.0));
    let s = u + v;
    if s > 1.0 {
        u /= s;
        v /= s;
    }
    [u, v]
}
