//! The environment: radiance arriving from infinitely far away, Mitsuba 3's
//! `constant` and `envmap` emitters.
//!
//! A direction `d` of travel leaving the scene sees `L(d)`: a constant, or
//! the texel of a latitude-longitude image at Mitsuba's coordinates of the
//! direction in the emitter's frame (`v = to_world^-1 d`, `y` up):
//! `u = atan2(v_x, -v_z) / (2 pi)` (wrapped to `[0, 1)`), `v = acos(v_y) /
//! pi`, row 0 at the top, looked up bilinearly as Mitsuba 3's `envmap`
//! looks it up (`eval_spectrum`): column `i` at `u = (i + 1/2) / w`,
//! periodic in `u`; row `j` at `v = j / (h - 1)`, so that the first and the
//! last rows are the poles; times `scale`.

use crate::math::{Float, Rgb, Vec3};
use std::sync::Arc;

use crate::scene::texture::Bitmap;

/// What the environment sends.
#[derive(Clone, Debug, PartialEq)]
pub enum Sky {
    /// The same radiance from every direction (`constant`).
    Constant(Rgb),
    /// A latitude-longitude map times `scale` (`envmap`), with its density
    /// for sampling directions by radiance.
    Map {
        /// The texels.
        image: Arc<Bitmap>,
        /// A factor of every lookup.
        scale: Float,
        /// The density ([`Importance`]).
        importance: Arc<Importance>,
    },
}

/// Radiance from infinitely far away.
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// The name it was loaded from (an id or the image's file).
    pub name: String,
    /// The radiance.
    pub sky: Sky,
    /// The columns of the emitter's local-to-world rotation (their dot
    /// products with a world direction are its local coordinates: a
    /// rotation's inverse is its transpose).
    pub to_world: [Vec3; 3],
    /// The radius of a sphere holding the scene (for its flux).
    pub radius: Float,
}

impl Environment {
    /// A constant environment of radiance `l`.
    pub fn constant(name: String, l: Rgb) -> Self {
        Environment {
            name,
            sky: Sky::Constant(l),
            to_world: [Vec3::x(), Vec3::y(), Vec3::z()],
            radius: 1.0,
        }
    }

    /// A latitude-longitude map of `image` times `scale`, under the
    /// rotation whose columns are `to_world`.
    pub fn map(name: String, image: Arc<Bitmap>, scale: Float, to_world: [Vec3; 3]) -> Self {
        let importance = Arc::new(Importance::new(&image));
        Environment {
            name,
            sky: Sky::Map {
                image,
                scale,
                importance,
            },
            to_world,
            radius: 1.0,
        }
    }

    /// The density of a map's directions; `None` for a constant sky.
    pub fn importance(&self) -> Option<&Importance> {
        match &self.sky {
            Sky::Map { importance, .. } => Some(importance),
            Sky::Constant(_) => None,
        }
    }

    /// Mitsuba's coordinates of the direction `d` (any length).
    pub fn uv(&self, d: Vec3) -> [Float; 2] {
        let v = Vec3::new(
            self.to_world[0].dot(&d),
            self.to_world[1].dot(&d),
            self.to_world[2].dot(&d),
        );
        let len = v.norm();
        if len == 0.0 || !len.is_finite() {
            return [0.0, 0.0];
        }
        let u = v.x.atan2(-v.z) * (0.5 * std::f64::consts::FRAC_1_PI);
        let t = (v.y / len).clamp(-1.0, 1.0).acos() * std::f64::consts::FRAC_1_PI;
        [u - u.floor(), t]
    }

    /// The unit world direction of Mitsuba's coordinates `uv` (the inverse
    /// of [`Self::uv`]): `phi = 2 pi u`, `theta = pi v`, local `(sin theta
    /// sin phi, cos theta, -sin theta cos phi)`.
    pub fn direction(&self, uv: [Float; 2]) -> Vec3 {
        let (phi, theta) = (std::f64::consts::TAU * uv[0], std::f64::consts::PI * uv[1]);
        let (st, ct) = theta.sin_cos();
        let local = Vec3::new(st * phi.sin(), ct, -st * phi.cos());
        self.to_world[0] * local.x + self.to_world[1] * local.y + self.to_world[2] * local.z
    }

    /// The radiance seen along the direction of travel `d` (any length).
    pub fn radiance(&self, d: Vec3) -> Rgb {
        match &self.sky {
            Sky::Constant(c) => *c,
            Sky::Map { image, scale, .. } => map_lookup(image, self.uv(d)) * *scale,
        }
    }

