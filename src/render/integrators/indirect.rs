//! Indirect light: the light that reaches a diffuse point the camera sees
//! after one or more further diffuse vertices.
//!
//! | parameter (flag, `[integrator]` key) | default | meaning |
//! |---|---|---|
//! | `indirect_paths` | as [`Indirect::PATHS_NOISE`] asks, 4 to 64 ([`resolve_paths`]; 4 per pass under `--seconds` or `--passes`) | paths per pixel from each diffuse point the camera reaches ([`Indirect::paths`]) |
//! | `indirect_photons` | 64 per pixel, fewer as [`Indirect::REFLECTED_NOISE`] asks (a closed room: as [`Indirect::NOISE`] asks) | photons per light of the light-traced classes ([`Indirect::photons`]) |
//! | `indirect_seed` | fixed | the paths' and photons' seed ([`Indirect::seed`]) |
//! | `--max-depth` | the scene's | the most vertices of a path, [`Indirect::max_vertices`] less one |
//!
//! At a diffuse point `x_1` the camera reaches (directly or behind its own
//! specular bounces), the radiance towards the camera is
//!
//! `L(x_1) = L_direct + L_caustic + L_indirect`,
//!
//! the first two carried by light with no other diffuse vertex (direct
//! light, [`crate::render::camera_paths::direct_light`], and the caustics of the
//! gather and the splat). `L_indirect` holds every path with at least one
//! more diffuse vertex. Two estimators share it, by the vertex next to the
//! light:
//!
//! - **Diffuse** (diffuse interreflection, light through glass between two
//!   diffuse bounces): a path tracer with next-event estimation from every
//!   diffuse point the camera reaches, directly or behind its own specular
//!   bounces: [`Indirect::paths`] camera rays through a stratified pattern
//!   of each pixel, one path each, so that a pixel on an edge gets its
//!   pixel integral ([`integrate_tile`]; with adaptive refinement,
//!   [`path_traced`] at each of its samples). In a closed room, where a
//!   light tracer's photons bounce on and land seen many times, the light
//!   tracer takes this class at the points seen directly instead
//!   ([`DiffuseBy`], decided by a pilot in [`resolve`]). A point light
//!   is connected to exactly at each diffuse vertex, so the rare paths of
//!   an open scene (floor, glass, floor) cost what the common ones do.
//! - **Specular** (a caustic that lands and reflects on): a point light
//!   cannot be hit, so the light tracer takes them, photons aimed at the
//!   specular objects and splatted at each landing after their first
//!   diffuse vertex ([`crate::render::reference::LaterLandings::LightSpecular`],
//!   [`Indirect::photons`] per light), for the points the camera sees
//!   directly, or, where two pilots predict it less noisy
//!   ([`resolve_reflected`]: under water seen from below), the camera's
//!   paths adding the caustic photon map's radiance at each diffuse
//!   vertex after the first ([`ReflectedBy`]); behind the camera's own
//!   bounces the map always takes them.
//!
//! The path tracer: `L_indirect(x_1) = int albedo/pi L(x_2 -> x_1) cos dw`,
//! with `x_2` reached through any specular vertices, and at each later
//! diffuse point `x_k` the direct light `L_direct(x_k)` plus the same
//! integral again. Each path leaves `x_k` in a direction drawn from the
//! cosine lobe mixed with the cones of the specular objects
//! ([`crate::render::guide`]: the factor is at most twice the albedo; the cosine
//! lobe alone, factor the albedo, in a scene without specular objects),
//! picks each specular branch by its Fresnel weight (the factor is then
//! `(n_i/n_t)^2` on refraction, one on reflection, the conductor's
//! reflectance; at the first two dielectrics of each segment both branches
//! go on to their next diffuse point, one of them no further: [`path`]),
//! adds its throughput times `L_direct` at every diffuse point it lands
//! on, and goes on with Russian roulette from the second
//! diffuse bounce ([`crate::transport::diffuse::roulette`]: every weight
//! is at most the path's albedo product before it, so no weight is
//! unbounded). A path has at most [`Indirect::max_vertices`] scattering
//! vertices in all, the camera's specular bounces included (Mitsuba's
//! `max_depth - 1`, its path segments less the one to the light).
//!
//! Determinism: each diffuse point draws from its own stream, seeded by a
//! hash of the point and its outgoing direction, so the estimate depends on
//! nothing but the point (the same for any thread count, tile or part);
//! the light tracer's batches are seeded and summed exactly.

