//! The light tracer's photon paths: where photons are aimed
//! ([`emission_cone`], [`Aims`]), the batches of every light (point lights
//! over their cone, area emitters sampled exactly over position and
//! direction), a photon's walk through the scene ([`trace_photon`],
//! [`trace_paths`]: Fresnel-weighted picks at specular vertices, the
//! cosine-weighted adjoint and Russian roulette past the first diffuse
//! one), and the connection of a landing to the camera ([`splat`]).

use crate::math::{Aabb, Float, Frame, Pcg32, Ray, Rgb, Vec3};
use crate::scene::{AreaLight, ChainTrie, Interaction, Light, PointLight};
use crate::transport::{self, Carried};

use super::branching::{SPLITS, trace_branching};
use super::reference::{BATCH, LaterLandings, ReferenceOptions};
use super::world::World;

/// The cone of emission directions worth sampling from `light`: towards
/// the bounding sphere of `target`, or the whole sphere when the light is
/// inside it. Returns `(axis, cos_max)`.
pub fn emission_cone(light: Vec3, target: Option<Aabb>) -> (Vec3, Float) {
    let Some(b) = target.filter(|b| !b.is_empty()) else {
        return (Vec3::z(), -1.0);
    };
    let c = b.center();
    let r = 0.5 * b.diagonal() * (1.0 + 1e-9);
    let d = (c - light).norm();
    if d <= r {
        return (Vec3::z(), -1.0);
    }
    let s = r / d;
    ((c - light) / d, (1.0 - s * s).max(0.0).sqrt())
}
/// Where a batch's photons are aimed: the specular objects' box where
/// only light after a specular vertex counts, else the scene's bounds (a
/// point light outside the sphere holding the scene sends light into it
/// only through that cone: photons outside it would hit nothing).
pub(crate) struct Aims {
    specular_box: Option<Aabb>,
    bounds: Aabb,
}

impl Aims {
    /// The aims of `world`'s photons, at its specular objects if `aimed`.
    pub(crate) fn of(world: &World, aimed: bool) -> Self {
        let scene = world.scene;
        let specular_box = aimed.then(|| scene.specular_bounds());
        Aims {
            specular_box,
            bounds: scene.bounds(),
        }
    }
}

/// Batch `b` of `batches` from every light, each landing (its specular
/// history, `None` for a landing after the first diffuse vertex, as
/// `options.later` asks) handed to `land`; an area emitter's own points,
/// when every photon is splatted, as later landings of their flux.
pub(crate) fn trace_lights(
    world: &World,
    options: &ReferenceOptions,
    aims: &Aims,
    batches: u64,
    b: u64,
    land: &mut AnyLanding<'_>,
) {
    let lights = &world.scene.lights;
    for (li, light) in lights.iter().enumerate() {
        let stream = b * lights.len() as u64 + li as u64;
        match light {
            Light::Point(light) => {
                let cone = emission_cone(light.position, aims.specular_box.or(Some(aims.bounds)));
                trace_batch(world, options, light, cone, batches, stream, land)
            }
            Light::Area(area) => trace_area_batch(
                world,
                options,
                area,
                aims.specular_box,
                batches,
                stream,
                land,
            ),
            // (The light tracer does not trace the environment.)
            Light::Environment(_) => {}
        }
    }
}

/// One batch of photons from a point light into the cone `(axis,
/// cos_max)`, uniform over its solid angle, each with the intensity
/// towards its direction.
fn trace_batch(
    world: &World,
    options: &ReferenceOptions,
    light: &PointLight,
    (axis, cos_max): (Vec3, Float),
    batches: u64,
    stream: u64,
    land: &mut AnyLanding<'_>,
) {
    let frame = Frame::from_normal(axis);
    let solid_angle = 2.0 * std::f64::consts::PI * (1.0 - cos_max);
    let share = solid_angle / (batches * BATCH) as Float;
    trace_stratified(world, options, stream, land, &mut |_, u| {
        let dir = super::sampling::uniform_cone(&frame, 1.0 - cos_max, u);
        Some((
            Ray::new(light.position, dir),
            light.intensity_towards(dir) * share,
        ))
    });
}

