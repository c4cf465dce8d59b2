//! Summary statistics of a hierarchy.

use std::fmt;

use super::Bvh;
use super::build::{COST_INTERSECT, COST_TRAVERSAL};

/// Size, shape and surface-area-heuristic cost of a [`Bvh`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhStats {
    /// Number of nodes (interior and leaves).
    pub nodes: usize,
    /// Number of leaves.
    pub leaves: usize,
    /// Depth of the deepest leaf (the root alone has depth 0).
    pub max_depth: usize,
    /// Mean number of triangles per leaf.
    pub mean_leaf_size: f64,
    /// Largest number of triangles in a leaf.
    pub max_leaf_size: usize,
    /// SAH cost `sum_interior C_T A(n)/A(root) + sum_leaves C_I |n| A(n)/A(root)`
    /// (`C_T = 2`, `C_I = 1`, `A`: surface area of the node's box): the expected
    /// cost of a random ray through the root box, in triangle tests.
    pub sah_cost: f64,
}

impl Bvh {
    /// The statistics of this hierarchy (all zero when empty).
    pub fn stats(&self) -> BvhStats {
        let mut s = BvhStats::default();
        let Some(root) = self.root() else {
            return s;
        };
        let root_area = self.nodes[root].bounds().surface_area();
        let mut stack = vec![(root, 0usize)];
        while let Some((i, depth)) = stack.pop() {
            s.nodes += 1;
            let area = self.nodes[i].bounds().surface_area();
            let rel = if root_area > 0.0 {
                area / root_area
            } else {
                1.0
            };
            match self.children(i) {
                Some([l, r]) => {
                    s.sah_cost += COST_TRAVERSAL * rel;
                    stack.push((r, depth + 1));
                    stack.push((l, depth + 1));
                }
                None => {
                    let len = self.nodes[i].leaf_len();
                    s.leaves += 1;
                    s.max_depth = s.max_depth.max(depth);
                    s.max_leaf_size = s.max_leaf_size.max(len);
                    s.sah_cost += COST_INTERSECT * len as f64 * rel;
                }
            }
        }
        s.mean_leaf_size = self.ids.len() as f64 / s.leaves as f64;
        s
    }
}

impl fmt::Display for BvhStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "bvh: {} nodes, {} leaves, depth {}, leaf size mean {:.2} max {}, SAH cost {:.2}",
            self.nodes,
            self.leaves,
            self.max_depth,
            self.mean_leaf_size,
            self.max_leaf_size,
            self.sah_cost
        )
    }
}
