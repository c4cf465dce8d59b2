//! The corners the roots share: a mesh vertex is a corner of every root
//! triangle around it, and its trace from the light is one path whichever
//! of them it starts on, so it is traced once.
//!
//! A vertex is shared by the roots whose three edges all have a neighbour
//! (so the first hit's distance to a border edge is infinite from each)
//! and that agree on its position, vertex normal, material and smooth
//! patch, per light: past the first hit their paths are the same path.
//! The root of least index among them traces it, its own 1e-7 nudge
//! towards its centroid taken (see [`super::beam::Tracer::trace`]), for
//! the whole scene, so that every part of a render (`--part`) takes the
//! same corner. Where that trace meets another triangle first (a fan's
//! neighbour, an occluder) each root traces the vertex itself, as before.
//! On the field's 40k slab the roots' 123k corner traces become 21k.

use std::collections::HashMap;
use std::sync::Arc;

use rayon::prelude::*;

use super::beam::Corner;
use super::{Ctx, SplatStats};

/// A slot of no shared corner.
const NONE: u32 = u32::MAX;

/// Per root, the slots of its three corners, and per slot the root that
/// traces it and the trace (where it was made and accepted).
pub(super) struct Shared {
    slots: Vec<[u32; 3]>,
    tracer: Vec<(u32, usize)>,
    corners: Vec<Option<Arc<Corner>>>,
}

/// What a shared vertex is keyed by: the light, the position and normal
/// (bits), the material and the smooth patch.
type Key = (usize, [u64; 3], [u64; 3], u32, u32);

impl Ctx<'_, '_> {
    /// The shared corners of the scene's roots, traced for the roots
    /// `ids` (on all threads; counted in `stats`).
    pub(super) fn share_corners(&self, ids: &[u32], stats: &mut SplatStats) -> Shared {
        let scene = self.world.scene;
        let mut keys: HashMap<Key, u32> = HashMap::new();
        let mut tracer = Vec::new();
        let slots: Vec<[u32; 3]> = (0..self.roots.len())
            .map(|r| {
                let (light, ti) = self.roots[r];
                let interior = (0..3).all(|e| self.tracer.adjacency.neighbour(ti, e).is_some());
                if !interior {
                    return [NONE; 3];
                }
                let t = &scene.triangles[ti as usize];
                std::array::from_fn(|k| {
                    let bits = |v: &crate::math::Vec3| [v.x, v.y, v.z].map(f64::to_bits);
                    let key = (
                        light,
                        bits(&t.p[k]),
                        bits(&t.n[k]),
                        t.material,
                        self.tracer.patches[ti as usize],
                    );
                    *keys.entry(key).or_insert_with(|| {
                        tracer.push((r as u32, k));
                        (tracer.len() - 1) as u32
                    })
                })
            })
            .collect();
        let mut needed = vec![false; tracer.len()];
        for &r in ids {
            for s in slots[r as usize].into_iter().filter(|&s| s != NONE) {
                needed[s as usize] = true;
            }
        }
        let traced: Vec<(Option<Arc<Corner>>, SplatStats)> = (0..tracer.len())
            .into_par_iter()
            .map(|s| {
                let mut st = SplatStats::default();
                let c = needed[s]
                    .then(|| self.trace_slot(&tracer, s, &mut st))
                    .flatten();
                (c, st)
            })
            .collect();
        let mut corners = Vec::with_capacity(traced.len());
        for (c, st) in traced {
            stats.add(&st);
            corners.push(c);
        }
        Shared {
            slots,
            tracer,
            corners,
        }
    }

    /// The trace of slot `s` by its root, `None` where that root's ray
    /// meets another triangle first.
    fn trace_slot(
        &self,
        tracer: &[(u32, usize)],
        s: usize,
        stats: &mut SplatStats,
    ) -> Option<Arc<Corner>> {
        let (root, k) = tracer[s];
        let ti = self.roots[root as usize].1;
        let x = self.world.scene.triangles[ti as usize].p[k];
        stats.corners += 1;
        let c = self
            .tracer
            .trace_accepted(self.light(root), ti, self.centroid(root), x);
        stats.segments += u64::from(c.as_ref().map_or(1, |c| c.rays));
        c.map(Arc::new)
    }

    /// The corner `k` of `root`: shared where it is, else traced by the
    /// root itself (a root of another part's traces its shared corner
    /// here, to the same result).
    pub(super) fn root_corner(
        &self,
        shared: &Shared,
        root: u32,
        k: usize,
        stats: &mut SplatStats,
    ) -> Arc<Corner> {
        let s = shared.slots[root as usize][k];
        let own = |stats: &mut SplatStats| {
            let ti = self.roots[root as usize].1;
            let x = self.world.scene.triangles[ti as usize].p[k];
            Arc::new(self.trace(root, x, stats))
        };
        if s == NONE {
            return own(stats);
        }
        let traced = match &shared.corners[s as usize] {
            Some(c) => Some(Arc::clone(c)),
            None if !self.part.owns(u64::from(root)) => {
                self.trace_slot(&shared.tracer, s as usize, stats)
            }
            None => None,
        };
        traced.unwrap_or_else(|| own(stats))
    }
}
