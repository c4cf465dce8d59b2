//! The gather: camera paths through each pixel's fixed sample pattern, in
//! progressive passes over tiles; at each diffuse point direct light and
//! the caustics of every chain (tuples, Newton, contribution), optionally
//! re-integrated where the image is off the line through its neighbours
//! ([`crate::render::adaptive`]). Each pixel depends only on its own samples and
//! the passes done, so the image does not depend on threads.
//!
//! | parameter (flag, `[integrator]` key) | default | meaning |
//! |---|---|---|
//! | `--spp` | 1 | camera samples per pixel and pass (a fixed stratified pattern) |
//! | `--passes` | 1 (unlimited with `--seconds`) | progressive passes, the pattern shifted per pass |
//! | `tuples` | `photons` | how the triangle tuples of each chain are found |
//! | `photons`, `radius`, `k`, `photon_walk`, `newton_start` | 2^21, about 64 per gather, 128, 4, `photon` | the photon tuples |
//! | `variant` | `specialized` | path cuts' bounding arithmetic |
//! | `cost`, `solver`, `solve_method` | normalization-free, `auto`, `auto` | Newton's solve of each tuple |
//! | `adaptive`, `adaptive_threshold` | 0 (off), 0.05 | adaptive refinement of the pixels off the line through their neighbours |

use rayon::prelude::*;

use crate::math::{Float, Rgb};

use crate::render::integrators::{Integrator, Run};
use crate::render::schedule::{Schedule, tile_origins};
use crate::render::{
    CountImage, ExactFilm, FalseColor, Film, RenderOptions, RenderStats, TileDone, World, adaptive,
    camera_paths, caustics, direct_edges, sampling, splat, valid_pixel,
};

/// One tile's result: its origin, pixel values, counts, caustic work, and
/// the edge integration's pixels and rays.
type TileResult = (
    (u32, u32),
    Vec<Rgb>,
    Vec<Float>,
    caustics::CausticStats,
    (u64, u64),
);

