//! Caustics integrated over each pixel from the light side: the beam
//! tracing of caustics (Watt 1990), deterministic and adaptive.
//!
//! A pixel's value is the integral of the radiance over its footprint. On a
//! caustic fold the irradiance grows as `1/sqrt(d)` towards the fold, and a
//! point-sampled pixel integral converges no faster than Monte Carlo there.
//! The same integral is smooth when written over the light's directions:
//! the flux that lands in the pixel's footprint is
//!
//! `Phi_j = int_{w : x(w) in footprint_j} I T(w) dw`
//!
//! with `x(w)` the landing point of the specular chain leaving the light
//! along `w` and `T` its Fresnel throughput. Each specular triangle that
//! the light sees first is the root of a tree of sub-triangles (midpoint
//! subdivision, in its barycentrics); the corners are traced forward along
//! every chain type of the render (a trie, so `T^1 .. T^30` share their
//! prefixes), and a sub-triangle whose three corners land by the same
//! meshes on the same receiver, all seen by the camera, is a *beam*: its
//! flux `I * Omega` (the sub-triangle's exact solid angle, Van Oosterom and
//! Strackee 1983) times the corners' mean weight is spread over the pixels
//! in proportion to the area of the projected landing triangle in each
//! (the piecewise-linear map is exact to second order in the beam's size).
//! Beams split until their image is at most `max_edge` pixels across;
//! beams whose corners disagree (a silhouette, a shadow, total internal
//! reflection, the camera's occluders) split down to `max_depth`, where
//! each corner that lands keeps a third of the flux as a point splat.
//!
//! The weight of flux landing at `x` is the light tracer's camera weight
//! ([`super::reference`]), so the image has the same measure as the
//! camera-side renderer's box-filtered pixel. The splats of each root are
//! added in root order: the image does not depend on threads.

use std::collections::HashMap;

use rayon::prelude::*;

use crate::math::{Float, Ray, Rgb, Vec3};
use crate::scene::{ChainType, Interaction, Material, PointLight};
use crate::transport::{self, Carried};

use crate::tuples::walk::Adjacency;

use super::film::Film;
use super::world::{SurfaceHit, World};

/// Options of the splatting pass.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SplatOptions {
    /// Split a beam whose landing triangle is wider than this on the image,
    /// in pixels.
    pub max_edge: Float,
    /// Split a beam whose corners all miss (or are all unseen) while the
    /// camera's image of its own triangle is wider than this, in pixels.
    pub dark_edge: Float,
    /// Split every root at least this many times.
    pub min_depth: u32,
    /// Split no root more than this many times.
    pub max_depth: u32,
}

impl Default for SplatOptions {
    fn default() -> Self {
        SplatOptions {
            max_edge: 0.5,
            dark_edge: 2.0,
            min_depth: 1,
            max_depth: 9,
        }
    }
}

/// What a splatting pass did.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct SplatStats {
    /// Root triangles (specular triangles, per light).
    pub roots: u64,
    /// Corners traced from the light.
    pub corners: u64,
    /// Beams spread over the pixels as triangles.
    pub beams: u64,
    /// Of the beams, those the camera sees in part (blended).
    pub partial: u64,
    /// Beams still split at `max_depth`, whose corners are splatted as points.
    pub unresolved: u64,
    /// Corners splatted as points.
    pub points: u64,
    /// Wall time, seconds.
    pub seconds: Float,
}

/// The chain types as a trie over interactions, light side first: node 0
/// is the root; `next[0]` follows a reflection, `next[1]` a refraction.
struct Trie {
    next: Vec<[Option<u32>; 2]>,
    chain: Vec<Option<u32>>,
}

