//! The unbiased reference: a light tracer (particle tracing with next-event
//! estimation to the pinhole camera).
//!
//! Photons leave each point light, stratified over the directions that can
//! matter, follow specular interactions with Fresnel-weighted random
//! choices, and at the first diffuse hit are connected to the camera and
//! splatted into the pixel they project to. Optionally only photons whose
//! specular history is one of the given chain types are splatted, so the
//! image is comparable term for term with the deterministic renderer.
//!
//! A photon of flux `Phi` landing at `x` adds to pixel `j` (Veach 1997,
//! sec. 10.2; pbrt-v3 sec. 16.1 for the pinhole importance)
//!
//! `Phi * (albedo / pi) * (|w_i.n_s| / |w_i.n_g|) * |w_o.n_g| / (d^2 A_p cos^3 theta_c)`
//!
//! with `w_i` the arrival direction, `w_o` the direction to the eye at
//! distance `d`, `A_p` a pixel's area on the image plane at distance 1, and
//! `theta_c` the angle to the optical axis. The ratio of cosines is the
//! shading-normal correction of the adjoint BSDF. The pixel value is then
//! the mean radiance over the pixel, the same measure as the camera-side
//! renderer's box-filtered pixel.
//!
//! Determinism: photons are traced in fixed batches, each with its own
//! random stream, and their splats are summed exactly ([`super::exact`]),
//! so the image depends on the seed and photon count only, never on
//! threads; the batches of a [`Part`] add up with the other parts' to the
//! whole's image bit for bit.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::math::{Aabb, Float, Frame, Pcg32, Ray, Rgb, Vec3};
use crate::scene::{AreaLight, ChainType, Interaction, Light, PointLight};
use crate::transport::{self, Carried};

use super::exact::ExactFilm;
use super::film::Film;
use super::parts::Part;
use super::world::World;

/// Photons per batch: a 64 x 64 stratified grid of emission directions.
pub const BATCH: u64 = 4096;

/// Batches per round, between checks of the time budget and stop flag.
const ROUND: usize = 16;

/// Options of the light tracer.
#[derive(Clone, Debug)]
pub struct ReferenceOptions {
    /// Photons per light (rounded up to whole batches).
    pub photons: u64,
    /// Seed of every random stream.
    pub seed: u64,
    /// Splat only photons whose specular history is one of these (the empty
    /// chain is direct light); `None`: every photon, direct light included.
    pub chains: Option<Vec<ChainType>>,
    /// The most specular interactions a photon may take.
    pub max_depth: u32,
    /// Stop after this many seconds (at a batch boundary), if given.
    pub seconds: Option<Float>,
    /// Stop at the next round of batches once this flag is set (Ctrl-C);
    /// the image is rescaled to the photons traced, like `seconds`.
    pub stop: Option<Arc<AtomicBool>>,
    /// The share of the batches to trace (each photon still carries its
    /// share of the whole count's flux).
    pub part: Part,
    /// Trace at most this many of the part's batches (an interrupted
    /// render's stop point; the image is rescaled as for `seconds`).
    pub until_batches: Option<u64>,
    /// With `chains`: follow each photon along the chains' prefixes only,
    /// and down both branches of a dielectric at its first few vertices
    /// where both go on (the splat's tail). Off, each branch is picked by
    /// its Fresnel weight, as a light tracer does.
    pub branching: bool,
    /// Which landings after a photon's first diffuse vertex are splatted
    /// too (the photon then goes on diffusely, [`LaterLandings`]); the
    /// chains above choose among first landings only.
    pub later: LaterLandings,
}

