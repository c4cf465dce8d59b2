//! Walking a photon's tuple to its neighbours: when Newton, started from a
//! photon's barycentrics, converges to a path with some vertex just outside
//! its triangle, that vertex belongs on the triangle across the edge it left
//! by. The photon landed near the shading point through a neighbouring cell
//! of the caustic's tuple partition (a tuple's landing region is the
//! intersection of its triangles' preimages, and long chains cut the floor
//! into many small cells), and its tuple differs from the right one only
//! where a vertex crossed an edge.
//!
//! [`Adjacency`] holds each triangle's neighbour across each edge (triangles
//! of one mesh and material sharing both end points, welded by position
//! within [`WELD`] of the scene's extent, so that an unwelded export pairs
//! its edges too);
//! [`Adjacency::step`] moves every vertex that lies outside its triangle to
//! the neighbour across its most violated edge, with the barycentrics of the
//! same point on the neighbour's plane as Newton's next start. The photon
//! finder takes a few such steps (`--photon-walk`) before giving a tuple up.

use std::collections::HashMap;

use crate::math::{Float, Vec3};
use crate::scene::Triangle;

/// The farthest a vertex may lie outside its triangle (its most negative
/// barycentric coordinate) and still be walked: the neighbour across one
/// edge of a triangle of similar size reaches about one triangle beyond that
/// edge. Measured on the sphere at 10^6 photons (128x128, 4 spp), walking
/// only these takes 3x fewer steps than walking every vertex and finds 99.4%
/// of the walked solutions.
const REACH: Float = 1.0;

/// No neighbour across an edge (a boundary, or an edge of three or more
/// triangles).
const NONE: u32 = u32::MAX;

/// Edge-adjacency of a triangle soup.
#[derive(Clone, Debug, Default)]
pub struct Adjacency {
    /// `neighbours[t][e]`: the triangle across the edge opposite vertex `e`
    /// of triangle `t`, or [`NONE`].
    neighbours: Vec<[u32; 3]>,
    /// Edges paired whose end points are not the same bit for bit (welded
    /// within [`WELD`]).
    welded: u64,
}

/// Vertices this close, as a share of the scene's extent (the diagonal of
/// its box), are one for pairing edges: an OBJ or PLY export that repeats
/// a vertex per face, rounded, keeps its edges.
pub const WELD: Float = 1e-7;

/// An edge: its two end points (welded vertex ids, sorted), mesh and material.
type EdgeKey = (u32, u32, u32, u32);

/// Welded vertex ids: points within `tol` of a first-seen representative
/// take its id (a hash grid of cell `tol`, the 27 cells around a point
/// searched), in triangle order, so the ids do not depend on anything else.
/// The welder's cells are this many welding distances wide.
const CELL: Float = 4.0;

struct Welder {
    tol: Float,
    cells: HashMap<[i64; 3], Vec<(Vec3, u32)>>,
    exact: HashMap<[u64; 3], u32>,
    next: u32,
}

impl Welder {
    fn id(&mut self, p: &Vec3) -> u32 {
        let bits = [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        if let Some(&id) = self.exact.get(&bits) {
            return id;
        }
        // Cells of side `CELL tol`: a point within `tol` of `p` lies in
        // `p`'s cell or, along an axis where `p` is within `tol` of the
        // cell's side, in the neighbour across it.
        let side = CELL * self.tol;
        let cell = p.map(|c| (c / side).floor() as i64);
        let reach = |a: usize| {
            let f = p[a] - cell[a] as Float * side;
            (if f < self.tol { -1 } else { 0 })..=(if f > side - self.tol { 1 } else { 0 })
        };
        let mut found = None;
        'search: for dx in reach(0) {
            for dy in reach(1) {
                for dz in reach(2) {
                    let c = [cell.x + dx, cell.y + dy, cell.z + dz];
                    if let Some(reps) = self.cells.get(&c)
                        && let Some(&(_, id)) =
                            reps.iter().find(|(q, _)| (q - p).norm() <= self.tol)
                    {
                        found = Some(id);
                        break 'search;
                    }
                }
            }
        }
        let id = found.unwrap_or_else(|| {
            let id = self.next;
            self.next += 1;
            self.cells
                .entry([cell.x, cell.y, cell.z])
                .or_default()
                .push((*p, id));
            id
        });
        self.exact.insert(bits, id);
        id
    }
}

