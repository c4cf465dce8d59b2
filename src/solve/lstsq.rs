//! Least-squares solves `x = argmin |J x - b|` for the Gauss-Newton step
//! (the talk, "Solving normal equation"): Householder QR (`R x = Q^T b`),
//! the normal equations `J^T J x = J^T b` with Cholesky (what the original
//! Path Cuts did; squares the condition number), SVD (pseudo-inverse, the
//! robust fallback), and two solvers on the block band whose cost is linear
//! in the chain length k: Householder QR ([`super::banded`]) and the normal
//! equations by `LDL^T` with one refinement step ([`super::banded_normal`]).

use nalgebra::{DMatrix, DVector};

use super::banded::BandedQr;
use super::banded_normal::BandedNormal;
use super::jacobian::BlockTridiagonal;
use crate::math::Float;

/// The least-squares method of the Gauss-Newton step (a closed set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum LeastSquares {
    /// [`LeastSquares::recommended`] for each problem's chain length: QR up
    /// to three vertices, the banded normal equations above (the default).
    #[default]
    Auto,
    /// Dense Householder QR (nalgebra): stable, `O(k^3)`; the choice for short chains.
    Qr,
    /// Dense normal equations `J^T J x = J^T b` with Cholesky (nalgebra).
    NormalEquations,
    /// Dense SVD (nalgebra), singular values below `1e-13 sigma_max` dropped.
    Svd,
    /// Householder QR on the block band, no dense matrix: `O(k)` time and memory.
    Banded,
    /// The normal equations on the block band, `LDL^T` with one step of
    /// refinement ([`super::banded_normal`]): `O(k)`, no square root.
    BandedNormalEquations,
}

/// Relative size below which a pivot (R diagonal, singular value) counts as zero.
pub(crate) const SINGULAR_RELATIVE: Float = 1e-13;

impl LeastSquares {
    /// Every concrete method, for benchmarks and tests ([`LeastSquares::Auto`]
    /// picks one of them).
    pub const ALL: [LeastSquares; 5] = [
        LeastSquares::Qr,
        LeastSquares::NormalEquations,
        LeastSquares::Svd,
        LeastSquares::Banded,
        LeastSquares::BandedNormalEquations,
    ];

    /// The name used in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LeastSquares::Auto => "auto",
            LeastSquares::Qr => "qr",
            LeastSquares::NormalEquations => "normal-equations",
            LeastSquares::Svd => "svd",
            LeastSquares::Banded => "banded",
            LeastSquares::BandedNormalEquations => "banded-normal-equations",
        }
    }

    /// The method named `name` (see [`LeastSquares::name`]).
    pub fn from_name(name: &str) -> Option<LeastSquares> {
        std::iter::once(LeastSquares::Auto)
            .chain(LeastSquares::ALL)
            .find(|m| m.name() == name)
    }

    /// The concrete method for a chain of `k` vertices.
    pub fn resolve(self, k: usize) -> LeastSquares {
        match self {
            LeastSquares::Auto => LeastSquares::recommended(k),
            m => m,
        }
    }

    /// The fastest stable choice for a chain of `k` vertices (see BENCHMARKS.md):
    /// dense QR for short chains, the banded normal equations for long ones
    /// (refined once, they converge where the banded QR does on the hard
    /// chain families, in the same steps, at about 0.6x its time on 30
    /// vertices).
    pub fn recommended(k: usize) -> LeastSquares {
        if k <= 3 {
            LeastSquares::Qr
        } else {
            LeastSquares::BandedNormalEquations
        }
    }

    /// Solves `min |J x - b|` into `x` (length 2k) with `b` of length 3k.
    /// `Err(SingularMatrix)` when `J` is (numerically) rank deficient, except for SVD,
    /// which returns the minimum-norm solution unless `J` is zero.
    pub fn solve(
        self,
        jac: &BlockTridiagonal,
        b: &[Float],
        x: &mut [Float],
        ws: &mut LstsqWorkspace,
    ) -> Solved {
        let k = jac.len();
        if k == 0 {
            return Ok(());
        }
        match self.resolve(k) {
            LeastSquares::Banded => ws.banded.solve(jac, b, x),
            LeastSquares::BandedNormalEquations => ws.banded_normal.solve(jac, b, x),
            // (`resolve` never gives `Auto`.)
            LeastSquares::Qr | LeastSquares::Auto => {
                jac.write_dense(&mut ws.dense);
                // One and two vertices (most caustics) on the stack: the same
                // Householder QR with fixed sizes, without heap allocations.
                match k {
                    1 => return qr_fixed::<3, 2>(ws.dense.as_slice(), b, x),
                    2 => return qr_fixed::<6, 4>(ws.dense.as_slice(), b, x),
                    _ => {}
                }
                let qr = ws.dense.clone().qr();
                let mut rhs = DVector::from_column_slice(b);
                qr.q_tr_mul(&mut rhs);
                let r = qr.r();
                if rank_deficient(r.diagonal().as_slice()) {
                    return Err(SingularMatrix);
                }
                let y = rhs.rows(0, 2 * k).into_owned();
                let sol = r.solve_upper_triangular(&y).ok_or(SingularMatrix)?;
                x.copy_from_slice(sol.as_slice());
                Ok(())
            }
            LeastSquares::NormalEquations => {
                jac.write_dense(&mut ws.dense);
                let jt = ws.dense.transpose();
                let ata = &jt * &ws.dense;
                let atb = &jt * DVector::from_column_slice(b);
                let chol = ata.cholesky().ok_or(SingularMatrix)?;
                let l = chol.l_dirty();
                let max = l.diagonal().amax();
                if max.is_nan() || max <= 0.0 || l.diagonal().iter().any(|d| d.abs() <= 1e-7 * max)
                {
                    return Err(SingularMatrix);
                }
                let sol = chol.solve(&atb);
                x.copy_from_slice(sol.as_slice());
                Ok(())
            }
            LeastSquares::Svd => {
                jac.write_dense(&mut ws.dense);
                if ws.dense.iter().any(|x| !x.is_finite()) {
                    return Err(SingularMatrix);
                }
                let svd = ws
                    .dense
                    .clone()
                    .try_svd(true, true, Float::EPSILON, 1000)
                    .ok_or(SingularMatrix)?;
                let max = svd.singular_values.max();
                if max.is_nan() || max <= 0.0 {
                    return Err(SingularMatrix);
                }
                let sol = svd
                    .solve(&DVector::from_column_slice(b), SINGULAR_RELATIVE * max)
                    .map_err(|_| SingularMatrix)?;
                x.copy_from_slice(sol.as_slice());
                Ok(())
            }
        }
    }
}