/// Under a budget, the points of each area light a shading point gathers
/// from ([`caustics::points_drawn`], weighted `M / k`): unbiased for the
/// `M` points' sum, whose noise the passes average, at `k / M` of its cost.
/// Without a budget every point (the one pass of the converged render).
/// Chosen for cost on a report scene (disclosed in BENCHMARKS.md), the
/// area-lit twin of the field's 10k-triangle slab (a 0.3 x 0.3 emitter, 128
/// x 128, `--seconds 4` with `--area-light-points 64`, before a budget
/// took fewer points, one pass each): all 64 points solved 20M
/// tuples behind the camera's bounces (the process 203 s); 16, 5.0M (69
/// s); 4, 1.2M (25 s); 1, 0.31M (21 s). Against the 64 points' image, one
/// point's relMSE was 2e-2 to 9e-2 (single points' caustics peak at their
/// folds), four's 7.4e-3, sixteen's 4.1e-3.
pub const BUDGET_POINTS: u32 = 4;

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
            .map(|c| {
                caustics::Caustics::new_until(world, c, options.stop.as_deref())
                    .with_points_per_gather(options.seconds.map(|_| BUDGET_POINTS))
            });
        Gather {
            world,
            options,
            caustics,
        }
    }

    /// The share of `schedule`'s budget to leave to the passes after the
    /// splat: [`splat::PATHS_SHARE`] where they trace the indirect light's
    /// paths (or the pilots' share, [`crate::render::budget`], and where
    /// that is cut, at least the direct light's reserve), [`splat::CAMERA_SHARE`] where they gather caustics or refine
    /// pixels (their error falls with each pass), else the time of the
    /// passes of direct light that [`Gather::direct_reserve`] asks for, at
    /// most `CAMERA_SHARE`. `CAMERA_SHARE` without a budget.
    pub fn camera_share(&self, schedule: &Schedule) -> Float {
        let Some(t) = schedule.seconds.filter(|&t| t > 0.0) else {
            return splat::CAMERA_SHARE;
        };
        let reserve = || {
            self.direct_reserve().map_or(0.0, |r| {
                (Float::from(r.passes) * r.pass_seconds / t).min(splat::CAMERA_SHARE)
            })
        };
        if self.passes_trace_paths() {
            // (A share the pilots cut still keeps the direct light's passes.)
            return match self.options.shares {
                Some(s) if s.paths < splat::PATHS_SHARE => s.paths.max(reserve()),
                Some(s) => s.paths,
                None => splat::PATHS_SHARE,
            };
        }
        if self.passes_gather() {
            return splat::CAMERA_SHARE;
        }
        reserve()
    }

    /// Where the camera's passes render direct light alone (no caustics
    /// gathered, no adaptive refinement), what a pass costs and how many
    /// the image needs: `PROBE_TILES` (16) tiles spread over the image
    /// ([`probe_index`]) are rendered
    /// with the first pass's pattern (which also warms the caches) and
    /// then, timed, with the second's. The passes' difference estimates
    /// one pass's relMSE (a pass's error is the pattern's: two passes'
    /// errors are about independent, so `E[(a - b)^2] = 2 Var`), and the
    /// reserve is the passes whose mean is within
    /// [`splat::DIRECT_ERROR`], taking the error to fall as `1 / n`
    /// (random shifts; the shifted strata converge faster), at least
    /// [`splat::DIRECT_PASSES`]. `None` where the passes gather or no tile
    /// is owned.
    pub fn direct_reserve(&self) -> Option<DirectReserve> {
        if self.passes_gather() {
            return None;
        }
        let (world, options) = (self.world, self.options);
        let tiles = self.owned_tiles();
        let probes = tiles.len().min(PROBE_TILES);
        if probes == 0 {
            return None;
        }
        let spp = options.spp.max(1);
        let run = |pass: u32| -> Vec<Rgb> {
            let offset = sampling::pass_offset(pass);
            (0..probes)
                .into_par_iter()
                .flat_map_iter(|k| {
                    let origin = tiles[probe_index(k, probes, tiles.len())];
                    render_tile(world, options, None, origin, spp, offset, &|| false)
                        .map(|r| r.1)
                        .unwrap_or_default()
                })
                .collect()
        };
        let first = run(0);
        let start = std::time::Instant::now();
        let second = run(1);
        let pass_seconds = start.elapsed().as_secs_f64() * tiles.len() as Float / probes as Float;
        let pass_error = pass_error(&first, &second);
        let needed = (pass_error / splat::DIRECT_ERROR).ceil().min(1e6) as u32;
        Some(DirectReserve {
            pass_seconds,
            pass_error,
            passes: needed.max(splat::DIRECT_PASSES),
        })
    }

    /// True when the camera's passes trace paths for the indirect light
    /// (their error, most often the image's, falls with each pass).
    pub fn passes_trace_paths(&self) -> bool {
        self.options.indirect.is_some_and(|i| i.paths > 0)
    }

    /// True when the camera's passes gather caustics or refine pixels
    /// adaptively (their error falls with each pass, not only the direct
    /// light's).
    fn passes_gather(&self) -> bool {
        self.caustics.is_some() || self.options.adaptive.is_some()
    }

    /// The top-left pixels of the tiles that `options.part` owns, in order.
    fn owned_tiles(&self) -> Vec<(u32, u32)> {
        let cam = &self.world.scene.camera;
        tile_origins(cam.width, cam.height, self.options.tile.max(1))
            .into_iter()
            .enumerate()
            .filter(|(i, _)| self.options.part.owns(*i as u64))
            .map(|(_, t)| t)
            .collect()
    }
}

/// Tiles timed to estimate a pass of direct light ([`Gather::direct_reserve`]).
const PROBE_TILES: usize = 16;

/// The `k`-th of `probes` tiles of `n` in their row-by-row order: one per
/// stratum of `n / probes` tiles, at a golden-ratio step along it. (At the
/// strata's starts, at 256 x 256 every probe was a row's first tile: the
/// image's left edge, whose floor took 0.036 s a pass against the whole
/// image's 0.08 s.)
fn probe_index(k: usize, probes: usize, n: usize) -> usize {
    let step = ((k as Float + 1.0) * 0.618_033_988_749_894_9).fract();
    (((k as Float + step) * n as Float / probes as Float) as usize).min(n - 1)
}

