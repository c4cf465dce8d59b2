//! Turning a raw indexed mesh into the scene's triangles.
//!
//! Steps, in order, for one mesh:
//!
//! 1. positions map by the transform `A x + b`, file normals by `A^-T n`
//!    (renormalized); when `det A < 0` vertices 1 and 2 of every triangle
//!    swap so that the geometric normal `(p1-p0) x (p2-p0)` keeps agreeing
//!    with the transformed normals (pbrt's handedness rule);
//! 2. `flip_normals` reverses the winding and negates file normals;
//! 3. zero-area triangles, `|(p1-p0) x (p2-p0)| / 2 <= 1e-12 d^2` with `d`
//!    the diagonal of the mesh's transformed bounding box (or exactly 0),
//!    are dropped and counted;
//! 4. without file normals (or with `face_normals`), normals are computed:
//!    area-weighted vertex normals `n_v = normalize(sum over faces at v of
//!    (p1-p0) x (p2-p0))`, or each face's own unit geometric normal;
//! 5. a zero-length (or non-finite) vertex normal is replaced by its
//!    triangle's unit geometric normal, and counted;
//! 6. a triangle wound against all three of its file normals (`n_v . g <
//!    0` at each vertex, `g` the geometric normal) is rendered as the
//!    normals say: vertices 1 and 2 swap, so that the side the normals
//!    point to is the outside (a dielectric's `ext_ior` side), and the
//!    triangles are counted.
//!
//! Surface coordinates (UV) travel with their triangle's corners through
//! every swap; a mesh without any gets each triangle's barycentric corners
//! `(0, 0), (1, 0), (0, 1)`, Mitsuba's default.
//!
//! Every count above becomes one warning per mesh in the loader's list.

use std::path::Path;

use crate::error::Error;
use crate::math::{Aabb, Float, Vec3};
use crate::scene::{MaterialId, Mesh, Triangle};

use super::transform::Transform;

/// Relative area below which a triangle counts as degenerate: `area <=
/// DEGENERATE_AREA * d^2` with `d` the mesh's bounding-box diagonal.
pub const DEGENERATE_AREA: Float = 1e-12;

/// An indexed triangle mesh as read from a file, before any transform.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex normals, indexed like `positions` (not necessarily unit).
    pub normals: Option<Vec<Vec3>>,
    /// Triangles as indices into `positions`, counter-clockwise seen from
    /// the side the normals point to.
    pub indices: Vec<[u32; 3]>,
    /// Per triangle, the surface coordinates `(u, v)` of its corners,
    /// parallel to `indices` (per corner, since an OBJ's seams give one
    /// position several).
    pub texcoords: Option<Vec<[[Float; 2]; 3]>>,
}

/// The corners' coordinates of a triangle without any: its barycentrics.
pub const BARYCENTRIC_UV: [[Float; 2]; 3] = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];

/// One mesh's triangles, their corners' surface coordinates (parallel)
/// and its record.
pub struct Built {
    /// The triangles.
    pub triangles: Vec<Triangle>,
    /// Their corners' `(u, v)`.
    pub texcoords: Vec<[[Float; 2]; 3]>,
    /// The mesh's record.
    pub mesh: Mesh,
}

/// Per-mesh switches of the scene file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshOptions {
    /// Reverse the orientation: winding and normals.
    pub flip_normals: bool,
    /// Ignore file normals and use each face's geometric normal.
    pub face_normals: bool,
}

/// Where a raw mesh goes in the scene, and how.
#[derive(Clone, Copy, Debug)]
pub struct MeshSpec<'a> {
    /// The mesh's name (for messages and [`Mesh::name`]).
    pub name: &'a str,
    /// The file it came from (for messages).
    pub file: &'a Path,
    /// Its material.
    pub material: MaterialId,
    /// Its index in [`crate::scene::Scene::meshes`].
    pub mesh_index: u32,
    /// Global id its first triangle will get.
    pub first_triangle: u32,
    /// Object-to-world transform.
    pub transform: &'a Transform,
    /// Orientation switches.
    pub options: MeshOptions,
}

