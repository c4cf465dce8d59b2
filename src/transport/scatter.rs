//! Specular scattering: the one place where reflection, refraction,
//! Fresnel, total internal reflection, the wrong-side rule and the
//! radiance factor `(n_i / n_t)^2` are written. The camera paths, the
//! light tracer, the light-side splat, the photon tuples and the solved
//! paths' contributions all call it, so the estimators cannot disagree.
//!
//! At a smooth interface with incidence cosine `cos_i` (shading normal)
//! and relative index `eta = n_t / n_i`, the flux is split into `F` (the
//! exact unpolarized Fresnel reflectance, [`fresnel`]) reflected and
//! `1 - F` refracted; under total internal reflection `F = 1`. Radiance
//! `L / n^2` is invariant across the interface (Veach 1997, sec. 5.2), so
//! radiance followed from the camera's side is scaled by `(n_i / n_t)^2`
//! on refraction; flux and importance followed from the light are not.

use crate::contribution::fresnel;
use crate::math::{Float, Rgb, Vec3};
use crate::render::world::Facing;
use crate::scene::{Interaction, Material};

/// What a path carries through an interaction, which decides whether the
/// refracted branch is scaled by `(n_i / n_t)^2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Carried {
    /// Radiance, followed from the camera (scaled on refraction).
    Radiance,
    /// Flux, followed from the light (not scaled).
    Flux,
}

/// One branch of a specular interaction.
#[derive(Clone, Copy, Debug)]
pub struct Branch {
    /// The unit direction leaving the surface.
    pub dir: Vec3,
    /// The fraction of what arrived that leaves along `dir` (per channel):
    /// the Fresnel share times the material's tint (and `(n_i/n_t)^2` for
    /// refracted radiance).
    pub weight: Rgb,
    /// The branch's Fresnel share of the flux alone, in `(0, 1]`: the
    /// probability an estimator that picks one branch picks it with (the
    /// picked branch's factor is then `weight / fresnel`).
    pub fresnel: Float,
    /// True when `dir` leaves on the wrong side of the geometric surface (a
    /// reflection through it, a refraction back out of it, possible with
    /// interpolated normals): such a branch carries nothing. Kept apart from
    /// `weight` so that an estimator that picks a branch by its Fresnel
    /// weight picks it before the rule discards it.
    pub blocked: bool,
}

/// Veach's (1997, eq. 5.17) correction of the adjoint BSDF for shading
/// normals: `|w_i.n_s| |w_o.n_g| / (|w_i.n_g| |w_o.n_s|)`, with `w_i` the
/// unit direction back towards the light, `w_o` the one the flux leaves
/// along, `ns` and `ng` the unit shading and geometric normals (either
/// side). It is 1 where the two normals agree, and for a mirror reflection
/// about `n_s` it is `|w_o.n_g| / |w_i.n_g|` (the solid angle is kept, the
/// projected area is not). Zero where a denominator vanishes (a direction
/// in the surface).
pub fn shading_correction(wi: Vec3, wo: Vec3, ns: Vec3, ng: Vec3) -> Float {
    let num = wi.dot(&ns).abs() * wo.dot(&ng).abs();
    let den = wi.dot(&ng).abs() * wo.dot(&ns).abs();
    if den > 0.0 && num.is_finite() {
        num / den
    } else {
        0.0
    }
}

