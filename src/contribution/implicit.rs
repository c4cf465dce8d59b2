//! The generalized geometric term by the implicit-function theorem
//! (method 2 of [`super::geometric`]).
//!
//! At a solution the constraints `C(q, x_end) = 0` hold for the 2k
//! barycentrics `q` as the end point moves, so `dq/dx_end = -J_q^+ dC/dx_end`
//! (`J_q` is 3k x 2k of rank 2k; the least-squares inverse is exact because
//! the system is consistent on the solution manifold). The emission
//! direction is `omega = (x_1 - y) / |x_1 - y|`, so
//!
//! `d omega / d x_end = (I - omega omega^T) / |x_1 - y| * [P1 - P0, P2 - P0] * dq_1/dx_end`,
//!
//! and with `x_end` restricted to its tangent plane (basis `T`, 3 x 2) and
//! `omega` expressed in its own tangent basis `S` (3 x 2),
//! `|d omega / d A| = |det(S^T (d omega / d x_end) T)|`.

use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix3x2};

use crate::math::{Float, Frame, Vec3};
use crate::solve::{Cost, Problem, constraint_jacobian};

/// `|d omega / d A_x|` of the solved chain with barycentrics `uv`, the
/// receiver's tangent plane given by its normal `nx` (1/length^2). `None`
/// when the constraint Jacobian is rank-deficient (a caustic singularity
/// or a degenerate path).
pub fn by_implicit_function(
    problem: &Problem,
    uv: &[[Float; 2]],
    nx: Vec3,
    cost: Cost,
) -> Option<Float> {
    let k = problem.len();
    if k == 0 {
        let d = problem.end - problem.start;
        return Some(d.normalize().dot(&nx.normalize()).abs() / d.norm_squared());
    }
    let jac = constraint_jacobian(problem, uv, cost);
    let j = jac.unknowns.to_dense();
    // Right-hand side: -dC/dx_end, non-zero in the last block row only.
    let mut rhs = DMatrix::<Float>::zeros(3 * k, 3);
    rhs.view_mut((3 * (k - 1), 0), (3, 3))
        .copy_from(&(-jac.d_end));
    let svd = j.svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if smin.is_nan() || smin <= 1e-12 * smax {
        return None;
    }
    let dq = svd.solve(&rhs, 0.0).ok()?;
    let v0 = &problem.vertices[0];
    let x1 = v0.point(uv[0][0], uv[0][1]);
    let dx1_dq = Matrix3x2::from_columns(&[v0.p[1] - v0.p[0], v0.p[2] - v0.p[0]]);
    let dq1 = dq.fixed_view::<2, 3>(0, 0).into_owned();
    let dx1 = dx1_dq * dq1;
    let d = x1 - problem.start;
    let len = d.norm();
    let w = d / len;
    let dw_dx1 = (Matrix3::identity() - w * w.transpose()) / len;
    let dw = dw_dx1 * dx1;
    let fr = Frame::from_normal(nx.normalize());
    let fw = Frame::from_normal(w);
    let t = Matrix3x2::from_columns(&[fr.s, fr.t]);
    let s = Matrix3x2::from_columns(&[fw.s, fw.t]);
    let m: Matrix2<Float> = s.transpose() * dw * t;
    Some(m.determinant().abs())
}
