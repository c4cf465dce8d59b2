//! How many photons a light trace needs for a given noise: a pilot of two
//! independent halves, its variance measured over blocks of pixels.
//!
//! A light trace of `N` photons per light is a mean of `N` independent
//! photons, so each pixel's variance is `sigma^2 / N` and the image's
//! relMSE against its expectation, `mean_px var / (mu^2 + 0.01)` (the
//! measure of [`super::compare`]), falls as `1 / N`. A pilot of `P`
//! photons per half measures it. Per pixel, a pilot this small lands a
//! photon or none, so the variance is measured per block of `n` pixels
//! instead: the block means `A_b`, `B_b` of the two halves give
//! `E[(A_b - B_b)^2] = 2 var_b(P)`, and a pixel of the block has `n` times
//! the block mean's variance (photons that land in different pixels are
//! independent; a photon's several landings in one block make the estimate
//! err high). The `N`-photon image then has relMSE
//!
//! `r(N) = P / (2 N) * mean_b,c [ n_b (A_bc - B_bc)^2 / (mu_bc^2 + 0.01) ]`
//!
//! (weighted by the blocks' pixels), where `mu` is the block mean of the
//! whole light-traced image (direct light and caustics included, as the
//! rendered image holds them): `N = P r(P) / target`.

use crate::math::Float;

use super::film::Film;
use super::indirect::Indirect;
use super::reference::{self, LaterLandings, ReferenceOptions};
use super::world::World;

/// Photons per light of each pilot image (16 batches).
const PILOT: u64 = 16 * reference::BATCH;

/// Photons per light of the three pilot images of [`light_trace_relmse`].
pub const LIGHT_PILOT_PHOTONS: u64 = 3 * PILOT;

/// Blocks along each side of the image.
const BLOCKS: u32 = 8;

/// The photons per light for which the light trace of `settings` (every
/// landing after a diffuse vertex, as the closed room's trace splats
/// them) has an estimated relMSE of `target` against its expectation,
/// relative to the whole image. The pilots use fixed seeds derived from
/// `settings.seed`, every batch of them: the same count for any thread
/// count and part.
pub fn photons_for(world: &World, settings: &Indirect, target: Float) -> u64 {
    let (r, _) = light_trace_relmse(world, settings, LaterLandings::All);
    if !(r.is_finite() && target > 0.0) {
        return 0;
    }
    (r / target).ceil().min(u64::MAX as Float) as u64
}

/// The estimated relMSE of a light trace of one photon per light that
/// splats the `later` landings (no first landing after a specular
/// vertex: the caustics' estimators take those), relative to the whole
/// image; `N` photons have `1 / N` of it. With it, the pilot of the whole
/// light-traced image the denominators are taken from.
pub fn light_trace_relmse(
    world: &World,
    settings: &Indirect,
    later: LaterLandings,
) -> (Float, Film) {
    let pilot = |seed: u64, chains: Option<Vec<crate::scene::ChainType>>, later| {
        let options = ReferenceOptions {
            photons: PILOT,
            seed,
            chains,
            later,
            max_depth: settings.max_vertices.saturating_sub(1),
            ..Default::default()
        };
        reference::light_trace(world, &options, &|_| {}).0
    };
    let seed = settings.seed ^ 0x6e01_5e00;
    let a = pilot(seed, Some(Vec::new()), later);
    let b = pilot(seed ^ 0x9e37_79b9_7f4a_7c15, Some(Vec::new()), later);
    let whole = pilot(seed ^ 0x2545_f491_4f6c_dd1d, None, LaterLandings::All);
    let r = relmse_per_photon(&a, &b, &whole) * PILOT as Float;
    (r, whole)
}

/// Pixels along each side of the grid of [`map_paths_relmse`]'s pilot.
const GRID: u32 = 32;

/// Camera samples per pilot pixel of [`map_paths_relmse`].
const SAMPLES: u32 = 16;

/// The camera samples of a pilot of [`grid_relmse`] (each with one path)
/// on an image of at least [`GRID`] pixels a side.
pub const PILOT_PATHS: u32 = GRID * GRID * SAMPLES;