/// What the camera's passes of direct light alone cost and need under a
/// budget ([`Gather::direct_reserve`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectReserve {
    /// The estimated wall time of one pass over the tiles owned (s).
    pub pass_seconds: Float,
    /// The estimated relMSE of one pass against the pixel integral.
    pub pass_error: Float,
    /// The passes to keep time for.
    pub passes: u32,
}

/// The relMSE of one pass estimated from two passes `a` and `b` of the
/// same pixels with different patterns: `mean (a - b)^2 / 2 / (m^2 +
/// 0.01)` over pixels and channels, `m` their mean (the denominator of
/// [`crate::render::compare::compare`]'s relMSE). 0 for no pixels.
pub fn pass_error(a: &[Rgb], b: &[Rgb]) -> Float {
    let n = 3 * a.len().min(b.len());
    if n == 0 {
        return 0.0;
    }
    let sum: Float = a
        .iter()
        .zip(b)
        .flat_map(|(p, q)| (0..3).map(move |c| (p.0[c], q.0[c])))
        .map(|(x, y)| 0.5 * crate::render::compare::relmse_term(x, y, 0.5 * (x + y)))
        .sum();
    sum / n as Float
}

impl Integrator for Gather<'_, '_> {
    /// The mean of the passes done (each `options.spp` samples per pixel in
    /// a pattern shifted per pass), refined per pass with
    /// `options.adaptive`; the passes stop at `schedule`'s budget (after
    /// the first pass, in the pass in flight) or flag (at once, between
    /// pixels), dropping the tile in flight: each pixel is the mean of the
    /// passes it got. Only the tiles `options.part` owns are rendered (the
    /// others stay black).
    fn render_into(&self, run: &Run<'_>, film: &mut ExactFilm, stats: &mut RenderStats) {
        let (schedule, progress) = (run.schedule, run.progress);
        let (world, options) = (self.world, self.options);
        let cam = &world.scene.camera;
        let tiles = self.owned_tiles();
        let mut acc = Passes::new(cam.width, cam.height);
        let limit = schedule.until.map(|u| u.tiles);
        let mut stopped = false;
        while acc.passes < schedule.passes && !stopped {
            let offset = sampling::pass_offset(acc.passes);
            let results = self.pass_tiles(schedule, &tiles, acc.tiles_done, acc.passes, progress);
            // The pass's tiles up to the first left out (those done after
            // it are dropped too: the stop point is a count in a fixed order).
            let kept = results
                .iter()
                .position(Option::is_none)
                .unwrap_or(results.len());
            stopped = kept < results.len();
            acc.tiles_done += kept as u64;
            let (mut pass, covered) =
                acc.place(results.into_iter().take(kept).flatten(), options.tile);
            if stopped && kept == 0 {
                break;
            }
            if let Some(a) = options.adaptive.as_ref().filter(|_| !stopped) {
                let caustics = self.caustics.as_ref();
                let (cs, st, ns) =
                    adaptive::refine_pass(world, options, caustics, a, &mut pass, offset, progress);
                acc.cstats.merge(&cs);
                acc.astats.merge(&st);
                acc.tile_ns += ns;
            }
            acc.add_pass(&pass, &covered);
            acc.passes += u32::from(!stopped);
            if schedule.should_stop() || limit.is_some_and(|l| acc.tiles_done >= l) {
                break;
            }
        }
        if let Some(c) = &self.caustics {
            // The one-off photon tracing counts (the gathers are counted per point).
            acc.cstats.photons.merge(c.photon_stats());
        }
        acc.finish(film, stats, options);
    }
}