impl Trie {
    fn new(chains: &[ChainType]) -> Self {
        let mut t = Trie {
            next: vec![[None; 2]],
            chain: vec![None],
        };
        for (ci, c) in chains.iter().enumerate() {
            let mut node = 0usize;
            for &i in &c.0 {
                let k = usize::from(i == Interaction::Refract);
                node = match t.next[node][k] {
                    Some(n) => n as usize,
                    None => {
                        t.next.push([None; 2]);
                        t.chain.push(None);
                        let n = t.next.len() - 1;
                        t.next[node][k] = Some(n as u32);
                        n
                    }
                };
            }
            t.chain[node] = Some(ci as u32);
        }
        t
    }
}

/// Where one corner's chain landed.
#[derive(Clone, Copy, Debug)]
struct Landing {
    chain: u32,
    /// The meshes and sides the path met, hashed: corners that agree on it
    /// lie on one smooth piece of the map from directions to landings.
    signature: u64,
    /// Raster position of the landing point (`None` behind the camera).
    raster: Option<(Float, Float)>,
    /// Pixel value per unit of emitted flux: Fresnel throughput times
    /// albedo times the camera weight; `None` where the camera does not
    /// see the point.
    weight: Option<Rgb>,
}

/// One traced corner: where each chain lands, and how close the path came
/// to the border of an open mesh.
#[derive(Clone, Debug)]
struct Corner {
    lands: Vec<Landing>,
    /// The least, over the path's hits, of the distance to a border edge
    /// (an edge with no neighbour) over the path length to that hit: an
    /// angle, in radians, as seen from the light.
    margin: Float,
}

/// A beam splits (to `max_depth`) while a corner's path passes within this
/// many beam widths of an open mesh's border: a thin beam through the
/// border (light leaking out of a plate's open side) may lie between
/// corners that all agree.
const BORDER_REACH: Float = 2.0;

/// Roots traced in parallel before their sums are added to the image.
const ROOTS_PER_CHUNK: usize = 4096;

/// Beams near a border split to `max_depth - BORDER_SLACK` only: on the
/// plates, measured the same relMSE (2.45e-4 at depth 11) from 2.4x fewer
/// corners than splitting them to `max_depth`.
const BORDER_SLACK: u32 = 2;

/// Light-side splatting of every chain's caustic onto the diffuse points
/// the camera sees directly. Returns the image (the mean radiance per
/// pixel) and its counts.
pub fn splat_caustics(
    world: &World,
    chains: &[ChainType],
    options: &SplatOptions,
) -> (Film, SplatStats) {
    let start = std::time::Instant::now();
    let scene = world.scene;
    let cam = &scene.camera;
    let mut film = Film::new(cam.width, cam.height);
    let chains: Vec<ChainType> = chains.iter().filter(|c| !c.is_empty()).cloned().collect();
    let mut stats = SplatStats::default();
    if chains.is_empty() {
        return (film, stats);
    }
    let trie = Trie::new(&chains);
    // A lobe's roots behind it carry nothing.
    let roots: Vec<(usize, u32)> = (0..world.lights.len())
        .flat_map(|li| {
            scene
                .triangles
                .iter()
                .enumerate()
                .filter(move |(_, t)| {
                    scene.materials[t.material as usize].is_specular()
                        && (world.lights[li].normal.is_none()
                            || !world.lights[li].beam_flux(&t.p).is_black())
                })
                .map(move |(ti, _)| (li, ti as u32))
        })
        .collect();
    let all: Vec<u32> = (0..chains.len() as u32).collect();
    let adjacency = Adjacency::build(&scene.triangles);
    // Roots in chunks, so that the per-root sums held at once stay bounded.
    for chunk in roots.chunks(ROOTS_PER_CHUNK) {
        let results: Vec<(HashMap<u32, Rgb>, SplatStats)> = chunk
            .par_iter()
            .map(|&(li, ti)| {
                let mut ctx = Root {
                    world,
                    light: &world.lights[li],
                    trie: &trie,
                    options,
                    adjacency: &adjacency,
                    centroid: Vec3::zeros(),
                    out: HashMap::new(),
                    stats: SplatStats {
                        roots: 1,
                        ..SplatStats::default()
                    },
                };
                let p = scene.triangles[ti as usize].p;
                ctx.centroid = (p[0] + p[1] + p[2]) / 3.0;
                let corners = p.map(|x| ctx.trace(x));
                ctx.split(p, corners, 0, &all);
                (ctx.out, ctx.stats)
            })
            .collect();
        // Roots are added in their fixed order, one addition per pixel and
        // root: the sum depends neither on threads nor on the maps' order.
        for (out, s) in results {
            stats.roots += s.roots;
            stats.corners += s.corners;
            stats.beams += s.beams;
            stats.points += s.points;
            stats.partial += s.partial;
            stats.unresolved += s.unresolved;
            for (i, v) in out {
                film.pixels[i as usize] += v;
            }
        }
    }
    stats.seconds = start.elapsed().as_secs_f64();
    (film, stats)
}

