//! `<shape>`: mesh files and Mitsuba's analytic shapes, as raw meshes in
//! object space plus their object-to-world transform.
//!
//! | plugin | object space | tessellation |
//! |---|---|---|
//! | `obj`, `ply` | the file (`filename`; [`crate::scene::load::load_mesh_file`]) | as stored |
//! | `rectangle` | the square `[-1, 1]^2` in `z = 0`, facing `+z` | 2 triangles |
//! | `cube` | `[-1, 1]^3`, outward faces | 12 triangles, face normals |
//! | `disk` | the unit disk in `z = 0`, facing `+z` | a fan of [`DISK_SEGMENTS`] triangles |
//! | `sphere` | radius `radius` (default 1) at `center` (default 0), outward | UV sphere, [`SPHERE_SEGMENTS`] segments and half as many rings, exact vertex normals |
//!
//! Every shape takes `to_world`/`toWorld` and `flip_normals`/`flipNormals`;
//! mesh files also `face_normals`/`faceNormals`. A file that cannot be
//! found is recorded as missing (see [`super::MitsubaOptions::lenient`]).

use std::path::PathBuf;

use super::parse::Element;
use super::props::{Ctx, Props};
use super::transform::transform_param;
use crate::error::Error;
use crate::math::{Float, Vec3};
use crate::scene::generate::mesh::sphere;
use crate::scene::load::{MeshOptions, RawMesh, Transform, load_mesh_file};

/// Segments around a tessellated `sphere` (it gets half as many rings:
/// 64 x 32, 3,968 triangles; the polygon's area is within 0.2% of the sphere's).
pub const SPHERE_SEGMENTS: u32 = 64;
/// Triangles of a tessellated `disk` (area within 0.2% of the disk's).
pub const DISK_SEGMENTS: u32 = 64;

/// One shape's geometry, before it becomes triangles.
pub struct Geometry {
    /// Object-space mesh.
    pub raw: RawMesh,
    /// Mesh name: the shape's id, the file stem, or the plugin type.
    pub name: String,
    /// The mesh file, or the scene file for analytic shapes (for messages).
    pub file: PathBuf,
    /// Object-to-world.
    pub transform: Transform,
    /// Orientation switches.
    pub options: MeshOptions,
    /// True for Mitsuba's `sphere` (the unit sphere under `transform`).
    pub sphere: bool,
}

const SHAPE_KNOWN: &[&str] = &["bsdf", "emitter", "ref", "medium", "interior", "exterior"];

/// The geometry of shape `p`, or `None` when it is skipped (a missing
/// file, or an unsupported type when lenient). Nested `bsdf`/`ref`/
/// `emitter` objects are left for the caller.
pub fn geometry(cx: &mut Ctx<'_>, p: &Props<'_>) -> Result<Option<Geometry>, Error> {
    let el = p.el;
    let kind = p.kind();
    let mut transform = transform_param(cx, p, "to_world")?.unwrap_or_default();
    let flip = p.bool(cx, "flip_normals")?.unwrap_or(false);
    let id = el.attr("id").map(str::to_string);
    let (raw, name, file, face_normals) = match kind {
        "obj" | "ply" => {
            let f = p
                .string(cx, "filename")?
                .ok_or_else(|| el.err(format!("{kind} shape needs a filename")))?;
            let face = p.bool(cx, "face_normals")?.unwrap_or(false);
            let known = ["flip_tex_coords", "collapse", "max_smooth_angle", "srgb"];
            let mut all: Vec<&str> = known.to_vec();
            all.extend_from_slice(SHAPE_KNOWN);
            let path = match cx.resolve(el, f) {
                Ok(path) => path,
                Err(tried) => {
                    p.finish(cx, &all)?;
                    cx.missing_file(el, format!("mesh file '{f}' not found (tried {})", tried));
                    return Ok(None);
                }
            };
            let raw = load_mesh_file(&path).map_err(|e| referenced(e, el))?;
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| kind.to_string());
            p.finish(cx, &all)?;
            (raw, id.unwrap_or(stem), path, face)
        }
        "rectangle" | "cube" | "disk" | "sphere" => {
            let raw = match kind {
                "rectangle" => rectangle(),
                "cube" => cube(),
                "disk" => disk(DISK_SEGMENTS),
                _ => {
                    let c = p.point(cx, "center")?.unwrap_or_else(Vec3::zeros);
                    let r = p.float(cx, "radius")?.unwrap_or(1.0);
                    if r.is_nan() || r <= 0.0 {
                        return Err(el.err(format!("sphere radius {r} must be > 0")));
                    }
                    let local = Transform::scale(Vec3::new(r, r, r))
                        .and_then(|s| s.then(&Transform::translate(c)?))
                        .and_then(|s| s.then(&transform))
                        .map_err(|e| el.err(format!("sphere: {e}")))?;
                    transform = local;
                    let m = sphere(Vec3::zeros(), 1.0, SPHERE_SEGMENTS);
                    RawMesh {
                        positions: m.positions,
                        normals: Some(m.normals),
                        indices: m.indices,
                    }
                }
            };
            p.finish(cx, SHAPE_KNOWN)?;
            let name = id.unwrap_or_else(|| format!("{kind}@{}", el.line));
            (raw, name, el.file.to_path_buf(), false)
        }
        other => {
            cx.unsupported(
                el,
                format!("unsupported shape type '{other}' (supported: obj, ply, rectangle, cube, disk, sphere)"),
            )?;
            return Ok(None);
        }
    };
    Ok(Some(Geometry {
        raw,
        name,
        file,
        transform,
        options: MeshOptions {
            flip_normals: flip,
            face_normals,
        },
        sphere: kind == "sphere",
    }))
}

