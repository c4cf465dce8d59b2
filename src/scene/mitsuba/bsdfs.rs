//! `<bsdf>` and the colour textures they read, mapped to [`Material`].
//!
//! | Mitsuba plugin | parameters read | pathcuts material |
//! |---|---|---|
//! | `diffuse` | `reflectance` (default 0.5) | `Diffuse` |
//! | `conductor` | `material` (Au, Ag, Cu, Al; `none`: a mirror) or `eta` + `k`; 0.6: `extEta` divides both; `specular_reflectance` (a mirror's is read as 1, with a warning) | `Conductor` / `Mirror` |
//! | `dielectric` | `int_ior` (default bk7 1.5046), `ext_ior` (default air 1.000277): numbers or names of [`named_ior`]; `specular_reflectance`, `specular_transmittance` | `Dielectric` |
//! | `roughconductor`, `roughdielectric` | as the smooth ones; roughness ignored with a warning | as the smooth ones |
//! | `plastic`, `roughplastic` | `diffuse_reflectance` (default 0.5); the coating ignored with a warning | `Diffuse` |
//! | `twosided` | its one nested bsdf | that bsdf's, a diffuse one two-sided (a bare `diffuse` or `plastic` is one-sided: black and absorbing from the back, as in Mitsuba; conductors and mirrors reflect on both sides) |
//!
//! A conductor's default `material` is Mitsuba 0.6's `Cu` in 0.x files and
//! Mitsuba 3's `none` (a perfect mirror) otherwise. Colours are `<rgb>`,
//! `<srgb>`, one-number `<spectrum>`, `<float>`, or a texture: `bitmap`
//! (the image's mean linear colour, since pathcuts has constant albedo
//! only; 8-bit images are sRGB-decoded as Mitsuba does unless `raw`),
//! `checkerboard` (the mean of `color0` and `color1`) and `scale` (its
//! `scale` times its nested texture). A bitmap that cannot be found is a
//! warning naming the file and line, and the colour falls back to 0.5.

use std::collections::HashMap;

use super::parse::Element;
use super::props::{Ctx, Props, color, srgb_to_linear};
use crate::error::Error;
use crate::math::{Float, Rgb};
use crate::scene::Material;
use crate::scene::material::{CONDUCTOR_NAMES, named_conductor};

/// Mitsuba's default diffuse reflectance.
pub const DEFAULT_REFLECTANCE: Float = 0.5;
/// Mitsuba's default interior index of a dielectric: BK7.
pub const DEFAULT_INT_IOR: Float = 1.5046;
/// Mitsuba's default exterior index of a dielectric: air.
pub const DEFAULT_EXT_IOR: Float = 1.000277;

