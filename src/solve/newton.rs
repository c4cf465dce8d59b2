//! Gauss-Newton iterations on the barycentrics of one tuple (the talk,
//! "Newton-Raphson"), `dq = -lstsq(J, C)`, with the backtracking of Manifold
//! Exploration's walk (Jakob and Marschner 2012, Alg. "WalkManifold"): halve
//! the step while `|C|^2` does not decrease, double it back (up to 1) after
//! a success.

use super::accept::{Attempt, RejectReason, SolveStats, angular_residual, check};
use super::chain::Problem;
use super::cost::Cost;
use super::jacobian::{BlockTridiagonal, residuals, residuals_and_jacobian};
use super::lstsq::{LeastSquares, LstsqWorkspace};
use super::method::Method;
use crate::math::{Float, Vec3};

/// Settings of the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// The cost driven to zero.
    pub cost: Cost,
    /// The least-squares method of each step.
    pub solver: LeastSquares,
    /// The solver of each start: full-path Newton, the walk from the first
    /// vertex, or both ([`Method`]).
    pub method: Method,
    /// Trial steps allowed (each cost evaluation after a linear solve counts;
    /// the original Path Cuts stopped after 5).
    pub max_iterations: u32,
    /// Convergence: a step moving no vertex more than
    /// `tolerance * length_scale` (relative), or an angular residual (see
    /// [`Solution::residual`]) below `tolerance`.
    pub tolerance: Float,
    /// The scene's size (scene units), e.g. [`Problem::extent`].
    pub length_scale: Float,
    /// Acceptance: the largest sine of the angle between the physically
    /// scattered direction and the next segment (dimensionless).
    pub max_residual: Float,
    /// Acceptance: barycentrics may leave the triangle by this much.
    pub barycentric_tolerance: Float,
    /// Abort when some `|u|` or `|v|` exceeds this.
    pub divergence_limit: Float,
    /// End a start whose cost has not halved over this many trial steps
    /// ([`RejectReason::Stalled`]; 0: never): the restarts then take over.
    pub stall_trials: u32,
    /// Starts per tuple: the `n(n+1)/2` points of a barycentric grid
    /// (1: the centroid `(1/3, 1/3)` only).
    pub seed_grid: u32,
    /// Two solutions are the same when every vertex moved less than this
    /// times its triangle's size.
    pub dedup_tolerance: Float,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            cost: Cost::NormalizationFree,
            solver: LeastSquares::Auto,
            method: Method::Auto,
            max_iterations: 50,
            tolerance: 1e-11,
            length_scale: 1.0,
            max_residual: 1e-9,
            barycentric_tolerance: 1e-9,
            divergence_limit: 10.0,
            stall_trials: STALL_TRIALS,
            seed_grid: 1,
            dedup_tolerance: 1e-6,
        }
    }
}

/// An accepted specular path.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Barycentrics `[u, v]` per vertex.
    pub uv: Vec<[Float; 2]>,
    /// Vertex positions (scene units).
    pub points: Vec<Vec3>,
    /// Trial steps taken.
    pub iterations: u32,
    /// The largest sine of the angle between the scattered direction and the
    /// next segment (dimensionless), whichever cost was solved.
    pub residual: Float,
}

/// Reusable buffers of the solver: one per thread, no allocation per Newton
/// step for the banded solver (the dense ones allocate inside nalgebra).
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    q: Vec<[Float; 2]>,
    trial: Vec<[Float; 2]>,
    c: Vec<Float>,
    c_trial: Vec<Float>,
    dq: Vec<Float>,
    points: Vec<Vec3>,
    floor: Vec<Float>,
    jac: BlockTridiagonal,
    jac_trial: BlockTridiagonal,
    lstsq: LstsqWorkspace,
}

impl Workspace {
    /// An empty workspace (buffers grow on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// One start from `init` (one `[u, v]` per vertex) by
    /// `options.method`, then acceptance.
    pub fn solve_from(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
    ) -> Result<Solution, RejectReason> {
        let a = self.attempt_by_method(problem, init, options, &mut SolveStats::default());
        a.result.map(|()| Solution {
            points: problem.points(&a.uv),
            uv: a.uv,
            iterations: a.iterations,
            residual: a.residual,
        })
    }

    /// The whole record of one start (also for rejections).
    pub(crate) fn attempt(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
    ) -> Attempt {
        let (iterations, result) = self.iterate(problem, init, options);
        let mut a = Attempt {
            uv: self.q.clone(),
            iterations,
            residual: Float::INFINITY,
            vertex: None,
            result,
        };
        if a.result.is_ok() {
            check(problem, options, &mut a);
        }
        a
    }