/// True when the diagonal of a QR factor's `R` has a pivot at most
/// [`SINGULAR_RELATIVE`] times the largest (or is zero or NaN): `R` and so
/// `J` are numerically rank deficient.
fn rank_deficient(r_diagonal: &[Float]) -> bool {
    let max = r_diagonal.iter().fold(0.0, |m: Float, d| m.max(d.abs()));
    r_diagonal.iter().any(|d| d.is_nan())
        || max <= 0.0
        || r_diagonal
            .iter()
            .any(|d| d.abs() <= SINGULAR_RELATIVE * max)
}

/// Dense Householder QR of the `R x C` column-major matrix `a` (`R >= C`),
/// then `R x = (Q^T b)[..C]`: [`LeastSquares::Qr`] with sizes known at
/// compile time, so nalgebra keeps everything on the stack.
fn qr_fixed<const R: usize, const C: usize>(
    a: &[Float],
    b: &[Float],
    x: &mut [Float],
) -> Result<(), SingularMatrix>
where
    nalgebra::Const<R>: nalgebra::DimMin<nalgebra::Const<C>, Output = nalgebra::Const<C>>,
{
    let m = nalgebra::SMatrix::<Float, R, C>::from_column_slice(a);
    let qr = m.qr();
    let mut rhs = nalgebra::SVector::<Float, R>::from_column_slice(b);
    qr.q_tr_mul(&mut rhs);
    let r = qr.r();
    if rank_deficient(r.diagonal().as_slice()) {
        return Err(SingularMatrix);
    }
    let y = nalgebra::SVector::<Float, C>::from_column_slice(&rhs.as_slice()[..C]);
    let sol = r.solve_upper_triangular(&y).ok_or(SingularMatrix)?;
    x.copy_from_slice(sol.as_slice());
    Ok(())
}

/// The Jacobian is (numerically) rank deficient: no unique step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SingularMatrix;

/// A least-squares solve's outcome: the step written, or no unique step.
pub type Solved = Result<(), SingularMatrix>;

/// Scratch space of the least-squares solves, reused across Newton steps.
#[derive(Clone, Debug)]
pub struct LstsqWorkspace {
    dense: DMatrix<Float>,
    banded: BandedQr,
    banded_normal: BandedNormal,
}

impl Default for LstsqWorkspace {
    fn default() -> Self {
        LstsqWorkspace {
            dense: DMatrix::zeros(0, 0),
            banded: BandedQr::default(),
            banded_normal: BandedNormal::default(),
        }
    }
}
