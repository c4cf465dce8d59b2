//! Photon-traced tuples (the talk, "Admissible tuple finding - photon
//! tracing"): trace photons from each light through exactly the
//! interactions a chain type names, and at the first diffuse hit store the
//! triangle tuple and the barycentrics of each specular vertex instead of
//! energy. At a shading point, the tuples of nearby photons are the
//! candidates, and each photon's barycentrics start Newton.
//!
//! Storage: photons are grouped by (emitter, chain), so a group's `k` is
//! fixed; a photon is its landing point (3 x f32), its k triangle ids (u32)
//! and its k barycentric pairs quantized to u16 (only a starting point):
//! `12 + 8k` bytes, 28 for k = 2, and 2 more for the point it left from
//! where the emitter is an area light's `M` points ([`emitters`]: they
//! share one pool of the emitter's photons). A hashed uniform grid with
//! cells of the gather radius indexes each group.
//!
//! Tuples that no photon reached are missed: the method's known weakness.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::math::{Aabb, Float, Frame, Pcg32, Ray, Vec3};
use crate::render::sampling::sobol_02;
use crate::render::world::{SurfaceHit, World};
use crate::scene::{ChainType, Interaction};
use crate::transport::{self, Carried};

/// A callback receiving a tuple (triangle ids) and Newton's starts for it
/// (one or more, `k` barycentric pairs each).
pub type StartVisitor<'a> = dyn FnMut(&[u32], &[[Float; 2]]) + 'a;

/// A tuple's second Newton start: a photon whose barycentrics differ from
/// the first photon's by more than this (0.25, in units of 2^-16). Measured
/// at 10^6 photons, 128x128, 4 spp: 0.25 finds every fold solution that 0.1
/// finds on slab and ring (0.5 misses some of the ring's) with 1.7x fewer
/// second starts on the sphere, where none finds a new solution.
const SECOND_START: u16 = 16384;

/// Photons per emission batch (consecutive points of the group's sequence).
const BATCH: u64 = 4096;

/// The photons of one (emitter, chain) pair.
#[derive(Clone, Debug, Default)]
pub struct PhotonGroup {
    /// Index of the emitter's first point in `World::lights`.
    pub light: u32,
    /// The chain type.
    pub chain: ChainType,
    /// Landing points.
    pub positions: Vec<[f32; 3]>,
    /// `k` triangle ids per photon.
    pub ids: Vec<u32>,
    /// `k` quantized barycentric pairs per photon (`u * 65535`).
    pub uv: Vec<[u16; 2]>,
    /// Per photon, the point of the emitter it left from (its index among
    /// the emitter's points; empty for a point light).
    pub source: Vec<u16>,
    cell: Float,
    /// Each grid cell's range of photons (the photons are stored in cell
    /// order, so a gather reads contiguous memory).
    grid: HashMap<[i32; 3], (u32, u32)>,
}

/// Counts of photon tracing and gathering.
///
/// The tracing fields (`emitted` to `trace_seconds`) describe the one
/// photon map of a scene; [`PhotonStats::merge`] keeps their largest value
/// and sums the gathering fields.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct PhotonStats {
    /// Photons emitted (all lights; one emission serves a family of chains,
    /// e.g. every `T^n`).
    pub emitted: u64,
    /// Photons stored.
    pub stored: u64,
    /// Bytes of the stored photons (`12 + 8k` each).
    pub bytes: u64,
    /// Bytes of the hashed grids (cell tables).
    pub index_bytes: u64,
    /// The gather radius (scene units).
    pub radius: Float,
    /// Wall time of tracing and indexing, in seconds.
    pub trace_seconds: Float,
    /// Gathers: one per (shading point, light, chain).
    pub gathers: u64,
    /// Photons found within the radius, over all gathers.
    pub gathered: u64,
    /// Distinct tuples handed out.
    pub tuples: u64,
    /// Photons whose tuple was already handed out at the same gather.
    pub duplicates: u64,
    /// Newton solves started at a photon's barycentrics that converged.
    pub converged: u64,
    /// Photon starts that failed (the default starts were tried next).
    pub fallbacks: u64,
    /// Tuples walked to a neighbour ([`super::walk`]) after Newton
    /// converged outside a triangle: one per step.
    pub walk_steps: u64,
    /// Walked tuples that then gave an accepted solution.
    pub walked: u64,
    /// Gathers that found more than `k` photons and kept the `k` nearest.
    pub capped: u64,
    /// Second starts not run: a solution already found lies within 0.25
    /// of them in barycentrics.
    pub second_skipped: u64,
    /// Tuples handed out with a second start (a photon far from the first
    /// in barycentrics, as near a fold, where two solutions share a tuple).
    pub second_starts: u64,
}

