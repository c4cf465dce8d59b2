//! Camera paths, direct light, caustics, the film and image output.
//!
//! The image is computed per pixel from a fixed sample pattern, so it is
//! identical for any thread count: tiles are scheduled in parallel but each
//! pixel's value depends on nothing but its own samples.

pub mod adaptive;
pub mod albedo;
pub mod branching;
pub mod budget;
pub mod camera_paths;
pub mod caustic_map;
pub mod caustics;
pub mod compare;
pub mod direct_edges;
pub mod emitters;
pub mod exact;
pub mod false_color;
pub mod film;
pub mod glossy;
pub mod guide;
pub mod integrators;
pub mod light_paths;
pub mod noise_pilot;
pub mod output;
pub mod parts;
pub mod sampling;
pub mod schedule;
pub mod spec;
pub mod world;

pub use integrators::{gather, indirect, reference, splat};

pub use exact::ExactFilm;
pub use film::Film;
pub use parts::Part;
pub use world::World;

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use crate::math::{Float, Rgb};
use camera_paths::PathSettings;
pub use false_color::{CountImage, FalseColor};

/// Options of one render.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Samples per pixel and pass (the fixed stratified pattern of
    /// [`sampling::pixel_sample`]).
    pub spp: u32,
    /// Progressive passes over the image, each with `spp` samples per pixel
    /// in a pattern shifted per pass ([`sampling::pass_offset`]); the image
    /// is the mean of the passes done.
    pub passes: u32,
    /// Stop after the pass during which this many seconds have passed.
    pub seconds: Option<Float>,
    /// Stop after the current pass once this flag is set (Ctrl-C).
    pub stop: Option<Arc<AtomicBool>>,
    /// Camera path settings.
    pub path: PathSettings,
    /// Tile side in pixels.
    pub tile: u32,
    /// Caustics to add at diffuse points (`None`: direct light only).
    pub caustics: Option<caustics::CausticSettings>,
    /// Add direct light at diffuse points (off: caustics only, to compare
    /// with a light tracer restricted to the same chains).
    pub direct_light: bool,
    /// Add the indirect light at diffuse points (paths with more diffuse
    /// vertices, [`indirect`]); `None`: light with one diffuse vertex only.
    pub indirect: Option<indirect::Indirect>,
    /// Also count, per pixel, this caustic work per camera sample
    /// ([`RenderStats::counts`]).
    pub count: Option<FalseColor>,
    /// Re-integrate, after each pass, the pixels off the line through
    /// their neighbours over a quadtree of cells ([`adaptive`]); `None`: the
    /// fixed pattern only.
    pub adaptive: Option<adaptive::Adaptive>,
    /// Integrate the direct light over the pixels where it has an edge
    /// ([`direct_edges`]); `None`: the samples' direct light only.
    pub direct_edges: Option<direct_edges::DirectEdges>,
    /// Integrate the caustics at the diffuse points the camera sees
    /// directly from the light side over each pixel ([`splat`]) instead of
    /// at the camera samples, which then gather caustics only behind the
    /// camera's own specular bounces; `None`: gather everywhere.
    pub splat: Option<splat::SplatOptions>,
    /// The share of the work to do ([`parts`]): the gather's tiles, the
    /// splat's roots and its tail's batches. Adaptive refinement reads
    /// neighbouring pixels across tiles, so a part of several must leave
    /// it off (the command line refuses the pair).
    pub part: Part,
    /// The caustic photon map of the indirect light behind the camera's
    /// bounces ([`caustic_map`]); the render builds it where it is needed,
    /// so `None` here unless given.
    pub caustic_map: Option<Arc<caustic_map::CausticMap>>,
    /// The shares of a time budget for the camera's passes and the light
    /// trace ([`budget`]); the render sets them from its pilots, so `None`
    /// here unless given (then the fixed shares).
    pub shares: Option<budget::Shares>,
}

impl RenderOptions {
    /// True when the camera samples gather caustics at `dp`: everywhere
    /// without [`RenderOptions::splat`], else only behind specular bounces.
    pub(crate) fn gathers_at(&self, dp: &camera_paths::DiffusePoint) -> bool {
        self.splat.is_none() || dp.depth > 0
    }