/// Adds "(named at scene:line)" to a mesh file's error.
fn referenced(e: Error, el: &Element) -> Error {
    match e {
        Error::Parse {
            path,
            line,
            message,
        } => Error::Parse {
            path,
            line,
            message: format!("{message} (mesh named at {})", el.at()),
        },
        Error::Io { path, source } => el.err(format!(
            "cannot read mesh file '{}': {source}",
            path.display()
        )),
        other => other,
    }
}

/// Mitsuba's `rectangle`: `[-1, 1]^2` at `z = 0`, normal `+z`.
pub fn rectangle() -> RawMesh {
    RawMesh {
        positions: vec![
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-1.0, 1.0, 0.0),
        ],
        normals: Some(vec![Vec3::z(); 4]),
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// Mitsuba's `cube`: `[-1, 1]^3`, four vertices per face, outward normals.
pub fn cube() -> RawMesh {
    let mut m = RawMesh {
        normals: Some(Vec::new()),
        ..RawMesh::default()
    };
    for axis in 0..3 {
        for sign in [-1.0, 1.0] {
            let mut n = Vec3::zeros();
            n[axis] = sign;
            // Two tangents with u x v = n.
            let mut u = Vec3::zeros();
            u[(axis + 1) % 3] = 1.0;
            let mut v = Vec3::zeros();
            v[(axis + 2) % 3] = sign;
            let base = m.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                m.positions.push(n + u * a + v * b);
                if let Some(ns) = m.normals.as_mut() {
                    ns.push(n);
                }
            }
            m.indices.push([base, base + 1, base + 2]);
            m.indices.push([base, base + 2, base + 3]);
        }
    }
    m
}

/// Mitsuba's `disk`: the unit disk at `z = 0`, normal `+z`, as a fan of
/// `n` triangles around the centre.
pub fn disk(n: u32) -> RawMesh {
    let mut positions = vec![Vec3::zeros()];
    for i in 0..n {
        let a = std::f64::consts::TAU * i as Float / n as Float;
        positions.push(Vec3::new(a.cos(), a.sin(), 0.0));
    }
    let indices = (0..n).map(|i| [0, 1 + i, 1 + (i + 1) % n]).collect();
    RawMesh {
        normals: Some(vec![Vec3::z(); positions.len()]),
        positions,
        indices,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_outward(m: &RawMesh, centre: Vec3) {
        for t in &m.indices {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            let g = (b - a).cross(&(c - a));
            assert!(g.dot(&((a + b + c) / 3.0 - centre)) >= 0.0, "{t:?}");
            let n = m.normals.as_ref().unwrap()[t[0] as usize];
            assert!(g.dot(&n) > 0.0);
        }
    }

    #[test]
    fn analytic_shapes_face_outward_with_the_right_area() {
        let area = |m: &RawMesh| -> Float {
            m.indices
                .iter()
                .map(|t| {
                    let [a, b, c] = t.map(|i| m.positions[i as usize]);
                    0.5 * (b - a).cross(&(c - a)).norm()
                })
                .sum()
        };
        let r = rectangle();
        assert_eq!(area(&r), 4.0);
        check_outward(&r, Vec3::new(0.0, 0.0, -1.0));
        let c = cube();
        assert_eq!(c.indices.len(), 12);
        assert!((area(&c) - 24.0).abs() < 1e-12);
        check_outward(&c, Vec3::zeros());
        let d = disk(DISK_SEGMENTS);
        let want =
            0.5 * DISK_SEGMENTS as Float * (std::f64::consts::TAU / DISK_SEGMENTS as Float).sin();
        assert!((area(&d) - want).abs() < 1e-12);
        assert!((area(&d) / std::f64::consts::PI - 1.0).abs() < 2e-3);
        check_outward(&d, Vec3::new(0.0, 0.0, -1.0));
    }
}