impl PhotonStats {
    /// Adds `o`'s gathering counts into `self`; keeps the larger tracing counts.
    pub fn merge(&mut self, o: &PhotonStats) {
        self.emitted = self.emitted.max(o.emitted);
        self.stored = self.stored.max(o.stored);
        self.bytes = self.bytes.max(o.bytes);
        self.index_bytes = self.index_bytes.max(o.index_bytes);
        self.radius = self.radius.max(o.radius);
        self.trace_seconds = self.trace_seconds.max(o.trace_seconds);
        self.gathers += o.gathers;
        self.gathered += o.gathered;
        self.tuples += o.tuples;
        self.duplicates += o.duplicates;
        self.converged += o.converged;
        self.fallbacks += o.fallbacks;
        self.walk_steps += o.walk_steps;
        self.walked += o.walked;
        self.second_starts += o.second_starts;
        self.capped += o.capped;
        self.second_skipped += o.second_skipped;
    }
}

fn quantize(x: Float) -> u16 {
    (x.clamp(0.0, 1.0) * 65535.0).round() as u16
}

/// Decodes a quantized barycentric.
pub fn dequantize(q: u16) -> Float {
    q as Float / 65535.0
}

impl PhotonGroup {
    /// The number of stored photons.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when no photon is stored.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Bytes per stored photon.
    pub fn bytes_per_photon(&self) -> usize {
        12 + 8 * self.chain.len() + if self.source.is_empty() { 0 } else { 2 }
    }

    /// The point of the emitter photon `i` left from (0 for a point light).
    fn source_of(&self, i: usize) -> u16 {
        self.source.get(i).copied().unwrap_or(0)
    }

    /// Bytes of the hashed grid: its table (12-byte key, 8-byte range and a
    /// control byte per slot); the photons themselves are reordered in place.
    pub fn index_bytes(&self) -> usize {
        self.grid.capacity() * 21
    }

    /// The triangle ids of photon `i`.
    pub fn tuple(&self, i: usize) -> &[u32] {
        let k = self.chain.len();
        &self.ids[i * k..(i + 1) * k]
    }

    /// The largest difference of a quantized barycentric coordinate
    /// between photons `i` and `j` of the same tuple (units of 2^-16).
    fn uv_distance(&self, i: usize, j: usize) -> u16 {
        let k = self.chain.len();
        self.uv[i * k..(i + 1) * k]
            .iter()
            .zip(&self.uv[j * k..(j + 1) * k])
            .map(|(a, b)| a[0].abs_diff(b[0]).max(a[1].abs_diff(b[1])))
            .max()
            .unwrap_or(0)
    }

    /// The barycentrics of photon `i`.
    pub fn barycentrics(&self, i: usize) -> Vec<[Float; 2]> {
        let k = self.chain.len();
        self.uv[i * k..(i + 1) * k]
            .iter()
            .map(|q| [dequantize(q[0]), dequantize(q[1])])
            .collect()
    }

    fn key(&self, p: &[f32; 3]) -> [i32; 3] {
        p.map(|c| (c as Float / self.cell).floor() as i32)
    }

