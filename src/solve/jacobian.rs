//! Residual vectors and their block-tridiagonal Jacobian by forward-mode
//! automatic differentiation (num-dual), as in the talk ("Note that the
//! derivatives can be obtained by forward auto diff").
//!
//! Vertex i's 3 residuals depend on the barycentrics of vertices i-1, i and
//! i+1 only, so `J = dC/dq` (3k x 2k, `q = (u_1, v_1, .., u_k, v_k)`) is
//! block tridiagonal. The normalization-free cost's block rows come from
//! closed-form partials ([`super::nf_jacobian`]); any other cost's block row
//! is differentiated over its 6 local unknowns with one `DualSVec64<6>`
//! evaluation.

use nalgebra::{DMatrix, Matrix3, Matrix3x2, RealField, SVector, Vector3};
use num_dual::{Derivative, DualSVec64};

use super::chain::{Problem, SpecularVertex};
use super::cost::{Cost, vertex_residual};
use super::nf_jacobian::{Tangents, columns, vertex_blocks};
use crate::math::{Float, Vec3};

type D6 = DualSVec64<6>;
type D3 = DualSVec64<3>;

/// A block-tridiagonal 3k x 2k matrix: `blocks[i] = [dC_i/dq_{i-1}, dC_i/dq_i,
/// dC_i/dq_{i+1}]`, each 3x2 (the first block of row 0 and the last block of
/// row k-1 are zero).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlockTridiagonal {
    /// One `[lower, diagonal, upper]` triple per block row.
    pub blocks: Vec<[Matrix3x2<Float>; 3]>,
}

impl BlockTridiagonal {
    /// The number k of block rows.
    pub fn len(&self) -> usize {
        self.blocks.len()
    }

    /// True for k = 0.
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// Resizes to `k` block rows (new blocks are zero).
    pub fn resize(&mut self, k: usize) {
        self.blocks.resize(k, [Matrix3x2::zeros(); 3]);
    }

    /// The dense 3k x 2k matrix.
    pub fn to_dense(&self) -> DMatrix<Float> {
        let mut m = DMatrix::zeros(3 * self.len(), 2 * self.len());
        self.write_dense(&mut m);
        m
    }

    /// Writes the dense matrix into `m` (resized to 3k x 2k).
    pub fn write_dense(&self, m: &mut DMatrix<Float>) {
        let k = self.len();
        if m.shape() != (3 * k, 2 * k) {
            *m = DMatrix::zeros(3 * k, 2 * k);
        } else {
            m.fill(0.0);
        }
        for (i, b) in self.blocks.iter().enumerate() {
            for (s, blk) in b.iter().enumerate() {
                let Some(j) = (i + s).checked_sub(1).filter(|j| *j < k) else {
                    continue;
                };
                m.fixed_view_mut::<3, 2>(3 * i, 2 * j).copy_from(blk);
            }
        }
    }

    /// `out = J x` (`x` of length 2k, `out` of length 3k).
    pub fn mul_vec(&self, x: &[Float], out: &mut [Float]) {
        let k = self.len();
        for (i, b) in self.blocks.iter().enumerate() {
            let mut r = Vector3::zeros();
            for (s, blk) in b.iter().enumerate() {
                if let Some(j) = (i + s).checked_sub(1).filter(|j| *j < k) {
                    r += blk * nalgebra::Vector2::new(x[2 * j], x[2 * j + 1]);
                }
            }
            out[3 * i..3 * i + 3].copy_from_slice(r.as_slice());
        }
    }
}

impl BlockTridiagonal {
    /// `out += J^T y` (`y` of length 3k, `out` of length 2k).
    pub fn mul_transpose_vec(&self, y: &[Float], out: &mut [Float]) {
        let k = self.len();
        for (i, b) in self.blocks.iter().enumerate() {
            let yi = Vector3::new(y[3 * i], y[3 * i + 1], y[3 * i + 2]);
            for (s, blk) in b.iter().enumerate() {
                if let Some(j) = (i + s).checked_sub(1).filter(|j| *j < k) {
                    let t = blk.tr_mul(&yi);
                    out[2 * j] += t[0];
                    out[2 * j + 1] += t[1];
                }
            }
        }
    }
}