/// The landings of a photon after its first diffuse vertex that a light
/// trace splats: light with two or more diffuse vertices (diffuse
/// interreflection, a caustic that lands and reflects on), the rest of
/// what a light tracer such as Mitsuba's `ptracer` renders. Each is the
/// photon's flux times the albedo, as a first landing is; past the first
/// diffuse vertex the photon bounces with the cosine-weighted adjoint BSDF
/// ([`crate::transport::diffuse::bounce`]) and, from its second diffuse
/// vertex on, Russian roulette. A path has at most `max_depth + 1`
/// scattering vertices (Mitsuba's `max_depth - 1`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum LaterLandings {
    /// None: a photon ends at its first diffuse vertex.
    #[default]
    None,
    /// Every later landing.
    All,
    /// Those of photons whose first vertex is diffuse: the light the
    /// camera's indirect paths render ([`super::indirect`]).
    LightDiffuse,
    /// Those of photons whose first vertex is specular: a caustic that
    /// lands and reflects on.
    LightSpecular,
}

impl LaterLandings {
    /// Whether a later landing of a photon whose first vertex was
    /// specular (or not) is splatted.
    fn takes(self, first_specular: bool) -> bool {
        match self {
            LaterLandings::None => false,
            LaterLandings::All => true,
            LaterLandings::LightDiffuse => !first_specular,
            LaterLandings::LightSpecular => first_specular,
        }
    }
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        ReferenceOptions {
            photons: 1 << 20,
            seed: 1,
            chains: None,
            max_depth: 16,
            seconds: None,
            stop: None,
            part: Part::WHOLE,
            until_batches: None,
            branching: false,
            later: LaterLandings::None,
        }
    }
}

/// What a light-tracing run did.
#[derive(Clone, Debug, Default)]
pub struct ReferenceStats {
    /// Photons traced per light.
    pub photons: u64,
    /// Landings splatted into the image (a photon that follows both
    /// branches, [`ReferenceOptions::branching`], may land several times).
    pub splats: u64,
    /// Wall time, seconds.
    pub seconds: Float,
    /// With [`light_trace_halves`]: the estimated relMSE of the image
    /// against its own expectation, `relMSE(A, B) / 4` for two independent
    /// halves `A`, `B` whose mean is the image (`A - B` has twice the
    /// variance of either half, the mean half of it).
    pub noise: Option<Float>,
    /// With [`light_trace_halves`]: the standard error of `noise`, from the
    /// spread of its per-pixel, per-channel terms (`1/4` of their standard
    /// deviation over the square root of their count): an image whose
    /// relMSE against this reference lies within a few of these of `noise`
    /// is as close to the truth as this reference can tell.
    pub noise_error: Option<Float>,
}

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

