//! Writing images: sRGB PNG (tone-mapped) and linear EXR, each written to a
//! temporary file beside the target and renamed over it, so that a failure
//! or a kill never leaves a truncated image where a good one was.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::math::{Float, Rgb};

use super::film::Film;

/// Metadata written into an image.
#[derive(Clone, Debug, Default)]
pub struct ImageInfo {
    /// Free-form comment (the command line, the scene).
    pub comment: String,
    /// Completed progressive passes (equal to the requested count for a full render).
    pub passes: u32,
    /// The resolved render settings as JSON ([`super::spec`]), written as
    /// the text attribute [`SPEC_ATTRIBUTE`]; empty: none.
    pub spec: String,
    /// Where an interrupted render stopped, as JSON
    /// ([`super::schedule::StopPoint`]), written as [`STOP_ATTRIBUTE`];
    /// empty: it did not stop early.
    pub stop: String,
}

/// The EXR header attribute holding a render's resolved settings.
pub const SPEC_ATTRIBUTE: &str = "pathcuts.spec";

/// The EXR header attribute holding an interrupted render's stop point.
pub const STOP_ATTRIBUTE: &str = "pathcuts.stop";

/// The sRGB transfer function of a linear value in [0, 1] (IEC 61966-2-1).
pub fn srgb_encode(c: Float) -> Float {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// 8-bit sRGB of a linear pixel scaled by `2^exposure`.
pub fn tonemap(p: Rgb, exposure: Float) -> [u8; 3] {
    let s = exposure.exp2();
    p.0.map(|c| {
        let c = if c.is_finite() { c * s } else { 0.0 };
        (srgb_encode(c) * 255.0 + 0.5) as u8
    })
}

/// Writes `write` into a temporary file beside `path`, then renames it to
/// `path`. On any failure the temporary file is removed and `path` is untouched.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::result::Result<(), String>,
) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::Invalid(format!("{}: not a file name", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let file = File::create(&tmp).map_err(|e| Error::io(path, e))?;
        let mut w = BufWriter::new(file);
        write(&mut w).map_err(|m| Error::Invalid(format!("{}: {m}", path.display())))?;
        w.flush().map_err(|e| Error::io(path, e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io(path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io(path, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Writes a tone-mapped 8-bit sRGB PNG.
pub fn write_png(path: &Path, film: &Film, exposure: Float) -> Result<()> {
    let bytes: Vec<u8> = film
        .pixels
        .iter()
        .flat_map(|p| tonemap(*p, exposure))
        .collect();
    let img = image::RgbImage::from_raw(film.width, film.height, bytes)
        .ok_or_else(|| Error::Invalid("film size mismatch".into()))?;
    write_atomically(path, |w| {
        img.write_to(w, image::ImageFormat::Png)
            .map_err(|e| e.to_string())
    })
}

/// Writes a linear `f32` RGB OpenEXR file, with `info` as attributes.
pub fn write_exr(path: &Path, film: &Film, info: &ImageInfo) -> Result<()> {
    use exr::prelude::*;
    let w = film.width as usize;
    let pixels = |pos: Vec2<usize>| {
        let p = film.pixels[pos.y() * w + pos.x()];
        (p.0[0] as f32, p.0[1] as f32, p.0[2] as f32)
    };
    let layer = Layer::new(
        (w, film.height as usize),
        layer_attributes(info)?,
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgb(pixels),
    );
    let image = Image::from_layer(layer);
    write_atomically(path, |wr| {
        image.write().to_buffered(wr).map_err(|e| e.to_string())
    })
}

/// The EXR layer attributes of an image pathcuts writes: the software,
/// `info`'s comment, passes and settings ([`SPEC_ATTRIBUTE`]).
pub(crate) fn layer_attributes(info: &ImageInfo) -> Result<exr::prelude::LayerAttributes> {
    use exr::meta::attribute::{AttributeValue, Text};
    use exr::prelude::*;
    let mut attrs = LayerAttributes::named("rgb");
    attrs.software_name = Some(Text::from("pathcuts"));
    if !info.comment.is_empty() {
        attrs.comments = Some(Text::new_or_none(info.comment.as_str()).unwrap_or_default());
    }
    attrs.other.insert(
        Text::from("passes"),
        AttributeValue::I32(info.passes.min(i32::MAX as u32) as i32),
    );
    for (key, value) in [(SPEC_ATTRIBUTE, &info.spec), (STOP_ATTRIBUTE, &info.stop)] {
        if value.is_empty() {
            continue;
        }
        let text = Text::new_or_none(value.as_str())
            .ok_or_else(|| crate::Error::Invalid(format!("{key} is not EXR text")))?;
        attrs
            .other
            .insert(Text::from(key), AttributeValue::Text(text));
    }
    Ok(attrs)
}

/// Reads the first RGB(A) layer of an EXR file into a film.
pub fn read_exr(path: &Path) -> Result<Film> {
    use exr::prelude::read_first_rgba_layer_from_file;
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        ));
    }
    let image = read_first_rgba_layer_from_file(
        path,
        |res, _| Film::new(res.width() as u32, res.height() as u32),
        |film: &mut Film, pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            *film.get_mut(pos.x() as u32, pos.y() as u32) =
                Rgb::new(r as Float, g as Float, b as Float);
        },
    )
    .map_err(|e| Error::parse(path, None, format!("not a readable EXR image: {e}")))?;
    Ok(image.layer_data.channel_data.pixels)
}

/// The `passes` attribute of an EXR file that pathcuts wrote (the
/// progressive passes the image holds), or `None` when it has none.
pub fn read_exr_passes(path: &Path) -> Result<Option<u32>> {
    use exr::meta::attribute::{AttributeValue, Text};
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| Error::parse(path, None, format!("not a readable EXR image: {e}")))?;
    let passes = meta.headers.first().and_then(|h| {
        match h.own_attributes.other.get(&Text::from("passes")) {
            Some(AttributeValue::I32(n)) => u32::try_from(*n).ok(),
            _ => None,
        }
    });
    Ok(passes)
}

/// The resolved render settings an EXR file that pathcuts wrote carries
/// ([`SPEC_ATTRIBUTE`]), parsed, or `None` when it has none.
pub fn read_exr_spec(path: &Path) -> Result<Option<serde_json::Value>> {
    read_exr_json(path, SPEC_ATTRIBUTE)
}

/// The JSON text attribute `key` of an EXR file, parsed, or `None` when it
/// has none.
pub fn read_exr_json<T: serde::de::DeserializeOwned>(path: &Path, key: &str) -> Result<Option<T>> {
    use exr::meta::attribute::{AttributeValue, Text};
    if !path.exists() {
        return Err(Error::io(
            path,
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        ));
    }
    let meta = exr::meta::MetaData::read_from_file(path, false)
        .map_err(|e| Error::parse(path, None, format!("not a readable EXR image: {e}")))?;
    let Some(AttributeValue::Text(t)) = meta
        .headers
        .first()
        .and_then(|h| h.own_attributes.other.get(&Text::from(key)))
    else {
        return Ok(None);
    };
    serde_json::from_str(&t.to_string())
        .map(Some)
        .map_err(|e| Error::parse(path, None, format!("its {key} is not valid: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints() {
        assert_eq!(srgb_encode(0.0), 0.0);
        assert!((srgb_encode(1.0) - 1.0).abs() < 1e-12);
        assert!((srgb_encode(0.18) - 0.461_356).abs() < 1e-5);
        assert_eq!(tonemap(Rgb::new(0.0, 1.0, Float::NAN), 0.0), [0, 255, 0]);
    }

    #[test]
    fn exr_round_trip_and_atomic_failure() {
        let dir = tempfile::tempdir().unwrap();
        let mut film = Film::new(3, 2);
        *film.get_mut(2, 1) = Rgb::new(1.5, 0.25, 1e-3);
        let p = dir.path().join("a.exr");
        let info = ImageInfo {
            passes: 7,
            spec: r#"{"spp": 4, "chains": ["TT"]}"#.into(),
            ..Default::default()
        };
        write_exr(&p, &film, &info).unwrap();
        assert_eq!(read_exr_passes(&p).unwrap(), Some(7));
        let spec = read_exr_spec(&p).unwrap().unwrap();
        assert_eq!(spec["spp"], 4);
        assert_eq!(spec["chains"][0], "TT");
        let back = read_exr(&p).unwrap();
        assert_eq!(back.width, 3);
        for (a, b) in film.pixels.iter().zip(&back.pixels) {
            for c in 0..3 {
                assert!((a.0[c] - b.0[c]).abs() <= 1e-7 * a.0[c].abs());
            }
        }
        // A failing writer leaves the old file and no temporary behind.
        let r = write_atomically(&p, |_| Err("boom".into()));
        assert!(r.is_err());
        assert_eq!(read_exr(&p).unwrap(), back);
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }
}