use crate::math::{Float, Pcg32, Rgb};
use crate::transport::{self, Carried};

use crate::render::camera_paths::{self, DiffusePoint};
use crate::render::caustic_map::CausticMap;
use crate::render::world::World;

/// Settings of the indirect light.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Indirect {
    /// Photons per light light-traced for the indirect light whose vertex
    /// next to the light is specular, without a time budget (with one, the
    /// trace runs for [`Indirect::SHARE`] of it).
    pub photons: u64,
    /// Paths traced from each diffuse point the camera reaches.
    pub paths: u32,
    /// The most scattering vertices of a whole path (Mitsuba's `max_depth
    /// - 1`).
    pub max_vertices: u32,
    /// Seed of the paths' streams.
    pub seed: u64,
    /// Which estimator takes the indirect light whose vertex next to the
    /// light is diffuse at the points the camera sees directly.
    pub diffuse: DiffuseBy,
    /// Which estimator takes the caustics that land and reflect on at
    /// the points the camera sees directly, where the camera's paths take
    /// the diffuse class.
    pub reflected: ReflectedBy,
    /// Where the light tracer takes that class (a closed room, whose noise
    /// is then the image's), the relMSE its image aims for: [`resolve`]
    /// raises [`Indirect::photons`] to the count a pilot predicts for it
    /// (at most [`Indirect::MAX_PHOTONS_PER_PIXEL`] per pixel). `None`:
    /// `photons` exactly (the command line's choice under a time budget,
    /// where the trace runs for its share of the time instead).
    pub noise: Option<Float>,
    /// The relMSE the camera's paths aim for, where their count is the
    /// default's: [`resolve_paths`] lowers [`Indirect::paths`] to the count
    /// a pilot predicts for it (at least [`Indirect::PATHS_PER_PASS`]).
    /// `None`: `paths` exactly (a count given, or a budget's passes).
    pub paths_noise: Option<Float>,
}

/// The estimator of the indirect light whose vertex next to the light is
/// diffuse, at the diffuse points the camera sees directly (behind its own
/// bounces the paths always take it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DiffuseBy {
    /// Decided per scene by a pilot light trace ([`resolve`]).
    Auto,
    /// The camera's paths.
    Paths,
    /// The light tracer (with the caustics that reflect on).
    Photons,
}

/// The estimator of the caustics that land and reflect on (a vertex next
/// to the light specular, two or more diffuse ones) at the diffuse points
/// the camera sees directly, where the camera's paths take the diffuse
/// class (behind the camera's own bounces the caustic map always takes
/// them).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ReflectedBy {
    /// Decided per scene by a pilot of each ([`resolve_reflected`]).
    Auto,
    /// The light tracer's later landings, connected to the camera.
    Photons,
    /// The camera's paths, adding the caustic map's radiance at each
    /// diffuse vertex after the first ([`crate::render::caustic_map`]).
    Map,
}

/// Photons per light of [`resolve`]'s pilot (16 batches).
const PILOT: u64 = 16 * crate::render::reference::BATCH;

/// `settings` with [`DiffuseBy::Auto`] decided: the light tracer where its
/// photons would land at least [`LANDINGS_PER_PATH`] times per pixel for
/// each path a pixel gets (a closed room, where every photon bounces on
/// and lands seen many times), else the paths (an open scene, where most
/// photons leave after their first bounce). The pilot traces [`PILOT`]
/// photons per light over the whole sphere with a fixed seed, counting the
/// landings after a diffuse vertex of photons whose first vertex is
/// diffuse: the same decision for any thread count and part.
pub fn resolve(world: &World, settings: &Indirect) -> Indirect {
    if settings.diffuse != DiffuseBy::Auto {
        return *settings;
    }
    let cam = &world.scene.camera;
    let pixels = (u64::from(cam.width) * u64::from(cam.height)).max(1) as Float;
    // (The light tracer does not scatter at a glossy surface.)
    let glossy = world.scene.materials.iter().any(|m| m.is_glossy());
    let diffuse = if settings.photons == 0 || world.scene.lights.is_empty() || glossy {
        DiffuseBy::Paths
    } else {
        let options = crate::render::reference::ReferenceOptions {
            photons: PILOT,
            seed: settings.seed ^ 0x0070_11e7,
            chains: Some(Vec::new()),
            later: crate::render::reference::LaterLandings::LightDiffuse,
            max_depth: settings.max_vertices.saturating_sub(1),
            ..Default::default()
        };
        let (_, s) = crate::render::reference::light_trace_exact(world, &options, &|_| {});
        let per_photon = s.splats as Float / s.photons.max(1) as Float;
        let per_pixel = per_photon * settings.photons as Float / pixels;
        if per_pixel >= LANDINGS_PER_PATH * Float::from(settings.paths.max(1)) {
            DiffuseBy::Photons
        } else {
            DiffuseBy::Paths
        }
    };
    let photons = match settings.noise {
        Some(target) if diffuse == DiffuseBy::Photons => {
            let cap = Indirect::MAX_PHOTONS_PER_PIXEL * pixels as u64;
            let wanted = crate::render::noise_pilot::photons_for(world, settings, target);
            wanted.clamp(settings.photons, cap.max(settings.photons))
        }
        _ => settings.photons,
    };
    Indirect {
        diffuse,
        photons,
        ..*settings
    }
}

