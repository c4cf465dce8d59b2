//! Bounding volume hierarchy over triangles.
//!
//! [`Bvh::build`] (all triangles) and [`Bvh::build_subset`] (given ids, e.g.
//! only the specular triangles for path cuts) build a binned-SAH hierarchy
//! (Wald 2007, "On fast Construction of SAH-based Bounding Volume
//! Hierarchies"): 16 bins on the triangle centroids along the axis of largest
//! centroid extent, a median split where SAH finds no split, leaves of at most
//! [`MAX_LEAF_SIZE`] triangles. The binary tree is the public view
//! ([`Bvh::nodes`], [`Bvh::children`]); for the ray queries it is collapsed
//! into a 4-wide tree (module `wide`: four child boxes per node, side by
//! side). [`Bvh::intersect`] (closest hit) and [`Bvh::occluded`] (any hit)
//! traverse that one front to back, by entry distance, with a fixed-size
//! stack, and test triangles with the watertight test of
//! [`intersect_triangle`] (Woop, Benthin, Wald 2013).
//!
//! # Invariants
//!
//! - **Enclosure.** [`Node::bounds`] of every node holds every vertex of every
//!   triangle below it. Boxes are stored as `f32`, rounded outward from the
//!   exact `f64` vertex coordinates, so enclosure holds exactly (the box may
//!   be larger than the tight box by one `f32` ulp per side).
//!   [`Bvh::normal_bounds`] likewise holds every vertex normal below a node
//!   (in `f64`, tight).
//! - **Layout.** Nodes are flattened depth first: the root is node 0, the
//!   left child of an interior node `i` is `i + 1`, its right child is
//!   greater; so children always have larger indices than their parent.
//!   Every node covers a contiguous range of [`Bvh::triangle_ids`]
//!   ([`Bvh::subtree_triangles`]).
//! - **Global ids.** Every triangle id ([`Bvh::leaf_triangles`],
//!   [`Hit::tri`]) is an index into the slice given to the build; a
//!   hierarchy from [`Bvh::build_subset`] holds only the given ids. Queries
//!   must be given the same slice as the build (checked in debug builds; the
//!   traversal reads its own leaf-ordered copy of the vertex positions).
//! - **Determinism.** The build uses rayon for the top levels, but every
//!   split depends only on the input, so the hierarchy is identical whatever
//!   the thread count.
//! - **Skipped triangles.** Triangles with a non-finite vertex coordinate are
//!   left out (they can never be hit). An empty hierarchy has no nodes
//!   ([`Bvh::root`] is `None`) and every query misses.

mod build;
mod stats;
mod traverse;
mod triangle;
mod wide;

pub use stats::BvhStats;
pub use traverse::Hit;
pub use triangle::intersect_triangle;

use crate::math::{Aabb, Vec3};
use crate::scene::Triangle;

/// The largest number of triangles in a leaf.
pub const MAX_LEAF_SIZE: usize = 4;

/// One node of the flattened hierarchy: 32 bytes, an `f32` box rounded
/// outward, and either a leaf's range of [`Bvh::triangle_ids`] or an interior
/// node's right child and split axis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(32))]
pub struct Node {
    /// Lower corner, rounded down from the `f64` vertex coordinates.
    pub(crate) min: [f32; 3],
    /// Upper corner, rounded up.
    pub(crate) max: [f32; 3],
    /// Leaf: first index into `ids`; interior: index of the right child.
    pub(crate) offset: u32,
    /// `count << 2 | axis`: a leaf has `count > 0` triangles; an interior
    /// node has `count == 0` and its split axis in the low two bits.
    pub(crate) meta: u32,
}

impl Node {
    /// The box of every vertex below this node (outward-rounded, see the
    /// module's enclosure invariant), in scene units.
    pub fn bounds(&self) -> Aabb {
        Aabb {
            min: Vec3::new(self.min[0] as f64, self.min[1] as f64, self.min[2] as f64),
            max: Vec3::new(self.max[0] as f64, self.max[1] as f64, self.max[2] as f64),
        }
    }

    /// True for a leaf (it holds triangles and has no children).
    pub fn is_leaf(&self) -> bool {
        self.meta >> 2 != 0
    }

    /// The number of triangles of a leaf; 0 for an interior node.
    pub fn leaf_len(&self) -> usize {
        (self.meta >> 2) as usize
    }

    /// The axis (0, 1, 2) along which an interior node was split; 0 for a leaf.
    pub fn split_axis(&self) -> usize {
        if self.is_leaf() {
            0
        } else {
            (self.meta & 3) as usize
        }
    }
}

/// A bounding volume hierarchy over (a subset of) a triangle slice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    /// Depth-first nodes; the root is node 0.
    pub(crate) nodes: Vec<Node>,
    /// Global triangle ids in leaf order; each leaf owns a contiguous range.
    pub(crate) ids: Vec<u32>,
    /// The vertex positions of `tris[ids[k]]` at `k`: the leaves' triangles
    /// lie contiguous in memory for the traversal.
    pub(crate) verts: Vec<[Vec3; 3]>,
    /// The 4-wide traversal tree collapsed from `nodes` (root 0).
    pub(crate) wide: Vec<wide::Wide>,
    /// Length of the slice given to the build (checked in debug builds).
    pub(crate) source_len: usize,
    /// Interior levels of `wide` (the root alone: 1): the traversal picks
    /// the smallest stack that holds three entries per level.
    pub(crate) wide_depth: u32,
}

