//! Glossy points: where a camera path meets a rough conductor, a rough
//! dielectric or a plastic ([`crate::transport::glossy`]'s lobes), the
//! direct light it reflects and the directions its paths go on along.
//!
//! A glossy point is a [`DiffusePoint`] with [`DiffusePoint::glossy`] set
//! and a black albedo, so that every estimator written for diffuse points
//! (the splat, the gather, the Lambertian direct light) adds nothing there,
//! and the light it reflects is taken here and by the paths:
//!
//! - **Direct light**, `L = sum_l int f(wo, wi) |cos| L_l V dw`, by
//!   next-event estimation towards each light: exactly towards a point
//!   light; towards an area light by the same `M` stratified samples as a
//!   diffuse point's ([`super::emitters::sample_towards`]) and
//!   [`LOBE_SAMPLES`] directions drawn from the lobe, combined by the
//!   balance heuristic (Veach and Guibas 1995: the weight of a direction
//!   drawn by technique `k` with `n_k` draws is `n_k p_k / sum_j n_j p_j`),
//!   so that a narrow lobe under a large emitter is no firefly; and by
//!   [`ENVIRONMENT_SAMPLES`] directions drawn from the lobe towards the
//!   environment. A lobe that transmits (a rough dielectric) takes the
//!   light from both sides.
//! - **Indirect light**: the camera's paths ([`super::indirect`]) leave a
//!   glossy point along [`sample`]'s directions and go on as from a
//!   diffuse one.
//! - **Caustics** landing on a glossy surface (`L S+ G`) come from the
//!   caustic map's glossy photons ([`super::caustic_map`]).
//!
//! The local frame is Mitsuba's shading frame: the shading normal, and the
//! first tangent `dp/du` made orthogonal to it (`p1 - p0` on a mesh
//! without texture coordinates, whose `uv` are the barycentrics).

use crate::math::{Float, Frame, Pcg32, Rgb, Vec3};
use crate::scene::{Light, Material};
use crate::transport::glossy::{self, Lobe};

use super::camera_paths::DiffusePoint;
use super::sampling::sobol_02;
use super::world::World;

/// Directions drawn from the lobe per point towards the environment.
pub const ENVIRONMENT_SAMPLES: u32 = 16;

/// Directions drawn from the lobe per point towards the area emitters,
/// combined with the emitters' own samples by multiple importance sampling.
pub const LOBE_SAMPLES: u32 = 4;

/// Seed of the glossy direct light's samples.
const SEED: u64 = 0x6c05_5e5d_14ec_7000;

/// The lobe and shading frame at a glossy point; `None` where the point's
/// material is not glossy.
pub fn lobe_at<'w>(world: &'w World, dp: &DiffusePoint) -> Option<(Lobe<'w>, Frame)> {
    let material = world.material(&dp.hit);
    if !material.is_glossy() {
        return None;
    }
    let front = dp.ng.dot(&dp.hit.ng) > 0.0;
    let diffuse = match material {
        Material::Plastic { diffuse, .. } => {
            diffuse.eval(world.scene.uv(dp.hit.tri, dp.hit.u, dp.hit.v))
        }
        _ => Rgb::ZERO,
    };
    let lobe = Lobe {
        material,
        diffuse,
        front,
    };
    Some((lobe, frame(world, dp)))
}

/// The shading frame at `dp` (the module docs).
fn frame(world: &World, dp: &DiffusePoint) -> Frame {
    let scene = world.scene;
    let tri = &scene.triangles[dp.hit.tri as usize];
    let (e1, e2) = (tri.p[1] - tri.p[0], tri.p[2] - tri.p[0]);
    let dpdu = match scene.texcoords.get(dp.hit.tri as usize) {
        Some(t) => {
            let (a, b) = (
                [t[1][0] - t[0][0], t[1][1] - t[0][1]],
                [t[2][0] - t[0][0], t[2][1] - t[0][1]],
            );
            let det = a[0] * b[1] - a[1] * b[0];
            if det.abs() > 1e-20 {
                (e1 * b[1] - e2 * a[1]) / det
            } else {
                e1
            }
        }
        None => e1,
    };
    let n = dp.ns;
    let s = dpdu - n * n.dot(&dpdu);
    let len = s.norm();
    if !(len > 1e-12 && len.is_finite()) {
        return Frame::from_normal(n);
    }
    let s = s / len;
    Frame {
        s,
        t: n.cross(&s),
        n,
    }
}

/// Whether a direction `w` leaving `dp` lies on the same side of the
/// geometric and of the shading surface (the wrong-side rule).
fn consistent(dp: &DiffusePoint, w: Vec3) -> bool {
    (w.dot(&dp.ng) > 0.0) == (w.dot(&dp.ns) > 0.0) && w.dot(&dp.ng) != 0.0
}