impl Adjacency {
    /// The adjacency of `triangles` (a hash map of welded vertices, then
    /// the edges sorted by their ends).
    pub fn build(triangles: &[Triangle]) -> Self {
        let (lo, hi) = triangles.iter().flat_map(|t| t.p.iter()).fold(
            (
                Vec3::repeat(Float::INFINITY),
                Vec3::repeat(Float::NEG_INFINITY),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let extent = (hi - lo).norm();
        let tol = if extent.is_finite() && extent > 0.0 {
            WELD * extent
        } else {
            Float::MIN_POSITIVE
        };
        let mut welder = Welder {
            tol,
            cells: HashMap::new(),
            exact: HashMap::new(),
            next: 0,
        };
        // Every triangle's three edges by their welded ends, sorted: the
        // sides of one edge are consecutive, in triangle order.
        let mut edges: Vec<(EdgeKey, u32, u8)> = Vec::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            let ids = tri.p.map(|p| welder.id(&p));
            for e in 0..3 {
                let (a, b) = (ids[(e + 1) % 3], ids[(e + 2) % 3]);
                let (a, b) = (a.min(b), a.max(b));
                edges.push(((a, b, tri.mesh, tri.material), t as u32, e as u8));
            }
        }
        edges.sort_unstable();
        let mut neighbours = vec![[NONE; 3]; triangles.len()];
        let mut welded = 0;
        let ends = |t: u32, e: u8| {
            let p = &triangles[t as usize].p;
            let (a, b) = (p[(e as usize + 1) % 3], p[(e as usize + 2) % 3]);
            [a, b]
        };
        for sides in edges.chunk_by(|x, y| x.0 == y.0) {
            if let [(_, t0, e0), (_, t1, e1)] = *sides {
                neighbours[t0 as usize][e0 as usize] = t1;
                neighbours[t1 as usize][e1 as usize] = t0;
                let ([a0, b0], [a1, b1]) = (ends(t0, e0), ends(t1, e1));
                if !((a0 == b1 && b0 == a1) || (a0 == a1 && b0 == b1)) {
                    welded += 1;
                }
            }
        }
        Adjacency { neighbours, welded }
    }

    /// Edges paired by position within [`WELD`] whose end points differ
    /// bit for bit (0 for a mesh whose shared vertices are shared).
    pub fn welded(&self) -> u64 {
        self.welded
    }

    /// The triangle across the edge opposite vertex `edge` of `t`.
    pub fn neighbour(&self, t: u32, edge: usize) -> Option<u32> {
        let n = *self.neighbours.get(t as usize)?.get(edge)?;
        (n != NONE).then_some(n)
    }

    /// One step of the walk: every vertex `i` whose barycentrics `uv[i]` lie
    /// outside its triangle `ids[i]` by more than `tol` moves to the
    /// neighbour across the edge of its most negative barycentric
    /// coordinate, and `uv[i]` becomes the barycentrics there of the point's
    /// projection onto the neighbour's plane. False (and nothing changed)
    /// when no vertex was outside, or one was outside by more than one
    /// triangle (a barycentric below -1) or had no neighbour.
    pub fn step(
        &self,
        triangles: &[Triangle],
        ids: &mut [u32],
        uv: &mut [[Float; 2]],
        tol: Float,
    ) -> bool {
        let mut moves: Vec<(usize, u32, [Float; 2])> = Vec::new();
        for (i, (&t, &[u, v])) in ids.iter().zip(uv.iter()).enumerate() {
            let w = [1.0 - u - v, u, v];
            let (edge, worst) = (0..3)
                .map(|e| (e, w[e]))
                .fold((0, Float::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
            if worst >= -tol || worst.is_nan() {
                continue;
            }
            if worst < -REACH {
                return false;
            }
            let Some(n) = self.neighbour(t, edge) else {
                return false;
            };
            let x = triangles[t as usize].point(u, v);
            moves.push((i, n, barycentrics(&triangles[n as usize], x)));
        }
        for &(i, n, b) in &moves {
            ids[i] = n;
            uv[i] = b;
        }
        !moves.is_empty()
    }
}

/// The barycentrics `(u, v)` of the projection of `x` onto the plane of
/// `t`: the least-squares solution of `p0 + u e1 + v e2 = x`.
fn barycentrics(t: &Triangle, x: Vec3) -> [Float; 2] {
    let (e1, e2, d) = (t.p[1] - t.p[0], t.p[2] - t.p[0], x - t.p[0]);
    let (a, b, c) = (e1.dot(&e1), e1.dot(&e2), e2.dot(&e2));
    let (r1, r2) = (e1.dot(&d), e2.dot(&d));
    let det = a * c - b * b;
    [(c * r1 - b * r2) / det, (a * r2 - b * r1) / det]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::generate::mesh::MeshData;

    fn grid_triangles(n: u32) -> Vec<Triangle> {
        let m = MeshData::grid(n, n, false, |s, t| {
            (Vec3::new(s, 0.0, t), Vec3::new(0.0, 1.0, 0.0))
        });
        m.indices
            .iter()
            .map(|f| Triangle {
                p: f.map(|i| m.positions[i as usize]),
                n: f.map(|i| m.normals[i as usize]),
                material: 0,
                mesh: 0,
            })
            .collect()
    }

    #[test]
    fn neighbours_are_mutual_and_share_an_edge() {
        let tris = grid_triangles(4);
        let adj = Adjacency::build(&tris);
        let mut interior = 0;
        for (t, tri) in tris.iter().enumerate() {
            for e in 0..3 {
                let Some(n) = adj.neighbour(t as u32, e) else {
                    continue;
                };
                interior += 1;
                let other = &tris[n as usize];
                // The shared edge's two end points are corners of both.
                for p in [tri.p[(e + 1) % 3], tri.p[(e + 2) % 3]] {
                    assert!(other.p.contains(&p));
                }
                assert!((0..3).any(|f| adj.neighbour(n, f) == Some(t as u32)));
            }
        }
        // A 4 x 4 grid of quads has 2 * 16 triangles and 3 * 16 + ... interior
        // edges: 16 diagonals + 2 * 4 * 3 grid lines = 40, each seen twice.
        assert_eq!(interior, 80);
    }

    /// An unwelded export (each face's vertices nudged by up to 1e-9 of
    /// the extent, as a rounding exporter leaves them) keeps every interior
    /// edge, all counted as welded; a gap of 1e-3 is a border.
    #[test]
    fn unwelded_vertices_pair_their_edges() {
        let exact = Adjacency::build(&grid_triangles(4));
        assert_eq!(exact.welded(), 0);
        let mut rng = crate::math::Pcg32::new(9, 0);
        let mut nudged = grid_triangles(4);
        for t in &mut nudged {
            for p in &mut t.p {
                *p += Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 1e-9;
            }
        }
        let welded = Adjacency::build(&nudged);
        assert_eq!(welded.neighbours, exact.neighbours);
        assert_eq!(welded.welded(), 40);
        let mut apart = grid_triangles(4);
        for p in &mut apart[0].p {
            *p += Vec3::new(0.0, 1e-3, 0.0);
        }
        let gap = Adjacency::build(&apart);
        assert!((0..3).all(|e| gap.neighbour(0, e).is_none()));
    }

    #[test]
    fn a_step_lands_the_point_in_the_neighbour() {
        let tris = grid_triangles(4);
        let adj = Adjacency::build(&tris);
        // A point of the plane, as barycentrics of triangle 5 (outside it
        // but inside the grid), walks to the triangle that holds it.
        let mut rng = crate::math::Pcg32::new(3, 0);
        let mut arrived = 0;
        for _ in 0..200 {
            let mut ids = [5u32];
            let mut uv = [[rng.uniform() * 2.0 - 0.5, rng.uniform() * 2.0 - 0.5]];
            let x = tris[5].point(uv[0][0], uv[0][1]);
            let inside = |t: u32, q: [Float; 2]| {
                q[0] >= -1e-12 && q[1] >= -1e-12 && q[0] + q[1] <= 1.0 + 1e-12 && t < 32
            };
            for _ in 0..8 {
                if !adj.step(&tris, &mut ids, &mut uv, 1e-12) {
                    break;
                }
                // The step keeps the point: same position on the new triangle.
                let y = tris[ids[0] as usize].point(uv[0][0], uv[0][1]);
                assert!((y - x).norm() < 1e-12, "{y:?} vs {x:?}");
            }
            if inside(ids[0], uv[0]) {
                arrived += 1;
            }
        }
        // Points beyond the grid's boundary stop there; most arrive.
        assert!(arrived > 100, "{arrived} of 200");
    }
}
