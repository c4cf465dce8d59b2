//! Diffuse bounces guided towards the scene's specular objects.
//!
//! In an open scene the indirect light of a diffuse point comes mostly
//! through the glass and metal it sees (floor, glass, floor): a cosine
//! bounce finds those objects with the probability of their projected
//! solid angle, a few per cent for a floor point away from them, and that
//! rare hit is the path tracer's noise. The guide draws a bounce from the
//! one-sample mixture (Veach 1997, section 9.2.4: the balance heuristic's
//! density is the mixture's)
//!
//! `p(w) = (1 - q) cos(w, n_s) / pi + q N(w) / Omega`,
//!
//! per unit solid angle, where the guided part is uniform over the union
//! of the cones that bound the specular objects' clusters (`N(w)` the
//! cones that hold `w`, `Omega` the sum of their solid angles: a cone is
//! picked in proportion to its solid angle, then a direction uniformly in
//! it) and `q` is [`Guide::SHARE`] where any cone is in view. The weight
//! of a bounce is `f / p = (albedo / pi) cos / p`, at most `albedo / (1 -
//! q)`: bounded by construction. Where no cone is in view (inside a
//! cluster's sphere, or every one below the horizon) the bounce is the
//! cosine one, weight `albedo`.

use crate::math::{Float, Frame, Rgb, Vec3};
use crate::scene::Scene;

/// The bounding spheres of the clusters of the scene's specular
/// triangles (smooth and rough conductors and dielectrics, mirrors).
#[derive(Clone, Debug, Default)]
pub struct Guide {
    spheres: Vec<(Vec3, Float)>,
}

/// A cone in view of a point: its axis, `1 - cos(theta_max)` and the
/// cumulative solid angle up to and including it.
#[derive(Clone, Copy, Debug)]
struct Cone {
    axis: Vec3,
    one_minus_cos: Float,
    cumulative: Float,
}

impl Guide {
    /// The share `q` of the bounces drawn towards the specular objects
    /// where any is in view.
    pub const SHARE: Float = 0.5;
    /// The most clusters: the specular triangles are split at the median
    /// of their centroids along the longest axis, five times.
    pub const CLUSTERS: usize = 32;

    /// The clusters of `scene`'s specular triangles (none: every bounce is
    /// the cosine one).
    pub fn new(scene: &Scene) -> Self {
        Self::of_triangles(
            scene
                .triangles
                .iter()
                .filter(|t| scene.materials[t.material as usize].is_specular_surface())
                .map(|t| t.p)
                .collect(),
        )
    }

    /// The clusters of the triangles `tris` (corner positions).
    pub fn of_triangles(mut tris: Vec<[Vec3; 3]>) -> Self {
        let mut spheres = Vec::new();
        split(&mut tris, Self::CLUSTERS, &mut spheres);
        Guide { spheres }
    }

    /// True when the scene has no specular triangle.
    pub fn is_empty(&self) -> bool {
        self.spheres.is_empty()
    }

    /// A bounce at `p` (shading normal `ns` and geometric normal `ng` on the
    /// side the path arrives from) for the uniform numbers `u`: the leaving
    /// direction and the factor `albedo cos / (pi p)` of the radiance it
    /// carries back, or `None` when the direction leaves below either
    /// surface.
    pub fn bounce(
        &self,
        p: Vec3,
        ng: Vec3,
        ns: Vec3,
        albedo: Rgb,
        u: [Float; 3],
    ) -> Option<(Vec3, Rgb)> {
        let cones = self.cones_in_view(p, ns);
        let total = cones.last().map_or(0.0, |c| c.cumulative);
        let q = if total > 0.0 { Self::SHARE } else { 0.0 };
        let (dir, from) = if u[2] < q {
            let pick = u[2] / q * total;
            let i = cones
                .iter()
                .position(|c| pick < c.cumulative)
                .unwrap_or(cones.len() - 1);
            let c = &cones[i];
            let frame = Frame::from_normal(c.axis);
            let dir = super::sampling::uniform_cone(&frame, c.one_minus_cos, [u[0], u[1]]);
            (dir, Some(i))
        } else {
            (
                crate::transport::diffuse::cosine_direction(ns, [u[0], u[1]]),
                None,
            )
        };
        let cos = dir.dot(&ns);
        if cos <= 0.0 || dir.dot(&ng) <= 0.0 {
            return None;
        }
        if q == 0.0 {
            return Some((dir, albedo));
        }
        // (The cone a direction was drawn in holds it, whatever rounding says.)
        let inside = cones
            .iter()
            .enumerate()
            .filter(|(i, c)| Some(*i) == from || 1.0 - dir.dot(&c.axis) <= c.one_minus_cos)
            .count();
        let pdf = (1.0 - q) * cos / std::f64::consts::PI + q * inside as Float / total;
        Some((dir, albedo * (cos / std::f64::consts::PI / pdf)))
    }