/// Transforms, cleans and flattens `raw` into triangles plus its [`Mesh`]
/// record, appending one warning per kind of repair to `warnings`.
///
/// Errors (naming `spec.file`): an index out of range, a non-finite
/// position or normal (in the file, or after the transform).
pub fn build_triangles(
    raw: &RawMesh,
    spec: &MeshSpec<'_>,
    warnings: &mut Vec<String>,
) -> Result<Built, Error> {
    let file = spec.file;
    check_indices(raw, file)?;
    let label = format!("mesh '{}' ({})", spec.name, file.display());
    let xf = spec.transform;
    let positions = world_positions(raw, xf, file)?;
    let file_normals = world_normals(raw, spec)?;
    // Orientation: one swap for a mirroring transform, one for flip_normals.
    let swap = xf.swaps_handedness() != spec.options.flip_normals;
    let (kept, mut kept_uv, dropped) = nondegenerate(raw, &positions, swap);
    if dropped > 0 {
        warnings.push(format!(
            "{label}: dropped {dropped} zero-area triangle{}",
            plural(dropped)
        ));
    }
    let computed = file_normals.is_none();
    let vertex_normals: Option<Vec<Vec3>> = match file_normals {
        Some(ns) => Some(ns),
        None if spec.options.face_normals => {
            warnings.push(format!(
                "{label}: face_normals set: using each face's geometric normal"
            ));
            None
        }
        None => {
            warnings.push(format!(
                "{label}: no normals in the file: computed area-weighted vertex normals"
            ));
            Some(area_weighted_normals(&positions, &kept))
        }
    };
    let (triangles, replaced, rewound) = assemble(
        spec,
        &positions,
        &kept,
        &mut kept_uv,
        vertex_normals.as_deref(),
        computed,
    );
    if replaced > 0 {
        warnings.push(format!(
            "{label}: replaced {replaced} zero-length vertex normal{} by the triangle's geometric normal",
            plural(replaced)
        ));
    }
    if rewound > 0 {
        warnings.push(format!(
            "{label}: {rewound} of {} triangles are wound against their vertex normals: rendered as the normals say (their winding reversed, the normals' side outside)",
            kept.len()
        ));
    }
    if triangles.is_empty() {
        warnings.push(format!("{label}: no triangles left: the mesh is empty"));
    }
    let count = u32::try_from(triangles.len())
        .map_err(|_| Error::parse(file, None, "more than 2^32 triangles"))?;
    let mesh = Mesh {
        name: spec.name.to_string(),
        material: spec.material,
        first_triangle: spec.first_triangle,
        triangle_count: count,
        dropped_degenerate: dropped,
        computed_normals: computed,
        texcoords: raw.texcoords.is_some(),
    };
    Ok(Built {
        triangles,
        texcoords: kept_uv,
        mesh,
    })
}

/// The counts and ranges of a raw mesh checked: a finite texture-coordinate
/// triple per face, a normal per vertex, every index a vertex.
fn check_indices(raw: &RawMesh, file: &Path) -> Result<(), Error> {
    if let Some(uv) = &raw.texcoords {
        if uv.len() != raw.indices.len() {
            return Err(Error::parse(
                file,
                None,
                format!(
                    "{} texture coordinate triples for {} faces",
                    uv.len(),
                    raw.indices.len()
                ),
            ));
        }
        if let Some(f) = uv
            .iter()
            .position(|t| t.iter().flatten().any(|x| !x.is_finite()))
        {
            return Err(Error::parse(
                file,
                None,
                format!("face {f} has non-finite texture coordinates {:?}", uv[f]),
            ));
        }
    }
    let nv = raw.positions.len();
    if let Some(normals) = &raw.normals
        && normals.len() != nv
    {
        return Err(Error::parse(
            file,
            None,
            format!("{} normals for {nv} vertices", normals.len()),
        ));
    }
    if let Some((f, idx)) = raw
        .indices
        .iter()
        .enumerate()
        .find(|(_, t)| t.iter().any(|&i| i as usize >= nv))
    {
        return Err(Error::parse(
            file,
            None,
            format!("face {f} has vertex indices {idx:?}, but the mesh has {nv} vertices"),
        ));
    }
    Ok(())
}

/// The vertices under the mesh's transform, each finite.
fn world_positions(raw: &RawMesh, xf: &Transform, file: &Path) -> Result<Vec<Vec3>, Error> {
    let positions: Vec<Vec3> = raw.positions.iter().map(|p| xf.point(p)).collect();
    if let Some(i) = positions.iter().position(|p| !crate::math::is_finite(p)) {
        return Err(Error::parse(
            file,
            None,
            format!(
                "vertex {i} is not finite after the transform: {:?}",
                raw.positions[i]
            ),
        ));
    }
    Ok(positions)
}