    /// The largest radiance of any direction (a bound, per channel).
    pub fn max_radiance(&self) -> Rgb {
        match &self.sky {
            Sky::Constant(c) => *c,
            Sky::Map { image, scale, .. } => {
                let mut m = [0.0f32; 3];
                for t in &image.texels {
                    for (a, &v) in m.iter_mut().zip(t) {
                        *a = a.max(v);
                    }
                }
                Rgb::new(m[0].into(), m[1].into(), m[2].into()) * *scale
            }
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

/// The bilinear lookup of a latitude-longitude map at `uv` (the module
/// docs): `x = (u - 1/(2w)) w` wrapped, `y = v (h - 1)`.
fn map_lookup(image: &Bitmap, uv: [Float; 2]) -> Rgb {
    let (w, h) = (image.width as usize, image.height as usize);
    let texel = |x: usize, y: usize| {
        let t = image.texels[y * w + x];
        Rgb::new(t[0].into(), t[1].into(), t[2].into())
    };
    let u = uv[0] - 0.5 / w as Float;
    let x = (u - u.floor()) * w as Float;
    let y = uv[1].clamp(0.0, 1.0) * (h.max(2) - 1) as Float;
    let i0 = (x.floor() as usize).min(w - 1);
    let j0 = (y.floor() as usize).min(h.saturating_sub(2));
    let (fx, fy) = (x - i0 as Float, (y - j0 as Float).clamp(0.0, 1.0));
    let (i1, j1) = ((i0 + 1) % w, (j0 + 1).min(h - 1));
    let top = texel(i0, j0) * (1.0 - fx) + texel(i1, j0) * fx;
    let bottom = texel(i0, j1) * (1.0 - fx) + texel(i1, j1) * fx;
    top * (1.0 - fy) + bottom * fy
}

/// A piecewise-constant density over a latitude-longitude map's texels
/// for sampling directions by radiance (pbrt-v4's `ImageInfiniteLight`
/// does the same): texel `(i, j)` weighs the largest luminance of the 3 x 3
/// texels around it (the bilinear lookup blends them in) times `sin(theta)`
/// at its row's centre (the map's area element), plus `1e-3` of the mean
/// weight, so that every direction with radiance has density. A sample's
/// density over the unit square is its texel's weight over the mean; over
/// solid angle that divided by `2 pi^2 sin(theta)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Importance {
    width: usize,
    height: usize,
    /// The texels' weights, row by row.
    weight: Vec<Float>,
    /// The cumulative sums of the rows' weights.
    rows: Vec<Float>,
    /// Per row, the cumulative sums of its texels' weights.
    cols: Vec<Float>,
    /// The mean weight.
    mean: Float,
}

impl Importance {
    /// The density of `image`'s map.
    pub fn new(image: &Bitmap) -> Self {
        let (w, h) = (image.width as usize, image.height as usize);
        let lum = |x: usize, y: usize| {
            let t = image.texels[y * w + x];
            0.2126 * Float::from(t[0]) + 0.7152 * Float::from(t[1]) + 0.0722 * Float::from(t[2])
        };
        let mut weight = vec![0.0; w * h];
        for y in 0..h {
            let sin = (std::f64::consts::PI * (y as Float + 0.5) / h as Float).sin();
            for x in 0..w {
                let mut m: Float = 0.0;
                for dy in [-1i64, 0, 1] {
                    let yy = (y as i64 + dy).rem_euclid(h as i64) as usize;
                    for dx in [-1i64, 0, 1] {
                        let xx = (x as i64 + dx).rem_euclid(w as i64) as usize;
                        m = m.max(lum(xx, yy));
                    }
                }
                weight[y * w + x] = m * sin;
            }
        }
        let mean0 = weight.iter().sum::<Float>() / (w * h) as Float;
        let floor = if mean0 > 0.0 { 1e-3 * mean0 } else { 1.0 };
        for v in &mut weight {
            *v += floor;
        }
        let mut cols = Vec::with_capacity(w * h);
        let mut rows = Vec::with_capacity(h);
        let mut total = 0.0;
        for y in 0..h {
            let mut s = 0.0;
            for x in 0..w {
                s += weight[y * w + x];
                cols.push(s);
            }
            total += s;
            rows.push(total);
        }
        Importance {
            width: w,
            height: h,
            mean: total / (w * h) as Float,
            weight,
            rows,
            cols,
        }
    }

    /// The map's coordinates for the uniform numbers `u`, with their
    /// density over the unit square: a row by its weight, a texel in it by
    /// its weight, a uniform point in the texel.
    pub fn sample(&self, u: [Float; 2]) -> ([Float; 2], Float) {
        let total = *self.rows.last().unwrap_or(&1.0);
        let target = u[1] * total;
        let y = self
            .rows
            .partition_point(|&c| c <= target)
            .min(self.height - 1);
        let before = if y > 0 { self.rows[y - 1] } else { 0.0 };
        let row = &self.cols[y * self.width..(y + 1) * self.width];
        let in_row = row[self.width - 1];
        let fy = ((target - before) / in_row).clamp(0.0, 1.0);
        let t = u[0] * in_row;
        let x = row.partition_point(|&c| c <= t).min(self.width - 1);
        let left = if x > 0 { row[x - 1] } else { 0.0 };
        let wx = self.weight[y * self.width + x];
        let fx = ((t - left) / wx).clamp(0.0, 1.0);
        let uv = [
            (x as Float + fx) / self.width as Float,
            (y as Float + fy) / self.height as Float,
        ];
        (uv, wx / self.mean)
    }

    /// The density over the unit square at `uv` (of [`Self::sample`]).
    pub fn pdf(&self, uv: [Float; 2]) -> Float {
        let x = ((uv[0] * self.width as Float) as usize).min(self.width - 1);
        let y = ((uv[1] * self.height as Float) as usize).min(self.height - 1);
        self.weight[y * self.width + x] / self.mean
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