/// Mitsuba's named indices of refraction (`include/mitsuba/render/ior.h`
/// of Mitsuba 3, the same table as Mitsuba 0.6: measured at about 589 nm,
/// 0 to 20 degrees Celsius). Names are matched case-insensitively.
pub const NAMED_IORS: &[(&str, Float)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

/// The index of refraction Mitsuba gives the material `name`.
pub fn named_ior(name: &str) -> Option<Float> {
    let lower = name.to_ascii_lowercase();
    NAMED_IORS
        .iter()
        .find(|(n, _)| *n == lower)
        .map(|(_, v)| *v)
}

/// Elements with an `id`, for `<ref>`.
pub type Ids<'a> = HashMap<String, &'a Element>;

const ROUGH: &[&str] = &[
    "alpha",
    "alpha_u",
    "alpha_v",
    "distribution",
    "sample_visible",
];

/// The material of `<bsdf>` element `el`; `None` when it was skipped
/// (an unsupported type, lenient).
pub fn material(cx: &mut Ctx<'_>, el: &Element, ids: &Ids<'_>) -> Result<Option<Material>, Error> {
    let p = Props::new(cx, el)?;
    let kind = p.kind();
    let m = match kind {
        "diffuse" => {
            let albedo = colour_param(cx, &p, "reflectance", ids)?
                .unwrap_or(Rgb::splat(DEFAULT_REFLECTANCE));
            p.finish(cx, &[])?;
            // (One-sided, as Mitsuba's; `twosided` makes it two-sided.)
            Material::Diffuse {
                albedo,
                two_sided: false,
            }
        }
        "plastic" | "roughplastic" => {
            let albedo = colour_param(cx, &p, "diffuse_reflectance", ids)?
                .unwrap_or(Rgb::splat(DEFAULT_REFLECTANCE));
            cx.warn(
                el,
                format!("{kind} is read as diffuse with its diffuse_reflectance (the coating is dropped)"),
            );
            let mut known = vec!["specular_reflectance", "int_ior", "ext_ior", "nonlinear"];
            known.extend_from_slice(ROUGH);
            p.finish(cx, &known)?;
            Material::Diffuse {
                albedo,
                two_sided: false,
            }
        }
        "conductor" | "roughconductor" => {
            let mut m = conductor(cx, &p, ids)?;
            if kind == "roughconductor" {
                cx.warn(el, "roughconductor is read as a smooth conductor");
            }
            let reflect = colour_param(cx, &p, "specular_reflectance", ids)?;
            match (&mut m, reflect) {
                (Material::Conductor { tint, .. }, Some(r)) => *tint = r,
                (Material::Mirror, Some(r)) if r != Rgb::ONE => cx.warn(
                    el,
                    format!(
                        "specular_reflectance {r:?} of a perfect mirror (material none) is read as 1"
                    ),
                ),
                _ => {}
            }
            p.finish(cx, ROUGH)?;
            m
        }
        "dielectric" | "roughdielectric" => {
            let int_ior = ior(cx, &p, "int_ior", DEFAULT_INT_IOR)?;
            let ext_ior = ior(cx, &p, "ext_ior", DEFAULT_EXT_IOR)?;
            if kind == "roughdielectric" {
                cx.warn(el, "roughdielectric is read as a smooth dielectric");
            }
            let reflect = colour_param(cx, &p, "specular_reflectance", ids)?.unwrap_or(Rgb::ONE);
            let transmit = colour_param(cx, &p, "specular_transmittance", ids)?.unwrap_or(Rgb::ONE);
            p.finish(cx, ROUGH)?;
            Material::Dielectric {
                int_ior,
                ext_ior,
                tint: [reflect, transmit],
            }
        }
        "twosided" => {
            let mut inner: Vec<&Element> = p.objects("bsdf");
            for r in p.objects("ref") {
                inner.push(lookup(cx, r, ids, "bsdf")?);
            }
            p.finish(cx, &[])?;
            match inner.as_slice() {
                [one] => {
                    return Ok(material(cx, one, ids)?.map(|m| match m {
                        Material::Diffuse { albedo, .. } => Material::Diffuse {
                            albedo,
                            two_sided: true,
                        },
                        m => m,
                    }));
                }
                _ => {
                    return Err(el.err(format!(
                        "twosided needs exactly one nested bsdf, found {}",
                        inner.len()
                    )));
                }
            }
        }
        other => {
            cx.unsupported(
                el,
                format!(
                    "unsupported bsdf type '{other}' (supported: diffuse, conductor, dielectric, roughconductor, roughdielectric, plastic, roughplastic, twosided)"
                ),
            )?;
            return Ok(None);
        }
    };
    Ok(Some(m))
}

fn conductor(cx: &mut Ctx<'_>, p: &Props<'_>, ids: &Ids<'_>) -> Result<Material, Error> {
    let name = p.string(cx, "material")?;
    let eta = colour_param(cx, p, "eta", ids)?;
    let k = colour_param(cx, p, "k", ids)?;
    let ext = p.float(cx, "ext_eta")?.unwrap_or(1.0);
    if !(ext.is_finite() && ext > 0.0) {
        return Err(p.el.err(format!("ext_eta {ext} must be > 0")));
    }
    let (eta, k) = match (name, eta, k) {
        (None, Some(eta), Some(k)) => (eta, k),
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(p
                .el
                .err("conductor: give either material or eta and k, not both"));
        }
        (None, Some(_), None) | (None, None, Some(_)) => {
            return Err(p.el.err("conductor: eta and k must be given together"));
        }
        (name, None, None) => {
            let default = if cx.version.is_legacy() { "Cu" } else { "none" };
            let name = name.unwrap_or(default);
            if name == "none" {
                return Ok(Material::Mirror);
            }
            named_conductor(name).ok_or_else(|| {
                p.el.err(format!(
                    "unknown conductor material '{name}': pathcuts knows {} and none",
                    CONDUCTOR_NAMES.join(", ")
                ))
            })?
        }
    };
    if !(eta.is_finite()
        && k.is_finite()
        && eta.0.iter().all(|&v| v > 0.0)
        && k.0.iter().all(|&v| v >= 0.0))
    {
        return Err(p.el.err(format!(
            "conductor eta {eta:?} must be > 0 and k {k:?} >= 0"
        )));
    }
    Ok(Material::Conductor {
        eta: eta / ext,
        k: k / ext,
        tint: Rgb::ONE,
    })
}

