//! Wavefront OBJ meshes, read with `tobj` after a strict line-by-line check.
//!
//! `tobj` reports errors without a line, so the text is first checked here:
//! every `v` and `vn` statement must hold three finite numbers (a fourth
//! `w` of a `v` must be finite and non-zero), every `vt` one to three, every `f` and `l` index must
//! parse and refer to an element defined before it (1-based, or negative
//! relative to the end), and faces must either all reference normals or none
//! do. Each failure names the file and its 1-based line.
//!
//! Then `tobj` loads with `single_index` (one index per distinct position /
//! normal pair) and `triangulate` (fans). Texture coordinates (`vt`) are
//! read here, per face corner, so that a UV seam does not split the
//! vertices that computed normals share; `v` is flipped to `1 - v`, as
//! Mitsuba reads an OBJ (an image's top row is `v = 0` to a bitmap
//! lookup). A face without them gets its barycentric corners. Every object and
//! group (`o`, `g`) of the file is merged into one mesh whose vertices are
//! shared across groups. Materials (`mtllib`, `usemtl`) are ignored: the
//! scene file assigns the material; polylines and points (`l`, `p`) are
//! not surfaces and are ignored.

use std::path::Path;

use crate::error::Error;
use crate::math::{Float, Vec3};

use super::mesh::RawMesh;

/// Parses the OBJ `text` of the file `path` into one merged mesh.
pub fn parse_obj(text: &str, path: &Path) -> Result<RawMesh, Error> {
    check_text(text, path)?;
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ..Default::default()
    };
    // One model: drop the statements that would split it (o, g, usemtl) so
    // that every face indexes the same vertex list and vertices are shared
    // across groups (for computed normals). Drop polylines and points (l, p)
    // too: tobj would read `l a b c` as a triangle.
    // Texture coordinates are unused: dropping them from faces keeps
    // vertices that differ only by texcoord (UV seams) shared.
    let merged: String = text
        .lines()
        .map(|l| match l.split_whitespace().next() {
            Some("o" | "g" | "usemtl" | "mtllib" | "l" | "p") => String::new(),
            Some("f") => l
                .split_whitespace()
                .map(without_texcoord)
                .collect::<Vec<_>>()
                .join(" "),
            _ => l.to_string(),
        })
        .flat_map(|l| [l, "\n".to_string()])
        .collect();
    let (models, _materials) = tobj::load_obj_buf(&mut merged.as_bytes(), &opts, |_| {
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| Error::parse(path, None, format!("malformed OBJ: {e}")))?;

    let mut raw = RawMesh::default();
    let mut normals: Vec<Vec3> = Vec::new();
    let mut all_have_normals = true;
    for model in &models {
        let m = &model.mesh;
        let base = u32::try_from(raw.positions.len())
            .map_err(|_| Error::parse(path, None, "more than 2^32 vertices"))?;
        let nv = m.positions.len() / 3;
        raw.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        if m.normals.len() == m.positions.len() {
            normals.extend(
                m.normals
                    .chunks_exact(3)
                    .map(|c| Vec3::new(c[0], c[1], c[2])),
            );
        } else {
            all_have_normals &= m.indices.is_empty();
            normals.extend(std::iter::repeat_n(Vec3::zeros(), nv));
        }
        raw.indices.extend(
            m.indices
                .chunks_exact(3)
                .map(|c| [c[0] + base, c[1] + base, c[2] + base]),
        );
    }
    if all_have_normals && !raw.indices.is_empty() {
        raw.normals = Some(normals);
    }
    raw.texcoords = face_texcoords(text);
    if let Some(uv) = &raw.texcoords
        && uv.len() != raw.indices.len()
    {
        return Err(Error::parse(
            path,
            None,
            format!(
                "{} faces with texture coordinates, but tobj read {} triangles",
                uv.len(),
                raw.indices.len()
            ),
        ));
    }
    Ok(raw)
}

/// Per triangle of the fans `(0, i, i + 1)` of every face, its corners'
/// `(u, 1 - v)`; `None` when no face references a texture coordinate.
/// The references were checked by [`check_text`].
fn face_texcoords(text: &str) -> Option<Vec<[[Float; 2]; 3]>> {
    let mut vt: Vec<[Float; 2]> = Vec::new();
    let mut out = Vec::new();
    let mut any = false;
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("vt") => {
                // (Checked finite by `check_text`.)
                let mut c = words.map(|w| w.parse::<Float>().unwrap_or(0.0));
                let u = c.next().unwrap_or(0.0);
                let v = c.next().unwrap_or(0.0);
                vt.push([u, 1.0 - v]);
            }
            Some("f") => {
                let corners: Vec<Option<[Float; 2]>> = words
                    .map(|r| {
                        let t = r.split('/').nth(1).filter(|t| !t.is_empty())?;
                        let i: i64 = t.parse().ok()?;
                        let k = if i < 0 { vt.len() as i64 + i } else { i - 1 };
                        vt.get(usize::try_from(k).ok()?).copied()
                    })
                    .collect();
                let all = corners.iter().all(Option::is_some);
                any |= all;
                for i in 1..corners.len().saturating_sub(1) {
                    out.push(if all {
                        [0, i, i + 1].map(|k| corners[k].unwrap_or_default())
                    } else {
                        super::mesh::BARYCENTRIC_UV
                    });
                }
            }
            _ => {}
        }
    }
    any.then_some(out)
}

