//! Hybrid tuples: photon-traced tuples together with path cuts (the talk,
//! "Admissible tuple finding": photon tracing may miss tuples, path cuts
//! never do but are slow). Two modes ([`HybridMode`]):
//!
//! - **Union**: every tuple found by photons or admitted by path cuts, once.
//!   A tuple a photon reached carries that photon's barycentrics as Newton's
//!   start; the others are solved from the solver's seed grid, as path-cut
//!   tuples always are. The solved set contains both finders' solved sets.
//! - **Seeded**: exactly the path-cut tuples; those a photon also reached
//!   come first and carry its barycentrics as Newton's start ("a good
//!   initial path for Newton-Raphson"), the rest follow with none. Photon
//!   tuples that path cuts prove empty are dropped.
//!
//! Path cuts are conservative, so a photon tuple they cut holds no path at
//! the shading point (a photon landed nearby, not at it); the union keeps
//! such tuples anyway, to be the plain union of the two finders.

use crate::math::{Float, Vec3};
use crate::scene::ChainType;

use super::path_cuts::{PathCutStats, PathCuts};
use super::photons::{PhotonStats, PhotonTuples};

/// How photon tuples and path-cut tuples are combined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum HybridMode {
    /// The union of both finders' tuples.
    #[default]
    Union,
    /// The path-cut tuples, seeded and ordered by the photons.
    Seeded,
}

/// A callback receiving a tuple and, when a photon reached it, Newton's
/// start (barycentrics per vertex, light side first).
pub type HybridVisitor<'a> = dyn FnMut(&[u32], Option<&[[Float; 2]]>) + 'a;

/// Counts of hybrid tuple finding, summed over shading points.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct HybridStats {
    /// Queries: one per (shading point, light, chain).
    pub queries: u64,
    /// Distinct tuples found by photons.
    pub photon_tuples: u64,
    /// Tuples admitted by path cuts.
    pub path_cut_tuples: u64,
    /// Tuples found by both (each is handed out once).
    pub shared: u64,
    /// Photon tuples that path cuts cut (no path at the shading point).
    pub photon_only: u64,
    /// Tuples handed out with a photon's start.
    pub seeded: u64,
    /// Tuples handed out.
    pub handed_out: u64,
}

impl HybridStats {
    /// Adds `o` into `self`.
    pub fn merge(&mut self, o: &HybridStats) {
        self.queries += o.queries;
        self.photon_tuples += o.photon_tuples;
        self.path_cut_tuples += o.path_cut_tuples;
        self.shared += o.shared;
        self.photon_only += o.photon_only;
        self.seeded += o.seeded;
        self.handed_out += o.handed_out;
    }
}

/// The counters one hybrid query updates: its own and those of the two
/// finders it runs.
pub struct HybridCounters<'a> {
    /// The hybrid's own counts.
    pub hybrid: &'a mut HybridStats,
    /// Photon gathering.
    pub photons: &'a mut PhotonStats,
    /// The path-cuts traversal.
    pub path_cuts: &'a mut PathCutStats,
}

/// The hybrid finder over a scene's photon tuples and path cuts.
pub struct HybridTuples<'a> {
    photons: &'a PhotonTuples,
    cuts: PathCuts<'a>,
    /// How the two finders are combined.
    pub mode: HybridMode,
}

/// The distinct photon tuples of one gather, sorted by tuple: flat ids (`k`
/// per tuple) and starts (one or two chunks of `k` per tuple, tuple `i`'s at
/// `ends[i - 1]..ends[i]`).
struct Gathered {
    k: usize,
    ids: Vec<u32>,
    starts: Vec<[Float; 2]>,
    ends: Vec<usize>,
}

impl Gathered {
    fn len(&self) -> usize {
        self.ids.len() / self.k.max(1)
    }

    fn tuple(&self, i: usize) -> &[u32] {
        &self.ids[i * self.k..(i + 1) * self.k]
    }

    fn start(&self, i: usize) -> &[[Float; 2]] {
        let from = if i == 0 { 0 } else { self.ends[i - 1] };
        &self.starts[from..self.ends[i]]
    }

