//! The caustic photon map: where light that left the lights through
//! specular vertices first lands on a diffuse surface, for the indirect
//! light of the points the camera sees only behind its own specular
//! bounces (`L S+ D (S|D)* D S+ E`: a caustic that lands, reflects on
//! diffusely, and is seen through glass or water), and of the points seen
//! directly where a pilot finds it less noisy than the light tracer's
//! landings ([`super::indirect::ReflectedBy::Map`]).
//!
//! No other estimator of the render carries the first class: the light
//! tracer connects its later landings to the camera only where the camera
//! sees them directly, and the camera's paths meet a point light, and a
//! small emitter behind water, never or hardly ever. Here each camera path from
//! such a point adds, at each later diffuse vertex `x_k` it reaches, the
//! radiance reflected there from the map (Jensen 1996, "Global
//! illumination using photon maps", eq. 6, with the `k` nearest photons):
//!
//! `L_c(x_k -> w_o) = (1/pi) * sum_{i < k-1} albedo_i Phi_i (|w_i.n_s| / |w_i.n_g|) / (pi r_k^2)`
//!
//! over the photons on the same side of the surface (geometric normals
//! within [`NORMAL_COS`]) whose path, with the camera path's vertices to
//! `x_k`, stays within the scene's depth; `r_k` is the distance of the
//! `k`-th (at most [`RADIUS`] of the scene's diagonal), and the farthest is
//! left out of the sum, which makes the estimate unbiased for a uniform
//! density of photons of equal power. `Phi_i` is flux (W); the sum is
//! irradiance (W m^-2), the result radiance (W m^-2 sr^-1). The ratio of
//! cosines is the adjoint's shading-normal correction (Veach 1996), as the
//! light tracer's landings carry it. The estimate blurs the caustic over
//! `r_k`; a diffuse bounce lies between it and the camera, and it
//! converges as the photons grow, `r_k` shrinking as `1/sqrt(photons)`.
//!
//! Photons are traced as the light tracer traces them ([`super::reference`],
//! aimed at the specular objects, seeded batches), so the map, and the
//! image, are the same for any thread count and part; every part builds
//! the whole map.

use rayon::prelude::*;

use crate::math::{Float, Rgb, Vec3};
use crate::scene::Interaction;

use super::camera_paths::DiffusePoint;
use super::reference::{self, ReferenceOptions};
use super::world::World;

/// The photons of the density estimate ([`CausticMap::radiance`]; tuned on
/// the shipped pool: see BENCHMARKS.md).
pub const NEAREST: usize = 32;

/// The largest search radius, as a share of the scene's bounding diagonal.
pub const RADIUS: Float = 0.05;

/// The least cosine between a photon's geometric normal and the query's
/// for the photon to count (the same side of the same surface).
pub const NORMAL_COS: Float = 0.5;

/// The map's photons, shared by the lights. The map resolves the scene,
/// not the image, so its size does not follow the resolution or the light
/// tracer's photons (on the pool at 64 x 64 a map of 2^16 photons was 1.1%
/// dark against Mitsuba, one of 2^20 0.1%: the nearest photons of a sparse
/// map reach past the floor's edges); about a second's trace on two cores.
pub const PHOTONS: u64 = 1 << 20;

/// Whether the render of `options` needs a caustic map, and if so its
/// photons per light ([`PHOTONS`] over the lights, at least a batch),
/// seed and path length: where its camera paths
/// bounce specularly before a diffuse point and trace indirect light
/// there, the scene has specular objects and caustics, and no map is given.
pub(crate) fn wanted(world: &World, options: &super::RenderOptions) -> Option<(u64, u64, u32)> {
    let i = options.indirect.as_ref()?;
    let scene = world.scene;
    let specular = scene.has_specular();
    let caustics = options
        .caustics
        .as_ref()
        .is_some_and(|c| !c.chains.is_empty());
    let needed = options.caustic_map.is_none()
        && (options.path.max_depth > 0
            || (i.diffuse != super::indirect::DiffuseBy::Photons
                && i.reflected != super::indirect::ReflectedBy::Photons))
        && i.paths > 0
        && i.photons > 0
        && i.max_vertices >= 3
        && specular
        && caustics
        && !scene.lights.is_empty();
    let per_light = (PHOTONS / scene.lights.len().max(1) as u64).max(reference::BATCH);
    needed.then_some((per_light, i.seed ^ 0x00ca_0571_c3a9, i.max_vertices))
}

/// Batches traced between checks of the stop flag.
const ROUND: usize = 32;

