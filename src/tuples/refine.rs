//! Barycentric refinement of a triangle tuple ([`Variant::Refined`]): a
//! branch and bound over the product of the triangles' barycentric domains.
//!
//! A leaf tuple of path cuts is checked with each triangle's whole box of
//! positions and of Phong normals. Those boxes are as large as the
//! triangles, and a direction between two such boxes spans a wide cone, so
//! many tuples pass that hold no path (the talk's "bad news"). Here each
//! triangle is split into 4 sub-triangles at its edge midpoints (in
//! barycentric coordinates `(u, v)` of `p = p0 + u (p1 - p0) + v (p2 - p0)`),
//! recursively; a piece's positions are the convex hull of its 3 corners
//! (the map `(u, v) -> p` is affine) and its unnormalized Phong normals
//! `n0 + u (n1 - n0) + v (n2 - n0)` (the solver's, `solve::chain`) are the
//! convex hull of the normals at its corners, so the boxes of the corners
//! bound the piece exactly. Every check of the traversal runs on the piece
//! tuple (the plane-side tests with the neighbours' piece corners, then the
//! interval checks in specialised arithmetic), and the triangle tuple is
//! admitted as soon as one tuple of pieces at the finest level survives.
//! After those checks each piece tuple also goes through the critical cone
//! of refraction ([`crate::interval::critical`]) on the generators between
//! the pieces' exact corners, which, unlike [`cone_box`], also bounds the
//! directions between pieces that share an edge.
//!
//! Conservative: the pieces of a triangle cover it (shared midpoints are the
//! same floating-point numbers), each box is padded for the rounding of the
//! corner evaluation and for the solver's barycentric tolerance
//! (`solve::SolveOptions::barycentric_tolerance`, `1e-9`), and when the
//! search exceeds its budget the tuple is admitted.

#[cfg(doc)]
use crate::interval::Variant;
use crate::interval::{CriticalCone, IVec3, Interval, Region, admissible_directions, critical_cut};
use crate::math::{Aabb, Float, Vec3};
use crate::scene::{ChainType, Interaction, Triangle};

use super::path_cuts::{PathCutStats, PathCuts, TriangleTuple};

/// The finest level of a piece: a piece at level `L` spans `2^-L` of its
/// triangle's extent.
pub const MAX_LEVEL: u8 = 3;

/// The most piece tuples checked for one triangle tuple; past it the tuple
/// is admitted (never cut on an unfinished search).
pub const BUDGET: u64 = 1024;

/// The barycentric margin the boxes are padded by (above the solver's
/// acceptance tolerance of `1e-9`).
const BARY_PAD: Float = 4e-9;

/// A piece of a triangle: the barycentric `(u, v)` of its 3 corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Piece {
    /// Corners in barycentric coordinates `(u, v)`.
    pub uv: [[Float; 2]; 3],
    /// How many times the triangle was split to get it.
    pub level: u8,
}

