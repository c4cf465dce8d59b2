//! Scalars, vectors, boxes, rays and colours.
//!
//! Every solver and bound works in `f64` ([`Float`]); images store `f32`.

mod aabb;
mod rgb;
pub mod rng;

pub use aabb::Aabb;
pub use rgb::Rgb;
pub use rng::Pcg32;

/// The scalar of every solver, bound and geometric computation.
pub type Float = f64;

/// A 3-vector of [`Float`]: positions (scene units), directions and normals.
pub type Vec3 = nalgebra::Vector3<Float>;

/// A ray `o + t d` for `t` in `[t_min, t_max]`; `d` need not be unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Origin, in scene units.
    pub origin: Vec3,
    /// Direction (not necessarily normalized: `t` is measured in its length).
    pub dir: Vec3,
    /// Smallest accepted parameter.
    pub t_min: Float,
    /// Largest accepted parameter.
    pub t_max: Float,
}

impl Ray {
    /// A ray from `origin` along `dir` over `t` in `[0, inf)`.
    pub fn new(origin: Vec3, dir: Vec3) -> Self {
        Ray {
            origin,
            dir,
            t_min: 0.0,
            t_max: Float::INFINITY,
        }
    }

    /// A ray over `t` in `[t_min, t_max]`.
    pub fn segment(origin: Vec3, dir: Vec3, t_min: Float, t_max: Float) -> Self {
        Ray {
            origin,
            dir,
            t_min,
            t_max,
        }
    }

    /// The point `o + t d`.
    pub fn at(&self, t: Float) -> Vec3 {
        self.origin + self.dir * t
    }
}

/// An orthonormal frame `(s, t, n)` around a unit normal `n`
/// (Duff et al. 2017, "Building an Orthonormal Basis, Revisited").
#[derive(Clone, Copy, Debug)]
pub struct Frame {
    /// First tangent.
    pub s: Vec3,
    /// Second tangent.
    pub t: Vec3,
    /// The unit normal.
    pub n: Vec3,
}

impl Frame {
    /// The frame of the unit normal `n`.
    pub fn from_normal(n: Vec3) -> Self {
        let sign = 1.0f64.copysign(n.z);
        let a = -1.0 / (sign + n.z);
        let b = n.x * n.y * a;
        let s = Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
        let t = Vec3::new(b, sign + n.y * n.y * a, -n.y);
        Frame { s, t, n }
    }

    /// World to local: `(v.s, v.t, v.n)`.
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(&self.s), v.dot(&self.t), v.dot(&self.n))
    }

    /// Local to world.
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.s * v.x + self.t * v.y + self.n * v.z
    }
}

/// True when every component of `v` is finite.
pub fn is_finite(v: &Vec3) -> bool {
    v.iter().all(|c| c.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal() {
        for n in [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(1.0, 2.0, -3.0).normalize(),
            Vec3::new(-0.3, 0.1, 0.9).normalize(),
        ] {
            let f = Frame::from_normal(n);
            assert!((f.s.norm() - 1.0).abs() < 1e-12);
            assert!((f.t.norm() - 1.0).abs() < 1e-12);
            assert!(f.s.dot(&f.t).abs() < 1e-12);
            assert!(f.s.dot(&f.n).abs() < 1e-12);
            assert!((f.s.cross(&f.t) - f.n).norm() < 1e-12);
            let v = Vec3::new(0.3, -0.7, 0.2);
            assert!((f.to_world(f.to_local(v)) - v).norm() < 1e-12);
        }
    }
}
