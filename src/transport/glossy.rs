//! Glossy scattering: the non-delta lobes of rough conductors, rough
//! dielectrics and plastics, as Mitsuba 3's `roughconductor`,
//! `roughdielectric`, `plastic` and `roughplastic` define them. The camera's
//! paths connect these lobes to the lights and sample them
//! (`render::glossy`); no deterministic chain passes through them.
//!
//! Everything is in the local shading frame of the point (`z` the shading
//! normal on the side of `wo`, the unit direction back along the camera
//! path; `wi` the one towards the light), in radiance mode. [`eval`] is
//! the BSDF times the cosine, `f(wo, wi) |wi.z|` (sr^-1), so that the
//! radiance a light of radiance `L` from `wi` sends along `wo` is
//! `eval * L dw`; [`pdf`] the density of [`sample`]'s directions (per
//! unit solid angle). With `D`, `G` of [`super::microfacet`] and `h` the
//! half vector:
//!
//! - rough conductor: `F_c(wo.h) D(h) G / (4 wo.z)` (Walter 2007, eq. 20);
//! - rough dielectric, reflection: `F(wo.h) D G / (4 wo.z)`; refraction
//!   (`h = normalize(wo + eta wi)`, `eta` the index on `wi`'s side over
//!   `wo`'s): `(1 - F) D G |wo.h| |wi.h| / (wo.z (wo.h + eta wi.h)^2)`
//!   (Walter 2007, eq. 21 with the radiance's `1/eta^2`);
//! - plastic: the base `d / (1 - F_dr d?) * (1 - F_i)(1 - F_o) wi.z / (pi
//!   eta^2)` under a smooth coating (whose delta reflection is
//!   [`super::scatter()`]'s), and under a rough one the coating's microfacet
//!   reflection plus the base with the coating's transmittances `T(wo.z)
//!   T(wi.z)` in place of `(1 - F)` (Mitsuba 3's `plastic.cpp` and
//!   `roughplastic.cpp`; [`coat`]).

use crate::contribution::fresnel;
use crate::math::{Float, Rgb, Vec3};
use crate::scene::{Coat, Material, Roughness};

use super::microfacet;

use std::f64::consts::FRAC_1_PI;

/// A glossy lobe at a point: the material with the base's reflectance at
/// the point and the side the path arrives from.
#[derive(Clone, Copy, Debug)]
pub struct Lobe<'a> {
    /// The material (one that [`Material::is_glossy`]).
    pub material: &'a Material,
    /// A plastic's base reflectance at the point (unused otherwise).
    pub diffuse: Rgb,
    /// True when `wo` lies on the geometric normal's side.
    pub front: bool,
}

impl Lobe<'_> {
    /// A rough dielectric's relative index on `wi`'s far side over `wo`'s
    /// (1 for any other material).
    fn eta(&self) -> Float {
        match self.material {
            Material::RoughDielectric {
                int_ior, ext_ior, ..
            } => relative(*int_ior, *ext_ior, self.front),
            _ => 1.0,
        }
    }
}

/// A direction drawn from a lobe.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// The unit direction, local.
    pub wi: Vec3,
    /// `eval / pdf` (per channel).
    pub weight: Rgb,
}

/// Entries of a rough coating's transmittance table (Mitsuba's
/// `MTS_ROUGH_TRANSMITTANCE_RES`).
const TABLE: usize = 64;

/// Points per axis of the quadrature of [`albedos`].
const QUADRATURE: usize = 48;

/// Mitsuba 3's `fresnel_diffuse_reflectance`: the hemispherical mean
/// `int F(cos) 2 cos dcos` of a dielectric boundary of relative index
/// `eta`, by the fits of Egan and Hilgeman (1973; `eta < 1`) and d'Eon and
/// Irving (2011).
pub fn diffuse_fresnel(eta: Float) -> Float {
    if eta < 1.0 {
        -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta
    } else {
        let x = 1.0 / eta;
        0.919317 + x * (-3.4793 + x * (6.75335 + x * (-7.80989 + x * (4.98554 - 1.36881 * x))))
    }
}