impl Piece {
    /// The whole triangle: corners `(0,0)`, `(1,0)`, `(0,1)`.
    pub const WHOLE: Piece = Piece {
        uv: [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        level: 0,
    };

    /// The 4 pieces at the edge midpoints (3 corner pieces and the middle
    /// one); their union is `self`.
    pub fn split(&self) -> [Piece; 4] {
        let mid = |a: [Float; 2], b: [Float; 2]| [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
        let [c0, c1, c2] = self.uv;
        let (m01, m12, m20) = (mid(c0, c1), mid(c1, c2), mid(c2, c0));
        let level = self.level + 1;
        [
            [c0, m01, m20],
            [m01, c1, m12],
            [m20, m12, c2],
            [m01, m12, m20],
        ]
        .map(|uv| Piece { uv, level })
    }

    /// The positions of the corners on `t` (rounded; see [`Piece::bounds`]).
    pub fn corners(&self, t: &Triangle) -> [Vec3; 3] {
        let (e1, e2) = (t.p[1] - t.p[0], t.p[2] - t.p[0]);
        self.uv.map(|[u, v]| t.p[0] + e1 * u + e2 * v)
    }

    /// The exact corners of the piece on `t` as tight interval boxes: the
    /// triangle's own vertices where the piece has them, else
    /// `p0 + u (p1 - p0) + v (p2 - p0)` evaluated outward-rounded.
    pub fn corner_boxes(&self, t: &Triangle) -> [IVec3; 3] {
        let p = t.p.map(|q| IVec3::from_point(&q));
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        self.uv.map(|[u, v]| match (u, v) {
            (0.0, 0.0) => p[0],
            (1.0, 0.0) => p[1],
            (0.0, 1.0) => p[2],
            _ => p[0] + e1.scale_f(u) + e2.scale_f(v),
        })
    }

    /// Boxes holding every position and every unnormalized Phong normal of
    /// the piece on `t`, padded by the rounding of the corner evaluation
    /// (a few ulps of the largest magnitude involved) and by a barycentric
    /// margin of `BARY_PAD` (4e-9) times the triangle's extent.
    pub fn bounds(&self, t: &Triangle) -> (Aabb, Aabb) {
        let (e1, e2) = (t.p[1] - t.p[0], t.p[2] - t.p[0]);
        let (d1, d2) = (t.n[1] - t.n[0], t.n[2] - t.n[0]);
        let mut x = Aabb::EMPTY;
        let mut n = Aabb::EMPTY;
        for [u, v] in self.uv {
            x = x.union_point(&(t.p[0] + e1 * u + e2 * v));
            n = n.union_point(&(t.n[0] + d1 * u + d2 * v));
        }
        let pad = |b: Aabb, base: &[Vec3; 3], span: Float| {
            let mag = base.iter().map(|p| p.amax()).fold(0.0, Float::max) + span;
            let r = 16.0 * Float::EPSILON * mag + BARY_PAD * span + 1e-300;
            let r = Vec3::new(r, r, r);
            Aabb {
                min: b.min - r,
                max: b.max + r,
            }
        };
        let xs = e1.amax() + e2.amax();
        let ns = d1.amax() + d2.amax();
        (pad(x, &t.p, xs), pad(n, &t.n, ns))
    }
}

/// True when every component of `v` is the exact number 0.
fn exactly_zero(v: &IVec3) -> bool {
    v.0.iter().all(|c| c.inf() == 0.0 && c.sup() == 0.0)
}

/// A box holding a positive multiple of every direction `q - p` with `p`
/// in the convex hull of the boxes `ps` and `q` in that of `qs`, `p != q`.
///
/// `conv(Q) - conv(P) = conv{q_j - p_i}`, so a nonzero `q - p` is a
/// positive combination of the nonzero generators `g = q_j - p_i`. With an
/// axis `c` such that every `g . c > 0` (certified in interval arithmetic),
/// the scaled generators `g / (g . c)` lie in the plane `d . c = 1`, and
/// every direction of the cone has a positive multiple in their convex
/// hull, hence in the box of their interval bounds. A generator that is
/// exactly 0 (two pieces sharing an exact triangle vertex) adds nothing;
/// one that only may be 0, or no certified axis, gives `None`. This is the
/// cone of unit directions between two triangles, far tighter than the
/// difference of their boxes when the triangles touch: then the box
/// difference holds 0 and bounds nothing.
pub fn cone_box(ps: &[IVec3], qs: &[IVec3]) -> Option<IVec3> {
    let mut gens: Vec<IVec3> = Vec::with_capacity(ps.len() * qs.len());
    for p in ps {
        for q in qs {
            let g = *q - *p;
            if exactly_zero(&g) {
                continue;
            }
            if g.contains_zero() {
                return None;
            }
            gens.push(g);
        }
    }
    let mut c = Vec3::zeros();
    for g in &gens {
        c += Vec3::new(g.0[0].mid(), g.0[1].mid(), g.0[2].mid());
    }
    let len = c.norm();
    if gens.is_empty() || len.is_nan() || len <= 0.0 || !len.is_finite() {
        return None;
    }
    let ci = IVec3::from_point(&(c / len));
    let mut hull: Option<IVec3> = None;
    for g in &gens {
        let s: Interval = g.dot(&ci);
        if s.is_empty() || s.inf() <= 0.0 {
            return None;
        }
        let h = IVec3(g.0.map(|x| x / s));
        hull = Some(match hull {
            None => h,
            Some(b) => b.hull(&h),
        });
    }
    hull
}

/// The 8 corners of a box (the 1 point of a point) as interval points.
fn region_corners(r: &Region) -> Vec<IVec3> {
    match r {
        Region::Point(p) => vec![IVec3::from_point(p)],
        Region::Box(b) => (0..8)
            .map(|c| {
                IVec3::from_point(&Vec3::new(
                    if c & 1 == 0 { b.min.x } else { b.max.x },
                    if c & 2 == 0 { b.min.y } else { b.max.y },
                    if c & 4 == 0 { b.min.z } else { b.max.z },
                ))
            })
            .collect(),
    }
}

/// The region `r` as an interval box.
fn region_box(r: &Region) -> IVec3 {
    match r {
        Region::Point(p) => IVec3::from_point(p),
        Region::Box(b) => IVec3::from_aabb(b),
    }
}

/// The generators `q - p` of the directions from the corners `here` to the
/// corners `other` (see [`crate::interval::misses_cone`]).
fn generators(here: &[IVec3], other: &[IVec3]) -> Vec<IVec3> {
    let mut g = Vec::with_capacity(here.len() * other.len());
    for p in here {
        for q in other {
            g.push(*q - *p);
        }
    }
    g
}

/// A length below the solver's shortest accepted segment,
/// `1e-12 * length_scale` with `length_scale` the scene's diagonal
/// (`solve::accept`): half of `1e-12` times the diagonal of the tuple's
/// triangles, which lie in the scene.
fn min_segment(tris: &[&Triangle]) -> Float {
    let b = tris.iter().fold(Aabb::EMPTY, |b, t| b.union(&t.bounds()));
    0.5e-12 * b.diagonal()
}

/// The exact geometric normal `(p1 - p0) x (p2 - p0)` of `t` as a box.
fn geometric_normal(t: &Triangle) -> IVec3 {
    let p = t.p.map(|q| IVec3::from_point(&q));
    (p[1] - p[0]).cross(&(p[2] - p[0]))
}

impl PathCuts<'_> {
    /// The critical-cone test ([`crate::interval::critical`]) of every
    /// refraction vertex of a tuple of pieces, given by their exact corner
    /// boxes `corners`, Phong-normal boxes `normals` and their triangles'
    /// geometric normals `ng`, between the corners of the light and of the
    /// end region. True when some vertex is cut.
    #[allow(clippy::too_many_arguments)]
    fn critical_pieces(
        &self,
        chain: &ChainType,
        trees: &[u16],
        corners: &[[IVec3; 3]],
        normals: &[Aabb],
        ng: &[IVec3],
        ends: [&[IVec3]; 2],
        min_len: Float,
    ) -> bool {
        let k = corners.len();
        (0..k).any(|i| {
            if chain.0[i] != Interaction::Refract {
                return false;
            }
            let Some(cone) = CriticalCone::new(self.hierarchy.trees[trees[i] as usize].ior) else {
                return false;
            };
            let prev: &[IVec3] = if i == 0 { ends[0] } else { &corners[i - 1] };
            let next: &[IVec3] = if i + 1 == k { ends[1] } else { &corners[i + 1] };
            let wi = generators(&corners[i], prev);
            let wo = generators(&corners[i], next);
            critical_cut(&cone, &wi, &wo, &normals[i], Some(&ng[i]), min_len)
        })
    }

    /// The critical-cone test on a tuple of whole triangles `ids` (of
    /// trees `trees`) between `light` and `end`; true when some vertex is
    /// cut. Normal boxes padded as in [`Piece::bounds`].
    pub(super) fn critical_cuts_triangles(&self, q: TriangleTuple<'_>) -> bool {
        if !q.chain.0.contains(&Interaction::Refract) {
            return false;
        }
        let tris: Vec<&Triangle> = q.ids.iter().map(|&i| &self.triangles[i as usize]).collect();
        let corners: Vec<[IVec3; 3]> = tris.iter().map(|t| Piece::WHOLE.corner_boxes(t)).collect();
        let normals: Vec<Aabb> = tris.iter().map(|t| Piece::WHOLE.bounds(t).1).collect();
        let ng: Vec<IVec3> = tris.iter().map(|t| geometric_normal(t)).collect();
        let (lc, ec) = (region_corners(q.light), region_corners(q.end));
        self.critical_pieces(
            q.chain,
            q.trees,
            &corners,
            &normals,
            &ng,
            [&lc, &ec],
            min_segment(&tris),
        )
    }

    /// The checks of a tuple of pieces: for each vertex the directions to
    /// its neighbours as [`cone_box`]es (falling back to the difference of
    /// boxes), its Phong-normal box, and [`admissible_directions`]; an R
    /// vertex may scatter off either side. True when no vertex is cut.
    fn pieces_pass(
        &self,
        chain: &ChainType,
        trees: &[u16],
        corners: &[[IVec3; 3]],
        boxes: &[(Aabb, Aabb)],
        ends: [(&Region, &[IVec3]); 2],
    ) -> bool {
        let [(light_r, light), (end_r, end)] = ends;
        let k = corners.len();
        (0..k).all(|i| {
            let here = &corners[i];
            let xb = IVec3::from_aabb(&boxes[i].0);
            let dir =
                |other: &[IVec3], fallback: IVec3| cone_box(here, other).unwrap_or(fallback - xb);
            let wi = if i == 0 {
                dir(light, region_box(light_r))
            } else {
                dir(&corners[i - 1], IVec3::from_aabb(&boxes[i - 1].0))
            };
            let wo = if i + 1 == k {
                dir(end, region_box(end_r))
            } else {
                dir(&corners[i + 1], IVec3::from_aabb(&boxes[i + 1].0))
            };
            let kind = chain.0[i];
            let ior = self.hierarchy.trees[trees[i] as usize].ior;
            let n = boxes[i].1;
            let ok =
                |n: &Aabb| !admissible_directions(self.variant, kind, ior, &wi, n, &wo).is_cut();
            ok(&n)
                || (kind == Interaction::Reflect
                    && ok(&Aabb {
                        min: -n.max,
                        max: -n.min,
                    }))
        })
    }

    /// Whether some tuple of pieces of the triangles `ids` (of trees
    /// `trees`) at level [`MAX_LEVEL`] passes every check between `light`
    /// and `end`; true also when the search exceeds [`BUDGET`]. The tuple
    /// of whole triangles is checked again here, with cones of directions.
    pub(super) fn refine_admits(&self, q: TriangleTuple<'_>, stats: &mut PathCutStats) -> bool {
        let k = q.ids.len();
        let tris: Vec<&Triangle> = q.ids.iter().map(|&i| &self.triangles[i as usize]).collect();
        let (lc, ec) = (region_corners(q.light), region_corners(q.end));
        let ng: Vec<IVec3> = tris.iter().map(|t| geometric_normal(t)).collect();
        let min_len = min_segment(&tris);
        let has_refraction = q.chain.0.contains(&Interaction::Refract);
        let mut normals: Vec<Aabb> = Vec::with_capacity(k);
        // A stack of piece tuples, flattened with stride k.
        let mut stack: Vec<Piece> = vec![Piece::WHOLE; k];
        let mut tuple: Vec<Piece> = Vec::with_capacity(k);
        let mut boxes: Vec<(Aabb, Aabb)> = Vec::with_capacity(k);
        let mut corners: Vec<[Vec3; 3]> = Vec::with_capacity(k);
        let mut exact: Vec<[IVec3; 3]> = Vec::with_capacity(k);
        let mut checked: u64 = 0;
        while stack.len() >= k {
            tuple.clear();
            tuple.extend_from_slice(&stack[stack.len() - k..]);
            stack.truncate(stack.len() - k);
            boxes.clear();
            corners.clear();
            exact.clear();
            for (p, t) in tuple.iter().zip(&tris) {
                boxes.push(p.bounds(t));
                corners.push(p.corners(t));
                exact.push(p.corner_boxes(t));
            }
            checked += 1;
            stats.refine_checks += 1;
            if checked > BUDGET {
                return true;
            }
            if !self.plane_sides_ok(q.chain, &corners, q.ids, q.light, q.end) {
                continue;
            }
            if !self.pieces_pass(
                q.chain,
                q.trees,
                &exact,
                &boxes,
                [(q.light, &lc), (q.end, &ec)],
            ) {
                continue;
            }
            if has_refraction {
                normals.clear();
                normals.extend(boxes.iter().map(|b| b.1));
                if self.critical_pieces(
                    q.chain,
                    q.trees,
                    &exact,
                    &normals,
                    &ng,
                    [&lc, &ec],
                    min_len,
                ) {
                    stats.refine_cut_critical += 1;
                    continue;
                }
            }
            // Split the coarsest piece with the largest box.
            let mut pick: Option<usize> = None;
            let mut best = -1.0;
            for (i, p) in tuple.iter().enumerate() {
                if p.level < MAX_LEVEL && boxes[i].0.diagonal() > best {
                    best = boxes[i].0.diagonal();
                    pick = Some(i);
                }
            }
            let Some(i) = pick else {
                return true;
            };
            for c in tuple[i].split() {
                let at = stack.len();
                stack.extend_from_slice(&tuple);
                stack[at + i] = c;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;

    fn triangle(rng: &mut Pcg32) -> Triangle {
        let mut r = || Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 4.0;
        let p = [r(), r(), r()];
        let n = [r(), r(), r()];
        Triangle {
            p,
            n,
            material: 0,
            mesh: 0,
        }
    }

    /// Every point of a triangle lies in some piece at every level, and
    /// every piece's boxes hold its points and Phong normals (random
    /// barycentrics, seeded).
    #[test]
    fn pieces_cover_and_bound() {
        let mut rng = Pcg32::new(7, 3);
        for _ in 0..20 {
            let t = triangle(&mut rng);
            let mut pieces = vec![Piece::WHOLE];
            for _ in 0..3 {
                pieces = pieces.iter().flat_map(|p| p.split()).collect();
            }
            assert_eq!(pieces.len(), 64);
            for _ in 0..200 {
                let (mut u, mut v) = (rng.uniform(), rng.uniform());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                let x = t.p[0] + (t.p[1] - t.p[0]) * u + (t.p[2] - t.p[0]) * v;
                let n = t.n[0] + (t.n[1] - t.n[0]) * u + (t.n[2] - t.n[0]) * v;
                let holder = pieces.iter().find(|p| {
                    let [a, b, c] = p.uv;
                    // Barycentric containment of (u, v) in the piece.
                    let cross = |o: [Float; 2], p: [Float; 2], q: [Float; 2]| {
                        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
                    };
                    let w = [u, v];
                    let s = [cross(a, b, w), cross(b, c, w), cross(c, a, w)];
                    s.iter().all(|&x| x >= -1e-15) || s.iter().all(|&x| x <= 1e-15)
                });
                let p = holder.expect("a point of the triangle in no piece");
                let (bx, bn) = p.bounds(&t);
                assert!(bx.contains(&x), "position {x:?} outside {bx:?}");
                assert!(bn.contains(&n), "normal {n:?} outside {bn:?}");
            }
        }
    }

    /// Every direction between a point of one random triangle and a point
    /// of another (sharing a vertex half of the time) has a positive
    /// multiple in their [`cone_box`] (seeded).
    #[test]
    fn cone_box_encloses_directions() {
        let mut rng = Pcg32::new(11, 5);
        let mut boxed = 0;
        for case in 0..200 {
            let a = triangle(&mut rng);
            let mut b = triangle(&mut rng);
            if case % 2 == 0 {
                b.p[0] = a.p[1];
            }
            let ps = Piece::WHOLE.corner_boxes(&a);
            let qs = Piece::WHOLE.corner_boxes(&b);
            let Some(cone) = cone_box(&ps, &qs) else {
                continue;
            };
            boxed += 1;
            let sample = |t: &Triangle, rng: &mut Pcg32| {
                let (mut u, mut v) = (rng.uniform(), rng.uniform());
                if u + v > 1.0 {
                    (u, v) = (1.0 - u, 1.0 - v);
                }
                t.p[0] + (t.p[1] - t.p[0]) * u + (t.p[2] - t.p[0]) * v
            };
            for _ in 0..100 {
                let d = sample(&b, &mut rng) - sample(&a, &mut rng);
                // The set of t > 0 with t d in the box must be non-empty.
                let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
                for k in 0..3 {
                    let (bl, bh) = (cone.0[k].inf(), cone.0[k].sup());
                    if d[k] == 0.0 {
                        assert!(bl <= 0.0 && bh >= 0.0, "{d:?} not in {cone:?}");
                    } else {
                        let (t0, t1) = (bl / d[k], bh / d[k]);
                        lo = lo.max(t0.min(t1));
                        hi = hi.min(t0.max(t1));
                    }
                }
                assert!(lo <= hi * (1.0 + 1e-9) && hi > 0.0, "{d:?} not in {cone:?}");
            }
        }
        assert!(boxed > 50, "only {boxed} cones were bounded");
    }
}