fn ior(cx: &mut Ctx<'_>, p: &Props<'_>, name: &str, default: Float) -> Result<Float, Error> {
    let Some(e) = p.get(name) else {
        return Ok(default);
    };
    super::props::attrs_only(cx, e, &["name", "value"])?;
    let v = super::props::value(e)?;
    let x = match e.tag.as_str() {
        "float" | "integer" => super::props::number(e, v)?,
        "string" => named_ior(v).ok_or_else(|| {
            let names: Vec<&str> = NAMED_IORS.iter().map(|(n, _)| *n).collect();
            e.err(format!(
                "unknown IOR name '{v}': expected a number or one of {}",
                names.join(", ")
            ))
        })?,
        t => return Err(e.err(format!("{name} is a <{t}>, expected <float> or <string>"))),
    };
    if !(x.is_finite() && x > 0.0) {
        return Err(e.err(format!("{name} {x} must be > 0")));
    }
    Ok(x)
}

/// The element `<ref id>` points to, which must have tag `tag`.
pub fn lookup<'a>(
    cx: &mut Ctx<'_>,
    r: &Element,
    ids: &Ids<'a>,
    tag: &str,
) -> Result<&'a Element, Error> {
    super::props::attrs_only(cx, r, &["id", "name"])?;
    let id = r.attr("id").ok_or_else(|| r.err("<ref> needs an id"))?;
    let target = ids
        .get(id)
        .ok_or_else(|| r.err(format!("<ref id=\"{id}\"> names no element")))?;
    if target.tag != tag {
        return Err(r.err(format!(
            "<ref id=\"{id}\"> names a <{}>, expected a <{tag}>",
            target.tag
        )));
    }
    Ok(target)
}

/// A colour parameter: a constant or a texture (see the module docs).
pub fn colour_param(
    cx: &mut Ctx<'_>,
    p: &Props<'_>,
    name: &str,
    ids: &Ids<'_>,
) -> Result<Option<Rgb>, Error> {
    let Some(e) = p.get(name) else {
        return Ok(None);
    };
    colour_of(cx, e, ids).map(Some)
}

fn colour_of(cx: &mut Ctx<'_>, e: &Element, ids: &Ids<'_>) -> Result<Rgb, Error> {
    match e.tag.as_str() {
        "texture" => texture(cx, e, ids),
        "ref" => {
            let t = lookup(cx, e, ids, "texture")?;
            texture(cx, t, ids)
        }
        _ => color(cx, e),
    }
}

