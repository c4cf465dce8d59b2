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
use crate::math::{Float, Vec3};
use crate::scene::Interaction;

/// Why a start gave no accepted solution (a closed set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RejectReason {
    /// The start had the wrong length or a non-finite value.
    InvalidStart,
    /// The iteration limit was reached.
    IterationLimit,
    /// The cost stalled: it did not halve over [`super::newton::STALL_TRIALS`]
    /// trial steps, far from a root.
    Stalled,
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
    /// The scattered direction points away from the next vertex. (With the
    /// exact scattering formulas this implies a shading-side failure, which
    /// is checked first; kept as a guard.)
    AntiParallel,
    /// Converged to a point where the angular residual is too large.
    ResidualTooLarge,
    /// The same solution as one found from an earlier start (only from
    /// [`super::solve`]).
    Duplicate,
}

impl RejectReason {
    /// Every reason, in counter order.
    pub const ALL: [RejectReason; 13] = [
        RejectReason::InvalidStart,
        RejectReason::IterationLimit,
        RejectReason::Stalled,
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
            RejectReason::Stalled => "stalled",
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
    /// Restarts of starts that ended rejected, for any reason but an
    /// invalid start ([`super::Method::Auto`]: Levenberg-Marquardt, then
    /// the walks), one count per restart.
    pub restarts: u64,
    /// Starts a restart turned into an accepted solution.
    pub restarted: u64,
    /// Of those, by the restart that did it, indexed like
    /// [`super::method::Restart::ALL`] (they add up to `restarted`).
    pub rescued: [u64; super::method::Restart::ALL.len()],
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
        self.restarts += other.restarts;
        self.restarted += other.restarted;
        for (a, b) in self.rescued.iter_mut().zip(&other.rescued) {
            *a += b;
        }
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

/// The largest sine of the angle between the scattered direction and the
/// next segment over all vertices at `uv` (infinite at total internal
/// reflection or a degenerate segment); `points` is scratch.
pub(crate) fn angular_residual(
    problem: &Problem,
    uv: &[[Float; 2]],
    points: &mut Vec<Vec3>,
) -> Float {
    problem.points_into(uv, points);
    let mut worst: Float = 0.0;
    for (i, vx) in problem.vertices.iter().enumerate() {
        let x = points[i];
        let wi = problem.path_point(points, i) - x;
        let wo = problem.path_point(points, i + 2) - x;
        let n = vx.shading_normal(uv[i][0], uv[i][1]);
        let Some(ws) = scattered_direction(vx.kind, vx.eta, &wi, &n, &vx.geometric_normal()) else {
            return Float::INFINITY;
        };
        let sine = ws.cross(&wo).norm() / (ws.norm() * wo.norm());
        if sine.is_nan() {
            return Float::INFINITY;
        }
        worst = worst.max(sine);
    }
    worst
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::solve::chain::SpecularVertex;

    fn flat(kind: Interaction, n: Vec3) -> SpecularVertex {
        let p = [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(2.0, -1.0, 0.0),
            Vec3::new(-1.0, 2.0, 0.0),
        ];
        SpecularVertex::new(kind, 1.5, p, [n; 3])
    }

    /// The checks at the centroid (the origin) between `start` and `end`.
    fn reason(
        v: SpecularVertex,
        start: Vec3,
        end: Vec3,
        uv: [Float; 2],
    ) -> Result<(), RejectReason> {
        let p = Problem::new(start, end, vec![v]);
        let mut a = Attempt {
            uv: vec![uv],
            iterations: 0,
            residual: Float::INFINITY,
            vertex: None,
            result: Ok(()),
        };
        check(&p, &SolveOptions::default(), &mut a);
        a.result
    }

    #[test]
    fn each_condition_is_detected() {
        let up = Vec3::new(0.0, 0.0, 1.0);
        let c = [1.0 / 3.0, 1.0 / 3.0];
        let refr = flat(Interaction::Refract, up);
        // Leaving the glass at sin = 0.986 > 1/1.5.
        let tir = reason(
            refr,
            Vec3::new(-3.0, 0.0, -0.5),
            Vec3::new(0.0, 0.0, 1.0),
            c,
        );
        assert_eq!(tir, Err(RejectReason::TotalInternalReflection));
        // Normal incidence straight through: accepted.
        assert_eq!(reason(refr, up, -up, c), Ok(()));
        // Both ends above a refracting surface.
        let same = reason(refr, up, Vec3::new(1.0, 0.0, 1.0), c);
        assert_eq!(same, Err(RejectReason::WrongSideGeometric));
        // A mirror whose shading normal is tilted so far that the receiver,
        // above the geometric plane, lies behind the shading plane.
        let tilted = flat(Interaction::Reflect, Vec3::new(1.0, 0.0, 0.2));
        let behind = reason(
            tilted,
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.36, 0.0, 0.56),
            c,
        );
        assert_eq!(behind, Err(RejectReason::WrongSideShading));
        // Outside the triangle, and a degenerate segment.
        let mirror = flat(Interaction::Reflect, up);
        let out = reason(mirror, up, up, [1.2, 0.1]);
        assert_eq!(out, Err(RejectReason::OutsideTriangle));
        let degenerate = reason(mirror, Vec3::zeros(), up, c);
        assert_eq!(degenerate, Err(RejectReason::DegenerateSegment));
        // A correct mirror path with a wrong receiver: residual too large.
        let off = reason(
            mirror,
            Vec3::new(-1.0, 0.0, 1.0),
            Vec3::new(1.0, 0.3, 1.0),
            c,
        );
        assert_eq!(off, Err(RejectReason::ResidualTooLarge));
    }

    #[test]
    fn stats_count_by_reason() {
        let mut s = SolveStats::default();
        s.reject(RejectReason::Diverged);
        s.reject(RejectReason::Diverged);
        s.reject(RejectReason::Duplicate);
        let mut t = SolveStats::default();
        t.merge(&s);
        t.merge(&s);
        assert_eq!(t.rejected(RejectReason::Diverged), 4);
        assert_eq!(t.total_rejected(), 6);
        for (i, r) in RejectReason::ALL.iter().enumerate() {
            assert_eq!(r.index(), i);
        }
    }
}