    /// The camera path of the image's samples: it sees the emitters it
    /// meets where the render adds the direct light (not in a render of
    /// caustics alone).
    pub(crate) fn seen_path(&self) -> PathSettings {
        PathSettings {
            emitters: self.path.emitters && self.direct_light,
            ..self.path
        }
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            spp: 1,
            passes: 1,
            seconds: None,
            stop: None,
            path: PathSettings::default(),
            tile: 16,
            caustics: None,
            direct_light: true,
            indirect: None,
            count: None,
            adaptive: None,
            direct_edges: None,
            splat: None,
            part: Part::WHOLE,
            caustic_map: None,
            shares: None,
        }
    }
}

/// Counts of one render.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    /// Pixel samples traced.
    pub samples: u64,
    /// Passes completed.
    pub passes: u32,
    /// Wall time in seconds.
    pub seconds: Float,
    /// Seconds spent preparing the caustics (building hierarchies, tracing
    /// photon tuples) before the first pass.
    pub setup_seconds: Float,
    /// Caustic work, summed over tiles and passes.
    pub caustics: caustics::CausticStats,
    /// With [`RenderOptions::count`]: the counted work per pixel and sample.
    pub counts: Option<CountImage>,
    /// Thread time in tiles (camera paths, direct light and caustics),
    /// nanoseconds summed over threads; the caustic stages' share is in
    /// [`caustics::CausticStats::time`].
    pub tile_ns: u64,
    /// The first caustic solution or contribution that is not finite (or
    /// negative), else the first pixel (tiles in order, then pixels) that is
    /// not: what and where. A render with one
    /// is not written out (`pathcuts render` fails naming it).
    pub first_invalid: Option<String>,
    /// Adaptive refinement's work (zero without it).
    pub adaptive: adaptive::AdaptiveStats,
    /// Light-side splatting's work (zero without it).
    pub splat: splat::SplatStats,
    /// Camera tiles done, pass by pass.
    pub tiles: u64,
    /// Where the render stopped, when Ctrl-C stopped it (or it was told to
    /// stop where another did, [`schedule::Schedule::until`]): rendering
    /// to the same point gives the same image.
    pub stopped: Option<schedule::StopPoint>,
    /// The chains the gather behind the camera's own specular bounces left
    /// out (with the splat and more than [`MAJOR_CHAINS_FROM`] chains); `None`
    /// where it gathers every chain.
    pub ungathered: Option<Ungathered>,
    /// Pixels whose direct light was integrated over an edge
    /// ([`RenderOptions::direct_edges`]), summed over passes.
    pub edge_pixels: u64,
    /// Camera rays the edge test and integration traced.
    pub edge_rays: u64,
    /// Photons per light light-traced for the indirect light
    /// ([`integrators::IndirectLight`]).
    pub indirect_photons: u64,
    /// Landings stored in the caustic photon map ([`caustic_map`]; 0: none
    /// built).
    pub caustic_map_photons: u64,
    /// The estimator that took the indirect light whose vertex next to the
    /// light is diffuse, at the points seen directly ([`indirect::resolve`]).
    pub indirect_diffuse: Option<indirect::DiffuseBy>,
    /// Which estimator took the caustics that land and reflect on, seen
    /// directly.
    pub indirect_reflected: Option<indirect::ReflectedBy>,
    /// The camera's indirect paths per pixel ([`indirect::resolve_paths`]).
    pub indirect_paths: u32,
    /// The shares of the time budget the pilots gave the camera's passes
    /// and the light trace ([`budget`]).
    pub shares: Option<budget::Shares>,
}

/// The chains the gather behind the camera's specular bounces does not
/// solve ([`splat::ChainSplit::gathered`]): a bias, towards dark, of the
/// caustics seen through those bounces.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Ungathered {
    /// How many chains.
    pub chains: usize,
    /// Their share of the caustics' landed flux, by the census
    /// ([`splat::ChainSplit::ungathered_share`]): the estimate of the share
    /// the caustics behind the bounces miss, were the camera to see every
    /// landing alike (dimensionless, 0 to 1).
    pub share: Float,
}

