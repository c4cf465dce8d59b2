//! Camera paths, direct light, caustics, the film and image output.
//!
//! The image is computed per pixel from a fixed sample pattern, so it is
//! identical for any thread count: tiles are scheduled in parallel but each
//! pixel's value depends on nothing but its own samples.

pub mod adaptive;
pub mod caustics;
pub mod compare;
pub mod false_color;
pub mod film;
pub mod integrator;
pub mod output;
pub mod reference;
pub mod sampling;
pub mod spec;
pub mod splat;
pub mod world;

pub use film::Film;
pub use world::World;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;

use crate::math::{Float, Rgb};
pub use false_color::{CountImage, FalseColor};
use integrator::PathSettings;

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
    /// Also count, per pixel, this caustic work per camera sample
    /// ([`RenderStats::counts`]).
    pub count: Option<FalseColor>,
    /// Re-integrate, after each pass, the pixels off the line through
    /// their neighbours over a quadtree of cells ([`adaptive`]); `None`: the
    /// fixed pattern only.
    pub adaptive: Option<adaptive::Adaptive>,
    /// Integrate the caustics at the diffuse points the camera sees
    /// directly from the light side over each pixel ([`splat`]) instead of
    /// at the camera samples, which then gather caustics only behind the
    /// camera's own specular bounces; `None`: gather everywhere.
    pub splat: Option<splat::SplatOptions>,
}

