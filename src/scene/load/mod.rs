//! Loading scenes from files.
//!
//! [`load`] dispatches on the extension: `.toml` is the project's own scene
//! format (documented in [`toml`]); any other extension is an
//! error for now. Mesh files (`.obj`, `.ply`) are read by
//! [`load_mesh_file`] into a [`RawMesh`], and [`build_triangles`] turns a
//! raw mesh into the scene's flat triangle list: both are shared by every
//! scene-file format.

pub mod materials;
pub mod mesh;
pub mod obj;
pub mod ply;
pub mod toml;
pub mod transform;
mod value;

use std::path::Path;

use crate::error::Error;
use crate::scene::Scene;

pub use self::mesh::{MeshOptions, MeshSpec, RawMesh, build_triangles};
pub use self::toml::parse_scene_str;
pub use self::transform::{Transform, TransformError};

/// A loaded scene and the repairs made while loading it (for stderr).
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// One line per repair or oddity (dropped triangles, computed normals, ...).
    pub warnings: Vec<String>,
}

/// Loads the scene file at `path`, dispatching on its extension.
pub fn load(path: &Path) -> Result<Loaded, Error> {
    match extension(path).as_deref() {
        Some("toml") => {
            let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
            let text = utf8(&bytes, path)?;
            parse_scene_str(text, path)
        }
        Some("xml") => crate::scene::mitsuba::load_mitsuba(path, &Default::default()),
        other => Err(unsupported_extension(
            path,
            "scene file",
            other,
            ".toml or .xml",
        )),
    }
}

/// Reads the mesh file at `path` (`.obj` or `.ply`).
pub fn load_mesh_file(path: &Path) -> Result<RawMesh, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    parse_mesh_bytes(&bytes, path)
}

/// Parses mesh file content `bytes`; `path` gives the format (by its
/// extension, `.obj` or `.ply`) and names the file in messages.
pub fn parse_mesh_bytes(bytes: &[u8], path: &Path) -> Result<RawMesh, Error> {
    match extension(path).as_deref() {
        Some("obj") => obj::parse_obj(utf8(bytes, path)?, path),
        Some("ply") => ply::parse_ply(bytes, path),
        other => Err(unsupported_extension(
            path,
            "mesh file",
            other,
            ".obj or .ply",
        )),
    }
}

/// The error for a `what` (scene file, mesh file) at `path` whose
/// extension `ext` (lower-cased; `None`: it has none) is not one of
/// `expected`.
fn unsupported_extension(path: &Path, what: &str, ext: Option<&str>, expected: &str) -> Error {
    Error::parse(
        path,
        None,
        format!(
            "unsupported {what} extension {}: expected {expected}",
            ext.map(|e| format!("'.{e}'"))
                .unwrap_or_else(|| "(none)".into())
        ),
    )
}

/// The lower-cased extension of `path`.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
}

/// `bytes` as UTF-8 text, or an error naming the line of the first bad byte.
fn utf8<'a>(bytes: &'a [u8], path: &Path) -> Result<&'a str, Error> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = e.valid_up_to();
        let line = bytes[..good].iter().filter(|&&b| b == b'\n').count() + 1;
        Error::parse(path, Some(line), "not valid UTF-8 text")
    })
}