/// The light tracer's side of [`resolve_reflected`]'s comparison.
pub struct ReflectedPilot {
    /// The light trace's predicted relMSE at the default photons
    /// ([`Indirect::default_photons`]).
    pub traced: Float,
    /// The pilot of the whole light-traced image (the denominators).
    pub whole: crate::render::film::Film,
    /// Photons per light the pilots traced.
    pub photons: u64,
    /// The pilots' wall time (s).
    pub seconds: Float,
}

/// The light tracer's pilot of the caustics that land and reflect on
/// ([`crate::render::noise_pilot::light_trace_relmse`], fixed seeds), where
/// [`ReflectedBy::Auto`] is to be decided and the camera's paths take the
/// diffuse class.
pub fn reflected_pilot(world: &World, settings: &Indirect) -> Option<ReflectedPilot> {
    // (Without a specular surface the class is empty: no pilot.)
    let specular = world.scene.has_specular();
    let wanted = settings.reflected == ReflectedBy::Auto
        && specular
        && settings.diffuse == DiffuseBy::Paths
        && settings.paths > 0
        && settings.photons > 0;
    wanted.then(|| {
        let later = crate::render::reference::LaterLandings::LightSpecular;
        let clock = std::time::Instant::now();
        let (r, whole) = crate::render::noise_pilot::light_trace_relmse(world, settings, later);
        let seconds = clock.elapsed().as_secs_f64();
        let cam = &world.scene.camera;
        let photons = Indirect::default_photons(u64::from(cam.width) * u64::from(cam.height));
        ReflectedPilot {
            traced: r / photons as Float,
            whole,
            photons: crate::render::noise_pilot::LIGHT_PILOT_PHOTONS,
            seconds,
        }
    })
}

/// Below this predicted relMSE of the light tracer's caustics that land
/// and reflect on ([`ReflectedPilot::traced`]), a tenth of
/// [`Indirect::NOISE`], the light tracer keeps them without a look at
/// the map's (whose photons are then not traced).
pub const REFLECTED_FLOOR: Float = 1e-4;

/// `settings` with [`ReflectedBy::Auto`] decided, given the light tracer's
/// `pilot`: the caustic map of `options` where its estimate at the
/// default [`Indirect::PATHS`] paths per pixel, its cost weighed by
/// [`MAP_COST`], has the lower predicted relMSE
/// ([`crate::render::noise_pilot::map_paths_relmse`], fixed seeds); else (no map)
/// the light tracer. The counts are the converged default's, so that a
/// time budget renders with the estimator it does.
pub fn resolve_reflected(
    world: &World,
    options: &crate::render::RenderOptions,
    settings: &Indirect,
    pilot: &ReflectedPilot,
) -> Indirect {
    if settings.reflected != ReflectedBy::Auto {
        return *settings;
    }
    let reflected = match options.caustic_map.as_deref() {
        Some(map) => {
            let mapped = crate::render::noise_pilot::map_paths_relmse(
                world,
                options,
                settings,
                map,
                &pilot.whole,
            );
            if mapped * MAP_COST / Float::from(Indirect::PATHS) < pilot.traced {
                ReflectedBy::Map
            } else {
                ReflectedBy::Photons
            }
        }
        None => ReflectedBy::Photons,
    };
    Indirect {
        reflected,
        ..*settings
    }
}