/// One stored landing.
#[derive(Clone, Copy, Debug)]
struct Photon {
    /// Where it landed.
    p: Vec3,
    /// The geometric normal on the side it arrived from.
    n: Vec3,
    /// Flux times the albedo and the shading-normal correction (W); on a
    /// glossy surface, the flux over `|w_i.n_g|`.
    power: Rgb,
    /// Specular vertices on its way from the light.
    specular: u32,
    /// The unit direction back towards the light (for a glossy lobe).
    wi: Vec3,
    /// Whether it landed on a glossy surface.
    glossy: bool,
}

/// A balanced k-d tree of caustic landings (implicit: the node of the
/// range `[lo, hi)` is its middle photon, split on `axes[mid]`).
///
/// Written here: the k-d tree crates index points alone, and this query
/// filters by normal and path length as it searches.
#[derive(Debug)]
pub struct CausticMap {
    photons: Vec<Photon>,
    axes: Vec<u8>,
    /// The largest search radius, squared.
    max_r2: Float,
}

impl CausticMap {
    /// Traces `photons` photons per light (seeded by `seed`, paths of at
    /// most `max_vertices` scattering vertices) and keeps their first
    /// diffuse landings after one or more specular vertices; `None` when
    /// none land.
    pub fn build(world: &World, photons: u64, seed: u64, max_vertices: u32) -> Option<Self> {
        Self::build_until(world, photons, seed, max_vertices, &|| false)
    }

