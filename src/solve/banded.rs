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
use super::lstsq::{SINGULAR_RELATIVE, SingularMatrix};
use crate::math::Float;

/// Columns of the stack: 3 blocks of 2, then the right-hand side.
const W: usize = 7;
const RHS: usize = 6;

/// Scratch space of the banded QR: R's block rows and `Q^T b`.
#[derive(Clone, Debug, Default)]
pub struct BandedQr {
    /// R's block row j: rows `2j, 2j+1`, columns of blocks j, j+1, j+2 and `Q^T b`.
    r: Vec<[[Float; W]; 2]>,
}

impl BandedQr {
    /// Solves `min |J x - b|` into `x`.
    pub fn solve(
        &mut self,
        jac: &BlockTridiagonal,
        b: &[Float],
        x: &mut [Float],
    ) -> Result<(), SingularMatrix> {
        let k = jac.len();
        self.r.resize(k, [[0.0; W]; 2]);
        let mut s = [[0.0; W]; 7];
        // The carry starts as block row 0: diagonal and upper blocks.
        let mut carry = [[0.0; W]; 4];
        let mut nc = 3;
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
                    ];
                    nr += 1;
                }
            }
            householder(&mut s, nr, ncols);
            if nr < 2 {
                return Err(SingularMatrix);
            }
            self.r[j] = [s[0], s[1]];
            max_diag = max_diag.max(s[0][0].abs()).max(s[1][1].abs());
            // Carry rows 2..6 shifted one block left.
            nc = nr.min(6).saturating_sub(2);
            for (c, row) in carry.iter_mut().zip(&s[2..2 + nc]) {
                *c = [row[2], row[3], row[4], row[5], 0.0, 0.0, row[RHS]];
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

/// In-place Householder triangularization of the first `nr` rows and
/// `ncols` columns of `s`, applied to the right-hand side column too.
#[inline]
fn householder(s: &mut [[Float; W]; 7], nr: usize, ncols: usize) {
    for c in 0..ncols.min(nr) {
        let norm = (c..nr).map(|r| s[r][c] * s[r][c]).sum::<Float>().sqrt();
        if norm == 0.0 {
            continue;
        }
        let alpha = if s[c][c] > 0.0 { -norm } else { norm };
        let mut v = [0.0; 7];
        for r in c..nr {
            v[r] = s[r][c];
        }
        v[c] -= alpha;
        let vv: Float = (c..nr).map(|r| v[r] * v[r]).sum();
        if vv == 0.0 {
            continue;
        }
        for col in (c + 1..ncols).chain(std::iter::once(RHS)) {
            let dot: Float = (c..nr).map(|r| v[r] * s[r][col]).sum();
            let t = 2.0 * dot / vv;
            for r in c..nr {
                s[r][col] -= t * v[r];
            }
        }
        s[c][c] = alpha;
        for row in s.iter_mut().take(nr).skip(c + 1) {
            row[c] = 0.0;
        }
    }
}
