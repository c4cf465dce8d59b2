//! Typed access to a plugin's parameters, and the loader's report.
//!
//! A plugin element (`<shape type="obj">`, `<bsdf type="diffuse">`, ...)
//! has *named* children, its parameters (`<float name="fov" value="36"/>`),
//! and *unnamed* children, nested objects (`<bsdf>`, `<emitter>`,
//! `<ref id="..."/>`). Names are matched after mapping Mitsuba 0.6's
//! camelCase to Mitsuba 3's snake_case (`toWorld` and `to_world`, `intIOR`
//! and `int_ior` are the same parameter). [`Props::finish`] reports every
//! parameter that was not read: a name Mitsuba knows but pathcuts does not
//! use is a warning (once per name), any other name an error with its line
//! (a warning when loading leniently).

use std::cell::Cell;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::parse::{Element, Version};
use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};

/// The loader's state shared by every phase: options, version, report.
pub struct Ctx<'o> {
    /// Loader options.
    pub options: &'o super::MitsubaOptions,
    /// Version of the main file.
    pub version: Version,
    /// Warnings so far.
    pub warnings: Vec<String>,
    /// Files that could not be read: the element naming them and a message.
    pub missing: Vec<(Element, String)>,
    /// The main scene file's directory, searched after the directory of
    /// the file naming a relative path (Mitsuba's file resolver).
    pub scene_dir: PathBuf,
    ignored: BTreeSet<String>,
    /// Bitmaps read so far, by path and `raw`: each file is read once.
    bitmaps: Vec<(PathBuf, bool, std::sync::Arc<crate::scene::texture::Bitmap>)>,
}

impl<'o> Ctx<'o> {
    /// A fresh report.
    pub fn new(options: &'o super::MitsubaOptions, version: Version, scene_dir: &Path) -> Self {
        Ctx {
            options,
            version,
            warnings: Vec::new(),
            missing: Vec::new(),
            scene_dir: scene_dir.to_path_buf(),
            ignored: BTreeSet::new(),
            bitmaps: Vec::new(),
        }
    }

    /// The bitmap at `path` ([`crate::scene::texture::Bitmap::read`]),
    /// read once however many textures name it.
    pub fn bitmap(
        &mut self,
        path: &Path,
        raw: bool,
    ) -> Result<std::sync::Arc<crate::scene::texture::Bitmap>, String> {
        if let Some((_, _, b)) = self.bitmaps.iter().find(|(p, r, _)| p == path && *r == raw) {
            return Ok(b.clone());
        }
        let b = std::sync::Arc::new(crate::scene::texture::Bitmap::read(path, raw)?);
        self.bitmaps.push((path.to_path_buf(), raw, b.clone()));
        Ok(b)
    }

    /// Resolves `file` named at `el`: relative to `el`'s file, then to the
    /// main scene's directory. `Err` names the paths tried.
    pub fn resolve(&self, el: &Element, file: &str) -> Result<PathBuf, String> {
        let first = el.dir().join(file);
        if first.is_file() {
            return Ok(first);
        }
        let second = self.scene_dir.join(file);
        if second.is_file() {
            return Ok(second);
        }
        if self.scene_dir == el.dir() {
            Err(first.display().to_string())
        } else {
            Err(format!("{} and {}", first.display(), second.display()))
        }
    }

    /// Records the file `what` named at `el` as unreadable.
    pub fn missing_file(&mut self, el: &Element, what: String) {
        if self.options.lenient {
            self.warnings
                .push(format!("{}: {what} (skipped: lenient)", el.at()));
        }
        self.missing.push((el.clone(), what));
    }

    /// Something pathcuts does not support: an error at `el`, or (lenient)
    /// a warning.
    pub fn unsupported(&mut self, el: &Element, msg: impl Into<String>) -> Result<(), Error> {
        let msg = msg.into();
        if self.options.lenient {
            self.warnings
                .push(format!("{}: {msg} (skipped: lenient)", el.at()));
            Ok(())
        } else {
            Err(el.err(msg))
        }
    }

    /// Reports `what` as ignored, once per `what`.
    pub fn ignored(&mut self, el: &Element, what: &str) {
        if self.ignored.insert(what.to_string()) {
            self.warnings.push(format!(
                "{}: {what} is ignored (pathcuts does not use it)",
                el.at()
            ));
        }
    }

    /// A warning at `el`.
    pub fn warn(&mut self, el: &Element, msg: impl AsRef<str>) {
        self.warnings.push(format!("{}: {}", el.at(), msg.as_ref()));
    }
}

/// Mitsuba 0.6's camelCase name in Mitsuba 3's snake_case.
pub fn snake(name: &str) -> String {
    let mut out = String::with_capacity(name.len() + 4);
    let mut prev_lower = false;
    for c in name.chars() {
        if c.is_ascii_uppercase() && prev_lower {
            out.push('_');
        }
        prev_lower = c.is_ascii_lowercase() || c.is_ascii_digit();
        out.push(c.to_ascii_lowercase());
    }
    out
}