/// Traces `options.photons` photons from every light and returns the image.
/// `progress` is called with the number of photons of each finished batch.
pub fn light_trace(
    world: &World,
    options: &ReferenceOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> (Film, ReferenceStats) {
    let (f, s) = light_trace_exact(world, options, progress);
    (f.to_film(), s)
}

/// [`light_trace`] as exact sums, of the batches `options.part` owns.
pub fn light_trace_exact(
    world: &World,
    options: &ReferenceOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> (ExactFilm, ReferenceStats) {
    let start = std::time::Instant::now();
    let mut film = super::exact_film(world);
    let batches = options.photons.div_ceil(BATCH).max(1);
    // Photons that can only count after a specular interaction are aimed at
    // the specular objects; direct light (the empty chain) needs the
    // scene's whole box.
    let aimed = options.chains.as_ref().filter(|cs| {
        matches!(
            options.later,
            LaterLandings::None | LaterLandings::LightSpecular
        ) && cs.iter().all(|c| !c.0.is_empty())
    });
    let aims = Aims::of(world, aimed.is_some());
    let wanted: Option<std::collections::HashSet<&[Interaction]>> = options
        .chains
        .as_ref()
        .map(|cs| cs.iter().map(|c| c.0.as_slice()).collect());
    // The part's batches, dealt by index: under a time budget `photons`
    // is 2^40 (2^28 batches), too many to list.
    let owned = options.part.share_of(batches);
    let mut done = 0u64;
    let mut splats = 0u64;
    let limit = options.until_batches.map_or(owned, |l| l.min(owned));
    // Rounds of batches, so that a time budget and the stop flag are
    // checked between rounds (a fixed number, so that where a stop leaves
    // the trace does not depend on the threads).
    for first in (0..limit).step_by(ROUND) {
        let chunk: Vec<u64> = (first..limit.min(first + ROUND as u64))
            .map(|j| options.part.unit(j))
            .collect();
        let results: Vec<Vec<(u32, Rgb)>> = chunk
            .par_iter()
            .map(|&b| {
                let mut out = Vec::new();
                let mut land =
                    |h: Option<&[Interaction]>, p: &Vec3, ng, ns, wi, w, glossy: bool| {
                        // (`None`: a later landing, which `trace_paths` has
                        // checked; a glossy one is the caustic map's alone.)
                        if !glossy
                            && h.is_none_or(|h| wanted.as_ref().is_none_or(|w| w.contains(h)))
                        {
                            splat(world, p, ng, ns, wi, w, &mut out);
                        }
                    };
                trace_lights(world, options, &aims, batches, b, &mut land);
                progress(BATCH);
                out
            })
            .collect();
        for r in results {
            splats += r.len() as u64;
            for (i, v) in r {
                film.add(i as usize, v);
            }
        }
        done += chunk.len() as u64;
        if super::schedule::should_stop(start, options.seconds, options.stop.as_deref()) {
            break;
        }
    }
    // Each batch's photons carried flux for the full count: rescale when
    // the time budget stopped early.
    if done < owned && done > 0 {
        film.scale(owned as Float / done as Float);
    }
    let stats = ReferenceStats {
        photons: done * BATCH,
        splats,
        seconds: start.elapsed().as_secs_f64(),
        noise: None,
        noise_error: None,
    };
    (film, stats)
}

/// Traces two independent halves of `options.photons` photons (the second
/// from a seed derived from `options.seed`) and returns their mean with
/// the mean's noise estimate in [`ReferenceStats::noise`]. A time budget is
/// split evenly between the halves.
pub fn light_trace_halves(
    world: &World,
    options: &ReferenceOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> (Film, ReferenceStats) {
    let half = ReferenceOptions {
        photons: options.photons.div_ceil(2),
        seconds: options.seconds.map(|s| 0.5 * s),
        ..options.clone()
    };
    let (a, sa) = light_trace(world, &half, progress);
    let other = ReferenceOptions {
        seed: options.seed ^ 0x9e37_79b9_7f4a_7c15,
        ..half
    };
    let (b, sb) = light_trace(world, &other, progress);
    // The terms of `compare`'s relMSE of A against B, (a - b)^2 / (b^2 +
    // 0.01): the noise is a quarter of their mean, its standard error a
    // quarter of theirs.
    let terms: Vec<Float> = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .flat_map(|(p, q)| {
            (0..3).map(move |c| (p.0[c] - q.0[c]).powi(2) / (q.0[c] * q.0[c] + 0.01))
        })
        .collect();
    let n = terms.len() as Float;
    let mean = terms.iter().sum::<Float>() / n.max(1.0);
    let noise = (!terms.is_empty()).then_some(0.25 * mean);
    let noise_error = (terms.len() > 1).then(|| {
        let var = terms.iter().map(|t| (t - mean).powi(2)).sum::<Float>() / (n - 1.0);
        0.25 * (var / n).sqrt()
    });
    // Halves of unequal length (a time budget) are weighted by photons.
    let (wa, wb) = (sa.photons as Float, sb.photons as Float);
    let mut film = a;
    for (p, q) in film.pixels.iter_mut().zip(&b.pixels) {
        *p = (*p * wa + *q * wb) * (1.0 / (wa + wb));
    }
    let stats = ReferenceStats {
        photons: sa.photons + sb.photons,
        splats: sa.splats + sb.splats,
        seconds: sa.seconds + sb.seconds,
        noise,
        noise_error,
    };
    (film, stats)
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
        let specular_box = aimed.then(|| {
            scene
                .triangles
                .iter()
                .filter(|t| scene.materials[t.material as usize].is_specular())
                .fold(Aabb::EMPTY, |b, t| b.union(&t.bounds()))
        });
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
        .map(|cs| Prefixes::new(cs));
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
        match &live {
            Some(live) => trace_branching(
                world,
                options.max_depth,
                ray,
                flux,
                &mut rng,
                &mut history,
                &mut stack,
                live,
                SPLITS,
                &mut |h, p, ng, ns, wi, w| land(Some(h), p, ng, ns, wi, w, false),
            ),
            None => trace_paths(
                world,
                options.max_depth,
                ray,
                flux,
                &mut rng,
                &mut history,
                options.later,
                land,
            ),
        }
    }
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
    ray: Ray,
    flux: Rgb,
    rng: &mut Pcg32,
    history: &mut Vec<Interaction>,
    land: &mut Landing<'_>,
) {
    let land = &mut |h: Option<&[Interaction]>, p: &Vec3, ng, ns, wi, w, glossy: bool| {
        if let Some(h) = h.filter(|_| !glossy) {
            land(h, p, ng, ns, wi, w);
        }
    };
    trace_paths(
        world,
        max_depth,
        ray,
        flux,
        rng,
        history,
        LaterLandings::None,
        land,
    );
}

/// A landing of [`trace_paths`]: the specular history of a first landing
/// (`None` for a later one), then as [`Landing`], and whether it is on a
/// glossy surface (then the weight is the flux alone, not times an albedo).
pub(crate) type AnyLanding<'a> =
    dyn FnMut(Option<&[Interaction]>, &Vec3, Vec3, Vec3, Vec3, Rgb, bool) + 'a;

/// [`trace_photon`], going on past the first diffuse vertex to the later
/// landings `later` asks for (each handed to `land` with no history).
#[allow(clippy::too_many_arguments)]
fn trace_paths(
    world: &World,
    max_depth: u32,
    mut ray: Ray,
    mut flux: Rgb,
    rng: &mut Pcg32,
    history: &mut Vec<Interaction>,
    later: LaterLandings,
    land: &mut AnyLanding<'_>,
) {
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

/// The dielectric vertices of one photon of [`trace_branching`] that
/// follow both branches; past them, one branch is picked.
pub(crate) const SPLITS: u32 = 16;

/// Chain types as a trie of their prefixes, for [`trace_branching`]: node
/// 0 is the empty prefix.
pub(crate) struct Prefixes {
    /// Per node, the node after a reflection and after a refraction
    /// ([`NO_NODE`]: no chain goes on so).
    next: Vec<[u32; 2]>,
    /// Per node, whether its prefix is a chain itself.
    chain: Vec<bool>,
}

/// No node of [`Prefixes`].
const NO_NODE: u32 = u32::MAX;

impl Prefixes {
    /// The trie of `chains`' prefixes.
    pub(crate) fn new(chains: &[ChainType]) -> Self {
        let mut next = vec![[NO_NODE; 2]];
        let mut chain = vec![false];
        for c in chains {
            let mut n = 0;
            for &k in &c.0 {
                let slot = next[n][k as usize];
                n = if slot == NO_NODE {
                    next.push([NO_NODE; 2]);
                    chain.push(false);
                    let m = next.len() - 1;
                    next[n][k as usize] = m as u32;
                    m
                } else {
                    slot as usize
                };
            }
            chain[n] = true;
        }
        Prefixes { next, chain }
    }

    /// The node after `k` from `node`, if a chain goes on so.
    fn step(&self, node: u32, k: Interaction) -> Option<u32> {
        Some(self.next[node as usize][k as usize]).filter(|&m| m != NO_NODE)
    }
}

/// Follows one photon as [`trace_photon`] does, but only along prefixes of
/// the chains asked for (`live`), and with the expectation over a pick
/// where it can afford it:
///
/// - a branch that no chain continues (or that crosses its surface the
///   wrong way) carries nothing and is dropped; where one branch is left,
///   it is taken with its weight as a factor of the flux (`w_R + w_T = 1`,
///   so this is the pick's expectation, with the other branch's zero);
/// - where both are left, the photon follows both, each with its weight,
///   at its first [`SPLITS`] such vertices (depth first, reflection
///   first); past them one is picked with its weight.
///
/// Each is an exact sum or an unbiased sample of the vertex's two
/// branches, so the landings' expected sum is the light tracer's, and no
/// photon follows a branch that cannot end as a chain asked for (it may
/// still land after a prefix of one: not splatted). (The splat's tail: its
/// minor chains are a few per mille of the light, most of it behind rare
/// reflections, e.g. TRRRT in a glass slab, which a Fresnel pick takes
/// once in 10^4 photons, while a photon that follows both branches at each
/// internal bounce lands along it every time it can.)
///
/// `history` and `stack` are scratch space kept from photon to photon;
/// `splits` is the most vertices that follow both branches.
#[allow(clippy::too_many_arguments)]
pub(crate) fn trace_branching(
    world: &World,
    max_depth: u32,
    ray: Ray,
    flux: Rgb,
    rng: &mut Pcg32,
    history: &mut Vec<Interaction>,
    stack: &mut Vec<Branching>,
    live: &Prefixes,
    mut splits: u32,
    land: &mut Landing<'_>,
) {
    stack.clear();
    stack.push((ray, flux, 0, None, 0));
    while let Some((mut ray, mut flux, depth, kind, mut node)) = stack.pop() {
        history.truncate(depth);
        history.extend(kind);
        while let Some(hit) = world.intersect(&ray) {
            let fc = hit.facing(ray.dir);
            let (ng, ns) = (fc.ng, fc.ns);
            let wi = -fc.d;
            let material = world.material(&hit);
            if let Some(albedo) = world.albedo(&hit, fc.front) {
                if live.chain[node as usize] && !albedo.is_black() {
                    land(history, &hit.p, ng, ns, wi, albedo * flux);
                }
                break;
            }
            if history.len() >= max_depth as usize {
                break;
            }
            let [reflect, refract] = transport::branches(material, &fc, Carried::Flux);
            let open = |b: Option<transport::Branch>, k: Interaction| {
                b.filter(|b| !b.blocked)
                    .and_then(|b| live.step(node, k).map(|n| (b, n)))
            };
            let r = open(reflect, Interaction::Reflect);
            let t = open(refract, Interaction::Refract);
            let (branch, kind, next) = match (r, t) {
                (Some((r, rn)), Some((t, tn))) if splits > 0 => {
                    splits -= 1;
                    let later = world.spawn(hit.p, hit.ng, t.dir);
                    stack.push((
                        later,
                        flux * t.weight,
                        history.len(),
                        Some(Interaction::Refract),
                        tn,
                    ));
                    flux *= r.weight;
                    (r, Interaction::Reflect, rn)
                }
                // The pick is the Fresnel share (the flux keeps the tint).
                (Some((r, rn)), Some((t, tn))) => {
                    let (b, k, n) = if rng.uniform() >= r.fresnel {
                        (t, Interaction::Refract, tn)
                    } else {
                        (r, Interaction::Reflect, rn)
                    };
                    flux *= b.weight / b.fresnel;
                    (b, k, n)
                }
                (Some((b, n)), None) => {
                    flux *= b.weight;
                    (b, Interaction::Reflect, n)
                }
                (None, Some((b, n))) => {
                    flux *= b.weight;
                    (b, Interaction::Refract, n)
                }
                (None, None) => break,
            };
            if flux.is_black() {
                break;
            }
            history.push(kind);
            node = next;
            ray = world.spawn(hit.p, hit.ng, branch.dir);
        }
    }
}

/// A branch of [`trace_branching`] still to follow: ray, flux, the
/// history's length before it and the interaction it adds (the history's
/// prefix is intact when it is popped: the subtree followed first only
/// wrote past it), and its node of the chains' trie.
pub(crate) type Branching = (Ray, Rgb, usize, Option<Interaction>, u32);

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

#[cfg(test)]
mod tests {
    use super::*;

    /// For the same rays from the light, the landings' flux along a set of
    /// chains has the same expectation whether every branch is picked by
    /// its Fresnel weight ([`trace_photon`]), the chains' prefixes prune
    /// the picks ([`trace_branching`] with no splits), or the branches
    /// split at every vertex: the three totals agree within four of their
    /// standard errors (from each ray's repeated traces), and splitting
    /// has a fraction of the picks' spread.
    #[test]
    fn branching_keeps_the_light_tracers_expectation() {
        let dir = tempfile::tempdir().unwrap();
        let g = crate::scene::generate::generate("slab", Some(8)).unwrap();
        crate::scene::generate::write(&g, dir.path()).unwrap();
        let scene = crate::scene::load(&dir.path().join("slab.toml"))
            .unwrap()
            .scene;
        let world = World::new(&scene);
        let chains: Vec<ChainType> = ["TT", "TRT", "TRRT", "TRRRT", "RT", "R"]
            .iter()
            .map(|c| c.parse().unwrap())
            .collect();
        let wanted: std::collections::HashSet<&[Interaction]> =
            chains.iter().map(|c| c.0.as_slice()).collect();
        let live = Prefixes::new(&chains);
        let specular: Vec<&crate::scene::Triangle> = scene
            .triangles
            .iter()
            .filter(|t| scene.materials[t.material as usize].is_specular())
            .collect();
        let o = world.lights[0].position;
        let mut aim = Pcg32::new(5, 0);
        let (rays, repeats) = (400, 64);
        // Per estimator: the total of the rays' means, and its variance.
        let mut totals = [(0.0, 0.0); 3];
        let (mut history, mut stack) = (Vec::new(), Vec::new());
        for j in 0..rays {
            let t = specular[(aim.uniform() * specular.len() as Float) as usize % specular.len()];
            let (a, b) = (aim.uniform().sqrt(), aim.uniform());
            let x = t.p[0] * (1.0 - a) + t.p[1] * (a * (1.0 - b)) + t.p[2] * (a * b);
            let ray = Ray::new(o, (x - o).normalize());
            for (e, total) in totals.iter_mut().enumerate() {
                let mut rng = Pcg32::new(11 + e as u64, j);
                let samples: Vec<Float> = (0..repeats)
                    .map(|_| {
                        let mut sum = 0.0;
                        let land = &mut |h: &[Interaction], _: &Vec3, _, _, _, w: Rgb| {
                            if wanted.contains(h) {
                                sum += w.luminance();
                            }
                        };
                        history.clear();
                        match e {
                            0 => {
                                trace_photon(&world, 8, ray, Rgb::ONE, &mut rng, &mut history, land)
                            }
                            _ => trace_branching(
                                &world,
                                8,
                                ray,
                                Rgb::ONE,
                                &mut rng,
                                &mut history,
                                &mut stack,
                                &live,
                                if e == 1 { 0 } else { SPLITS },
                                land,
                            ),
                        }
                        sum
                    })
                    .collect();
                let n = repeats as Float;
                let mean = samples.iter().sum::<Float>() / n;
                let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<Float>() / (n - 1.0);
                total.0 += mean;
                total.1 += var / n;
            }
        }
        let [(picks, vp), (pruned, v0), (split, vs)] = totals;
        eprintln!(
            "totals: picks {picks:.5} +- {:.5}, pruned {pruned:.5} +- {:.5}, split {split:.5} +- {:.5}",
            vp.sqrt(),
            v0.sqrt(),
            vs.sqrt()
        );
        assert!(split > 0.0);
        assert!(
            (picks - split).abs() < 4.0 * (vp + vs).sqrt(),
            "picks {picks} split {split}"
        );
        assert!(
            (pruned - split).abs() < 4.0 * (v0 + vs).sqrt(),
            "pruned {pruned} split {split}"
        );
        assert!(
            vs < 0.25 * vp,
            "splitting did not cut the spread: {vs} vs {vp}"
        );
    }
}