/// The work of one root triangle.
struct Root<'a, 'w> {
    world: &'a World<'w>,
    light: &'a PointLight,
    trie: &'a Trie,
    options: &'a SplatOptions,
    adjacency: &'a Adjacency,
    /// The root's centroid: corners are traced a hair towards it, so that
    /// the corners on an open mesh's border still hit their root.
    centroid: Vec3,
    /// The root's sum per pixel (its memory bounded by the pixels it touches).
    out: HashMap<u32, Rgb>,
    stats: SplatStats,
}

/// What the corners of a beam say about one chain.
enum Beam {
    /// All three land on one smooth piece in front of the camera, and it
    /// sees at least one: their raster positions, their weights (zero
    /// where unseen), and whether some are unseen. Past a visibility edge
    /// the blend of the weights is the edge's sub-pixel estimate once the
    /// beam is at most `max_edge * PART_EDGE` wide.
    Seen([(Float, Float); 3], [Rgb; 3], bool),
    /// All three land on one piece unseen, or none lands.
    Dark,
    /// They disagree.
    Mixed,
}

impl Root<'_, '_> {
    /// Traces the chains from the light through `target` (on a specular
    /// triangle that must be the first thing the light sees that way).
    fn trace(&mut self, target: Vec3) -> Corner {
        self.stats.corners += 1;
        let mut out = Corner {
            lands: Vec::new(),
            margin: Float::INFINITY,
        };
        let from = self.light.position;
        let target = target + (self.centroid - target) * 1e-7;
        let d = target - from;
        let dist = d.norm();
        if dist <= 0.0 {
            return out;
        }
        let dir = d / dist;
        let Some(hit) = self.world.intersect(&Ray::new(from, dir)) else {
            return out;
        };
        if (hit.t - dist).abs() > 1e-6 * dist + 4.0 * self.world.eps {
            return out;
        }
        let path = (Rgb::ONE, 0.0, 0xcbf2_9ce4_8422_2325);
        self.walk(hit, dir, path, 0, &mut out);
        out
    }