/// The parameters and nested objects of one plugin element.
pub struct Props<'a> {
    /// The plugin element.
    pub el: &'a Element,
    named: Vec<(String, &'a Element)>,
    objects: Vec<&'a Element>,
    used_named: Vec<Cell<bool>>,
    used_objects: Vec<Cell<bool>>,
}

impl<'a> Props<'a> {
    /// Splits `el`'s children; fails on an attribute of `el` other than
    /// `type`, `id`, `name`.
    pub fn new(cx: &mut Ctx<'_>, el: &'a Element) -> Result<Self, Error> {
        attrs_only(cx, el, &["type", "id", "name"])?;
        let mut named = Vec::new();
        let mut objects = Vec::new();
        for c in &el.children {
            match c.attr("name") {
                Some(n) => named.push((snake(n), c)),
                None => objects.push(c),
            }
        }
        let used_named = named.iter().map(|_| Cell::new(false)).collect();
        let used_objects = objects.iter().map(|_| Cell::new(false)).collect();
        Ok(Props {
            el,
            named,
            objects,
            used_named,
            used_objects,
        })
    }

    /// The plugin's `type`.
    pub fn kind(&self) -> &'a str {
        self.el.attr("type").unwrap_or("")
    }

    /// The parameter named `name` (snake_case), marked as read.
    pub fn get(&self, name: &str) -> Option<&'a Element> {
        let i = self.named.iter().position(|(n, _)| n == name)?;
        self.used_named[i].set(true);
        Some(self.named[i].1)
    }

    /// The nested objects with tag `tag`, marked as read.
    pub fn objects(&self, tag: &str) -> Vec<&'a Element> {
        let mut out = Vec::new();
        for (i, o) in self.objects.iter().enumerate() {
            if o.tag == tag {
                self.used_objects[i].set(true);
                out.push(*o);
            }
        }
        out
    }

    /// A `<float>` (or `<integer>`) parameter.
    pub fn float(&self, cx: &mut Ctx<'_>, name: &str) -> Result<Option<Float>, Error> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        expect_tag(e, &["float", "integer"])?;
        attrs_only(cx, e, &["name", "value"])?;
        number(e, value(e)?).map(Some)
    }

    /// An `<integer>` parameter.
    pub fn int(&self, cx: &mut Ctx<'_>, name: &str) -> Result<Option<i64>, Error> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        expect_tag(e, &["integer"])?;
        attrs_only(cx, e, &["name", "value"])?;
        let v = value(e)?;
        v.trim()
            .parse()
            .map(Some)
            .map_err(|_| e.err(format!("'{v}' is not an integer")))
    }

    /// A `<boolean>` parameter.
    pub fn bool(&self, cx: &mut Ctx<'_>, name: &str) -> Result<Option<bool>, Error> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        expect_tag(e, &["boolean"])?;
        attrs_only(cx, e, &["name", "value"])?;
        match value(e)?.trim().to_ascii_lowercase().as_str() {
            "true" | "1" => Ok(Some(true)),
            "false" | "0" => Ok(Some(false)),
            v => Err(e.err(format!("'{v}' is not a boolean (true or false)"))),
        }
    }

    /// A `<string>` parameter.
    pub fn string(&self, cx: &mut Ctx<'_>, name: &str) -> Result<Option<&'a str>, Error> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        expect_tag(e, &["string"])?;
        attrs_only(cx, e, &["name", "value"])?;
        value(e).map(Some)
    }

    /// A `<point>` or `<vector>` parameter (`value="x, y, z"` or `x`, `y`, `z`).
    pub fn point(&self, cx: &mut Ctx<'_>, name: &str) -> Result<Option<Vec3>, Error> {
        let Some(e) = self.get(name) else {
            return Ok(None);
        };
        expect_tag(e, &["point", "vector"])?;
        attrs_only(cx, e, &["name", "value", "x", "y", "z"])?;
        xyz(e, 0.0).map(Some)
    }

    /// Reports every parameter and nested object not read: those named in
    /// `known` (snake_case parameter names or object tags) as ignored, the
    /// others as unsupported.
    pub fn finish(&self, cx: &mut Ctx<'_>, known: &[&str]) -> Result<(), Error> {
        let what = format!("<{} type=\"{}\">", self.el.tag, self.kind());
        for (i, (n, e)) in self.named.iter().enumerate() {
            if self.used_named[i].get() {
                continue;
            }
            if known.contains(&n.as_str()) {
                cx.ignored(e, &format!("parameter '{n}' of {what}"));
            } else {
                let orig = e.attr("name").unwrap_or_default();
                cx.unsupported(e, format!("unknown parameter '{orig}' of {what}"))?;
            }
        }
        for (i, o) in self.objects.iter().enumerate() {
            if self.used_objects[i].get() {
                continue;
            }
            if known.contains(&o.tag.as_str()) {
                cx.ignored(o, &format!("<{}> in {what}", o.tag));
            } else {
                cx.unsupported(o, format!("unexpected <{}> in {what}", o.tag))?;
            }
        }
        Ok(())
    }
}