/// The directional albedos of a rough dielectric boundary seen at `cos =
/// wo.z`, its reflection `int F D G / (4 wo.z) dwi` and its transmission
/// of flux (Mitsuba's `eval_reflectance` and `eval_transmittance`; their
/// sum is below one, the energy microfacets lose to their single
/// scattering), by a midpoint rule over the unit square of normals drawn
/// with `D(h) h_z`: each branch's weight is its Fresnel share times `G
/// |wo.h| / (wo.z h_z)` (Walter 2007, eq. 41).
fn albedos(r: &Roughness, cos: Float, eta: Float) -> (Float, Float) {
    let cos = cos.max(1e-6);
    let wo = Vec3::new((1.0 - cos * cos).max(0.0).sqrt(), 0.0, cos);
    let r = Roughness {
        sample_visible: false,
        ..*r
    };
    let (mut refl, mut trans) = (0.0, 0.0);
    for i in 0..QUADRATURE {
        for j in 0..QUADRATURE {
            let u = [
                (i as Float + 0.5) / QUADRATURE as Float,
                (j as Float + 0.5) / QUADRATURE as Float,
            ];
            let h = microfacet::sample(&r, wo, u);
            let c = wo.dot(&h);
            if c <= 0.0 {
                continue;
            }
            let f = fresnel::dielectric_reflectance(c, eta);
            let w = c / (cos * h.z);
            let wi = reflect(wo, h);
            if wi.z > 0.0 {
                refl += f * microfacet::g(&r, wo, wi, h) * w;
            }
            if let Some(wt) = refract(wo, h, eta).filter(|t| t.z < 0.0) {
                trans += (1.0 - f) * microfacet::g(&r, wo, wt, h) * w;
            }
        }
    }
    let n = (QUADRATURE * QUADRATURE) as Float;
    (refl / n, trans / n)
}

/// The coating tables of a plastic of relative index `eta` (coating over
/// outside) and `roughness`: a smooth coating's internal reflectance
/// [`diffuse_fresnel`]`(1 / eta)`; a rough one's transmittance `T(cos)` at
/// [`TABLE`] cosines and internal reflectance `2 mean(R'(cos) cos)` with
/// `R'` the reflectance from inside ([`albedos`]; Mitsuba 3's
/// precomputation).
pub fn coat(eta: Float, roughness: Option<&Roughness>) -> Coat {
    let Some(r) = roughness else {
        return Coat {
            transmittance: Vec::new(),
            internal: diffuse_fresnel(1.0 / eta),
        };
    };
    let mu = |i: usize| (i as Float / (TABLE - 1) as Float).max(1e-6);
    let transmittance = (0..TABLE).map(|i| albedos(r, mu(i), eta).1).collect();
    let internal = 2.0
        * (0..TABLE)
            .map(|i| albedos(r, mu(i), 1.0 / eta).0 * mu(i))
            .sum::<Float>()
        / TABLE as Float;
    Coat {
        transmittance,
        internal,
    }
}

/// A rough coating's transmittance at `cos`, interpolated in its table.
fn transmittance(coat: &Coat, cos: Float) -> Float {
    let t = &coat.transmittance;
    let x = cos.clamp(0.0, 1.0) * (t.len() - 1) as Float;
    let i = (x as usize).min(t.len() - 2);
    let w = x - i as Float;
    t[i] * (1.0 - w) + t[i + 1] * w
}

/// The relative index on `wi`'s far side over `wo`'s of a dielectric seen
/// from the `front` (outside) or not.
fn relative(int_ior: Float, ext_ior: Float, front: bool) -> Float {
    if front {
        int_ior / ext_ior
    } else {
        ext_ior / int_ior
    }
}

/// The mirror image of `wo` about the unit normal `m`.
fn reflect(wo: Vec3, m: Vec3) -> Vec3 {
    m * (2.0 * wo.dot(&m)) - wo
}

/// `wo` refracted through the microfacet `m` into relative index `eta`
/// (`None` under total internal reflection).
fn refract(wo: Vec3, m: Vec3, eta: Float) -> Option<Vec3> {
    let c = wo.dot(&m);
    let sin2 = (1.0 - c * c).max(0.0) / (eta * eta);
    if sin2 >= 1.0 {
        return None;
    }
    let ct = (1.0 - sin2).sqrt();
    Some(m * (c / eta - ct) - wo / eta)
}

