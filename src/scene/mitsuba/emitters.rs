//! `<emitter>`: point lights, area lights and the environment.
//!
//! - `point`: `position` (a point) or the translation of `to_world`;
//!   `intensity` (W/sr, default 1).
//! - `spot`: `to_world`, `intensity`, `cutoff_angle`, `beam_width`
//!   (Mitsuba 3's falloff, [`Spot`]).
//! - `directional`: `irradiance` (W/m^2, default 1) along `direction` (or
//!   `to_world`'s +z), stood for by a far point ([`directional_light`]).
//! - `constant` and `envmap`: the environment ([`Environment`]).
//! - `area` inside a `<shape>`: a Lambertian emitter of radiance `L`
//!   (`radiance`, W/(m^2 sr)) on the side the shape's normals point to
//!   (Mitsuba 3's `area` plugin: one-sided, `L cos(theta)` per unit
//!   projected area, the flux `Phi = pi L A`). It becomes an
//!   [`AreaLight`]: the light tracer samples the shape exactly, and every
//!   estimator that needs a point stands it for by `M`
//!   ([`super::MitsubaOptions::area_light_points`]) stratified cosine-lobe
//!   point lights of intensity `L A / M` along their triangle's normal; the
//!   direct light samples it exactly. A `sphere` emitter radiates outwards
//!   as Mitsuba's does: it is sampled exactly on the true sphere (by solid
//!   angle for the direct light) and stood for by `M` lobes on it. The
//!   shape is not kept as the scene's geometry, but camera paths see its
//!   radiance ([`crate::render::emitters`]).

use super::parse::Element;
use super::props::{Ctx, Props, color};
use super::transform::transform_param;
use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};
use crate::scene::light::Spot;
use crate::scene::{AreaLight, Environment, Light, PointLight, Triangle};

/// The spectrum parameter `name` of emitter `el` (`None` when absent),
/// finite and not negative.
fn spectrum(
    cx: &mut Ctx<'_>,
    el: &Element,
    p: &Props<'_>,
    name: &str,
) -> Result<Option<Rgb>, Error> {
    let Some(e) = p.get(name) else {
        return Ok(None);
    };
    let c = color(cx, e)?;
    if !(c.is_finite() && c.0.iter().all(|&v| v >= 0.0)) {
        return Err(el.err(format!("{name} {c:?} must be finite and >= 0")));
    }
    Ok(Some(c))
}

/// A top-level emitter as read.
pub enum TopLevel {
    /// A light as it is.
    Light(Box<Light>),
    /// Mitsuba's `directional`: parallel light of `irradiance` (W/m^2 on a
    /// plane facing it) travelling along the unit `direction`; the loader
    /// places it ([`directional_light`]) once the scene's extent is known.
    Directional {
        /// Unit direction of travel.
        direction: Vec3,
        /// Irradiance.
        irradiance: Rgb,
    },
}

/// How far a directional light's point is, in radii of the sphere holding
/// the scene: its irradiance varies by `(1 +- 1/DISTANCE)^2` over the
/// scene (+-0.02%) and its rays by `1/DISTANCE` radians.
pub const DIRECTIONAL_DISTANCE: Float = 1e4;

/// The point light that stands for a directional light over a scene
/// within the sphere of `center` and `radius`: at [`DIRECTIONAL_DISTANCE`]
/// radii upstream of the centre, of intensity `E d^2`, so that the
/// irradiance at the centre is exactly `E`.
pub fn directional_light(
    direction: Vec3,
    irradiance: Rgb,
    center: Vec3,
    radius: Float,
) -> PointLight {
    let d = DIRECTIONAL_DISTANCE * radius.max(1e-9);
    PointLight::isotropic(center - direction * d, irradiance * (d * d))
}