impl Gather<'_, '_> {
    /// The tiles of pass `pass` (the first of them the `first`-th tile of
    /// the render), each `None` where a stop left it out.
    fn pass_tiles(
        &self,
        schedule: &Schedule,
        tiles: &[(u32, u32)],
        first: u64,
        pass: u32,
        progress: &(dyn Fn(&TileDone) + Sync),
    ) -> Vec<Option<(TileResult, u64)>> {
        let (world, options) = (self.world, self.options);
        let offset = sampling::pass_offset(pass);
        let spp = options.spp.max(1);
        let limit = schedule.until.map(|u| u.tiles);
        tiles
            .par_iter()
            .enumerate()
            .map(|(k, &(x0, y0))| {
                // Stop now: a tile not begun or not finished is left out.
                if limit.is_some_and(|l| first + k as u64 >= l) {
                    return None;
                }
                // Ctrl-C stops at once; a spent budget only after the
                // first pass, so that every pixel has its direct light.
                let stop = || {
                    limit.is_none()
                        && (schedule.interrupted() || (pass > 0 && schedule.should_stop()))
                };
                if stop() {
                    return None;
                }
                let t = std::time::Instant::now();
                let caustics = self.caustics.as_ref();
                let r = render_tile(world, options, caustics, (x0, y0), spp, offset, &stop)?;
                let ns = t.elapsed().as_nanos() as u64;
                progress(&TileDone {
                    pixels: r.1.len() as u64,
                    tuples: r.3.admitted(),
                    solutions: r.3.accepted,
                });
                Some((r, ns))
            })
            .collect()
    }
}

/// The gather's passes, summed: each pixel's sum over the passes whose
/// tile was done (a stop mid-pass leaves the pass's later tiles out), and
/// the work's counts.
struct Passes {
    width: u32,
    height: u32,
    sum: Film,
    counts: Vec<Float>,
    done_passes: Vec<u32>,
    cstats: caustics::CausticStats,
    astats: adaptive::AdaptiveStats,
    tile_ns: u64,
    edge: (u64, u64),
    first_invalid: Option<String>,
    tiles_done: u64,
    passes: u32,
}

impl Passes {
    fn new(width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        Passes {
            width,
            height,
            sum: Film::new(width, height),
            counts: vec![0.0; n],
            done_passes: vec![0; n],
            cstats: caustics::CausticStats::default(),
            astats: adaptive::AdaptiveStats::default(),
            tile_ns: 0,
            edge: (0, 0),
            first_invalid: None,
            tiles_done: 0,
            passes: 0,
        }
    }

    /// A pass's tiles (of side `tile`) placed on a film, in a fixed order
    /// (the sum does not depend on threads), with the pixels they cover.
    fn place(
        &mut self,
        results: impl Iterator<Item = (TileResult, u64)>,
        tile: u32,
    ) -> (Film, Vec<bool>) {
        let (w, h, ts) = (self.width, self.height, tile.max(1));
        let mut pass = Film::new(w, h);
        let mut covered = vec![false; w as usize * h as usize];
        for (((x0, y0), px, cn, cs, (ep, er)), ns) in results {
            self.cstats.merge(&cs);
            self.edge.0 += ep;
            self.edge.1 += er;
            self.tile_ns += ns;
            let x1 = (x0 + ts).min(w);
            let mut i = 0;
            for y in y0..(y0 + ts).min(h) {
                for x in x0..x1 {
                    *pass.get_mut(x, y) = px[i];
                    self.counts[(y * w + x) as usize] += cn[i];
                    covered[(y * w + x) as usize] = true;
                    i += 1;
                }
            }
        }
        (pass, covered)
    }

    /// The covered pixels of a pass added to the sum.
    fn add_pass(&mut self, pass: &Film, covered: &[bool]) {
        let w = self.width;
        for y in 0..self.height {
            for x in 0..w {
                let i = (y * w + x) as usize;
                if !covered[i] {
                    continue;
                }
                let v = pass.get(x, y);
                if self.first_invalid.is_none() && !valid_pixel(v) {
                    let p = self.passes;
                    self.first_invalid = Some(format!("pixel ({x}, {y}) of pass {p} is {v:?}"));
                }
                *self.sum.get_mut(x, y) += v;
                self.done_passes[i] += 1;
            }
        }
    }