/// `settings` with the camera's paths counted for [`Indirect::paths_noise`]:
/// `ceil(v / target)` paths per pixel, where `v` is the relMSE a pilot
/// predicts for one path per pixel
/// ([`crate::render::noise_pilot::paths_relmse`], with the estimators
/// `options` has decided), between [`Indirect::PATHS_PER_PASS`] and the
/// count asked. A scene whose indirect light is faint beside its direct
/// light takes few paths; a bright one keeps the default's.
pub fn resolve_paths(
    world: &World,
    options: &crate::render::RenderOptions,
    settings: &Indirect,
) -> Indirect {
    let Some(target) = settings.paths_noise.filter(|t| *t > 0.0) else {
        return *settings;
    };
    if settings.paths <= Indirect::PATHS_PER_PASS {
        return *settings;
    }
    let v = crate::render::noise_pilot::paths_relmse(world, options, settings);
    let wanted = if v.is_finite() {
        (v / target).ceil().clamp(0.0, Float::from(settings.paths)) as u32
    } else {
        settings.paths
    };
    Indirect {
        paths: wanted.clamp(Indirect::PATHS_PER_PASS, settings.paths),
        ..*settings
    }
}

/// `settings` with the light-traced photons of the caustics that land and
/// reflect on counted for [`Indirect::REFLECTED_NOISE`], where the light
/// tracer keeps them and the count is the default's
/// ([`Indirect::noise`] set): the default's photons times the pilot's
/// predicted relMSE at that count over the target, at most the default's
/// and at least the pilot's own photons.
pub fn resolve_reflected_photons(settings: &Indirect, pilot: &ReflectedPilot) -> Indirect {
    let counted = settings.noise.is_some()
        && settings.diffuse == DiffuseBy::Paths
        && settings.reflected == ReflectedBy::Photons
        && pilot.traced.is_finite();
    if !counted {
        return *settings;
    }
    let wanted = settings.photons as Float * pilot.traced / Indirect::REFLECTED_NOISE;
    let photons =
        (wanted.ceil().min(u64::MAX as Float) as u64).clamp(PILOT, settings.photons.max(PILOT));
    Indirect {
        photons,
        ..*settings
    }
}

/// How much more a relMSE point of the caustic map's estimate costs than
/// one of the light tracer's, at the default counts ([`resolve_reflected`]):
/// on the tuning slab, 64 paths per pixel with the map's lookups took 7.6
/// s more than the light trace of 64 photons per pixel (0.7 s), on the
/// water 3.6 s more.
pub const MAP_COST: Float = 8.0;

/// Landings per pixel per path from which the light tracer takes the
/// diffuse class. On the committed box (64 x 64) 52 landings per pixel (262k
/// photons) had 0.4 times the relMSE of 64 paths per pixel, in less time: a
/// landing is worth about three paths there, and break-even is near 0.3
/// landings per path; on the committed slab 0.07 landings per pixel had 7
/// times the paths' relMSE.
pub const LANDINGS_PER_PATH: Float = 0.25;

impl Indirect {
    /// The default paths per pixel of a one-pass render.
    pub const PATHS: u32 = 64;
    /// The default paths per pixel and pass of a progressive render (a
    /// time budget, several passes): its passes add up.
    pub const PATHS_PER_PASS: u32 = 4;
    /// The default photons per light and pixel: 2^22 at 256 x 256, so
    /// that the light trace's noise per pixel does not grow with the
    /// resolution (chosen for time, not tuned for error).
    pub const PHOTONS_PER_PIXEL: u64 = 64;
    /// The relMSE a closed room's light trace aims for by default
    /// ([`Indirect::noise`]).
    pub const NOISE: Float = 1e-3;
    /// The relMSE the camera's paths aim for by default
    /// ([`Indirect::paths_noise`]; chosen on the tuning set: see
    /// [`resolve_paths`]).
    pub const PATHS_NOISE: Float = 1e-4;
    /// The relMSE the light trace of the caustics that land and reflect
    /// on aims for by default, where the camera's paths take the diffuse
    /// class ([`resolve_reflected_photons`]): a quarter of
    /// [`Indirect::PATHS_NOISE`] (chosen, not tuned).
    pub const REFLECTED_NOISE: Float = 0.25 * Self::PATHS_NOISE;
    /// The most photons per light and pixel [`Indirect::noise`] may ask
    /// for: 2^26 at 256 x 256.
    pub const MAX_PHOTONS_PER_PIXEL: u64 = 1024;

