//! The gather: camera paths through each pixel's fixed sample pattern, in
//! progressive passes over tiles; at each diffuse point direct light and
//! the caustics of every chain (tuples, Newton, contribution), optionally
//! re-integrated where the image is off the line through its neighbours
//! ([`super::adaptive`]). Each pixel depends only on its own samples and
//! the passes done, so the image does not depend on threads.

use rayon::prelude::*;

use crate::math::{Float, Rgb};

use super::integrators::Integrator;
use super::schedule::{Schedule, tile_origins};
use super::{
    CountImage, ExactFilm, FalseColor, Film, RenderOptions, RenderStats, TileDone, World, adaptive,
    caustics, integrator, sampling, valid_pixel,
};

/// One tile's result: its origin, pixel values, counts and caustic work.
type TileResult = ((u32, u32), Vec<Rgb>, Vec<Float>, caustics::CausticStats);

/// The gather, prepared: the caustics' tuple finders built (hierarchies,
/// photon tuples) for the chains the camera samples gather.
pub struct Gather<'w, 's> {
    world: &'w World<'s>,
    options: &'w RenderOptions,
    caustics: Option<caustics::Caustics<'w, 's>>,
}

impl<'w, 's> Gather<'w, 's> {
    /// Prepares the gather of `options` (the setup of the render).
    pub fn new(world: &'w World<'s>, options: &'w RenderOptions) -> Self {
        // With splatting and no camera bounces, no camera sample gathers.
        let gathers = options.splat.is_none() || options.path.max_depth > 0;
        let caustics = options
            .caustics
            .clone()
            .filter(|c| !c.chains.is_empty() && gathers)
            .map(|c| caustics::Caustics::new(world, c));
        Gather {
            world,
            options,
            caustics,
        }
    }
}

impl Integrator for Gather<'_, '_> {
    /// The mean of the passes done (each `options.spp` samples per pixel in
    /// a pattern shifted per pass), refined per pass with
    /// `options.adaptive`; the passes stop at `schedule`'s budget. Only the
    /// tiles `options.part` owns are rendered (the others stay black).
    fn render_into(
        &self,
        schedule: &Schedule,
        film: &mut ExactFilm,
        stats: &mut RenderStats,
        progress: &(dyn Fn(&TileDone) + Sync),
    ) {
        let (world, options) = (self.world, self.options);
        let cam = &world.scene.camera;
        let (w, h) = (cam.width, cam.height);
        let ts = options.tile.max(1);
        let tiles: Vec<(u32, u32)> = tile_origins(w, h, ts)
            .into_iter()
            .enumerate()
            .filter(|(i, _)| options.part.owns(*i as u64))
            .map(|(_, t)| t)
            .collect();
        let owned_pixels: u64 = tiles
            .iter()
            .map(|&(x0, y0)| u64::from((x0 + ts).min(w) - x0) * u64::from((y0 + ts).min(h) - y0))
            .sum();
        let spp = options.spp.max(1);
        let caustics = self.caustics.as_ref();
        let mut sum = Film::new(w, h);
        let mut counts = vec![0.0; w as usize * h as usize];
        let mut cstats = caustics::CausticStats::default();
        let mut passes = 0;
        let mut tile_ns = 0;
        let mut first_invalid = None;
        let mut astats = adaptive::AdaptiveStats::default();
        while passes < schedule.passes {
            let offset = sampling::pass_offset(passes);
            let results: Vec<(TileResult, u64)> = tiles
                .par_iter()
                .map(|&(x0, y0)| {
                    let t = std::time::Instant::now();
                    let r = render_tile(world, options, caustics, (x0, y0), spp, offset);
                    let ns = t.elapsed().as_nanos() as u64;
                    progress(&TileDone {
                        pixels: r.1.len() as u64,
                        tuples: r.3.admitted(),
                        solutions: r.3.accepted,
                    });
                    (r, ns)
                })
                .collect();
            // Tiles are added in a fixed order: the sum does not depend on threads.
            let mut pass = Film::new(w, h);
            for (((x0, y0), px, cn, cs), ns) in results {
                cstats.merge(&cs);
                tile_ns += ns;
                let x1 = (x0 + ts).min(w);
                let mut i = 0;
                for y in y0..(y0 + ts).min(h) {
                    for x in x0..x1 {
                        *pass.get_mut(x, y) = px[i];
                        counts[(y * w + x) as usize] += cn[i];
                        i += 1;
                    }
                }
            }
            if let Some(a) = &options.adaptive {
                let (cs, st, ns) =
                    adaptive::refine_pass(world, options, caustics, a, &mut pass, offset, progress);
                cstats.merge(&cs);
                astats.merge(&st);
                tile_ns += ns;
            }
            for y in 0..h {
                for x in 0..w {
                    let v = pass.get(x, y);
                    if first_invalid.is_none() && !valid_pixel(v) {
                        first_invalid = Some(format!("pixel ({x}, {y}) of pass {passes} is {v:?}"));
                    }
                    *sum.get_mut(x, y) += v;
                }
            }
            passes += 1;
            if schedule.should_stop() {
                break;
            }
        }
        if let Some(c) = caustics {
            // The one-off photon tracing counts (the gathers are counted per point).
            cstats.photons.merge(c.photon_stats());
        }
        let inv = 1.0 / passes as Float;
        for (i, p) in sum.pixels.iter().enumerate() {
            if !p.is_black() {
                film.add(i, *p * inv);
            }
        }
        stats.samples += owned_pixels * spp as u64 * passes as u64 + astats.samples;
        stats.passes = passes;
        stats.counts = options.count.map(|_| CountImage {
            width: w,
            height: h,
            counts: counts.iter().map(|c| c * inv).collect(),
        });
        stats.tile_ns += tile_ns;
        stats.first_invalid = stats
            .first_invalid
            .take()
            .or(cstats.first_invalid.clone())
            .or(first_invalid);
        stats.caustics.merge(&cstats);
        stats.adaptive.merge(&astats);
    }
}

