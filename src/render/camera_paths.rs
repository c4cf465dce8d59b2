//! The camera path: follow specular bounces deterministically (both
//! branches at a dielectric, weighted by exact Fresnel; or, for the edge
//! grid's rays under a budget, the faint branches by Russian roulette:
//! [`radiance_rouletted`]), see the area emitters met on the way, and shade
//! diffuse points with direct light from each light.

use crate::math::{Float, Pcg32, Ray, Rgb, Vec3};
use crate::scene::{Light, PointLight};
use crate::transport::{self, Carried};

use super::world::{SurfaceHit, World};

/// Settings of the camera path.
#[derive(Clone, Copy, Debug)]
pub struct PathSettings {
    /// The most specular bounces a camera path may take.
    pub max_depth: u32,
    /// Branches whose throughput (largest channel) falls below this are
    /// dropped: the energy lost is at most this fraction per dropped branch.
    pub min_throughput: Float,
    /// Whether the path sees the area emitters it meets
    /// ([`super::emitters`]); off where another estimator takes them.
    pub emitters: bool,
    /// Whether an emitter met directly (before any bounce) is hidden, as
    /// Mitsuba's integrators' `hide_emitters` hides it.
    pub hide_emitters: bool,
}

impl Default for PathSettings {
    fn default() -> Self {
        PathSettings {
            max_depth: 8,
            min_throughput: 1e-6,
            emitters: true,
            hide_emitters: false,
        }
    }
}

/// A diffuse point reached by a camera path, with its normals flipped to
/// the side the camera path arrives from.
#[derive(Clone, Copy, Debug)]
pub struct DiffusePoint {
    /// The hit with its surface data.
    pub hit: SurfaceHit,
    /// Unit direction towards the previous path vertex.
    pub wo: Vec3,
    /// Geometric normal on the `wo` side.
    pub ng: Vec3,
    /// Shading normal on the `wo` side.
    pub ns: Vec3,
    /// Reflectance (black at a glossy point).
    pub albedo: Rgb,
    /// Specular bounces of the camera path before it (0: seen directly).
    pub depth: u32,
    /// True at a glossy point ([`super::glossy`]): a rough conductor or
    /// dielectric, or a plastic, whose light the glossy lobe gives.
    pub glossy: bool,
}

/// Radiance arriving along `ray`: sum over the specular tree of the camera
/// path of throughput times the diffuse radiance `shade` returns.
pub fn radiance(
    world: &World,
    ray: &Ray,
    settings: &PathSettings,
    shade: &mut dyn FnMut(&DiffusePoint) -> Rgb,
) -> Rgb {
    radiance_with_throughput(world, ray, settings, &mut |dp, _| shade(dp))
}

/// [`radiance`] with each diffuse point's path throughput passed to
/// `shade` too (for callers that add more radiance at the point later, as
/// per-tile caustics do).
pub fn radiance_with_throughput(
    world: &World,
    ray: &Ray,
    settings: &PathSettings,
    shade: &mut dyn FnMut(&DiffusePoint, Rgb) -> Rgb,
) -> Rgb {
    let mut sum = Rgb::ZERO;
    trace(world, ray, Rgb::ONE, 0, settings, None, shade, &mut sum);
    sum
}

/// [`radiance`] with the specular tree's faint branches played by Russian
/// roulette: a branch of throughput `t` (largest channel `m`) below
/// [`BRANCH_THROUGHPUT`] is followed with probability `p = m /
/// BRANCH_THROUGHPUT` and weighted `1 / p`, drawing from `rng`. Its
/// expectation over `rng` is the tree's, up to the tree's cut at
/// `min_throughput`, which here applies to the weighted throughput (so it
/// cuts less), at the cost of about one path per ray instead of the
/// tree's `2^depth` leaves through glass.
pub fn radiance_rouletted(
    world: &World,
    ray: &Ray,
    settings: &PathSettings,
    rng: &mut Pcg32,
    shade: &mut dyn FnMut(&DiffusePoint) -> Rgb,
) -> Rgb {
    let mut sum = Rgb::ZERO;
    let shade = &mut |dp: &DiffusePoint, _: Rgb| shade(dp);
    trace(
        world,
        ray,
        Rgb::ONE,
        0,
        settings,
        Some(rng),
        shade,
        &mut sum,
    );
    sum
}

/// The throughput under which [`radiance_rouletted`] plays a branch by
/// Russian roulette: the indirect light's
/// ([`crate::render::integrators::indirect::BRANCH_THROUGHPUT`]).
pub const BRANCH_THROUGHPUT: Float = crate::render::integrators::indirect::BRANCH_THROUGHPUT;

