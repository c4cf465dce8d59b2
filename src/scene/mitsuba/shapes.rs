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
                    let mut raw = RawMesh {
                        positions: m.positions,
                        normals: Some(m.normals),
                        indices: m.indices,
                        texcoords: None,
                    };
                    raw.texcoords = Some(sphere_uv(&raw));
                    raw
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
        // Mitsuba's `((x + 1) / 2, (y + 1) / 2)`.
        texcoords: Some(vec![
            [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            [[0.0, 0.0], [1.0, 1.0], [0.0, 1.0]],
        ]),
    }
}

/// Mitsuba's `cube`: `[-1, 1]^3`, four vertices per face, outward
/// normals, and Mitsuba 3's own vertices, faces and UVs
/// (`src/shapes/cube.cpp`), so that a texture lands as it does there.
pub fn cube() -> RawMesh {
    const P: [[Float; 3]; 24] = [
        [1., -1., -1.],
        [1., -1., 1.],
        [-1., -1., 1.],
        [-1., -1., -1.],
        [1., 1., -1.],
        [-1., 1., -1.],
        [-1., 1., 1.],
        [1., 1., 1.],
        [1., -1., -1.],
        [1., 1., -1.],
        [1., 1., 1.],
        [1., -1., 1.],
        [1., -1., 1.],
        [1., 1., 1.],
        [-1., 1., 1.],
        [-1., -1., 1.],
        [-1., -1., 1.],
        [-1., 1., 1.],
        [-1., 1., -1.],
        [-1., -1., -1.],
        [1., 1., -1.],
        [1., -1., -1.],
        [-1., -1., -1.],
        [-1., 1., -1.],
    ];
    const UV: [[Float; 2]; 4] = [[0., 1.], [1., 1.], [1., 0.], [0., 0.]];
    let positions: Vec<Vec3> = P.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let mut indices = Vec::new();
    let mut texcoords = Vec::new();
    let mut normals = vec![Vec3::zeros(); 24];
    for f in 0..6u32 {
        let b = 4 * f;
        for t in [[0, 1, 2], [3, 0, 2]] {
            indices.push(t.map(|i| b + i));
            texcoords.push(t.map(|i| UV[i as usize]));
        }
        let [p0, p1, p2] = [0, 1, 2].map(|i| positions[(b + i) as usize]);
        let n = (p1 - p0).cross(&(p2 - p0)).normalize();
        normals[b as usize..(b + 4) as usize].fill(n);
    }
    RawMesh {
        positions,
        normals: Some(normals),
        indices,
        texcoords: Some(texcoords),
    }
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
    // Mitsuba's `(r, phi / 2 pi)`; the centre takes its face's middle angle.
    let texcoords = (0..n)
        .map(|i| {
            let (a, b) = (i as Float / n as Float, (i + 1) as Float / n as Float);
            [[0.0, 0.5 * (a + b)], [1.0, a], [1.0, b]]
        })
        .collect();
    RawMesh {
        normals: Some(vec![Vec3::z(); positions.len()]),
        positions,
        indices,
        texcoords: Some(texcoords),
    }
}

/// Mitsuba's UVs of a unit sphere about the origin, per corner: `(phi / 2
/// pi, theta / pi)`, `theta` from `+z` and `phi = atan2(y, x)` in `[0, 2
/// pi)`. A face across the seam `phi = 0` takes its small angles past 1; a
/// corner on the axis takes its face's other corners' mean angle.
pub fn sphere_uv(m: &RawMesh) -> Vec<[[Float; 2]; 3]> {
    use std::f64::consts::{PI, TAU};
    m.indices
        .iter()
        .map(|t| {
            let p = t.map(|i| m.positions[i as usize].normalize());
            let on_axis = p.map(|p| p.x.hypot(p.y) < 1e-9);
            let mut u = p.map(|p| p.y.atan2(p.x).rem_euclid(TAU) / TAU);
            let off: Vec<Float> = (0..3).filter(|&k| !on_axis[k]).map(|k| u[k]).collect();
            let (lo, hi) = off.iter().fold((1.0 as Float, 0.0 as Float), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
            if hi - lo > 0.5 {
                for k in 0..3 {
                    if !on_axis[k] && u[k] < 0.5 {
                        u[k] += 1.0;
                    }
                }
            }
            let mid = (0..3).filter(|&k| !on_axis[k]).map(|k| u[k]).sum::<Float>()
                / off.len().max(1) as Float;
            std::array::from_fn(|k| {
                let v = p[k].z.clamp(-1.0, 1.0).acos() / PI;
                [if on_axis[k] { mid } else { u[k] }, v]
            })
        })
        .collect()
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