    /// The distance from `hit` to the nearest border edge of its triangle
    /// (infinite where it has none).
    fn border_distance(&self, hit: &SurfaceHit) -> Float {
        let tri = &self.world.scene.triangles[hit.tri as usize];
        (0..3)
            .filter(|&e| self.adjacency.neighbour(hit.tri, e).is_none())
            .map(|e| {
                let (a, b) = (tri.p[(e + 1) % 3], tri.p[(e + 2) % 3]);
                let ab = b - a;
                let t = ((hit.p - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
                (hit.p - (a + ab * t)).norm()
            })
            .fold(Float::INFINITY, Float::min)
    }

    /// Follows trie node `node` from `hit`, reached along `dir` with Fresnel
    /// throughput `through`: the light tracer's interactions, with both
    /// branches of a dielectric weighted instead of chosen.
    fn walk(
        &self,
        hit: SurfaceHit,
        dir: Vec3,
        (through, length, signature): (Rgb, Float, u64),
        node: usize,
        out: &mut Corner,
    ) {
        let world = self.world;
        let fc = hit.facing(dir);
        let length = length + hit.t;
        out.margin = out
            .margin
            .min(self.border_distance(&hit) / length.max(1e-300));
        let mesh = world.scene.triangles[hit.tri as usize].mesh as u64;
        let signature =
            (signature ^ (2 * mesh + u64::from(fc.front))).wrapping_mul(0x100_0000_01b3);
        let material = world.material(&hit);
        if let Material::Diffuse { albedo } = material {
            let Some(chain) = self.trie.chain[node] else {
                return;
            };
            let cam = &world.scene.camera;
            let raster = cam.raster(hit.p);
            // Points off the image (with a margin for beams across its
            // border) count as unseen.
            let m = 1.0 + self.options.max_edge;
            let on_image = raster.is_some_and(|(x, y)| {
                x > -m && y > -m && x < cam.width as Float + m && y < cam.height as Float + m
            });
            let weight = on_image
                .then(|| transport::camera_weight(world, &hit.p, fc.ng, fc.ns, -fc.d))
                .flatten()
                .map(|w| through * *albedo * w);
            out.lands.push(Landing {
                chain,
                signature,
                raster,
                weight,
            });
            return;
        }
        for (k, next) in self.trie.next[node].iter().enumerate() {
            let Some(next) = *next else { continue };
            let kind = [Interaction::Reflect, Interaction::Refract][k];
            // Under total internal reflection the reflection carries all of it.
            let Some(b) = transport::scatter(material, &fc, kind, Carried::Flux) else {
                continue;
            };
            // Directions that cross the geometric surface the wrong way carry nothing.
            if b.blocked {
                continue;
            }
            let (d, f) = (b.dir, b.weight);
            let t = through * f;
            if t.is_black() {
                continue;
            }
            let ray = world.spawn(hit.p, hit.ng, d);
            if let Some(h) = world.intersect(&ray) {
                self.walk(h, d, (t, length, signature), next as usize, out);
            }
        }
    }

    /// Splats, or splits, the sub-triangle `p` of a root for the chains
    /// `active`, given its corners' landings.
    fn split(&mut self, p: [Vec3; 3], c: [Corner; 3], depth: u32, active: &[u32]) {
        let o = *self.options;
        let mut deeper = Vec::new();
        let mut dark = Vec::new();
        let border = depth + BORDER_SLACK < o.max_depth && self.near_border(&p, &c);
        if border {
            deeper.extend_from_slice(active);
        }
        for &chain in active.iter().filter(|_| !border) {
            match beam(&c, chain) {
                Beam::Seen(r, w, part) => {
                    let edge = o.max_edge * if part { PART_EDGE } else { 1.0 };
                    let wide = (0..3).any(|i| {
                        let (a, b) = (r[i], r[(i + 1) % 3]);
                        (a.0 - b.0).hypot(a.1 - b.1) > edge
                    });
                    if depth < o.min_depth || (wide && depth < o.max_depth) {
                        deeper.push(chain);
                    } else if wide {
                        // Still wide at the deepest level: a discontinuity the
                        // signature does not tell (two pieces of one mesh).
                        self.splat_corners(&p, &c, chain);
                    } else {
                        self.stats.partial += u64::from(part);
                        self.splat_beam(&p, r, &w);
                    }
                }
                Beam::Dark if depth < o.min_depth => deeper.push(chain),
                Beam::Dark if depth < o.max_depth && self.seen_wide(&p) => deeper.push(chain),
                Beam::Dark => dark.push(chain),
                Beam::Mixed if depth < o.max_depth => deeper.push(chain),
                Beam::Mixed => self.splat_corners(&p, &c, chain),
            }
        }
        if deeper.is_empty() {
            return;
        }
        // The corners are traced for every chain anyway: a chain dark at all
        // three corners follows the others down, since a thin beam of it
        // (light past the edge of an occluder) may lie between them.
        deeper.extend(dark);
        deeper.sort_unstable();
        let m = [
            0.5 * (p[0] + p[1]),
            0.5 * (p[1] + p[2]),
            0.5 * (p[2] + p[0]),
        ];
        let [c0, c1, c2] = c;
        let [m01, m12, m20] = m.map(|x| self.trace(x));
        self.split(
            [p[0], m[0], m[2]],
            [c0, m01.clone(), m20.clone()],
            depth + 1,
            &deeper,
        );
        self.split(
            [m[0], p[1], m[1]],
            [m01.clone(), c1, m12.clone()],
            depth + 1,
            &deeper,
        );
        self.split(
            [m[2], m[1], p[2]],
            [m20.clone(), m12.clone(), c2],
            depth + 1,
            &deeper,
        );
        self.split([m[0], m[1], m[2]], [m01, m12, m20], depth + 1, &deeper);
    }

    /// True when a corner's path passes within [`BORDER_REACH`] beam widths
    /// (as seen from the light) of an open mesh's border.
    fn near_border(&self, p: &[Vec3; 3], c: &[Corner; 3]) -> bool {
        let margin = c.iter().map(|x| x.margin).fold(Float::INFINITY, Float::min);
        if margin.is_infinite() {
            return false;
        }
        let o = self.light.position;
        let near = p
            .iter()
            .map(|x| (x - o).norm())
            .fold(Float::INFINITY, Float::min);
        let width = (0..3)
            .map(|i| (p[i] - p[(i + 1) % 3]).norm())
            .fold(0.0, Float::max);
        margin < BORDER_REACH * width / near.max(1e-300)
    }

    /// True when the camera's image of the sub-triangle `p` itself (not of
    /// its landings) is wider than `dark_edge` pixels: light may still pass
    /// between its corners (past the edge of an occluder) unseen by them.
    fn seen_wide(&self, p: &[Vec3; 3]) -> bool {
        let cam = &self.world.scene.camera;
        let [Some(r0), Some(r1), Some(r2)] = p.map(|x| cam.raster(x)) else {
            return false;
        };
        let r = [r0, r1, r2];
        (0..3).any(|i| {
            let (a, b) = (r[i], r[(i + 1) % 3]);
            (a.0 - b.0).hypot(a.1 - b.1) > self.options.dark_edge
        })
    }

    /// The flux the light sends through the sub-triangle `p`: `I * Omega`.
    fn flux(&self, p: &[Vec3; 3]) -> Rgb {
        self.light.beam_flux(p)
    }

    /// Spreads a seen beam over the pixels its landing triangle covers.
    fn splat_beam(&mut self, p: &[Vec3; 3], tri: [(Float, Float); 3], w: &[Rgb; 3]) {
        self.stats.beams += 1;
        let value = self.flux(p) * (w[0] + w[1] + w[2]) * (1.0 / 3.0);
        if value.is_black() {
            return;
        }
        let cam = &self.world.scene.camera;
        coverage(tri, cam.width, cam.height, &mut |i, f| {
            *self.out.entry(i).or_default() += value * f;
        });
    }

    /// A third of a sub-triangle's flux at each corner that lands seen.
    fn splat_corners(&mut self, p: &[Vec3; 3], c: &[Corner; 3], chain: u32) {
        self.stats.unresolved += 1;
        let flux = self.flux(p) * (1.0 / 3.0);
        let cam = &self.world.scene.camera;
        for l in c
            .iter()
            .filter_map(|v| v.lands.iter().find(|l| l.chain == chain))
        {
            let (Some(w), Some((x, y))) = (l.weight, l.raster) else {
                continue;
            };
            self.stats.points += 1;
            if x >= 0.0 && y >= 0.0 && x < cam.width as Float && y < cam.height as Float {
                *self.out.entry(y as u32 * cam.width + x as u32).or_default() += flux * w;
            }
        }
    }
}

/// The share of `max_edge` below which a beam that the camera sees in part
/// is blended rather than split.
const PART_EDGE: Float = 0.125;

/// What the corners `c` say about `chain`.
fn beam(c: &[Corner; 3], chain: u32) -> Beam {
    let l = c
        .each_ref()
        .map(|v| v.lands.iter().find(|l| l.chain == chain).copied());
    match l {
        [None, None, None] => Beam::Dark,
        [Some(a), Some(b), Some(d)] if a.signature == b.signature && a.signature == d.signature => {
            let l = [a, b, d];
            if l.iter().all(|x| x.weight.is_none()) {
                Beam::Dark
            } else if let [Some(ra), Some(rb), Some(rd)] = l.map(|x| x.raster) {
                let w = l.map(|x| x.weight);
                let part = w.iter().any(|x| x.is_none());
                Beam::Seen([ra, rb, rd], w.map(|x| x.unwrap_or(Rgb::ZERO)), part)
            } else {
                Beam::Mixed
            }
        }
        _ => Beam::Mixed,
    }
}

/// Calls `f(pixel, fraction)` for each pixel of a `w x h` raster that the
/// triangle `t` (raster coordinates) covers, with the fraction of the
/// triangle's area inside it. A triangle of no area goes a third to the
/// pixel of each corner.
pub fn coverage(t: [(Float, Float); 3], w: u32, h: u32, f: &mut dyn FnMut(u32, Float)) {
    let (wf, hf) = (w as Float, h as Float);
    let inside = |(x, y): (Float, Float)| x >= 0.0 && y >= 0.0 && x < wf && y < hf;
    let index = |(x, y): (Float, Float)| y as u32 * w + x as u32;
    let (x0, x1) = (
        t[0].0.min(t[1].0).min(t[2].0),
        t[0].0.max(t[1].0).max(t[2].0),
    );
    let (y0, y1) = (
        t[0].1.min(t[1].1).min(t[2].1),
        t[0].1.max(t[1].1).max(t[2].1),
    );
    if x1 < 0.0 || y1 < 0.0 || x0 >= wf || y0 >= hf {
        return;
    }
    let (i0, i1) = (x0.floor().max(0.0), x1.floor().min(wf - 1.0));
    let (j0, j1) = (y0.floor().max(0.0), y1.floor().min(hf - 1.0));
    if x0.floor() == x1.floor() && y0.floor() == y1.floor() {
        if inside(t[0]) {
            f(index(t[0]), 1.0);
        }
        return;
    }
    let area =
        0.5 * ((t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1)).abs();
    // Below this the clipped areas are rounding noise (in pixels squared).
    if area <= 1e-12 * (1.0 + (x1 - x0) * (y1 - y0)) {
        for c in t.into_iter().filter(|&c| inside(c)) {
            f(index(c), 1.0 / 3.0);
        }
        return;
    }
    let mut j = j0;
    while j <= j1 {
        let mut i = i0;
        while i <= i1 {
            let a = clipped_area(&t, (i, j));
            if a > 0.0 {
                f(j as u32 * w + i as u32, a / area);
            }
            i += 1.0;
        }
        j += 1.0;
    }
}

/// The area of triangle `t` inside the unit square with corner `(i, j)`
/// (Sutherland-Hodgman clipping against its four sides, then the shoelace
/// formula).
fn clipped_area(t: &[(Float, Float); 3], (i, j): (Float, Float)) -> Float {
    let mut poly: Vec<(Float, Float)> = t.to_vec();
    // Each side as (axis, bound, keep the side above the bound).
    for (axis, bound, above) in [
        (0, i, true),
        (0, i + 1.0, false),
        (1, j, true),
        (1, j + 1.0, false),
    ] {
        let coord = |p: &(Float, Float)| if axis == 0 { p.0 } else { p.1 };
        let keep = |p: &(Float, Float)| (coord(p) >= bound) == above || coord(p) == bound;
        let mut next = Vec::with_capacity(poly.len() + 2);
        for k in 0..poly.len() {
            let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
            if keep(&a) {
                next.push(a);
            }
            if keep(&a) != keep(&b) {
                let s = (bound - coord(&a)) / (coord(&b) - coord(&a));
                next.push((a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1)));
            }
        }
        poly = next;
        if poly.len() < 3 {
            return 0.0;
        }
    }
    let n = poly.len();
    0.5 * (0..n)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<Float>()
        .abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::light::solid_angle;

    /// The solid angle of one face of a cube seen from its centre is 4 pi / 6;
    /// its two halves (triangles) sum to it.
    #[test]
    fn solid_angle_of_a_cube_face() {
        let o = Vec3::zeros();
        let (a, b, c, d) = (
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        );
        let s = solid_angle(o, &[a, b, c]) + solid_angle(o, &[a, c, d]);
        assert!((s - 4.0 * std::f64::consts::PI / 6.0).abs() < 1e-12, "{s}");
    }

    /// Coverage fractions sum to the share of the triangle inside the image
    /// and match each pixel's area computed by brute-force point counting.
    #[test]
    fn coverage_matches_point_counting() {
        let mut rng = crate::math::Pcg32::new(7, 3);
        for _ in 0..50 {
            let t: [(Float, Float); 3] =
                std::array::from_fn(|_| (rng.uniform() * 6.0 - 1.0, rng.uniform() * 6.0 - 1.0));
            let (w, h) = (4u32, 4u32);
            let mut got = [0.0; 16];
            coverage(t, w, h, &mut |i, f| got[i as usize] += f);
            let area = 0.5
                * ((t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1))
                    .abs();
            if area < 1e-3 {
                continue;
            }
            // Point counting on a fine grid.
            let n = 400;
            let mut want = [0.0; 16];
            let cross = |p: (Float, Float), q: (Float, Float), r: (Float, Float)| {
                (q.0 - p.0) * (r.1 - p.1) - (r.0 - p.0) * (q.1 - p.1)
            };
            for a in 0..n {
                for b in 0..n {
                    let x = (a as Float + 0.5) / n as Float * 4.0;
                    let y = (b as Float + 0.5) / n as Float * 4.0;
                    let s = [
                        cross(t[0], t[1], (x, y)),
                        cross(t[1], t[2], (x, y)),
                        cross(t[2], t[0], (x, y)),
                    ];
                    if s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0) {
                        want[(y as usize) * 4 + x as usize] += (4.0 / n as Float).powi(2) / area;
                    }
                }
            }
            for k in 0..16 {
                assert!(
                    (got[k] - want[k]).abs() < 0.02 + 0.02 * want[k],
                    "pixel {k}: {} vs {} for {t:?}",
                    got[k],
                    want[k]
                );
            }
        }
    }