    /// The Newton loop; leaves the last point in `self.q`.
    fn iterate(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
    ) -> (u32, Result<(), RejectReason>) {
        let mut f = match self.begin(problem, init, options) {
            Ok(f) => f,
            Err(ended) => return ended,
        };
        let cost = options.cost;
        let step_tol = options.tolerance * options.length_scale;
        let mut beta: Float = 1.0;
        let mut it = 0;
        let mut need_step = true;
        // The closed-form Jacobian costs about two residual evaluations, so
        // the normalization-free cost evaluates it with every trial's
        // residuals: an accepted trial (most of them) has its next
        // Jacobian ready.
        let fused = cost == Cost::NormalizationFree;
        let mut have_jacobian = false;
        let mut left_domain = false;
        let (mut window_start, mut window_f) = (0, f);
        while it < options.max_iterations {
            // A cost that has not halved over the last window of trials
            // creeps towards a local minimum that is no root (or is lost in
            // backtracking): the start ends, and the restarts take over.
            if options.stall_trials > 0 && it >= window_start + options.stall_trials {
                if f > STALL_FACTOR * window_f {
                    return (it, Err(RejectReason::Stalled));
                }
                (window_start, window_f) = (it, f);
            }
            if need_step {
                if !self.step(problem, options, have_jacobian) {
                    return (it, Err(RejectReason::Singular));
                }
                need_step = false;
            }
            it += 1;
            let moved = self.take_trial(problem, beta);
            // A trial leaving the domain fails like one that does not descend;
            // the step is cut back to inside the domain at once.
            let outside = self
                .trial
                .iter()
                .flatten()
                .map(|t| t.abs() / options.divergence_limit)
                .fold(0.0, Float::max);
            if outside.is_nan() || outside > 1.0 {
                left_domain = true;
                beta *= if outside.is_finite() {
                    0.5 / outside
                } else {
                    0.5
                };
                continue;
            }
            left_domain = false;
            // Near the root (quadratic convergence) a trial is most often
            // the last: its residuals alone, and its Jacobian only if the
            // angular residual below says that it is not.
            let near = moved <= 1e-4 * options.length_scale;
            let with_jacobian = fused && !near;
            let f_new = self.trial_cost(problem, cost, with_jacobian);
            if moved <= step_tol && f_new.is_finite() {
                // Converged: the step no longer moves any vertex.
                if f_new <= f {
                    std::mem::swap(&mut self.q, &mut self.trial);
                }
                return (it, Ok(()));
            }
            if f_new < f {
                std::mem::swap(&mut self.q, &mut self.trial);
                std::mem::swap(&mut self.c, &mut self.c_trial);
                if with_jacobian {
                    std::mem::swap(&mut self.jac, &mut self.jac_trial);
                }
                f = f_new;
                beta = (2.0 * beta).min(1.0);
                need_step = true;
                have_jacobian = with_jacobian;
                // Near the root, the angular residual saves the last
                // Jacobian when it is already below tolerance.
                if f == 0.0
                    || (near
                        && angular_residual(problem, &self.q, &mut self.points)
                            <= options.tolerance)
                {
                    return (it, Ok(()));
                }
            } else {
                beta *= 0.5;
            }
        }
        let reason = if left_domain {
            RejectReason::Diverged
        } else {
            RejectReason::IterationLimit
        };
        (it, Err(reason))
    }

    /// The start: `self.q` set to `init`, the buffers sized, the cost at
    /// the start and the segments' collapse floor. `Err` with how the
    /// start ends at once (an invalid start, a degenerate segment, no
    /// vertices or a root already).
    fn begin(
        &mut self,
        problem: &Problem,
        init: &[[Float; 2]],
        options: &SolveOptions,
    ) -> Result<Float, (u32, Result<(), RejectReason>)> {
        let k = problem.len();
        self.q.clear();
        self.q.extend_from_slice(init);
        if init.len() != k || init.iter().flatten().any(|c| !c.is_finite()) {
            return Err((0, Err(RejectReason::InvalidStart)));
        }
        if k == 0 {
            return Err((0, Ok(())));
        }
        self.c.resize(3 * k, 0.0);
        self.c_trial.resize(3 * k, 0.0);
        self.dq.resize(2 * k, 0.0);
        let f = residuals(
            problem,
            &self.q,
            options.cost,
            &mut self.points,
            &mut self.c,
        );
        if !f.is_finite() {
            return Err((0, Err(RejectReason::DegenerateSegment)));
        }
        // The guard against the normalization-free cost's degenerate roots:
        // no segment may shrink below COLLAPSE of its length at the start.
        // (Squared lengths: no square root per segment and trial.)
        self.floor.clear();
        self.floor.extend(
            (0..=k).map(|j| COLLAPSE * COLLAPSE * segment_squared(problem, &self.points, j)),
        );
        if f == 0.0 {
            return Err((0, Ok(())));
        }
        Ok(f)
    }

