//! Microfacet distributions: the normal distribution `D`, Smith's
//! shadowing-masking `G` and the sampling of microfacet normals, as
//! Mitsuba 3's `MicrofacetDistribution` defines them (Walter et al. 2007,
//! "Microfacet models for refraction through rough surfaces"; Heitz 2018,
//! "Sampling the GGX distribution of visible normals").
//!
//! Every vector is in the local shading frame (`z` the shading normal) and
//! of unit length. With `alpha_u`, `alpha_v` the roughness along the two
//! tangents and `m` a microfacet normal (`m.z > 0`):
//!
//! - Beckmann: `D(m) = exp(-(m_x^2/a_u^2 + m_y^2/a_v^2) / m_z^2) / (pi a_u a_v m_z^4)`;
//! - GGX: `D(m) = 1 / (pi a_u a_v (m_x^2/a_u^2 + m_y^2/a_v^2 + m_z^2)^2)`;
//!
//! both normalized as `int D(m) m_z dm = 1` (per unit solid angle of `m`).
//! Smith's `G1(v, m)` is GGX's closed form `2 / (1 + sqrt(1 + a^2 tan^2))`
//! and, for Beckmann, Walter's rational fit of it (Mitsuba's); `G(wi, wo,
//! m) = G1(wi, m) G1(wo, m)`, zero where `v` sees the back of `m`.
//!
//! Written here: no maintained Rust crate implements microfacet BSDFs
//! outside a whole renderer.

use crate::math::{Float, Vec3};
use crate::scene::{Distribution, Roughness};

use std::f64::consts::PI;

/// `alpha^2` along the projection of `v` on the tangent plane, over
/// `v_z^2`: `(a_u^2 v_x^2 + a_v^2 v_y^2) / v_z^2`, with the plane part.
fn projected(r: &Roughness, v: Vec3) -> (Float, Float) {
    let xy = (r.alpha_u * v.x).powi(2) + (r.alpha_v * v.y).powi(2);
    (xy, xy / (v.z * v.z))
}

/// The normal distribution `D(m)` (per unit solid angle; zero below the
/// surface).
pub fn d(r: &Roughness, m: Vec3) -> Float {
    if m.z <= 0.0 {
        return 0.0;
    }
    let (au, av) = (r.alpha_u, r.alpha_v);
    let cos2 = m.z * m.z;
    let e = (m.x / au).powi(2) + (m.y / av).powi(2);
    let v = match r.distribution {
        Distribution::Beckmann => (-e / cos2).exp() / (PI * au * av * cos2 * cos2),
        Distribution::Ggx => 1.0 / (PI * au * av * (e + cos2).powi(2)),
    };
    if v.is_finite() { v } else { 0.0 }
}

/// Smith's shadowing-masking of one direction `v` for the microfacet `m`.
pub fn smith_g1(r: &Roughness, v: Vec3, m: Vec3) -> Float {
    if v.dot(&m) * v.z <= 0.0 {
        return 0.0;
    }
    let (xy, tan2) = projected(r, v);
    if xy == 0.0 {
        return 1.0;
    }
    match r.distribution {
        Distribution::Beckmann => {
            let a = 1.0 / tan2.sqrt();
            if a >= 1.6 {
                1.0
            } else {
                let a2 = a * a;
                (3.535 * a + 2.181 * a2) / (1.0 + 2.276 * a + 2.577 * a2)
            }
        }
        Distribution::Ggx => 2.0 / (1.0 + (1.0 + tan2).sqrt()),
    }
}

/// Smith's separable `G(wi, wo, m) = G1(wi, m) G1(wo, m)`.
pub fn g(r: &Roughness, wi: Vec3, wo: Vec3, m: Vec3) -> Float {
    smith_g1(r, wi, m) * smith_g1(r, wo, m)
}

/// Whether `r` draws visible normals: GGX with `sample_visible`. Beckmann
/// draws `D(m) m_z` whatever `sample_visible` says (Mitsuba draws
/// Beckmann's own visible normals; the expectation is the same, only the
/// variance differs: drawing Beckmann's from GGX's visible normals of the
/// same roughness doubled the error of a rough glass cube at 64 paths).
fn visible(r: &Roughness) -> bool {
    r.sample_visible && r.distribution == Distribution::Ggx
}

/// The density (per unit solid angle of `m`) with which [`sample`] draws
/// `m` seen from `wi` (`wi.z > 0`): `G1(wi, m) max(0, wi.m) D(m) / wi.z`
/// for visible normals, `D(m) m_z` otherwise.
pub fn pdf(r: &Roughness, wi: Vec3, m: Vec3) -> Float {
    if visible(r) {
        if wi.z <= 0.0 {
            return 0.0;
        }
        smith_g1(r, wi, m) * wi.dot(&m).max(0.0) * d(r, m) / wi.z
    } else {
        d(r, m) * m.z.max(0.0)
    }
}

/// A microfacet normal seen from `wi` (`wi.z > 0`) for the uniform numbers
/// `u`, drawn with [`pdf`]'s density.
pub fn sample(r: &Roughness, wi: Vec3, u: [Float; 2]) -> Vec3 {
    if visible(r) {
        return sample_visible_ggx(r, wi, u);
    }
    let (au, av) = (r.alpha_u, r.alpha_v);
    // The azimuth, then `alpha^2` along it (Walter 2007, eq. 28 and 35,
    // extended to two roughnesses as Mitsuba does).
    let (phi, alpha2) = if au == av {
        (2.0 * PI * u[1], au * au)
    } else {
        let mut phi = (av / au * (PI + 2.0 * PI * u[1]).tan()).atan();
        phi += PI * (2.0 * u[1] + 0.5).floor();
        let (s, c) = phi.sin_cos();
        (phi, 1.0 / ((c / au).powi(2) + (s / av).powi(2)))
    };
    let tan2 = match r.distribution {
        Distribution::Beckmann => -alpha2 * (1.0 - u[0]).max(Float::MIN_POSITIVE).ln(),
        Distribution::Ggx => alpha2 * u[0] / (1.0 - u[0]).max(Float::MIN_POSITIVE),
    };
    let cos = 1.0 / (1.0 + tan2).sqrt();
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (s, c) = phi.sin_cos();
    Vec3::new(sin * c, sin * s, cos)
}

