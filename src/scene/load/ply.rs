//! Stanford PLY meshes (ASCII, binary little- and big-endian), read with
//! `ply-rs-bw`.
//!
//! Accepted content: an element `vertex` with scalar properties `x`, `y`,
//! `z` (any numeric type), optionally all three of `nx`, `ny`, `nz`, and
//! optionally texture coordinates named as Mitsuba reads them (`u`/`v`,
//! `s`/`t`, `texture_u`/`texture_v` or `texture_s`/`texture_t`); an
//! element `face` with a list property `vertex_indices` (or `vertex_index`)
//! of any integer type. Polygons are triangulated as fans `(0, i, i+1)`.
//! Other elements and properties are ignored. Errors name the file and the
//! vertex or face index (and, for header and ASCII errors, the line).

use std::path::Path;

use ply_rs_bw::parser::Parser;
use ply_rs_bw::ply::{DefaultElement, KeyMap, Property, PropertyDef};

use crate::error::Error;
use crate::math::Vec3;

use super::mesh::RawMesh;

/// Parses the PLY `bytes` of the file `path` into a mesh.
pub fn parse_ply(bytes: &[u8], path: &Path) -> Result<RawMesh, Error> {
    check_counts(bytes).map_err(|msg| Error::parse(path, None, msg))?;
    let parser = Parser::<DefaultElement>::new();
    let mut src = bytes;
    let ply = parser.read_ply(&mut src).map_err(|e| {
        // Lines count only in the header and in ASCII payloads.
        let line = e
            .line()
            .filter(|&l| l <= header_lines(bytes) || is_ascii(bytes));
        let text = e.to_string();
        let prefix = e.line().map(|l| format!("Line {l}: ")).unwrap_or_default();
        let msg = text.strip_prefix(&prefix).unwrap_or(&text);
        Error::parse(path, line, format!("malformed PLY: {msg}"))
    })?;
    let err = |msg: String| Error::parse(path, None, msg);

    let empty = Vec::new();
    let vertices = ply.payload.get("vertex").unwrap_or(&empty);
    let Some(vertex) = ply.header.elements.get("vertex") else {
        return Err(err("malformed PLY: no 'vertex' element".into()));
    };
    let props = &vertex.properties;
    let mut raw = positions_and_normals(vertices, props, &err)?;
    let uvs = texture_coordinates(vertices, props, &err)?;
    let faces = ply.payload.get("face").unwrap_or(&empty);
    triangulate(faces, &uvs, &mut raw, &err)?;
    Ok(raw)
}

/// A closure that makes an error of the file from a message.
type ErrorOf<'a> = dyn Fn(String) -> Error + 'a;

/// The vertices' positions, and their normals where the file has all of
/// `nx`, `ny`, `nz` (every one finite).
fn positions_and_normals(
    vertices: &[DefaultElement],
    props: &KeyMap<PropertyDef>,
    err: &ErrorOf,
) -> Result<RawMesh, Error> {
    let has_normals = ["nx", "ny", "nz"]
        .iter()
        .filter(|k| props.contains_key(**k))
        .count();
    if has_normals != 0 && has_normals != 3 {
        return Err(err(
            "malformed PLY: vertex normals need all of nx, ny, nz".into()
        ));
    }
    let mut raw = RawMesh::default();
    let mut normals = Vec::with_capacity(if has_normals == 3 { vertices.len() } else { 0 });
    for (i, v) in vertices.iter().enumerate() {
        let get = |key: &str| -> Result<f64, Error> {
            let p = v
                .get(key)
                .ok_or_else(|| err(format!("malformed PLY: vertex {i} has no property '{key}'")))?;
            scalar(p).ok_or_else(|| {
                err(format!(
                    "malformed PLY: vertex property '{key}' is a list, expected a number"
                ))
            })
        };
        let p = Vec3::new(get("x")?, get("y")?, get("z")?);
        if !crate::math::is_finite(&p) {
            return Err(err(format!(
                "vertex {i} has a non-finite position ({}, {}, {})",
                p.x, p.y, p.z
            )));
        }
        raw.positions.push(p);
        if has_normals == 3 {
            let n = Vec3::new(get("nx")?, get("ny")?, get("nz")?);
            if !crate::math::is_finite(&n) {
                return Err(err(format!(
                    "vertex {i} has a non-finite normal ({}, {}, {})",
                    n.x, n.y, n.z
                )));
            }
            normals.push(n);
        }
    }
    if has_normals == 3 {
        raw.normals = Some(normals);
    }
    Ok(raw)
}

/// The vertices' texture coordinates under any of the names Mitsuba reads
/// (not flipped); none where the file has none.
fn texture_coordinates(
    vertices: &[DefaultElement],
    props: &KeyMap<PropertyDef>,
    err: &ErrorOf,
) -> Result<Vec<[f64; 2]>, Error> {
    let uv_names = [
        ("u", "v"),
        ("s", "t"),
        ("texture_u", "texture_v"),
        ("texture_s", "texture_t"),
    ]
    .into_iter()
    .find(|(a, b)| props.contains_key(*a) && props.contains_key(*b));
    let mut uvs: Vec<[f64; 2]> = Vec::new();
    if let Some((a, b)) = uv_names {
        for (i, v) in vertices.iter().enumerate() {
            let get = |k: &str| v.get(k).and_then(scalar);
            match (get(a), get(b)) {
                (Some(x), Some(y)) if x.is_finite() && y.is_finite() => uvs.push([x, y]),
                _ => {
                    return Err(err(format!(
                        "vertex {i} has no finite texture coordinates '{a}', '{b}'"
                    )));
                }
            }
        }
    }
    Ok(uvs)
}

