//! Affine transforms of mesh vertices and normals.
//!
//! A transform is an invertible affine map `x -> A x + b` stored as a 4x4
//! matrix acting on column vectors `(x, 1)`. Points map by `A x + b`,
//! normals by the inverse transpose `A^-T n` (renormalized), which keeps
//! them perpendicular to transformed tangents (Pharr, Jakob and Humphreys,
//! *Physically Based Rendering*, 3rd ed., section 2.8.3). When `det A < 0`
//! the map mirrors space and the winding of every triangle must be reversed
//! for the geometric normal to keep agreeing with the shading normals
//! (pbrt's `SwapsHandedness`).

use nalgebra::{Matrix3, Matrix4, Rotation3, Unit};

use crate::math::{Float, Vec3};

/// Smallest accepted `|det A| / (|a0| |a1| |a2|)` (columns `a_i` of `A`):
/// by Hadamard's inequality the ratio lies in `[0, 1]` and measures how far
/// the map is from collapsing a dimension, independent of its scale.
pub const SINGULAR_RATIO: Float = 1e-12;

/// An invertible affine transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    m: Matrix4<Float>,
    normal: Matrix3<Float>,
    det: Float,
}

/// Why a transform was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TransformError {
    /// A NaN or infinite entry.
    #[error("transform has a non-finite entry")]
    NonFinite,
    /// The linear part collapses (or nearly collapses) a dimension.
    #[error("transform is singular (determinant {0:e})")]
    Singular(Float),
    /// The last row of a matrix is not `(0, 0, 0, 1)`.
    #[error("transform matrix is not affine: its last row must be [0, 0, 0, 1]")]
    NotAffine,
    /// A rotation axis of zero length.
    #[error("rotation axis has zero length")]
    ZeroAxis,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Transform {
            m: Matrix4::identity(),
            normal: Matrix3::identity(),
            det: 1.0,
        }
    }

    /// A general affine matrix, given row-major and applied to column
    /// vectors; it must be finite, affine (last row `0 0 0 1`) and invertible.
    pub fn from_rows(rows: [[Float; 4]; 4]) -> Result<Self, TransformError> {
        let m = Matrix4::from_fn(|i, j| rows[i][j]);
        Self::from_matrix(m)
    }

    fn from_matrix(m: Matrix4<Float>) -> Result<Self, TransformError> {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(TransformError::NonFinite);
        }
        if m[(3, 0)] != 0.0 || m[(3, 1)] != 0.0 || m[(3, 2)] != 0.0 || m[(3, 3)] != 1.0 {
            return Err(TransformError::NotAffine);
        }
        let a: Matrix3<Float> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let det = a.determinant();
        let hadamard: Float = a.column_iter().map(|c| c.norm()).product();
        if det.is_nan() || det.abs() <= SINGULAR_RATIO * hadamard {
            return Err(TransformError::Singular(det));
        }
        let inv = a.try_inverse().ok_or(TransformError::Singular(det))?;
        let normal = inv.transpose();
        if normal.iter().any(|v| !v.is_finite()) {
            return Err(TransformError::Singular(det));
        }
        Ok(Transform { m, normal, det })
    }

    /// Scaling by `s` along each axis.
    pub fn scale(s: Vec3) -> Result<Self, TransformError> {
        Self::from_matrix(Matrix4::new_nonuniform_scaling(&s))
    }

    /// Translation by `t`.
    pub fn translate(t: Vec3) -> Result<Self, TransformError> {
        Self::from_matrix(Matrix4::new_translation(&t))
    }

    /// Right-handed rotation by `degrees` about `axis` (through the origin):
    /// counter-clockwise when looking from the tip of `axis` (Rodrigues).
    pub fn rotate(axis: Vec3, degrees: Float) -> Result<Self, TransformError> {
        if !(crate::math::is_finite(&axis) && degrees.is_finite()) {
            return Err(TransformError::NonFinite);
        }
        if axis.norm() == 0.0 {
            return Err(TransformError::ZeroAxis);
        }
        let r = Rotation3::from_axis_angle(&Unit::new_normalize(axis), degrees.to_radians());
        Self::from_matrix(r.to_homogeneous())
    }

    /// `other` applied after `self`: the matrix `other * self`.
    pub fn then(&self, other: &Transform) -> Result<Self, TransformError> {
        Self::from_matrix(other.m * self.m)
    }

    /// The image `A p + b` of a point.
    pub fn point(&self, p: &Vec3) -> Vec3 {
        let a = self.m.fixed_view::<3, 3>(0, 0);
        let b = self.m.fixed_view::<3, 1>(0, 3);
        a * p + b
    }

    /// The image `A^-T n` of a normal, not renormalized.
    pub fn normal(&self, n: &Vec3) -> Vec3 {
        self.normal * n
    }

    /// `det A`: negative when the transform mirrors (swaps handedness).
    pub fn determinant(&self) -> Float {
        self.det
    }

    /// True when `det A < 0`.
    pub fn swaps_handedness(&self) -> bool {
        self.det < 0.0
    }

    /// The 4x4 matrix (column-vector convention).
    pub fn matrix(&self) -> &Matrix4<Float> {
        &self.m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_is_right_handed() {
        // 90 degrees about +z takes +x to +y.
        let r = Transform::rotate(Vec3::z(), 90.0).unwrap();
        assert!((r.point(&Vec3::x()) - Vec3::y()).norm() < 1e-15);
        assert!((r.determinant() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn composition_order_and_normals() {
        // Scale x by 2 then translate by (1, 0, 0): (1, 1, 0) -> (3, 1, 0).
        let t = Transform::scale(Vec3::new(2.0, 1.0, 1.0))
            .unwrap()
            .then(&Transform::translate(Vec3::x()).unwrap())
            .unwrap();
        assert_eq!(t.point(&Vec3::new(1.0, 1.0, 0.0)), Vec3::new(3.0, 1.0, 0.0));
        // The plane x + y = 0 (normal (1, 1, 0)) maps to x/2 + y = 1/2,
        // normal (1/2, 1, 0): the inverse transpose.
        assert_eq!(
            t.normal(&Vec3::new(1.0, 1.0, 0.0)),
            Vec3::new(0.5, 1.0, 0.0)
        );
        // Tangent (1, -1, 0) maps to (2, -1, 0), still perpendicular.
        assert_eq!(
            Vec3::new(2.0, -1.0, 0.0).dot(&Vec3::new(0.5, 1.0, 0.0)),
            0.0
        );
    }

    #[test]
    fn rejects_singular_and_bad() {
        assert!(matches!(
            Transform::scale(Vec3::new(1.0, 0.0, 1.0)),
            Err(TransformError::Singular(_))
        ));
        assert!(matches!(
            Transform::rotate(Vec3::zeros(), 10.0),
            Err(TransformError::ZeroAxis)
        ));
        assert!(matches!(
            Transform::translate(Vec3::new(Float::NAN, 0.0, 0.0)),
            Err(TransformError::NonFinite)
        ));
        let mut rows = [[0.0; 4]; 4];
        rows[3] = [0.0, 0.0, 1.0, 1.0];
        assert_eq!(Transform::from_rows(rows), Err(TransformError::NotAffine));
        // Columns (1,0,0), (1,1e-13,0), (0,0,1): nearly collapsed.
        let rows = [
            [1.0, 1.0, 0.0, 0.0],
            [0.0, 1e-13, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        assert!(matches!(
            Transform::from_rows(rows),
            Err(TransformError::Singular(_))
        ));
        assert!(
            Transform::scale(Vec3::new(-1.0, 1.0, 1.0))
                .unwrap()
                .swaps_handedness()
        );
    }
}