    /// The default photons per light for an image of `pixels` pixels
    /// ([`Indirect::PHOTONS_PER_PIXEL`] each, at least 2^16).
    pub fn default_photons(pixels: u64) -> u64 {
        (Self::PHOTONS_PER_PIXEL * pixels).max(1 << 16)
    }
    /// The share of a time budget the splat leaves to the light trace of
    /// the caustics that reflect on, with the camera's passes' share; the
    /// trace runs for what the budget has left after the splat less the
    /// passes' share (chosen with [`crate::render::splat::PATHS_SHARE`] on
    /// the field tuning set: with 0.3 of it the water's relMSE at 4 s fell
    /// 2.9x from 0.15's).
    pub const SHARE: Float = 0.3;
    /// The same share when the light trace takes the diffuse class too
    /// (chosen, not tuned).
    pub const SHARE_DIFFUSE: Float = 0.5;
    /// The seed of the light trace and of the paths.
    pub const SEED: u64 = 0x1d1_7ec7;
}

/// The indirect light of the pixels `[x0, x1) x [y0, y1)` (row by row,
/// as `out` holds them), added to `out`: each pixel's integral over its
/// area, `settings.paths` camera rays through a stratified pattern of the
/// pixel (shifted by the pass's `offset`) with one path each, so that the
/// indirect light of a pixel on an edge is its pixel integral as the
/// other integrators' light is. `None` once `stop` says so (checked
/// between pixels).
pub(crate) fn integrate_tile(
    world: &World,
    options: &crate::render::RenderOptions,
    settings: &Indirect,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    offset: (Float, Float),
    out: &mut [Rgb],
    stop: &dyn Fn() -> bool,
) -> Option<()> {
    let n = settings.paths;
    if n == 0 {
        return Some(());
    }
    let cam = &world.scene.camera;
    let one = Indirect {
        paths: 1,
        ..*settings
    };
    // (The emitters these camera paths meet are the main pass's.)
    let path = crate::render::camera_paths::PathSettings {
        emitters: false,
        ..options.path
    };
    let mut i = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            if stop() {
                return None;
            }
            let mut sum = Rgb::ZERO;
            for k in 0..n {
                let (dx, dy) = crate::render::sampling::pixel_sample(k, n);
                let (dx, dy) = ((dx + offset.0).fract(), (dy + offset.1).fract());
                let ray = cam.ray(x as Float + dx, y as Float + dy);
                sum += camera_paths::radiance_with_throughput(world, &ray, &path, &mut |dp, t| {
                    path_traced_branch(world, dp, t, &one, options.caustic_map.as_deref())
                });
            }
            out[i] += sum / n as Float;
            i += 1;
        }
    }
    Some(())
}

/// The stream of the point `dp`: a hash (SplitMix64's finalizer over the
/// bits of the point and of its outgoing direction) with `seed`.
pub(crate) fn stream_of(dp: &DiffusePoint, seed: u64) -> (u64, u64) {
    let mix = crate::render::sampling::mix64;
    let mut h = mix(seed ^ 0x9e37_79b9_7f4a_7c15);
    for c in dp.hit.p.iter().chain(dp.wo.iter()) {
        h = mix(h ^ c.to_bits());
    }
    (h, mix(h ^ 0x2545_f491_4f6c_dd1d))
}

/// The camera throughput below which a branch's paths are played by
/// Russian roulette ([`path_traced_branch`]; chosen, not tuned).
pub const BRANCH_THROUGHPUT: Float = 0.5;

/// [`path_traced`] at a point the camera reaches with throughput `t`
/// (behind its own specular bounces, where each bounce splits the camera
/// path into its reflected and refracted branches): traced with
/// probability `p = min(1, max_c t_c / BRANCH_THROUGHPUT)` and weighted
/// `1 / p`, so that a faint branch (a Fresnel reflection off glass, a few
/// per cent) costs its share of the light, not a path. Unbiased; the
/// branch's weight `t / p` is at most [`BRANCH_THROUGHPUT`]. The roulette
/// draws from its own stream of the point.
pub fn path_traced_branch(
    world: &World,
    dp: &DiffusePoint,
    t: Rgb,
    settings: &Indirect,
    map: Option<&CausticMap>,
) -> Rgb {
    let p = (t.max_channel() / BRANCH_THROUGHPUT).min(1.0);
    if p >= 1.0 {
        return path_traced(world, dp, settings, map);
    }
    let (seed, stream) = stream_of(dp, settings.seed ^ 0xb4a9_c4e1);
    if Pcg32::new(seed, stream).uniform() >= p {
        return Rgb::ZERO;
    }
    path_traced(world, dp, settings, map) / p
}

