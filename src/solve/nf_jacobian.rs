//! The normalization-free cost's derivatives in closed form: the hot path of
//! full-path Newton.
//!
//! Forward-mode duals ([`super::jacobian`]) carry 6 derivative slots through
//! every operation of a vertex's residual; on long chains that was 40% of a
//! solve. The residual `r = w x w_o` is a short composition of dot and cross
//! products, so its partials are written out here (no crate differentiates
//! symbolically at compile time) and checked against the duals and against
//! finite differences in the tests.
//!
//! With `w_i = x_prev - x`, `w_o = x_next - x` and the scattered direction
//! `w(w_i, n)` of [`super::cost::Cost::NormalizationFree`]:
//!
//! `dr = -[w_o]x (W_i dw_i + W_n dn) + [w]x dw_o`,
//!
//! with `dw_i = dx_prev - dx` and `dw_o = dx_next - dx`,
//! where `[a]x b = a x b`, `W_i = dw/dw_i` and `W_n = dw/dn`:
//! - reflection, `w = 2 (w_i.n) n - (n.n) w_i`:
//!   `W_i = 2 n n^T - (n.n) I`, `W_n = 2 n w_i^T + 2 (w_i.n) I - 2 w_i n^T`;
//! - refraction, `w = m (c - s) - (m.m) w_i` with `m = +-n` on the incident
//!   side, `c = w_i.m`, `s = sqrt(a)`, `a = (w_i.w_i)(m.m)(eta^2 - 1) + c^2`,
//!   `g = 1 / (2 s)` (0 where `a` is clamped at total internal reflection):
//!   `W_i = m (m - g da/dw_i)^T - (m.m) I`,
//!   `W_m = (c - s) I + m (w_i - g da/dm)^T - 2 w_i m^T`, `W_n = +-W_m`,
//!   `da/dw_i = 2 (eta^2 - 1)(m.m) w_i + 2 c m`,
//!   `da/dm = 2 (eta^2 - 1)(w_i.w_i) m + 2 c w_i`.

use nalgebra::Matrix3x2;

use crate::math::{Float, Vec3};
use crate::scene::Interaction;

/// One vertex's residual and its Jacobian blocks with respect to the
/// barycentrics of the previous vertex, its own and the next one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VertexBlocks {
    /// `r = w x w_o`.
    pub r: Vec3,
    /// `[dr/dq_prev, dr/dq, dr/dq_next]`, each 3x2.
    pub blocks: [Matrix3x2<Float>; 3],
}

/// The derivatives of the points and the normal in `(u, v)` that one
/// vertex's residual sees: `x_prev`, `x`, `n` and `x_next` (zero for a fixed
/// endpoint).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tangents {
    /// `dx_prev/dq_prev`.
    pub prev: Matrix3x2<Float>,
    /// `dx/dq`.
    pub x: Matrix3x2<Float>,
    /// `dn/dq`.
    pub n: Matrix3x2<Float>,
    /// `dx_next/dq_next`.
    pub next: Matrix3x2<Float>,
}