    /// Each pixel the mean of the passes it got, added to `film`, and the
    /// counts into `stats`.
    fn finish(self, film: &mut ExactFilm, stats: &mut RenderStats, options: &RenderOptions) {
        let done = &self.done_passes;
        let inv = |i: usize| 1.0 / done[i].max(1) as Float;
        for (i, p) in self.sum.pixels.iter().enumerate() {
            if !p.is_black() {
                film.add(i, *p * inv(i));
            }
        }
        // (Pixels of tiles other parts own have none.)
        let pixel_passes: u64 = done.iter().map(|&p| u64::from(p)).sum();
        stats.samples += pixel_passes * options.spp.max(1) as u64 + self.astats.samples;
        stats.tiles = self.tiles_done;
        stats.edge_pixels += self.edge.0;
        stats.edge_rays += self.edge.1;
        stats.passes = self.passes;
        stats.counts = options.count.map(|_| CountImage {
            width: self.width,
            height: self.height,
            counts: self
                .counts
                .iter()
                .enumerate()
                .map(|(i, c)| c * inv(i))
                .collect(),
        });
        stats.tile_ns += self.tile_ns;
        stats.first_invalid = stats
            .first_invalid
            .take()
            .or(self.cstats.first_invalid.clone())
            .or(self.first_invalid);
        stats.caustics.merge(&self.cstats);
        stats.adaptive.merge(&self.astats);
    }
}

/// Direct light at `dp`, or black when the options leave it out.
pub(crate) fn direct(
    world: &World,
    options: &RenderOptions,
    dp: &camera_paths::DiffusePoint,
) -> Rgb {
    if options.direct_light {
        camera_paths::direct_light(world, dp)
    } else {
        Rgb::ZERO
    }
}

/// The light at `dp` that the camera samples estimate whatever the
/// caustics: direct light and, with adaptive refinement (whose cells
/// replace a pixel's value), the path-traced indirect light
/// ([`crate::render::indirect`]; without it each pixel's is integrated apart).
pub(crate) fn diffuse(
    world: &World,
    options: &RenderOptions,
    dp: &camera_paths::DiffusePoint,
) -> Rgb {
    let mut l = direct(world, options, dp);
    if let Some(i) = options
        .indirect
        .as_ref()
        .filter(|_| options.adaptive.is_some())
    {
        l += crate::render::indirect::path_traced(world, dp, i, options.caustic_map.as_deref());
    }
    l
}

/// The film position of sample `s` of `spp` in pixel `(x, y)`, the pattern
/// shifted by the pass's `offset` (modulo the pixel).
fn sample_position((x, y): (u32, u32), s: u32, spp: u32, offset: (Float, Float)) -> (Float, Float) {
    let (dx, dy) = sampling::pixel_sample(s, spp);
    let (dx, dy) = ((dx + offset.0).fract(), (dy + offset.1).fract());
    (x as Float + dx, y as Float + dy)
}

