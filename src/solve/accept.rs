//! Acceptance of a converged point, and the bookkeeping of rejections.
//!
//! A zero of the cost is not yet a specular path (field notes, "Pitfalls"):
//! the barycentrics must lie in their triangles, each pair of directions must
//! lie on the right sides of both the shading and the geometric normal
//! (reflection: the same side; refraction: opposite sides), a refraction must
//! not be totally internally reflected, and the scattered direction must be
//! parallel, not anti-parallel, to the next segment (the cross-product cost
//! vanishes for both).

use super::chain::Problem;
use super::cost::scattered_direction;
use super::newton::SolveOptions;
use crate::math::Float;
use crate::scene::Interaction;

/// Why a start gave no accepted solution (a closed set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RejectReason {
    /// The start had the wrong length or a non-finite value.
    InvalidStart,
    /// The iteration limit was reached.
    IterationLimit,
    /// Some `|u|` or `|v|` left the divergence limit.
    Diverged,
    /// The least-squares system was rank deficient.
    Singular,
    /// Two consecutive path points coincide (or a residual was not finite).
    DegenerateSegment,
    /// A vertex's barycentrics lie outside its triangle.
    OutsideTriangle,
    /// The directions lie on the wrong sides of the geometric normal.
    WrongSideGeometric,
    /// The directions lie on the wrong sides of the shading normal.
    WrongSideShading,
    /// Snell's law has no transmitted direction.
    TotalInternalReflection,
    /// The scattered direction points away from the next vertex.
    AntiParallel,
    /// Converged to a point where the angular residual is too large.
    ResidualTooLarge,
    /// The same solution as one found from an earlier start (only from
    /// [`super::solve`]).
    Duplicate,
}

impl RejectReason {
    /// Every reason, in counter order.
    pub const ALL: [RejectReason; 12] = [
        RejectReason::InvalidStart,
        RejectReason::IterationLimit,
        RejectReason::Diverged,
        RejectReason::Singular,
        RejectReason::DegenerateSegment,
        RejectReason::OutsideTriangle,
        RejectReason::WrongSideGeometric,
        RejectReason::WrongSideShading,
        RejectReason::TotalInternalReflection,
        RejectReason::AntiParallel,
        RejectReason::ResidualTooLarge,
        RejectReason::Duplicate,
    ];

    /// The name used in JSON and in statistics.
    pub fn name(self) -> &'static str {
        match self {
            RejectReason::InvalidStart => "invalid-start",
            RejectReason::IterationLimit => "iteration-limit",
            RejectReason::Diverged => "diverged",
            RejectReason::Singular => "singular",
            RejectReason::DegenerateSegment => "degenerate-segment",
            RejectReason::OutsideTriangle => "outside-triangle",
            RejectReason::WrongSideGeometric => "wrong-side-geometric",
            RejectReason::WrongSideShading => "wrong-side-shading",
            RejectReason::TotalInternalReflection => "total-internal-reflection",
            RejectReason::AntiParallel => "anti-parallel",
            RejectReason::ResidualTooLarge => "residual-too-large",
            RejectReason::Duplicate => "duplicate",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// Counters of one or many solves (add them up across threads with
/// [`SolveStats::merge`]).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Starts tried.
    pub starts: u64,
    /// Accepted, distinct solutions.
    pub solutions: u64,
    /// Trial steps over all starts.
    pub iterations: u64,
    /// Rejections, indexed like [`RejectReason::ALL`].
    pub rejected: [u64; RejectReason::ALL.len()],
}

impl SolveStats {
    /// Counts one rejection.
    pub fn reject(&mut self, reason: RejectReason) {
        self.rejected[reason.index()] += 1;
    }

    /// The number of rejections for `reason`.
    pub fn rejected(&self, reason: RejectReason) -> u64 {
        self.rejected[reason.index()]
    }

    /// All rejections.
    pub fn total_rejected(&self) -> u64 {
        self.rejected.iter().sum()
    }

    /// Adds `other`'s counters.
    pub fn merge(&mut self, other: &SolveStats) {
        self.starts += other.starts;
        self.solutions += other.solutions;
        self.iterations += other.iterations;
        for (a, b) in self.rejected.iter_mut().zip(&other.rejected) {
            *a += b;
        }
    }
}

/// The record of one start: where it ended and why.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Attempt {
    /// The final barycentrics.
    pub uv: Vec<[Float; 2]>,
    /// Trial steps taken.
    pub iterations: u32,
    /// The angular residual (infinite if not computed).
    pub residual: Float,
    /// The vertex (0-based) a rejection is about, where known.
    pub vertex: Option<usize>,
    /// Accepted or why not.
    pub result: Result<(), RejectReason>,
}

/// Checks a converged attempt, filling its residual; sets `result` to the
/// first failed condition (vertex by vertex, in the order of
/// [`RejectReason`]'s geometric variants).
pub(crate) fn check(problem: &Problem, options: &SolveOptions, a: &mut Attempt) {
    let points = problem.points(&a.uv);
    let tol = options.barycentric_tolerance;
    let mut worst: Float = 0.0;
    let fail = |a: &mut Attempt, i: usize, r: RejectReason| {
        if a.result.is_ok() {
            a.vertex = Some(i);
            a.result = Err(r);
        }
    };
    let min_len = 1e-12 * options.length_scale;
    for (i, vx) in problem.vertices.iter().enumerate() {
        let [u, v] = a.uv[i];
        let x = points[i];
        let wi = problem.path_point(&points, i) - x;
        let wo = problem.path_point(&points, i + 2) - x;
        if !(wi.norm() > min_len && wo.norm() > min_len) {
            fail(a, i, RejectReason::DegenerateSegment);
            continue;
        }
        if !(u >= -tol && v >= -tol && u + v <= 1.0 + tol) {
            fail(a, i, RejectReason::OutsideTriangle);
        }
        let n = vx.shading_normal(u, v);
        let ng = vx.geometric_normal();
        let same_side = |m: &crate::math::Vec3| (wi.dot(m) > 0.0) == (wo.dot(m) > 0.0);
        let want_same = vx.kind == Interaction::Reflect;
        let sides_ok = |m: &crate::math::Vec3| {
            wi.dot(m) != 0.0 && wo.dot(m) != 0.0 && same_side(m) == want_same
        };
        if !sides_ok(&ng) {
            fail(a, i, RejectReason::WrongSideGeometric);
        }
        if !sides_ok(&n) {
            fail(a, i, RejectReason::WrongSideShading);
        }
        let Some(ws) = scattered_direction(vx.kind, vx.eta, &wi, &n, &ng) else {
            fail(a, i, RejectReason::TotalInternalReflection);
            worst = Float::INFINITY;
            continue;
        };
        let (ws, wo_hat) = (ws.normalize(), wo.normalize());
        if ws.dot(&wo_hat) <= 0.0 {
            fail(a, i, RejectReason::AntiParallel);
        }
        let sine = ws.cross(&wo_hat).norm();
        worst = worst.max(if sine.is_finite() {
            sine
        } else {
            Float::INFINITY
        });
    }
    a.residual = worst;
    if a.result.is_ok() && (worst.is_nan() || worst > options.max_residual) {
        a.result = Err(RejectReason::ResidualTooLarge);
    }
}