/// One batch of photons from an area emitter, sampled exactly: points
/// uniform by area, directions cosine-distributed about the normal (the
/// grid of the batch stratifies the directions), each photon the flux
/// `pi L A / N` of the `N` traced. Aimed (`aim`: photons that count only
/// after a specular vertex), the directions are uniform over the cone of
/// the specular objects' bounding sphere seen from the point instead, of
/// solid angle `Omega_p`, each photon `L cos(theta) A Omega_p / N` (zero
/// behind the emitter): no photon is spent where no specular object is.
fn trace_area_batch(
    world: &World,
    options: &ReferenceOptions,
    light: &AreaLight,
    aim: Option<Aabb>,
    batches: u64,
    stream: u64,
    land: &mut AnyLanding<'_>,
) {
    let n = (batches * BATCH) as Float;
    if let Some(target) = aim.filter(|b| !b.is_empty()) {
        let area = light.area();
        trace_stratified(world, options, stream, land, &mut |rng, w| {
            let (p, normal) = light.point_at([rng.uniform(), rng.uniform()])?;
            let (axis, cos_max) = emission_cone(p, Some(target));
            let dir = super::sampling::uniform_cone(&Frame::from_normal(axis), 1.0 - cos_max, w);
            let c = normal.dot(&dir);
            if c <= 0.0 {
                return None;
            }
            let omega = std::f64::consts::TAU * (1.0 - cos_max);
            Some((Ray::new(p, dir), light.radiance * (c * area * omega / n)))
        });
        return;
    }
    let flux = light.radiance * (std::f64::consts::PI * light.area() / n);
    // Tracing every path, the emitter is seen too: each photon's origin
    // connects to the camera, the emission a Lambertian reflection of the
    // photon's flux (`L = Phi / (pi A)`), as Mitsuba's `ptracer` does.
    let mut seen = Vec::new();
    trace_stratified(world, options, stream, land, &mut |rng, w| {
        let u = [rng.uniform(), rng.uniform()];
        let (p, dir, n) = light.sample(u, w)?;
        if options.chains.is_none() {
            seen.push((p, n));
        }
        Some((Ray::new(p, dir), flux))
    });
    for (p, n) in seen {
        land(None, &p, n, n, n, flux, false);
    }
}

/// Turns a stratified point of the unit square (and, where it needs them,
/// more numbers of the stream) into a photon's ray and flux.
type Emit<'a> = dyn FnMut(&mut Pcg32, [Float; 2]) -> Option<(Ray, Rgb)> + 'a;

/// Traces the `BATCH` photons of stream `stream`: photon `i` gets a
/// jittered point of a `64 x 64` grid over the unit square, which `emit`
/// turns (drawing more numbers from the stream if it needs them) into its
/// ray and flux.
fn trace_stratified(
    world: &World,
    options: &ReferenceOptions,
    stream: u64,
    land: &mut AnyLanding<'_>,
    emit: &mut Emit<'_>,
) {
    let mut rng = Pcg32::new(options.seed, stream);
    let live = options
        .chains
        .as_ref()
        .filter(|_| options.branching)
        .map(|cs| ChainTrie::new(cs));
    let side = (BATCH as Float).sqrt() as u64;
    let mut history: Vec<Interaction> = Vec::with_capacity(options.max_depth as usize);
    let mut stack = Vec::new();
    for i in 0..BATCH {
        let (sx, sy) = ((i % side) as Float, (i / side) as Float);
        let u1 = (sx + rng.uniform()) / side as Float;
        let u2 = (sy + rng.uniform()) / side as Float;
        let Some((ray, flux)) = emit(&mut rng, [u1, u2]) else {
            continue;
        };
        history.clear();
        let photon = Photon {
            ray,
            flux,
            rng: &mut rng,
            history: &mut history,
        };
        match &live {
            Some(live) => trace_branching(
                world,
                options.max_depth,
                photon,
                &mut stack,
                live,
                SPLITS,
                &mut |h, p, ng, ns, wi, w| land(Some(h), p, ng, ns, wi, w, false),
            ),
            None => trace_paths(world, options.max_depth, photon, options.later, land),
        }
    }
}

/// A photon to follow: its ray and flux, the stream its choices draw
/// from, and its specular history (scratch space kept from photon to
/// photon, cleared by the caller).
pub(crate) struct Photon<'a> {
    /// Where it goes.
    pub ray: Ray,
    /// Its flux (W).
    pub flux: Rgb,
    /// The stream of its Fresnel picks and roulette.
    pub rng: &'a mut Pcg32,
    /// Its specular interactions so far.
    pub history: &'a mut Vec<Interaction>,
}

/// Where a photon's first diffuse landing goes: its specular history, the
/// point, its geometric and shading normals, the direction back along the
/// photon, and the flux times the albedo.
pub(crate) type Landing<'a> = dyn FnMut(&[Interaction], &Vec3, Vec3, Vec3, Vec3, Rgb) + 'a;

/// Follows one photon from `ray` with `flux` to its first diffuse hit
/// (at most `max_depth` specular interactions, Fresnel-weighted random
/// choices from `rng`) and hands the landing to `land`.
pub(crate) fn trace_photon(
    world: &World,
    max_depth: u32,
    photon: Photon<'_>,
    land: &mut Landing<'_>,
) {
    let land = &mut |h: Option<&[Interaction]>, p: &Vec3, ng, ns, wi, w, glossy: bool| {
        if let Some(h) = h.filter(|_| !glossy) {
            land(h, p, ng, ns, wi, w);
        }
    };
    trace_paths(world, max_depth, photon, LaterLandings::None, land);
}