fn texture(cx: &mut Ctx<'_>, el: &Element, ids: &Ids<'_>) -> Result<Rgb, Error> {
    let p = Props::new(cx, el)?;
    let fallback = Rgb::splat(DEFAULT_REFLECTANCE);
    let c = match p.kind() {
        "bitmap" => {
            let raw = p.bool(cx, "raw")?.unwrap_or(false);
            let file = p
                .string(cx, "filename")?
                .ok_or_else(|| el.err("bitmap texture needs a filename"))?;
            let c = match cx.resolve(el, file) {
                Ok(path) => match mean_colour(&path, raw) {
                    Ok(c) => {
                        cx.warn(
                            el,
                            format!(
                                "bitmap '{}' read as its mean colour ({:.4}, {:.4}, {:.4}): pathcuts has constant albedo only",
                                path.display(),
                                c.0[0],
                                c.0[1],
                                c.0[2]
                            ),
                        );
                        c
                    }
                    Err(msg) => return Err(el.err(format!("bitmap '{}': {msg}", path.display()))),
                },
                Err(tried) => {
                    cx.warn(
                        el,
                        format!(
                            "texture file '{file}' not found (tried {}): using the constant {DEFAULT_REFLECTANCE}",
                            tried
                        ),
                    );
                    fallback
                }
            };
            let known = [
                "uscale",
                "vscale",
                "uoffset",
                "voffset",
                "filter_type",
                "wrap_mode",
                "to_uv",
                "gamma",
                "max_anisotropy",
                "cache",
                "format",
                "channel",
            ];
            p.finish(cx, &known)?;
            c
        }
        "scale" => {
            let s = p.float(cx, "scale")?.unwrap_or(1.0);
            let mut nested = p.objects("texture");
            for r in p.objects("ref") {
                nested.push(lookup(cx, r, ids, "texture")?);
            }
            let inner = match (p.get("texture"), nested.as_slice()) {
                (Some(named), []) => colour_of(cx, named, ids)?,
                (None, [one]) => texture(cx, one, ids)?,
                _ => return Err(el.err("scale texture needs exactly one nested texture")),
            };
            p.finish(cx, &[])?;
            inner * s
        }
        "checkerboard" => {
            let a = colour_param(cx, &p, "color0", ids)?.unwrap_or(Rgb::splat(0.4));
            let b = colour_param(cx, &p, "color1", ids)?.unwrap_or(Rgb::splat(0.2));
            cx.warn(el, "checkerboard read as the mean of its two colours");
            p.finish(cx, &["to_uv", "uscale", "vscale", "uoffset", "voffset"])?;
            (a + b) * 0.5
        }
        other => {
            cx.unsupported(
                el,
                format!(
                    "unsupported texture type '{other}' (supported: bitmap, scale, checkerboard)"
                ),
            )?;
            fallback
        }
    };
    Ok(c)
}

/// The mean linear colour of the image at `path`: 8-bit and 16-bit
/// images are sRGB-decoded unless `raw`.
fn mean_colour(path: &std::path::Path, raw: bool) -> Result<Rgb, String> {
    let img = image::open(path).map_err(|e| e.to_string())?;
    let rgb = img.to_rgb32f();
    let n = (rgb.width() as Float) * (rgb.height() as Float);
    if n == 0.0 {
        return Err("the image is empty".into());
    }
    let decode = |v: f32| {
        let v = v as Float;
        if raw { v } else { srgb_to_linear(v) }
    };
    let mut sum = [0.0; 3];
    for px in rgb.pixels() {
        for (acc, &v) in sum.iter_mut().zip(&px.0) {
            *acc += decode(v);
        }
    }
    Ok(Rgb::new(sum[0] / n, sum[1] / n, sum[2] / n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_iors_match_mitsuba() {
        assert_eq!(named_ior("BK7"), Some(1.5046));
        assert_eq!(named_ior("water"), Some(1.333));
        assert_eq!(named_ior("air"), Some(1.000277));
        assert_eq!(named_ior("glass"), None);
    }
}