/// Reports (error, or warning when lenient) attributes of `e` not in `allowed`.
pub fn attrs_only(cx: &mut Ctx<'_>, e: &Element, allowed: &[&str]) -> Result<(), Error> {
    for a in &e.attrs {
        if !allowed.contains(&a.name.as_str()) {
            cx.unsupported(
                e,
                format!(
                    "<{}>: unknown attribute '{}' (expected {})",
                    e.tag,
                    a.name,
                    allowed.join(", ")
                ),
            )?;
        }
    }
    Ok(())
}

/// Fails unless `e`'s tag is one of `tags`.
pub fn expect_tag(e: &Element, tags: &[&str]) -> Result<(), Error> {
    if tags.contains(&e.tag.as_str()) {
        Ok(())
    } else {
        Err(e.err(format!(
            "parameter '{}' is a <{}>, expected <{}>",
            e.attr("name").unwrap_or_default(),
            e.tag,
            tags.join("> or <")
        )))
    }
}

/// The `value` attribute of `e`.
pub fn value(e: &Element) -> Result<&str, Error> {
    e.attr("value")
        .ok_or_else(|| e.err(format!("<{}> has no value attribute", e.tag)))
}

/// Parses one finite number written in `e`.
pub fn number(e: &Element, s: &str) -> Result<Float, Error> {
    match s.trim().parse::<Float>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(e.err(format!("'{s}' is not a finite number"))),
    }
}

/// Parses a list of numbers separated by commas and/or whitespace.
pub fn numbers(e: &Element, s: &str) -> Result<Vec<Float>, Error> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(|t| number(e, t))
        .collect()
}

/// A vector from `value="x, y, z"` (or one number for all three), or from
/// attributes `x`, `y`, `z`, each defaulting to `default`.
pub fn xyz(e: &Element, default: Float) -> Result<Vec3, Error> {
    if let Some(v) = e.attr("value") {
        let n = numbers(e, v)?;
        return match n.as_slice() {
            [a] => Ok(Vec3::new(*a, *a, *a)),
            [a, b, c] => Ok(Vec3::new(*a, *b, *c)),
            _ => Err(e.err(format!("'{v}' must be 1 or 3 numbers"))),
        };
    }
    let get = |k: &str| e.attr(k).map(|s| number(e, s)).unwrap_or(Ok(default));
    Ok(Vec3::new(get("x")?, get("y")?, get("z")?))
}

/// An `<rgb>`, `<srgb>`, `<spectrum>` (one number: a constant spectrum),
/// `<float>` or `<integer>` element as linear RGB.
///
/// `<srgb>` is decoded with the sRGB transfer function (IEC 61966-2-1).
/// Spectra given as `wavelength:value` pairs or files are refused: the
/// scene model is RGB.
pub fn color(cx: &mut Ctx<'_>, e: &Element) -> Result<Rgb, Error> {
    attrs_only(cx, e, &["name", "value"])?;
    let v = value(e)?;
    match e.tag.as_str() {
        "rgb" | "srgb" => {
            let n = numbers(e, v)?;
            let c = match n.as_slice() {
                [a] => Rgb::splat(*a),
                [r, g, b] => Rgb::new(*r, *g, *b),
                _ => return Err(e.err(format!("<{}> '{v}' must be 1 or 3 numbers", e.tag))),
            };
            Ok(if e.tag == "srgb" {
                c.map(srgb_to_linear)
            } else {
                c
            })
        }
        "spectrum" => {
            if v.contains(':') {
                return Err(e.err(format!(
                    "spectrum '{v}' given as wavelength:value pairs is not supported: give an <rgb>"
                )));
            }
            let n = numbers(e, v)?;
            match n.as_slice() {
                [a] => Ok(Rgb::splat(*a)),
                _ => Err(e.err(format!("spectrum '{v}' must be one number"))),
            }
        }
        "float" | "integer" => Ok(Rgb::splat(number(e, v)?)),
        other => Err(e.err(format!(
            "parameter '{}' is a <{other}>, expected a colour (<rgb>, <spectrum> or <float>)",
            e.attr("name").unwrap_or_default()
        ))),
    }
}

/// The sRGB decoding curve: encoded `v` in [0, 1] to linear.
pub fn srgb_to_linear(v: Float) -> Float {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn camel_to_snake() {
        assert_eq!(snake("toWorld"), "to_world");
        assert_eq!(snake("to_world"), "to_world");
        assert_eq!(snake("intIOR"), "int_ior");
        assert_eq!(snake("fovAxis"), "fov_axis");
        assert_eq!(snake("sampleCount"), "sample_count");
        assert_eq!(snake("flipNormals"), "flip_normals");
    }

    #[test]
    fn srgb_curve_endpoints_and_continuity() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-15);
        let a = 0.04045 / 12.92;
        let b = ((0.04045f64 + 0.055) / 1.055).powf(2.4);
        assert!((a - b).abs() < 1e-7);
    }
}
