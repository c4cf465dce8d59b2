//! Exact Fresnel equations for unpolarized light.
//!
//! Sources: Born and Wolf, *Principles of Optics*, sec. 1.5.2 (dielectric);
//! pbrt-v3 sec. 8.2.1 and its `FrConductor` (conductor, complex index).

use crate::math::{Float, Rgb};

/// The reflectance of a smooth dielectric interface.
///
/// `cos_i` is the cosine between the incident direction (pointing away from
/// the surface, on the incident side) and the normal on that side, in
/// [0, 1]; `eta` is the index of the transmitted side over the incident
/// side. With `sin_t = sin_i / eta` (total internal reflection when it
/// exceeds 1, reflectance 1):
///
/// `r_s = (cos_i - eta cos_t) / (cos_i + eta cos_t)`,
/// `r_p = (eta cos_i - cos_t) / (eta cos_i + cos_t)`, `F = (r_s^2 + r_p^2) / 2`.
pub fn dielectric_reflectance(cos_i: Float, eta: Float) -> Float {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The cosine of the refracted direction for `cos_i` and relative index
/// `eta` (transmitted over incident), or `None` under total internal reflection.
pub fn refracted_cos(cos_i: Float, eta: Float) -> Option<Float> {
    let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (eta * eta);
    (sin2_t < 1.0).then(|| (1.0 - sin2_t).sqrt())
}

/// The reflectance of a smooth conductor with complex relative index
/// `eta + i k`, at incidence cosine `cos_i` in [0, 1] (exact, unpolarized).
pub fn conductor_reflectance_scalar(cos_i: Float, eta: Float, k: Float) -> Float {
    let c = cos_i.clamp(0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let e2 = eta * eta;
    let k2 = k * k;
    let t0 = e2 - k2 - s2;
    let a2b2 = (t0 * t0 + 4.0 * e2 * k2).sqrt();
    let t1 = a2b2 + c2;
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let t2 = 2.0 * c * a;
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + s2 * s2;
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    0.5 * (rp + rs)
}

/// [`conductor_reflectance_scalar`] per RGB channel.
pub fn conductor_reflectance(cos_i: Float, eta: Rgb, k: Rgb) -> Rgb {
    Rgb([
        conductor_reflectance_scalar(cos_i, eta.0[0], k.0[0]),
        conductor_reflectance_scalar(cos_i, eta.0[1], k.0[1]),
        conductor_reflectance_scalar(cos_i, eta.0[2], k.0[2]),
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_incidence() {
        // ((n1 - n2) / (n1 + n2))^2 = (0.5 / 2.5)^2 = 0.04.
        assert!((dielectric_reflectance(1.0, 1.5) - 0.04).abs() < 1e-15);
        assert!((dielectric_reflectance(1.0, 1.0 / 1.5) - 0.04).abs() < 1e-15);
        // Conductor at normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
        let (n, k) = (0.2, 3.9);
        let want = ((n - 1.0) * (n - 1.0) + k * k) / ((n + 1.0) * (n + 1.0) + k * k);
        assert!((conductor_reflectance_scalar(1.0, n, k) - want).abs() < 1e-12);
        // A conductor with k = 0 is a dielectric.
        for c in [0.1, 0.5, 0.9] {
            let d = dielectric_reflectance(c, 1.5);
            assert!((conductor_reflectance_scalar(c, 1.5, 0.0) - d).abs() < 1e-12);
        }
    }

    #[test]
    fn brewster_angle_has_no_p_reflection() {
        // At Brewster's angle tan(theta) = eta, r_p = 0, so F = r_s^2 / 2 with
        // r_s = (cos_i - eta cos_t)/(cos_i + eta cos_t) and theta_i + theta_t = 90 deg.
        let eta: Float = 1.5;
        let theta = eta.atan();
        let (ci, ct) = (theta.cos(), theta.sin());
        let rs = (ci - eta * ct) / (ci + eta * ct);
        assert!((dielectric_reflectance(ci, eta) - 0.5 * rs * rs).abs() < 1e-14);
    }

    #[test]
    fn total_internal_reflection() {
        // From glass (1.5) into air: critical angle asin(1/1.5).
        let eta = 1.0 / 1.5;
        let crit = (1.0f64 / 1.5).asin();
        assert_eq!(dielectric_reflectance((crit + 0.01).cos(), eta), 1.0);
        assert!(dielectric_reflectance((crit - 0.01).cos(), eta) < 1.0);
        assert!(refracted_cos((crit + 0.01).cos(), eta).is_none());
        assert_eq!(dielectric_reflectance(0.0, 1.5), 1.0);
    }
}