/// A landing of [`trace_paths`]: the specular history of a first landing
/// (`None` for a later one), then as [`Landing`], and whether it is on a
/// glossy surface (then the weight is the flux alone, not times an albedo).
pub(crate) type AnyLanding<'a> =
    dyn FnMut(Option<&[Interaction]>, &Vec3, Vec3, Vec3, Vec3, Rgb, bool) + 'a;

/// [`trace_photon`], going on past the first diffuse vertex to the later
/// landings `later` asks for (each handed to `land` with no history).
fn trace_paths(
    world: &World,
    max_depth: u32,
    photon: Photon<'_>,
    later: LaterLandings,
    land: &mut AnyLanding<'_>,
) {
    let Photon {
        mut ray,
        mut flux,
        rng,
        history,
    } = photon;
    // Scattering vertices so far, diffuse ones, and whether the first was
    // specular; roulette is relative to the emitted flux.
    let (mut vertices, mut diffuse) = (0u32, 0u32);
    let mut first_specular = false;
    let emitted = flux.max_channel();
    loop {
        let Some(hit) = world.intersect(&ray) else {
            return;
        };
        let fc = hit.facing(ray.dir);
        let (ng, ns) = (fc.ng, fc.ns);
        let wi = -fc.d;
        let material = world.material(&hit);
        if let Some(albedo) = world.albedo(&hit, fc.front) {
            if albedo.is_black() {
                return;
            }
            if diffuse == 0 {
                land(Some(history), &hit.p, ng, ns, wi, albedo * flux, false);
                if later == LaterLandings::None {
                    return;
                }
            } else if later.takes(first_specular) {
                land(None, &hit.p, ng, ns, wi, albedo * flux, false);
            }
            if vertices >= max_depth {
                return;
            }
            if diffuse > 0 {
                match transport::diffuse::roulette(flux * (1.0 / emitted), rng.uniform()) {
                    Some(f) => flux = f * emitted,
                    None => return,
                }
            }
            let u = [rng.uniform(), rng.uniform()];
            let Some((dir, w)) = transport::diffuse::bounce(ng, ns, wi, albedo, Carried::Flux, u)
            else {
                return;
            };
            flux *= w;
            vertices += 1;
            diffuse += 1;
            ray = world.spawn(hit.p, hit.ng, dir);
            continue;
        }
        // A glossy surface: its first landing is handed on as glossy (the
        // flux alone), and the photon ends there, or goes on through a
        // smooth plastic's coating.
        if material.is_glossy() {
            if diffuse == 0 && !material.absorbs_behind(fc.front) {
                land(Some(history), &hit.p, ng, ns, wi, flux, true);
            }
            if !material.is_specular() {
                return;
            }
        }
        if vertices >= max_depth {
            return;
        }
        first_specular |= vertices == 0;
        // A dielectric's branch is picked with its Fresnel share (the pick
        // is the share: the flux keeps the tint, `weight / fresnel`); a lone
        // reflection scales the flux (a conductor's reflectance; one for a
        // mirror and under total internal reflection).
        let [reflect, refract] = transport::branches(material, &fc, Carried::Flux);
        let (branch, kind) = match (reflect, refract) {
            (Some(r), Some(t)) => {
                let (b, k) = if rng.uniform() >= r.fresnel {
                    (t, Interaction::Refract)
                } else {
                    (r, Interaction::Reflect)
                };
                flux *= b.weight / b.fresnel;
                (b, k)
            }
            (Some(r), None) => {
                flux *= r.weight;
                (r, Interaction::Reflect)
            }
            _ => return,
        };
        // Directions that cross the geometric surface the wrong way carry nothing.
        if branch.blocked || flux.is_black() {
            return;
        }
        let dir = branch.dir;
        if diffuse == 0 {
            history.push(kind);
        }
        vertices += 1;
        ray = world.spawn(hit.p, hit.ng, dir);
    }
}
/// Connects a diffuse landing point to the pinhole camera.
pub(crate) fn splat(
    world: &World,
    x: &Vec3,
    ng: Vec3,
    ns: Vec3,
    wi: Vec3,
    weight: Rgb,
    out: &mut Vec<(u32, Rgb)>,
) {
    let cam = &world.scene.camera;
    let Some((px, py)) = cam.project(*x) else {
        return;
    };
    if let Some(w) = transport::camera_weight(world, x, ng, ns, wi) {
        out.push((py as u32 * cam.width + px as u32, weight * w));
    }
}