/// What a finished tile reports to the progress callback.
#[derive(Clone, Copy, Debug, Default)]
pub struct TileDone {
    /// Pixels in the tile.
    pub pixels: u64,
    /// Tuples admitted by the tuple finder in the tile.
    pub tuples: u64,
    /// Solutions accepted in the tile.
    pub solutions: u64,
}

/// Renders the scene's camera image: direct light and caustics at the
/// diffuse points that camera paths reach, in progressive passes, plus the
/// light-side splat where the options ask for it: the sum of the
/// [`integrators::Integrator`]s they name, under one [`schedule::Schedule`].
/// `progress` is called once per finished tile of each pass.
pub fn render(
    world: &World,
    options: &RenderOptions,
    progress: &(dyn Fn(&TileDone) + Sync),
) -> (Film, RenderStats) {
    let (f, s) = render_exact(world, options, progress);
    (f.to_film(), s)
}

/// [`render`] as exact sums ([`exact`]), of the share `options.part`: the
/// parts of a render add up to its [`render_exact`] bit for bit.
pub fn render_exact(
    world: &World,
    options: &RenderOptions,
    progress: &(dyn Fn(&TileDone) + Sync),
) -> (ExactFilm, RenderStats) {
    let schedule = schedule::Schedule::new(options.passes, options.seconds, options.stop.clone());
    render_scheduled(world, options, &schedule, progress)
}

/// [`render_exact`] under `schedule`: its stop flag or its stop point
/// ([`schedule::Schedule::until`]) stops every stage at its next unit of
/// work (a Ctrl-C during the setup leaves the image black), and the image
/// holds the work done, each pixel the mean of the camera samples it got.
pub fn render_scheduled(
    world: &World,
    options: &RenderOptions,
    schedule: &schedule::Schedule,
    progress: &(dyn Fn(&TileDone) + Sync),
) -> (ExactFilm, RenderStats) {
    use integrators::Integrator;
    let run = integrators::Run { schedule, progress };
    let options = &*prepare(world, options, schedule);
    let mut film = exact_film(world);
    let mut stats = RenderStats {
        caustic_map_photons: options.caustic_map.as_ref().map_or(0, |m| m.len() as u64),
        ..Default::default()
    };
    // The census runs once: the splat's beams and tail, and behind the
    // camera's own specular bounces the gather's chains (the major ones
    // where there are many: the tail's chains each bring under a per cent
    // of the directly seen image, and their tuples would cost the most).
    let split = match (&options.splat, &options.caustics) {
        (Some(_), Some(c)) => Some(splat::split_chains(world, &c.chains)),
        _ => None,
    };
    let majors_only = split.is_some()
        && options.path.max_depth > 0
        && options
            .caustics
            .as_ref()
            .is_some_and(|c| c.chains.len() > MAJOR_CHAINS_FROM);
    let gather_options = match (&split, &options.caustics) {
        (Some(s), Some(_)) if majors_only => {
            let mut o = options.clone();
            if let Some(c) = o.caustics.as_mut() {
                c.chains = s.gathered.clone();
            }
            o
        }
        _ => options.clone(),
    };
    let gather = gather::Gather::new(world, &gather_options);
    stats.setup_seconds = schedule.elapsed();
    if schedule.interrupted() || schedule.until.is_some_and(|u| u.setup) {
        stats.stopped = Some(schedule::StopPoint {
            setup: true,
            ..Default::default()
        });
        stats.seconds = schedule.elapsed();
        return (film, stats);
    }
    // The stages after the setup share the time it leaves: a setup that
    // takes most of a short budget (photon tuples and maps behind the
    // camera's bounces) leaves each stage its share of the rest, where
    // shares of the whole left the splat, which runs first, nothing.
    let after_setup = schedule.after(stats.setup_seconds);
    let (traced, traced_share) = traced_indirect(world, options);
    let camera = gather.camera_share(&after_setup);
    // (Where the passes trace paths the pilots timed.)
    let handoff = match (after_setup.seconds, options.shares) {
        (Some(t), Some(s)) if gather.passes_trace_paths() => Some(splat::Handoff {
            paths_cost: s.paths_cost,
            passes_seconds: camera * t,
        }),
        _ => None,
    };
    let splat = match (&options.splat, &split) {
        (Some(o), Some(split)) => Some(integrators::Splat {
            world,
            split,
            options: *o,
            part: options.part,
            camera: (camera + traced_share).min(0.95),
            handoff,
        }),
        _ => None,
    };
    // The splat runs first (its share of a time budget comes first), its
    // statistics after the gather's, so that the gather's pixels are
    // checked first; the sums are exact, so the order does not change them.
    let mut splat_stats = RenderStats::default();
    if let Some(s) = &splat {
        let run = integrators::Run {
            schedule: &after_setup,
            progress,
        };
        s.render_into(&run, &mut film, &mut splat_stats);
    }
    // The light-traced indirect light (caustics that reflect on, where
    // there are chains; every later landing, where it takes the diffuse
    // class), after the splat, before the camera's passes.
    if let Some(i) = traced.filter(|_| !schedule.interrupted()) {
        // (Stopped already: none of its batches, as a replay then does.)
        let lt = integrators::IndirectLight {
            world,
            settings: i,
            part: options.part,
            // What the budget has left less the camera's passes' share, at
            // most its own share (what the splat hands on is the passes').
            seconds: after_setup.seconds.map(|t| {
                (t * (1.0 - camera) - after_setup.elapsed())
                    .min(t * traced_share)
                    .max(0.0)
            }),
        };
        lt.render_into(&run, &mut film, &mut stats);
    }
    gather.render_into(&run, &mut film, &mut stats);
    if let Some(s) = split.as_ref().filter(|_| majors_only) {
        stats.ungathered = Some(Ungathered {
            chains: s.majors.len() + s.minors.len() - s.gathered.len(),
            share: s.ungathered_share,
        });
    }
    if splat.is_some() {
        stats.first_invalid = stats.first_invalid.take().or(splat_stats.first_invalid);
        stats.splat = splat_stats.splat;
    }
    stats.indirect_diffuse = options.indirect.map(|i| i.diffuse);
    stats.indirect_reflected = options.indirect.map(|i| i.reflected);
    stats.indirect_paths = options.indirect.map_or(0, |i| i.paths);
    stats.shares = options.shares;
    finish(&film, &mut stats, schedule);
    (film, stats)
}

