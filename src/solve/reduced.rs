//! Variable reduction (the talk's open problem 2): a specular path is fixed
//! by its first vertex. From the light through the first vertex at
//! barycentrics `q = (u, v)` the chain is traced forward, triangle plane by
//! triangle plane, with the law of reflection or Snell's law at the
//! interpolated normal; what is left is the miss at the end,
//!
//! `m(q) = d_k x (x_end - x_k)`,
//!
//! the receiver's offset from the last ray `d_k` (unit; scene units, not
//! the sine of the angle, which saturates when the receiver is close): 3
//! residuals (of rank 2) in 2 unknowns for any chain length. Newton runs on `m` (Gauss-Newton on the 3 x 2 Jacobian by
//! forward-mode automatic differentiation, `DualSVec64<2>`), a manifold
//! walk after Jakob and Marschner (2012, "Manifold exploration", Sec. 4):
//! every iterate is a true specular path up to its last segment.
//!
//! Where a trial's trace meets total internal reflection or a plane it
//! cannot reach (parallel, or behind the ray), the step is halved: TIR is
//! handled, not assumed away. Between the triangles' planes a vertex may
//! leave its triangle while the walk is under way; acceptance
//! ([`super::accept`]) judges the final path as it judges the full-path
//! solver's.
//!
//! Written by hand: no crate traces a specular chain through given
//! triangles.

use nalgebra::{Matrix2, Vector2, Vector3};
use num_dual::{Derivative, DualSVec64};

use super::accept::{Attempt, RejectReason, check};
use super::chain::Problem;
use super::newton::SolveOptions;
use crate::math::{Float, Vec3};
use crate::scene::Interaction;

type D2 = DualSVec64<2>;

/// Where a trace could not go on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Blocked {
    /// Snell's law has no transmitted direction at this vertex.
    Tir,
    /// The ray cannot reach this vertex's plane (parallel, behind, or past
    /// the divergence limit).
    Unreachable,
}

fn lift(v: &Vec3) -> Vector3<D2> {
    v.map(D2::from_re)
}

fn re(v: &Vector3<D2>) -> Vec3 {
    v.map(|c| c.re)
}

/// Traces `problem` from its start through vertex 0 at `q` (dual in its
/// two barycentrics); writes every vertex's barycentrics (in its
/// triangle's plane) into `uv` and returns the miss `m`.
fn trace(
    problem: &Problem,
    q: [D2; 2],
    limit: Float,
    uv: &mut Vec<[Float; 2]>,
) -> Result<Vector3<D2>, (usize, Blocked)> {
    uv.clear();
    let first = &problem.vertices[0];
    let [p0, p1, p2] = first.p.map(|p| lift(&p));
    let mut x = p0 + (p1 - p0) * q[0] + (p2 - p0) * q[1];
    let mut d = x - lift(&problem.start);
    let mut bary = q;
    for (i, vx) in problem.vertices.iter().enumerate() {
        if i > 0 {
            // The ray from x along d meets the plane of triangle i.
            let (e1, e2) = (vx.p[1] - vx.p[0], vx.p[2] - vx.p[0]);
            let ng = e1.cross(&e2);
            let (ngd, p0) = (lift(&ng), lift(&vx.p[0]));
            let cos = ngd.dot(&d);
            let t = ngd.dot(&(p0 - x)) / cos;
            if !(t.re > 0.0 && t.re.is_finite()) {
                return Err((i, Blocked::Unreachable));
            }
            x += d * t;
            let r = x - p0;
            let n2 = ng.norm_squared();
            let u = r.cross(&lift(&e2)).dot(&ngd) / n2;
            let v = lift(&e1).cross(&r).dot(&ngd) / n2;
            if !(u.re.abs() <= limit && v.re.abs() <= limit) {
                return Err((i, Blocked::Unreachable));
            }
            bary = [u, v];
        }
        uv.push([bary[0].re, bary[1].re]);
        let (u, v) = (bary[0], bary[1]);
        let w = D2::from_re(1.0) - u - v;
        let n = lift(&vx.n[0]) * w + lift(&vx.n[1]) * u + lift(&vx.n[2]) * v;
        let wi = -d;
        d = match vx.kind {
            Interaction::Reflect => n * (wi.dot(&n) * 2.0) - wi * n.dot(&n),
            Interaction::Refract => {
                let outside = re(&wi).dot(&vx.geometric_normal()) > 0.0;
                let (nn, eta) = if outside {
                    (n, vx.eta)
                } else {
                    (-n, 1.0 / vx.eta)
                };
                let c = wi.dot(&nn);
                let n2 = nn.dot(&nn);
                let arg = wi.dot(&wi) * n2 * (eta * eta - 1.0) + c * c;
                if arg.re < 0.0 {
                    return Err((i, Blocked::Tir));
                }
                nn * (c - nalgebra::ComplexField::sqrt(arg)) - wi * n2
            }
        };
        d /= d.norm();
    }
    let e = lift(&problem.end) - x;
    Ok(d.cross(&e))
}

