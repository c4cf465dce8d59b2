//! The energy a solved specular path carries to its diffuse end point.
//!
//! Irradiance at `x` through one solution (field notes, "The problem"):
//!
//! `E = I * prod_i F_i C_i * |d omega / d A_x|`  (W/m^2)
//!
//! with `I` the light's intensity (W/sr), `F_i` each vertex's Fresnel factor
//! ([`fresnel`]), `C_i` its shading-normal correction
//! ([`crate::transport::shading_correction`], as the light tracer's flux
//! takes it) and the generalized geometric term ([`geometric`]). The
//! diffuse radiance towards the camera is `albedo / pi * E`. Nothing is
//! clamped: near a caustic singularity `E` is large.

pub mod fresnel;
pub mod geometric;
pub mod implicit;

use crate::math::{Float, Rgb, Vec3};
use crate::scene::{Interaction, Material};
use crate::solve::SpecularVertex;

pub use geometric::TraceError;

/// The Fresnel factor of one solved vertex: the fraction of flux arriving
/// from `prev` that leaves towards the next vertex.
///
/// `n` is the (unnormalized) shading normal at the vertex, `ng` the
/// geometric normal (pointing outside).
pub fn vertex_fresnel(
    material: &Material,
    kind: Interaction,
    prev: Vec3,
    x: Vec3,
    n: Vec3,
    ng: Vec3,
) -> Rgb {
    let d = (x - prev).normalize();
    let n = n.normalize();
    let cos_i = d.dot(&n).abs();
    crate::transport::fresnel_weight(material, kind, cos_i, d.dot(&ng) < 0.0)
}

/// The irradiance (W/m^2, per RGB channel) that a point light at `light`
/// with intensity `intensity` (W/sr) delivers to `x` through the solved
/// chain `points` on `vertices` with `materials`, measured on the receiver's
/// shading frame: `E = I prod F |d omega/d A| (n_s . w) / (n_g . w)`, `w` the
/// unit direction from `x` to the last vertex and `ng`, `ns` the receiver's
/// unit normals on the side the light arrives from.
#[allow(clippy::too_many_arguments)]
pub fn irradiance(
    light: Vec3,
    intensity: Rgb,
    vertices: &[SpecularVertex],
    materials: &[&Material],
    points: &[Vec3],
    uv: &[[Float; 2]],
    x: Vec3,
    ng: Vec3,
    ns: Vec3,
) -> Result<Rgb, TraceError> {
    let mut f = Rgb::ONE;
    let mut prev = light;
    for (i, v) in vertices.iter().enumerate() {
        let n = v.shading_normal(uv[i][0], uv[i][1]);
        let ng = v.geometric_normal();
        f *= vertex_fresnel(materials[i], v.kind, prev, points[i], n, ng);
        // The flux's shading-normal correction, as the light tracer's.
        let next = points.get(i + 1).copied().unwrap_or(x);
        f *= crate::transport::shading_correction(
            (prev - points[i]).normalize(),
            (next - points[i]).normalize(),
            n.normalize(),
            ng.normalize(),
        );
        prev = points[i];
    }
    if f.is_black() {
        return Ok(Rgb::ZERO);
    }
    let g = geometric::by_tracing(light, vertices, points, x, ng)?;
    let w = (prev - x).normalize();
    let shading = ns.dot(&w) / ng.dot(&w);
    Ok(intensity * f * (g * shading.max(0.0)))
}