/// The file's vertex normals under the transform (unit, flipped with
/// `flip_normals`; a zero normal stays zero), or `None` without them or
/// with `face_normals`.
fn world_normals(raw: &RawMesh, spec: &MeshSpec<'_>) -> Result<Option<Vec<Vec3>>, Error> {
    let (file, xf) = (spec.file, spec.transform);
    let use_file_normals = raw.normals.is_some() && !spec.options.face_normals;
    let sign = if spec.options.flip_normals { -1.0 } else { 1.0 };
    let file_normals: Option<Vec<Vec3>> = match (&raw.normals, use_file_normals) {
        (Some(ns), true) => {
            let mut out = Vec::with_capacity(ns.len());
            for (i, n) in ns.iter().enumerate() {
                if !crate::math::is_finite(n) {
                    return Err(Error::parse(
                        file,
                        None,
                        format!("normal of vertex {i} is not finite: {n:?}"),
                    ));
                }
                let m = xf.normal(n);
                let len = m.norm();
                out.push(if len > 0.0 && len.is_finite() {
                    m * (sign / len)
                } else {
                    Vec3::zeros()
                });
            }
            Some(out)
        }
        _ => None,
    };
    Ok(file_normals)
}

/// A face's texture coordinates, per corner.
type FaceUv = [[Float; 2]; 3];

/// The faces of nonzero area (wound the other way where `swap`), with their
/// texture coordinates, and how many were dropped.
fn nondegenerate(
    raw: &RawMesh,
    positions: &[Vec3],
    swap: bool,
) -> (Vec<[u32; 3]>, Vec<FaceUv>, u32) {
    let uv_of = |f: usize| raw.texcoords.as_ref().map_or(BARYCENTRIC_UV, |t| t[f]);
    let bbox = Aabb::from_points(positions);
    let diag2 = if positions.is_empty() {
        0.0
    } else {
        (bbox.max - bbox.min).norm_squared()
    };
    let mut kept: Vec<[u32; 3]> = Vec::with_capacity(raw.indices.len());
    let mut kept_uv: Vec<[[Float; 2]; 3]> = Vec::with_capacity(raw.indices.len());
    let mut dropped = 0u32;
    for (f, &[a, b, c]) in raw.indices.iter().enumerate() {
        let [ua, ub, uc] = uv_of(f);
        let (t, uv) = if swap {
            ([a, c, b], [ua, uc, ub])
        } else {
            ([a, b, c], [ua, ub, uc])
        };
        let g = cross(positions, t);
        let area = 0.5 * g.norm();
        if area == 0.0 || area <= DEGENERATE_AREA * diag2 || !area.is_finite() {
            dropped += 1;
        } else {
            kept.push(t);
            kept_uv.push(uv);
        }
    }
    (kept, kept_uv, dropped)
}

/// Area-weighted vertex normals of the faces `kept` (zero where a vertex
/// has no face of nonzero area).
fn area_weighted_normals(positions: &[Vec3], kept: &[[u32; 3]]) -> Vec<Vec3> {
    let nv = positions.len();
    let mut acc = vec![Vec3::zeros(); nv];
    for &t in kept {
        let g = cross(positions, t);
        for i in t {
            acc[i as usize] += g;
        }
    }
    acc.into_iter()
        .map(|s| {
            let l = s.norm();
            if l > 0.0 && l.is_finite() {
                s / l
            } else {
                Vec3::zeros()
            }
        })
        .collect()
}

/// The triangles of the faces `kept`: rewound where all three file normals
/// face away from the geometric normal (unless the normals were
/// computed), a zero vertex normal replaced by the geometric one; with the
/// counts of both.
fn assemble(
    spec: &MeshSpec<'_>,
    positions: &[Vec3],
    kept: &[[u32; 3]],
    kept_uv: &mut [FaceUv],
    vertex_normals: Option<&[Vec3]>,
    computed: bool,
) -> (Vec<Triangle>, u32, u32) {
    let mut replaced = 0u32;
    let mut rewound = 0u32;
    let mut triangles = Vec::with_capacity(kept.len());
    for (&t, uv) in kept.iter().zip(kept_uv.iter_mut()) {
        let mut t = t;
        if !computed && let Some(ns) = vertex_normals {
            let g = cross(positions, t);
            if t.iter().all(|&i| ns[i as usize].dot(&g) < 0.0) {
                t = [t[0], t[2], t[1]];
                uv.swap(1, 2);
                rewound += 1;
            }
        }
        let g = cross(positions, t).normalize();
        let n = match vertex_normals {
            Some(ns) => t.map(|i| {
                let n = ns[i as usize];
                if n.norm_squared() > 0.0 {
                    n
                } else {
                    replaced += 1;
                    g
                }
            }),
            None => [g; 3],
        };
        triangles.push(Triangle {
            p: t.map(|i| positions[i as usize]),
            n,
            material: spec.material,
            mesh: spec.mesh_index,
        });
    }
    (triangles, replaced, rewound)
}