/// The Fresnel fraction of flux that a specular `material` sends into
/// branch `kind` at incidence cosine `cos_i` on the shading normal, for a
/// path arriving from the side the geometric normal points to (`front`;
/// the dielectric's `ext_ior` side). Zero for a branch the material does
/// not have (a refraction at a mirror, any branch at a diffuse surface).
pub fn fresnel_weight(material: &Material, kind: Interaction, cos_i: Float, front: bool) -> Rgb {
    if material.absorbs_behind(front) {
        return Rgb::ZERO;
    }
    match (material, kind) {
        (Material::Mirror { .. }, Interaction::Reflect) => Rgb::ONE,
        (Material::Conductor { eta, k, tint, .. }, Interaction::Reflect) => {
            fresnel::conductor_reflectance(cos_i, *eta, *k) * *tint
        }
        (
            Material::Plastic {
                int_ior,
                ext_ior,
                tint,
                roughness: None,
                ..
            },
            Interaction::Reflect,
        ) => *tint * fresnel::dielectric_reflectance(cos_i, int_ior / ext_ior),
        (
            Material::Dielectric {
                int_ior,
                ext_ior,
                tint,
            },
            _,
        ) => {
            let eta = if front {
                int_ior / ext_ior
            } else {
                ext_ior / int_ior
            };
            let r = fresnel::dielectric_reflectance(cos_i, eta);
            match kind {
                Interaction::Reflect => tint[0] * r,
                Interaction::Refract => tint[1] * (1.0 - r),
            }
        }
        _ => Rgb::ZERO,
    }
}

/// The branch `kind` of the interaction at a hit seen as `fc`, with
/// `material`: `None` where the material has no such branch, or for a
/// refraction under total internal reflection (where the reflection
/// carries everything).
pub fn scatter(
    material: &Material,
    fc: &Facing,
    kind: Interaction,
    carried: Carried,
) -> Option<Branch> {
    if material.absorbs_behind(fc.front) {
        return None;
    }
    let (dir, weight, share) = match (material, kind) {
        // A mirror, a conductor, or a smooth plastic's coating, from outside
        // on either side of a two-sided one (the base is the glossy lobe of
        // `super::glossy`): the reflection alone, weighted by its Fresnel
        // factor.
        (
            Material::Mirror { .. }
            | Material::Conductor { .. }
            | Material::Plastic {
                roughness: None, ..
            },
            Interaction::Reflect,
        ) => (
            fc.reflected(),
            fresnel_weight(material, kind, fc.cos_i, fc.front),
            1.0,
        ),
        (
            Material::Dielectric {
                int_ior,
                ext_ior,
                tint,
            },
            _,
        ) => {
            let (n_i, n_t) = fc.indices(*int_ior, *ext_ior);
            let eta = n_t / n_i;
            let r = fresnel::dielectric_reflectance(fc.cos_i, eta);
            match kind {
                Interaction::Reflect => (fc.reflected(), tint[0] * r, r),
                Interaction::Refract => {
                    let t = fc.refracted(eta)?;
                    let s = match carried {
                        Carried::Radiance => (1.0 - r) * (n_i / n_t) * (n_i / n_t),
                        Carried::Flux => 1.0 - r,
                    };
                    (t, tint[1] * s, 1.0 - r)
                }
            }
        }
        _ => return None,
    };
    let crosses = dir.dot(&fc.ng) < 0.0;
    let weight = match carried {
        Carried::Radiance => weight,
        Carried::Flux => weight * shading_correction(-fc.d, dir, fc.ns, fc.ng),
    };
    Some(Branch {
        dir,
        weight,
        fresnel: share,
        blocked: crosses != (kind == Interaction::Refract),
    })
}

