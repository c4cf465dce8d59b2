//! The points that stand for an area light in the caustics
//! ([`super::AreaLight::points`]): stratified sets over a flat emitter's
//! triangles (cosine lobes) and inside a sphere emitter's ball (isotropic
//! points), each rotated toroidally by the render's seed, so that the mean
//! over seeds converges to the emitter's integral (Cranley and Patterson
//! 1976).

use crate::math::{Float, Rgb, Vec3};
use crate::scene::Triangle;

use super::light::PointLight;

/// The toroidal shift of `seed` for the points standing for area lights:
/// three uniform numbers of a stream of their own, zero for seed 0 (the
/// default render keeps the unrotated sets).
pub fn point_rotation(seed: u64) -> [Float; 3] {
    if seed == 0 {
        return [0.0; 3];
    }
    let mut rng = crate::math::Pcg32::new(
        crate::render::sampling::derive_seed(0x6172_6561_2d70_7473, seed),
        7,
    );
    [rng.uniform(), rng.uniform(), rng.uniform()]
}

/// The `m` cosine lobes standing for a Lambertian emitter of `radiance`
/// over `tris`, at the [`stratified_points`] rotated by `shift`, each of
/// intensity `L A / m` along its triangle's geometric normal.
pub(super) fn lobe_points(
    tris: &[Triangle],
    radiance: Rgb,
    m: u32,
    shift: [Float; 3],
) -> Vec<PointLight> {
    let area: Float = tris.iter().map(Triangle::area).sum();
    let intensity = radiance * (area / m as Float);
    stratified_points(tris, m, [shift[0], shift[1]])
        .into_iter()
        .map(|(position, t)| PointLight {
            position,
            intensity,
            normal: Some(tris[t].geometric_normal()),
            spot: None,
        })
        .collect()
}

/// The `m` isotropic points of intensity `L pi r^2 / m` inside a sphere
/// emitter ([`ball_points`] rotated by `shift`).
pub(super) fn ball_lights(
    center: Vec3,
    radius: Float,
    radiance: Rgb,
    m: u32,
    shift: [Float; 3],
) -> Vec<PointLight> {
    let intensity = radiance * (std::f64::consts::PI * radius * radius / m as Float);
    ball_points(m, shift)
        .into_iter()
        .map(|q| PointLight {
            position: center + q * radius,
            intensity,
            normal: None,
            spot: None,
        })
        .collect()
}

/// `m` points spread uniformly by area over `tris`, each with the index of
/// its triangle: point `i` takes `u = (i + 1/2) / m + s_0` along the
/// cumulative area (which picks the triangle, then is rescaled to `[0, 1)`
/// within it) and `v = radical_inverse_2(i) + s_1`, both modulo 1, mapped
/// into the triangle by the uniform warp `b1 = 1 - sqrt(u)`, `b2 = v
/// sqrt(u)` (Shirley, "Graphics Gems" triangle sampling). Stratified along
/// `u`, a Hammersley set in `(u, v)` under the toroidal shift `s`
/// ([`super::AreaLight::redraw_points`]). Where a triangle gets only a few points
/// (a disk's fan of slivers) they are not stratified within it: the error
/// then falls more slowly with `m` (BENCHMARKS.md, "Area lights").
pub fn stratified_points(tris: &[Triangle], m: u32, shift: [Float; 2]) -> Vec<(Vec3, usize)> {
    let areas: Vec<Float> = tris.iter().map(Triangle::area).collect();
    let total: Float = areas.iter().sum();
    let mut out = Vec::with_capacity(m as usize);
    if tris.is_empty() || total <= 0.0 {
        return out;
    }
    // The running sums of the areas before each triangle.
    let before: Vec<Float> = areas
        .iter()
        .scan(0.0, |sum, a| {
            let b = *sum;
            *sum += a;
            Some(b)
        })
        .collect();
    for i in 0..m {
        let target = ((i as Float + 0.5) / m as Float + shift[0]).fract() * total;
        // The last triangle whose running sum is not above the target.
        let t = (before[1..].partition_point(|&b| b <= target)).min(tris.len() - 1);
        let u = ((target - before[t]) / areas[t]).clamp(0.0, 1.0);
        let v = (crate::render::sampling::radical_inverse_2(i) + shift[1]).fract();
        let su = u.sqrt();
        let (b1, b2) = (1.0 - su, v * su);
        out.push((tris[t].point(b1, b2), t));
    }
    out
}