    /// Builds the hashed grid with cells of side `radius`, reordering the
    /// photons by cell (a fixed order: cells, then tracing order).
    fn index(&mut self, radius: Float) {
        self.cell = radius.max(1e-12);
        let mut keyed: Vec<([i32; 3], u32)> = self
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| (self.key(p), i as u32))
            .collect();
        keyed.sort_unstable();
        let k = self.chain.len();
        let (mut positions, mut ids, mut uv, mut source) = (
            Vec::with_capacity(self.positions.len()),
            Vec::with_capacity(self.ids.len()),
            Vec::with_capacity(self.uv.len()),
            Vec::with_capacity(self.source.len()),
        );
        for &(_, i) in &keyed {
            let i = i as usize;
            positions.push(self.positions[i]);
            ids.extend_from_slice(&self.ids[i * k..(i + 1) * k]);
            uv.extend_from_slice(&self.uv[i * k..(i + 1) * k]);
            if !self.source.is_empty() {
                source.push(self.source[i]);
            }
        }
        (self.positions, self.ids, self.uv, self.source) = (positions, ids, uv, source);
        self.grid.clear();
        let mut start = 0;
        while start < keyed.len() {
            let c = keyed[start].0;
            let mut end = start;
            while end < keyed.len() && keyed[end].0 == c {
                end += 1;
            }
            self.grid.insert(c, (start as u32, end as u32));
            start = end;
        }
    }

    /// Calls `f` with the index of every photon within `radius` (at most the
    /// indexing radius) of `x`, in a fixed order.
    pub fn gather(&self, x: Vec3, radius: Float, f: &mut dyn FnMut(usize)) {
        if self.grid.is_empty() {
            return;
        }
        let r = radius.min(self.cell);
        let c = [x.x, x.y, x.z].map(|v| (v / self.cell).floor() as i32);
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let Some(&(a, b)) = self.grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for (i, p) in self.positions[a as usize..b as usize].iter().enumerate() {
                        let d = Vec3::new(p[0] as Float, p[1] as Float, p[2] as Float) - x;
                        if d.norm_squared() <= r * r {
                            f(a as usize + i);
                        }
                    }
                }
            }
        }
    }
}

/// The points of `world.lights` that stand for one emitter, emitter by
/// emitter ([`crate::scene::Light::points`], in the scene's order); one
/// range per point where the world's points are not the scene's.
///
/// The points of an area light lie within the emitter, so the tuples that
/// carry light from one carry it from its neighbours: their photons are
/// pooled, and the emitter's photon count is shared among them
/// ([`batches_per_point`]), so that an area light of `M` points costs what
/// a point light does, not `M` times it, and each point's gather sees the
/// tuples of all of them.
pub fn emitters(world: &World) -> Vec<std::ops::Range<usize>> {
    let counts: Vec<usize> = world
        .scene
        .lights
        .iter()
        .map(|l| l.points().len())
        .filter(|&n| n > 0)
        .collect();
    let same = counts.iter().sum::<usize>() == world.lights.len()
        && world
            .scene
            .point_lights()
            .zip(&world.lights)
            .all(|(a, b)| a.position == b.position);
    if !same {
        return (0..world.lights.len()).map(|i| i..i + 1).collect();
    }
    let mut start = 0;
    counts
        .into_iter()
        .map(|n| {
            start += n;
            start - n..start
        })
        .collect()
}

/// Batches of [`BATCH`] photons each of an emitter's `points` traces for
/// `photons` per emitter: the count shared among them, at least one each.
pub fn batches_per_point(photons: u64, points: usize) -> u64 {
    photons
        .div_ceil(BATCH)
        .max(1)
        .div_ceil(points.max(1) as u64)
}

/// Photons an emitter of `points` points emits for `photons` per emitter
/// ([`batches_per_point`]).
pub fn emitted_per_emitter(photons: u64, points: usize) -> u64 {
    batches_per_point(photons, points).saturating_mul(BATCH * points.max(1) as u64)
}

/// Options of photon tuple tracing.
#[derive(Clone, Debug)]
pub struct PhotonOptions {
    /// Photons per emitter and chain (rounded up to whole batches of 4096
    /// per point, shared among an area light's points: [`emitters`]).
    pub photons: u64,
    /// Gather radius in scene units; `None`: chosen so that a shading point
    /// sees about 64 photons on average.
    pub radius: Option<Float>,
    /// At most the `k` nearest photons within the radius per gather
    /// ("k-nearest up to a cap"): where photons crowd, as in a
    /// focused caustic, the nearest carry the tuples. Measured at 10^6
    /// photons (128x128, 4 spp): 128 halves the sphere's time per point with
    /// the same solutions; 64 loses 0.09% of the ring's energy. 0: no cap.
    pub k: usize,
    /// Seed of the digital shift of the emission sequence.
    pub seed: u64,
    /// Where Newton starts on a photon's tuple.
    pub start: NewtonStart,
    /// Steps of the walk to neighbouring triangles ([`super::walk`]) after
    /// Newton, started at a photon, converged outside the tuple's triangles
    /// (0: none; only with [`NewtonStart::Photon`]).
    pub walk: u32,
}

