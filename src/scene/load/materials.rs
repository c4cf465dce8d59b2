//! The `[materials]` tables of a version-1 scene file (see
//! [`super::toml`] for the whole format).
//!
//! Each table has a `type` (diffuse, dielectric, conductor, plastic,
//! mirror) and only the keys of that type; values are range-checked with
//! their line. A dielectric, conductor or plastic with `alpha` (or
//! `alpha_u` and `alpha_v`) is rough, as Mitsuba 3's `roughdielectric`,
//! `roughconductor` and `roughplastic` define it.

use std::ops::Range;

use ::toml::Spanned;
use serde::Deserialize;

use super::toml::Ctx;
use super::value::Color;
use crate::error::Error;
use crate::math::Rgb;
use crate::scene::Material;
use crate::scene::material::{CONDUCTOR_NAMES, Distribution, Roughness, named_conductor};
use crate::scene::texture::{Bitmap, Filter, Texture, UvMap, Wrap};

/// Default interior index of a dielectric: BK7 glass (Mitsuba's default).
pub const DEFAULT_INT_IOR: f64 = 1.5046;
/// Default exterior index of a dielectric: air (Mitsuba's default).
pub const DEFAULT_EXT_IOR: f64 = 1.000277;
/// Default albedo of a diffuse material.
pub const DEFAULT_ALBEDO: f64 = 0.5;
/// Default index of a plastic's coating: polypropylene (Mitsuba's).
pub const DEFAULT_PLASTIC_IOR: f64 = 1.49;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialDef {
    #[serde(rename = "type")]
    kind: Spanned<String>,
    albedo: Option<Spanned<Color>>,
    texture: Option<Spanned<String>>,
    checkerboard: Option<Spanned<[Color; 2]>>,
    raw: Option<Spanned<bool>>,
    filter: Option<Spanned<String>>,
    wrap: Option<Spanned<String>>,
    uv_scale: Option<Spanned<[f64; 2]>>,
    uv_offset: Option<Spanned<[f64; 2]>>,
    int_ior: Option<Spanned<f64>>,
    ext_ior: Option<Spanned<f64>>,
    metal: Option<Spanned<String>>,
    eta: Option<Spanned<Color>>,
    k: Option<Spanned<Color>>,
    alpha: Option<Spanned<f64>>,
    alpha_u: Option<Spanned<f64>>,
    alpha_v: Option<Spanned<f64>>,
    distribution: Option<Spanned<String>>,
    sample_visible: Option<Spanned<bool>>,
    nonlinear: Option<Spanned<bool>>,
}

/// The keys of a rough interface.
const ROUGH: [&str; 5] = [
    "alpha",
    "alpha_u",
    "alpha_v",
    "distribution",
    "sample_visible",
];

/// The keys of a diffuse reflectance.
const REFLECTANCE: [&str; 8] = [
    "albedo",
    "texture",
    "checkerboard",
    "raw",
    "filter",
    "wrap",
    "uv_scale",
    "uv_offset",
];

/// Checks one material table `m` named `name`.
pub(super) fn material(
    cx: &Ctx<'_>,
    name: &str,
    m: &Spanned<MaterialDef>,
) -> Result<Material, Error> {
    let d = m.get_ref();
    let kind = d.kind.get_ref().as_str();
    check_keys(cx, name, d)?;
    let color = |c: &Spanned<Color>, what: &str, ok: fn(f64) -> bool, range: &str| {
        let v = c.get_ref().0;
        if v.iter().all(|x| ok(*x)) {
            Ok(Rgb::new(v[0], v[1], v[2]))
        } else {
            Err(cx.err(
                c.span(),
                format!("material '{name}': {what} {v:?} must be {range}"),
            ))
        }
    };
    let ior = |v: &Option<Spanned<f64>>, what: &str, default: f64| match v {
        None => Ok(default),
        Some(s) if s.get_ref().is_finite() && *s.get_ref() > 0.0 => Ok(*s.get_ref()),
        Some(s) => Err(cx.err(
            s.span(),
            format!(
                "material '{name}': {what} {} must be finite and > 0",
                s.get_ref()
            ),
        )),
    };
    let rough = roughness(cx, name, d, kind != "plastic")?;
    let smooth = match kind {
        "diffuse" => Material::Diffuse {
            albedo: albedo(cx, name, d, &color)?,
            two_sided: true,
        },
        "plastic" => {
            return Ok(Material::plastic(
                albedo(cx, name, d, &color)?,
                (
                    ior(&d.int_ior, "int_ior", DEFAULT_PLASTIC_IOR)?,
                    ior(&d.ext_ior, "ext_ior", DEFAULT_EXT_IOR)?,
                ),
                Rgb::ONE,
                d.nonlinear.as_ref().is_some_and(|v| *v.get_ref()),
                true,
                rough,
            ));
        }
        "dielectric" => Material::Dielectric {
            int_ior: ior(&d.int_ior, "int_ior", DEFAULT_INT_IOR)?,
            ext_ior: ior(&d.ext_ior, "ext_ior", DEFAULT_EXT_IOR)?,
            tint: [Rgb::ONE; 2],
        },
        "conductor" => conductor(cx, name, m, &color)?,
        _ => Material::MIRROR,
    };
    Ok(roughened(smooth, rough))
}