/// The direct light the glossy point `dp` reflects towards `dp.wo` (the
/// module docs); black at a point that is not glossy.
pub fn direct(world: &World, dp: &DiffusePoint) -> Rgb {
    let Some((lobe, frame)) = lobe_at(world, dp) else {
        return Rgb::ZERO;
    };
    let wo = frame.to_local(dp.wo);
    let (s, t) = super::indirect::stream_of(dp, super::sampling::derive_seed(SEED, world.seed));
    let mut rng = Pcg32::new(s, t);
    let x = dp.hit.p;
    let origin = |w: Vec3| x + dp.ng * (world.eps * w.dot(&dp.ng).signum());
    let mut sum = Rgb::ZERO;
    for light in &world.scene.lights {
        match light {
            Light::Point(l) => {
                let to = l.position - x;
                let d2 = to.norm_squared();
                if d2 == 0.0 {
                    continue;
                }
                let wl = to / d2.sqrt();
                if !consistent(dp, wl) {
                    continue;
                }
                let f = glossy::eval(&lobe, wo, frame.to_local(wl));
                if !f.is_black() && world.visible(origin(wl), l.position) {
                    sum += f * l.intensity_towards(-wl) * (1.0 / d2);
                }
            }
            Light::Area(a) => {
                // The emitter's samples, weighted by the balance heuristic
                // against the lobe's (`M p_l / (M p_l + N p_b)`).
                let m = a.points.len().max(1);
                let nb = Float::from(LOBE_SAMPLES);
                let shift = (rng.next_u32(), rng.next_u32());
                let pick = rng.uniform();
                let mut e = Rgb::ZERO;
                for i in 0..m {
                    let (u0, u1) = sobol_02(i as u32, shift);
                    let u = [u0, u1, ((i as Float + 0.5) / m as Float + pick).fract()];
                    let Some(smp) = super::emitters::sample_towards(a, x, u) else {
                        continue;
                    };
                    if !consistent(dp, smp.wi) {
                        continue;
                    }
                    let wl = frame.to_local(smp.wi);
                    let f = glossy::eval(&lobe, wo, wl);
                    if !f.is_black() && world.visible(origin(smp.wi), smp.point) {
                        let (pl, pb) = (m as Float * smp.density, nb * glossy::pdf(&lobe, wo, wl));
                        e += f * smp.weight * (pl / (pl + pb));
                    }
                }
                sum += e / m as Float;
            }
            Light::Environment(env) => {
                let shift = (rng.next_u32(), rng.next_u32());
                let pick = rng.uniform();
                let mut e = Rgb::ZERO;
                for i in 0..ENVIRONMENT_SAMPLES {
                    let (u0, u1) = sobol_02(i, shift);
                    let u2 = ((i as Float + 0.5) / Float::from(ENVIRONMENT_SAMPLES) + pick).fract();
                    let Some(smp) = glossy::sample(&lobe, wo, [u0, u1, u2]) else {
                        continue;
                    };
                    let w = frame.to_world(smp.wi);
                    if !consistent(dp, w) {
                        continue;
                    }
                    let ray = world.spawn(x, dp.ng, w);
                    if !world.bvh.occluded(&world.scene.triangles, &ray) {
                        e += smp.weight * env.radiance(w);
                    }
                }
                sum += e / Float::from(ENVIRONMENT_SAMPLES);
            }
        }
    }
    sum + lobe_sampled_emitters(world, dp, &lobe, &frame, &mut rng)
}

/// The area emitters the glossy point `dp` sees along [`LOBE_SAMPLES`]
/// directions drawn from its lobe, each weighted by the balance heuristic
/// against its emitter's samples in [`direct`] (`N p_b / (M p_l + N
/// p_b)`): together the two are an unbiased estimate of the emitters'
/// reflected light that neither a narrow lobe nor a small emitter makes
/// spiky.
fn lobe_sampled_emitters(
    world: &World,
    dp: &DiffusePoint,
    lobe: &Lobe,
    frame: &Frame,
    rng: &mut Pcg32,
) -> Rgb {
    let scene = world.scene;
    if !scene.lights.iter().any(|l| matches!(l, Light::Area(_))) {
        return Rgb::ZERO;
    }
    let wo = frame.to_local(dp.wo);
    let nb = Float::from(LOBE_SAMPLES);
    let shift = (rng.next_u32(), rng.next_u32());
    let pick = rng.uniform();
    let mut sum = Rgb::ZERO;
    for i in 0..LOBE_SAMPLES {
        let (u0, u1) = sobol_02(i, shift);
        let u2 = ((i as Float + 0.5) / nb + pick).fract();
        let Some(smp) = glossy::sample(lobe, wo, [u0, u1, u2]) else {
            continue;
        };
        let w = frame.to_world(smp.wi);
        if !consistent(dp, w) {
            continue;
        }
        let ray = world.spawn(dp.hit.p, dp.ng, w);
        let t_max = world.intersect(&ray).map_or(Float::INFINITY, |h| h.t);
        let Some((l, index, p, n)) = world.emitters.seen_at(&ray, t_max) else {
            continue;
        };
        let Light::Area(a) = &scene.lights[index] else {
            continue;
        };
        if l.is_black() {
            continue;
        }
        let pl =
            a.points.len().max(1) as Float * super::emitters::density_towards(a, dp.hit.p, p, n, w);
        let pb = nb * glossy::pdf(lobe, wo, smp.wi);
        if pb > 0.0 {
            sum += smp.weight * l * (pb / (pl + pb));
        }
    }
    sum / nb
}

/// A direction leaving the glossy point `dp` drawn from its lobe for the
/// uniform numbers `u`, with the factor `eval / pdf` the path's throughput
/// takes; `None` where the draw carries nothing (or leaves on the wrong
/// side of the geometric surface).
pub fn sample(world: &World, dp: &DiffusePoint, u: [Float; 3]) -> Option<(Vec3, Rgb)> {
    let (lobe, frame) = lobe_at(world, dp)?;
    let s = glossy::sample(&lobe, frame.to_local(dp.wo), u)?;
    let w = frame.to_world(s.wi);
    consistent(dp, w).then_some((w, s.weight))
}