/// `m` points of the unit ball whose projection onto any plane through
/// its centre is uniform over the unit disc: volume density proportional
/// to `1 / sqrt(1 - s^2)` at radius `s` (the chord through a point of the
/// disc at distance `rho` then has weight `pi` whatever `rho`). With `s =
/// sin t` the radial density is `sin^2 t` on `[0, pi/2]`, of distribution
/// `(t - sin t cos t) / (pi / 2)`, inverted by bisection. Directions are a
/// spherical Fibonacci set (Swinbank and Purser 2006), radii stratified by
/// the base-2 radical inverse of the index, so that the two do not align;
/// the three (`z`, `phi` and the radius) are shifted modulo 1 by `shift`
/// ([`super::AreaLight::redraw_points`]), which keeps each point's density.
pub fn ball_points(m: u32, shift: [Float; 3]) -> Vec<Vec3> {
    let golden = (5.0_f64.sqrt() - 1.0) / 2.0;
    (0..m)
        .map(|i| {
            let z = 1.0 - 2.0 * ((i as Float + 0.5) / m as Float + shift[0]).fract();
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * (i as Float * golden + shift[1]).fract();
            let dir = Vec3::new(rho * phi.cos(), rho * phi.sin(), z);
            let u = (crate::render::sampling::radical_inverse_2(i) + 0.5 / m as Float + shift[2])
                .fract();
            let cdf = |t: Float| (t - t.sin() * t.cos()) / std::f64::consts::FRAC_PI_2;
            let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if cdf(mid) < u {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            dir * (0.5 * (lo + hi)).sin()
        })
        .collect()
}

/// The rectangle `[0, w] x [0, 1]` in the plane `z = 0` as two triangles
/// facing `+z`, split along its diagonal from the origin.
#[cfg(test)]
pub(crate) fn rectangle(w: Float) -> [Triangle; 2] {
    let (a, b, c, d) = (
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(w, 0.0, 0.0),
        Vec3::new(w, 1.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
    );
    [Triangle::facing_z([a, b, c]), Triangle::facing_z([a, c, d])]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::AreaLight;

    #[test]
    fn ball_points_project_uniformly_onto_every_disc() {
        // Projected along any axis, a uniform disc: the share within radius
        // rho is rho^2, so the mean of rho^2 is 1/2 and of rho^4 is 1/3.
        for shift in [[0.0; 3], point_rotation(5)] {
            ball_points_project_uniformly(&ball_points(4096, shift));
        }
        // A sphere's points carry its intensity L pi r^2 in all.
        let s = AreaLight::sphere(
            "s".into(),
            Vec::new(),
            Rgb::splat(2.0),
            Vec3::zeros(),
            0.5,
            16,
        );
        let total: Float = s.points.iter().map(|p| p.intensity.0[0]).sum();
        assert!((total - 2.0 * std::f64::consts::PI * 0.25).abs() < 1e-12);
    }

    fn ball_points_project_uniformly(pts: &[Vec3]) {
        assert!(pts.iter().all(|p| p.norm() <= 1.0));
        for axis in [
            Vec3::z(),
            Vec3::x(),
            Vec3::new(1.0, 2.0, -0.5).normalize(),
            Vec3::new(-0.3, 0.1, 0.9).normalize(),
        ] {
            let rho2: Vec<Float> = pts
                .iter()
                .map(|p| (p - axis * p.dot(&axis)).norm_squared())
                .collect();
            let m2 = rho2.iter().sum::<Float>() / rho2.len() as Float;
            let m4 = rho2.iter().map(|r| r * r).sum::<Float>() / rho2.len() as Float;
            assert!((m2 - 0.5).abs() < 0.01, "{axis:?}: {m2}");
            assert!((m4 - 1.0 / 3.0).abs() < 0.01, "{axis:?}: {m4}");
            // Centred, too.
            let c = pts.iter().fold(Vec3::zeros(), |s, p| s + p) / pts.len() as Float;
            assert!(c.norm() < 0.01, "{c:?}");
        }
    }

    #[test]
    fn stratified_points_cover_a_square_evenly() {
        // The unit square as two triangles: points spread evenly over both.
        let tris = rectangle(1.0);
        let pts = stratified_points(&tris, 64, [0.0; 2]);
        assert_eq!(pts.len(), 64);
        // Each triangle gets half; every point inside the square.
        let below = pts.iter().filter(|(p, _)| p.y <= p.x).count();
        assert_eq!(below, 32);
        assert!(pts.iter().all(|(p, t)| (0.0..=1.0).contains(&p.x)
            && (0.0..=1.0).contains(&p.y)
            && (*t == 0) == (p.y <= p.x)));
        // The centroid of the set is near the square's centre.
        let mean = pts.iter().fold(Vec3::zeros(), |s, (p, _)| s + p) / 64.0;
        assert!((mean - Vec3::new(0.5, 0.5, 0.0)).norm() < 0.05, "{mean:?}");
    }

    #[test]
    fn rotated_points_are_uniform_one_by_one_and_stratified_together() {
        // A 2 x 1 rectangle as two triangles of unequal shape. Over 4,000
        // rotations, each point of a 4-point set is uniform by area: its
        // mean is the centroid and its x uniform on [0, 2] (the share of
        // x < 1/2 is 1/4), to 4 standard errors; within one rotation the
        // set stays one point per quarter of the area (stratified along u).
        let tris = rectangle(2.0);
        let n = 4000;
        let mut mean = [Vec3::zeros(); 4];
        let mut left = [0usize; 4];
        for seed in 1..=n {
            let pts = stratified_points(&tris, 4, {
                let r = point_rotation(seed);
                [r[0], r[1]]
            });
            let per_triangle = pts.iter().filter(|(_, t)| *t == 0).count();
            assert_eq!(per_triangle, 2, "seed {seed}: {pts:?}");
            for (i, (p, _)) in pts.iter().enumerate() {
                mean[i] += p / n as Float;
                left[i] += usize::from(p.x < 0.5);
            }
        }
        let se_x = (1.0 / 3.0 / n as Float).sqrt(); // var of U(0, 2)
        let se_share = (0.25 * 0.75 / n as Float).sqrt();
        for i in 0..4 {
            assert!((mean[i].x - 1.0).abs() < 4.0 * se_x, "{i}: {:?}", mean[i]);
            assert!((mean[i].y - 0.5).abs() < 4.0 * se_x, "{i}: {:?}", mean[i]);
            let share = left[i] as Float / n as Float;
            assert!((share - 0.25).abs() < 4.0 * se_share, "{i}: {share}");
        }
        // Seed 0 keeps the unrotated set; other seeds move it.
        assert_eq!(point_rotation(0), [0.0; 3]);
        assert_ne!(point_rotation(1), point_rotation(2));
        let mut l = AreaLight::new("r".into(), tris.to_vec(), Rgb::splat(1.0), 16);
        let before = l.points.clone();
        l.rotate_points(0);
        assert_eq!(l.points, before);
        l.rotate_points(3);
        assert_eq!(l.points.len(), 16);
        assert!(
            l.points
                .iter()
                .zip(&before)
                .all(|(p, q)| p.position != q.position)
        );
        let flux = |ps: &[PointLight]| ps.iter().map(|p| p.intensity.0[0]).sum::<Float>();
        assert!((flux(&l.points) - flux(&before)).abs() < 1e-12);
    }
}