/// The miss and its 3 x 2 Jacobian at `q`.
fn miss(
    problem: &Problem,
    q: [Float; 2],
    limit: Float,
    uv: &mut Vec<[Float; 2]>,
) -> Result<(Vec3, nalgebra::Matrix3x2<Float>), (usize, Blocked)> {
    let seed = |c: Float, s: usize| {
        let mut e = nalgebra::SVector::<Float, 2>::zeros();
        e[s] = 1.0;
        D2::new(c, Derivative::some(e))
    };
    let m = trace(problem, [seed(q[0], 0), seed(q[1], 1)], limit, uv)?;
    let mut j = nalgebra::Matrix3x2::zeros();
    for r in 0..3 {
        if let Some(e) = m[r].eps.0 {
            j[(r, 0)] = e[0];
            j[(r, 1)] = e[1];
        }
    }
    Ok((re(&m), j))
}

/// Solves `problem` by the walk from the first vertex at `init` (its
/// `[u, v]`); the other vertices follow from the trace. The attempt's
/// barycentrics are the last traced path's, judged by the same
/// acceptance as the full-path solver's.
pub(crate) fn solve_reduced(
    problem: &Problem,
    init: [Float; 2],
    options: &SolveOptions,
) -> Attempt {
    let k = problem.len();
    let mut a = Attempt {
        uv: Vec::new(),
        iterations: 0,
        residual: Float::INFINITY,
        vertex: None,
        result: Err(RejectReason::InvalidStart),
    };
    if k == 0 || !init.iter().all(|c| c.is_finite()) {
        return a;
    }
    let limit = options.divergence_limit;
    let mut uv = Vec::with_capacity(k);
    let mut q = init;
    let (mut m, mut j) = match miss(problem, q, limit, &mut uv) {
        Ok(mj) => mj,
        Err((i, b)) => {
            a.uv = uv;
            a.vertex = Some(i);
            a.result = Err(blocked_reason(b));
            return a;
        }
    };
    let mut best_uv = uv.clone();
    let mut f = m.norm_squared();
    let mut beta: Float = 1.0;
    let size = problem.vertices[0].size().max(1e-300);
    let step_tol = options.tolerance * options.length_scale / size;
    a.result = Err(RejectReason::IterationLimit);
    while a.iterations < options.max_iterations {
        if f.sqrt() <= options.tolerance * 1e-2 * options.length_scale {
            a.result = Ok(());
            break;
        }
        // The Gauss-Newton step of the 3 x 2 system, by its normal equations.
        let jt = j.transpose();
        let g: Vector2<Float> = jt * Vector3::new(m.x, m.y, m.z);
        let h: Matrix2<Float> = jt * j;
        let Some(step) = h.lu().solve(&(-g)) else {
            a.result = Err(RejectReason::Singular);
            break;
        };
        if !(step.x.is_finite() && step.y.is_finite()) {
            a.result = Err(RejectReason::Singular);
            break;
        }
        a.iterations += 1;
        let trial = [q[0] + beta * step.x, q[1] + beta * step.y];
        let moved = beta * step.norm();
        match miss(problem, trial, limit, &mut uv) {
            Ok((m2, j2)) if m2.norm_squared() < f => {
                q = trial;
                (m, j) = (m2, j2);
                f = m.norm_squared();
                best_uv.clone_from(&uv);
                beta = (2.0 * beta).min(1.0);
                if moved <= step_tol {
                    a.result = Ok(());
                    break;
                }
            }
            // Not better, total internal reflection or an unreachable
            // plane: step back and shrink.
            _ => {
                beta *= 0.5;
                if beta * step.norm() <= step_tol {
                    a.result = Ok(());
                    break;
                }
            }
        }
    }
    a.uv = best_uv;
    if a.result.is_ok() {
        check(problem, options, &mut a);
    }
    a
}

