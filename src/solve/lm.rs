//! Levenberg-Marquardt on the whole path (Marquardt 1963; Nocedal and
//! Wright 2006, Sec. 10.3): the restart of a Gauss-Newton start that ended
//! at a rejected root or ran out of steps.
//!
//! The step solves `(J^T J + lambda diag(J^T J)) dq = -J^T C`: Gauss-Newton
//! as `lambda -> 0`, scaled gradient descent as it grows. Near total
//! internal reflection the cost's square root is clamped and `J` loses
//! rank, where a Gauss-Newton step overshoots and halving it stalls; the
//! damping shortens and turns it instead. `lambda` falls by 3 after a step
//! that lowers `|C|^2` and grows by 4 after one that does not (nor keeps
//! every segment above its floor, nor stays in the domain).
//!
//! Dense normal equations (nalgebra's Cholesky): `2k <= 60` unknowns, and
//! only restarts come here.

use nalgebra::{DMatrix, DVector};

use super::accept::{Attempt, RejectReason, angular_residual, check};
use super::chain::Problem;
use super::jacobian::{BlockTridiagonal, residuals, residuals_and_jacobian};
use super::newton::{COLLAPSE, SolveOptions, segment};
use crate::math::{Float, Vec3};

/// Damped steps allowed, as a multiple of `max_iterations`.
const STEPS: u32 = 2;

/// Levenberg-Marquardt from `init`, then acceptance.
pub(crate) fn solve_lm(problem: &Problem, init: &[[Float; 2]], options: &SolveOptions) -> Attempt {
    let k = problem.len();
    let mut a = Attempt {
        uv: init.to_vec(),
        iterations: 0,
        residual: Float::INFINITY,
        vertex: None,
        result: Err(RejectReason::InvalidStart),
    };
    if k == 0 || init.len() != k || init.iter().flatten().any(|c| !c.is_finite()) {
        return a;
    }
    let cost = options.cost;
    let (mut c, mut c_trial) = (vec![0.0; 3 * k], vec![0.0; 3 * k]);
    let mut points: Vec<Vec3> = Vec::with_capacity(k);
    let mut q = init.to_vec();
    let mut f = residuals(problem, &q, cost, &mut points, &mut c);
    if !f.is_finite() {
        a.result = Err(RejectReason::DegenerateSegment);
        return a;
    }
    let floor: Vec<Float> = (0..=k)
        .map(|j| COLLAPSE * segment(problem, &points, j))
        .collect();
    let mut jac = BlockTridiagonal::default();
    let mut dense = DMatrix::zeros(3 * k, 2 * k);
    let step_tol = options.tolerance * options.length_scale;
    let mut lambda: Float = -1.0;
    let mut fresh = true;
    let (mut h, mut g) = (DMatrix::zeros(2 * k, 2 * k), DVector::zeros(2 * k));
    a.result = Err(RejectReason::IterationLimit);
    while a.iterations < STEPS * options.max_iterations {
        if fresh {
            residuals_and_jacobian(problem, &q, cost, &mut jac, &mut c);
            jac.write_dense(&mut dense);
            h = dense.transpose() * &dense;
            g = dense.transpose() * DVector::from_column_slice(&c);
            if lambda < 0.0 {
                lambda = 1e-3 * (0..2 * k).map(|i| h[(i, i)]).fold(0.0, Float::max);
            }
            fresh = false;
        }
        a.iterations += 1;
        let mut m = h.clone();
        for i in 0..2 * k {
            m[(i, i)] += lambda * h[(i, i)].max(1e-300);
        }
        let Some(chol) = m.cholesky() else {
            lambda *= 4.0;
            continue;
        };
        let dq = chol.solve(&(-&g));
        let mut moved: Float = 0.0;
        let trial: Vec<[Float; 2]> = q
            .iter()
            .zip(&problem.vertices)
            .enumerate()
            .map(|(i, (qi, vx))| {
                let (du, dv) = (dq[2 * i], dq[2 * i + 1]);
                moved = moved.max(((vx.p[1] - vx.p[0]) * du + (vx.p[2] - vx.p[0]) * dv).norm());
                [qi[0] + du, qi[1] + dv]
            })
            .collect();
        let inside = trial
            .iter()
            .flatten()
            .all(|t| t.abs() <= options.divergence_limit);
        let mut f_new = if inside {
            residuals(problem, &trial, cost, &mut points, &mut c_trial)
        } else {
            Float::INFINITY
        };
        if inside && (0..=k).any(|j| segment(problem, &points, j) < floor[j]) {
            f_new = Float::INFINITY;
        }
        if f_new.is_finite() && f_new < f {
            q = trial;
            f = f_new;
            lambda = (lambda / 3.0).max(1e-300);
            fresh = true;
            if f == 0.0
                || moved <= step_tol
                || angular_residual(problem, &q, &mut points) <= options.tolerance
            {
                a.result = Ok(());
                break;
            }
        } else {
            lambda *= 4.0;
            if !lambda.is_finite() || lambda > 1e16 {
                a.result = Err(RejectReason::Diverged);
                break;
            }
        }
    }
    a.uv = q;
    if a.result.is_ok() {
        check(problem, options, &mut a);
    }
    a
}