impl RenderOptions {
    /// True when the camera samples gather caustics at `dp`: everywhere
    /// without [`RenderOptions::splat`], else only behind specular bounces.
    pub(crate) fn gathers_at(&self, dp: &integrator::DiffusePoint) -> bool {
        self.splat.is_none() || dp.depth > 0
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
            count: None,
            adaptive: None,
            splat: None,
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

/// One tile's result: its origin, pixel values, counts and caustic work.
type TileResult = ((u32, u32), Vec<Rgb>, Vec<Float>, caustics::CausticStats);

/// Renders the scene's camera image: direct light and caustics at the
/// diffuse points that camera paths reach, in progressive passes.
/// `progress` is called once per finished tile of each pass.
pub fn render(
    world: &World,
    options: &RenderOptions,
    progress: &(dyn Fn(&TileDone) + Sync),
) -> (Film, RenderStats) {
    let start = std::time::Instant::now();
    let cam = &world.scene.camera;
    let (w, h) = (cam.width, cam.height);
    let ts = options.tile.max(1);
    let tiles = tile_origins(w, h, ts);
    let spp = options.spp.max(1);
    // With splatting and no camera bounces, no camera sample gathers.
    let gathers = options.splat.is_none() || options.path.max_depth > 0;
    let caustics = options
        .caustics
        .clone()
        .filter(|c| !c.chains.is_empty() && gathers)
        .map(|c| caustics::Caustics::new(world, c));
    let setup_seconds = start.elapsed().as_secs_f64();
    let (splatted, splat_stats) = match (&options.splat, &options.caustics) {
        (Some(o), Some(c)) => {
            let (f, s) = splat::splat_caustics(world, &c.chains, o);
            (Some(f), s)
        }
        _ => (None, splat::SplatStats::default()),
    };
    let mut sum = Film::new(w, h);
    let mut counts = vec![0.0; w as usize * h as usize];
    let mut cstats = caustics::CausticStats::default();
    let mut passes = 0;
    let mut tile_ns = 0;
    let mut first_invalid = None;
    let mut astats = adaptive::AdaptiveStats::default();
    while passes < options.passes.max(1) {
        let offset = sampling::pass_offset(passes);
        let results: Vec<(TileResult, u64)> = tiles
            .par_iter()
            .map(|&(x0, y0)| {
                let t = std::time::Instant::now();
                let r = render_tile(world, options, caustics.as_ref(), (x0, y0), spp, offset);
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
            let caustics = caustics.as_ref();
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
        if should_stop(start, options.seconds, options.stop.as_deref()) {
            break;
        }
    }
    if let Some(c) = &caustics {
        // The one-off photon tracing counts (the gathers are counted per point).
        cstats.photons.merge(c.photon_stats());
    }
    let inv = 1.0 / passes as Float;
    for p in &mut sum.pixels {
        *p *= inv;
    }
    if let Some(f) = &splatted {
        for (y, x) in (0..h).flat_map(|y| (0..w).map(move |x| (y, x))) {
            let v = f.get(x, y);
            if first_invalid.is_none() && !valid_pixel(v) {
                first_invalid = Some(format!(
                    "pixel ({x}, {y}) of the splatted caustics is {v:?}"
                ));
            }
            *sum.get_mut(x, y) += v;
        }
    }
    let stats = RenderStats {
        samples: w as u64 * h as u64 * spp as u64 * passes as u64 + astats.samples,
        passes,
        seconds: start.elapsed().as_secs_f64(),
        setup_seconds,
        counts: options.count.map(|_| CountImage {
            width: w,
            height: h,
            counts: counts.iter().map(|c| c * inv).collect(),
        }),
        tile_ns,
        first_invalid: cstats.first_invalid.clone().or(first_invalid),
        caustics: cstats,
        adaptive: astats,
        splat: splat_stats,
    };
    (sum, stats)
}

/// True for a pixel value the renderer may write: finite and not negative.
fn valid_pixel(v: Rgb) -> bool {
    v.is_finite() && v.0.iter().all(|&c| c >= 0.0)
}

/// True once `seconds` have passed since `start` or `stop` is raised: the
/// end of a progressive render (checked between passes) or of a light
/// trace (between rounds of batches).
pub(crate) fn should_stop(
    start: std::time::Instant,
    seconds: Option<Float>,
    stop: Option<&AtomicBool>,
) -> bool {
    seconds.is_some_and(|s| start.elapsed().as_secs_f64() >= s)
        || stop.is_some_and(|f| f.load(Ordering::SeqCst))
}

/// The top-left pixels of the `ts x ts` tiles of a `w x h` image, row by row.
pub(crate) fn tile_origins(w: u32, h: u32, ts: u32) -> Vec<(u32, u32)> {
    (0..h.div_ceil(ts))
        .flat_map(|ty| (0..w.div_ceil(ts)).map(move |tx| (tx * ts, ty * ts)))
        .collect()
}

/// Direct light at `dp`, or black when the options leave it out.
pub(crate) fn direct(world: &World, options: &RenderOptions, dp: &integrator::DiffusePoint) -> Rgb {
    if options.direct_light {
        integrator::direct_light(world, dp)
    } else {
        Rgb::ZERO
    }
}

/// The camera ray of sample `s` of `spp` in pixel `(x, y)`, the pattern
/// shifted by the pass's `offset` (modulo the pixel).
fn sample_ray(
    cam: &crate::scene::Camera,
    (x, y): (u32, u32),
    s: u32,
    spp: u32,
    offset: (Float, Float),
) -> crate::math::Ray {
    let (dx, dy) = sampling::pixel_sample(s, spp);
    let (dx, dy) = ((dx + offset.0).fract(), (dy + offset.1).fract());
    cam.ray(x as Float + dx, y as Float + dy)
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
    let mut cstats = caustics::CausticStats::default();
    let n = ((x1 - x0) * (y1 - y0)) as usize;
    let mut out = Vec::with_capacity(n);
    let mut counts = Vec::with_capacity(n);
    let count = |s: &caustics::CausticStats| match options.count {
        Some(FalseColor::Iterations) => s.solve.iterations,
        Some(FalseColor::Solutions) => s.accepted,
        None => 0,
    };
    if let Some(c) = caustics.filter(|c| c.per_tile()) {
        return render_tile_shared(world, options, c, ((x0, y0), (x1, y1)), spp, offset, &count);
    }
    for y in y0..y1 {
        for x in x0..x1 {
            let before = count(&cstats);
            let mut sum = Rgb::ZERO;
            for s in 0..spp {
                let ray = sample_ray(cam, (x, y), s, spp, offset);
                let mut shade = |dp: &integrator::DiffusePoint| {
                    let mut l = direct(world, options, dp);
                    if let Some(c) = caustics.filter(|_| options.gathers_at(dp)) {
                        l += c.radiance(dp, &mut cstats);
                    }
                    l
                };
                sum += integrator::radiance(world, &ray, &options.path, &mut shade);
            }
            out.push(sum / spp as Float);
            counts.push((count(&cstats) - before) as Float / spp as Float);
        }
    }
    ((x0, y0), out, counts, cstats)
}

/// [`render_tile`] with one tuple traversal per light and chain for the
/// whole tile (path cuts, issue 5's "shading points in bulk"): the camera
/// paths run first and keep each diffuse point with its throughput, then
/// the traversal takes the box of all those points as its end vertex, and
/// each point re-tests only the tile's tuples. The image is the same as
/// per-pixel traversal gives (`tests/path_cuts.rs`: a tile's tuples hold
/// every tuple with a solution at each of its points).
fn render_tile_shared(
    world: &World,
    options: &RenderOptions,
    caustics: &caustics::Caustics,
    ((x0, y0), (x1, y1)): ((u32, u32), (u32, u32)),
    spp: u32,
    offset: (Float, Float),
    count: &dyn Fn(&caustics::CausticStats) -> u64,
) -> TileResult {
    let cam = &world.scene.camera;
    let mut cstats = caustics::CausticStats::default();
    let n = ((x1 - x0) * (y1 - y0)) as usize;
    let mut out = Vec::with_capacity(n);
    let mut points: Vec<(usize, Rgb, integrator::DiffusePoint)> = Vec::new();
    for y in y0..y1 {
        for x in x0..x1 {
            let i = out.len();
            let mut sum = Rgb::ZERO;
            for s in 0..spp {
                let ray = sample_ray(cam, (x, y), s, spp, offset);
                let mut shade = |dp: &integrator::DiffusePoint, t: Rgb| {
                    if options.gathers_at(dp) {
                        points.push((i, t, *dp));
                    }
                    direct(world, options, dp)
                };
                sum += integrator::radiance_with_throughput(world, &ray, &options.path, &mut shade);
            }
            out.push(sum / spp as Float);
        }
    }
    let xs: Vec<_> = points.iter().map(|p| p.2.hit.p).collect();
    let tiles = caustics.all_tile_tuples(&xs, &mut cstats);
    let mut counts = vec![0.0; n];
    for (i, t, dp) in &points {
        let before = count(&cstats);
        let l = caustics.radiance_in_tile(dp, &tiles, &mut cstats);
        out[*i] += *t * l / spp as Float;
        counts[*i] += (count(&cstats) - before) as Float / spp as Float;
    }
    ((x0, y0), out, counts, cstats)
}
