//! `<bsdf>` and the colour textures they read, mapped to [`Material`].
//!
//! | Mitsuba plugin | parameters read | pathcuts material |
//! |---|---|---|
//! | `diffuse` | `reflectance` (default 0.5) | `Diffuse` |
//! | `conductor` | `material` (Au, Ag, Cu, Al; `none`: a mirror) or `eta` + `k`; 0.6: `extEta` divides both; `specular_reflectance` (a mirror's is read as 1, with a warning) | `Conductor` / `Mirror` |
//! | `dielectric` | `int_ior` (default bk7 1.5046), `ext_ior` (default air 1.000277): numbers or names of [`named_ior`]; `specular_reflectance`, `specular_transmittance` | `Dielectric` |
//! | `roughconductor`, `roughdielectric` | as the smooth ones, and `distribution` (`beckmann`, the default, or `ggx`), `alpha` (default 0.1) or `alpha_u` + `alpha_v`, `sample_visible` | `RoughConductor`, `RoughDielectric` |
//! | `plastic`, `roughplastic` | `diffuse_reflectance` (default 0.5), `specular_reflectance`, `int_ior` (default polypropylene 1.49), `ext_ior`, `nonlinear`; rough: `distribution`, `alpha` (isotropic, as in Mitsuba) | `Plastic` |
//! | `twosided` | its one nested bsdf | that bsdf's, two-sided (a bare `diffuse`, `plastic` or `conductor` is one-sided: black and absorbing from the back, as in Mitsuba; a dielectric has two sides anyway) |
//!
//! A conductor's default `material` is Mitsuba 0.6's `Cu` in 0.x files and
//! Mitsuba 3's `none` (a perfect mirror) otherwise. Colours are `<rgb>`,
//! `<srgb>`, one-number `<spectrum>`, `<float>`, or a texture
//! ([`crate::scene::texture`]): `bitmap` (PNG, JPEG, EXR; `raw`,
//! `filter_type` bilinear or nearest, `wrap_mode` repeat, mirror or clamp;
//! 8-bit images are sRGB-decoded as Mitsuba does unless `raw`),
//! `checkerboard` (`color0`, `color1`) and `scale` (its `scale` times its
//! nested texture), each with `to_uv` (or 0.6's `uscale`, `vscale`,
//! `uoffset`, `voffset`). Only a diffuse reflectance varies over the
//! surface; a texture given for a tint or a checkerboard's colour is read
//! as its mean, with a warning. A bitmap that cannot be found is a warning
//! naming the file and line, and the colour falls back to 0.5.

use std::collections::HashMap;

use super::parse::Element;
use super::props::{Ctx, Props, color};
use super::transform::transform_param;
use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};
use crate::scene::material::{CONDUCTOR_NAMES, named_conductor};
use crate::scene::texture::{Filter, Texture, UvMap, Wrap};
use crate::scene::{Distribution, Material, Roughness};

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

/// Mitsuba's default index of a plastic's coating: polypropylene.
pub const PLASTIC_INT_IOR: Float = 1.49;
/// Mitsuba's default roughness `alpha`.
pub const DEFAULT_ALPHA: Float = 0.1;

/// The microfacet roughness of a rough plugin: `distribution` (`beckmann`,
/// Mitsuba's default, or `ggx`), `alpha` (default 0.1) or both `alpha_u`
/// and `alpha_v`, `sample_visible` (default true). Every alpha must be a
/// positive number.
fn roughness(cx: &mut Ctx<'_>, p: &Props<'_>) -> Result<Roughness, Error> {
    let el = p.el;
    let distribution = match p.string(cx, "distribution")? {
        None => Distribution::Beckmann,
        Some(name) => Distribution::ALL
            .into_iter()
            .find(|d| d.name() == name)
            .ok_or_else(|| {
                el.err(format!(
                    "unsupported microfacet distribution '{name}' (supported: beckmann, ggx)"
                ))
            })?,
    };
    let alpha = p.float(cx, "alpha")?;
    let (u, v) = (p.float(cx, "alpha_u")?, p.float(cx, "alpha_v")?);
    let (alpha_u, alpha_v) = match (alpha, u, v) {
        (Some(a), None, None) => (a, a),
        (None, Some(u), Some(v)) => (u, v),
        (None, None, None) => (DEFAULT_ALPHA, DEFAULT_ALPHA),
        _ => {
            return Err(
                el.err("give either alpha or both alpha_u and alpha_v (as Mitsuba reads them)")
            );
        }
    };
    for a in [alpha_u, alpha_v] {
        if !(a.is_finite() && a > 0.0) {
            return Err(el.err(format!("roughness alpha {a} must be a positive number")));
        }
    }
    Ok(Roughness {
        distribution,
        alpha_u,
        alpha_v,
        sample_visible: p.bool(cx, "sample_visible")?.unwrap_or(true),
    })
}