/// The full Jacobian of the constraints at a point of the chain: with respect
/// to the 2k barycentrics and to the fixed endpoints, for the implicit-function
/// theorem (`dq/d end = -J^+ dC/d end`, the generalized geometric term).
#[derive(Clone, Debug, PartialEq)]
pub struct ConstraintJacobian {
    /// `dC/dq`, block tridiagonal (3k x 2k).
    pub unknowns: BlockTridiagonal,
    /// `dC_1/d start` (3x3): only the first vertex sees the light.
    pub d_start: Matrix3<Float>,
    /// `dC_k/d end` (3x3): only the last vertex sees the receiver.
    pub d_end: Matrix3<Float>,
    /// The residuals `C` (3k) at the point.
    pub residual: Vec<Float>,
}

/// [`vertex_residual`] of chain vertex `vx` (its interaction, index ratio
/// and geometric normal) at `x` between `prev` and `next`, with the
/// shading normal `n`.
#[inline]
fn residual_at<D: RealField + Copy>(
    cost: Cost,
    vx: &SpecularVertex,
    prev: &Vector3<D>,
    x: &Vector3<D>,
    next: &Vector3<D>,
    n: &Vector3<D>,
) -> Vector3<D> {
    vertex_residual(
        cost,
        vx.kind,
        vx.eta,
        prev,
        x,
        next,
        n,
        &vx.geometric_normal(),
    )
}

/// The constraint Jacobian of `problem` with cost `cost` at barycentrics `uv`.
pub fn constraint_jacobian(problem: &Problem, uv: &[[Float; 2]], cost: Cost) -> ConstraintJacobian {
    let k = problem.len();
    let mut jac = BlockTridiagonal::default();
    let mut residual = vec![0.0; 3 * k];
    residuals_and_jacobian(problem, uv, cost, &mut jac, &mut residual);
    let mut d_start = Matrix3::zeros();
    let mut d_end = Matrix3::zeros();
    if k > 0 {
        let pts = problem.points(uv);
        let lift = |p: &Vec3| p.map(D3::from_re);
        let seeded = |p: &Vec3| {
            Vector3::new(
                D3::from_re(p.x).derivative(0),
                D3::from_re(p.y).derivative(1),
                D3::from_re(p.z).derivative(2),
            )
        };
        for (first, out) in [(true, &mut d_start), (false, &mut d_end)] {
            let i = if first { 0 } else { k - 1 };
            let vx = &problem.vertices[i];
            let prev = if first {
                seeded(&problem.start)
            } else {
                lift(&problem.path_point(&pts, i))
            };
            let next = if first {
                lift(&problem.path_point(&pts, i + 2))
            } else {
                seeded(&problem.end)
            };
            let n = lift(&vx.shading_normal(uv[i][0], uv[i][1]));
            let x = lift(&pts[i]);
            let r = residual_at(cost, vx, &prev, &x, &next, &n);
            for row in 0..3 {
                if let Some(e) = r[row].eps.0 {
                    for c in 0..3 {
                        out[(row, c)] = e[c];
                    }
                }
            }
        }
    }
    ConstraintJacobian {
        unknowns: jac,
        d_start,
        d_end,
        residual,
    }
}

/// The residuals `C` (3k) at `uv` into `out`, using `points` as scratch for
/// the vertex positions; returns `|C|^2` (NaN if any residual is not finite).
pub(crate) fn residuals(
    problem: &Problem,
    uv: &[[Float; 2]],
    cost: Cost,
    points: &mut Vec<Vec3>,
    out: &mut [Float],
) -> Float {
    problem.points_into(uv, points);
    let mut sum = 0.0;
    for (i, vx) in problem.vertices.iter().enumerate() {
        let prev = problem.path_point(points, i);
        let next = problem.path_point(points, i + 2);
        let n = vx.shading_normal(uv[i][0], uv[i][1]);
        let r = residual_at(cost, vx, &prev, &points[i], &next, &n);
        out[3 * i..3 * i + 3].copy_from_slice(r.as_slice());
        sum += r.norm_squared();
    }
    if sum.is_finite() { sum } else { Float::NAN }
}

/// The dual vector `re + du * (slot s) + dv * (slot s+1)`: a linear
/// function of the barycentrics, seeded without dual arithmetic.
#[inline]
fn seeded(re: Vec3, du: Vec3, dv: Vec3, s: usize) -> Vector3<D6> {
    Vector3::from_fn(|c, _| {
        let mut e = SVector::<Float, 6>::zeros();
        e[s] = du[c];
        e[s + 1] = dv[c];
        D6::new(re[c], Derivative::some(e))
    })
}

