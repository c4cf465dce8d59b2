//! Diffuse scattering: the one place where a Lambertian bounce is sampled,
//! for camera paths (radiance) and photons (flux) alike.
//!
//! The direction leaving the surface is drawn with density `|w.n_s| / pi`
//! about the shading normal (Malley's method: a uniform point of the unit
//! disk lifted to the hemisphere), so that the Lambertian BRDF `albedo /
//! pi` times the cosine over the density is `albedo`. A flux carried from
//! the light also takes Veach's (1997, eq. 5.17) shading-normal correction
//! of the adjoint BSDF, `|w_i.n_s| |w_o.n_g| / (|w_i.n_g| |w_o.n_s|)`, the
//! factor [`super::camera_weight`] applies at the camera connection. A
//! direction below the geometric surface carries nothing (the wrong-side
//! rule of [`super::scatter()`]).

use crate::math::{Float, Frame, Rgb, Vec3};

use super::Carried;

/// A direction of the hemisphere about the unit normal `n`, drawn with
/// density `cos / pi` (per unit solid angle) from the unit square `u`.
pub fn cosine_direction(n: Vec3, u: [Float; 2]) -> Vec3 {
    let r = u[0].sqrt();
    let phi = 2.0 * std::f64::consts::PI * u[1];
    let z = (1.0 - u[0]).max(0.0).sqrt();
    Frame::from_normal(n).to_world(Vec3::new(r * phi.cos(), r * phi.sin(), z))
}

/// One Lambertian bounce at a point with normals `ng`, `ns` on the side
/// the path arrives from (`wi` the unit direction back along it): the
/// leaving direction and the factor the carried quantity is scaled by
/// (`albedo`, times the adjoint correction for [`Carried::Flux`]), or
/// `None` when the drawn direction leaves below the geometric surface.
pub fn bounce(
    ng: Vec3,
    ns: Vec3,
    wi: Vec3,
    albedo: Rgb,
    carried: Carried,
    u: [Float; 2],
) -> Option<(Vec3, Rgb)> {
    let dir = cosine_direction(ns, u);
    let cos_go = dir.dot(&ng);
    if cos_go <= 0.0 {
        return None;
    }
    let weight = match carried {
        Carried::Radiance => albedo,
        Carried::Flux => match super::shading_correction(wi, dir, ns, ng) {
            c if c > 0.0 => albedo * c,
            _ => return None,
        },
    };
    Some((dir, weight))
}

/// Russian roulette on a path's `throughput` relative to what it started
/// with: survival with probability `q = min(1, max channel)` and the
/// throughput divided by `q` (so the estimate stays unbiased and its
/// weight stays at most the start's), `None` when the path ends.
pub fn roulette(throughput: Rgb, u: Float) -> Option<Rgb> {
    let q = throughput.max_channel().min(1.0);
    if q <= 0.0 || u >= q {
        return None;
    }
    Some(throughput * (1.0 / q))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;

    /// The cosine density integrates `cos` to `pi` times its mean: the mean
    /// of `cos` over draws is `2/3` (`int cos^2 / pi = 2/3`), and every
    /// draw lies in the hemisphere.
    #[test]
    fn cosine_directions_have_the_cosine_density() {
        let n = Vec3::new(0.3, -0.5, 0.8).normalize();
        let mut rng = Pcg32::new(3, 1);
        let k = 200_000;
        let mut sum = 0.0;
        for _ in 0..k {
            let d = cosine_direction(n, [rng.uniform(), rng.uniform()]);
            assert!((d.norm() - 1.0).abs() < 1e-12);
            let c = d.dot(&n);
            assert!(c >= 0.0);
            sum += c;
        }
        let mean = sum / k as Float;
        // Standard deviation of cos under the density: sqrt(1/2 - 4/9).
        let se = (0.5f64 - 4.0 / 9.0).sqrt() / (k as Float).sqrt();
        assert!((mean - 2.0 / 3.0).abs() < 4.0 * se, "mean cos {mean}");
    }

    /// With equal normals the flux and radiance weights are the albedo;
    /// with a tilted shading normal the flux weight is the adjoint
    /// correction times the albedo.
    #[test]
    fn the_adjoint_correction_is_one_on_flat_surfaces() {
        let ng = Vec3::z();
        let wi = Vec3::new(0.6, 0.0, 0.8);
        let a = Rgb::new(0.2, 0.5, 0.9);
        let (d, w) = bounce(ng, ng, wi, a, Carried::Flux, [0.3, 0.7]).unwrap();
        assert!(d.z > 0.0);
        assert_eq!(w, a);
        let ns = Vec3::new(0.2, 0.0, 1.0).normalize();
        let (d, w) = bounce(ng, ns, wi, a, Carried::Flux, [0.3, 0.7]).unwrap();
        let want = wi.dot(&ns) * d.dot(&ng) / (wi.dot(&ng) * d.dot(&ns));
        assert!((w.0[1] / a.0[1] - want).abs() < 1e-14);
        let (_, w) = bounce(ng, ns, wi, a, Carried::Radiance, [0.3, 0.7]).unwrap();
        assert_eq!(w, a);
    }

    /// Roulette keeps the expectation: `E[weight] = throughput`.
    #[test]
    fn roulette_is_unbiased() {
        let t = Rgb::new(0.3, 0.6, 0.45);
        let mut rng = Pcg32::new(9, 2);
        let k = 100_000;
        let mut sum = Rgb::ZERO;
        for _ in 0..k {
            if let Some(w) = roulette(t, rng.uniform()) {
                assert!(w.max_channel() <= 1.0 + 1e-12);
                sum += w;
            }
        }
        let mean = sum * (1.0 / k as Float);
        // Bernoulli(0.6) times 1/0.6: standard deviation sqrt(q(1-q))/q * t.
        let se = (0.6f64 * 0.4).sqrt() / 0.6 / (k as Float).sqrt();
        for c in 0..3 {
            assert!((mean.0[c] - t.0[c]).abs() < 4.0 * se * t.0[c], "{mean:?}");
        }
    }
}