    /// A triangle inside one pixel puts all of itself there; a degenerate one
    /// a third at each corner's pixel.
    #[test]
    fn coverage_of_small_and_flat_triangles() {
        let mut got = [0.0; 9];
        coverage([(1.1, 1.1), (1.5, 1.2), (1.3, 1.8)], 3, 3, &mut |i, f| {
            got[i as usize] += f
        });
        assert_eq!(got[4], 1.0);
        let mut got = [0.0; 9];
        coverage([(0.5, 0.5), (1.5, 1.5), (2.5, 2.5)], 3, 3, &mut |i, f| {
            got[i as usize] += f
        });
        for k in [0, 4, 8] {
            assert!((got[k] - 1.0 / 3.0).abs() < 1e-12);
        }
    }

    #[test]
    fn trie_shares_prefixes() {
        let chains: Vec<ChainType> = ["T", "TT", "TRT", "R"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
        let t = Trie::new(&chains);
        // root, T, TT, TR, TRT, R
        assert_eq!(t.next.len(), 6);
        let tn = t.next[0][1].unwrap() as usize;
        assert_eq!(t.chain[tn], Some(0));
        assert_eq!(t.chain[t.next[tn][1].unwrap() as usize], Some(1));
        assert_eq!(t.chain[t.next[0][0].unwrap() as usize], Some(3));
    }
}
