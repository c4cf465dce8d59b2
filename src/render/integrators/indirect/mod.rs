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
//! go on to their next diffuse point, one of them no further: [`path()`]),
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

use crate::math::Float;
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

mod path;

pub(crate) use path::{Adds, integrate_tile, path, stream_of};
pub use path::{BRANCH_THROUGHPUT, SIDE_WEIGHT, SPLITS, path_traced, path_traced_branch};