/// A top-level `<emitter>`: `point`, `directional`, `constant` or
/// `envmap`; `None` when skipped.
pub fn top_level(cx: &mut Ctx<'_>, el: &Element) -> Result<Option<TopLevel>, Error> {
    let p = Props::new(cx, el)?;
    match p.kind() {
        "point" => Ok(point_light(cx, el, &p)?.map(|l| TopLevel::Light(Box::new(Light::Point(l))))),
        "spot" => Ok(Some(TopLevel::Light(Box::new(Light::Point(spot_light(
            cx, el, &p,
        )?))))),
        "constant" | "envmap" => Ok(Some(TopLevel::Light(Box::new(Light::Environment(
            environment(cx, el, &p)?,
        ))))),
        "directional" => {
            let dir = p.point(cx, "direction")?;
            let xf = transform_param(cx, &p, "to_world")?;
            let direction = match (dir, xf) {
                (Some(_), Some(_)) => {
                    return Err(el.err("directional emitter: give direction or to_world, not both"));
                }
                (Some(v), None) => v,
                (None, Some(t)) => t.point(&Vec3::z()) - t.point(&Vec3::zeros()),
                (None, None) => Vec3::z(),
            };
            let len = direction.norm();
            if !(len.is_finite() && len > 0.0) {
                return Err(el.err(format!(
                    "directional emitter: direction {direction:?} has no length"
                )));
            }
            let irradiance = spectrum(cx, el, &p, "irradiance")?.unwrap_or(Rgb::ONE);
            p.finish(cx, &["sampling_weight", "medium"])?;
            cx.warn(
                el,
                format!(
                    "directional light: stood for by a point {DIRECTIONAL_DISTANCE:e} scene radii away (its irradiance exact at the scene's centre, within 0.02% across it)"
                ),
            );
            Ok(Some(TopLevel::Directional {
                direction: direction / len,
                irradiance,
            }))
        }
        "area" => Err(el.err("an area emitter must be nested in a <shape>")),
        other => {
            cx.unsupported(
                el,
                format!(
                    "unsupported emitter type '{other}' (supported: point, spot, directional, constant, envmap, and area in a shape)"
                ),
            )?;
            Ok(None)
        }
    }
}

/// `<emitter type="constant">` (`radiance`, default 1) or `type="envmap"`
/// (`filename`, `scale` (default 1), `to_world`'s rotation), Mitsuba 3's
/// conventions ([`Environment`]). The light tracer does not trace it and
/// no caustic comes from it (a warning says so).
fn environment(cx: &mut Ctx<'_>, el: &Element, p: &Props<'_>) -> Result<Environment, Error> {
    let name = el.attr("id").unwrap_or(p.kind()).to_string();
    let env = if p.kind() == "constant" {
        let radiance = spectrum(cx, el, p, "radiance")?.unwrap_or(Rgb::ONE);
        p.finish(cx, &["sampling_weight", "medium"])?;
        Environment::constant(name, radiance)
    } else {
        let file = p
            .string(cx, "filename")?
            .ok_or_else(|| el.err("envmap needs a filename"))?;
        let scale = p.float(cx, "scale")?.unwrap_or(1.0);
        if !(scale.is_finite() && scale >= 0.0) {
            return Err(el.err(format!("envmap scale {scale} must be finite and >= 0")));
        }
        let xf = transform_param(cx, p, "to_world")?;
        let to_world = match &xf {
            Some(t) => {
                let o = t.point(&Vec3::zeros());
                let cols = [Vec3::x(), Vec3::y(), Vec3::z()].map(|a| t.point(&a) - o);
                let orthonormal = (0..3).all(|i| {
                    (cols[i].norm() - 1.0).abs() <= 1e-6
                        && (0..i).all(|j| cols[i].dot(&cols[j]).abs() <= 1e-6)
                });
                if !orthonormal {
                    return Err(el.err("envmap to_world must be a rotation"));
                }
                cols
            }
            None => [Vec3::x(), Vec3::y(), Vec3::z()],
        };
        let path = cx
            .resolve(el, file)
            .map_err(|tried| el.err(format!("envmap file not found: {tried}")))?;
        let image = cx
            .bitmap(&path, false)
            .map_err(|e| el.err(format!("envmap {}: {e}", path.display())))?;
        p.finish(
            cx,
            &[
                "sampling_weight",
                "medium",
                "filter_type",
                "mis_compensation",
            ],
        )?;
        Environment::map(name, image, scale, to_world)
    };
    cx.warn(
        el,
        format!(
            "environment '{}': it lights the direct and the indirect light and is seen by camera paths; no caustic comes from it and the light tracer does not trace it",
            env.name
        ),
    );
    Ok(env)
}

