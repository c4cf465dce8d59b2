//! The per-vertex cost functions: 3 residuals per specular vertex that vanish
//! exactly where the law of reflection or Snell's law holds with the
//! interpolated (Phong) normal.
//!
//! Notation (the talk, "The cost function on path cuts" and "Normalization
//! free form"): `x` the vertex, `w_i = x_prev - x` towards the light,
//! `w_o = x_next - x` towards the receiver, `n` the unnormalized shading
//! normal, `n_g` the geometric normal (points outside).
//!
//! For a refraction the incident medium follows from the side of `x_prev`:
//! outside when `w_i . n_g > 0`. The relative index of the transmission is
//! then `eta_rel = eta` (entering) or `1 / eta` (leaving), and the normal of
//! the normalization-free formula is turned to the incident side.

use nalgebra::{RealField, Vector3};

use crate::math::{Float, Vec3};
use crate::scene::Interaction;

/// Which cost the Newton solver drives to zero (a closed set).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Cost {
    /// The talk's normalization-free cost `C = w_s x w_o`, with the scattered
    /// direction `w_s` scaled by `|w_i| |n|^2 eta_rel` (refraction:
    /// `w_t = -(n.n) w_i + ((w_i.n) - sqrt((w_i.w_i)(n.n)(eta^2-1) + (w_i.n)^2)) n`,
    /// `n` on the incident side; reflection: `w_r = 2 (w_i.n) n - (n.n) w_i`).
    /// Units: length^4 for `|n| = 1`. Zero also for anti-parallel vectors:
    /// acceptance checks the sign.
    #[default]
    NormalizationFree,
    /// Path cuts' generalized half-vector cost `C = n_hat - h/|h|`
    /// (Walter et al. 2009; Wang et al. 2020), `h = w_i_hat + w_o_hat` for
    /// reflection and `h = -(eta_i w_i_hat + eta_o w_o_hat)` for refraction
    /// (oriented to the outside). Dimensionless.
    PathCuts,
}

impl Cost {
    /// Every cost, for benchmarks and tests.
    pub const ALL: [Cost; 2] = [Cost::NormalizationFree, Cost::PathCuts];

    /// The name used in JSON and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Cost::NormalizationFree => "normalization-free",
            Cost::PathCuts => "path-cuts",
        }
    }

    /// The cost named `name` (see [`Cost::name`]).
    pub fn from_name(name: &str) -> Option<Cost> {
        Cost::ALL.into_iter().find(|c| c.name() == name)
    }
}

#[inline]
fn lift<D: RealField + Copy>(v: &Vec3) -> Vector3<D> {
    v.map(|c| nalgebra::convert::<Float, D>(c))
}

/// The 3 residuals of one vertex at `x` between `prev` and `next`, with the
/// unnormalized shading normal `n` and geometric normal `ng`.
///
/// Generic over the scalar so that the same code gives values (`f64`) and
/// forward-mode derivatives (`num_dual::DualSVec64`). A negative square-root
/// argument (total internal reflection) is clamped to zero here so that
/// Newton sees a continuous cost; acceptance rejects such points.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn vertex_residual<D: RealField + Copy>(
    cost: Cost,
    kind: Interaction,
    eta: Float,
    prev: &Vector3<D>,
    x: &Vector3<D>,
    next: &Vector3<D>,
    n: &Vector3<D>,
    ng: &Vec3,
) -> Vector3<D> {
    let wi = prev - x;
    let wo = next - x;
    let ngd: Vector3<D> = lift(ng);
    let outside = wi.dot(&ngd) > D::zero();
    match (cost, kind) {
        (Cost::NormalizationFree, Interaction::Reflect) => {
            let wr = n * (wi.dot(n) * nalgebra::convert::<Float, D>(2.0)) - wi * n.dot(n);
            wr.cross(&wo)
        }
        (Cost::NormalizationFree, Interaction::Refract) => {
            let (nn, eta_rel) = if outside { (*n, eta) } else { (-n, 1.0 / eta) };
            let c = wi.dot(&nn);
            let n2 = nn.dot(&nn);
            let mut arg =
                wi.dot(&wi) * n2 * nalgebra::convert::<Float, D>(eta_rel * eta_rel - 1.0) + c * c;
            if arg < D::zero() {
                arg = D::zero();
            }
            let wt = nn * (c - arg.sqrt()) - wi * n2;
            wt.cross(&wo)
        }
        (Cost::PathCuts, Interaction::Reflect) => {
            let nn = if outside { *n } else { -n };
            let h = wi.normalize() + wo.normalize();
            nn.normalize() - h.normalize()
        }
        (Cost::PathCuts, Interaction::Refract) => {
            let (ei, eo) = if outside { (1.0, eta) } else { (eta, 1.0) };
            let mut h = -(wi.normalize() * nalgebra::convert::<Float, D>(ei)
                + wo.normalize() * nalgebra::convert::<Float, D>(eo));
            // h points to the side of the lower index; n points outside.
            if eta < 1.0 {
                h = -h;
            }
            n.normalize() - h.normalize()
        }
    }
}

/// The physically scattered direction (scaled, not unit) of the incoming
/// `wi = x_prev - x` at a vertex with shading normal `n` and geometric normal
/// `ng`: the mirror direction for `R`, Snell's refraction for `T`; `None`
/// for total internal reflection. The direction points away from the vertex.
pub fn scattered_direction(
    kind: Interaction,
    eta: Float,
    wi: &Vec3,
    n: &Vec3,
    ng: &Vec3,
) -> Option<Vec3> {
    match kind {
        Interaction::Reflect => Some(n * (2.0 * wi.dot(n)) - wi * n.dot(n)),
        Interaction::Refract => {
            let outside = wi.dot(ng) > 0.0;
            let (nn, eta_rel) = if outside { (*n, eta) } else { (-n, 1.0 / eta) };
            let c = wi.dot(&nn);
            let n2 = nn.dot(&nn);
            let arg = wi.dot(wi) * n2 * (eta_rel * eta_rel - 1.0) + c * c;
            if arg < 0.0 {
                return None;
            }
            Some(nn * (c - arg.sqrt()) - wi * n2)
        }
    }
}