/// `options` with what the setup decides once: which estimator takes the
/// diffuse class of the indirect light (and its photons), and the caustic
/// photon map where the scene wants one (none in a replay of a render
/// stopped in its setup, which draws nothing).
fn prepare<'o>(
    world: &World,
    options: &'o RenderOptions,
    schedule: &schedule::Schedule,
) -> std::borrow::Cow<'o, RenderOptions> {
    let mut options = std::borrow::Cow::Borrowed(options);
    if let Some(i) = options
        .indirect
        .filter(|i| i.diffuse == indirect::DiffuseBy::Auto)
    {
        options.to_mut().indirect = Some(indirect::resolve(world, &i));
    }
    let replays_setup = schedule.until.is_some_and(|u| u.setup);
    // The caustics that land and reflect on: the light tracer keeps them
    // where its pilot finds them faint (or there is none), else the map is
    // built for a pilot of its own.
    let pilot = options
        .indirect
        .and_then(|i| indirect::reflected_pilot(world, &i));
    if let Some(i) = options
        .indirect
        .filter(|i| i.reflected == indirect::ReflectedBy::Auto)
        .filter(|_| {
            pilot
                .as_ref()
                .is_none_or(|p| p.traced <= indirect::REFLECTED_FLOOR)
        })
    {
        options.to_mut().indirect = Some(indirect::Indirect {
            reflected: indirect::ReflectedBy::Photons,
            ..i
        });
    }
    if let Some((photons, seed, max_vertices)) =
        caustic_map::wanted(world, &options).filter(|_| !replays_setup)
    {
        let stop = || schedule.interrupted();
        let map = caustic_map::CausticMap::build_until(world, photons, seed, max_vertices, &stop);
        options.to_mut().caustic_map = map.map(Arc::new);
    }
    if let (Some(i), Some(pilot)) = (
        options
            .indirect
            .filter(|i| i.reflected == indirect::ReflectedBy::Auto),
        &pilot,
    ) {
        let i = indirect::resolve_reflected(world, &options, &i, pilot);
        let options = options.to_mut();
        options.indirect = Some(i);
        // (Built for the pilot alone: no path looks the map up.)
        if i.reflected == indirect::ReflectedBy::Photons && options.path.max_depth == 0 {
            options.caustic_map = None;
        }
    }
    // Under a budget, its shares from the pilots (where the camera's paths
    // take the diffuse class).
    if let (Some(seconds), Some(i)) = (
        schedule.seconds,
        options
            .indirect
            .filter(|i| i.diffuse == indirect::DiffuseBy::Paths && options.shares.is_none()),
    ) {
        // (A light trace with work and no pilot keeps the fixed shares.)
        let traced = traced_indirect(world, &options).0.is_some();
        if !traced || pilot.is_some() {
            let pilot = pilot.as_ref().filter(|_| traced);
            let shares = budget::shares(world, &options, &i, pilot, seconds);
            options.to_mut().shares = Some(shares);
        }
    }
    // The counts for their noise, once the estimators are known.
    if let (Some(i), Some(pilot)) = (options.indirect, &pilot) {
        let i = indirect::resolve_reflected_photons(&i, pilot);
        options.to_mut().indirect = Some(i);
    }
    if let Some(i) = options.indirect.filter(|i| i.paths_noise.is_some()) {
        let i = indirect::resolve_paths(world, &options, &i);
        options.to_mut().indirect = Some(i);
    }
    options
}