/// The half vector of `wo` and `wi` on the side `z > 0`: of a reflection,
/// or of a refraction into relative index `eta`.
fn half(wo: Vec3, wi: Vec3, eta: Float) -> Option<Vec3> {
    let h = if wi.z > 0.0 { wo + wi } else { wo + wi * eta };
    let n = h.norm();
    if n == 0.0 || !n.is_finite() {
        return None;
    }
    let h = h / n;
    Some(if h.z < 0.0 { -h } else { h })
}

/// Whether the lobe reflects on the side it is met from.
fn lit(l: &Lobe) -> bool {
    l.front || !l.material.absorbs_behind(false)
}

/// A plastic base's reflectance over the coating's internal reflections,
/// `d / (1 - F_dr)` (`d / (1 - d F_dr)` when `nonlinear`), over `eta^2`.
fn base(d: Rgb, coat: &Coat, nonlinear: bool, eta: Float) -> Rgb {
    let f = coat.internal;
    let b = if nonlinear {
        d.map(|c| c / (1.0 - c * f))
    } else {
        d * (1.0 / (1.0 - f))
    };
    b * (1.0 / (eta * eta))
}

/// `f(wo, wi) |wi.z|` of the lobe (the module docs); `wo.z > 0`.
pub fn eval(l: &Lobe, wo: Vec3, wi: Vec3) -> Rgb {
    if wo.z <= 0.0 || !lit(l) {
        return Rgb::ZERO;
    }
    match l.material {
        Material::RoughConductor {
            eta,
            k,
            tint,
            roughness: r,
            ..
        } => {
            if wi.z <= 0.0 {
                return Rgb::ZERO;
            }
            let Some(h) = half(wo, wi, 1.0) else {
                return Rgb::ZERO;
            };
            let v = microfacet::d(r, h) * microfacet::g(r, wo, wi, h) / (4.0 * wo.z);
            // (Mitsuba's `material none`: a perfect reflector.)
            let f = if eta.is_black() {
                Rgb::ONE
            } else {
                fresnel::conductor_reflectance(wo.dot(&h), *eta, *k)
            };
            f * *tint * v
        }
        Material::RoughDielectric {
            tint, roughness: r, ..
        } => {
            let eta = l.eta();
            let Some(h) = half(wo, wi, eta) else {
                return Rgb::ZERO;
            };
            let (ch, ih) = (wo.dot(&h), wi.dot(&h));
            if ch <= 0.0 {
                return Rgb::ZERO;
            }
            let dg = microfacet::d(r, h) * microfacet::g(r, wo, wi, h);
            let f = fresnel::dielectric_reflectance(ch, eta);
            if wi.z > 0.0 {
                tint[0] * (f * dg / (4.0 * wo.z))
            } else {
                let den = ch + eta * ih;
                if den == 0.0 {
                    return Rgb::ZERO;
                }
                tint[1] * ((1.0 - f) * dg * (ch * ih).abs() / (wo.z * den * den))
            }
        }
        Material::Plastic {
            int_ior,
            ext_ior,
            tint,
            nonlinear,
            roughness,
            coat,
            ..
        } => {
            if wi.z <= 0.0 {
                return Rgb::ZERO;
            }
            let eta = int_ior / ext_ior;
            let b = base(l.diffuse, coat, *nonlinear, eta) * (wi.z * FRAC_1_PI);
            match roughness {
                None => {
                    let t = (1.0 - fresnel::dielectric_reflectance(wo.z, eta))
                        * (1.0 - fresnel::dielectric_reflectance(wi.z, eta));
                    b * t
                }
                Some(r) => {
                    let Some(h) = half(wo, wi, 1.0) else {
                        return Rgb::ZERO;
                    };
                    let f = fresnel::dielectric_reflectance(wo.dot(&h), eta);
                    let spec = f * microfacet::d(r, h) * microfacet::g(r, wo, wi, h) / (4.0 * wo.z);
                    *tint * spec + b * (transmittance(coat, wo.z) * transmittance(coat, wi.z))
                }
            }
        }
        _ => Rgb::ZERO,
    }
}

/// Mitsuba 3's chance of sampling a plastic's coating rather than its base,
/// for a coating that reflects `reflect` of what arrives: `reflect w_s`
/// against `(1 - reflect)(1 - w_s)`, normalized, with `w_s = s / (s + d)`
/// the share of the mean specular reflectance `s` in the means (`d` the
/// base's).
fn share(tint: &Rgb, d: Float, reflect: Float) -> Float {
    let s = tint.mean();
    let ws = if s + d > 0.0 { s / (s + d) } else { 0.5 };
    let (ps, pd) = (reflect * ws, (1.0 - reflect) * (1.0 - ws));
    if ps + pd > 0.0 { ps / (ps + pd) } else { 0.0 }
}