/// A smooth conductor: a named metal, or `eta` and `k` given.
fn conductor(
    cx: &Ctx<'_>,
    name: &str,
    m: &Spanned<MaterialDef>,
    color: &ColorCheck<'_>,
) -> Result<Material, Error> {
    let d = m.get_ref();
    Ok(match (&d.metal, &d.eta, &d.k) {
        (Some(metal), None, None) => {
            let (eta, k) = named_conductor(metal.get_ref()).ok_or_else(|| {
                cx.err(
                    metal.span(),
                    format!(
                        "material '{name}': unknown metal '{}': expected one of {}",
                        metal.get_ref(),
                        CONDUCTOR_NAMES.join(", ")
                    ),
                )
            })?;
            Material::Conductor {
                eta,
                k,
                tint: Rgb::ONE,
                two_sided: true,
            }
        }
        (None, Some(eta), Some(k)) => Material::Conductor {
            eta: color(eta, "eta", |x| x.is_finite() && x > 0.0, "finite and > 0")?,
            k: color(k, "k", |x| x.is_finite() && x >= 0.0, "finite and >= 0")?,
            tint: Rgb::ONE,
            two_sided: true,
        },
        _ => {
            return Err(cx.err(
                m.span(),
                format!(
                    "material '{name}': a conductor needs either `metal` or both `eta` and `k`"
                ),
            ));
        }
    })
}

/// A smooth dielectric or conductor made rough where the table gives a
/// roughness (other materials as they are).
fn roughened(smooth: Material, rough: Option<Roughness>) -> Material {
    match (smooth, rough) {
        (
            Material::Dielectric {
                int_ior,
                ext_ior,
                tint,
            },
            Some(roughness),
        ) => Material::RoughDielectric {
            int_ior,
            ext_ior,
            tint,
            roughness,
        },
        (
            Material::Conductor {
                eta,
                k,
                tint,
                two_sided,
            },
            Some(roughness),
        ) => Material::RoughConductor {
            eta,
            k,
            tint,
            two_sided,
            roughness,
        },
        (m, _) => m,
    }
}

/// The keys of material `name` checked against its type: an unknown type,
/// or a key of another type, is an error at its line.
fn check_keys(cx: &Ctx<'_>, name: &str, d: &MaterialDef) -> Result<(), Error> {
    let kind = d.kind.get_ref().as_str();
    let present: [(&str, Option<Range<usize>>); 19] = [
        ("albedo", d.albedo.as_ref().map(|v| v.span())),
        ("texture", d.texture.as_ref().map(|v| v.span())),
        ("checkerboard", d.checkerboard.as_ref().map(|v| v.span())),
        ("raw", d.raw.as_ref().map(|v| v.span())),
        ("filter", d.filter.as_ref().map(|v| v.span())),
        ("wrap", d.wrap.as_ref().map(|v| v.span())),
        ("uv_scale", d.uv_scale.as_ref().map(|v| v.span())),
        ("uv_offset", d.uv_offset.as_ref().map(|v| v.span())),
        ("int_ior", d.int_ior.as_ref().map(|v| v.span())),
        ("ext_ior", d.ext_ior.as_ref().map(|v| v.span())),
        ("metal", d.metal.as_ref().map(|v| v.span())),
        ("eta", d.eta.as_ref().map(|v| v.span())),
        ("k", d.k.as_ref().map(|v| v.span())),
        ("alpha", d.alpha.as_ref().map(|v| v.span())),
        ("alpha_u", d.alpha_u.as_ref().map(|v| v.span())),
        ("alpha_v", d.alpha_v.as_ref().map(|v| v.span())),
        ("distribution", d.distribution.as_ref().map(|v| v.span())),
        (
            "sample_visible",
            d.sample_visible.as_ref().map(|v| v.span()),
        ),
        ("nonlinear", d.nonlinear.as_ref().map(|v| v.span())),
    ];
    let with = |a: &[&'static str], b: &[&'static str]| -> Vec<&'static str> {
        a.iter().chain(b).copied().collect()
    };
    let allowed: Vec<&str> = match kind {
        "diffuse" => REFLECTANCE.to_vec(),
        "dielectric" => with(&["int_ior", "ext_ior"], &ROUGH),
        "conductor" => with(&["metal", "eta", "k"], &ROUGH),
        "plastic" => with(
            &with(&REFLECTANCE, &["int_ior", "ext_ior", "nonlinear"]),
            &ROUGH,
        ),
        "mirror" => Vec::new(),
        other => {
            return Err(cx.err(
                d.kind.span(),
                format!(
                    "material '{name}': unknown type '{other}': expected diffuse, dielectric, conductor, plastic or mirror"
                ),
            ));
        }
    };
    for (key, span) in &present {
        if let Some(span) = span
            && !allowed.contains(key)
        {
            return Err(cx.err(
                span.clone(),
                format!("material '{name}': key `{key}` does not apply to type {kind}"),
            ));
        }
    }
    Ok(())
}

