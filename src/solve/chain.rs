//! The per-tuple problem of stage 2: two fixed endpoints and k specular
//! vertices, each on its own triangle, parameterized by barycentrics.
//!
//! A vertex with barycentrics `(u, v)` on a triangle `(P0, P1, P2)` with
//! vertex normals `(N0, N1, N2)` is `x = (1-u-v) P0 + u P1 + v P2` (scene
//! units) with the Phong shading normal `n = (1-u-v) N0 + u N1 + v N2`, left
//! unnormalized (the talk, "Assumptions for path cuts"). The geometric normal
//! `(P1-P0) x (P2-P0)` points *outside*: for a refraction, `eta` is the index
//! inside divided by the index outside.

use crate::math::{Float, Vec3};
use crate::scene::{Interaction, Triangle};

/// One specular vertex of a chain: its triangle and how it scatters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpecularVertex {
    /// Reflection `R` or refraction `T`.
    pub kind: Interaction,
    /// Relative index of refraction, inside over outside (ignored for `R`).
    pub eta: Float,
    /// Vertex positions `P0, P1, P2` (scene units).
    pub p: [Vec3; 3],
    /// Vertex normals `N0, N1, N2`, used exactly as given (not renormalized).
    pub n: [Vec3; 3],
}

impl SpecularVertex {
    /// A vertex on the triangle `p` with vertex normals `n`.
    pub fn new(kind: Interaction, eta: Float, p: [Vec3; 3], n: [Vec3; 3]) -> Self {
        SpecularVertex { kind, eta, p, n }
    }

    /// A vertex on a scene triangle.
    pub fn from_triangle(t: &Triangle, kind: Interaction, eta: Float) -> Self {
        SpecularVertex {
            kind,
            eta,
            p: t.p,
            n: t.n,
        }
    }

    /// The point `(1-u-v) P0 + u P1 + v P2`.
    #[inline]
    pub fn point(&self, u: Float, v: Float) -> Vec3 {
        self.p[0] + (self.p[1] - self.p[0]) * u + (self.p[2] - self.p[0]) * v
    }

    /// The unnormalized Phong normal `(1-u-v) N0 + u N1 + v N2`.
    #[inline]
    pub fn shading_normal(&self, u: Float, v: Float) -> Vec3 {
        self.n[0] + (self.n[1] - self.n[0]) * u + (self.n[2] - self.n[0]) * v
    }

    /// The unnormalized geometric normal `(P1-P0) x (P2-P0)` (points outside).
    #[inline]
    pub fn geometric_normal(&self) -> Vec3 {
        (self.p[1] - self.p[0]).cross(&(self.p[2] - self.p[0]))
    }

    /// The longest edge: the triangle's size for tolerances (scene units).
    pub fn size(&self) -> Float {
        (self.p[1] - self.p[0])
            .norm()
            .max((self.p[2] - self.p[1]).norm())
            .max((self.p[0] - self.p[2]).norm())
    }
}

/// One tuple to solve: the light `start`, the diffuse point `end`, and the
/// specular vertices between them, light side first.
///
/// Reusable in a hot loop: clear `vertices` and push the next tuple's.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Problem {
    /// The fixed first endpoint (the light), scene units.
    pub start: Vec3,
    /// The fixed last endpoint (the diffuse shading point), scene units.
    pub end: Vec3,
    /// The specular vertices, light side first.
    pub vertices: Vec<SpecularVertex>,
}

impl Problem {
    /// A problem between `start` and `end` with the given vertices.
    pub fn new(start: Vec3, end: Vec3, vertices: Vec<SpecularVertex>) -> Self {
        Problem {
            start,
            end,
            vertices,
        }
    }

    /// The same chain traversed the other way (light and receiver swapped,
    /// vertices in reverse order): a specular path read backwards is a
    /// specular path (reciprocity), so the two share their solutions, each
    /// vertex at the same barycentrics.
    pub fn reversed(&self) -> Problem {
        Problem {
            start: self.end,
            end: self.start,
            vertices: self.vertices.iter().rev().cloned().collect(),
        }
    }

    /// The number k of specular vertices.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// True when there is no specular vertex.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }

    /// The diagonal of the box around the endpoints and every triangle
    /// vertex: a length scale for [`super::SolveOptions::length_scale`].
    pub fn extent(&self) -> Float {
        let mut lo = self.start.inf(&self.end);
        let mut hi = self.start.sup(&self.end);
        for v in &self.vertices {
            for p in &v.p {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        }
        (hi - lo).norm()
    }

    /// The vertex positions at barycentrics `uv` (one `[u, v]` per vertex),
    /// written into `out` (cleared first).
    pub fn points_into(&self, uv: &[[Float; 2]], out: &mut Vec<Vec3>) {
        out.clear();
        out.extend(
            self.vertices
                .iter()
                .zip(uv)
                .map(|(vx, q)| vx.point(q[0], q[1])),
        );
    }

    /// The vertex positions at barycentrics `uv`.
    pub fn points(&self, uv: &[[Float; 2]]) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(uv.len());
        self.points_into(uv, &mut out);
        out
    }

    /// Position `i` of the whole path `start, x_1 .. x_k, end` given the
    /// specular vertices' positions `points` (`i` in `0..=k+1`).
    #[inline]
    pub(crate) fn path_point(&self, points: &[Vec3], i: usize) -> Vec3 {
        if i == 0 {
            self.start
        } else if i > points.len() {
            self.end
        } else {
            points[i - 1]
        }
    }
}