/// `(p1-p0) x (p2-p0)` of triangle `t`.
fn cross(p: &[Vec3], t: [u32; 3]) -> Vec3 {
    let [a, b, c] = t.map(|i| p[i as usize]);
    (b - a).cross(&(c - a))
}

fn plural(n: u32) -> &'static str {
    if n == 1 { "" } else { "s" }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> RawMesh {
        // Unit square in z = 0, counter-clockwise seen from +z.
        RawMesh {
            positions: vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
            ],
            normals: None,
            indices: vec![[0, 1, 2], [0, 2, 3]],
            texcoords: None,
        }
    }

    fn build(
        raw: &RawMesh,
        xf: &Transform,
        options: MeshOptions,
    ) -> (Vec<Triangle>, Mesh, Vec<String>) {
        let mut w = Vec::new();
        let spec = MeshSpec {
            name: "q",
            file: Path::new("q.obj"),
            material: 3,
            mesh_index: 1,
            first_triangle: 10,
            transform: xf,
            options,
        };
        let b = build_triangles(raw, &spec, &mut w).unwrap();
        (b.triangles, b.mesh, w)
    }

    /// A triangle wound against its file normals is rewound to agree with
    /// them, counted in one warning naming the mesh; one that agrees, or
    /// whose normals disagree among themselves, is kept as it is.
    #[test]
    fn triangles_wound_against_their_normals_follow_the_normals() {
        let mut raw = quad();
        // Both triangles face +z by winding; the first's normals say -z,
        // the second's are mixed.
        raw.normals = Some(vec![
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 0.0, 1.0),
        ]);
        let (t, _, w) = build(&raw, &Transform::identity(), MeshOptions::default());
        assert!(t[0].geometric_normal().z < 0.0, "rewound");
        assert!(t[1].geometric_normal().z > 0.0, "mixed normals: kept");
        let msg: Vec<&String> = w.iter().filter(|m| m.contains("wound against")).collect();
        assert_eq!(msg.len(), 1, "{w:?}");
        assert!(
            msg[0].contains("mesh 'q'") && msg[0].contains("1 of 2"),
            "{}",
            msg[0]
        );
        // Normals that agree: no warning.
        raw.normals = Some(vec![Vec3::z(); 4]);
        let (t, _, w) = build(&raw, &Transform::identity(), MeshOptions::default());
        assert!(t.iter().all(|t| t.geometric_normal().z > 0.0));
        assert!(!w.iter().any(|m| m.contains("wound against")), "{w:?}");
    }

    #[test]
    fn computed_normals_follow_winding_under_mirror_and_flip() {
        let raw = quad();
        let id = Transform::identity();
        let mirror = Transform::scale(Vec3::new(1.0, 1.0, -1.0)).unwrap();
        for (xf, flip, want_z) in [
            (&id, false, 1.0),
            (&id, true, -1.0),
            (&mirror, false, -1.0),
            (&mirror, true, 1.0),
        ] {
            let opts = MeshOptions {
                flip_normals: flip,
                face_normals: false,
            };
            let (t, m, w) = build(&raw, xf, opts);
            assert_eq!(t.len(), 2);
            assert!(m.computed_normals);
            assert_eq!((m.first_triangle, m.triangle_count, m.material), (10, 2, 3));
            assert_eq!(w.len(), 1, "{w:?}");
            for tri in &t {
                assert_eq!(tri.geometric_normal(), Vec3::new(0.0, 0.0, want_z));
                for n in tri.n {
                    assert_eq!(n, Vec3::new(0.0, 0.0, want_z));
                }
            }
        }
    }

    #[test]
    fn file_normals_transform_by_inverse_transpose() {
        let mut raw = quad();
        raw.normals = Some(vec![Vec3::new(1.0, 0.0, 1.0); 4]);
        // Scale x by 2: normal (1, 0, 1) -> (1/2, 0, 1), renormalized.
        let xf = Transform::scale(Vec3::new(2.0, 1.0, 1.0)).unwrap();
        let (t, m, w) = build(&raw, &xf, MeshOptions::default());
        assert!(!m.computed_normals && w.is_empty());
        let want = Vec3::new(0.5, 0.0, 1.0).normalize();
        assert!((t[0].n[0] - want).norm() < 1e-15);
        assert_eq!(t[0].p[2], Vec3::new(2.0, 1.0, 0.0));
    }
}