/// A rough interface's microfacets: `alpha`, or `alpha_u` along `dp/du`
/// with `alpha_v` (where `anisotropic`), each finite and > 0; `distribution`
/// (`beckmann`, the default, or `ggx`) and `sample_visible` (default true)
/// as Mitsuba 3 names them. `None` (smooth) without an alpha.
fn roughness(
    cx: &Ctx<'_>,
    name: &str,
    d: &MaterialDef,
    anisotropic: bool,
) -> Result<Option<Roughness>, Error> {
    let positive = |v: &Spanned<f64>, key: &str| {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(cx.err(
                v.span(),
                format!("material '{name}': {key} {x} must be finite and > 0"),
            ))
        }
    };
    let (alpha_u, alpha_v) = match (&d.alpha, &d.alpha_u, &d.alpha_v) {
        (None, None, None) => {
            let stray = d
                .distribution
                .as_ref()
                .map(|v| ("distribution", v.span()))
                .or(d
                    .sample_visible
                    .as_ref()
                    .map(|v| ("sample_visible", v.span())));
            return match stray {
                Some((key, span)) => Err(cx.err(
                    span,
                    format!(
                        "material '{name}': `{key}` applies only with `alpha` (a rough surface)"
                    ),
                )),
                None => Ok(None),
            };
        }
        (Some(a), None, None) => {
            let a = positive(a, "alpha")?;
            (a, a)
        }
        (None, Some(u), Some(v)) if anisotropic => {
            (positive(u, "alpha_u")?, positive(v, "alpha_v")?)
        }
        (None, Some(u), Some(_)) => {
            return Err(cx.err(
                u.span(),
                format!("material '{name}': a plastic's roughness is isotropic: give `alpha`"),
            ));
        }
        (None, Some(x), None)
        | (None, None, Some(x))
        | (Some(_), Some(x), _)
        | (Some(_), None, Some(x)) => {
            return Err(cx.err(
                x.span(),
                format!("material '{name}': give either `alpha` or both `alpha_u` and `alpha_v`"),
            ));
        }
    };
    let distribution = match &d.distribution {
        None => Distribution::Beckmann,
        Some(s) => *Distribution::ALL
            .iter()
            .find(|x| x.name() == s.get_ref())
            .ok_or_else(|| {
                cx.err(
                    s.span(),
                    format!(
                        "material '{name}': unknown distribution '{}': expected {}",
                        s.get_ref(),
                        Distribution::ALL.map(|x| x.name()).join(" or ")
                    ),
                )
            })?,
    };
    Ok(Some(Roughness {
        distribution,
        alpha_u,
        alpha_v,
        sample_visible: d.sample_visible.as_ref().is_none_or(|v| *v.get_ref()),
    }))
}

type ColorCheck<'c> =
    dyn Fn(&Spanned<Color>, &str, fn(f64) -> bool, &str) -> Result<Rgb, Error> + 'c;

