//! Householder QR of a block-tridiagonal least-squares problem on its band:
//! `O(k)` time and memory, no dense 3k x 2k matrix.
//!
//! Block row i of `J` (3 rows) has nonzeros in block columns i-1, i, i+1
//! (2 columns each). Step j stacks the carried rows (at most 4, nonzero in
//! block columns j and j+1) on block row j+1 (nonzero in j, j+1, j+2) and
//! triangularizes the stack (at most 7 x 6) with Householder reflections.
//! Its first two rows are R's block row j (blocks j, j+1, j+2: the upper
//! bandwidth of R is 3 blocks); the next four are carried on; the rest are
//! pure residual and dropped. Back substitution on the banded R gives x.
//! Orthogonal transforms keep the least-squares problem exact (Golub and
//! Van Loan, "Matrix Computations", sec. 5.2 and 5.7, on banded QR).

use super::jacobian::BlockTridiagonal;
use super::lstsq::{SINGULAR_RELATIVE, SingularMatrix, Solved};
use crate::math::Float;

/// Columns of the stack: 3 blocks of 2, the right-hand side, and a zero
/// column that pads a row to two 4-lane vectors.
const W: usize = 8;
const RHS: usize = 6;

/// Scratch space of the banded QR: R's block rows and `Q^T b`.
#[derive(Clone, Debug, Default)]
pub struct BandedQr {
    /// R's block row j: rows `2j, 2j+1`, columns of blocks j, j+1, j+2 and `Q^T b`.
    r: Vec<[[Float; W]; 2]>,
}

impl BandedQr {
    /// Solves `min |J x - b|` into `x`.
    pub fn solve(&mut self, jac: &BlockTridiagonal, b: &[Float], x: &mut [Float]) -> Solved {
        let k = jac.len();
        self.r.resize(k, [[0.0; W]; 2]);
        let mut s = [[0.0; W]; 7];
        // The carry starts as block row 0: diagonal and upper blocks.
        let mut carry = [[0.0; W]; 4];
        let mut nc = 3;
        // Block row 0 is dense; every later carry is upper trapezoidal.
        let mut tri = 0;
        for row in 0..3 {
            let blk = &jac.blocks[0];
            carry[row] = [
                blk[1][(row, 0)],
                blk[1][(row, 1)],
                blk[2][(row, 0)],
                blk[2][(row, 1)],
                0.0,
                0.0,
                b[row],
                0.0,
            ];
        }
        let mut max_diag: Float = 0.0;
        for j in 0..k {
            let ncols = 2 * (k - j).min(3);
            s[..nc].copy_from_slice(&carry[..nc]);
            let mut nr = nc;
            if j + 1 < k {
                let blk = &jac.blocks[j + 1];
                for row in 0..3 {
                    s[nr] = [
                        blk[0][(row, 0)],
                        blk[0][(row, 1)],
                        blk[1][(row, 0)],
                        blk[1][(row, 1)],
                        blk[2][(row, 0)],
                        blk[2][(row, 1)],
                        b[3 * (j + 1) + row],
                        0.0,
                    ];
                    nr += 1;
                }
            }
            householder(&mut s, tri, nr, ncols);
            if nr < 2 {
                return Err(SingularMatrix);
            }
            self.r[j] = [s[0], s[1]];
            max_diag = max_diag.max(s[0][0].abs()).max(s[1][1].abs());
            // Carry rows 2..6 shifted one block left.
            nc = nr.min(6).saturating_sub(2);
            tri = nc;
            for (c, row) in carry.iter_mut().zip(&s[2..2 + nc]) {
                *c = [row[2], row[3], row[4], row[5], 0.0, 0.0, row[RHS], 0.0];
            }
        }
        if max_diag.is_nan() || max_diag <= 0.0 {
            return Err(SingularMatrix);
        }
        for j in (0..k).rev() {
            let r = &self.r[j];
            let mut y = [r[0][RHS], r[1][RHS]];
            for (blk, jj) in [(1, j + 1), (2, j + 2)] {
                if jj < k {
                    for (yr, rr) in y.iter_mut().zip(r) {
                        *yr -= rr[2 * blk] * x[2 * jj] + rr[2 * blk + 1] * x[2 * jj + 1];
                    }
                }
            }
            let (d0, d1) = (r[0][0], r[1][1]);
            if d0.abs() <= SINGULAR_RELATIVE * max_diag || d1.abs() <= SINGULAR_RELATIVE * max_diag
            {
                return Err(SingularMatrix);
            }
            x[2 * j + 1] = y[1] / d1;
            x[2 * j] = (y[0] - r[0][1] * x[2 * j + 1]) / d0;
        }
        Ok(())
    }
}