    /// [`CausticMap::build`] that gives up (`None`) once `stop` says so,
    /// checked between rounds of batches (Ctrl-C during the setup: the
    /// render that asked for it is then not drawn).
    pub fn build_until(
        world: &World,
        photons: u64,
        seed: u64,
        max_vertices: u32,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> Option<Self> {
        let options = ReferenceOptions {
            photons,
            seed,
            // (No chain splatted: aimed at the specular objects.)
            chains: Some(Vec::new()),
            // A landing needs one camera-path vertex after it and another
            // before; the photon's own specular vertices come before it.
            max_depth: max_vertices.saturating_sub(2),
            ..Default::default()
        };
        let batches = photons.div_ceil(reference::BATCH).max(1);
        let aims = super::light_paths::Aims::of(world, true);
        let mut per_batch: Vec<Vec<Photon>> = Vec::with_capacity(batches as usize);
        for first in (0..batches).step_by(ROUND) {
            if stop() {
                return None;
            }
            let round: Vec<Vec<Photon>> = (first..batches.min(first + ROUND as u64))
                .into_par_iter()
                .map(|b| {
                    let mut out = Vec::new();
                    let mut land = |h: Option<&[Interaction]>,
                                    p: &Vec3,
                                    ng: Vec3,
                                    ns: Vec3,
                                    wi: Vec3,
                                    w: Rgb,
                                    glossy: bool| {
                        let Some(h) = h.filter(|h| !h.is_empty()) else {
                            return;
                        };
                        let (cs, cg) = (wi.dot(&ns).abs(), wi.dot(&ng).abs());
                        if cg <= 0.0 || !w.is_finite() || w.is_black() {
                            return;
                        }
                        // (A glossy lobe's cosine is its own: `eval` has it.)
                        let power = if glossy {
                            w * (1.0 / cg)
                        } else {
                            w * (cs / cg)
                        };
                        out.push(Photon {
                            p: *p,
                            n: ng,
                            power,
                            specular: h.len() as u32,
                            wi,
                            glossy,
                        });
                    };
                    super::light_paths::trace_lights(world, &options, &aims, batches, b, &mut land);
                    out
                })
                .collect();
            per_batch.extend(round);
        }
        let mut photons: Vec<Photon> = per_batch.into_iter().flatten().collect();
        if photons.is_empty() {
            return None;
        }
        let mut axes = vec![0u8; photons.len()];
        build_tree(&mut photons, &mut axes);
        let r = RADIUS * world.scene.bounds().diagonal();
        Some(CausticMap {
            photons,
            axes,
            max_r2: r * r,
        })
    }

    /// Photons stored.
    pub fn len(&self) -> usize {
        self.photons.len()
    }

    /// True when no photon is stored (never, for a built map).
    pub fn is_empty(&self) -> bool {
        self.photons.is_empty()
    }

    /// The caustic radiance `dp` reflects towards `dp.wo` (the module's
    /// equation), from photons of at most `specular` specular vertices.
    pub fn radiance(&self, world: &World, dp: &DiffusePoint, specular: u32) -> Rgb {
        // A glossy point reflects each photon by its lobe.
        let lobe = if dp.glossy {
            match super::glossy::lobe_at(world, dp) {
                Some(l) => Some(l),
                None => return Rgb::ZERO,
            }
        } else {
            None
        };
        // (A lobe that transmits takes the photons of the other side too.)
        let both = matches!(
            world.material(&dp.hit),
            crate::scene::Material::RoughDielectric { .. }
        );
        let mut q = Query {
            x: dp.hit.p,
            n: dp.ng,
            glossy: dp.glossy,
            both,
            specular,
            found: [(0.0, 0); NEAREST],
            len: 0,
            bound: self.max_r2,
        };
        self.search(0, self.photons.len(), &mut q);
        if q.len == 0 {
            return Rgb::ZERO;
        }
        // Fewer than `NEAREST` within the largest radius: all of them over
        // its disc; else all but the farthest over the farthest's.
        let (used, r2) = if q.len < NEAREST {
            (q.len, self.max_r2)
        } else {
            (NEAREST - 1, q.found[NEAREST - 1].0)
        };
        if r2 <= 0.0 {
            return Rgb::ZERO;
        }
        let disc = 1.0 / (std::f64::consts::PI * r2);
        if let Some((lobe, frame)) = lobe {
            let wo = frame.to_local(dp.wo);
            let sum = q.found[..used].iter().fold(Rgb::ZERO, |s, &(_, i)| {
                let ph = &self.photons[i as usize];
                s + crate::transport::glossy::eval(&lobe, wo, frame.to_local(ph.wi)) * ph.power
            });
            return sum * disc;
        }
        let sum = q.found[..used]
            .iter()
            .fold(Rgb::ZERO, |s, &(_, i)| s + self.photons[i as usize].power);
        sum * (disc * std::f64::consts::FRAC_1_PI)
    }

    /// The nearest photons of `q` in the node of `[lo, hi)` and below.
    fn search(&self, lo: usize, hi: usize, q: &mut Query) {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        let ph = &self.photons[mid];
        let axis = self.axes[mid] as usize;
        let d = q.x[axis] - ph.p[axis];
        let (near, far) = if d < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(near.0, near.1, q);
        let r2 = (ph.p - q.x).norm_squared();
        let side = if q.both {
            ph.n.dot(&q.n).abs()
        } else {
            ph.n.dot(&q.n)
        };
        if r2 < q.bound && ph.specular <= q.specular && ph.glossy == q.glossy && side >= NORMAL_COS
        {
            q.insert(r2, mid as u32);
        }
        if d * d < q.bound {
            self.search(far.0, far.1, q);
        }
    }
}

/// A search in progress: the nearest photons found, by distance.
struct Query {
    x: Vec3,
    n: Vec3,
    /// Whether the query is at a glossy point (and takes glossy photons).
    glossy: bool,
    /// Whether photons of either side count.
    both: bool,
    specular: u32,
    /// `(distance^2, photon)`, ascending, the first `len` valid.
    found: [(Float, u32); NEAREST],
    len: usize,
    /// The distance^2 a photon must beat: the farthest found once
    /// `NEAREST` are, else the largest radius's.
    bound: Float,
}

impl Query {
    fn insert(&mut self, r2: Float, i: u32) {
        let mut j = self.len.min(NEAREST - 1);
        if self.len < NEAREST {
            self.len += 1;
        }
        while j > 0 && self.found[j - 1].0 > r2 {
            self.found[j] = self.found[j - 1];
            j -= 1;
        }
        self.found[j] = (r2, i);
        if self.len == NEAREST {
            self.bound = self.found[NEAREST - 1].0;
        }
    }
}

/// Orders `photons` as an implicit balanced k-d tree: each range's middle
/// photon splits it on the axis of its largest extent.
fn build_tree(photons: &mut [Photon], axes: &mut [u8]) {
    if photons.len() <= 1 {
        return;
    }
    let (lo, hi) = photons.iter().fold(
        (
            Vec3::repeat(Float::INFINITY),
            Vec3::repeat(Float::NEG_INFINITY),
        ),
        |(lo, hi), ph| (lo.inf(&ph.p), hi.sup(&ph.p)),
    );
    let axis = (hi - lo).imax();
    let mid = photons.len() / 2;
    photons.select_nth_unstable_by(mid, |a, b| a.p[axis].total_cmp(&b.p[axis]));
    axes[mid] = axis as u8;
    let (left, right) = photons.split_at_mut(mid);
    let (al, ar) = axes.split_at_mut(mid);
    build_tree(left, al);
    build_tree(&mut right[1..], &mut ar[1..]);
}
