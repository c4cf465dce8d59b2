//! `<emitter>`: point lights, and area lights.
//!
//! - `point`: `position` (a point) or the translation of `to_world`;
//!   `intensity` (W/sr, default 1).
//! - `area` inside a `<shape>`: a Lambertian emitter of radiance `L`
//!   (`radiance`, W/(m^2 sr)) on the side the shape's normals point to
//!   (Mitsuba 3's `area` plugin: one-sided, `L cos(theta)` per unit
//!   projected area, the flux `Phi = pi L A`). It becomes an
//!   [`AreaLight`]: the light tracer samples the shape exactly, and every
//!   estimator that needs a point stands it for by `M`
//!   ([`super::MitsubaOptions::area_light_points`]) stratified cosine-lobe
//!   point lights of intensity `L A / M` along their triangle's normal. A
//!   `sphere` emitter radiates outwards as Mitsuba's does: it is sampled
//!   exactly on the true sphere and stood for by one isotropic point of
//!   intensity `pi L r^2` at its centre (exact outside it, wherever the
//!   whole sphere is above the receiver's horizon). The shape itself is
//!   not kept as geometry.

use super::parse::Element;
use super::props::{Ctx, Props, color};
use super::transform::transform_param;
use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};
use crate::scene::{AreaLight, PointLight, Triangle};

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
    Ok(Some(PointLight::isotropic(position, intensity)))
}

/// The area light of `<emitter type="area">` `el` on the world triangles
/// `tris` of its shape named `name` (see the module docs); `None` when
/// skipped or without area.
pub fn area_light(
    cx: &mut Ctx<'_>,
    el: &Element,
    name: &str,
    tris: &[Triangle],
    sphere: Option<(Vec3, Float)>,
) -> Result<Option<AreaLight>, Error> {
    let p = Props::new(cx, el)?;
    if p.kind() != "area" {
        cx.unsupported(
            el,
            format!(
                "unsupported emitter type '{}' in a shape (supported: area)",
                p.kind()
            ),
        )?;
        return Ok(None);
    }
    let radiance = match p.get("radiance") {
        Some(e) => color(cx, e)?,
        None => return Err(el.err("area emitter needs a radiance")),
    };
    if !(radiance.is_finite() && radiance.0.iter().all(|&v| v >= 0.0)) {
        return Err(el.err(format!("radiance {radiance:?} must be finite and >= 0")));
    }
    p.finish(cx, &["sampling_weight", "medium"])?;
    let area: Float = tris.iter().map(Triangle::area).sum();
    if area == 0.0 {
        cx.warn(el, "area emitter on a shape without area: no light");
        return Ok(None);
    }
    let m = cx.options.area_light_points.max(1);
    cx.warn(
        el,
        format!(
            "area light '{name}' (radiance {:?}, area {area:.6}, flux pi L A): sampled exactly by the light tracer, stood for by {m} cosine-lobe points elsewhere (--area-light-points); the emitting shape is not kept as geometry",
            radiance.0
        ),
    );
    let light = match sphere {
        Some((c, r)) => AreaLight::sphere(name.to_string(), tris.to_vec(), radiance, c, r),
        None => AreaLight::new(name.to_string(), tris.to_vec(), radiance, m),
    };
    Ok(Some(light))
}