/// Both branches, reflection first, as [`scatter`] gives them.
pub fn branches(material: &Material, fc: &Facing, carried: Carried) -> [Option<Branch>; 2] {
    [
        scatter(material, fc, Interaction::Reflect, carried),
        scatter(material, fc, Interaction::Refract, carried),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::world::SurfaceHit;

    fn hit() -> SurfaceHit {
        SurfaceHit {
            t: 1.0,
            p: Vec3::zeros(),
            ng: Vec3::z(),
            ns: Vec3::z(),
            tri: 0,
            u: 0.0,
            v: 0.0,
        }
    }

    const GLASS: Material = Material::Dielectric {
        int_ior: 1.5,
        ext_ior: 1.0,
        tint: [Rgb::ONE; 2],
    };

    #[test]
    fn dielectric_branches_conserve_flux_and_obey_snell() {
        for (front, dz) in [(true, -1.0), (false, 1.0)] {
            for &s in &[0.0, 0.3, 0.6, 0.9] {
                let d = Vec3::new(s, 0.0, dz * (1.0 - s * s).sqrt());
                let fc = hit().facing(d);
                assert_eq!(fc.front, front);
                let [r, t] = branches(&GLASS, &fc, Carried::Flux);
                let r = r.unwrap();
                assert!(!r.blocked);
                // Law of reflection: the tangential part kept, the normal flipped.
                assert!((r.dir - Vec3::new(d.x, 0.0, -d.z)).norm() < 1e-12);
                let (n_i, n_t) = if front { (1.0, 1.5) } else { (1.5, 1.0) };
                match t {
                    Some(t) => {
                        // Snell: n_i sin_i = n_t sin_t; flux sums to one.
                        assert!((n_i * s - n_t * t.dir.x).abs() < 1e-12);
                        assert!((r.weight.0[0] + t.weight.0[0] - 1.0).abs() < 1e-15);
                        assert!(!t.blocked);
                        let rad =
                            scatter(&GLASS, &fc, Interaction::Refract, Carried::Radiance).unwrap();
                        let ratio = rad.weight.0[0] / t.weight.0[0];
                        assert!((ratio - (n_i / n_t) * (n_i / n_t)).abs() < 1e-12);
                    }
                    None => {
                        // Total internal reflection: only past the critical angle.
                        assert!(n_i * s > n_t);
                        assert_eq!(r.weight.0[0], 1.0);
                    }
                }
            }
        }
    }

    #[test]
    fn weights_agree_with_the_solved_vertex_form() {
        // `fresnel_weight` (used on solved paths) and `scatter` (used on
        // traced rays) give the same fraction for every material and branch.
        let materials = [
            Material::MIRROR,
            Material::Mirror { two_sided: false },
            Material::Conductor {
                eta: Rgb::splat(0.2),
                k: Rgb::splat(3.9),
                tint: Rgb::new(1.0, 0.5, 0.25),
                two_sided: true,
            },
            Material::Conductor {
                eta: Rgb::splat(0.2),
                k: Rgb::splat(3.9),
                tint: Rgb::ONE,
                two_sided: false,
            },
            Material::Dielectric {
                int_ior: 1.5,
                ext_ior: 1.0,
                tint: [Rgb::new(0.0, 1.0, 0.5), Rgb::new(0.9, 0.7, 0.2)],
            },
            GLASS,
        ];
        let d = Vec3::new(0.4, 0.1, -0.9).normalize();
        for m in &materials {
            for dz in [1.0, -1.0] {
                let fc = hit().facing(Vec3::new(d.x, d.y, d.z * dz));
                for kind in [Interaction::Reflect, Interaction::Refract] {
                    let a = fresnel_weight(m, kind, fc.cos_i, fc.front);
                    let b = scatter(m, &fc, kind, Carried::Flux).map_or(Rgb::ZERO, |b| b.weight);
                    assert_eq!(a, b, "{m:?} {kind:?}");
                    // A one-sided metal is black from behind (Mitsuba's
                    // conductor without twosided); the rest reflect.
                    if kind == Interaction::Reflect {
                        assert_eq!(a.is_black(), m.absorbs_behind(fc.front), "{m:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_reflection_through_the_surface_is_blocked() {
        // A shading normal tilted so far that the mirror direction passes
        // below the geometric surface.
        let mut h = hit();
        h.ns = Vec3::new(0.9, 0.0, 0.19f64.sqrt());
        let fc = h.facing(Vec3::new(-0.5, 0.0, -(0.75f64.sqrt())));
        let b = scatter(&Material::MIRROR, &fc, Interaction::Reflect, Carried::Flux).unwrap();
        assert!(b.dir.dot(&fc.ng) < 0.0);
        assert!(b.blocked);
        assert!(scatter(&Material::MIRROR, &fc, Interaction::Refract, Carried::Flux).is_none());
    }

    /// The solid angle of the small spherical triangle of unit directions
    /// `a`, `b`, `c` (Van Oosterom and Strackee).
    fn solid_angle(a: Vec3, b: Vec3, c: Vec3) -> Float {
        // (a . (b x c), written without its cancellation.)
        let num = a.dot(&(b - a).cross(&(c - a))).abs();
        let den = 1.0 + a.dot(&b) + b.dot(&c) + c.dot(&a);
        2.0 * num.atan2(den)
    }

    /// The flux correction is the camera side's energy balance: a pencil of
    /// light of radiance `L` along `d` (solid angle `dw_d` through area `dA`
    /// of the surface) carries `L |d.n_g| dA dw_d`; the camera side's
    /// shading-normal BSDF sends `F L (n_t / n_i)^2` (refracted) or `F L`
    /// (reflected) into the pencil it maps `dw_d` to, measured here by
    /// finite differences of the map. The ratio of the two fluxes over
    /// `F` is the flux's factor: `scatter`'s weight over its Fresnel share,
    /// and [`shading_correction`], for seeded shading normals tilted up to
    /// 0.4 rad.
    #[test]
    fn the_flux_correction_is_the_radiance_sides_etendue_ratio() {
        let mut rng = crate::math::Pcg32::new(20261223, 1);
        let mut checked = [0; 2];
        for _ in 0..400 {
            let tilt = 0.4 * rng.uniform();
            let phi = std::f64::consts::TAU * rng.uniform();
            let mut h = hit();
            h.ns = Vec3::new(tilt.sin() * phi.cos(), tilt.sin() * phi.sin(), tilt.cos());
            let down = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
            let d = Vec3::new(
                rng.uniform() - 0.5,
                rng.uniform() - 0.5,
                down * (0.3 + rng.uniform()),
            )
            .normalize();
            let fc = h.facing(d);
            if fc.ns == fc.ng {
                continue; // the shading normal faced away: the geometric one stands
            }
            for (k, kind) in [Interaction::Reflect, Interaction::Refract]
                .into_iter()
                .enumerate()
            {
                let Some(b) = scatter(&GLASS, &fc, kind, Carried::Flux) else {
                    continue;
                };
                // (Near the critical angle the map's curvature spoils the
                // finite differences.)
                if b.blocked || b.dir.dot(&fc.ns).abs() < 0.2 {
                    continue;
                }
                // The map of incident directions to leaving ones, at three
                // directions about `d` (centred: second-order accurate).
                let e = 1e-6;
                let frame = crate::math::Frame::from_normal(d);
                let dirs = [0.0, 1.0, 2.0].map(|k: Float| {
                    let a = k * std::f64::consts::TAU / 3.0;
                    (d + frame.to_world(Vec3::new(a.cos(), a.sin(), 0.0) * e)).normalize()
                });
                let out = dirs.map(|di| {
                    let f = h.facing(di);
                    scatter(&GLASS, &f, kind, Carried::Flux).map(|b| b.dir)
                });
                let [Some(o0), Some(o1), Some(o2)] = out else {
                    continue;
                };
                let ratio = solid_angle(o0, o1, o2) / solid_angle(dirs[0], dirs[1], dirs[2]);
                let (n_i, n_t) = fc.indices(1.5, 1.0);
                let radiance = match kind {
                    Interaction::Reflect => 1.0,
                    Interaction::Refract => (n_t / n_i) * (n_t / n_i),
                };
                let want = radiance * b.dir.dot(&fc.ng).abs() * ratio / d.dot(&fc.ng).abs();
                let got = b.weight.0[0] / b.fresnel;
                assert!(
                    (got / want - 1.0).abs() < 1e-5,
                    "{kind:?}, tilt {tilt}: flux factor {got}, etendue ratio {want}"
                );
                let c = shading_correction(-fc.d, b.dir, fc.ns, fc.ng);
                assert!((c - got).abs() <= 1e-12 * c);
                checked[k] += 1;
            }
        }
        assert!(checked[0] > 200 && checked[1] > 100, "{checked:?}");
    }
}