/// The estimated relMSE of the caustic map's estimate of the caustics
/// that land and reflect on at the points the camera sees directly, for
/// one camera path per pixel (`n` paths have `1 / n` of it), relative to
/// the whole image `whole` (block means, as [`light_trace_relmse`]'s):
/// [`grid_relmse`] of paths that add the map's radiance alone
/// ([`super::indirect::path`]).
pub fn map_paths_relmse(
    world: &World,
    options: &super::RenderOptions,
    settings: &Indirect,
    map: &super::caustic_map::CausticMap,
    whole: &Film,
) -> Float {
    let adds = super::indirect::Adds {
        map: Some(map),
        diffuse_map: true,
        direct: false,
        split: true,
    };
    let shade = |dp: &super::camera_paths::DiffusePoint, _: crate::math::Rgb| {
        let used = dp.depth + 1;
        if dp.depth > 0 || dp.glossy || used >= settings.max_vertices {
            return crate::math::Rgb::ZERO;
        }
        let (seed, stream) = super::indirect::stream_of(dp, settings.seed ^ 0x3a9f_11c0);
        let mut rng = crate::math::Pcg32::new(seed, stream);
        super::indirect::path(world, dp, used, settings.max_vertices, adds, &mut rng)
    };
    grid_relmse(world, options, &shade, Some(&block_means(whole)))
}

/// The estimated relMSE of the camera's paths' indirect light, as the
/// render traces it ([`super::indirect::path_traced_branch`] with the estimators
/// `options` has decided), for one path per pixel: [`grid_relmse`] with
/// each pilot pixel's own mean (its direct light and indirect light; the
/// caustics left out, so that the estimate errs high) in the denominator.
pub fn paths_relmse(world: &World, options: &super::RenderOptions, settings: &Indirect) -> Float {
    let one = Indirect {
        paths: 1,
        seed: settings.seed ^ 0x5a7e_0fa1,
        ..*settings
    };
    let map = options.caustic_map.as_deref();
    let shade = |dp: &super::camera_paths::DiffusePoint, t: crate::math::Rgb| {
        super::indirect::path_traced_branch(world, dp, t, &one, map)
    };
    grid_relmse(world, options, &shade, None)
}

/// The relMSE of one camera sample's `shade` (of a diffuse point and the
/// camera path's throughput there) per pixel, over a
/// [`GRID`]-square grid of pixels with [`SAMPLES`] camera samples each:
/// per pixel, the samples' variance over the mean squared plus the offset
/// of relMSE, the mean that of `means`' block (a film's block means) or,
/// without them, of the pixel's samples with their direct light added.
/// The streams are seeded from the points, so the estimate is the same
/// for any thread count.
fn grid_relmse(
    world: &World,
    options: &super::RenderOptions,
    shade: &(
         dyn Fn(&super::camera_paths::DiffusePoint, crate::math::Rgb) -> crate::math::Rgb + Sync
     ),
    means: Option<&[[Float; 3]]>,
) -> Float {
    use rayon::prelude::*;
    let cam = &world.scene.camera;
    let (w, h) = (cam.width, cam.height);
    let (gx, gy) = (GRID.min(w), GRID.min(h));
    if gx == 0 || gy == 0 {
        return 0.0;
    }
    let path = super::camera_paths::PathSettings {
        emitters: false,
        ..options.path
    };
    // (The sample's shade, and its direct light.)
    let sample = |x: Float, y: Float| {
        let ray = cam.ray(x, y);
        let mut direct = crate::math::Rgb::ZERO;
        let s = super::camera_paths::radiance_with_throughput(world, &ray, &path, &mut |dp, t| {
            if means.is_none() {
                direct += t * super::camera_paths::direct_light(world, dp);
            }
            shade(dp, t)
        });
        (s.0, direct.0)
    };
    let terms: Vec<Float> = (0..gx * gy)
        .into_par_iter()
        .map(|i| {
            let x = (i % gx) * w / gx + w / gx / 2;
            let y = (i / gx) * h / gy + h / gy / 2;
            let values: Vec<([Float; 3], [Float; 3])> = (0..SAMPLES)
                .map(|k| {
                    let (dx, dy) = super::sampling::pixel_sample(k, SAMPLES);
                    sample(Float::from(x) + dx, Float::from(y) + dy)
                })
                .collect();
            let n = Float::from(SAMPLES);
            (0..3)
                .map(|c| {
                    let m = values.iter().map(|v| v.0[c]).sum::<Float>() / n;
                    let var =
                        values.iter().map(|v| (v.0[c] - m).powi(2)).sum::<Float>() / (n - 1.0);
                    let mu = match means {
                        Some(means) => means[block_index(x, y, w, h)][c],
                        None => m + values.iter().map(|v| v.1[c]).sum::<Float>() / n,
                    };
                    var / (mu * mu + super::compare::RELMSE_OFFSET)
                })
                .sum::<Float>()
                / 3.0
        })
        .collect();
    terms.iter().sum::<Float>() / terms.len() as Float
}