/// The mean of `settings.paths` paths from `dp` (black when the camera
/// path has used every vertex): the indirect light whose vertex next to
/// the light is diffuse.
pub fn path_traced(
    world: &World,
    dp: &DiffusePoint,
    settings: &Indirect,
    map: Option<&CausticMap>,
) -> Rgb {
    // x_1 is vertex depth + 1; a further diffuse vertex needs one more.
    let used = dp.depth + 1;
    let photons_here = dp.depth == 0 && settings.diffuse == DiffuseBy::Photons;
    if settings.paths == 0 || used >= settings.max_vertices || photons_here {
        return Rgb::ZERO;
    }
    let (seed, stream) = stream_of(dp, settings.seed);
    let mut rng = Pcg32::new(seed, stream);
    // The caustics landing on a glossy point come from the map alone (no
    // chain ends on a glossy lobe), seen directly or not.
    let mut sum = Rgb::ZERO;
    if let Some(map) = map.filter(|_| dp.glossy) {
        sum += map.radiance(world, dp, settings.max_vertices - used) * settings.paths as Float;
    }
    // Behind the camera's bounces the caustics that land and reflect on
    // come from the map (the light tracer's reach the points seen directly,
    // along paths with no glossy vertex, unless the map takes them there
    // too).
    let adds = Adds {
        map,
        diffuse_map: dp.depth > 0 || dp.glossy || settings.reflected == ReflectedBy::Map,
        direct: true,
        split: true,
    };
    for _ in 0..settings.paths {
        sum += path(world, dp, used, settings.max_vertices, adds, &mut rng);
    }
    sum / settings.paths as Float
}

/// What a path adds at the diffuse points it reaches.
#[derive(Clone, Copy)]
pub(crate) struct Adds<'m> {
    /// The caustic map, for the caustics that land and reflect on.
    pub map: Option<&'m CausticMap>,
    /// Whether the map's radiance is added at diffuse points too (else at
    /// glossy ones alone, and at any past a glossy vertex).
    pub diffuse_map: bool,
    /// Whether the direct light is added (off: the map's radiance alone).
    pub direct: bool,
    /// Whether a segment's first [`SPLITS`] dielectrics send both branches
    /// on ([`path`]; off: the Fresnel pick alone, the tests' comparison).
    pub split: bool,
}

/// One path from `dp` (its `used` vertices so far): the sum of its
/// throughput times the direct light at each diffuse point it reaches,
/// and the caustic radiance of the map there, as `adds` says.
///
/// **Both branches of the first dielectrics.** Where a segment between
/// two diffuse points meets a dielectric whose two branches both go on,
/// the path goes on down the one picked by its Fresnel share `p`, and the
/// other branch is traced to its next diffuse point too, which adds its
/// light there (the direct light and the map's) and ends; so at the first
/// [`SPLITS`] such dielectrics along each branch. Each branch's light
/// there takes its own weight `w` (the tint, with the reflectance or
/// transmittance: the product over the segment's vertices; a faint one,
/// under [`SIDE_WEIGHT`], by roulette), the continuation past it `w / p`:
/// the expectation is the Fresnel pick's, without its noise in the light
/// of the next point (a floor under a glass slab that sees the lit floor
/// through the glass, its entry and exit each picked, is a firefly).
/// Later dielectrics are picked.
pub(crate) fn path(
    world: &World,
    dp: &DiffusePoint,
    mut used: u32,
    max: u32,
    adds: Adds<'_>,
    rng: &mut Pcg32,
) -> Rgb {
    let Adds {
        map,
        mut diffuse_map,
        direct,
        split,
    } = adds;
    let mut at = *dp;
    let mut beta = Rgb::ONE;
    let mut sum = Rgb::ZERO;
    // The split-off branches of a segment (empty between segments).
    let mut sides = Vec::new();
    // The light a path adds at the diffuse point `next` with throughput `b`.
    let light_at = |next: &DiffusePoint, b: Rgb, used: u32, diffuse_map: bool| {
        let mut l = Rgb::ZERO;
        if direct {
            l += b * camera_paths::direct_light(world, next);
        }
        // (A caustic photon has a specular vertex: none fits a path
        // without one left.)
        let wanted = next.glossy || diffuse_map;
        if let Some(map) = map.filter(|_| used < max && wanted) {
            l += b * map.radiance(world, next, max - used);
        }
        l
    };
    for bounce in 0.. {
        if bounce > 0 {
            match transport::diffuse::roulette(beta, rng.uniform()) {
                Some(b) => beta = b,
                None => break,
            }
        }
        let u = [rng.uniform(), rng.uniform()];
        let bounced = if at.glossy {
            crate::render::glossy::sample(world, &at, [u[0], u[1], rng.uniform()])
        } else if world.guide.is_empty() {
            transport::diffuse::bounce(at.ng, at.ns, at.wo, at.albedo, Carried::Radiance, u)
        } else {
            let u = [u[0], u[1], rng.uniform()];
            world.guide.bounce(at.hit.p, at.ng, at.ns, at.albedo, u)
        };
        let Some((dir, w)) = bounced else {
            break;
        };
        beta *= w;
        // (Past a glossy vertex the light tracer's landings do not reach.)
        diffuse_map |= at.glossy;
        let ray = world.spawn(at.hit.p, at.hit.ng, dir);
        let mut seg = Segment {
            used,
            beta,
            pick: 1.0,
            splits: if split { SPLITS } else { 0 },
        };
        let next = seg.trace(world, ray, max, rng, &mut sides);
        while let Some((ray, mut other)) = sides.pop() {
            if let Some(next) = other.trace(world, ray, max, rng, &mut sides) {
                sum += light_at(&next, other.beta * other.pick, other.used, diffuse_map);
            }
        }
        Segment { used, beta, .. } = seg;
        let Some(next) = next else {
            break;
        };
        // The picked branch's light takes its weight `w`, its
        // continuation `w / p`.
        sum += light_at(&next, beta * seg.pick, used, diffuse_map);
        if used >= max {
            break;
        }
        at = next;
    }
    sum
}