/// A rough plastic's chance of sampling the coating (its reflectance `1 -
/// T(wo.z)`, [`share`]).
fn coating_share(l: &Lobe, wo: Vec3) -> Float {
    let Material::Plastic { tint, coat, .. } = l.material else {
        return 0.0;
    };
    share(tint, l.diffuse.mean(), 1.0 - transmittance(coat, wo.z))
}

/// The chance a path meeting the smooth plastic `material` at incidence
/// cosine `cos` from the `front` or not follows its coating's delta
/// reflection rather than its base (its Fresnel reflectance, [`share`]);
/// zero for any other material and behind a one-sided one.
pub fn smooth_coating_share(material: &Material, cos: Float, front: bool) -> Float {
    let Material::Plastic {
        diffuse,
        int_ior,
        ext_ior,
        tint,
        roughness: None,
        ..
    } = material
    else {
        return 0.0;
    };
    if material.absorbs_behind(front) {
        return 0.0;
    }
    let f = fresnel::dielectric_reflectance(cos, int_ior / ext_ior);
    share(tint, diffuse.mean().mean(), f)
}

/// The density of a reflection `wi` of `wo` off normals drawn by
/// [`microfacet::sample`]: `pdf(h) / (4 |wi.h|)` (the half vector's
/// Jacobian, Walter 2007, eq. 14).
fn reflection_pdf(r: &Roughness, wo: Vec3, wi: Vec3) -> Float {
    match half(wo, wi, 1.0) {
        Some(h) => microfacet::pdf(r, wo, h) / (4.0 * wi.dot(&h).abs()),
        None => 0.0,
    }
}

/// The density of [`sample`]'s `wi` given `wo` (per unit solid angle).
pub fn pdf(l: &Lobe, wo: Vec3, wi: Vec3) -> Float {
    if wo.z <= 0.0 || !lit(l) {
        return 0.0;
    }
    match l.material {
        Material::RoughConductor { roughness: r, .. } => {
            if wi.z <= 0.0 {
                return 0.0;
            }
            reflection_pdf(r, wo, wi)
        }
        Material::RoughDielectric { roughness: r, .. } => {
            let eta = l.eta();
            let Some(h) = half(wo, wi, eta) else {
                return 0.0;
            };
            let (ch, ih) = (wo.dot(&h), wi.dot(&h));
            if ch <= 0.0 {
                return 0.0;
            }
            let pm = microfacet::pdf(r, wo, h);
            let f = fresnel::dielectric_reflectance(ch, eta);
            if wi.z > 0.0 {
                f * pm / (4.0 * ih.abs())
            } else {
                // (A refraction leaves through the far side of its facet.)
                let den = ch + eta * ih;
                if den == 0.0 || ih >= 0.0 {
                    return 0.0;
                }
                (1.0 - f) * pm * eta * eta * ih.abs() / (den * den)
            }
        }
        Material::Plastic { roughness, .. } => {
            if wi.z <= 0.0 {
                return 0.0;
            }
            let diffuse = wi.z * FRAC_1_PI;
            match roughness {
                None => diffuse,
                Some(r) => {
                    let ps = coating_share(l, wo);
                    let spec = reflection_pdf(r, wo, wi);
                    ps * spec + (1.0 - ps) * diffuse
                }
            }
        }
        _ => 0.0,
    }
}

