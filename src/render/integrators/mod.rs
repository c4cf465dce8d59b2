//! The seam every image estimator sits behind: an [`Integrator`] adds its
//! estimate of the camera image into a film, under a [`Schedule`]. The
//! render ([`crate::render::render`]) is the sum of the integrators the options
//! ask for: the light-side splat of the directly seen caustics
//! ([`Splat`]), and the gather of the camera samples ([`crate::render::gather::Gather`],
//! with adaptive refinement inside its passes), and the light-traced
//! indirect light of the diffuse points the camera sees directly
//! ([`IndirectLight`]); the unbiased light tracer ([`LightTracer`]) is one
//! too.

pub mod gather;
pub mod indirect;
pub mod reference;
pub mod splat;

use crate::math::Float;

use crate::render::schedule::Schedule;
use crate::render::{ExactFilm, Part, RenderStats, TileDone, World, valid_pixel};
use reference::{ReferenceOptions, ReferenceStats};
use splat::SplatOptions;

/// What an integrator renders under: the schedule it stops by, and whom
/// to tell of each finished tile of camera samples.
#[derive(Clone, Copy)]
pub struct Run<'a> {
    /// When to stop (budget, flag, stop point).
    pub schedule: &'a Schedule,
    /// Told of each finished tile of camera samples.
    pub progress: &'a (dyn Fn(&TileDone) + Sync),
}

/// An estimator of the camera image.
pub trait Integrator {
    /// Adds this integrator's estimate into `film` (the camera's size;
    /// exact sums, so that no integrator's order or split changes the
    /// image) and its work into `stats`, stopping as `run`'s schedule says.
    fn render_into(&self, run: &Run<'_>, film: &mut ExactFilm, stats: &mut RenderStats);
}

/// The caustics on the diffuse points the camera sees directly, integrated
/// over each pixel from the light side ([`splat`]).
pub struct Splat<'w, 's> {
    /// The scene.
    pub world: &'w World<'s>,
    /// The chains to splat, split by their census.
    pub split: &'w splat::ChainSplit,
    /// The beams' subdivision.
    pub options: SplatOptions,
    /// The share of the roots (and of the tail's batches) to splat.
    pub part: Part,
    /// The share of a time budget left to the camera's passes after the
    /// splat (see [`splat::CAMERA_SHARE`]).
    pub camera: Float,
    /// Under a budget, the camera's passes' paths, which the rounds may
    /// hand their time on to ([`splat::Handoff`]).
    pub handoff: Option<splat::Handoff>,
}

impl Integrator for Splat<'_, '_> {
    fn render_into(&self, run: &Run<'_>, film: &mut ExactFilm, stats: &mut RenderStats) {
        let schedule = run.schedule;
        let (f, s) = splat::splat_scheduled(
            self.world,
            self.split,
            &self.options,
            schedule,
            self.camera,
            self.handoff,
            self.part,
        );
        let w = film.width;
        let floats = f.to_film();
        if let Some(i) = f
            .overflow
            .or_else(|| floats.pixels.iter().position(|v| !valid_pixel(*v)))
        {
            let (x, y) = (i as u32 % w, i as u32 / w);
            stats.first_invalid = Some(format!(
                "pixel ({x}, {y}) of the splatted caustics is {:?}",
                floats.pixels[i]
            ));
        }
        film.merge(&f);
        stats.splat = s;
    }
}

/// The unbiased light tracer ([`reference`]): photons from the lights,
/// splatted into the camera at their first diffuse hit.
pub struct LightTracer<'w, 's> {
    /// The scene.
    pub world: &'w World<'s>,
    /// Photons, seed, chains and depth.
    pub options: ReferenceOptions,
}

impl LightTracer<'_, '_> {
    /// Traces into `film`, under `schedule` (its seconds and stop flag),
    /// returning the tracer's own counts.
    pub fn trace_into(&self, schedule: &Schedule, film: &mut ExactFilm) -> ReferenceStats {
        let options = ReferenceOptions {
            seconds: schedule.seconds.or(self.options.seconds),
            stop: schedule.stop.clone().or(self.options.stop.clone()),
            ..self.options.clone()
        };
        let (f, s) = reference::light_trace_exact(self.world, &options, &|_| {});
        film.merge(&f);
        s
    }
}

impl Integrator for LightTracer<'_, '_> {
    fn render_into(&self, run: &Run<'_>, film: &mut ExactFilm, stats: &mut RenderStats) {
        let schedule = run.schedule;
        let s = self.trace_into(schedule, film);
        stats.samples += s.photons;
        stats.passes = 1;
    }
}

/// The light-traced indirect light at the diffuse points the camera sees
/// directly ([`crate::render::indirect`]): photons from every light, splatted at
/// each landing after their first diffuse vertex. Where the camera's paths
/// take the diffuse class ([`crate::render::indirect::DiffuseBy::Paths`]), only
/// the landings of photons whose first vertex was specular, aimed at the
/// specular objects; else every landing, over the whole sphere. (The first
/// landings are the splat's caustics and the direct light.)
pub struct IndirectLight<'w, 's> {
    /// The scene.
    pub world: &'w World<'s>,
    /// Photons, depth and seed.
    pub settings: crate::render::indirect::Indirect,
    /// The share of the photon batches to trace.
    pub part: Part,
    /// Under a budget, the seconds it may trace for (at least one round of
    /// batches); `None`: `settings.photons` per light.
    pub seconds: Option<Float>,
}

impl Integrator for IndirectLight<'_, '_> {
    fn render_into(&self, run: &Run<'_>, film: &mut ExactFilm, stats: &mut RenderStats) {
        let schedule = run.schedule;
        let diffuse = self.settings.diffuse == crate::render::indirect::DiffuseBy::Photons;
        let budget = self.seconds;
        let options = ReferenceOptions {
            photons: if budget.is_some() {
                1 << 40
            } else {
                self.settings.photons
            },
            seed: self.settings.seed,
            chains: Some(Vec::new()),
            later: if diffuse {
                reference::LaterLandings::All
            } else {
                reference::LaterLandings::LightSpecular
            },
            // (`max_depth` specular vertices and the landing.)
            max_depth: self.settings.max_vertices.saturating_sub(1),
            // (In a replay the stop point says where the trace ended.)
            seconds: budget.filter(|_| schedule.until.is_none()),
            stop: schedule.stop.clone(),
            part: self.part,
            until_batches: schedule.until.map(|u| u.indirect_batches),
            branching: false,
        };
        // (An overflow of the exact sums carries over in the merge, where
        // the render reports it.)
        let (f, s) = reference::light_trace_exact(self.world, &options, &|_| {});
        film.merge(&f);
        stats.indirect_photons = s.photons;
    }
}