/// `<emitter type="spot">`: `to_world` places it at its origin facing its
/// +z; `intensity` (W/sr on the axis, default 1), `cutoff_angle` (degrees,
/// default 20) and `beam_width` (default 3/4 of the cutoff), as Mitsuba 3
/// reads them ([`Spot`]).
fn spot_light(cx: &mut Ctx<'_>, el: &Element, p: &Props<'_>) -> Result<PointLight, Error> {
    let (position, axis) = match transform_param(cx, p, "to_world")? {
        Some(t) => {
            let o = t.point(&Vec3::zeros());
            (o, t.point(&Vec3::z()) - o)
        }
        None => (Vec3::zeros(), Vec3::z()),
    };
    let len = axis.norm();
    if !(len.is_finite() && len > 0.0) {
        return Err(el.err("spot emitter: to_world maps +z to nothing"));
    }
    let intensity = spectrum(cx, el, p, "intensity")?.unwrap_or(Rgb::ONE);
    let cutoff = p.float(cx, "cutoff_angle")?.unwrap_or(20.0);
    let beam = p.float(cx, "beam_width")?.unwrap_or(0.75 * cutoff);
    if !(cutoff > 0.0 && cutoff <= 180.0 && beam >= 0.0 && beam <= cutoff) {
        return Err(el.err(format!(
            "spot emitter: cutoff_angle {cutoff} must be in (0, 180] and beam_width {beam} in [0, cutoff_angle]"
        )));
    }
    p.finish(cx, &["sampling_weight", "medium"])?;
    Ok(PointLight::spot(
        position,
        intensity,
        Spot {
            axis: axis / len,
            cutoff: cutoff.to_radians(),
            beam: beam.to_radians(),
        },
    ))
}

/// A `<emitter type="point">` at the top level; `None` when skipped.
fn point_light(cx: &mut Ctx<'_>, el: &Element, p: &Props<'_>) -> Result<Option<PointLight>, Error> {
    let pos = p.point(cx, "position")?;
    let xf = transform_param(cx, p, "to_world")?;
    let position = match (pos, xf) {
        (Some(_), Some(_)) => {
            return Err(el.err("point emitter: give position or to_world, not both"));
        }
        (Some(v), None) => v,
        (None, Some(t)) => t.point(&Vec3::zeros()),
        (None, None) => Vec3::zeros(),
    };
    let intensity = spectrum(cx, el, p, "intensity")?.unwrap_or(Rgb::ONE);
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
    let radiance =
        spectrum(cx, el, &p, "radiance")?.ok_or_else(|| el.err("area emitter needs a radiance"))?;
    p.finish(cx, &["sampling_weight", "medium"])?;
    let area: Float = tris.iter().map(Triangle::area).sum();
    if area == 0.0 {
        cx.warn(el, "area emitter on a shape without area: no light");
        return Ok(None);
    }
    let m = cx.options.area_light_points.max(1);
    let points = if sphere.is_some() {
        "isotropic points inside it"
    } else {
        "cosine-lobe points"
    };
    cx.warn(
        el,
        format!(
            "area light '{name}' (radiance {:?}, area {area:.6}, flux pi L A): sampled exactly for the direct light and by the light tracer, stood for by {m} {points} for its caustics (--area-light-points; without it a render under --seconds takes 4 per second, 16 to 64); seen by camera paths, but it casts no shadow",
            radiance.0
        ),
    );
    let light = match sphere {
        Some((c, r)) => AreaLight::sphere(name.to_string(), tris.to_vec(), radiance, c, r, m),
        None => AreaLight::new(name.to_string(), tris.to_vec(), radiance, m),
    };
    Ok(Some(light))
}
