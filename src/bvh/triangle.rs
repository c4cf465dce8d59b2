//! Watertight ray/triangle intersection (Woop, Benthin, Wald 2013,
//! "Watertight Ray/Triangle Intersection", JCGT 2(1)), in `f64`.
//!
//! The vertices are translated to the ray origin and sheared so that the ray
//! becomes the `+z` axis: with `k_z` the axis of largest `|d|` and
//! `S = (d_x/d_z, d_y/d_z, 1/d_z)`, a vertex `a = p - o` maps to
//! `(a_x - S_x a_z, a_y - S_y a_z, S_z a_z)`. The 2D edge functions
//! `U = C_x B_y - C_y B_x`, `V = A_x C_y - A_y C_x`, `W = B_x A_y - B_y A_x`
//! decide the hit (all of one sign, zero allowed) and give the barycentrics
//! `(U, V, W) / (U + V + W)` of `(p0, p1, p2)`; `t = (U A_z + V B_z + W C_z)
//! / (U + V + W)`. The paper recomputes an edge function in higher precision
//! when it is zero; here every edge function is a difference of products
//! evaluated with an FMA (Kahan's algorithm), whose sign is exact, so a ray
//! through an edge or vertex shared by several triangles hits at least one.

use crate::math::{Float, Ray, Vec3};

/// The per-ray part of the test: the permuted axes and the shear.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayTri {
    origin: Vec3,
    k: [usize; 3],
    s: [Float; 3],
}

/// `a b - c d` with an error of at most 1.5 ulp of the result (Kahan's
/// algorithm with a fused multiply-add), hence with the exact sign.
#[inline(always)]
fn diff_of_products(a: Float, b: Float, c: Float, d: Float) -> Float {
    let cd = c * d;
    let err = (-c).mul_add(d, cd);
    let ab_cd = a.mul_add(b, -cd);
    ab_cd + err
}

impl RayTri {
    /// Precomputes the axis permutation and shear of `ray`.
    #[inline]
    pub(crate) fn new(ray: &Ray) -> Self {
        let d = ray.dir;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let mut kx = (kz + 1) % 3;
        let mut ky = (kx + 1) % 3;
        // Keep the winding (and so the sign of U + V + W) of the triangle.
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        RayTri {
            origin: ray.origin,
            k: [kx, ky, kz],
            s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
        }
    }

    /// The hit `(t, u, v)` with `t_min < t < t_max`, if any.
    #[inline(always)]
    pub(crate) fn hit(
        &self,
        p0: &Vec3,
        p1: &Vec3,
        p2: &Vec3,
        t_min: Float,
        t_max: Float,
    ) -> Option<(Float, Float, Float)> {
        let [kx, ky, kz] = self.k;
        let [sx, sy, sz] = self.s;
        let (a, b, c) = (p0 - self.origin, p1 - self.origin, p2 - self.origin);
        let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
        let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
        let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
        let u = diff_of_products(cx, by, cy, bx);
        let v = diff_of_products(ax, cy, ay, cx);
        let w = diff_of_products(bx, ay, by, ax);
        if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
            return None;
        }
        let det = u + v + w;
        if det == 0.0 {
            return None;
        }
        let t_scaled = sz * (u * a[kz] + v * b[kz] + w * c[kz]);
        let inv = 1.0 / det;
        let t = t_scaled * inv;
        // NaN (a degenerate ray) fails both comparisons.
        if t > t_min && t < t_max {
            Some((t, v * inv, w * inv))
        } else {
            None
        }
    }
}

/// The watertight intersection of `ray` with the triangle `(p0, p1, p2)`,
/// both sides: `Some((t, u, v))` with `t_min < t < t_max` and the point
/// `o + t d = (1-u-v) p0 + u p1 + v p2`, or `None`. Degenerate (zero-area in
/// the ray's view) triangles and zero directions never hit.
pub fn intersect_triangle(
    ray: &Ray,
    p0: &Vec3,
    p1: &Vec3,
    p2: &Vec3,
) -> Option<(Float, Float, Float)> {
    RayTri::new(ray).hit(p0, p1, p2, ray.t_min, ray.t_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn hit_point_matches_barycentrics() {
        let (p0, p1, p2) = (v(0.0, 0.0, 1.0), v(2.0, 0.0, 1.5), v(0.0, 3.0, 2.0));
        for (dir, u0, v0) in [(v(0.3, 0.4, 1.2), 0.2, 0.3), (v(-0.1, 0.2, 0.9), 0.1, 0.7)] {
            let target = p0 * (1.0 - u0 - v0) + p1 * u0 + p2 * v0;
            let o = target - dir * 2.5;
            let ray = Ray::new(o, dir);
            let (t, u, vv) = intersect_triangle(&ray, &p0, &p1, &p2).expect("hit");
            assert!((t - 2.5).abs() < 1e-12, "{t}");
            assert!((u - u0).abs() < 1e-12 && (vv - v0).abs() < 1e-12);
            // Reversed winding and reversed direction: same point.
            let back = Ray::new(target + dir * 2.5, -dir);
            let (t2, _, _) = intersect_triangle(&back, &p0, &p2, &p1).expect("hit");
            assert!((t2 - 2.5).abs() < 1e-12);
        }
    }

    #[test]
    fn interval_is_open_and_misses_outside() {
        let (p0, p1, p2) = (v(-1.0, -1.0, 0.0), v(1.0, -1.0, 0.0), v(0.0, 1.0, 0.0));
        let o = v(0.0, 0.0, -1.0);
        let d = v(0.0, 0.0, 2.0);
        let (t, _, _) = intersect_triangle(&Ray::new(o, d), &p0, &p1, &p2).expect("hit");
        assert!((t - 0.5).abs() < 1e-15, "{t}");
        // Open at both ends: t itself is excluded as t_min and as t_max.
        assert!(intersect_triangle(&Ray::segment(o, d, 0.0, t), &p0, &p1, &p2).is_none());
        assert!(intersect_triangle(&Ray::segment(o, d, t, 1.0), &p0, &p1, &p2).is_none());
        let inside = Ray::segment(o, d, t.next_down(), t.next_up());
        assert!(intersect_triangle(&inside, &p0, &p1, &p2).is_some());
        let side = Ray::new(v(2.0, 0.0, -1.0), d);
        assert!(intersect_triangle(&side, &p0, &p1, &p2).is_none());
        let zero = Ray::new(o, Vec3::zeros());
        assert!(intersect_triangle(&zero, &p0, &p1, &p2).is_none());
        // Degenerate triangle.
        assert!(intersect_triangle(&Ray::new(o, d), &p0, &p1, &(p0 * 2.0 - p1)).is_none());
    }

    #[test]
    fn diff_of_products_has_exact_sign() {
        // a b - c d = 1e-32 exactly, far below the rounding of a b.
        let a = 1.0 + f64::EPSILON;
        let b = 1.0 - f64::EPSILON;
        let naive = a * b - 1.0;
        assert_eq!(naive, 0.0);
        let exact = diff_of_products(a, b, 1.0, 1.0);
        assert_eq!(exact, -f64::EPSILON * f64::EPSILON);
    }
}
