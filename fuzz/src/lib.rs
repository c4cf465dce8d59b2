//! Shared pieces of the pathcuts fuzz targets: the fixture directory that
//! scene files are parsed "in" (so that their mesh and include references
//! resolve to small files), and the invariants every loaded scene and mesh
//! must satisfy.
//!
//! The fixture, `pathcuts-fuzz-fixture` in the temporary directory, written
//! once per process:
//!
//! - `quad.obj`: a unit square of two triangles with normals;
//! - `tri.obj`: one triangle without normals;
//! - `tet.ply`: an ASCII tetrahedron with normals;
//! - `tet_bin.ply`: the same tetrahedron as binary little-endian, no normals;
//! - `inc.xml`: a Mitsuba scene holding one `<default>`, for `<include>`.
//!
//! `seed-corpora.sh` rewrites the mesh and include names of the seed
//! scenes to these names.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use pathcuts::scene::load::{MeshOptions, MeshSpec, RawMesh, Transform, build_triangles};
use pathcuts::scene::{Scene, Triangle};

const QUAD_OBJ: &str = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\n\
vn 0 1 0\nf 1//1 3//1 2//1\nf 1//1 4//1 3//1\n";
const TRI_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const TET_PLY: &str = "ply\nformat ascii 1.0\nelement vertex 4\n\
property float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\n\
element face 4\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0 -1 -1 -1\n1 0 0 1 0 0\n0 1 0 0 1 0\n0 0 1 0 0 1\n\
3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
const INC_XML: &str =
    "<scene version=\"3.0.0\">\n    <default name=\"inc_spp\" value=\"4\"/>\n</scene>\n";

/// The binary little-endian twin of `TET_PLY` (without normals).
fn tet_bin_ply() -> Vec<u8> {
    let mut out = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\n\
property float x\nproperty float y\nproperty float z\n\
element face 4\nproperty list uchar int vertex_indices\nend_header\n"
        .to_vec();
    for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]] {
        for c in p {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in [[0i32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        out.push(3);
        for i in f {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}

/// The fixture directory (see the crate docs), created on first use.
pub fn fixture() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join("pathcuts-fuzz-fixture");
        std::fs::create_dir_all(&dir).expect("create the fixture directory");
        let pid = std::process::id();
        let files: [(&str, Vec<u8>); 5] = [
            ("quad.obj", QUAD_OBJ.into()),
            ("tri.obj", TRI_OBJ.into()),
            ("tet.ply", TET_PLY.into()),
            ("tet_bin.ply", tet_bin_ply()),
            ("inc.xml", INC_XML.into()),
        ];
        for (name, bytes) in files {
            // Through a temporary file and a rename: fuzzers running side
            // by side never read a half-written fixture.
            let tmp = dir.join(format!(".{name}.{pid}"));
            std::fs::write(&tmp, bytes).expect("write a fixture file");
            std::fs::rename(&tmp, dir.join(name)).expect("rename a fixture file");
        }
        dir
    })
}

/// Panics unless every triangle has finite positions and finite unit normals.
pub fn check_triangles(tris: &[Triangle], what: &str) {
    for (i, t) in tris.iter().enumerate() {
        for (p, n) in t.p.iter().zip(&t.n) {
            assert!(
                p.iter().all(|c| c.is_finite()),
                "{what}: triangle {i} has a non-finite position {p:?}"
            );
            assert!(
                n.iter().all(|c| c.is_finite()) && (n.norm() - 1.0).abs() < 1e-6,
                "{what}: triangle {i} has a normal {n:?} that is not finite and unit"
            );
        }
    }
}

/// Panics unless a loaded scene is usable: finite triangles, finite
/// non-negative light points (an area light's too), material ids in range.
pub fn check_scene(scene: &Scene) {
    check_triangles(&scene.triangles, "scene");
    for t in &scene.triangles {
        assert!(
            (t.material as usize) < scene.materials.len(),
            "material id {} out of range",
            t.material
        );
    }
    for (i, l) in scene.point_lights().enumerate() {
        assert!(
            l.position.iter().all(|c| c.is_finite()),
            "light {i} has a non-finite position"
        );
        assert!(
            l.intensity.is_finite() && l.intensity.0.iter().all(|&c| c >= 0.0),
            "light {i} has intensity {:?}, not finite and non-negative",
            l.intensity
        );
    }
}

/// Builds the triangles of a parsed mesh with the identity transform, once
/// with file normals and once with face normals, and checks them.
pub fn check_mesh(raw: &RawMesh, file: &Path) {
    let identity = Transform::identity();
    for face_normals in [false, true] {
        let spec = MeshSpec {
            name: "fuzz",
            file,
            material: 0,
            mesh_index: 0,
            first_triangle: 0,
            transform: &identity,
            options: MeshOptions {
                flip_normals: false,
                face_normals,
            },
        };
        if let Ok((tris, _)) = build_triangles(raw, &spec, &mut Vec::new()) {
            check_triangles(&tris, "mesh");
        }
    }
}