    /// The index of `t`, by binary search.
    fn find(&self, t: &[u32]) -> Option<usize> {
        let (mut lo, mut hi) = (0, self.len());
        while lo < hi {
            let mid = (lo + hi) / 2;
            match self.tuple(mid).cmp(t) {
                std::cmp::Ordering::Less => lo = mid + 1,
                std::cmp::Ordering::Greater => hi = mid,
                std::cmp::Ordering::Equal => return Some(mid),
            }
        }
        None
    }
}

impl<'a> HybridTuples<'a> {
    /// A finder over `photons` (traced for the scene) and `cuts`.
    pub fn new(photons: &'a PhotonTuples, cuts: PathCuts<'a>, mode: HybridMode) -> Self {
        HybridTuples {
            photons,
            cuts,
            mode,
        }
    }

    /// Calls `f` once per tuple of `chain` from light number `light` (at
    /// `light_pos`) to the shading point `x`, in a fixed order: in union
    /// mode the photon tuples (sorted) and then the other path-cut tuples
    /// (in traversal order); in seeded mode the seeded path-cut tuples and
    /// then the others, each in traversal order.
    pub fn for_each(
        &self,
        light: u32,
        light_pos: Vec3,
        chain: &ChainType,
        x: Vec3,
        counters: HybridCounters<'_>,
        f: &mut HybridVisitor<'_>,
    ) {
        let HybridCounters {
            hybrid,
            photons,
            path_cuts,
        } = counters;
        hybrid.queries += 1;
        let found = self.gather(light, chain, x, photons);
        let mut cut_ids: Vec<u32> = Vec::new();
        let k = chain.len();
        self.cuts.for_each(
            chain,
            light_pos,
            &crate::interval::Region::Point(x),
            path_cuts,
            &mut |ids| cut_ids.extend_from_slice(ids),
        );
        let cut: Vec<&[u32]> = if k == 0 {
            Vec::new()
        } else {
            cut_ids.chunks(k).collect()
        };
        let matched: Vec<Option<usize>> = cut.iter().map(|t| found.find(t)).collect();
        let shared = matched.iter().flatten().count() as u64;
        hybrid.photon_tuples += found.len() as u64;
        hybrid.path_cut_tuples += cut.len() as u64;
        hybrid.shared += shared;
        hybrid.photon_only += found.len() as u64 - shared;
        match self.mode {
            HybridMode::Union => {
                for i in 0..found.len() {
                    f(found.tuple(i), Some(found.start(i)));
                }
                for (t, m) in cut.iter().zip(&matched) {
                    if m.is_none() {
                        f(t, None);
                    }
                }
                hybrid.seeded += found.len() as u64;
                hybrid.handed_out += (found.len() + cut.len()) as u64 - shared;
            }
            HybridMode::Seeded => {
                for (t, m) in cut.iter().zip(&matched) {
                    if let Some(i) = m {
                        f(t, Some(found.start(*i)));
                    }
                }
                for (t, m) in cut.iter().zip(&matched) {
                    if m.is_none() {
                        f(t, None);
                    }
                }
                hybrid.seeded += shared;
                hybrid.handed_out += cut.len() as u64;
            }
        }
    }

    /// The distinct photon tuples near `x`, sorted, each with the starts
    /// that [`PhotonTuples::for_each`] handed out for it (its first photon's,
    /// and a second for a fold's other sheet where it has one).
    fn gather(&self, light: u32, chain: &ChainType, x: Vec3, stats: &mut PhotonStats) -> Gathered {
        let k = chain.len();
        let mut raw: Vec<(Vec<u32>, Vec<[Float; 2]>)> = Vec::new();
        self.photons
            .for_each(light, chain, x, stats, &mut |ids, uv| {
                raw.push((ids.to_vec(), uv.to_vec()))
            });
        // One group per (light, chain) hands out sorted, distinct tuples; a
        // stable sort and de-duplication keeps that true for repeated chains.
        raw.sort_by(|a, b| a.0.cmp(&b.0));
        raw.dedup_by(|a, b| a.0 == b.0);
        let mut g = Gathered {
            k,
            ids: Vec::with_capacity(raw.len() * k),
            starts: Vec::with_capacity(raw.len() * k),
            ends: Vec::with_capacity(raw.len()),
        };
        for (ids, uv) in raw {
            g.ids.extend_from_slice(&ids);
            g.starts.extend_from_slice(&uv);
            g.ends.push(g.starts.len());
        }
        g
    }
}
