//! Per-tile path cuts ("shading points in bulk"): one traversal
//! for a whole pixel tile with the box of the tile's receiver points as the
//! end vertex ([`Region::Box`]), then each pixel re-tests only the tile's
//! tuples with its exact point.
//!
//! Every check of the traversal is an enclosure over all points of the end
//! box, so a tuple that holds a path to some receiver point of the tile is
//! never cut by the tile traversal; the re-test with the exact point is the
//! leaf test of a per-pixel traversal (`PathCuts::test_triangles`). For
//! the interval variants (plain, specialised, refined), whose bounds are
//! inclusion-monotone (a point's bound lies inside its box's bound), a node
//! the tile traversal keeps is kept for each of its points, so per tile a
//! pixel gets exactly the tuples its own traversal would admit; affine
//! forms are not inclusion-monotone, and there only the tuples with a path
//! are guaranteed (`tests/path_cuts.rs`).

use crate::interval::{Region, Verdict};
use crate::math::{Aabb, Vec3};
use crate::scene::ChainType;

use super::path_cuts::{PathCutStats, PathCuts, TriangleTuple};

/// The candidate tuples of one tile: every tuple the traversal with the
/// tile's box admits, flattened with stride `chain.len()`.
#[derive(Clone, Debug, PartialEq)]
pub struct TileTuples {
    /// The chain type.
    pub chain: ChainType,
    /// The light position.
    pub light: Vec3,
    /// The box of the tile's receiver points (the traversal's end vertex).
    pub bounds: Aabb,
    /// Global triangle ids, `chain.len()` per tuple, light side first.
    pub ids: Vec<u32>,
    /// The tree of each id (the same layout as `ids`).
    trees: Vec<u16>,
}

impl TileTuples {
    /// The number of tuples.
    pub fn len(&self) -> usize {
        self.ids.len() / self.chain.len().max(1)
    }

    /// True when the tile has no candidate tuple.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }
}

impl PathCuts<'_> {
    /// One traversal of `chain` from `light` to the box of `points` (a
    /// tile's receiver points); `None` without points. The traversal's
    /// counts go to `stats`.
    pub fn tile(
        &self,
        chain: &ChainType,
        light: Vec3,
        points: &[Vec3],
        stats: &mut PathCutStats,
    ) -> Option<TileTuples> {
        if points.is_empty() || chain.is_empty() {
            return None;
        }
        let bounds = Aabb::from_points(points);
        let mut ids = Vec::new();
        self.for_each(chain, light, &Region::Box(bounds), stats, &mut |t| {
            ids.extend_from_slice(t)
        });
        let trees = ids.iter().map(|&id| self.tree_of(id)).collect();
        Some(TileTuples {
            chain: chain.clone(),
            light,
            bounds,
            ids,
            trees,
        })
    }

    /// Calls `f` with every tuple of `tile` that passes the leaf test of a
    /// traversal to the exact point `x` (one of the tile's points).
    pub fn for_each_in_tile(
        &self,
        tile: &TileTuples,
        x: Vec3,
        stats: &mut PathCutStats,
        f: &mut dyn FnMut(&[u32]),
    ) {
        let k = tile.chain.len();
        let light = Region::Point(tile.light);
        let end = Region::Point(x);
        for (ids, trees) in tile.ids.chunks_exact(k).zip(tile.trees.chunks_exact(k)) {
            stats.retested += 1;
            let q = TriangleTuple {
                chain: &tile.chain,
                trees,
                ids,
                light: &light,
                end: &end,
            };
            if let Verdict::Admissible = self.test_triangles(q, stats) {
                stats.admissible += 1;
                f(ids);
            }
        }
    }

    /// The tree holding triangle `id` (by its material and facing).
    fn tree_of(&self, id: u32) -> u16 {
        let t = &self.triangles[id as usize];
        let f = super::hierarchy::facing(t);
        self.hierarchy
            .trees
            .iter()
            .position(|tr| tr.material == t.material && tr.facing == f)
            .unwrap_or(0) as u16
    }
}
