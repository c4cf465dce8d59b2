//! Path cuts (Wang, Hasan, Yan 2020; the talk, "[Stage 1] finding
//! admissible tuples"): start from the tuple of root nodes for a chain type
//! between the light and a shading point (or a box of shading points), cut
//! the tuple when a bound proves that no vertex of it can scatter between
//! its neighbours, and otherwise split the node with the largest box.
//! Tuples of single triangles that survive are admissible.
//!
//! Each specular vertex `i` is checked with its neighbours: the light (a
//! point) or vertex `i - 1`'s node box before it, the shading point (a point
//! or a box) or vertex `i + 1`'s node box after it, by
//! [`crate::interval::admissible_vertex`] in the chosen arithmetic
//! ([`Variant`]). A reflection may happen on either side of a surface (the
//! renderer treats specular surfaces as two-sided), so an R vertex is cut
//! only when both orientations of its normal box are cut.

use crate::interval::{CutReason, Region, Variant, Verdict, admissible_vertex};
use crate::math::{Aabb, Float, Vec3};
use crate::scene::{ChainType, Interaction, Triangle};

use super::hierarchy::SpecularHierarchy;

/// Counts of path-cuts traversals.
#[derive(Clone, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct PathCutStats {
    /// Node tuples examined.
    pub nodes_visited: u64,
    /// Tuples cut, by the check that cut them (sidedness, tir, half vector,
    /// normalization-free cost).
    pub cut_sidedness: u64,
    /// Cut because every direction is totally internally reflected.
    pub cut_tir: u64,
    /// Cut by the half-vector cost.
    pub cut_half_vector: u64,
    /// Cut by the normalization-free cost.
    pub cut_norm_free: u64,
    /// Triangle tuples cut by the critical cone of refraction on whole
    /// triangles ([`crate::interval::critical`]; specialised, combined and
    /// refined variants), after every other check passed.
    pub cut_critical: u64,
    /// Tuples cut at each split depth (sum of the node depths in the tuple).
    pub cut_per_depth: Vec<u64>,
    /// Admissible triangle tuples handed out.
    pub admissible: u64,
    /// Tuples of triangle pieces checked by the barycentric refinement
    /// ([`Variant::Refined`]).
    pub refine_checks: u64,
    /// Triangle tuples that passed every check on whole triangles but were
    /// cut by the refinement (no tuple of pieces survived).
    pub cut_refined: u64,
    /// Tuples of triangle pieces in the refinement cut by the critical cone
    /// after every other check passed.
    pub refine_cut_critical: u64,
    /// Triangle tuples re-tested at an exact point after a per-tile
    /// traversal ([`super::tile`]).
    pub retested: u64,
}

impl PathCutStats {
    /// Adds `o` into `self`.
    pub fn merge(&mut self, o: &PathCutStats) {
        self.nodes_visited += o.nodes_visited;
        self.cut_sidedness += o.cut_sidedness;
        self.cut_tir += o.cut_tir;
        self.cut_half_vector += o.cut_half_vector;
        self.cut_norm_free += o.cut_norm_free;
        self.admissible += o.admissible;
        self.refine_checks += o.refine_checks;
        self.cut_refined += o.cut_refined;
        self.cut_critical += o.cut_critical;
        self.refine_cut_critical += o.refine_cut_critical;
        self.retested += o.retested;
        if self.cut_per_depth.len() < o.cut_per_depth.len() {
            self.cut_per_depth.resize(o.cut_per_depth.len(), 0);
        }
        for (a, b) in self.cut_per_depth.iter_mut().zip(&o.cut_per_depth) {
            *a += b;
        }
    }

    pub(super) fn count_cut(&mut self, reason: CutReason, depth: usize) {
        match reason {
            CutReason::Sidedness => self.cut_sidedness += 1,
            CutReason::Tir => self.cut_tir += 1,
            CutReason::HalfVector => self.cut_half_vector += 1,
            CutReason::NormFreeCost => self.cut_norm_free += 1,
            CutReason::CriticalCone => self.cut_critical += 1,
        }
        if self.cut_per_depth.len() <= depth {
            self.cut_per_depth.resize(depth + 1, 0);
        }
        self.cut_per_depth[depth] += 1;
    }
}

/// One vertex of a node tuple: which tree, which node, and its depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Slot {
    tree: u16,
    node: u32,
    depth: u16,
}

/// The bounds of one vertex: positions and normals.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bounds {
    /// The box of positions.
    pub(super) x: Aabb,
    /// The box of (unnormalized) shading normals.
    pub(super) n: Aabb,
    /// The box of unit geometric normals.
    pub(super) g: Aabb,
}

