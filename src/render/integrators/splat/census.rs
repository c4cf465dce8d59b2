//! The chains by the flux they bring to the image: a short, seeded light
//! trace that splits the work between the deterministic beams and the
//! unbiased tail.
//!
//! Every Fresnel branch doubles the corners' paths, so following every
//! chain to depth `D` costs `2^D` rays per corner, while most chains carry
//! a few per cent of the light or less (a dielectric reflects about 4% at
//! normal incidence). The census traces photons as the light tracer does
//! (each branch picked with its Fresnel weight) and sums, per chain type,
//! the pixel values they add. The *major* chains, each bringing at least
//! [`MAJOR_SHARE`] of the caustics' image, are integrated by beams; the
//! others (the tail) are light-traced with a fixed, seeded pattern and
//! restricted to their own chain types, so that the sum is unbiased and
//! the image deterministic.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::math::{Float, Frame, Pcg32, Ray};
use crate::scene::{ChainType, Interaction};

use crate::render::light_paths::{Photon, emission_cone, splat, trace_photon};
use crate::render::world::World;

/// The least share of the caustics' image a chain brings to be integrated
/// by beams. Tuned on the tuning set of BENCHMARKS.md (its list of
/// constants).
pub const MAJOR_SHARE: Float = 0.01;

/// Census photons, over all lights.
const PHOTONS: u64 = 1 << 17;

/// Census photons per seeded stream (a task of its parallel trace).
const CHUNK: u64 = 2048;

/// The seed of the census' streams.
const SEED: u64 = 0x00c0_ffee;

/// What the census found.
#[derive(Clone, Debug, Default)]
struct Census {
    /// Per chain: the image's luminance sum the chain's photons added.
    pub mass: Vec<Float>,
    /// Per chain: the mean pixel value per unit of emitted flux of the
    /// chain's photons that land seen (Fresnel throughput folded in as the
    /// share of photons that took it).
    pub weight: Vec<Float>,
    /// Per chain: the luminance of the flux times albedo its photons land
    /// with, seen or not (what the camera may see behind its own bounces).
    pub landed: Vec<Float>,
}

impl Census {
    /// The chains' total image mass.
    pub fn total(&self) -> Float {
        self.mass.iter().sum()
    }

    /// Whether chain `c` is major.
    pub fn is_major(&self, c: usize) -> bool {
        let total = self.total();
        total > 0.0 && self.mass[c] >= MAJOR_SHARE * total
    }

    /// The share of the image that the minor chains bring.
    pub fn tail_share(&self) -> Float {
        let total = self.total();
        if total <= 0.0 {
            return 0.0;
        }
        (0..self.mass.len())
            .filter(|&c| !self.is_major(c))
            .map(|c| self.mass[c])
            .sum::<Float>()
            .max(0.0)
            / total
    }
}

/// The render's chains as the census splits them: the major ones, for the
/// beams, the tail, and the chains the gather behind the camera's bounces
/// takes.
#[derive(Clone, Debug, Default)]
pub struct ChainSplit {
    /// Chains of at least [`MAJOR_SHARE`] of the caustics' image.
    pub majors: Vec<ChainType>,
    /// The others, light-traced.
    pub minors: Vec<ChainType>,
    /// Per major chain, the census' mean weight ([`Census::weight`]).
    pub(super) weights: Vec<Float>,
    /// The share of the caustics' image the minor chains bring.
    pub tail_share: Float,
    /// The caustics' image luminance summed over the pixels.
    pub(super) mass: Float,
    /// The longest chain's vertices.
    pub(super) depth: u32,
    /// The chains the gather behind the camera's own specular bounces
    /// takes where there are many: the majors and every chain that lands
    /// at least [`MAJOR_SHARE`] of the caustics' flux (times albedo) on
    /// diffuse surfaces, seen directly or not (a caustic the camera sees
    /// only through glass or water, as in a pool seen from above, lands
    /// flux where no directly seen pixel shows it), in the render's order.
    pub gathered: Vec<ChainType>,
    /// The share of the landed flux that the chains left out of
    /// `gathered` carry (dimensionless, 0 to 1).
    pub ungathered_share: Float,
}

/// Runs the census over `chains` (the empty chain left out) and splits them.
pub fn split_chains(world: &World, chains: &[ChainType]) -> ChainSplit {
    let chains: Vec<ChainType> = chains.iter().filter(|c| !c.is_empty()).cloned().collect();
    let depth = chains.iter().map(|c| c.len()).max().unwrap_or(0) as u32;
    if chains.is_empty() {
        return ChainSplit::default();
    }
    let census = census(world, &chains, depth);
    let mut split = ChainSplit {
        tail_share: census.tail_share(),
        mass: census.total(),
        depth,
        ..ChainSplit::default()
    };
    let landed: Float = census.landed.iter().sum();
    for (c, chain) in chains.into_iter().enumerate() {
        let lands = landed > 0.0 && census.landed[c] >= MAJOR_SHARE * landed;
        if census.is_major(c) || lands {
            split.gathered.push(chain.clone());
        } else if landed > 0.0 {
            split.ungathered_share += census.landed[c] / landed;
        }
        if census.is_major(c) {
            split.majors.push(chain);
            split.weights.push(census.weight[c]);
        } else {
            split.minors.push(chain);
        }
    }
    split
}

