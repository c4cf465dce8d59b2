//! A triangle with per-vertex shading normals (Phong interpolation).

use crate::math::{Aabb, Float, Vec3};

use super::MaterialId;

/// One triangle: vertex positions `p`, vertex normals `n` (unit length as
/// stored; interpolated normals are not), its material and where it came from.
///
/// A point with barycentrics `(u, v)` is `x = (1-u-v) p0 + u p1 + v p2`, its
/// shading normal `n = (1-u-v) n0 + u n1 + v n2` (Phong), and its geometric
/// normal `(p1-p0) x (p2-p0)`, whose side is *outside* for a dielectric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Triangle {
    /// Vertex positions.
    pub p: [Vec3; 3],
    /// Unit vertex normals.
    pub n: [Vec3; 3],
    /// Index into the scene's materials.
    pub material: MaterialId,
    /// Index of the mesh it belongs to.
    pub mesh: u32,
}

impl Triangle {
    /// A triangle at `p` of material 0 in mesh 0 whose vertex normals are
    /// `+z` (for tests).
    #[cfg(test)]
    pub(crate) fn facing_z(p: [Vec3; 3]) -> Self {
        Triangle {
            p,
            n: [Vec3::z(); 3],
            material: 0,
            mesh: 0,
        }
    }

    /// The box of the three vertices.
    pub fn bounds(&self) -> Aabb {
        Aabb::from_points(&self.p)
    }

    /// The box of the three vertex normals (holds every interpolated normal).
    pub fn normal_bounds(&self) -> Aabb {
        Aabb::from_points(&self.n)
    }

    /// `(p1-p0) x (p2-p0)`: twice the area, along the geometric normal.
    pub fn geometric_normal_unnormalized(&self) -> Vec3 {
        (self.p[1] - self.p[0]).cross(&(self.p[2] - self.p[0]))
    }

    /// The unit geometric normal.
    pub fn geometric_normal(&self) -> Vec3 {
        self.geometric_normal_unnormalized().normalize()
    }

    /// The area.
    pub fn area(&self) -> Float {
        0.5 * self.geometric_normal_unnormalized().norm()
    }

    /// The point at barycentrics `(u, v)`.
    pub fn point(&self, u: Float, v: Float) -> Vec3 {
        self.p[0] * (1.0 - u - v) + self.p[1] * u + self.p[2] * v
    }

    /// The interpolated (unnormalized) shading normal at `(u, v)`.
    pub fn shading_normal(&self, u: Float, v: Float) -> Vec3 {
        self.n[0] * (1.0 - u - v) + self.n[1] * u + self.n[2] * v
    }

    /// The length of the longest edge: the triangle's size for tolerances.
    pub fn size(&self) -> Float {
        (self.p[1] - self.p[0])
            .norm()
            .max((self.p[2] - self.p[1]).norm())
            .max((self.p[0] - self.p[2]).norm())
    }
}