fn negate(b: &Aabb) -> Aabb {
    Aabb {
        min: -b.max,
        max: -b.min,
    }
}

/// True when no point of `region` can be on the `inside` side (the side
/// away from the geometric normal) of the surface of vertex bounds `b`
/// (or, for `inside` false, on the normal's side): the interval of
/// `g . (p - x)` over the boxes of geometric normals, `region` and
/// positions, with a margin for rounding.
fn wrong_side(region: &Region, b: &Bounds, inside: bool) -> bool {
    let (pmin, pmax) = match region {
        Region::Point(p) => (*p, *p),
        Region::Box(bx) => (bx.min, bx.max),
    };
    let (dmin, dmax) = (pmin - b.x.max, pmax - b.x.min);
    let (mut lo, mut hi, mut scale) = (0.0, 0.0, 0.0);
    for a in 0..3 {
        let products = [
            b.g.min[a] * dmin[a],
            b.g.min[a] * dmax[a],
            b.g.max[a] * dmin[a],
            b.g.max[a] * dmax[a],
        ];
        lo += products.iter().copied().fold(Float::INFINITY, Float::min);
        hi += products
            .iter()
            .copied()
            .fold(Float::NEG_INFINITY, Float::max);
        scale += dmin[a].abs().max(dmax[a].abs());
    }
    let margin = 1e-9 * scale;
    if inside { lo > margin } else { hi < -margin }
}

/// One tuple of whole triangles to test between a path's two ends: its
/// chain, the trees (specular objects) of its triangles, their ids, and the
/// light's and the end's regions.
#[derive(Clone, Copy)]
pub(super) struct TriangleTuple<'a> {
    pub(super) chain: &'a ChainType,
    pub(super) trees: &'a [u16],
    pub(super) ids: &'a [u32],
    pub(super) light: &'a Region,
    pub(super) end: &'a Region,
}

/// The path-cuts tuple finder over a scene's specular hierarchy.
pub struct PathCuts<'a> {
    pub(super) hierarchy: &'a SpecularHierarchy,
    pub(super) triangles: &'a [Triangle],
    /// The arithmetic of the checks.
    pub variant: Variant,
}

impl<'a> PathCuts<'a> {
    /// A finder over `hierarchy` (built from `triangles`' scene).
    pub fn new(
        hierarchy: &'a SpecularHierarchy,
        triangles: &'a [Triangle],
        variant: Variant,
    ) -> Self {
        PathCuts {
            hierarchy,
            triangles,
            variant,
        }
    }

    fn bounds(&self, s: &Slot) -> Bounds {
        let t = &self.hierarchy.trees[s.tree as usize];
        Bounds {
            x: t.bvh.nodes()[s.node as usize].bounds(),
            n: t.normal_boxes[s.node as usize],
            g: t.geometric_boxes[s.node as usize],
        }
    }

    /// Checks one vertex of kind `kind` with bounds `b` of tree `tree`.
    fn check(
        &self,
        kind: Interaction,
        tree: u16,
        prev: &Region,
        b: &Bounds,
        next: &Region,
    ) -> Verdict {
        let ior = self.hierarchy.trees[tree as usize].ior;
        let v = admissible_vertex(self.variant, kind, ior, prev, &b.x, &b.n, next);
        match (v, kind) {
            (Verdict::Cut(_), Interaction::Reflect) => {
                let flipped = negate(&b.n);
                match admissible_vertex(self.variant, kind, ior, prev, &b.x, &flipped, next) {
                    Verdict::Admissible => Verdict::Admissible,
                    Verdict::Cut(_) => v,
                }
            }
            _ => v,
        }
    }

    /// Checks every vertex of a tuple of bounds; the first cut found.
    pub(super) fn check_all(
        &self,
        chain: &ChainType,
        trees: &[u16],
        bounds: &[Bounds],
        light: &Region,
        end: &Region,
    ) -> Verdict {
        let k = bounds.len();
        for i in 0..k {
            let prev = if i == 0 {
                *light
            } else {
                Region::Box(bounds[i - 1].x)
            };
            let next = if i + 1 == k {
                *end
            } else {
                Region::Box(bounds[i + 1].x)
            };
            if self.wrong_medium(chain, trees, i, (&prev, &next), &bounds[i]) {
                return Verdict::Cut(CutReason::Sidedness);
            }
            let next = if i + 1 == k {
                *end
            } else {
                Region::Box(bounds[i + 1].x)
            };
            if let Verdict::Cut(r) = self.check(chain.0[i], trees[i], &prev, &bounds[i], &next) {
                return Verdict::Cut(r);
            }
        }
        Verdict::Admissible
    }

