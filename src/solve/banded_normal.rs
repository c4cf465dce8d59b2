//! The normal equations `J^T J x = J^T b` of a block-tridiagonal `J` on
//! their band, by a square-root-free `LDL^T` factorization: `O(k)` time and
//! memory, with one division per unknown and no square root.
//!
//! Block row i of `J` couples block columns i-1, i and i+1, so `J^T J` is
//! block pentadiagonal: unknowns p and q (scalar indices, 2 per vertex)
//! interact when their vertices are at most 2 apart, `|p - q| <= 5`. The
//! band `G[p][d] = (J^T J)[p][p + d]` for `d = 0..=5` is factored in place
//! as `G = U^T D U` with U unit upper triangular of the same band (Golub
//! and Van Loan, "Matrix Computations", sec. 4.1 and 4.3, band `LDL^T`).
//!
//! Squaring the condition number costs accuracy where `J` is ill
//! conditioned; there (judged by the spread of the pivots) one step of
//! iterative refinement on the least-squares residual (the corrected
//! semi-normal equations: `x += (J^T J)^-1 J^T (b - J x)` with the same
//! factors; Bjorck, "Numerical Methods for Least Squares Problems", sec.
//! 2.5) restores most of it at the cost of one more pair of triangular
//! solves.

use super::jacobian::BlockTridiagonal;
use super::lstsq::{SINGULAR_RELATIVE, SingularMatrix, Solved};
use crate::math::Float;

/// Half bandwidth of `J^T J` in scalars: vertices 2 apart, 2 unknowns each.
const B: usize = 5;

/// The step is refined where the smallest pivot of `D` is below this share
/// of the largest: `cond(J)^2` of about 1e8 or more, where the normal
/// equations keep fewer than 8 of the 16 digits (a well-conditioned step,
/// most of them, is taken as solved).
const REFINE_BELOW: Float = 1e-8;

/// Scratch space of the banded normal equations.
#[derive(Clone, Debug, Default)]
pub struct BandedNormal {
    /// The band of `J^T J`, then its factors: `D` on `d = 0`, U above.
    g: Vec<[Float; B + 1]>,
    /// `J^T b`, then the solves' intermediate vectors.
    h: Vec<Float>,
    /// The refinement's residual `b - J x` (3k).
    r: Vec<Float>,
}

impl BandedNormal {
    /// Solves `min |J x - b|` into `x`.
    pub fn solve(&mut self, jac: &BlockTridiagonal, b: &[Float], x: &mut [Float]) -> Solved {
        let k = jac.len();
        let n = 2 * k;
        // B zero rows of padding: every row's band is B wide.
        self.g.clear();
        self.g.resize(n + B, [0.0; B + 1]);
        self.h.clear();
        self.h.resize(n + B, 0.0);
        // Block row i adds B_a^T B_c for its block columns a <= c
        // (i-1, i, i+1 where they exist) and B_a^T b_i to `J^T b`.
        for (i, blocks) in jac.blocks.iter().enumerate() {
            let lo = usize::from(i == 0);
            let hi = if i + 1 == k { 2 } else { 3 };
            let bi = nalgebra::Vector3::new(b[3 * i], b[3 * i + 1], b[3 * i + 2]);
            for sa in lo..hi {
                let a = i + sa - 1;
                let ba = &blocks[sa];
                let t = ba.tr_mul(&bi);
                self.h[2 * a] += t[0];
                self.h[2 * a + 1] += t[1];
                for (sc, bc) in blocks.iter().enumerate().take(hi).skip(sa) {
                    let m = ba.tr_mul(bc);
                    let (row, d) = (2 * a, 2 * (sc - sa));
                    if d == 0 {
                        self.g[row][0] += m[(0, 0)];
                        self.g[row][1] += m[(0, 1)];
                        self.g[row + 1][0] += m[(1, 1)];
                    } else {
                        self.g[row][d] += m[(0, 0)];
                        self.g[row][d + 1] += m[(0, 1)];
                        self.g[row + 1][d - 1] += m[(1, 0)];
                        self.g[row + 1][d] += m[(1, 1)];
                    }
                }
            }
        }
        let spread = factor(&mut self.g, n)?;
        substitute(&self.g, &mut self.h, n);
        x.copy_from_slice(&self.h[..n]);
        if spread >= REFINE_BELOW {
            return Ok(());
        }
        // One step of refinement: the residual of the least-squares system.
        self.r.resize(3 * k, 0.0);
        jac.mul_vec(x, &mut self.r);
        for (r, bi) in self.r.iter_mut().zip(b) {
            *r = bi - *r;
        }
        self.h.fill(0.0);
        jac.mul_transpose_vec(&self.r, &mut self.h[..n]);
        substitute(&self.g, &mut self.h, n);
        for (xi, d) in x.iter_mut().zip(&self.h) {
            *xi += d;
        }
        Ok(())
    }
}