/// One pass over one tile: the mean radiance of `spp` samples per pixel and
/// the counted work per sample; `None` once `stop` says so (checked
/// between pixels: the tile is then dropped whole).
fn render_tile(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&caustics::Caustics>,
    (x0, y0): (u32, u32),
    spp: u32,
    offset: (Float, Float),
    stop: &dyn Fn() -> bool,
) -> Option<TileResult> {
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
    let (mut out, counts) = estimate(
        world,
        options,
        caustics,
        &positions,
        spp as usize,
        &mut cstats,
        &count,
        stop,
    )?;
    let edges = direct_edges::integrate(
        world,
        options,
        (x0, y0, x1, y1),
        &positions,
        spp as usize,
        offset,
        &mut out,
        stop,
    )?;
    if let Some(i) = options
        .indirect
        .as_ref()
        .filter(|_| options.adaptive.is_none())
    {
        crate::render::indirect::integrate_tile(
            world,
            options,
            i,
            (x0, y0, x1, y1),
            offset,
            &mut out,
            stop,
        )?;
    }
    Some(((x0, y0), out, counts, cstats, edges))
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
#[allow(clippy::too_many_arguments)]
pub(crate) fn estimate(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&caustics::Caustics>,
    positions: &[(Float, Float)],
    per_slot: usize,
    cstats: &mut caustics::CausticStats,
    count: &dyn Fn(&caustics::CausticStats) -> u64,
    stop: &dyn Fn() -> bool,
) -> Option<(Vec<Rgb>, Vec<Float>)> {
    let cam = &world.scene.camera;
    let path = options.seen_path();
    let per_slot = per_slot.max(1);
    let n = per_slot as Float;
    let slots = positions.chunks(per_slot);
    let mut out = Vec::with_capacity(slots.len());
    let mut counts = Vec::with_capacity(slots.len());
    let Some(c) = caustics.filter(|c| c.per_tile()) else {
        for slot in slots {
            if stop() {
                return None;
            }
            let before = count(cstats);
            let mut sum = Rgb::ZERO;
            for &(x, y) in slot {
                let mut shade = |dp: &camera_paths::DiffusePoint| {
                    let mut l = diffuse(world, options, dp);
                    if let Some(c) = caustics.filter(|_| options.gathers_at(dp)) {
                        l += c.radiance(dp, cstats);
                    }
                    l
                };
                sum += camera_paths::radiance(world, &cam.ray(x, y), &path, &mut shade);
            }
            out.push(sum / n);
            counts.push((count(cstats) - before) as Float / n);
        }
        return Some((out, counts));
    };
    let mut points: Vec<(usize, Rgb, camera_paths::DiffusePoint)> = Vec::new();
    for (i, slot) in slots.enumerate() {
        if stop() {
            return None;
        }
        let mut sum = Rgb::ZERO;
        for &(x, y) in slot {
            let mut shade = |dp: &camera_paths::DiffusePoint, t: Rgb| {
                if options.gathers_at(dp) {
                    points.push((i, t, *dp));
                }
                diffuse(world, options, dp)
            };
            sum += camera_paths::radiance_with_throughput(world, &cam.ray(x, y), &path, &mut shade);
        }
        out.push(sum / n);
    }
    let xs: Vec<_> = points.iter().map(|p| p.2.hit.p).collect();
    let tiles = c.all_tile_tuples(&xs, cstats);
    counts.resize(out.len(), 0.0);
    for (k, (i, t, dp)) in points.iter().enumerate() {
        if k % 64 == 0 && stop() {
            return None;
        }
        let before = count(cstats);
        let l = c.radiance_in_tile(dp, &tiles, cstats);
        out[*i] += *t * l / n;
        counts[*i] += (count(cstats) - before) as Float / n;
    }
    Some((out, counts))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On 16 x 16 tiles (a 256 x 256 image) the probes take one tile per
    /// row and at least 12 of the 16 columns; on 8 x 8, every row twice
    /// over and at least 6 columns; always distinct and in range.
    #[test]
    fn probes_spread_over_rows_and_columns() {
        for (side, cols) in [(16usize, 12usize), (8, 6)] {
            let n = side * side;
            let idx: Vec<usize> = (0..PROBE_TILES)
                .map(|k| probe_index(k, PROBE_TILES, n))
                .collect();
            let distinct: std::collections::BTreeSet<_> = idx.iter().collect();
            assert_eq!(distinct.len(), PROBE_TILES, "{idx:?}");
            let rows: std::collections::BTreeSet<_> = idx.iter().map(|i| i / side).collect();
            let columns: std::collections::BTreeSet<_> = idx.iter().map(|i| i % side).collect();
            assert_eq!(rows.len(), side.min(PROBE_TILES), "{idx:?}");
            assert!(columns.len() >= cols, "{idx:?}");
        }
        assert_eq!(probe_index(0, 1, 1), 0);
        assert!((0..5).all(|k| probe_index(k, 5, 5) < 5));
    }

    #[test]
    fn pass_error_is_half_the_squared_difference() {
        let a = [Rgb::new(0.1, 0.1, 0.1), Rgb::new(1.0, 2.0, 3.0)];
        let b = [Rgb::new(0.3, 0.3, 0.3), Rgb::new(1.0, 2.0, 3.0)];
        // m = 0.2: 0.5 * 0.04 / (0.04 + 0.01) = 0.4 in three of six terms.
        assert!((pass_error(&a, &b) - 0.2).abs() < 1e-12);
        assert_eq!(pass_error(&[], &[]), 0.0);
    }
}
