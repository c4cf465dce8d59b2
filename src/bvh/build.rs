//! Binned-SAH construction (Wald 2007, "On fast Construction of SAH-based
//! Bounding Volume Hierarchies").
//!
//! A node over `n` triangles with box `B` either becomes a leaf (cost
//! `C_I n`, allowed for `n <= MAX_LEAF_SIZE`) or is split at one of the
//! `BINS - 1` planes between 16 centroid bins along the axis of largest
//! centroid extent, choosing the plane of least surface-area-heuristic cost
//! `C_T + C_I (A(L) n_L + A(R) n_R) / A(B)` (`A`: surface area; a ray's
//! chance to meet a convex box inside `B` is proportional to its area). When
//! binning cannot separate the centroids, or below depth `MAX_SAH_DEPTH`, the
//! node is split at its median instead, so the depth stays below
//! `MAX_SAH_DEPTH + 32` (the traversal stack's bound).
//!
//! Subtrees of at least `PAR_MIN` triangles are built with `rayon::join` and
//! concatenated; every decision depends only on the triangles (ties broken by
//! index order and triangle id), so the output is independent of threads.

use super::{Bvh, MAX_LEAF_SIZE, Node};
use crate::math::{Aabb, Vec3};
use crate::scene::Triangle;

/// Number of centroid bins.
const BINS: usize = 16;
/// Cost of visiting an interior node, relative to one triangle test.
pub(crate) const COST_TRAVERSAL: f64 = 2.0;
/// Cost of one triangle test.
pub(crate) const COST_INTERSECT: f64 = 1.0;
/// Depth from which nodes are split at the median, never by SAH.
const MAX_SAH_DEPTH: usize = 56;
/// Smallest subtree built in parallel.
const PAR_MIN: usize = 4096;

/// A triangle during the build: its box and global id.
#[derive(Clone, Copy, Debug)]
struct Prim {
    min: Vec3,
    max: Vec3,
    id: u32,
}

impl Prim {
    /// Centroid coordinate (centre of the box) along `axis`.
    fn centroid(&self, axis: usize) -> f64 {
        0.5 * (self.min[axis] + self.max[axis])
    }
}

/// The largest `f32` not above `x`.
pub(crate) fn round_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x { f.next_down() } else { f }
}

/// The smallest `f32` not below `x`.
pub(crate) fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x { f.next_up() } else { f }
}

/// A node with the outward-rounded box of `b`.
fn node(b: &Aabb, offset: u32, meta: u32) -> Node {
    Node {
        min: [
            round_down(b.min.x),
            round_down(b.min.y),
            round_down(b.min.z),
        ],
        max: [round_up(b.max.x), round_up(b.max.y), round_up(b.max.z)],
        offset,
        meta,
    }
}

/// Builds the hierarchy over `tris[id]` for `id` in `ids` (ids in range,
/// distinct), leaving out triangles with non-finite vertices.
pub(crate) fn build(tris: &[Triangle], ids: Vec<u32>) -> Bvh {
    let mut prims: Vec<Prim> = ids
        .into_iter()
        .filter_map(|id| {
            let t = &tris[id as usize];
            let finite = t.p.iter().all(crate::math::is_finite);
            finite.then(|| {
                let b = t.bounds();
                Prim {
                    min: b.min,
                    max: b.max,
                    id,
                }
            })
        })
        .collect();
    if prims.is_empty() {
        return Bvh {
            source_len: tris.len(),
            ..Bvh::default()
        };
    }
    let nodes = subtree(&mut prims, 0, 0);
    let ids: Vec<u32> = prims.iter().map(|p| p.id).collect();
    let verts = ids.iter().map(|&id| tris[id as usize].p).collect();
    let wide = super::wide::collapse(&nodes);
    Bvh {
        wide_depth: super::wide::depth(&wide),
        wide,
        nodes,
        ids,
        verts,
        source_len: tris.len(),
    }
}

/// The flattened subtree over `prims` (which start at `start` in the final
/// id array); child indices are relative to the returned vector.
fn subtree(prims: &mut [Prim], start: usize, depth: usize) -> Vec<Node> {
    if prims.len() < PAR_MIN {
        let mut out = Vec::with_capacity(prims.len());
        serial(prims, start, depth, &mut out);
        return out;
    }
    let (bounds, split) = decide(prims, depth);
    let Some((mid, axis)) = split else {
        // Unreachable for PAR_MIN > MAX_LEAF_SIZE, but a leaf is still valid.
        return vec![node(&bounds, start as u32, (prims.len() as u32) << 2)];
    };
    let (l, r) = prims.split_at_mut(mid);
    let (ln, rn) = rayon::join(
        || subtree(l, start, depth + 1),
        || subtree(r, start + mid, depth + 1),
    );
    let mut out = Vec::with_capacity(1 + ln.len() + rn.len());
    out.push(node(&bounds, (1 + ln.len()) as u32, axis as u32));
    let shift = |n: &Node, by: usize| {
        let mut n = *n;
        if !n.is_leaf() {
            n.offset += by as u32;
        }
        n
    };
    out.extend(ln.iter().map(|n| shift(n, 1)));
    out.extend(rn.iter().map(|n| shift(n, 1 + ln.len())));
    out
}