#[allow(clippy::too_many_arguments)]
fn trace(
    world: &World,
    ray: &Ray,
    throughput: Rgb,
    depth: u32,
    settings: &PathSettings,
    mut rng: Option<&mut Pcg32>,
    shade: &mut dyn FnMut(&DiffusePoint, Rgb) -> Rgb,
    sum: &mut Rgb,
) {
    let hit = world.intersect(ray);
    if settings.emitters
        && let Some(l) = world
            .emitters
            .seen(ray, hit.map_or(Float::INFINITY, |h| h.t))
    {
        if depth > 0 || !settings.hide_emitters {
            *sum += throughput * l;
        }
        return;
    }
    let Some(hit) = hit else {
        if settings.emitters
            && (depth > 0 || !settings.hide_emitters)
            && let Some(env) = &world.emitters.environment
        {
            *sum += throughput * env.radiance(ray.dir);
        }
        return;
    };
    let fc = hit.facing(ray.dir);
    let (ng, ns) = (fc.ng, fc.ns);
    let wo = -fc.d;
    let material = world.material(&hit);
    // Seen directly, a texture is filtered over the pixel (`render::albedo`).
    let albedo = if depth == 0 {
        world.seen_albedo(&hit, fc.front)
    } else {
        world.albedo(&hit, fc.front)
    };
    if let Some(albedo) = albedo {
        let dp = DiffusePoint {
            hit,
            wo,
            ng,
            ns,
            albedo,
            depth,
            glossy: false,
        };
        *sum += throughput * shade(&dp, throughput);
        return;
    }
    if material.is_glossy() {
        let dp = DiffusePoint {
            hit,
            wo,
            ng,
            ns,
            albedo: Rgb::ZERO,
            depth,
            glossy: true,
        };
        *sum += throughput * shade(&dp, throughput);
        // (A smooth plastic's coating reflects on below.)
    }
    if depth >= settings.max_depth {
        return;
    }
    for b in transport::branches(material, &fc, Carried::Radiance)
        .into_iter()
        .flatten()
    {
        let mut t = throughput * b.weight;
        let m = t.max_channel();
        // (Written so that a NaN throughput is dropped, as before.)
        let kept = !b.blocked && m > settings.min_throughput;
        if !kept {
            continue;
        }
        if let Some(rng) = rng.as_deref_mut()
            && m < BRANCH_THROUGHPUT
        {
            let p = m / BRANCH_THROUGHPUT;
            if rng.uniform() >= p {
                continue;
            }
            t *= 1.0 / p;
        }
        let next = world.spawn(hit.p, hit.ng, b.dir);
        trace(
            world,
            &next,
            t,
            depth + 1,
            settings,
            rng.as_deref_mut(),
            shade,
            sum,
        );
    }
}

/// Direct light at a diffuse point from every light, with shadow rays
/// (at a glossy point, [`super::glossy::direct`]): `L = albedo / pi * E`, where a point light gives `E = I_l(-w_l)
/// cos(theta_l) / d_l^2` and an area light its sampled irradiance
/// ([`super::emitters::irradiance`]).
pub fn direct_light(world: &World, dp: &DiffusePoint) -> Rgb {
    direct_light_shared(world, dp, None)
}

/// [`direct_light`] with an area light's samples shared among the rays of a
/// pixel ([`super::emitters::Share`]; `None`: all of them at `dp`).
pub fn direct_light_shared(
    world: &World,
    dp: &DiffusePoint,
    share: Option<super::emitters::Share>,
) -> Rgb {
    if dp.glossy {
        return super::glossy::direct(world, dp);
    }
    let mut e = Rgb::ZERO;
    for light in &world.scene.lights {
        match light {
            Light::Point(light) => e += point_irradiance(world, light, dp),
            Light::Area(a) => e += super::emitters::irradiance(world, a, dp, share),
            Light::Environment(env) => e += super::emitters::environment_irradiance(world, env, dp),
        }
    }
    dp.albedo * e * std::f64::consts::FRAC_1_PI
}

/// The irradiance at `dp` from the point light `light`, with a shadow ray.
fn point_irradiance(world: &World, light: &PointLight, dp: &DiffusePoint) -> Rgb {
    let to = light.position - dp.hit.p;
    let d2 = to.norm_squared();
    if d2 == 0.0 {
        return Rgb::ZERO;
    }
    let wl = to / d2.sqrt();
    if wl.dot(&dp.ng) <= 0.0 {
        return Rgb::ZERO;
    }
    let cos = wl.dot(&dp.ns);
    if cos <= 0.0 {
        return Rgb::ZERO;
    }
    let origin = dp.hit.p + dp.ng * world.eps;
    if world.visible(origin, light.position) {
        light.intensity_towards(-wl) * (cos / d2)
    } else {
        Rgb::ZERO
    }
}