/// Vertex j's position as duals, its `(u, v)` in slots `s, s+1`.
#[inline]
fn dual_point(problem: &Problem, uv: &[[Float; 2]], j: usize, s: usize) -> Vector3<D6> {
    let vx = &problem.vertices[j];
    let [u, v] = uv[j];
    seeded(vx.point(u, v), vx.p[1] - vx.p[0], vx.p[2] - vx.p[0], s)
}

/// The residuals into `out` and their Jacobian into `jac` (resized to k):
/// the normalization-free cost's partials in closed form
/// ([`super::nf_jacobian`]), any other cost by forward-mode duals.
pub(crate) fn residuals_and_jacobian(
    problem: &Problem,
    uv: &[[Float; 2]],
    cost: Cost,
    jac: &mut BlockTridiagonal,
    out: &mut [Float],
) {
    match cost {
        Cost::NormalizationFree => closed_form(problem, uv, jac, out),
        Cost::PathCuts => by_duals(problem, uv, cost, jac, out),
    }
}

/// The normalization-free residuals and Jacobian from the closed-form
/// partials: block row i is `dr_i/dx_prev E_{i-1}`, `dr_i/dx E_i + dr_i/dn
/// N_i` and `dr_i/dx_next E_{i+1}` with `E_j`, `N_j` triangle j's edge and
/// normal differences (the derivatives of point and normal in `(u, v)`).
fn closed_form(
    problem: &Problem,
    uv: &[[Float; 2]],
    jac: &mut BlockTridiagonal,
    out: &mut [Float],
) {
    let k = problem.len();
    jac.resize(k);
    let vs = &problem.vertices;
    let point = |j: usize| vs[j].point(uv[j][0], uv[j][1]);
    let edges = |j: usize| columns(vs[j].p[1] - vs[j].p[0], vs[j].p[2] - vs[j].p[0]);
    let mut x = if k > 0 { point(0) } else { problem.start };
    let mut prev = problem.start;
    let mut t = Tangents {
        prev: Matrix3x2::zeros(),
        x: if k > 0 { edges(0) } else { Matrix3x2::zeros() },
        n: Matrix3x2::zeros(),
        next: Matrix3x2::zeros(),
    };
    for i in 0..k {
        let vx = &vs[i];
        let (next, e_next) = if i + 1 == k {
            (problem.end, Matrix3x2::zeros())
        } else {
            (point(i + 1), edges(i + 1))
        };
        t.n = columns(vx.n[1] - vx.n[0], vx.n[2] - vx.n[0]);
        t.next = e_next;
        let [u, v] = uv[i];
        let d = vertex_blocks(
            vx.kind,
            vx.eta,
            &prev,
            &x,
            &next,
            &vx.shading_normal(u, v),
            &vx.geometric_normal(),
            &t,
        );
        out[3 * i..3 * i + 3].copy_from_slice(d.r.as_slice());
        jac.blocks[i] = d.blocks;
        prev = x;
        x = next;
        t.prev = t.x;
        t.x = e_next;
    }
}

/// The residuals into `out` and their Jacobian into `jac` (resized to k),
/// one 6-variable forward-mode evaluation per vertex.
pub(crate) fn by_duals(
    problem: &Problem,
    uv: &[[Float; 2]],
    cost: Cost,
    jac: &mut BlockTridiagonal,
    out: &mut [Float],
) {
    let k = problem.len();
    jac.resize(k);
    for i in 0..k {
        let vx = &problem.vertices[i];
        let prev = if i == 0 {
            problem.start.map(D6::from_re)
        } else {
            dual_point(problem, uv, i - 1, 0)
        };
        let next = if i + 1 == k {
            problem.end.map(D6::from_re)
        } else {
            dual_point(problem, uv, i + 1, 4)
        };
        let x = dual_point(problem, uv, i, 2);
        let [u, v] = uv[i];
        let n = seeded(
            vx.shading_normal(u, v),
            vx.n[1] - vx.n[0],
            vx.n[2] - vx.n[0],
            2,
        );
        let r = residual_at(cost, vx, &prev, &x, &next, &n);
        let b = &mut jac.blocks[i];
        for row in 0..3 {
            out[3 * i + row] = r[row].re;
            let e = r[row].eps.0.unwrap_or_default();
            for s in 0..3 {
                b[s][(row, 0)] = e[2 * s];
                b[s][(row, 1)] = e[2 * s + 1];
            }
        }
        if i == 0 {
            b[0] = Matrix3x2::zeros();
        }
        if i + 1 == k {
            b[2] = Matrix3x2::zeros();
        }
    }
}