    /// The cones of the clusters that `p` sees above its tangent plane
    /// (normal `ns`), outside their spheres, with their cumulative solid
    /// angles `2 pi (1 - cos(theta_max))`.
    fn cones_in_view(&self, p: Vec3, ns: Vec3) -> Vec<Cone> {
        let mut cones = Vec::new();
        let mut cumulative = 0.0;
        for &(centre, radius) in &self.spheres {
            let d = centre - p;
            let dist2 = d.norm_squared();
            if dist2 <= radius * radius {
                continue;
            }
            let dist = dist2.sqrt();
            let axis = d / dist;
            let sin2 = radius * radius / dist2;
            // Entirely below the horizon: cos(axis, n) < -sin(theta_max).
            if axis.dot(&ns) < -sin2.sqrt() {
                continue;
            }
            let one_minus_cos = sin2 / (1.0 + (1.0 - sin2).sqrt());
            cumulative += std::f64::consts::TAU * one_minus_cos;
            cones.push(Cone {
                axis,
                one_minus_cos,
                cumulative,
            });
        }
        cones
    }
}

/// Splits `tris` at the median of their centroids along the longest axis
/// of the centroids' bounds until `leaves` parts, each part's bounding
/// sphere (its corners' box centre, the farthest corner) pushed to `out`.
fn split(tris: &mut [[Vec3; 3]], leaves: usize, out: &mut Vec<(Vec3, Float)>) {
    if tris.is_empty() {
        return;
    }
    let bounds = |points: &mut dyn Iterator<Item = Vec3>| {
        points.fold(
            (
                Vec3::repeat(Float::INFINITY),
                Vec3::repeat(-Float::INFINITY),
            ),
            |(lo, hi), p| (lo.inf(&p), hi.sup(&p)),
        )
    };
    let centroid = |t: &[Vec3; 3]| (t[0] + t[1] + t[2]) / 3.0;
    if leaves <= 1 || tris.len() == 1 {
        let (lo, hi) = bounds(&mut tris.iter().flatten().copied());
        let centre = (lo + hi) / 2.0;
        let radius = tris
            .iter()
            .flatten()
            .map(|v| (v - centre).norm())
            .fold(0.0, Float::max);
        out.push((centre, radius));
        return;
    }
    let (lo, hi) = bounds(&mut tris.iter().map(centroid));
    let axis = (hi - lo).imax();
    let mid = tris.len() / 2;
    tris.select_nth_unstable_by(mid, |a, b| centroid(a)[axis].total_cmp(&centroid(b)[axis]));
    let (a, b) = tris.split_at_mut(mid);
    split(a, leaves / 2, out);
    split(b, leaves - leaves / 2, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;

    fn guide(spheres: Vec<(Vec3, Float)>) -> Guide {
        Guide { spheres }
    }

    /// Mean of `weight * g(dir)` over `k` seeded bounces at the origin
    /// (normal +z), per channel 0.
    fn mean(g: &Guide, k: usize, f: &dyn Fn(Vec3) -> Float) -> (Float, Float) {
        let n = Vec3::z();
        let mut rng = Pcg32::new(11, 5);
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..k {
            let u = [rng.uniform(), rng.uniform(), rng.uniform()];
            let x = match g.bounce(Vec3::zeros(), n, n, Rgb::splat(0.8), u) {
                Some((d, w)) => {
                    assert!(
                        w.0[0] <= 0.8 / (1.0 - Guide::SHARE) + 1e-12,
                        "weight {}",
                        w.0[0]
                    );
                    w.0[0] * f(d)
                }
                None => 0.0,
            };
            s += x;
            s2 += x * x;
        }
        let m = s / k as Float;
        (m, ((s2 / k as Float - m * m) / k as Float).sqrt())
    }

    /// The projected solid angle of a cone about the normal is `pi
    /// sin^2(theta)`: the guided estimate of `int (albedo / pi) cos [w in
    /// cone] dw` is `albedo sin^2(theta)`, and of the whole hemisphere
    /// `albedo`, with two overlapping tilted spheres in view.
    #[test]
    fn guided_bounces_are_unbiased() {
        let centre = Vec3::new(0.0, 0.0, 3.0);
        let g = guide(vec![(centre, 1.0), (Vec3::new(1.5, 0.5, 2.0), 0.8)]);
        let sin2: Float = 1.0 / 9.0;
        let in_cone = |d: Vec3| Float::from(d.dot(&centre.normalize()) >= (1.0 - sin2).sqrt());
        let (m, se) = mean(&g, 400_000, &in_cone);
        assert!((m - 0.8 * sin2).abs() < 4.0 * se, "cone {m} +- {se}");
        assert!(se < 0.01 * m);
        let (all, all_se) = mean(&g, 400_000, &|_| 1.0);
        assert!(
            (all - 0.8).abs() < 4.0 * all_se,
            "hemisphere {all} +- {all_se}"
        );
        // Half the bounces land in the cones: the cone's own estimate has a
        // far smaller error than a cosine bounce's.
        let (_, se_cos) = mean(&guide(Vec::new()), 400_000, &in_cone);
        assert!(se < 0.6 * se_cos, "guided {se} against cosine {se_cos}");
    }

    /// A point inside a cluster's sphere, or with every cone below its
    /// horizon, gets the cosine bounce (weight `albedo`).
    #[test]
    fn cones_out_of_view_give_the_cosine_bounce() {
        let g = guide(vec![
            (Vec3::new(0.0, 0.0, 0.5), 1.0),
            (Vec3::new(0.0, 0.0, -5.0), 1.0),
        ]);
        assert!(g.cones_in_view(Vec3::zeros(), Vec3::z()).is_empty());
        let n = Vec3::z();
        let (_, w) = g
            .bounce(Vec3::zeros(), n, n, Rgb::splat(0.5), [0.3, 0.7, 0.1])
            .unwrap();
        assert_eq!(w, Rgb::splat(0.5));
    }

    /// The clusters bound their triangles: every corner lies in some
    /// sphere, and there are at most [`Guide::CLUSTERS`] of them, each
    /// smaller than the whole set's.
    #[test]
    fn clusters_bound_their_triangles() {
        let mut rng = Pcg32::new(7, 3);
        let mut p = |s: Float| Vec3::new(rng.uniform() * 4.0, rng.uniform(), rng.uniform()) * s;
        let tris: Vec<[Vec3; 3]> = (0..500)
            .map(|_| {
                let c = p(1.0);
                [c + p(0.02), c + p(0.02), c + p(0.02)]
            })
            .collect();
        let g = Guide::of_triangles(tris.clone());
        assert_eq!(g.spheres.len(), Guide::CLUSTERS);
        for v in tris.iter().flatten() {
            let held = g
                .spheres
                .iter()
                .any(|(c, r)| (v - c).norm() <= r * (1.0 + 1e-12));
            assert!(held, "corner {v:?} outside every cluster");
        }
        assert!(g.spheres.iter().all(|&(_, r)| r < 0.6), "{:?}", g.spheres);
        assert!(Guide::of_triangles(Vec::new()).is_empty());
    }
}