/// Solves `problem` by the walk from its last vertex at `init` (its
/// `[u, v]`): [`solve_reduced`] on `reversed`, its [`Problem::reversed`]
/// chain (made once by the caller for all its starts), traced from the
/// receiver, its path judged on `problem` itself. Where the
/// forward trace leaves a face close to the critical angle, its exit
/// direction turns fast with the first vertex and the forward walk's
/// basin is a few hundredths of the triangle wide; the reversed trace
/// enters that face near grazing, where the refracted direction turns
/// slowly and no total internal reflection can occur.
pub(crate) fn solve_reduced_back(
    problem: &Problem,
    reversed: &Problem,
    init: [Float; 2],
    options: &SolveOptions,
) -> Attempt {
    let k = problem.len();
    let mut a = solve_reduced(reversed, init, options);
    a.uv.reverse();
    a.vertex = a.vertex.map(|i| k.saturating_sub(1 + i));
    if a.result.is_ok() && a.uv.len() == k {
        check(problem, options, &mut a);
    }
    a
}

fn blocked_reason(b: Blocked) -> RejectReason {
    match b {
        Blocked::Tir => RejectReason::TotalInternalReflection,
        Blocked::Unreachable => RejectReason::Diverged,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testing::{Rng, curved_chain, plates};

    /// The walk `walk` (from the options of a walk on `p`, lengths in
    /// units of its extent) succeeds and puts every vertex of `p` where the
    /// forward trace put it (`truth`).
    fn assert_finds_traced(
        p: &Problem,
        truth: &[[Float; 2]],
        walk: impl FnOnce(&SolveOptions) -> Attempt,
    ) {
        let o = SolveOptions {
            length_scale: p.extent(),
            ..SolveOptions::default()
        };
        let a = walk(&o);
        assert_eq!(a.result, Ok(()), "{:?}", a.vertex);
        let (got, want) = (p.points(&a.uv), p.points(truth));
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).norm() < 1e-8, "{g} vs {w}");
        }
    }

    /// The walk from the first vertex's centroid finds the traced path of
    /// the talk's 30 plates, every vertex where the forward trace put it.
    #[test]
    fn the_walk_finds_traced_plate_paths() {
        let stack = plates(7);
        let problems = stack.random_problems(3, 50);
        for (p, truth) in &problems {
            assert_finds_traced(p, truth, |o| solve_reduced(p, [1.0 / 3.0, 1.0 / 3.0], o));
        }
    }

    /// The walk from the last vertex, started 0.02 (in barycentrics) off
    /// its traced point, finds the traced plate paths, every vertex where
    /// the forward trace put it. (From the last triangle's centroid the
    /// ray back from the receiver may miss the stack: the receivers lie
    /// wherever the forward traces ended.)
    #[test]
    fn the_walk_back_finds_traced_plate_paths() {
        let stack = plates(8);
        for (p, truth) in &stack.random_problems(3, 50) {
            let last = truth[p.len() - 1];
            assert_finds_traced(p, truth, |o| {
                solve_reduced_back(p, &p.reversed(), [last[0] + 0.02, last[1] - 0.02], o)
            });
        }
    }

    /// The trace's Jacobian agrees with central finite differences of the
    /// miss.
    #[test]
    fn the_miss_jacobian_matches_finite_differences() {
        let mut rng = Rng::new(5);
        let kinds = [
            Interaction::Refract,
            Interaction::Reflect,
            Interaction::Refract,
        ];
        let mut checked = 0;
        while checked < 20 {
            let Some((p, truth)) = curved_chain(&mut rng, &kinds) else {
                continue;
            };
            let q = [truth[0][0] + 0.01, truth[0][1] - 0.01];
            let mut uv = Vec::new();
            let Ok((_, j)) = miss(&p, q, 10.0, &mut uv) else {
                continue;
            };
            let h = 1e-6;
            for c in 0..2 {
                let (mut a, mut b) = (q, q);
                a[c] += h;
                b[c] -= h;
                let (ma, _) = miss(&p, a, 10.0, &mut uv).unwrap();
                let (mb, _) = miss(&p, b, 10.0, &mut uv).unwrap();
                let fd = (ma - mb) / (2.0 * h);
                for r in 0..3 {
                    assert!(
                        (fd[r] - j[(r, c)]).abs() < 1e-5 * (1.0 + fd[r].abs()),
                        "d m_{r} / d q_{c}: {} vs {}",
                        j[(r, c)],
                        fd[r]
                    );
                }
            }
            checked += 1;
        }
    }
}