    /// True when, with closed media, the path must arrive at vertex `i`
    /// (bounds `b`) from, or leave it to, a side of its surface it cannot
    /// be on: it arrives outside a dielectric material after an even number
    /// of refractions on it (the light is outside), inside after an odd
    /// number, and leaves on the other side after a refraction, on the same
    /// after a reflection. Conservative: `g . (p - x)` is bounded over the
    /// box of geometric normals `g`, the neighbouring region `p` and the
    /// vertex's box `x`, with a margin for rounding.
    fn wrong_medium(
        &self,
        chain: &ChainType,
        trees: &[u16],
        i: usize,
        (prev, next): (&Region, &Region),
        b: &Bounds,
    ) -> bool {
        // Plain is the talk's checks alone, the baseline of the others.
        if !self.hierarchy.closed_media || self.variant == Variant::Plain {
            return false;
        }
        let tree = &self.hierarchy.trees[trees[i] as usize];
        if !tree.refracts {
            return false;
        }
        let inside = (0..i)
            .filter(|&j| {
                chain.0[j] == Interaction::Refract
                    && self.hierarchy.trees[trees[j] as usize].material == tree.material
            })
            .count()
            % 2
            == 1;
        let after = inside != (chain.0[i] == Interaction::Refract);
        wrong_side(prev, b, inside) || wrong_side(next, b, after)
    }

    /// The tuples of root nodes of `chain`: one tree per vertex among those
    /// that allow its kind, flattened with stride `chain.len()`.
    fn roots(&self, chain: &ChainType) -> Vec<Slot> {
        let mut roots: Vec<Vec<Slot>> = vec![Vec::new()];
        for &kind in &chain.0 {
            let mut next = Vec::new();
            for r in &roots {
                for (ti, t) in self.hierarchy.trees.iter().enumerate() {
                    if t.allows(kind) && t.bvh.root().is_some() {
                        let mut r2 = r.clone();
                        r2.push(Slot {
                            tree: ti as u16,
                            node: 0,
                            depth: 0,
                        });
                        next.push(r2);
                    }
                }
            }
            roots = next;
        }
        roots.concat()
    }

    /// Calls `f` with every admissible tuple (global triangle ids, light
    /// side first) of `chain` between the point `light` and `end` (a
    /// shading point, or a box of shading points for a whole tile).
    pub fn for_each(
        &self,
        chain: &ChainType,
        light: Vec3,
        end: &Region,
        stats: &mut PathCutStats,
        f: &mut dyn FnMut(&[u32]),
    ) {
        let k = chain.len();
        if k == 0 {
            return;
        }
        let light = Region::Point(light);
        // A stack of node tuples, flattened with stride k.
        let mut stack: Vec<Slot> = self.roots(chain);
        let mut tuple: Vec<Slot> = Vec::with_capacity(k);
        let mut bounds: Vec<Bounds> = Vec::with_capacity(k);
        let mut trees: Vec<u16> = Vec::with_capacity(k);
        while stack.len() >= k {
            tuple.clear();
            tuple.extend_from_slice(&stack[stack.len() - k..]);
            stack.truncate(stack.len() - k);
            stats.nodes_visited += 1;
            bounds.clear();
            bounds.extend(tuple.iter().map(|s| self.bounds(s)));
            trees.clear();
            trees.extend(tuple.iter().map(|s| s.tree));
            if let Verdict::Cut(r) = self.check_all(chain, &trees, &bounds, &light, end) {
                let depth: usize = tuple.iter().map(|s| s.depth as usize).sum();
                stats.count_cut(r, depth);
                continue;
            }
            // Split the interior node with the largest box.
            let mut pick: Option<usize> = None;
            let mut best = -1.0;
            for (i, s) in tuple.iter().enumerate() {
                let t = &self.hierarchy.trees[s.tree as usize];
                if t.bvh.children(s.node as usize).is_some() {
                    let d = bounds[i].x.diagonal();
                    if d > best {
                        best = d;
                        pick = Some(i);
                    }
                }
            }
            match pick {
                Some(i) => {
                    let s = tuple[i];
                    let t = &self.hierarchy.trees[s.tree as usize];
                    if let Some(children) = t.bvh.children(s.node as usize) {
                        for c in children {
                            let at = stack.len();
                            stack.extend_from_slice(&tuple);
                            stack[at + i] = Slot {
                                tree: s.tree,
                                node: c as u32,
                                depth: s.depth + 1,
                            };
                        }
                    }
                }
                None => self.leaves(chain, &tuple, &light, end, stats, f),
            }
        }
    }