/// The span `[lo, hi)` of block `i` of `n` over `len` pixels.
fn span(i: u32, n: u32, len: u32) -> (u32, u32) {
    (i * len / n, (i + 1) * len / n)
}

/// The block of pixel `(x, y)` in [`block_means`]' order.
fn block_index(x: u32, y: u32, w: u32, h: u32) -> usize {
    let (nx, ny) = (BLOCKS.min(w), BLOCKS.min(h));
    let bx = (0..nx).find(|&b| x < span(b, nx, w).1).unwrap_or(nx - 1);
    let by = (0..ny).find(|&b| y < span(b, ny, h).1).unwrap_or(ny - 1);
    (by * nx + bx) as usize
}

/// The mean of each block of `f` (row by row of blocks).
fn block_means(f: &Film) -> Vec<[Float; 3]> {
    let (w, h) = (f.width, f.height);
    let (nx, ny) = (BLOCKS.min(w), BLOCKS.min(h));
    let mut out = Vec::new();
    for by in 0..ny {
        for bx in 0..nx {
            let (x0, x1) = span(bx, nx, w);
            let (y0, y1) = span(by, ny, h);
            let n = Float::from((x1 - x0) * (y1 - y0));
            let mut m = [0.0; 3];
            for y in y0..y1 {
                for x in x0..x1 {
                    let p = f.get(x, y);
                    for (c, m) in m.iter_mut().enumerate() {
                        *m += p.0[c];
                    }
                }
            }
            out.push(m.map(|v| v / n));
        }
    }
    out
}

/// `r(P)` of the module's equation: the estimated relMSE of an image of
/// `P` photons from its halves `a` and `b` of `P` photons each (block
/// means of `whole` in the denominator).
fn relmse_per_photon(a: &Film, b: &Film, whole: &Film) -> Float {
    let (w, h) = (a.width, a.height);
    let pixels = Float::from(w) * Float::from(h);
    if pixels == 0.0 {
        return 0.0;
    }
    let (nx, ny) = (BLOCKS.min(w), BLOCKS.min(h));
    let (ma, mb, mu) = (block_means(a), block_means(b), block_means(whole));
    let mut sum = 0.0;
    for by in 0..ny {
        for bx in 0..nx {
            let (x0, x1) = span(bx, nx, w);
            let (y0, y1) = span(by, ny, h);
            let n = Float::from((x1 - x0) * (y1 - y0));
            let i = (by * nx + bx) as usize;
            for c in 0..3 {
                // (Weighted by the block's share n / pixels of the image.)
                sum += n / pixels * n * super::compare::relmse_term(ma[i][c], mb[i][c], mu[i][c]);
            }
        }
    }
    // (The 1 / 2 of the equation at N = P.)
    sum / 3.0 / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Rgb;

    /// Pixels of independent noise of variance `v` around 1 (two-point
    /// draws, +-sqrt(v)): the block estimate gives `v / 1.01` per photon
    /// when each half is one photon, within its sampling error.
    #[test]
    fn the_block_estimate_recovers_an_independent_pixel_variance() {
        let mut rng = crate::math::Pcg32::new(7, 1);
        let (w, h) = (64, 64);
        let v: Float = 0.04;
        let draw = |rng: &mut crate::math::Pcg32| {
            let mut f = Film::new(w, h);
            for p in &mut f.pixels {
                let s = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
                *p = Rgb::splat(1.0 + s * v.sqrt());
            }
            f
        };
        let mut whole = Film::new(w, h);
        for p in &mut whole.pixels {
            *p = Rgb::splat(1.0);
        }
        // Over 50 pilots the estimate's mean is v / 1.01 within 4 standard
        // errors of the mean.
        let runs: Vec<Float> = (0..50)
            .map(|_| {
                let (a, b) = (draw(&mut rng), draw(&mut rng));
                relmse_per_photon(&a, &b, &whole)
            })
            .collect();
        let mean = runs.iter().sum::<Float>() / 50.0;
        let var = runs.iter().map(|r| (r - mean).powi(2)).sum::<Float>() / 49.0;
        let se = (var / 50.0).sqrt();
        let want = v / 1.01;
        assert!((mean - want).abs() < 4.0 * se, "{mean} vs {want} (se {se})");
        assert!(se < 0.1 * want, "se {se}");
    }
}