/// The light-traced indirect light's settings, where it has work (every
/// later landing, where it takes the diffuse class; else the caustics that
/// reflect on, where the scene has specular surfaces and chains), and its
/// share of a time budget, kept from the splat with the camera's passes'
/// ([`indirect::Indirect::SHARE`]).
fn traced_indirect(world: &World, options: &RenderOptions) -> (Option<indirect::Indirect>, Float) {
    let specular = world.scene.has_specular();
    let chains = options
        .caustics
        .as_ref()
        .is_some_and(|c| !c.chains.is_empty());
    let traced = options.indirect.filter(|i| {
        let diffuse = i.diffuse == indirect::DiffuseBy::Photons;
        let reflected = i.reflected != indirect::ReflectedBy::Map;
        i.photons > 0 && (diffuse || (specular && chains && reflected))
    });
    let share = traced.map_or(0.0, |i| {
        if i.diffuse == indirect::DiffuseBy::Photons {
            indirect::Indirect::SHARE_DIFFUSE
        } else {
            options
                .shares
                .map_or(indirect::Indirect::SHARE, |s| s.traced)
        }
    });
    (traced, share)
}

/// The statistics' last word: an overflow of the exact sums, where the
/// render stopped, and its time.
fn finish(film: &ExactFilm, stats: &mut RenderStats, schedule: &schedule::Schedule) {
    if let (None, Some(i)) = (&stats.first_invalid, film.overflow) {
        let w = film.width as usize;
        stats.first_invalid = Some(format!(
            "pixel ({}, {}) left the range of the exact sums",
            i % w,
            i / w
        ));
    }
    if schedule.interrupted() || schedule.until.is_some() {
        stats.stopped = Some(schedule::StopPoint {
            tiles: stats.tiles,
            indirect_batches: stats.indirect_photons / reference::BATCH,
            ..stats.splat.reached
        });
    }
    stats.seconds = schedule.elapsed();
}

/// A black exact film of the camera's size, its unit set by the scene's
/// brightest light ([`ExactFilm::exponent_for`]).
pub fn exact_film(world: &World) -> ExactFilm {
    let flux = world
        .scene
        .lights
        .iter()
        .map(|l| l.flux().max_channel())
        .fold(0.0, Float::max);
    let cam = &world.scene.camera;
    ExactFilm::new(cam.width, cam.height, ExactFilm::exponent_for(flux))
}

/// With more chains than this, the gather behind camera bounces takes the
/// census' major chains only ([`splat::split_chains`]).
pub const MAJOR_CHAINS_FROM: usize = 6;

/// True for a pixel value the renderer may write: finite and not negative.
fn valid_pixel(v: Rgb) -> bool {
    v.is_finite() && v.0.iter().all(|&c| c >= 0.0)
}