    /// The exact plane-side test of [`super::brute`] on a triangle tuple,
    /// each neighbour a convex set given by its corners: the light, a
    /// triangle, the shading point or the 8 corners of a box of shading
    /// points.
    pub(super) fn plane_sides_ok(
        &self,
        chain: &ChainType,
        pieces: &[[Vec3; 3]],
        ids: &[u32],
        light: &Region,
        end: &Region,
    ) -> bool {
        let corners = |r: &Region| -> Vec<Vec3> {
            match r {
                Region::Point(p) => vec![*p],
                Region::Box(b) => (0..8)
                    .map(|c| {
                        Vec3::new(
                            if c & 1 == 0 { b.min.x } else { b.max.x },
                            if c & 2 == 0 { b.min.y } else { b.max.y },
                            if c & 4 == 0 { b.min.z } else { b.max.z },
                        )
                    })
                    .collect(),
            }
        };
        let (l, e) = (corners(light), corners(end));
        let k = ids.len();
        (0..k).all(|i| {
            let t = &self.triangles[ids[i] as usize];
            let prev: &[Vec3] = if i == 0 { &l } else { &pieces[i - 1] };
            let next: &[Vec3] = if i + 1 == k { &e } else { &pieces[i + 1] };
            super::brute::side_ok(chain.0[i], t, prev, next)
        })
    }

    /// The test of one tuple of triangles (of trees `trees`) between `light`
    /// and `end`: the plane-side tests, every check on the triangles' own
    /// bounds, for [`Variant::Specialized`], [`Variant::Combined`] and
    /// [`Variant::Refined`] the critical cone of refraction on the whole
    /// triangles and, for [`Variant::Refined`], the barycentric refinement.
    pub(super) fn test_triangles(&self, q: TriangleTuple<'_>, stats: &mut PathCutStats) -> Verdict {
        let corners: Vec<[Vec3; 3]> = q
            .ids
            .iter()
            .map(|&id| self.triangles[id as usize].p)
            .collect();
        if !self.plane_sides_ok(q.chain, &corners, q.ids, q.light, q.end) {
            return Verdict::Cut(CutReason::Sidedness);
        }
        let bounds: Vec<Bounds> = q
            .ids
            .iter()
            .map(|&id| {
                let t = &self.triangles[id as usize];
                Bounds {
                    x: t.bounds(),
                    n: t.normal_bounds(),
                    g: Aabb::from_points(&[t.geometric_normal()]),
                }
            })
            .collect();
        let v = self.check_all(q.chain, q.trees, &bounds, q.light, q.end);
        if v.is_cut() || matches!(self.variant, Variant::Plain | Variant::Affine) {
            return v;
        }
        if self.critical_cuts_triangles(q) {
            return Verdict::Cut(CutReason::CriticalCone);
        }
        if self.variant != Variant::Refined {
            return v;
        }
        if self.refine_admits(q, stats) {
            Verdict::Admissible
        } else {
            stats.cut_refined += 1;
            Verdict::Cut(CutReason::NormFreeCost)
        }
    }

    /// Enumerates the triangle tuples of a tuple of leaves, each tested by
    /// [`PathCuts::test_triangles`].
    fn leaves(
        &self,
        chain: &ChainType,
        tuple: &[Slot],
        light: &Region,
        end: &Region,
        stats: &mut PathCutStats,
        f: &mut dyn FnMut(&[u32]),
    ) {
        let k = tuple.len();
        let lists: Vec<&[u32]> = tuple
            .iter()
            .map(|s| {
                self.hierarchy.trees[s.tree as usize]
                    .bvh
                    .leaf_triangles(s.node as usize)
            })
            .collect();
        let trees: Vec<u16> = tuple.iter().map(|s| s.tree).collect();
        let mut idx = vec![0usize; k];
        let mut ids = vec![0u32; k];
        loop {
            for i in 0..k {
                ids[i] = lists[i][idx[i]];
            }
            let repeated = ids.windows(2).any(|w| w[0] == w[1]);
            if !repeated {
                stats.nodes_visited += 1;
                let q = TriangleTuple {
                    chain,
                    trees: &trees,
                    ids: &ids,
                    light,
                    end,
                };
                match self.test_triangles(q, stats) {
                    Verdict::Admissible => {
                        stats.admissible += 1;
                        f(&ids);
                    }
                    Verdict::Cut(r) => {
                        let depth: usize = tuple.iter().map(|s| s.depth as usize + 1).sum();
                        stats.count_cut(r, depth);
                    }
                }
            }
            // Next combination (odometer).
            let mut i = 0;
            loop {
                if i == k {
                    return;
                }
                idx[i] += 1;
                if idx[i] < lists[i].len() {
                    break;
                }
                idx[i] = 0;
                i += 1;
            }
        }
    }
}