/// `G = U^T D U` in place on the band of the first `n` rows (`1 / D` on the
/// diagonal, U's strict upper band above it; `g` holds B zero rows more, so
/// that every row's update has the same width); `Err` for a pivot at or
/// below `SINGULAR_RELATIVE^2` of the largest diagonal entry (the square of
/// QR's relative test on `R`). Returns the smallest pivot over the largest,
/// a cheap estimate of `1 / cond(J)^2`.
fn factor(g: &mut [[Float; B + 1]], n: usize) -> Result<Float, SingularMatrix> {
    let max = g[..n].iter().map(|r| r[0]).fold(0.0, Float::max);
    if max.is_nan() || max <= 0.0 {
        return Err(SingularMatrix);
    }
    let tiny = SINGULAR_RELATIVE * SINGULAR_RELATIVE * max;
    let (mut lo, mut hi) = (Float::INFINITY, 0.0);
    for j in 0..n {
        let d = g[j][0];
        if d.is_nan() || d <= tiny {
            return Err(SingularMatrix);
        }
        lo = d.min(lo);
        hi = d.max(hi);
        let inv = 1.0 / d;
        let row = g[j];
        for a in 1..=B {
            // Row j+a loses (G[j][j+a] / d) G[j][j+b] for b >= a (zero past
            // row n: the padding only ever receives zeros).
            let l = row[a] * inv;
            for bb in a..=B {
                g[j + a][bb - a] -= l * row[bb];
            }
            g[j][a] = l;
        }
        g[j][0] = inv;
    }
    Ok(lo / hi)
}

/// Solves `U^T D U y = h` in place with the factors of [`factor`] (`h` holds
/// B entries of padding after its first `n`).
fn substitute(g: &[[Float; B + 1]], h: &mut [Float], n: usize) {
    h[n..].fill(0.0);
    for j in 0..n {
        let hj = h[j];
        for a in 1..=B {
            h[j + a] -= g[j][a] * hj;
        }
    }
    for (hj, gj) in h.iter_mut().zip(g).take(n) {
        *hj *= gj[0];
    }
    h[n..].fill(0.0);
    for j in (0..n).rev() {
        // The oldest terms first: only the last waits for h[j+1].
        let mut s = h[j];
        for a in (1..=B).rev() {
            s -= g[j][a] * h[j + a];
        }
        h[j] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testing::Rng;
    use nalgebra::DVector;

    /// A random block-tridiagonal J whose unknown `weak` is within `s` of
    /// its neighbour's column.
    fn system(rng: &mut Rng, k: usize, weak: usize, s: Float) -> (BlockTridiagonal, Vec<Float>) {
        let mut j = BlockTridiagonal::default();
        j.resize(k);
        for (i, b) in j.blocks.iter_mut().enumerate() {
            for (slot, m) in b.iter_mut().enumerate() {
                m.iter_mut().for_each(|x| *x = rng.range(-1.0, 1.0));
                let Some(col) = (i + slot).checked_sub(1).filter(|c| *c < k) else {
                    m.fill(0.0);
                    continue;
                };
                if weak / 2 == col {
                    // Nearly parallel to its neighbour column: cond ~ 1 / s.
                    let other = m.column(1 - weak % 2).into_owned();
                    let noise = m.column(weak % 2).into_owned();
                    m.set_column(weak % 2, &(other + noise * s));
                }
            }
        }
        let b = (0..3 * k).map(|_| rng.range(-1.0, 1.0)).collect();
        (j, b)
    }

    /// Agrees with dense Householder QR, also where J's condition number is
    /// about 1e6 (the refined branch: unrefined, the normal equations keep
    /// about 3 digits there).
    #[test]
    fn matches_dense_qr_also_when_ill_conditioned() {
        let mut rng = Rng::new(5);
        let mut refined = 0;
        for trial in 0..200 {
            let k = 4 + trial % 27;
            let s = if trial % 2 == 0 { 1.0 } else { 1e-6 };
            let (j, b) = system(&mut rng, k, trial % (2 * k), s);
            let mut x = vec![0.0; 2 * k];
            let mut ws = BandedNormal::default();
            ws.solve(&j, &b, &mut x).expect("full rank");
            if ws.r.len() == 3 * k {
                refined += 1;
            }
            let dense = j.to_dense();
            let qr = dense.clone().qr();
            let mut rhs = DVector::from_column_slice(&b);
            qr.q_tr_mul(&mut rhs);
            let sol = qr
                .r()
                .solve_upper_triangular(&rhs.rows(0, 2 * k).into_owned())
                .expect("full rank");
            // A Newton step needs a few digits; unrefined, the
            // ill-conditioned half is off by about 1e-3.
            let tol = if s == 1.0 { 1e-10 } else { 1e-4 } * sol.amax();
            for (a, w) in x.iter().zip(sol.iter()) {
                assert!((a - w).abs() <= tol, "trial {trial}: {a} vs {w}");
            }
        }
        assert_eq!(refined, 100, "only the ill-conditioned half is refined");
    }
}