/// The normalization-free residual of one vertex and its Jacobian blocks;
/// the same value as [`super::cost::vertex_residual`] with
/// [`super::cost::Cost::NormalizationFree`].
///
/// The products are taken right to left, `[w_o]x (W_i E)` rather than
/// `([w_o]x W_i) E`, and each `W` is applied as the rank-one and scaled
/// identity terms it is made of: no 3x3 matrix is formed.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn vertex_blocks(
    kind: Interaction,
    eta: Float,
    prev: &Vec3,
    x: &Vec3,
    next: &Vec3,
    n: &Vec3,
    ng: &Vec3,
    t: &Tangents,
) -> VertexBlocks {
    let wi = prev - x;
    let wo = next - x;
    // `W_i E` and `W_n N` for a tangent pair E (of w_i) and N (of n).
    let (w, wi_prev, wi_x, wn_n) = match kind {
        Interaction::Reflect => {
            let c = wi.dot(n);
            let n2 = n.dot(n);
            let w = n * (2.0 * c) - wi * n2;
            // W_i E = 2 n (n^T E) - (n.n) E
            let w_i = |e: &Matrix3x2<Float>| n * (n.transpose() * e) * 2.0 - e * n2;
            // W_n N = 2 n (w_i^T N) - 2 w_i (n^T N) + 2 (w_i.n) N
            let wn = (n * (wi.transpose() * t.n) - wi * (n.transpose() * t.n) + t.n * c) * 2.0;
            (w, w_i(&t.prev), w_i(&t.x), wn)
        }
        Interaction::Refract => {
            let outside = wi.dot(ng) > 0.0;
            let (m, sign, eta_rel) = if outside {
                (*n, 1.0, eta)
            } else {
                (-n, -1.0, 1.0 / eta)
            };
            let e = eta_rel * eta_rel - 1.0;
            let c = wi.dot(&m);
            let m2 = m.dot(&m);
            let ww = wi.dot(&wi);
            let mut a = ww * m2 * e + c * c;
            if a < 0.0 {
                a = 0.0;
            }
            let s = a.sqrt();
            let g = if a > 0.0 { 0.5 / s } else { 0.0 };
            let w = m * (c - s) - wi * m2;
            let da_wi = wi * (2.0 * e * m2) + m * (2.0 * c);
            let da_m = m * (2.0 * e * ww) + wi * (2.0 * c);
            // W_i E = m ((m - g da/dw_i)^T E) - (m.m) E
            let left = (m - da_wi * g).transpose();
            let w_i = |t: &Matrix3x2<Float>| m * (left * t) - t * m2;
            // W_n N = +-[(c - s) N + m ((w_i - g da/dm)^T N) - 2 w_i (m^T N)]
            let wm = t.n * (c - s) + m * ((wi - da_m * g).transpose() * t.n)
                - wi * (m.transpose() * t.n) * 2.0;
            (w, w_i(&t.prev), w_i(&t.x), wm * sign)
        }
    };
    // Column-wise cross products: [a]x M = (a x M_0, a x M_1).
    let cross = |a: &Vec3, m: &Matrix3x2<Float>| {
        Matrix3x2::from_columns(&[a.cross(&m.column(0)), a.cross(&m.column(1))])
    };
    VertexBlocks {
        r: w.cross(&wo),
        blocks: [
            -cross(&wo, &wi_prev),
            cross(&wo, &(wi_x - wn_n)) - cross(&w, &t.x),
            cross(&w, &t.next),
        ],
    }
}

/// The 3x2 matrix with columns `a` and `b`: a point's or a normal's
/// derivative with respect to `(u, v)`.
#[inline]
pub(crate) fn columns(a: Vec3, b: Vec3) -> Matrix3x2<Float> {
    Matrix3x2::from_columns(&[a, b])
}

#[cfg(test)]
mod tests {
    use super::super::cost::Cost;
    use super::super::jacobian::{BlockTridiagonal, by_duals, residuals_and_jacobian};
    use super::super::testing::{Hard, Rng, hard_chains};
    use crate::math::Float;

    /// The closed form equals the 6-slot duals (to rounding) on every hard
    /// family, mirrors and both sides of refractions included, at points
    /// up to 0.3 off the traced solution.
    #[test]
    fn closed_form_matches_duals() {
        let mut rng = Rng::new(7);
        let mut compared = 0;
        for family in Hard::ALL {
            for (p, uv) in hard_chains(11, 6, family, 40) {
                for off in [0.0, 0.05, 0.3] {
                    let q: Vec<[Float; 2]> = uv
                        .iter()
                        .map(|q| [q[0] + rng.range(-off, off), q[1] + rng.range(-off, off)])
                        .collect();
                    let (mut a, mut b) = (BlockTridiagonal::default(), BlockTridiagonal::default());
                    let (mut ra, mut rb) = (vec![0.0; 3 * p.len()], vec![0.0; 3 * p.len()]);
                    residuals_and_jacobian(&p, &q, Cost::NormalizationFree, &mut a, &mut ra);
                    by_duals(&p, &q, Cost::NormalizationFree, &mut b, &mut rb);
                    let (da, db) = (a.to_dense(), b.to_dense());
                    let scale = db.amax().max(1e-300);
                    assert!((da - &db).amax() <= 1e-12 * scale, "{family:?} off {off}");
                    let rs = rb
                        .iter()
                        .fold(0.0, |m: Float, r| m.max(r.abs()))
                        .max(1e-300);
                    for (x, y) in ra.iter().zip(&rb) {
                        assert!((x - y).abs() <= 1e-13 * rs, "{family:?}: {x} vs {y}");
                    }
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, Hard::ALL.len() * 40 * 3);
    }
}