/// Heitz's (2018) sampling of GGX's visible normals: the view stretched to
/// the unit-roughness configuration, a point of the projected hemisphere,
/// and the normal unstretched.
fn sample_visible_ggx(r: &Roughness, wi: Vec3, u: [Float; 2]) -> Vec3 {
    let (au, av) = (r.alpha_u, r.alpha_v);
    let vh = Vec3::new(au * wi.x, av * wi.y, wi.z).normalize();
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 {
        Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt()
    } else {
        Vec3::x()
    };
    let t2 = vh.cross(&t1);
    let rad = u[0].sqrt();
    let phi = 2.0 * PI * u[1];
    let p1 = rad * phi.cos();
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * rad * phi.sin();
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    Vec3::new(au * nh.x, av * nh.y, nh.z.max(1e-12)).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;

    fn rough(distribution: Distribution, au: Float, av: Float, visible: bool) -> Roughness {
        Roughness {
            distribution,
            alpha_u: au,
            alpha_v: av,
            sample_visible: visible,
        }
    }

    /// `int D(m) m_z dm = 1` and, for visible normals, `int G1(v, m)
    /// max(0, v.m) D(m) dm = v_z` (Heitz 2014, eq. 2 and 18; the Beckmann
    /// fit of `G1` to 1%), by a midpoint rule over the hemisphere.
    #[test]
    fn distributions_are_normalized() {
        let v = Vec3::new(0.6, 0.2, 0.4).normalize();
        for dist in [Distribution::Beckmann, Distribution::Ggx] {
            for (au, av) in [(0.3, 0.3), (0.2, 0.5), (0.8, 0.8)] {
                let r = rough(dist, au, av, false);
                let (nt, np) = (1500, 300);
                let (mut norm, mut proj) = (0.0, 0.0);
                for i in 0..nt {
                    let th = (i as Float + 0.5) / nt as Float * PI / 2.0;
                    for j in 0..np {
                        let ph = (j as Float + 0.5) / np as Float * 2.0 * PI;
                        let m = Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                        let dw = th.sin() * (PI / 2.0 / nt as Float) * (2.0 * PI / np as Float);
                        norm += d(&r, m) * m.z * dw;
                        proj += smith_g1(&r, v, m) * v.dot(&m).max(0.0) * d(&r, m) * dw;
                    }
                }
                assert!((norm - 1.0).abs() < 2e-3, "{dist:?} {au} {av}: {norm}");
                let tol = if dist == Distribution::Ggx {
                    3e-3
                } else {
                    1.5e-2
                };
                assert!((proj / v.z - 1.0).abs() < tol, "{dist:?} {au} {av}: {proj}");
            }
        }
    }

    /// `int h(m) dm` over the hemisphere by a midpoint rule.
    fn integrate(h: &dyn Fn(Vec3) -> Float) -> Float {
        let (nt, np) = (1200, 240);
        let mut sum = 0.0;
        for i in 0..nt {
            let th = (i as Float + 0.5) / nt as Float * PI / 2.0;
            for j in 0..np {
                let ph = (j as Float + 0.5) / np as Float * 2.0 * PI;
                let m = Vec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
                sum += h(m) * th.sin() * (PI / 2.0 / nt as Float) * (2.0 * PI / np as Float);
            }
        }
        sum
    }

    /// Each sampler draws with its stated density: the mean of `h(m) /
    /// pdf(m)` over draws is `int h` over where the density is positive,
    /// for a test function `h = D(m) m_z (1 + m_x + m_y^2)`.
    #[test]
    fn samplers_draw_with_their_density() {
        let wi = Vec3::new(-0.3, 0.5, 0.7).normalize();
        let mut rng = Pcg32::new(11, 5);
        for (dist, vis) in [
            (Distribution::Beckmann, false),
            (Distribution::Beckmann, true),
            (Distribution::Ggx, false),
            (Distribution::Ggx, true),
        ] {
            for (au, av) in [(0.25, 0.25), (0.15, 0.6)] {
                let r = rough(dist, au, av, vis);
                let h = |m: Vec3| {
                    if pdf(&r, wi, m) > 0.0 {
                        d(&r, m) * m.z * (1.0 + m.x + m.y * m.y)
                    } else {
                        0.0
                    }
                };
                let want = integrate(&h);
                let k = 200_000;
                let (mut sum, mut sum2) = (0.0, 0.0);
                for _ in 0..k {
                    let m = sample(&r, wi, [rng.uniform(), rng.uniform()]);
                    assert!((m.norm() - 1.0).abs() < 1e-9 && m.z > 0.0);
                    let p = pdf(&r, wi, m);
                    let w = if p > 0.0 { h(m) / p } else { 0.0 };
                    sum += w;
                    sum2 += w * w;
                }
                let mean = sum / k as Float;
                let se = ((sum2 / k as Float - mean * mean) / k as Float).sqrt();
                assert!(
                    (mean - want).abs() < 4.0 * se + 2e-3,
                    "{dist:?} {vis} {au} {av}: {mean} +- {se} against {want}"
                );
            }
        }
    }
}
