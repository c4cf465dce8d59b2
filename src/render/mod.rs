//! Camera paths, direct light, caustics, the film and image output.
//!
//! The image is computed per pixel from a fixed sample pattern, so it is
//! identical for any thread count: tiles are scheduled in parallel but each
//! pixel's value depends on nothing but its own samples.

pub mod caustics;
pub mod compare;
pub mod film;
pub mod integrator;
pub mod output;
pub mod reference;
pub mod sampling;
pub mod world;

pub use film::Film;
pub use world::World;

use rayon::prelude::*;

use crate::math::{Float, Rgb};
use integrator::PathSettings;

/// Options of one render.
#[derive(Clone, Debug)]
pub struct RenderOptions {
    /// Samples per pixel (the fixed stratified pattern of [`sampling::pixel_sample`]).
    pub spp: u32,
    /// Camera path settings.
    pub path: PathSettings,
    /// Tile side in pixels.
    pub tile: u32,
    /// Caustics to add at diffuse points (`None`: direct light only).
    pub caustics: Option<caustics::CausticSettings>,
    /// Add direct light at diffuse points (off: caustics only, to compare
    /// with a light tracer restricted to the same chains).
    pub direct_light: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            spp: 1,
            path: PathSettings::default(),
            tile: 16,
            caustics: None,
            direct_light: true,
        }
    }
}

/// Counts of one render.
#[derive(Clone, Debug, Default)]
pub struct RenderStats {
    /// Pixel samples traced.
    pub samples: u64,
    /// Wall time in seconds.
    pub seconds: Float,
    /// Caustic work, summed over tiles.
    pub caustics: caustics::CausticStats,
}

/// Renders the scene's camera image with direct light at diffuse points.
/// `progress` is called once per finished tile with the number of its pixels.
pub fn render(
    world: &World,
    options: &RenderOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> (Film, RenderStats) {
    let start = std::time::Instant::now();
    let cam = &world.scene.camera;
    let (w, h) = (cam.width, cam.height);
    let ts = options.tile.max(1);
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(ts))
        .flat_map(|ty| (0..w.div_ceil(ts)).map(move |tx| (tx * ts, ty * ts)))
        .collect();
    let spp = options.spp.max(1);
    let caustics = options
        .caustics
        .clone()
        .filter(|c| !c.chains.is_empty())
        .map(|c| caustics::Caustics::new(world, c));
    let results: Vec<((u32, u32), Vec<Rgb>, caustics::CausticStats)> = tiles
        .par_iter()
        .map(|&(x0, y0)| {
            let x1 = (x0 + ts).min(w);
            let y1 = (y0 + ts).min(h);
            let mut cstats = caustics::CausticStats::default();
            let mut out = Vec::with_capacity(((x1 - x0) * (y1 - y0)) as usize);
            for y in y0..y1 {
                for x in x0..x1 {
                    let mut sum = Rgb::ZERO;
                    for s in 0..spp {
                        let (dx, dy) = sampling::pixel_sample(s, spp);
                        let ray = cam.ray(x as Float + dx, y as Float + dy);
                        let mut shade = |dp: &integrator::DiffusePoint| {
                            let mut l = if options.direct_light {
                                integrator::direct_light(world, dp)
                            } else {
                                Rgb::ZERO
                            };
                            if let Some(c) = &caustics {
                                l += c.radiance(dp, &mut cstats);
                            }
                            l
                        };
                        sum += integrator::radiance(world, &ray, &options.path, &mut shade);
                    }
                    out.push(sum / spp as Float);
                }
            }
            progress(out.len() as u64);
            ((x0, y0), out, cstats)
        })
        .collect();
    let mut film = Film::new(w, h);
    let mut cstats = caustics::CausticStats::default();
    for ((x0, y0), px, cs) in results {
        cstats.merge(&cs);
        let x1 = (x0 + ts).min(w);
        let mut i = 0;
        for y in y0..(y0 + ts).min(h) {
            for x in x0..x1 {
                *film.get_mut(x, y) = px[i];
                i += 1;
            }
        }
    }
    let stats = RenderStats {
        samples: w as u64 * h as u64 * spp as u64,
        seconds: start.elapsed().as_secs_f64(),
        caustics: cstats,
    };
    (film, stats)
}