    /// The Gauss-Newton step `dq` at `self.q` (its Jacobian evaluated
    /// unless `have_jacobian`): `false` if even SVD's minimum-norm step,
    /// the fallback of a rank-deficient one, fails.
    #[inline]
    fn step(&mut self, problem: &Problem, options: &SolveOptions, have_jacobian: bool) -> bool {
        if !have_jacobian {
            residuals_and_jacobian(problem, &self.q, options.cost, &mut self.jac, &mut self.c);
        }
        let ok = |s: LeastSquares, ws: &mut Self| {
            s.solve(&ws.jac, &ws.c, &mut ws.dq, &mut ws.lstsq).is_ok()
                && ws.dq.iter().all(|d| d.is_finite())
        };
        ok(options.solver, self)
            || (options.solver.resolve(problem.len()) != LeastSquares::Svd
                && ok(LeastSquares::Svd, self))
    }

    /// The trial point `q - beta dq` into `self.trial`; the farthest any
    /// vertex moves (scene units).
    #[inline]
    fn take_trial(&mut self, problem: &Problem, beta: Float) -> Float {
        self.trial.clear();
        let mut moved2: Float = 0.0;
        for (i, (q, vx)) in self.q.iter().zip(&problem.vertices).enumerate() {
            let (du, dv) = (-beta * self.dq[2 * i], -beta * self.dq[2 * i + 1]);
            self.trial.push([q[0] + du, q[1] + dv]);
            let dx = (vx.p[1] - vx.p[0]) * du + (vx.p[2] - vx.p[0]) * dv;
            moved2 = moved2.max(dx.norm_squared());
        }
        moved2.sqrt()
    }

    /// The cost at the trial point (its Jacobian too, into
    /// `self.jac_trial`, if `with_jacobian`): NaN where not finite,
    /// infinite where a segment collapsed below its floor.
    #[inline]
    fn trial_cost(&mut self, problem: &Problem, cost: Cost, with_jacobian: bool) -> Float {
        let f = if with_jacobian {
            residuals_and_jacobian(
                problem,
                &self.trial,
                cost,
                &mut self.jac_trial,
                &mut self.c_trial,
            );
            problem.points_into(&self.trial, &mut self.points);
            let f: Float = self.c_trial.iter().map(|r| r * r).sum();
            if f.is_finite() { f } else { Float::NAN }
        } else {
            residuals(
                problem,
                &self.trial,
                cost,
                &mut self.points,
                &mut self.c_trial,
            )
        };
        let collapsed =
            (0..=problem.len()).any(|j| segment_squared(problem, &self.points, j) < self.floor[j]);
        if collapsed { Float::INFINITY } else { f }
    }
}

/// Trial steps over which the cost must fall by [`STALL_FACTOR`], or the
/// start ends as [`RejectReason::Stalled`] (the default of
/// [`SolveOptions::stall_trials`], chosen on the hard chains of the tuning
/// seeds: 4 of the 416 full-path starts from the centroid that stall there
/// would have reached a root later, and with the restarts the default
/// finds as many traced paths as without the rule; `tests/solve_hard.rs`).
pub const STALL_TRIALS: u32 = 12;

/// The share of the cost that must be left after [`STALL_TRIALS`] trials.
const STALL_FACTOR: Float = 0.5;

/// A trial step may not shrink a segment of the path below this share of
/// its length at the start: where two consecutive vertices meet,
/// `w_t x (x_{i+1} - x_i)` vanishes with the segment, a root of the
/// normalization-free cost that is no path.
pub(super) const COLLAPSE: Float = 1e-3;

/// The length of segment `j` (`0..=k`) of the path through `points`.
pub(super) fn segment(problem: &Problem, points: &[Vec3], j: usize) -> Float {
    segment_squared(problem, points, j).sqrt()
}

/// The squared length of segment `j` of the path through `points`.
fn segment_squared(problem: &Problem, points: &[Vec3], j: usize) -> Float {
    (problem.path_point(points, j + 1) - problem.path_point(points, j)).norm_squared()
}

/// [`Workspace::solve_from`] with a temporary workspace.
pub fn solve_from(
    problem: &Problem,
    init: &[[Float; 2]],
    options: &SolveOptions,
) -> Result<Solution, RejectReason> {
    Workspace::new().solve_from(problem, init, options)
}