/// A face vertex `v`, `v/vt`, `v//vn` or `v/vt/vn` without its texcoord.
fn without_texcoord(r: &str) -> String {
    let mut parts = r.split('/');
    match (parts.next(), parts.next(), parts.next()) {
        (Some(v), _, Some(n)) if !n.is_empty() => format!("{v}//{n}"),
        (Some(v), _, _) => v.to_string(),
        _ => r.to_string(),
    }
}

/// The line-by-line check described in the module documentation.
fn check_text(text: &str, path: &Path) -> Result<(), Error> {
    let (mut nv, mut nt, mut nn) = (0usize, 0usize, 0usize);
    // Line of the first face, and whether it referenced normals.
    let mut faces_normals: Option<(usize, bool)> = None;
    for (i, line) in text.lines().enumerate() {
        let lineno = i + 1;
        let err = |msg: String| Error::parse(path, Some(lineno), msg);
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let args: Vec<&str> = words.collect();
        match keyword {
            "v" | "vn" => {
                let what = if keyword == "v" {
                    "vertex position"
                } else {
                    "vertex normal"
                };
                // A position may carry a w (4) or an RGB colour (6).
                let counts: &[usize] = if keyword == "v" { &[3, 4, 6] } else { &[3] };
                if !counts.contains(&args.len()) {
                    return Err(err(format!(
                        "malformed OBJ {what}: expected 3 numbers, found '{}'",
                        args.join(" ")
                    )));
                }
                let mut vals = Vec::with_capacity(args.len());
                for a in &args {
                    let v: f64 = a
                        .parse()
                        .map_err(|_| err(format!("malformed OBJ {what}: '{a}' is not a number")))?;
                    vals.push(v);
                }
                let w_bad = args.len() == 4 && (vals[3] == 0.0 || !vals[3].is_finite());
                if vals[..3].iter().any(|v| !v.is_finite()) || w_bad {
                    return Err(err(format!("non-finite {what} ({})", args.join(" "))));
                }
                if keyword == "v" {
                    nv += 1;
                } else {
                    nn += 1;
                }
            }
            "vt" => {
                // u, and optionally v and w, each a finite number.
                if !(1..=3).contains(&args.len())
                    || args
                        .iter()
                        .any(|a| !a.parse::<f64>().is_ok_and(f64::is_finite))
                {
                    return Err(err(format!(
                        "malformed OBJ texture coordinate: expected 1 to 3 finite numbers, found '{}'",
                        args.join(" ")
                    )));
                }
                nt += 1;
            }
            "f" | "l" => {
                let min = if keyword == "f" { 3 } else { 2 };
                if args.len() < min {
                    return Err(err(format!(
                        "malformed OBJ {}: needs at least {min} vertices",
                        if keyword == "f" { "face" } else { "line" }
                    )));
                }
                for a in &args {
                    let has_normal = check_vertex_ref(a, [nv, nt, nn]).map_err(err)?;
                    if keyword != "f" {
                        continue;
                    }
                    match faces_normals {
                        None => faces_normals = Some((lineno, has_normal)),
                        Some((first, had)) if had != has_normal => {
                            return Err(err(format!(
                                "face vertex '{a}' {} a normal, but the face on line {first} {}: \
                                 give normals for all faces or none",
                                if has_normal { "has" } else { "lacks" },
                                if had { "has one" } else { "does not" }
                            )));
                        }
                        Some(_) => {}
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Checks one `v`, `v/vt`, `v//vn` or `v/vt/vn` reference against the
/// counts `[positions, texcoords, normals]` defined so far; returns whether
/// it references a normal.
fn check_vertex_ref(r: &str, counts: [usize; 3]) -> Result<bool, String> {
    let parts: Vec<&str> = r.split('/').collect();
    if parts.len() > 3 || parts[0].is_empty() {
        return Err(format!("malformed OBJ face vertex '{r}'"));
    }
    const NAMES: [&str; 3] = ["vertex", "texture coordinate", "normal"];
    for (k, part) in parts.iter().enumerate() {
        if part.is_empty() {
            continue;
        }
        let idx: i64 = part
            .parse()
            .map_err(|_| format!("malformed OBJ face vertex '{r}': '{part}' is not an index"))?;
        let n = counts[k] as i64;
        let ok = (1..=n).contains(&idx) || (idx < 0 && -idx <= n);
        if !ok {
            return Err(format!(
                "face {} index {idx} in '{r}' is out of range: {n} defined so far",
                NAMES[k]
            ));
        }
    }
    Ok(parts.len() == 3 && !parts[2].is_empty())
}