/// Direct light at `dp`, or black when the options leave it out.
pub(crate) fn direct(world: &World, options: &RenderOptions, dp: &integrator::DiffusePoint) -> Rgb {
    if options.direct_light {
        integrator::direct_light(world, dp)
    } else {
        Rgb::ZERO
    }
}

/// The film position of sample `s` of `spp` in pixel `(x, y)`, the pattern
/// shifted by the pass's `offset` (modulo the pixel).
fn sample_position((x, y): (u32, u32), s: u32, spp: u32, offset: (Float, Float)) -> (Float, Float) {
    let (dx, dy) = sampling::pixel_sample(s, spp);
    let (dx, dy) = ((dx + offset.0).fract(), (dy + offset.1).fract());
    (x as Float + dx, y as Float + dy)
}

/// One pass over one tile: the mean radiance of `spp` samples per pixel and
/// the counted work per sample.
fn render_tile(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&caustics::Caustics>,
    (x0, y0): (u32, u32),
    spp: u32,
    offset: (Float, Float),
) -> TileResult {
    let cam = &world.scene.camera;
    let ts = options.tile.max(1);
    let x1 = (x0 + ts).min(cam.width);
    let y1 = (y0 + ts).min(cam.height);
    let count = |s: &caustics::CausticStats| match options.count {
        Some(FalseColor::Iterations) => s.solve.iterations,
        Some(FalseColor::Solutions) => s.accepted,
        None => 0,
    };
    let positions: Vec<(Float, Float)> = (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .flat_map(|p| (0..spp).map(move |s| sample_position(p, s, spp, offset)))
        .collect();
    let mut cstats = caustics::CausticStats::default();
    let (out, counts) = estimate(
        world,
        options,
        caustics,
        &positions,
        spp as usize,
        &mut cstats,
        &count,
    );
    ((x0, y0), out, counts, cstats)
}

/// The point estimator every gathering integrator calls: the radiance of
/// the camera rays through the film positions `positions` (pixel units),
/// taken `per_slot` at a time (a pixel's samples; one for a refinement's
/// cell), as each slot's mean, with the work `count` counts per slot and
/// sample. Camera paths follow their specular bounces; each diffuse point
/// adds direct light and, where `options` gathers there, the caustics.
///
/// With per-tile path cuts ([`caustics::Caustics::per_tile`]) the camera
/// paths run first and keep each diffuse point with its throughput, then
/// one traversal per light and chain takes the box of all those points as
/// its end vertex, and each point re-tests only those tuples: the same
/// image as a traversal per point (`tests/path_cuts.rs`: a tile's tuples
/// hold every tuple with a solution at each of its points).
pub(crate) fn estimate(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&caustics::Caustics>,
    positions: &[(Float, Float)],
    per_slot: usize,
    cstats: &mut caustics::CausticStats,
    count: &dyn Fn(&caustics::CausticStats) -> u64,
) -> (Vec<Rgb>, Vec<Float>) {
    let cam = &world.scene.camera;
    let per_slot = per_slot.max(1);
    let n = per_slot as Float;
    let slots = positions.chunks(per_slot);
    let mut out = Vec::with_capacity(slots.len());
    let mut counts = Vec::with_capacity(slots.len());
    let Some(c) = caustics.filter(|c| c.per_tile()) else {
        for slot in slots {
            let before = count(cstats);
            let mut sum = Rgb::ZERO;
            for &(x, y) in slot {
                let mut shade = |dp: &integrator::DiffusePoint| {
                    let mut l = direct(world, options, dp);
                    if let Some(c) = caustics.filter(|_| options.gathers_at(dp)) {
                        l += c.radiance(dp, cstats);
                    }
                    l
                };
                sum += integrator::radiance(world, &cam.ray(x, y), &options.path, &mut shade);
            }
            out.push(sum / n);
            counts.push((count(cstats) - before) as Float / n);
        }
        return (out, counts);
    };
    let mut points: Vec<(usize, Rgb, integrator::DiffusePoint)> = Vec::new();
    for (i, slot) in slots.enumerate() {
        let mut sum = Rgb::ZERO;
        for &(x, y) in slot {
            let mut shade = |dp: &integrator::DiffusePoint, t: Rgb| {
                if options.gathers_at(dp) {
                    points.push((i, t, *dp));
                }
                direct(world, options, dp)
            };
            sum += integrator::radiance_with_throughput(
                world,
                &cam.ray(x, y),
                &options.path,
                &mut shade,
            );
        }
        out.push(sum / n);
    }
    let xs: Vec<_> = points.iter().map(|p| p.2.hit.p).collect();
    let tiles = c.all_tile_tuples(&xs, cstats);
    counts.resize(out.len(), 0.0);
    for (i, t, dp) in &points {
        let before = count(cstats);
        let l = c.radiance_in_tile(dp, &tiles, cstats);
        out[*i] += *t * l / n;
        counts[*i] += (count(cstats) - before) as Float / n;
    }
    (out, counts)
}
