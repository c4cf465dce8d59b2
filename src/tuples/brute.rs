//! Brute-force tuples: every tuple of candidate triangles, pruned only by
//! exact plane-side tests.
//!
//! A specular vertex on triangle `t` with plane `s(p) = (p - p0) . n_g`
//! needs its previous and next path vertices on the same side of the plane
//! for a reflection and on opposite sides for a refraction (the solver's
//! acceptance demands it of the geometric normal). A neighbour that is a
//! triangle can be on a side when one of its corners is, since a triangle is
//! the convex hull of its corners; so the test is exact for the corner sets
//! and never cuts a tuple that holds an accepted path.

use crate::math::Vec3;
use crate::scene::{ChainType, Interaction, Triangle};

use super::Candidates;

/// The sides of a plane that a point set reaches.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Sides {
    front: bool,
    back: bool,
}

fn sides(t: &Triangle, pts: &[Vec3]) -> Sides {
    let n = t.geometric_normal_unnormalized();
    let mut s = Sides::default();
    for p in pts {
        let d = (p - t.p[0]).dot(&n);
        s.front |= d > 0.0;
        s.back |= d < 0.0;
    }
    s
}

/// Whether a vertex of `kind` on `t` can connect the point sets `prev` and `next`.
pub fn side_ok(kind: Interaction, t: &Triangle, prev: &[Vec3], next: &[Vec3]) -> bool {
    let a = sides(t, prev);
    let b = sides(t, next);
    match kind {
        Interaction::Reflect => (a.front && b.front) || (a.back && b.back),
        Interaction::Refract => (a.front && b.back) || (a.back && b.front),
    }
}

/// The brute-force tuple finder.
pub struct BruteForce<'a> {
    triangles: &'a [Triangle],
    candidates: &'a Candidates,
}

/// Counts of one enumeration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BruteStats {
    /// Partial tuples examined.
    pub visited: u64,
    /// Tuples handed out.
    pub admitted: u64,
}

impl<'a> BruteForce<'a> {
    /// A finder over `triangles` with the given candidates.
    pub fn new(triangles: &'a [Triangle], candidates: &'a Candidates) -> Self {
        BruteForce {
            triangles,
            candidates,
        }
    }

    /// Calls `f` with every tuple (global ids, light side first) of `chain`
    /// between `light` and `x` that passes the plane-side tests. Two
    /// consecutive vertices never share a triangle (a plane cannot hold both
    /// ends of a segment that leaves it).
    pub fn for_each(
        &self,
        chain: &ChainType,
        light: Vec3,
        x: Vec3,
        stats: &mut BruteStats,
        f: &mut dyn FnMut(&[u32]),
    ) {
        let k = chain.len();
        if k == 0 {
            return;
        }
        let mut ids = Vec::with_capacity(k);
        self.extend(chain, light, x, &mut ids, stats, f);
    }

    fn corners(&self, id: u32) -> &[Vec3] {
        &self.triangles[id as usize].p
    }

    fn extend(
        &self,
        chain: &ChainType,
        light: Vec3,
        x: Vec3,
        ids: &mut Vec<u32>,
        stats: &mut BruteStats,
        f: &mut dyn FnMut(&[u32]),
    ) {
        let i = ids.len();
        let k = chain.len();
        let kind = chain.0[i];
        let light_pts = [light];
        let x_pts = [x];
        for &id in self.candidates.for_kind(kind) {
            if ids.last() == Some(&id) {
                continue;
            }
            stats.visited += 1;
            let t = &self.triangles[id as usize];
            let prev: &[Vec3] = match ids.last() {
                None => &light_pts,
                Some(&p) => self.corners(p),
            };
            // Vertex i-1 can now be checked: its next neighbour is `t`.
            if i > 0 {
                let pp: &[Vec3] = if i >= 2 {
                    self.corners(ids[i - 2])
                } else {
                    &light_pts
                };
                let tp = &self.triangles[ids[i - 1] as usize];
                if !side_ok(chain.0[i - 1], tp, pp, &t.p) {
                    continue;
                }
            }
            if i + 1 == k {
                if !side_ok(kind, t, prev, &x_pts) {
                    continue;
                }
                ids.push(id);
                stats.admitted += 1;
                f(ids);
                ids.pop();
            } else {
                ids.push(id);
                self.extend(chain, light, x, ids, stats, f);
                ids.pop();
            }
        }
    }
}