/// A direction drawn from the lobe for the uniform numbers `u` (`u[2]`
/// picks the component), with its weight [`eval`]` / `[`pdf`]; `None`
/// where the draw carries nothing.
pub fn sample(l: &Lobe, wo: Vec3, u: [Float; 3]) -> Option<Sample> {
    if wo.z <= 0.0 || !lit(l) {
        return None;
    }
    // (A normal drawn facing away from `wo`, possible when `D(h) h_z` is
    // sampled, carries nothing: no facet is seen from behind.)
    let facet =
        |r: &Roughness| Some(microfacet::sample(r, wo, [u[0], u[1]])).filter(|m| wo.dot(m) > 0.0);
    let wi = match l.material {
        Material::RoughConductor { roughness: r, .. } => reflect(wo, facet(r)?),
        Material::RoughDielectric { roughness: r, .. } => {
            let eta = l.eta();
            let m = facet(r)?;
            let f = fresnel::dielectric_reflectance(wo.dot(&m), eta);
            // (A draw that leaves on the other side than its branch says
            // is lost, as Mitsuba loses it.)
            if u[2] < f {
                Some(reflect(wo, m)).filter(|w| w.z > 0.0)?
            } else {
                refract(wo, m, eta).filter(|w| w.z < 0.0)?
            }
        }
        Material::Plastic { roughness, .. } => {
            let coating = roughness.as_ref().filter(|_| u[2] < coating_share(l, wo));
            match coating {
                Some(r) => reflect(wo, facet(r)?),
                None => super::diffuse::cosine_direction(Vec3::z(), [u[0], u[1]]),
            }
        }
        _ => return None,
    };
    let p = pdf(l, wo, wi);
    if p <= 0.0 || !p.is_finite() {
        return None;
    }
    let weight = eval(l, wo, wi) * (1.0 / p);
    (weight.is_finite() && !weight.is_black()).then_some(Sample { wi, weight })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;
    use crate::scene::{Distribution, Texture};

    fn roughness(distribution: Distribution, au: Float, av: Float) -> Roughness {
        Roughness {
            distribution,
            alpha_u: au,
            alpha_v: av,
            sample_visible: true,
        }
    }

    fn materials() -> Vec<Material> {
        let beck = roughness(Distribution::Beckmann, 0.2, 0.2);
        let ggx = roughness(Distribution::Ggx, 0.3, 0.1);
        vec![
            Material::RoughConductor {
                eta: Rgb::new(0.2, 0.9, 1.1),
                k: Rgb::new(3.9, 2.4, 2.1),
                tint: Rgb::ONE,
                two_sided: false,
                roughness: ggx,
            },
            Material::RoughDielectric {
                int_ior: 1.5,
                ext_ior: 1.0,
                tint: [Rgb::ONE; 2],
                roughness: beck,
            },
            Material::RoughDielectric {
                int_ior: 1.33,
                ext_ior: 1.0,
                tint: [Rgb::ONE; 2],
                roughness: roughness(Distribution::Ggx, 0.4, 0.4),
            },
            Material::plastic(
                Texture::Constant(Rgb::new(0.6, 0.3, 0.1)),
                (1.49, 1.0),
                Rgb::ONE,
                false,
                false,
                None,
            ),
            Material::plastic(
                Texture::Constant(Rgb::new(0.2, 0.5, 0.8)),
                (1.49, 1.0),
                Rgb::ONE,
                true,
                false,
                Some(beck),
            ),
        ]
    }

    /// `int g(wi) dwi` over the sphere by a midpoint rule in `(cos, phi)`.
    fn sphere(g: &dyn Fn(Vec3) -> Rgb) -> Rgb {
        let (nc, np) = (800, 400);
        let mut sum = Rgb::ZERO;
        for i in 0..nc {
            let z = -1.0 + 2.0 * (i as Float + 0.5) / nc as Float;
            let s = (1.0 - z * z).max(0.0).sqrt();
            for j in 0..np {
                let phi = 2.0 * std::f64::consts::PI * (j as Float + 0.5) / np as Float;
                sum += g(Vec3::new(s * phi.cos(), s * phi.sin(), z));
            }
        }
        sum * (4.0 * std::f64::consts::PI / (nc * np) as Float)
    }

    /// Sampling agrees with evaluation: the mean weight of the draws is
    /// the albedo `int eval dwi` by quadrature, and the density integrates
    /// to at most one; no flux albedo exceeds one (energy is not created).
    #[test]
    fn sampling_matches_evaluation() {
        let mut rng = Pcg32::new(21, 3);
        for (n, mat) in materials().iter().enumerate() {
            for (front, c) in [(true, 0.9), (true, 0.4), (false, 0.7)] {
                let l = Lobe {
                    material: mat,
                    diffuse: match mat {
                        Material::Plastic { diffuse, .. } => diffuse.mean(),
                        _ => Rgb::ZERO,
                    },
                    front,
                };
                let wo = Vec3::new(
                    (1.0 - c * c as Float).sqrt() * 0.8,
                    0.6 * (1.0 - c * c as Float).sqrt(),
                    c,
                );
                let albedo = sphere(&|wi| eval(&l, wo, wi));
                // Flux is conserved, radiance refracted is not: its
                // transmitted share carries `1 / eta^2`.
                let eta2 = match mat {
                    Material::RoughDielectric {
                        int_ior, ext_ior, ..
                    } => relative(*int_ior, *ext_ior, front).powi(2),
                    _ => 1.0,
                };
                let flux = sphere(&|wi| eval(&l, wo, wi) * if wi.z < 0.0 { eta2 } else { 1.0 });
                let mass = sphere(&|wi| Rgb::ONE * pdf(&l, wo, wi)).0[0];
                assert!(
                    mass <= 1.0 + 5e-3,
                    "material {n} front {front}: pdf mass {mass}"
                );
                let k = 100_000;
                let (mut sum, mut sum2) = (Rgb::ZERO, 0.0);
                for _ in 0..k {
                    if let Some(s) = sample(&l, wo, [rng.uniform(), rng.uniform(), rng.uniform()]) {
                        assert!((s.wi.norm() - 1.0).abs() < 1e-9);
                        sum += s.weight;
                        sum2 += s.weight.0[1] * s.weight.0[1];
                    }
                }
                let mean = sum / k as Float;
                let se = ((sum2 / k as Float - mean.0[1] * mean.0[1]) / k as Float).sqrt();
                for ch in 0..3 {
                    assert!(
                        flux.0[ch] <= 1.0 + 5e-3,
                        "material {n}: flux albedo {flux:?}"
                    );
                    assert!(
                        (mean.0[ch] - albedo.0[ch]).abs()
                            < 5.0 * se.max(1e-4) + 1e-2 * albedo.0[ch],
                        "material {n} front {front} cos {c}: sampled {mean:?} against {albedo:?} (se {se})"
                    );
                }
            }
        }
    }

    /// Reflection is reciprocal: `f(wo, wi) = f(wi, wo)`, i.e. `eval(wo,
    /// wi) / wi.z = eval(wi, wo) / wo.z`.
    #[test]
    fn reflection_is_reciprocal() {
        let mut rng = Pcg32::new(5, 8);
        for mat in materials() {
            let l = Lobe {
                material: &mat,
                diffuse: Rgb::new(0.3, 0.6, 0.9),
                front: true,
            };
            for _ in 0..200 {
                let a = super::super::diffuse::cosine_direction(
                    Vec3::z(),
                    [rng.uniform(), rng.uniform()],
                );
                let b = super::super::diffuse::cosine_direction(
                    Vec3::z(),
                    [rng.uniform(), rng.uniform()],
                );
                let (x, y) = (eval(&l, a, b) * (1.0 / b.z), eval(&l, b, a) * (1.0 / a.z));
                for ch in 0..3 {
                    assert!(
                        (x.0[ch] - y.0[ch]).abs() <= 1e-9 * (1.0 + x.0[ch].abs()),
                        "{mat:?}: {x:?} against {y:?}"
                    );
                }
            }
        }
    }

    /// A smooth-coated plastic's base conserves what the coating lets
    /// through: with a white base and `nonlinear` off, its albedo at
    /// normal incidence is `(1 - F(1)) (1 - F_dr,ext) / (eta^2 (1 -
    /// F_dr,int))` where `F_dr` are the hemispherical means, and the
    /// `eta^2` balance makes it `(1 - F(1))` times one exactly for exact
    /// means; with Mitsuba's fits it is within 1% of that.
    #[test]
    fn plastic_base_keeps_the_coatings_energy() {
        let mat = Material::plastic(
            Texture::Constant(Rgb::ONE),
            (1.5, 1.0),
            Rgb::ONE,
            false,
            false,
            None,
        );
        let l = Lobe {
            material: &mat,
            diffuse: Rgb::ONE,
            front: true,
        };
        let wo = Vec3::z();
        let albedo = sphere(&|wi| eval(&l, wo, wi)).0[0];
        let f0 = fresnel::dielectric_reflectance(1.0, 1.5);
        assert!(
            ((albedo / (1.0 - f0)) - 1.0).abs() < 1e-2,
            "albedo {albedo}, 1 - F0 {}",
            1.0 - f0
        );
    }
}