impl Bvh {
    /// The hierarchy over all of `tris` (ids `0..tris.len()`).
    pub fn build(tris: &[Triangle]) -> Bvh {
        let ids: Vec<u32> = (0..tris.len() as u32).collect();
        build::build(tris, ids)
    }

    /// The hierarchy over the triangles `tris[id]` for `id` in `ids` only;
    /// ids stay global. Ids out of range or repeated are dropped.
    pub fn build_subset(tris: &[Triangle], ids: &[u32]) -> Bvh {
        let mut seen = vec![false; tris.len()];
        let mut kept = Vec::with_capacity(ids.len());
        for &id in ids {
            if let Some(s) = seen.get_mut(id as usize)
                && !*s
            {
                *s = true;
                kept.push(id);
            }
        }
        build::build(tris, kept)
    }

    /// All nodes, depth first (see the module's layout invariant).
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The root's index (0), or `None` for an empty hierarchy.
    pub fn root(&self) -> Option<usize> {
        if self.nodes.is_empty() { None } else { Some(0) }
    }

    /// True when the hierarchy holds no triangle.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The number of triangles held.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// The `[left, right]` children of interior node `node`; `None` for a leaf.
    ///
    /// Panics if `node` is out of range.
    pub fn children(&self, node: usize) -> Option<[usize; 2]> {
        let n = &self.nodes[node];
        if n.is_leaf() {
            None
        } else {
            Some([node + 1, n.offset as usize])
        }
    }

    /// The global triangle ids of leaf `node`; empty for an interior node.
    ///
    /// Panics if `node` is out of range.
    pub fn leaf_triangles(&self, node: usize) -> &[u32] {
        let n = &self.nodes[node];
        let first = if n.is_leaf() { n.offset as usize } else { 0 };
        &self.ids[first..first + n.leaf_len()]
    }

    /// The global ids of every triangle below `node` (a contiguous range of
    /// [`Bvh::triangle_ids`]), found in `O(depth)`.
    ///
    /// Panics if `node` is out of range.
    pub fn subtree_triangles(&self, node: usize) -> &[u32] {
        let mut first = node;
        while let Some([l, _]) = self.children(first) {
            first = l;
        }
        let mut last = node;
        while let Some([_, r]) = self.children(last) {
            last = r;
        }
        let (f, l) = (&self.nodes[first], &self.nodes[last]);
        &self.ids[f.offset as usize..l.offset as usize + l.leaf_len()]
    }

    /// Every held triangle id, in leaf order.
    pub fn triangle_ids(&self) -> &[u32] {
        &self.ids
    }

    /// Per node, the box of all vertex normals of the triangles below it
    /// (computed bottom up; the normal boxes of the path cuts). `tris` must be
    /// the slice given to the build.
    pub fn normal_bounds(&self, tris: &[Triangle]) -> Vec<Aabb> {
        self.node_boxes(tris, &|t| t.normal_bounds())
    }

    /// Per node: the box of its triangles' unit geometric normals.
    pub fn geometric_normal_bounds(&self, tris: &[Triangle]) -> Vec<Aabb> {
        self.node_boxes(tris, &|t| Aabb::from_points(&[t.geometric_normal()]))
    }

    /// Per node, the union of `leaf(t)` over the triangles below it.
    fn node_boxes(&self, tris: &[Triangle], leaf: &dyn Fn(&Triangle) -> Aabb) -> Vec<Aabb> {
        let mut out = vec![Aabb::EMPTY; self.nodes.len()];
        // Children have larger indices than their parent: go backwards.
        for i in (0..self.nodes.len()).rev() {
            out[i] = match self.children(i) {
                Some([l, r]) => out[l].union(&out[r]),
                None => self
                    .leaf_triangles(i)
                    .iter()
                    .fold(Aabb::EMPTY, |b, &id| b.union(&leaf(&tris[id as usize]))),
            };
        }
        out
    }
}

/// A seeded xorshift generator of uniform numbers in `[0, 1)` (53 bits),
/// for the tests' random boxes, rays and triangles.
#[cfg(test)]
fn xorshift(mut s: u64) -> impl FnMut() -> f64 {
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_is_32_bytes() {
        assert_eq!(std::mem::size_of::<Node>(), 32);
        assert_eq!(std::mem::align_of::<Node>(), 32);
    }

    #[test]
    fn empty_hierarchy_misses() {
        let bvh = Bvh::build(&[]);
        assert!(bvh.is_empty());
        assert_eq!(bvh.root(), None);
        assert!(bvh.nodes().is_empty());
        assert!(bvh.normal_bounds(&[]).is_empty());
        let ray = crate::math::Ray::new(Vec3::zeros(), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(bvh.intersect(&[], &ray), None);
        assert!(!bvh.occluded(&[], &ray));
        assert_eq!(bvh.stats().nodes, 0);
        let sub = Bvh::build_subset(&[], &[3, 7]);
        assert!(sub.is_empty());
    }
}