/// Traces the census' photons from every light of `world` towards the
/// specular objects and sums their pixel values per chain of `chains`.
///
/// In chunks of [`CHUNK`] photons, each with its own seeded stream, traced
/// in parallel and summed in their order: the same census for any number
/// of threads.
fn census(world: &World, chains: &[ChainType], max_depth: u32) -> Census {
    let scene = world.scene;
    let index: HashMap<&[Interaction], usize> = chains
        .iter()
        .enumerate()
        .map(|(i, c)| (c.0.as_slice(), i))
        .collect();
    let specular = scene.specular_bounds();
    let n = chains.len();
    let lights = world.lights.len().max(1) as u64;
    let per_light = (PHOTONS / lights).max(256);
    let chunks = per_light.div_ceil(CHUNK);
    // Per light, once: the cone towards the specular objects, its frame and
    // each photon's share of its solid angle.
    let cones: Vec<(Float, Frame, Float)> = world
        .lights
        .iter()
        .map(|light| {
            let (axis, cos_max) = emission_cone(light.position, Some(specular));
            let share = 2.0 * std::f64::consts::PI * (1.0 - cos_max) / per_light as Float;
            (cos_max, Frame::from_normal(axis), share)
        })
        .collect();
    let jobs: Vec<(usize, u64)> = (0..world.lights.len())
        .flat_map(|li| (0..chunks).map(move |k| (li, k)))
        .collect();
    let tallies: Vec<Tally> = jobs
        .par_iter()
        .map(|&(li, k)| {
            let light = &world.lights[li];
            let (cos_max, frame, share) = cones[li];
            let seed = crate::render::sampling::derive_seed(SEED, world.seed);
            let mut rng = Pcg32::new(seed, li as u64 * chunks + k);
            let mut t = Tally::default();
            let (mut history, mut seen) = (Vec::new(), Vec::new());
            for _ in k * CHUNK..per_light.min((k + 1) * CHUNK) {
                let u = [rng.uniform(), rng.uniform()];
                let dir = crate::render::sampling::uniform_cone(&frame, 1.0 - cos_max, u);
                let f0 = light.intensity_towards(dir) * share;
                if f0.is_black() {
                    continue;
                }
                history.clear();
                let photon = Photon {
                    ray: Ray::new(light.position, dir),
                    flux: f0,
                    rng: &mut rng,
                    history: &mut history,
                };
                trace_photon(world, max_depth, photon, &mut |h, p, ng, ns, wi, w| {
                    if h.is_empty() {
                        return;
                    }
                    t.hit += 1;
                    let Some(&c) = index.get(h) else { return };
                    seen.clear();
                    splat(world, p, ng, ns, wi, w, &mut seen);
                    let sums = seen.first().map(|(_, v)| (v.luminance(), f0.luminance()));
                    t.landed.push((c as u32, sums, w.luminance()));
                });
            }
            t
        })
        .collect();
    // (In the chunks' order, each chunk's landings in photon order.)
    let (mut mass, mut flux_seen, mut taken) = (vec![0.0; n], vec![0.0; n], vec![0u64; n]);
    let mut landed = vec![0.0; n];
    let mut hit = 0u64;
    for t in &tallies {
        hit += t.hit;
        for &(c, sums, l) in &t.landed {
            let c = c as usize;
            taken[c] += 1;
            landed[c] += l;
            if let Some((m, f)) = sums {
                mass[c] += m;
                flux_seen[c] += f;
            }
        }
    }
    let weight = (0..n)
        .map(|c| {
            if flux_seen[c] > 0.0 {
                mass[c] / flux_seen[c] * taken[c] as Float / hit.max(1) as Float
            } else {
                0.0
            }
        })
        .collect();
    Census {
        mass,
        weight,
        landed,
    }
}

/// One landing of the census: its chain, the image mass and emitted flux
/// where the camera sees it, and the luminance it lands with.
type Landed = (u32, Option<(Float, Float)>, Float);

/// One chunk's landings, in photon order: the chain, where the camera
/// sees it the image mass it adds and its photon's emitted flux, and the
/// luminance it lands with; and the photons landed after a specular
/// vertex. (A list, not per-chain sums: its size is the chunk's, whatever
/// the chains.)
#[derive(Default)]
struct Tally {
    landed: Vec<Landed>,
    hit: u64,
}