/// Photons per emitter and chain of a render's photon tuples (`render
/// --photons`): at 512x512, 4 spp, 2^20 is 1.2x slower on the shipped
/// sphere, whose larger gather radius hands out more tuples, for no more
/// energy.
pub const RENDER_PHOTONS: u64 = 1 << 21;

impl Default for PhotonOptions {
    fn default() -> Self {
        PhotonOptions {
            photons: 1 << 18,
            radius: None,
            seed: 7,
            start: NewtonStart::Photon,
            walk: 4,
            k: 128,
        }
    }
}

/// Where Newton's method starts on a tuple that a photon found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonStart {
    /// At the photon's barycentrics only (the talk: "a good initial path for
    /// Newton-Raphson"). Measured on every shipped scene at 96x96, a start
    /// that failed there never converged from the seed grid either (0 of
    /// 6,170 to 53,141 fallbacks per scene), so this is the default.
    Photon,
    /// At the photon's barycentrics, then, when that fails, at the solver's
    /// seed grid (the hybrid finders, whose promise is path cuts' recall).
    PhotonThenGrid,
    /// At the solver's seed grid only, ignoring the photon (with a seed grid
    /// of 1, the talk's start (1/3, 1/3) for comparing the costs).
    Grid,
}

/// The stored photon tuples of a scene.
#[derive(Clone, Debug, Default)]
pub struct PhotonTuples {
    /// One group per (emitter, chain): the photons of all the points that
    /// stand for one emitter ([`emitters`]) are pooled.
    pub groups: Vec<PhotonGroup>,
    /// Per light point (an index of `World::lights`), the group key of its
    /// emitter: the index of the emitter's first point.
    pub owner: Vec<u32>,
    /// The gather radius.
    pub radius: Float,
    /// At most this many nearest photons per gather (0: no cap).
    pub k: usize,
    /// Tracing counts.
    pub stats: PhotonStats,
}

impl PhotonTuples {
    /// Traces the photons of every light and chain of `world`'s scene.
    /// Deterministic for a seed: batch `b` traces points `4096 b ..` of the
    /// group's shifted Sobol' sequence, and batches are concatenated in order.
    pub fn trace(world: &World, chains: &[ChainType], options: &PhotonOptions) -> Self {
        Self::trace_until(world, chains, options, None)
    }

