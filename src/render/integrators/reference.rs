//! The unbiased reference: a light tracer (particle tracing with next-event
//! estimation to the pinhole camera).
//!
//! | parameter (`pathcuts reference` flag) | default | meaning |
//! |---|---|---|
//! | `--photons` | 2^22 | photons per light ([`ReferenceOptions::photons`]) |
//! | `--seed` | 1 | the batches' seed ([`ReferenceOptions::seed`]) |
//! | `--chains` | every path | only the photons whose specular history is one of these ([`ReferenceOptions::chains`]) |
//! | `--seconds` | none | trace for this long instead ([`ReferenceOptions::seconds`]) |
//! | `--direct`, `--indirect` | off | with `--chains`: also the direct light, the later landings ([`ReferenceOptions::later`]) |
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
//! random stream, and their splats are summed exactly ([`crate::render::exact`]),
//! so the image depends on the seed and photon count only, never on
//! threads; the batches of a [`Part`] add up with the other parts' to the
//! whole's image bit for bit.

use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::math::{Float, Rgb, Vec3};
use crate::scene::{ChainType, Interaction};

use crate::render::exact::ExactFilm;
use crate::render::film::Film;
use crate::render::light_paths::{Aims, splat, trace_lights};
use crate::render::parts::Part;
use crate::render::world::World;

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
    /// camera's indirect paths render ([`crate::render::indirect`]).
    LightDiffuse,
    /// Those of photons whose first vertex is specular: a caustic that
    /// lands and reflects on.
    LightSpecular,
}

impl LaterLandings {
    /// Whether a later landing of a photon whose first vertex was
    /// specular (or not) is splatted.
    pub(crate) fn takes(self, first_specular: bool) -> bool {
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
    let mut film = crate::render::exact_film(world);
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
        if crate::render::schedule::should_stop(start, options.seconds, options.stop.as_deref()) {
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
            (0..3).map(move |c| crate::render::compare::relmse_term(p.0[c], q.0[c], q.0[c]))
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