/// The faces as fans of triangles into `raw`, with their corners' texture
/// coordinates where `uvs` has them.
fn triangulate(
    faces: &[DefaultElement],
    uvs: &[[f64; 2]],
    raw: &mut RawMesh,
    err: &ErrorOf,
) -> Result<(), Error> {
    let mut texcoords = Vec::new();
    let nv = raw.positions.len();
    for (f, face) in faces.iter().enumerate() {
        let list = face
            .get("vertex_indices")
            .or_else(|| face.get("vertex_index"))
            .ok_or_else(|| {
                err(format!(
                    "malformed PLY: face {f} has no 'vertex_indices' (or 'vertex_index') list"
                ))
            })?;
        let idx = int_list(list).ok_or_else(|| {
            err("malformed PLY: face vertex indices must be a list of integers".into())
        })?;
        if idx.len() < 3 {
            return Err(err(format!(
                "malformed PLY: face {f} has {} vertices, needs at least 3",
                idx.len()
            )));
        }
        if let Some(bad) = idx.iter().find(|&&i| i < 0 || i as usize >= nv) {
            return Err(err(format!(
                "face {f} has vertex index {bad} out of range: the file has {nv} vertices"
            )));
        }
        let idx: Vec<u32> = idx.into_iter().map(|i| i as u32).collect();
        for k in 1..idx.len() - 1 {
            let t = [idx[0], idx[k], idx[k + 1]];
            raw.indices.push(t);
            if !uvs.is_empty() {
                texcoords.push(t.map(|i| uvs[i as usize]));
            }
        }
    }
    if !uvs.is_empty() {
        raw.texcoords = Some(texcoords);
    }
    Ok(())
}

/// The number of header lines (through `end_header`), or all lines when
/// there is no `end_header`.
fn header_lines(bytes: &[u8]) -> usize {
    let end = bytes
        .windows(10)
        .position(|w| w == b"end_header")
        .unwrap_or(bytes.len());
    bytes[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// Refuses a header whose element counts cannot fit in the file: every
/// property of every element takes at least one byte of payload, so a
/// count beyond that is a corrupt or hostile header, and the PLY reader
/// would reserve memory for it before reading (found by fuzzing: a 2 KB
/// file declaring 33 million vertices ran out of memory).
fn check_counts(bytes: &[u8]) -> Result<(), String> {
    let Some(end) = bytes.windows(10).position(|w| w == b"end_header") else {
        return Ok(()); // the reader reports the missing header end
    };
    let header = String::from_utf8_lossy(&bytes[..end]);
    let payload = (bytes.len() - end) as u128;
    let mut need: u128 = 0;
    let mut current: Option<(String, u128, u128)> = None;
    let close = |c: Option<(String, u128, u128)>, need: &mut u128| -> Result<(), String> {
        if let Some((name, count, props)) = c {
            *need = need.saturating_add(count.saturating_mul(props.max(1)));
            if *need > payload {
                return Err(format!(
                    "malformed PLY: element '{name}' declares {count} entries, more than the \
                     {payload} bytes of data after the header can hold"
                ));
            }
        }
        Ok(())
    };
    for line in header.lines() {
        let mut w = line.split_whitespace();
        match w.next() {
            Some("element") => {
                close(current.take(), &mut need)?;
                let name = w.next().unwrap_or("").to_string();
                let count = w.next().and_then(|c| c.parse::<u128>().ok()).unwrap_or(0);
                current = Some((name, count, 0));
            }
            Some("property") => {
                if let Some(c) = &mut current {
                    c.2 += 1;
                }
            }
            _ => {}
        }
    }
    close(current, &mut need)
}

/// True when the header declares `format ascii`.
fn is_ascii(bytes: &[u8]) -> bool {
    let end = bytes.len().min(256);
    bytes[..end].windows(12).any(|w| w == b"format ascii")
}

/// A scalar property as `f64`; `None` for lists.
fn scalar(p: &Property) -> Option<f64> {
    Some(match *p {
        Property::Char(v) => v.into(),
        Property::UChar(v) => v.into(),
        Property::Short(v) => v.into(),
        Property::UShort(v) => v.into(),
        Property::Int(v) => v.into(),
        Property::UInt(v) => v.into(),
        Property::Float(v) => v.into(),
        Property::Double(v) => v,
        _ => return None,
    })
}

/// An integer list property as `i64`s; `None` for scalars and float lists.
fn int_list(p: &Property) -> Option<Vec<i64>> {
    Some(match p {
        Property::ListChar(v) => v.iter().map(|&x| x.into()).collect(),
        Property::ListUChar(v) => v.iter().map(|&x| x.into()).collect(),
        Property::ListShort(v) => v.iter().map(|&x| x.into()).collect(),
        Property::ListUShort(v) => v.iter().map(|&x| x.into()).collect(),
        Property::ListInt(v) => v.iter().map(|&x| x.into()).collect(),
        Property::ListUInt(v) => v.iter().map(|&x| x.into()).collect(),
        _ => return None,
    })
}