/// Appends the subtree over `prims` to `out`, depth first.
fn serial(prims: &mut [Prim], start: usize, depth: usize, out: &mut Vec<Node>) {
    let (bounds, split) = decide(prims, depth);
    match split {
        None => out.push(node(&bounds, start as u32, (prims.len() as u32) << 2)),
        Some((mid, axis)) => {
            let me = out.len();
            out.push(node(&bounds, 0, axis as u32));
            let (l, r) = prims.split_at_mut(mid);
            serial(l, start, depth + 1, out);
            out[me].offset = out.len() as u32;
            serial(r, start + mid, depth + 1, out);
        }
    }
}

/// The box of `prims` and how to split them: `None` for a leaf, or
/// `(mid, axis)` after reordering so that `prims[..mid]` go left.
fn decide(prims: &mut [Prim], depth: usize) -> (Aabb, Option<(usize, usize)>) {
    let mut bounds = Aabb::EMPTY;
    let mut cmin = Vec3::repeat(f64::INFINITY);
    let mut cmax = Vec3::repeat(f64::NEG_INFINITY);
    for p in prims.iter() {
        bounds.min = bounds.min.inf(&p.min);
        bounds.max = bounds.max.sup(&p.max);
        let c = (p.min + p.max) * 0.5;
        cmin = cmin.inf(&c);
        cmax = cmax.sup(&c);
    }
    let n = prims.len();
    if n <= 1 {
        return (bounds, None);
    }
    let axis = Aabb {
        min: cmin,
        max: cmax,
    }
    .largest_axis();
    let (lo, ext) = (cmin[axis], cmax[axis] - cmin[axis]);
    if ext <= 0.0 {
        // All centroids coincide: no plane separates them.
        return if n <= MAX_LEAF_SIZE {
            (bounds, None)
        } else {
            (bounds, Some((n / 2, axis)))
        };
    }
    if depth >= MAX_SAH_DEPTH {
        return (bounds, Some((median(prims, axis), axis)));
    }
    let scale = BINS as f64 / ext;
    let bin = |p: &Prim| (((p.centroid(axis) - lo) * scale) as usize).min(BINS - 1);
    let mut counts = [0usize; BINS];
    let mut boxes = [Aabb::EMPTY; BINS];
    for p in prims.iter() {
        let b = bin(p);
        counts[b] += 1;
        boxes[b].min = boxes[b].min.inf(&p.min);
        boxes[b].max = boxes[b].max.sup(&p.max);
    }
    // right[i]: area and count of bins i.. ; the split after bin i-1.
    let mut right = [(0.0, 0usize); BINS];
    let mut acc = (Aabb::EMPTY, 0usize);
    for i in (1..BINS).rev() {
        acc = (acc.0.union(&boxes[i]), acc.1 + counts[i]);
        right[i] = (acc.0.surface_area(), acc.1);
    }
    let area = bounds.surface_area();
    // Costs multiplied by A(B), so that a flat box (area 0) compares sanely.
    let mut best: Option<(f64, usize)> = None;
    let mut left = (Aabb::EMPTY, 0usize);
    for i in 1..BINS {
        left = (left.0.union(&boxes[i - 1]), left.1 + counts[i - 1]);
        let (ar, nr) = right[i];
        if left.1 == 0 || nr == 0 {
            continue;
        }
        let cost = COST_TRAVERSAL * area
            + COST_INTERSECT * (left.0.surface_area() * left.1 as f64 + ar * nr as f64);
        if best.is_none_or(|(c, _)| cost < c) {
            best = Some((cost, i));
        }
    }
    let Some((cost, split)) = best else {
        return (bounds, Some((median(prims, axis), axis)));
    };
    if n <= MAX_LEAF_SIZE && COST_INTERSECT * n as f64 * area <= cost {
        return (bounds, None);
    }
    // In-place partition: bins below `split` go left.
    let mut mid = 0;
    for i in 0..n {
        if bin(&prims[i]) < split {
            prims.swap(i, mid);
            mid += 1;
        }
    }
    (bounds, Some((mid, axis)))
}

/// Reorders `prims` so that the first half has the smaller centroids along
/// `axis` (ties by id); returns the split index `n / 2`.
fn median(prims: &mut [Prim], axis: usize) -> usize {
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, |a, b| {
        a.centroid(axis)
            .total_cmp(&b.centroid(axis))
            .then(a.id.cmp(&b.id))
    });
    mid
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outward_rounding_encloses() {
        let mut s = 0x9E37_79B9_7F4A_7C15u64;
        for _ in 0..10_000 {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f64::from_bits(s);
            if !x.is_finite() {
                continue;
            }
            let (d, u) = (round_down(x), round_up(x));
            assert!(d as f64 <= x && x <= u as f64, "{x}");
            // Tight: at most one f32 step apart.
            assert!(d == u || d.next_up() == u, "{x}: {d} {u}");
        }
        assert_eq!(round_down(1.0), 1.0);
        // -0.1f32 lies below -0.1, so rounding up takes the next f32 above it.
        assert_eq!(round_up(-0.1), (-0.1f32).next_up());
    }
}