/// In-place Householder triangularization of the first `ncols` columns of
/// the stack's `nr` rows, applied to the right-hand side column too.
///
/// Rows `0..tri` (the carry) are upper trapezoidal, row t zero left of
/// column t; rows `tri..nr` are dense. Column c's reflection therefore
/// acts on its pivot row c and on the dense rows below it only: the
/// carried rows between are zero in column c, and skipping them leaves
/// every sum and update as the full reflection computes them (the same
/// result bit for bit, with fewer rows per reflection).
#[inline]
fn householder(s: &mut [[Float; W]; 7], tri: usize, nr: usize, ncols: usize) {
    for c in 0..ncols.min(nr) {
        let mut rows = [c; 7];
        let mut m = 1;
        for r in tri.max(c + 1)..nr {
            rows[m] = r;
            m += 1;
        }
        let rows = &rows[..m];
        let norm = rows
            .iter()
            .map(|&r| s[r][c] * s[r][c])
            .sum::<Float>()
            .sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if s[c][c] > 0.0 { -norm } else { norm };
        let mut v = [0.0; 7];
        for (vi, &r) in v.iter_mut().zip(rows) {
            *vi = s[r][c];
        }
        v[0] -= alpha;
        let vv: Float = v[..m].iter().map(|x| x * x).sum();
        if vv == 0.0 {
            continue;
        }
        // The reflection `s -= v (2 / v.v) (v^T s)` on whole rows: the
        // columns left of c and right of ncols are zero in every active row
        // (their update subtracts zero), and column c is set below.
        let mut t = [0.0; W];
        for (vi, &r) in v[..m].iter().zip(rows) {
            for (tc, sc) in t.iter_mut().zip(&s[r]) {
                *tc += vi * sc;
            }
        }
        for tc in &mut t {
            *tc = 2.0 * *tc / vv;
        }
        for (vi, &r) in v[..m].iter().zip(rows) {
            for (sc, tc) in s[r].iter_mut().zip(&t) {
                *sc -= tc * vi;
            }
        }
        s[c][c] = alpha;
        for &r in &rows[1..] {
            s[r][c] = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::solve::testing::Rng;

    /// The plain Householder triangularization over every row `0..nr`.
    fn householder_all_rows(s: &mut [[Float; W]; 7], nr: usize, ncols: usize) {
        householder(s, 0, nr, ncols);
    }

    /// Skipping the carry's zero rows changes no bit: random stacks of a
    /// trapezoidal carry (0 to 4 rows) over 3 dense rows, every column count.
    #[test]
    fn skipping_zero_rows_is_exact() {
        let mut rng = Rng::new(3);
        for _ in 0..2000 {
            let tri = (rng.uniform() * 5.0) as usize;
            let ncols = 2 * (1 + (rng.uniform() * 3.0) as usize);
            let nr = tri + 3;
            let mut s = [[0.0; W]; 7];
            for (r, row) in s.iter_mut().enumerate().take(nr) {
                for (c, e) in row.iter_mut().enumerate() {
                    let dense = r >= tri || c >= r;
                    if dense && (c < ncols || c == RHS) {
                        *e = rng.range(-1.0, 1.0);
                    }
                }
            }
            let mut a = s;
            householder(&mut a, tri, nr, ncols);
            householder_all_rows(&mut s, nr, ncols);
            for (ra, rs) in a.iter().zip(&s) {
                for (x, y) in ra.iter().zip(rs) {
                    assert_eq!(x.to_bits(), y.to_bits(), "tri {tri} ncols {ncols}");
                }
            }
        }
    }
}