    /// [`PhotonTuples::trace`] that leaves out every batch not begun once
    /// `stop` is raised (Ctrl-C during the setup: the render that asked
    /// for them is then not drawn, so the tuples need not be whole).
    pub fn trace_until(
        world: &World,
        chains: &[ChainType],
        options: &PhotonOptions,
        stop: Option<&std::sync::atomic::AtomicBool>,
    ) -> Self {
        let clock = std::time::Instant::now();
        let scene = world.scene;
        let specular = scene.specular_bounds();
        let emitters = emitters(world);
        let mut owner = vec![0u32; world.lights.len()];
        let mut groups = Vec::new();
        let mut emitted = 0;
        for points in emitters {
            let first = points.start;
            owner[points.clone()].fill(first as u32);
            let batches = batches_per_point(options.photons, points.len());
            let mut by_chain: Vec<Option<PhotonGroup>> = vec![None; chains.len()];
            for family in families(chains) {
                let members: Vec<&ChainType> = family.iter().map(|&ci| &chains[ci]).collect();
                // Every point's batches in order, the points in order.
                let jobs: Vec<(usize, u64)> = points
                    .clone()
                    .flat_map(|li| (0..batches).map(move |b| (li, b)))
                    .collect();
                let parts: Vec<Vec<PhotonGroup>> = jobs
                    .par_iter()
                    .map(|&(li, b)| {
                        if crate::render::schedule::raised(stop) {
                            return vec![PhotonGroup::default(); members.len()];
                        }
                        // The family's sequence is that of its first chain,
                        // so a chain traced alone gets the same photons as
                        // before; each point has its own.
                        let group = (li * chains.len() + family[0]) as u64;
                        let mut rng = Pcg32::new(options.seed, group);
                        let shift = (rng.next_u32(), rng.next_u32());
                        let position = world.lights[li].position;
                        let cone =
                            crate::render::light_paths::emission_cone(position, Some(specular));
                        trace_batch(world, &members, position, cone, shift, b)
                    })
                    .collect();
                for (j, &ci) in family.iter().enumerate() {
                    let mut g = PhotonGroup {
                        light: first as u32,
                        chain: chains[ci].clone(),
                        ..Default::default()
                    };
                    for (p, &(li, _)) in parts.iter().zip(&jobs) {
                        g.positions.extend_from_slice(&p[j].positions);
                        g.ids.extend_from_slice(&p[j].ids);
                        g.uv.extend_from_slice(&p[j].uv);
                        if points.len() > 1 {
                            let n = p[j].positions.len();
                            let from = u16::try_from(li - first).unwrap_or(u16::MAX);
                            g.source.extend(std::iter::repeat_n(from, n));
                        }
                    }
                    by_chain[ci] = Some(g);
                }
                emitted += batches * BATCH * points.len() as u64;
            }
            groups.extend(by_chain.into_iter().flatten());
        }
        let stored: usize = groups.iter().map(|g| g.len()).sum();
        let radius = options
            .radius
            .unwrap_or_else(|| default_radius(&groups, 64.0));
        for g in &mut groups {
            g.index(radius);
        }
        let bytes = groups
            .iter()
            .map(|g| g.len() * g.bytes_per_photon())
            .sum::<usize>();
        let index_bytes = groups.iter().map(|g| g.index_bytes()).sum::<usize>();
        PhotonTuples {
            groups,
            owner,
            radius,
            k: options.k,
            stats: PhotonStats {
                emitted,
                stored: stored as u64,
                bytes: bytes as u64,
                index_bytes: index_bytes as u64,
                radius,
                trace_seconds: clock.elapsed().as_secs_f64(),
                ..Default::default()
            },
        }
    }

