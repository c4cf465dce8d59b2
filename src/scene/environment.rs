//! The environment: radiance arriving from infinitely far away, Mitsuba 3's
//! `constant` and `envmap` emitters.
//!
//! A direction `d` of travel leaving the scene sees `L(d)`: a constant, or
//! the texel of a latitude-longitude image at Mitsuba's coordinates of the
//! direction in the emitter's frame (`v = to_world^-1 d`, `y` up):
//! `u = atan2(v_x, -v_z) / (2 pi)` (wrapped to `[0, 1)`), `v = acos(v_y) /
//! pi`, row 0 at the top, looked up bilinearly with the bitmap texture's
//! repeat (Mitsuba's envmap puts its texels' centres half a texel apart
//! from these and clamps at the poles: the two differ by at most a texel's
//! variation), times `scale`.

use crate::math::{Float, Rgb, Vec3};
use crate::scene::texture::{Filter, Texture, UvMap, Wrap};

/// Radiance from infinitely far away.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// The name it was loaded from (an id or the image's file).
    pub name: String,
    /// The radiance: a constant, or a bitmap over Mitsuba's (u, v).
    pub radiance: Texture,
    /// The rows of the emitter's world-to-local rotation.
    pub to_local: [Vec3; 3],
    /// The columns of its local-to-world rotation (for the export).
    pub to_world: [Vec3; 3],
    /// The radius of a sphere holding the scene (for its flux).
    pub radius: Float,
}

impl Environment {
    /// A constant environment of radiance `l`.
    pub fn constant(name: String, l: Rgb) -> Self {
        Environment {
            name,
            radiance: Texture::Constant(l),
            to_local: [Vec3::x(), Vec3::y(), Vec3::z()],
            to_world: [Vec3::x(), Vec3::y(), Vec3::z()],
            radius: 1.0,
        }
    }

    /// A latitude-longitude map of `image` times `scale`, under the
    /// rotation whose columns are `to_world`.
    pub fn map(
        name: String,
        image: std::sync::Arc<crate::scene::texture::Bitmap>,
        scale: Float,
        to_world: [Vec3; 3],
    ) -> Self {
        // (A rotation's inverse is its transpose: the rows of the inverse
        // are the columns.)
        let to_local = to_world;
        Environment {
            name,
            radiance: Texture::Bitmap {
                image,
                filter: Filter::Bilinear,
                wrap: Wrap::Repeat,
                to_uv: UvMap::IDENTITY,
                scale,
            },
            to_local,
            to_world,
            radius: 1.0,
        }
    }

    /// Mitsuba's coordinates of the direction `d` (any length).
    pub fn uv(&self, d: Vec3) -> [Float; 2] {
        let v = Vec3::new(
            self.to_local[0].dot(&d),
            self.to_local[1].dot(&d),
            self.to_local[2].dot(&d),
        );
        let len = v.norm();
        if len == 0.0 || !len.is_finite() {
            return [0.0, 0.0];
        }
        let u = v.x.atan2(-v.z) * (0.5 * std::f64::consts::FRAC_1_PI);
        let t = (v.y / len).clamp(-1.0, 1.0).acos() * std::f64::consts::FRAC_1_PI;
        [u - u.floor(), t]
    }

    /// The radiance seen along the direction of travel `d` (any length).
    pub fn radiance(&self, d: Vec3) -> Rgb {
        match &self.radiance {
            Texture::Constant(c) => *c,
            t => t.eval(self.uv(d)),
        }
    }

    /// The largest radiance of any direction (a bound, per channel).
    pub fn max_radiance(&self) -> Rgb {
        match &self.radiance {
            Texture::Bitmap { image, scale, .. } => {
                let mut m = [0.0f32; 3];
                for t in &image.texels {
                    for (a, &v) in m.iter_mut().zip(t) {
                        *a = a.max(v);
                    }
                }
                Rgb::new(m[0].into(), m[1].into(), m[2].into()) * *scale
            }
            t => t.mean(),
        }
    }

    /// The flux it sends into the sphere holding the scene, bounded by its
    /// largest radiance: `pi L_max` (the irradiance of a plane under it)
    /// times the sphere's cross-section `pi r^2`.
    pub fn flux(&self) -> Rgb {
        self.max_radiance()
            * (std::f64::consts::PI * std::f64::consts::PI * self.radius * self.radius)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mitsubas_lat_long_coordinates() {
        let e = Environment::constant("c".into(), Rgb::ONE);
        // +y is the top row, -y the bottom; -z is u = 0, +x u = 1/4.
        assert!(e.uv(Vec3::y())[1] < 1e-9);
        assert!(e.uv(-Vec3::y())[1] > 1.0 - 1e-9);
        let [u, v] = e.uv(-Vec3::z());
        assert!(u.abs() < 1e-12 && (v - 0.5).abs() < 1e-12);
        let [u, _] = e.uv(Vec3::x());
        assert!((u - 0.25).abs() < 1e-12);
        let [u, _] = e.uv(-Vec3::x());
        assert!((u - 0.75).abs() < 1e-12);
        // A rotation by 90 degrees about y (x -> -z): +x's texel is -z's.
        let r = Environment::map(
            "m".into(),
            std::sync::Arc::new(crate::scene::texture::Bitmap::new(
                "t".into(),
                (1, 1),
                vec![[1.0; 3]],
                true,
            )),
            1.0,
            [-Vec3::z(), Vec3::y(), Vec3::x()],
        );
        let [u, _] = r.uv(-Vec3::z());
        assert!((u - 0.25).abs() < 1e-12, "{u}");
    }
}