/// A diffuse material's reflectance: `albedo`, `texture` or
/// `checkerboard` (at most one), with the texture's keys.
fn albedo(
    cx: &Ctx<'_>,
    name: &str,
    d: &MaterialDef,
    color: &ColorCheck<'_>,
) -> Result<Texture, Error> {
    let unit = |x: f64| (0.0..=1.0).contains(&x);
    let given: Vec<Range<usize>> = [
        d.albedo.as_ref().map(|v| v.span()),
        d.texture.as_ref().map(|v| v.span()),
        d.checkerboard.as_ref().map(|v| v.span()),
    ]
    .into_iter()
    .flatten()
    .collect();
    if given.len() > 1 {
        return Err(cx.err(
            given[1].clone(),
            format!("material '{name}': give one of albedo, texture and checkerboard"),
        ));
    }
    let bitmap_only = [
        ("raw", d.raw.as_ref().map(|v| v.span())),
        ("filter", d.filter.as_ref().map(|v| v.span())),
        ("wrap", d.wrap.as_ref().map(|v| v.span())),
    ];
    let uv_keys = [
        ("uv_scale", d.uv_scale.as_ref().map(|v| v.span())),
        ("uv_offset", d.uv_offset.as_ref().map(|v| v.span())),
    ];
    let refuse = |keys: &[(&str, Option<Range<usize>>)], what: &str| match keys
        .iter()
        .find_map(|(k, s)| s.clone().map(|s| (k, s)))
    {
        Some((k, s)) => Err(cx.err(
            s,
            format!("material '{name}': key `{k}` applies only with {what}"),
        )),
        None => Ok(()),
    };
    let to_uv = || -> Result<UvMap, Error> {
        let s = d.uv_scale.as_ref().map_or([1.0; 2], |v| *v.get_ref());
        let o = d.uv_offset.as_ref().map_or([0.0; 2], |v| *v.get_ref());
        if s.iter().chain(&o).any(|x| !x.is_finite()) {
            let span = d
                .uv_scale
                .as_ref()
                .or(d.uv_offset.as_ref())
                .map(|v| v.span());
            return Err(cx.err(
                span.unwrap_or_default(),
                format!("material '{name}': uv_scale and uv_offset must be finite"),
            ));
        }
        Ok(UvMap([[s[0], 0.0, o[0]], [0.0, s[1], o[1]]]))
    };
    if let Some(c) = &d.checkerboard {
        refuse(&bitmap_only, "a texture")?;
        let [a, b] = c.get_ref();
        let check = |v: &Color| -> Result<Rgb, Error> {
            if v.0.iter().all(|x| unit(*x)) {
                Ok(Rgb::new(v.0[0], v.0[1], v.0[2]))
            } else {
                Err(cx.err(
                    c.span(),
                    format!(
                        "material '{name}': checkerboard colour {:?} must be in [0, 1]",
                        v.0
                    ),
                ))
            }
        };
        return Ok(Texture::Checkerboard {
            color0: check(a)?,
            color1: check(b)?,
            to_uv: to_uv()?,
        });
    }
    let Some(file) = &d.texture else {
        refuse(&bitmap_only, "a texture")?;
        refuse(&uv_keys, "a texture or a checkerboard")?;
        return Ok(Texture::Constant(match &d.albedo {
            Some(a) => color(a, "albedo", unit, "in [0, 1]")?,
            None => Rgb::splat(DEFAULT_ALBEDO),
        }));
    };
    let choice = |v: &Option<Spanned<String>>, what: &str, names: &[&str]| match v {
        None => Ok(0),
        Some(s) => names.iter().position(|n| n == s.get_ref()).ok_or_else(|| {
            cx.err(
                s.span(),
                format!(
                    "material '{name}': unknown {what} '{}': expected {}",
                    s.get_ref(),
                    names.join(" or ")
                ),
            )
        }),
    };
    let filter =
        [Filter::Bilinear, Filter::Nearest][choice(&d.filter, "filter", &["bilinear", "nearest"])?];
    let wrap = [Wrap::Repeat, Wrap::Mirror, Wrap::Clamp]
        [choice(&d.wrap, "wrap", &["repeat", "mirror", "clamp"])?];
    let raw = d.raw.as_ref().is_some_and(|r| *r.get_ref());
    let path = cx.dir().join(file.get_ref());
    let image = Bitmap::read(&path, raw).map_err(|e| {
        cx.err(
            file.span(),
            format!("material '{name}': texture '{}': {e}", path.display()),
        )
    })?;
    Ok(Texture::Bitmap {
        image: std::sync::Arc::new(image),
        filter,
        wrap,
        to_uv: to_uv()?,
        scale: 1.0,
    })
}