/// A segment of a camera path through specular vertices to its next
/// diffuse (or glossy) point.
struct Segment {
    /// Scattering vertices used.
    used: u32,
    /// The throughput of the continuation (the light at the next point
    /// takes `beta * pick`).
    beta: Rgb,
    /// The product of the Fresnel shares of the branches picked where the
    /// other went on too.
    pick: Float,
    /// The dielectrics left whose two branches both go on.
    splits: u32,
}

/// The dielectrics of a segment (counted along each branch) whose two
/// branches both go on ([`path`]). On the field's tuning slab (5k
/// triangles, 256 x 256, 4 paths per pixel, the relMSE between two
/// seeds): the Fresnel pick alone 2.2e-3, one 1.0e-3, two 3.8e-4, three
/// and four 4.5e-4.
pub const SPLITS: u32 = 2;

/// The weight below which a split-off branch is traced by Russian
/// roulette, with probability `w / SIDE_WEIGHT` and weight its inverse
/// ([`path`]). Chosen on the field's tuning slab and water (relMSE times
/// the paths' thread seconds, against the Fresnel pick alone): the slab
/// 4.0x lower without the roulette, 3.7x at 0.1, 2.7x at 0.2; the water,
/// whose split-off reflections under its surface each look up the caustic
/// map, 1.45x higher without, 1.3x at 0.1, 1.1x at 0.2.
pub const SIDE_WEIGHT: Float = 0.1;