    /// Calls `f(tuple, starts)` once per distinct tuple among the photons of
    /// `light`'s `chain` within the radius of `x`, with Newton's starts (k
    /// barycentric pairs each): the first such photon's barycentrics, then,
    /// when one of the tuple's photons lies farther than 0.25 from them in
    /// some barycentric coordinate, the farthest such photon's. Only the
    /// `k` nearest photons count where more lie within the radius.
    pub fn for_each(
        &self,
        light: u32,
        chain: &ChainType,
        x: Vec3,
        stats: &mut PhotonStats,
        f: &mut StartVisitor<'_>,
    ) {
        let key = self.owner.get(light as usize).copied().unwrap_or(light);
        // This point among its emitter's.
        let own = u16::try_from(light - key.min(light)).unwrap_or(u16::MAX);
        for g in self
            .groups
            .iter()
            .filter(|g| g.light == key && g.chain == *chain)
        {
            let mut found: Vec<usize> = Vec::new();
            g.gather(x, self.radius, &mut |i| found.push(i));
            if self.k > 0 && found.len() > self.k {
                // The k nearest (ties by index, so the set is fixed), each
                // distance computed once.
                let mut keyed: Vec<(Float, usize)> = found
                    .iter()
                    .map(|&i| {
                        let p = g.positions[i];
                        let d = Vec3::new(p[0] as Float, p[1] as Float, p[2] as Float) - x;
                        (d.norm_squared(), i)
                    })
                    .collect();
                keyed
                    .select_nth_unstable_by(self.k, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                found.clear();
                found.extend(keyed[..self.k].iter().map(|&(_, i)| i));
                stats.capped += 1;
            }
            stats.gathers += 1;
            stats.gathered += found.len() as u64;
            if chain.len() <= 2 {
                // Tuples of at most two ids pack exactly into one key: an
                // unstable sort of (key, index) gives the same order as
                // comparing the slices, much faster.
                let key = |i: usize| {
                    let t = g.tuple(i);
                    let hi = t.first().map_or(0, |&a| a as u64) << 32;
                    (hi | t.get(1).map_or(0, |&b| b as u64), i)
                };
                found.sort_unstable_by_key(|&i| key(i));
            } else {
                found.sort_by(|a, b| g.tuple(*a).cmp(g.tuple(*b)).then(a.cmp(b)));
            }
            let mut run = 0;
            while run < found.len() {
                let first = found[run];
                let t = g.tuple(first);
                let end = run
                    + found[run..]
                        .iter()
                        .take_while(|&&j| g.tuple(j) == t)
                        .count();
                stats.tuples += 1;
                stats.duplicates += (end - run - 1) as u64;
                // Newton starts at a photon of this point where one found
                // the tuple (an area light's pooled photons: the others'
                // barycentrics are of their own paths).
                let first = found[run..end]
                    .iter()
                    .copied()
                    .find(|&j| g.source_of(j) == own)
                    .unwrap_or(first);
                let from = g.source_of(first);
                let mut starts = g.barycentrics(first);
                // Near a fold of the caustic two solutions share a tuple,
                // and its photons come from both sheets: the photon farthest
                // (in barycentrics) from the first starts Newton a second
                // time (of the first's point: another point's photons differ
                // by their paths, not by a fold).
                if let Some(&far) = found[run..end]
                    .iter()
                    .filter(|&&j| j != first && g.source_of(j) == from)
                    .max_by_key(|&&j| (g.uv_distance(first, j), std::cmp::Reverse(j)))
                    && g.uv_distance(first, far) > SECOND_START
                {
                    stats.second_starts += 1;
                    starts.extend(g.barycentrics(far));
                }
                f(t, &starts);
                run = end;
            }
        }
    }
}

/// A radius at which a landing region of the groups' extent holds about
/// `per_point` photons per disc: `r = sqrt(per_point * A / (pi * N))`, with
/// `A` the area of the two largest sides of the landing points' box.
fn default_radius(groups: &[PhotonGroup], per_point: Float) -> Float {
    let mut radius: Float = 0.0;
    for g in groups.iter().filter(|g| !g.is_empty()) {
        let b = g.positions.iter().fold(Aabb::EMPTY, |b, p| {
            b.union_point(&Vec3::new(p[0] as Float, p[1] as Float, p[2] as Float))
        });
        let mut e = [b.extent().x, b.extent().y, b.extent().z];
        e.sort_by(|a, b| b.total_cmp(a));
        let area = (e[0] * e[1]).max(e[0] * e[0] * 1e-4).max(1e-12);
        radius = radius.max((per_point * area / (std::f64::consts::PI * g.len() as Float)).sqrt());
    }
    if radius > 0.0 { radius } else { 1e-3 }
}

/// The chains that one photon trace serves together: all chains of only
/// refractions (`T^n`: a photon that refracts at every specular hit lands
/// after exactly one such chain, the one of its number of hits), all chains
/// of only reflections, and every other chain alone; chain indices in order,
/// empty chains left out.
pub fn families(chains: &[ChainType]) -> Vec<Vec<usize>> {
    let uniform = |c: &ChainType, k: Interaction| c.0.iter().all(|&i| i == k);
    let mut out: Vec<Vec<usize>> = Vec::new();
    let (mut t, mut r): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    for (ci, c) in chains.iter().enumerate() {
        if c.is_empty() {
            continue;
        }
        if uniform(c, Interaction::Refract) {
            t.push(ci);
        } else if uniform(c, Interaction::Reflect) {
            r.push(ci);
        } else {
            out.push(vec![ci]);
        }
    }
    out.extend([t, r].into_iter().filter(|f| !f.is_empty()));
    out.sort();
    out
}

/// Traces batch `b` of a family of chains ([`families`]): photons
/// `b * BATCH ..` of one (0, 2)-sequence over the emission cone
/// ([`sobol_02`], digitally shifted by `shift`), so that the whole emission,
/// not each batch alone, is stratified: any region of the cone's directions
/// holding a dyadic box of area `1/N` (thin ones included) gets a photon.
/// One group per member chain, in order.
fn trace_batch(
    world: &World,
    members: &[&ChainType],
    light: Vec3,
    (axis, cos_max): (Vec3, Float),
    shift: (u32, u32),
    b: u64,
) -> Vec<PhotonGroup> {
    let frame = Frame::from_normal(axis);
    let mut out = vec![PhotonGroup::default(); members.len()];
    let longest = members.iter().map(|c| c.len()).max().unwrap_or(0);
    // A family of more than one chain has one kind of interaction; the
    // member of each length.
    let mut by_len: Vec<Option<usize>> = vec![None; longest + 1];
    for (j, c) in members.iter().enumerate() {
        by_len[c.len()] = Some(j);
    }
    let mut ids = Vec::with_capacity(longest);
    let mut uvs = Vec::with_capacity(longest);
    for i in 0..BATCH {
        // Groups past 2^32 photons wrap around the sequence (the memory
        // limit refuses such counts long before).
        let (u1, u2) = sobol_02((b * BATCH + i) as u32, shift);
        let dir = crate::render::sampling::uniform_cone(&frame, 1.0 - cos_max, [u1, u2]);
        ids.clear();
        uvs.clear();
        let ray = Ray::new(light, dir);
        let landed = if members.len() == 1 {
            follow(world, &members[0].0, ray, &mut ids, &mut uvs).map(|p| (p, 0))
        } else {
            let kind = members[0].0[0];
            follow_repeated(world, kind, longest, ray, &mut ids, &mut uvs)
                .and_then(|p| Some((p, by_len[ids.len()]?)))
        };
        if let Some((p, j)) = landed {
            out[j].positions.push([p.x as f32, p.y as f32, p.z as f32]);
            out[j].ids.extend_from_slice(&ids);
            out[j].uv.extend_from_slice(&uvs);
        }
    }
    out
}

/// Follows `kind` at every specular hit, at most `longest` times; the
/// diffuse landing point (after at least one interaction). The photon lands
/// after `ids.len()` interactions exactly when [`follow`] of that many
/// `kind`s would land it.
fn follow_repeated(
    world: &World,
    kind: Interaction,
    longest: usize,
    mut ray: Ray,
    ids: &mut Vec<u32>,
    uvs: &mut Vec<[u16; 2]>,
) -> Option<Vec3> {
    loop {
        let hit = world.intersect(&ray)?;
        if world.material(&hit).is_diffuse() {
            return (!ids.is_empty()).then_some(hit.p);
        }
        if ids.len() == longest {
            return None;
        }
        ray = scatter(world, kind, &ray, &hit, ids, uvs)?;
    }
}

/// Follows exactly the interactions `kinds`; the diffuse landing point.
fn follow(
    world: &World,
    kinds: &[Interaction],
    mut ray: Ray,
    ids: &mut Vec<u32>,
    uvs: &mut Vec<[u16; 2]>,
) -> Option<Vec3> {
    for &kind in kinds {
        let hit = world.intersect(&ray)?;
        ray = scatter(world, kind, &ray, &hit, ids, uvs)?;
    }
    let hit = world.intersect(&ray)?;
    world.material(&hit).is_diffuse().then_some(hit.p)
}

/// Scatters `ray` at `hit` by `kind` when the material allows it and the
/// new direction lies on the right side (reflection: the same side of the
/// geometric normal; refraction: across it), recording the triangle and
/// barycentrics; the continuing ray.
fn scatter(
    world: &World,
    kind: Interaction,
    ray: &Ray,
    hit: &SurfaceHit,
    ids: &mut Vec<u32>,
    uvs: &mut Vec<[u16; 2]>,
) -> Option<Ray> {
    let f = hit.facing(ray.dir);
    let b = transport::scatter(world.material(hit), &f, kind, Carried::Flux)?;
    if b.blocked {
        return None;
    }
    ids.push(hit.tri);
    uvs.push([quantize(hit.u), quantize(hit.v)]);
    Some(world.spawn(hit.p, hit.ng, b.dir))
}
