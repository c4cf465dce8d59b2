//! The `[materials]` tables of a version-1 scene file (see
//! [`super::toml`] for the whole format).
//!
//! Each table has a `type` (diffuse, dielectric, conductor, mirror) and
//! only the keys of that type; values are range-checked with their line.

use std::ops::Range;

use ::toml::Spanned;
use serde::Deserialize;

use super::toml::Ctx;
use super::value::Color;
use crate::error::Error;
use crate::math::Rgb;
use crate::scene::Material;
use crate::scene::material::{CONDUCTOR_NAMES, named_conductor};

/// Default interior index of a dielectric: BK7 glass (Mitsuba's default).
pub const DEFAULT_INT_IOR: f64 = 1.5046;
/// Default exterior index of a dielectric: air (Mitsuba's default).
pub const DEFAULT_EXT_IOR: f64 = 1.000277;
/// Default albedo of a diffuse material.
pub const DEFAULT_ALBEDO: f64 = 0.5;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaterialDef {
    #[serde(rename = "type")]
    kind: Spanned<String>,
    albedo: Option<Spanned<Color>>,
    int_ior: Option<Spanned<f64>>,
    ext_ior: Option<Spanned<f64>>,
    metal: Option<Spanned<String>>,
    eta: Option<Spanned<Color>>,
    k: Option<Spanned<Color>>,
}

/// Checks one material table `m` named `name`.
pub(super) fn material(
    cx: &Ctx<'_>,
    name: &str,
    m: &Spanned<MaterialDef>,
) -> Result<Material, Error> {
    let d = m.get_ref();
    let kind = d.kind.get_ref().as_str();
    let present: [(&str, Option<Range<usize>>); 6] = [
        ("albedo", d.albedo.as_ref().map(|v| v.span())),
        ("int_ior", d.int_ior.as_ref().map(|v| v.span())),
        ("ext_ior", d.ext_ior.as_ref().map(|v| v.span())),
        ("metal", d.metal.as_ref().map(|v| v.span())),
        ("eta", d.eta.as_ref().map(|v| v.span())),
        ("k", d.k.as_ref().map(|v| v.span())),
    ];
    let allowed: &[&str] = match kind {
        "diffuse" => &["albedo"],
        "dielectric" => &["int_ior", "ext_ior"],
        "conductor" => &["metal", "eta", "k"],
        "mirror" => &[],
        other => {
            return Err(cx.err(
                d.kind.span(),
                format!(
                    "material '{name}': unknown type '{other}': expected diffuse, dielectric, conductor or mirror"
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
    Ok(match kind {
        "diffuse" => Material::Diffuse {
            albedo: match &d.albedo {
                Some(a) => color(a, "albedo", |x| (0.0..=1.0).contains(&x), "in [0, 1]")?,
                None => Rgb::new(DEFAULT_ALBEDO, DEFAULT_ALBEDO, DEFAULT_ALBEDO),
            },
            two_sided: true,
        },
        "dielectric" => Material::Dielectric {
            int_ior: ior(&d.int_ior, "int_ior", DEFAULT_INT_IOR)?,
            ext_ior: ior(&d.ext_ior, "ext_ior", DEFAULT_EXT_IOR)?,
            tint: [Rgb::ONE; 2],
        },
        "conductor" => {
            match (&d.metal, &d.eta, &d.k) {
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
                    }
                }
                (None, Some(eta), Some(k)) => Material::Conductor {
                    eta: color(eta, "eta", |x| x.is_finite() && x > 0.0, "finite and > 0")?,
                    k: color(k, "k", |x| x.is_finite() && x >= 0.0, "finite and >= 0")?,
                    tint: Rgb::ONE,
                },
                _ => {
                    return Err(cx.err(
                    m.span(),
                    format!("material '{name}': a conductor needs either `metal` or both `eta` and `k`"),
                ));
                }
            }
        }
        _ => Material::Mirror,
    })
}