/// The roughness of a rough plugin (`rough`; `None` for a smooth one),
/// then the end of its parameters: the rough one knows [`ROUGH`]'s, the
/// smooth one no more.
fn finish_rough(cx: &mut Ctx<'_>, p: &Props<'_>, rough: bool) -> Result<Option<Roughness>, Error> {
    if rough {
        let r = roughness(cx, p)?;
        p.finish(cx, ROUGH)?;
        Ok(Some(r))
    } else {
        p.finish(cx, &[])?;
        Ok(None)
    }
}

/// Elements with an `id`, for `<ref>`.
pub type Ids<'a> = HashMap<String, &'a Element>;

/// A `<bsdf>` being read: the load's context, the plugin's parameters
/// (with its element, for errors) and the elements a `<ref>` may name.
struct Reading<'r, 'o, 'a, 'i> {
    cx: &'r mut Ctx<'o>,
    p: &'r Props<'a>,
    ids: &'r Ids<'i>,
}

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
    let reading = |cx| Reading { cx, p: &p, ids };
    let m = match kind {
        "diffuse" => diffuse(cx, &p, ids)?,
        "plastic" | "roughplastic" => plastic(reading(cx), kind == "roughplastic")?,
        "conductor" | "roughconductor" => {
            rough_or_smooth_conductor(reading(cx), kind == "roughconductor")?
        }
        "dielectric" | "roughdielectric" => dielectric(reading(cx), kind == "roughdielectric")?,
        "twosided" => return twosided(reading(cx)),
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

/// Mitsuba's `diffuse`: `reflectance` (a colour or texture), one-sided.
fn diffuse(cx: &mut Ctx<'_>, p: &Props<'_>, ids: &Ids<'_>) -> Result<Material, Error> {
    let albedo = texture_param(cx, p, "reflectance", ids)?
        .unwrap_or(Texture::Constant(Rgb::splat(DEFAULT_REFLECTANCE)));
    p.finish(cx, &[])?;
    // (One-sided, as Mitsuba's; `twosided` makes it two-sided.)
    Ok(Material::Diffuse {
        albedo,
        two_sided: false,
    })
}

/// Mitsuba's `plastic` and (`rough`) `roughplastic`: a diffuse base under a
/// dielectric coating with Mitsuba's precomputed tables.
fn plastic(r: Reading<'_, '_, '_, '_>, rough: bool) -> Result<Material, Error> {
    let Reading { cx, p, ids } = r;
    let albedo = texture_param(cx, p, "diffuse_reflectance", ids)?
        .unwrap_or(Texture::Constant(Rgb::splat(DEFAULT_REFLECTANCE)));
    let int_ior = ior(cx, p, "int_ior", PLASTIC_INT_IOR)?;
    let ext_ior = ior(cx, p, "ext_ior", DEFAULT_EXT_IOR)?;
    if int_ior == ext_ior {
        return Err(p.el.err("a plastic's int_ior and ext_ior must differ"));
    }
    let tint = colour_param(cx, p, "specular_reflectance", ids)?.unwrap_or(Rgb::ONE);
    let nonlinear = p.bool(cx, "nonlinear")?.unwrap_or(false);
    let roughness = if rough {
        let r = roughness(cx, p)?;
        if r.alpha_u != r.alpha_v {
            return Err(p.el.err(
                "roughplastic takes an isotropic alpha (as Mitsuba's), not alpha_u and alpha_v",
            ));
        }
        Some(r)
    } else {
        None
    };
    let mut known = vec!["specular_reflectance", "int_ior", "ext_ior", "nonlinear"];
    if roughness.is_some() {
        known.extend_from_slice(ROUGH);
    }
    p.finish(cx, &known)?;
    Ok(Material::plastic(
        albedo,
        (int_ior, ext_ior),
        tint,
        nonlinear,
        false,
        roughness,
    ))
}

/// Mitsuba's `conductor` and (`rough`) `roughconductor`, with its
/// `specular_reflectance`.
fn rough_or_smooth_conductor(r: Reading<'_, '_, '_, '_>, rough: bool) -> Result<Material, Error> {
    let Reading { cx, p, ids } = r;
    let mut m = conductor(cx, p, ids)?;
    let reflect = colour_param(cx, p, "specular_reflectance", ids)?;
    match (&mut m, reflect) {
        (Material::Conductor { tint, .. }, Some(r)) => *tint = r,
        (Material::Mirror { .. }, Some(r)) if r != Rgb::ONE => cx.warn(
            p.el,
            format!("specular_reflectance {r:?} of a perfect mirror (material none) is read as 1"),
        ),
        _ => {}
    }
    let Some(roughness) = finish_rough(cx, p, rough)? else {
        return Ok(m);
    };
    Ok(m.roughened(roughness))
}

/// Mitsuba's `dielectric` and (`rough`) `roughdielectric`, with its two
/// tints.
fn dielectric(r: Reading<'_, '_, '_, '_>, rough: bool) -> Result<Material, Error> {
    let Reading { cx, p, ids } = r;
    let int_ior = ior(cx, p, "int_ior", DEFAULT_INT_IOR)?;
    let ext_ior = ior(cx, p, "ext_ior", DEFAULT_EXT_IOR)?;
    let reflect = colour_param(cx, p, "specular_reflectance", ids)?.unwrap_or(Rgb::ONE);
    let transmit = colour_param(cx, p, "specular_transmittance", ids)?.unwrap_or(Rgb::ONE);
    let tint = [reflect, transmit];
    Ok(match finish_rough(cx, p, rough)? {
        Some(roughness) => Material::RoughDielectric {
            int_ior,
            ext_ior,
            tint,
            roughness,
        },
        None => Material::Dielectric {
            int_ior,
            ext_ior,
            tint,
        },
    })
}

/// Mitsuba's `twosided`: its one nested (or referenced) bsdf, reflecting
/// on both sides.
fn twosided(r: Reading<'_, '_, '_, '_>) -> Result<Option<Material>, Error> {
    let Reading { cx, p, ids } = r;
    let mut inner: Vec<&Element> = p.objects("bsdf");
    for r in p.objects("ref") {
        inner.push(lookup(cx, r, ids, "bsdf")?);
    }
    p.finish(cx, &[])?;
    match inner.as_slice() {
        [one] => Ok(material(cx, one, ids)?.map(two_sided)),
        _ => Err(p.el.err(format!(
            "twosided needs exactly one nested bsdf, found {}",
            inner.len()
        ))),
    }
}

/// `m` reflecting on both sides (a dielectric already does).
fn two_sided(mut m: Material) -> Material {
    match &mut m {
        Material::Diffuse { two_sided, .. }
        | Material::Conductor { two_sided, .. }
        | Material::Mirror { two_sided }
        | Material::RoughConductor { two_sided, .. }
        | Material::Plastic { two_sided, .. } => *two_sided = true,
        Material::Dielectric { .. } | Material::RoughDielectric { .. } => {}
    }
    m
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
                return Ok(Material::Mirror { two_sided: false });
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
    // (One-sided, as Mitsuba's; `twosided` makes it two-sided.)
    Ok(Material::Conductor {
        eta: eta / ext,
        k: k / ext,
        tint: Rgb::ONE,
        two_sided: false,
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

/// A colour parameter that must be constant over the surface (a tint, a
/// checkerboard's colour): a texture is read as its mean, with a warning.
pub fn colour_param(
    cx: &mut Ctx<'_>,
    p: &Props<'_>,
    name: &str,
    ids: &Ids<'_>,
) -> Result<Option<Rgb>, Error> {
    let Some(e) = p.get(name) else {
        return Ok(None);
    };
    let t = texture_of(cx, e, ids)?;
    if t.varies() {
        let m = t.mean();
        cx.warn(
            e,
            format!(
                "{name} is read as its texture's mean ({:.4}, {:.4}, {:.4}): it is constant in pathcuts",
                m.0[0], m.0[1], m.0[2]
            ),
        );
    }
    Ok(Some(t.mean()))
}

/// A reflectance parameter: a constant or a texture (see the module docs).
pub fn texture_param(
    cx: &mut Ctx<'_>,
    p: &Props<'_>,
    name: &str,
    ids: &Ids<'_>,
) -> Result<Option<Texture>, Error> {
    p.get(name).map(|e| texture_of(cx, e, ids)).transpose()
}

fn texture_of(cx: &mut Ctx<'_>, e: &Element, ids: &Ids<'_>) -> Result<Texture, Error> {
    match e.tag.as_str() {
        "texture" => texture(cx, e, ids),
        "ref" => {
            let t = lookup(cx, e, ids, "texture")?;
            texture(cx, t, ids)
        }
        _ => color(cx, e).map(Texture::Constant),
    }
}

/// The `to_uv` map of a texture: Mitsuba 3's `to_uv` transform (its action
/// on the plane `z = 0`), or Mitsuba 0.6's `uscale`, `vscale`, `uoffset`,
/// `voffset` (`u' = u uscale + uoffset`).
fn uv_map(cx: &mut Ctx<'_>, p: &Props<'_>) -> Result<UvMap, Error> {
    let mut m = match transform_param(cx, p, "to_uv")? {
        Some(t) => {
            let o = t.point(&Vec3::zeros());
            let (a, b) = (t.point(&Vec3::x()) - o, t.point(&Vec3::y()) - o);
            UvMap([[a.x, b.x, o.x], [a.y, b.y, o.y]])
        }
        None => UvMap::IDENTITY,
    };
    let get = |cx: &mut Ctx<'_>, k: &str, d: Float| -> Result<Float, Error> {
        Ok(p.float(cx, k)?.unwrap_or(d))
    };
    let (us, vs) = (get(cx, "uscale", 1.0)?, get(cx, "vscale", 1.0)?);
    let (uo, vo) = (get(cx, "uoffset", 0.0)?, get(cx, "voffset", 0.0)?);
    for (row, (s, o)) in m.0.iter_mut().zip([(us, uo), (vs, vo)]) {
        for x in row.iter_mut() {
            *x *= s;
        }
        row[2] += o;
    }
    if m.0.iter().flatten().any(|x| !x.is_finite()) {
        return Err(p.el.err("the texture's UV map is not finite"));
    }
    Ok(m)
}

fn texture(cx: &mut Ctx<'_>, el: &Element, ids: &Ids<'_>) -> Result<Texture, Error> {
    let p = Props::new(cx, el)?;
    let fallback = Texture::Constant(Rgb::splat(DEFAULT_REFLECTANCE));
    const UV: [&str; 5] = ["to_uv", "uscale", "vscale", "uoffset", "voffset"];
    let t = match p.kind() {
        "bitmap" => {
            let raw = p.bool(cx, "raw")?.unwrap_or(false);
            let file = p
                .string(cx, "filename")?
                .ok_or_else(|| el.err("bitmap texture needs a filename"))?;
            let filter = match p.string(cx, "filter_type")?.unwrap_or("bilinear") {
                "bilinear" | "ewa" | "trilinear" => Filter::Bilinear,
                "nearest" => Filter::Nearest,
                other => {
                    return Err(el.err(format!(
                        "unknown filter_type '{other}' (expected bilinear or nearest)"
                    )));
                }
            };
            let wrap = match p.string(cx, "wrap_mode")?.unwrap_or("repeat") {
                "repeat" => Wrap::Repeat,
                "mirror" => Wrap::Mirror,
                "clamp" => Wrap::Clamp,
                other => {
                    return Err(el.err(format!(
                        "unknown wrap_mode '{other}' (expected repeat, mirror or clamp)"
                    )));
                }
            };
            let to_uv = uv_map(cx, &p)?;
            let t = match cx.resolve(el, file) {
                Ok(path) => match cx.bitmap(&path, raw) {
                    Ok(image) => Texture::Bitmap {
                        image,
                        filter,
                        wrap,
                        to_uv,
                        scale: 1.0,
                    },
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
            let mut known = vec![
                "gamma",
                "max_anisotropy",
                "cache",
                "format",
                "channel",
                "accel",
            ];
            known.extend_from_slice(&UV);
            p.finish(cx, &known)?;
            t
        }
        "scale" => {
            let s = p.float(cx, "scale")?.unwrap_or(1.0);
            let mut nested = p.objects("texture");
            for r in p.objects("ref") {
                nested.push(lookup(cx, r, ids, "texture")?);
            }
            let inner = match (p.get("texture"), nested.as_slice()) {
                (Some(named), []) => texture_of(cx, named, ids)?,
                (None, [one]) => texture(cx, one, ids)?,
                _ => return Err(el.err("scale texture needs exactly one nested texture")),
            };
            p.finish(cx, &[])?;
            inner.scaled(s)
        }
        "checkerboard" => {
            let color0 = colour_param(cx, &p, "color0", ids)?.unwrap_or(Rgb::splat(0.4));
            let color1 = colour_param(cx, &p, "color1", ids)?.unwrap_or(Rgb::splat(0.2));
            let to_uv = uv_map(cx, &p)?;
            p.finish(cx, &UV)?;
            Texture::Checkerboard {
                color0,
                color1,
                to_uv,
            }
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
    Ok(t)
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