impl Segment {
    /// Follows `ray` to the next diffuse or glossy point, picking each
    /// dielectric's branch by its Fresnel share; while `splits` are left,
    /// a dielectric whose two branches both go on pushes the other branch
    /// (its ray and its segment, weighted by its tint alone, with the
    /// splits left) onto `sides`.
    fn trace(
        &mut self,
        world: &World,
        mut ray: crate::math::Ray,
        max: u32,
        rng: &mut Pcg32,
        sides: &mut Vec<(crate::math::Ray, Segment)>,
    ) -> Option<DiffusePoint> {
        loop {
            let hit = world.intersect(&ray)?;
            self.used += 1;
            if self.used > max {
                return None;
            }
            let fc = hit.facing(ray.dir);
            let material = world.material(&hit);
            if let Some(albedo) = world.albedo(&hit, fc.front) {
                if albedo.is_black() {
                    return None;
                }
                return Some(DiffusePoint {
                    hit,
                    wo: -fc.d,
                    ng: fc.ng,
                    ns: fc.ns,
                    albedo,
                    depth: 0,
                    glossy: false,
                });
            }
            // A glossy point, or (on a smooth plastic) its coating's delta
            // reflection, picked with Mitsuba's share.
            let coating = transport::glossy::smooth_coating_share(material, fc.cos_i, fc.front);
            if material.is_glossy() && rng.uniform() >= coating {
                self.beta *= 1.0 / (1.0 - coating);
                return Some(DiffusePoint {
                    hit,
                    wo: -fc.d,
                    ng: fc.ng,
                    ns: fc.ns,
                    albedo: Rgb::ZERO,
                    depth: 0,
                    glossy: true,
                });
            }
            if coating > 0.0 {
                self.beta *= 1.0 / coating;
            }
            let [reflect, refract] = transport::branches(material, &fc, Carried::Radiance);
            let branch = match (reflect, refract) {
                // The pick is the Fresnel share of the flux: the branch
                // keeps its tint, and the refracted one `(n_i/n_t)^2`.
                (Some(r), Some(t)) => {
                    let (b, o) = if rng.uniform() < r.fresnel {
                        (r, t)
                    } else {
                        (t, r)
                    };
                    if self.splits > 0 && !o.blocked {
                        self.splits -= 1;
                        // A faint branch goes on by roulette.
                        let q = (o.weight.max_channel() / SIDE_WEIGHT).min(1.0);
                        if q >= 1.0 || rng.uniform() < q {
                            sides.push((
                                world.spawn(hit.p, hit.ng, o.dir),
                                Segment {
                                    used: self.used,
                                    // (The branch's own weight: the picks
                                    // before it are undone, `beta * pick`.)
                                    beta: self.beta * self.pick * o.weight * (1.0 / q),
                                    pick: 1.0,
                                    splits: self.splits,
                                },
                            ));
                        }
                        self.pick *= b.fresnel;
                    }
                    self.beta *= b.weight / b.fresnel;
                    b
                }
                (Some(b), None) | (None, Some(b)) => {
                    self.beta *= b.weight;
                    b
                }
                (None, None) => return None,
            };
            if branch.blocked || self.beta.is_black() {
                return None;
            }
            ray = world.spawn(hit.p, hit.ng, branch.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of `n` paths from `dp` with or without the split, and its
    /// standard error (luminance).
    fn mean_of(world: &World, dp: &DiffusePoint, split: bool, n: u32, seed: u64) -> (Float, Float) {
        let adds = Adds {
            map: None,
            diffuse_map: false,
            direct: true,
            split,
        };
        let mut rng = Pcg32::new(seed, 1);
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let v = path(world, dp, 1, 5, adds, &mut rng).luminance();
            s += v;
            s2 += v * v;
        }
        let m = s / Float::from(n);
        (
            m,
            ((s2 / Float::from(n) - m * m).max(0.0) / Float::from(n)).sqrt(),
        )
    }

    /// On the floor under the shipped glass slab, where a camera path
    /// meets the slab's dielectric on its first bounce, the paths that
    /// send both branches on have the Fresnel pick's expectation (within
    /// four standard errors of the difference, 200,000 paths each, summed
    /// over the floor points of two columns of pixels), and a smaller
    /// spread.
    #[test]
    fn both_branches_keep_the_fresnel_picks_expectation() {
        let dir = tempfile::tempdir().unwrap();
        let g = crate::scene::generate::generate("slab", Some(8)).unwrap();
        crate::scene::generate::write(&g, dir.path()).unwrap();
        let mut scene = crate::scene::load(&dir.path().join("slab.toml"))
            .unwrap()
            .scene;
        scene.camera.set_resolution(16, 16).unwrap();
        let world = World::new(&scene);
        let settings = camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        };
        let mut points = Vec::new();
        for (x, y) in (0..16).flat_map(|y| [(4, y), (11, y)]) {
            let ray = scene.camera.ray(x as Float + 0.5, y as Float + 0.5);
            camera_paths::radiance_with_throughput(&world, &ray, &settings, &mut |dp, _| {
                points.push(*dp);
                Rgb::ZERO
            });
        }
        assert!(points.len() > 8, "{} floor points", points.len());
        let (mut diff, mut var, mut spread) = (0.0, 0.0, [0.0; 2]);
        for (k, dp) in points.iter().enumerate() {
            let (a, sa) = mean_of(&world, dp, true, 200_000, 2 * k as u64);
            let (b, sb) = mean_of(&world, dp, false, 200_000, 2 * k as u64 + 1);
            diff += a - b;
            var += sa * sa + sb * sb;
            spread[0] += sa;
            spread[1] += sb;
        }
        let se = var.sqrt();
        eprintln!("split - pick: {diff:.4e} (SE {se:.2e}); spreads {spread:?}");
        assert!(diff.abs() < 4.0 * se, "difference {diff} against SE {se}");
        assert!(spread[0] < spread[1], "spreads {spread:?}");
    }
}
