//! `<emitter>`: point lights, and area lights replaced by point lights.
//!
//! - `point`: `position` (a point) or the translation of `to_world`;
//!   `intensity` (W/sr, default 1).
//! - `area` inside a `<shape>`: a Lambertian emitter of radiance `L`
//!   (`radiance`, W/(m^2 sr)) on the shape's side its normal points to. A
//!   patch of area `A` emits the intensity `I(theta) = L A cos(theta)` per
//!   unit solid angle at angle `theta` to its normal, and the flux
//!   `Phi = pi L A`. pathcuts' lights are isotropic points, so the shape is
//!   replaced by `M` point lights ([`super::MitsubaOptions::area_light_points`])
//!   at a deterministic stratified set of points (see [`stratified_points`]),
//!   each standing for the area `A_i = A / M`, with the intensity chosen
//!   by [`AreaIntensity`]:
//!   - `OnAxis`: `I_i = L A_i`, the patch's true intensity along its
//!     normal (exact for receivers straight in front; `1/cos(theta)` too
//!     bright off-axis, and it lights the back side too: 4x the flux);
//!   - `Flux`: `I_i = L A_i / 4`, so that `4 pi I_i = pi L A_i` (the total
//!     flux is preserved, spread over the whole sphere).
//!
//!   The shape itself is not kept as geometry (its point lights lie on it).

use super::parse::Element;
use super::props::{Ctx, Props, color};
use super::transform::transform_param;
use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};
use crate::render::sampling::radical_inverse_2;
use crate::scene::{PointLight, Triangle};

/// How an area light's radiance becomes point-light intensity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AreaIntensity {
    /// `I_i = L A_i`: the intensity along the emitter's normal.
    #[default]
    OnAxis,
    /// `I_i = L A_i / 4`: the total flux `pi L A`.
    Flux,
}

/// A `<emitter type="point">` at the top level; `None` when skipped.
pub fn point_light(cx: &mut Ctx<'_>, el: &Element) -> Result<Option<PointLight>, Error> {
    let p = Props::new(cx, el)?;
    match p.kind() {
        "point" => {}
        "area" => {
            return Err(el.err("an area emitter must be nested in a <shape>"));
        }
        other => {
            cx.unsupported(
                el,
                format!(
                    "unsupported emitter type '{other}' (supported: point, and area in a shape)"
                ),
            )?;
            return Ok(None);
        }
    }
    let pos = p.point(cx, "position")?;
    let xf = transform_param(cx, &p, "to_world")?;
    let position = match (pos, xf) {
        (Some(_), Some(_)) => {
            return Err(el.err("point emitter: give position or to_world, not both"));
        }
        (Some(v), None) => v,
        (None, Some(t)) => t.point(&Vec3::zeros()),
        (None, None) => Vec3::zeros(),
    };
    let intensity = match p.get("intensity") {
        Some(e) => color(cx, e)?,
        None => Rgb::ONE,
    };
    if !(intensity.is_finite() && intensity.0.iter().all(|&v| v >= 0.0)) {
        return Err(el.err(format!("intensity {intensity:?} must be finite and >= 0")));
    }
    p.finish(cx, &["sampling_weight", "medium"])?;
    Ok(Some(PointLight {
        position,
        intensity,
    }))
}

/// The point lights replacing `<emitter type="area">` `el` on the world
/// triangles `tris` of its shape (see the module docs).
pub fn area_lights(
    cx: &mut Ctx<'_>,
    el: &Element,
    tris: &[Triangle],
) -> Result<Vec<PointLight>, Error> {
    let p = Props::new(cx, el)?;
    if p.kind() != "area" {
        cx.unsupported(
            el,
            format!(
                "unsupported emitter type '{}' in a shape (supported: area)",
                p.kind()
            ),
        )?;
        return Ok(Vec::new());
    }
    let radiance = match p.get("radiance") {
        Some(e) => color(cx, e)?,
        None => return Err(el.err("area emitter needs a radiance")),
    };
    if !(radiance.is_finite() && radiance.0.iter().all(|&v| v >= 0.0)) {
        return Err(el.err(format!("radiance {radiance:?} must be finite and >= 0")));
    }
    p.finish(cx, &["sampling_weight", "medium"])?;
    let m = cx.options.area_light_points.max(1);
    let area: Float = tris.iter().map(Triangle::area).sum();
    if area == 0.0 {
        cx.warn(el, "area emitter on a shape without area: no light");
        return Ok(Vec::new());
    }
    let (scale, how) = match cx.options.area_intensity {
        AreaIntensity::OnAxis => (
            1.0,
            "I = L A_i, the on-axis intensity (isotropic: too bright off-axis by 1/cos, and lights the back side)",
        ),
        AreaIntensity::Flux => (
            0.25,
            "I = L A_i / 4, preserving the flux pi L A (spread over the sphere)",
        ),
    };
    let intensity = radiance * (area / m as Float * scale);
    cx.warn(
        el,
        format!(
            "area light (radiance {:?}, area {area:.6}) replaced by {m} isotropic point lights of intensity {:?} each: {how}; the emitting shape is not kept as geometry",
            radiance.0, intensity.0
        ),
    );
    Ok(stratified_points(tris, m)
        .into_iter()
        .map(|position| PointLight {
            position,
            intensity,
        })
        .collect())
}

/// `m` points spread uniformly by area over `tris`, deterministically:
/// point `i` takes `u = (i + 1/2) / m` along the cumulative area (which
/// picks the triangle, then is rescaled to `[0, 1)` within it) and
/// `v = radical_inverse_2(i)`, mapped into the triangle by the uniform
/// warp `b1 = 1 - sqrt(u)`, `b2 = v sqrt(u)` (Shirley, "Graphics Gems"
/// triangle sampling). Stratified along `u`, a Hammersley set in `(u, v)`.
pub fn stratified_points(tris: &[Triangle], m: u32) -> Vec<Vec3> {
    let areas: Vec<Float> = tris.iter().map(Triangle::area).collect();
    let total: Float = areas.iter().sum();
    let mut out = Vec::with_capacity(m as usize);
    if tris.is_empty() || total <= 0.0 {
        return out;
    }
    let mut t = 0;
    let mut before = 0.0;
    for i in 0..m {
        let target = (i as Float + 0.5) / m as Float * total;
        while t + 1 < tris.len() && before + areas[t] <= target {
            before += areas[t];
            t += 1;
        }
        let u = ((target - before) / areas[t]).clamp(0.0, 1.0);
        let v = radical_inverse_2(i);
        let su = u.sqrt();
        let (b1, b2) = (1.0 - su, v * su);
        let tri = &tris[t];
        out.push(tri.point(b1, b2));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stratified_points_cover_a_square_evenly() {
        // The unit square as two triangles: points spread evenly over both.
        let tri = |p: [Vec3; 3]| Triangle {
            p,
            n: [Vec3::z(); 3],
            material: 0,
            mesh: 0,
        };
        let (a, b, c, d) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let tris = [tri([a, b, c]), tri([a, c, d])];
        let pts = stratified_points(&tris, 64);
        assert_eq!(pts.len(), 64);
        // Each triangle gets half; every point inside the square.
        let below = pts.iter().filter(|p| p.y <= p.x).count();
        assert_eq!(below, 32);
        assert!(
            pts.iter()
                .all(|p| (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y))
        );
        // The centroid of the set is near the square's centre.
        let mean = pts.iter().fold(Vec3::zeros(), |s, p| s + p) / 64.0;
        assert!((mean - Vec3::new(0.5, 0.5, 0.0)).norm() < 0.05, "{mean:?}");
    }
}
