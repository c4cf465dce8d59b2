//! The generalized geometric term `|d omega / d A_x|`: how a solid angle of
//! emission at the light maps onto area at the receiver through the whole
//! specular chain (Phong normals' variation included).
//!
//! With no specular vertex it is `cos(theta_x) / d^2`. The irradiance that a
//! point light of intensity `I` (W/sr) delivers through one solved chain is
//! `E = I * prod(F_i) * |d omega / d A_x|` (W/m^2); see the field notes and
//! the appendix of the talk ("Illustration of the generalized geometric term").
//!
//! Two independent computations, which tests require to agree:
//!
//! 1. [`by_tracing`]: perturb the emission direction with two parameters
//!    `omega(a, b) = normalize(omega_0 + a s + b t)` (so `d omega = da db` at
//!    0), trace the ray through each triangle's plane with its interpolated
//!    normal (forward-mode autodiff with `num-dual`), and intersect the
//!    receiver's tangent plane: `|d omega / d A| = 1 / |dX/da x dX/db|`.
//! 2. `by_implicit_function` (in `implicit.rs`): the implicit-function theorem on the
//!    solver's constraint `C(u, x_end) = 0`.

use nalgebra::{Const, U1, Vector3};
use num_dual::{Derivative, DualNum, DualSVec64};

use crate::math::{Float, Frame, Vec3};
use crate::scene::Interaction;
use crate::solve::SpecularVertex;

type D2 = DualSVec64<2>;
type V2 = Vector3<D2>;

fn lift(v: &Vec3) -> V2 {
    v.map(D2::from_re)
}

/// Why the differential trace could not be completed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceError {
    /// The ray runs parallel to a triangle's or the receiver's plane.
    Parallel,
    /// Total internal reflection at a refraction.
    TotalInternalReflection,
    /// The interpolated normal vanished.
    ZeroNormal,
}

/// Intersects the line `o + t d` with the plane through `p` with normal `n`.
fn hit_plane(o: &V2, d: &V2, p: &Vec3, n: &Vec3) -> Result<V2, TraceError> {
    let nd = lift(n);
    let denom = d.dot(&nd);
    if denom.re.abs() < 1e-300 {
        return Err(TraceError::Parallel);
    }
    let t = (lift(p) - o).dot(&nd) / denom;
    Ok(o + d * t)
}

/// Scatters direction `d` (unit, travelling towards the surface) at the
/// point `x` of vertex `v`, with its interpolated normal at `x`.
fn scatter(v: &SpecularVertex, x: &V2, d: &V2) -> Result<V2, TraceError> {
    let e1 = v.p[1] - v.p[0];
    let e2 = v.p[2] - v.p[0];
    let ng = e1.cross(&e2);
    let inv = 1.0 / ng.norm_squared();
    let q = x - lift(&v.p[0]);
    let u = q.cross(&lift(&e2)).dot(&lift(&ng)) * inv;
    let w = lift(&e1).cross(&q).dot(&lift(&ng)) * inv;
    let n = lift(&v.n[0]) + lift(&(v.n[1] - v.n[0])) * u + lift(&(v.n[2] - v.n[0])) * w;
    let len = n.norm();
    if len.re == 0.0 {
        return Err(TraceError::ZeroNormal);
    }
    let mut n = n / len;
    // Orient the normal against the incoming direction.
    let mut cos_i = -d.dot(&n);
    if cos_i.re < 0.0 {
        n = -n;
        cos_i = -cos_i;
    }
    match v.kind {
        Interaction::Reflect => Ok(d + n * (cos_i * 2.0)),
        Interaction::Refract => {
            // Entering when travelling against the geometric normal.
            let entering = d.dot(&lift(&ng)).re < 0.0;
            let eta = if entering { v.eta } else { 1.0 / v.eta };
            let sin2_t = (D2::from_re(1.0) - cos_i * cos_i) / (eta * eta);
            if sin2_t.re >= 1.0 {
                return Err(TraceError::TotalInternalReflection);
            }
            let cos_t = (D2::from_re(1.0) - sin2_t).sqrt();
            let inv = D2::from_re(1.0 / eta);
            Ok(d * inv + n * (cos_i * inv - cos_t))
        }
    }
}

/// `|d omega / d A_x|` of the solved chain `light -> points[0] -> ... ->
/// points[k-1] -> x` by differentiating the traced chain (method 1).
///
/// `vertices[i]` is the triangle and interaction of `points[i]`; `nx` is the
/// receiver's geometric normal at `x` (area is measured on its tangent
/// plane). Units: 1/length^2 (steradian per unit area).
pub fn by_tracing(
    light: Vec3,
    vertices: &[SpecularVertex],
    points: &[Vec3],
    x: Vec3,
    nx: Vec3,
) -> Result<Float, TraceError> {
    let first = points.first().copied().unwrap_or(x);
    let w0 = (first - light).normalize();
    let f = Frame::from_normal(w0);
    let a = D2::new(0.0, Derivative::derivative_generic(Const::<2>, U1, 0));
    let b = D2::new(0.0, Derivative::derivative_generic(Const::<2>, U1, 1));
    let dir = lift(&w0) + lift(&f.s) * a + lift(&f.t) * b;
    let mut d = dir / dir.norm();
    let mut o = lift(&light);
    for (v, p) in vertices.iter().zip(points) {
        let ng = v.geometric_normal();
        let hit = hit_plane(&o, &d, p, &ng)?;
        let nd = scatter(v, &hit, &d)?;
        d = nd / nd.norm();
        o = hit;
    }
    let end = hit_plane(&o, &d, &x, &nx)?;
    let g = end.map(|c| c.eps.unwrap_generic(Const::<2>, U1));
    let da = Vec3::new(g.x[0], g.y[0], g.z[0]);
    let db = Vec3::new(g.x[1], g.y[1], g.z[1]);
    let area = da.cross(&db).norm();
    if area == 0.0 {
        return Ok(Float::INFINITY);
    }
    Ok(1.0 / area)
}
