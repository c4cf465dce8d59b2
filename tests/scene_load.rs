//! Scene loading: TOML scene files with OBJ and PLY meshes, valid and not.
//!
//! Every fixture is written into a fresh temporary directory by the test.

use std::path::{Path, PathBuf};

use pathcuts::math::{Rgb, Vec3};
use pathcuts::scene::load::{load_mesh_file, parse_scene_str};
use pathcuts::scene::{FovAxis, Loaded, Material, load};

fn write(dir: &Path, name: &str, content: impl AsRef<[u8]>) -> PathBuf {
    let p = dir.join(name);
    if let Some(parent) = p.parent() {
        std::fs::create_dir_all(parent).unwrap();
    }
    std::fs::write(&p, content).unwrap();
    p
}

/// The 1-based line of the first line of `text` containing `marker`.
fn line_of(text: &str, marker: &str) -> usize {
    text.lines()
        .position(|l| l.contains(marker))
        .unwrap_or_else(|| panic!("marker {marker:?} not in text"))
        + 1
}

/// One triangle (0,0,0), (1,0,0), (0,1,0) with vertex normals (1,0,1).
const TRI_OBJ: &str = "# one triangle\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 1 0 1\nf 1//1 2//1 3//1\n";

/// A tetrahedron with outward faces and no normals.
const TETRA_OBJ: &str = "o tet\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n\
f 1 3 2\nf 1 2 4\nf 1 4 3\ng slanted\nf 2 3 4\n";

/// A unit quad in z = 0 as one polygon, normals +z.
const QUAD_PLY: &str = "ply\nformat ascii 1.0\ncomment a quad\nelement vertex 4\n\
property float x\nproperty float y\nproperty float z\n\
property float nx\nproperty float ny\nproperty float nz\n\
element face 1\nproperty list uchar int vertex_indices\nend_header\n\
0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n";

/// A binary little-endian PLY with `positions` and faces (vertex_index lists).
fn binary_ply(positions: &[[f32; 3]], faces: &[&[i32]]) -> Vec<u8> {
    let mut out = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\n\
property float x\nproperty float y\nproperty float z\n\
element face {}\nproperty list uchar int vertex_index\nend_header\n",
        positions.len(),
        faces.len()
    )
    .into_bytes();
    for p in positions {
        for c in p {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in faces {
        out.push(f.len() as u8);
        for i in *f {
            out.extend_from_slice(&i.to_le_bytes());
        }
    }
    out
}

const HEADER: &str = r#"version = 1

[camera]
origin = [0.0, 2.0, 5.0]
target = [0.0, 0.0, 0.0]
fov = 40.0
resolution = [32, 24]

[materials.floor]
type = "diffuse"
albedo = 0.8

[[light]]
position = [0.0, 5.0, 0.0]
intensity = 100
"#;

/// A minimal valid scene with one mesh block appended.
fn scene_with(mesh: &str) -> String {
    format!("{HEADER}\n{mesh}")
}

const TRI_MESH: &str = "[[mesh]]\nfile = \"tri.obj\"\nmaterial = \"floor\"\n";

/// Writes `scene` as scene.toml (plus tri.obj) and loads it.
fn try_load(dir: &Path, scene: &str) -> Result<Loaded, String> {
    write(dir, "tri.obj", TRI_OBJ);
    let p = write(dir, "scene.toml", scene);
    load(&p).map_err(|e| e.to_string())
}

fn load_err(scene: &str) -> String {
    let dir = tempfile::tempdir().unwrap();
    match try_load(dir.path(), scene) {
        Ok(_) => panic!("expected an error for:\n{scene}"),
        Err(e) => e,
    }
}

/// Asserts that `msg` names `file` at `line` and contains every `words`.
fn assert_names(msg: &str, file: &str, line: Option<usize>, words: &[&str]) {
    let at = match line {
        Some(l) => format!("{file}:{l}:"),
        None => file.to_string(),
    };
    assert!(msg.contains(&at), "message {msg:?} does not name {at:?}");
    for w in words {
        assert!(msg.contains(w), "message {msg:?} lacks {w:?}");
    }
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).norm() < 1e-12
}

#[test]
fn valid_scene_loads_everything() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    write(d, "meshes/tri.obj", TRI_OBJ);
    write(d, "meshes/tetra.obj", TETRA_OBJ);
    write(d, "quad.ply", QUAD_PLY);
    write(
        d,
        "bin.ply",
        binary_ply(
            &[[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            &[&[0, 1, 2]],
        ),
    );
    let scene = r#"version = 1
[camera]
origin = [0, 1, 6]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov = 35
fov_axis = "y"
resolution = [320, 240]

[render]
chains = ["TT", "R"]
spp = 4
max_depth = 3

[materials.mirror]
type = "mirror"
[materials.glass]
type = "dielectric"
[materials.gold]
type = "conductor"
metal = "Au"
[materials.floor]
type = "diffuse"
albedo = [0.25, 0.5, 0.75]
[materials.custom]
type = "conductor"
eta = [0.2, 0.3, 0.4]
k = 3.0

[[light]]
position = [0.0, 5.0, 0.0]
intensity = [100.0, 50.0, 25.0]
[[light]]
position = [1.0, 5.0, 0.0]
intensity = 7

[[mesh]]
file = "meshes/tri.obj"
material = "glass"
name = "slab"
transform = [
  { scale = [2.0, 1.0, 1.0] },
  { rotate = { axis = [0.0, 0.0, 1.0], angle = 90.0 } },
  { translate = [1.0, 0.0, 0.0] },
]

[[mesh]]
file = "meshes/tri.obj"
material = "glass"
transform = [{ scale = [-1.0, 1.0, 1.0] }]

[[mesh]]
file = "meshes/tetra.obj"
material = "gold"
transform = [{ matrix = [[1,0,0,5],[0,1,0,0],[0,0,1,0],[0,0,0,1]] }]

[[mesh]]
file = "quad.ply"
material = "floor"
flip_normals = true

[[mesh]]
file = "bin.ply"
material = "mirror"
face_normals = true
"#;
    let p = write(d, "scene.toml", scene);
    let Loaded { scene: s, warnings } = load(&p).unwrap();

    // Materials are sorted by name.
    assert_eq!(
        s.material_names,
        ["custom", "floor", "glass", "gold", "mirror"]
    );
    assert_eq!(s.materials[1], Material::diffuse(Rgb::new(0.25, 0.5, 0.75)));
    assert_eq!(
        s.materials[2],
        Material::Dielectric {
            int_ior: 1.5046,
            ext_ior: 1.000277,
            tint: [Rgb::ONE; 2],
        }
    );
    assert_eq!(
        s.materials[0],
        Material::Conductor {
            eta: Rgb::new(0.2, 0.3, 0.4),
            k: Rgb::new(3.0, 3.0, 3.0),
            tint: Rgb::ONE,
            two_sided: true,
        }
    );
    let (eta, k) = pathcuts::scene::material::named_conductor("Au").unwrap();
    assert_eq!(
        s.materials[3],
        Material::Conductor {
            eta,
            k,
            tint: Rgb::ONE,
            two_sided: true,
        }
    );
    assert_eq!(s.materials[4], Material::MIRROR);

    // Lights, camera, render settings.
    assert_eq!(s.lights.len(), 2);
    assert_eq!(
        s.lights[0].points()[0].intensity,
        Rgb::new(100.0, 50.0, 25.0)
    );
    assert_eq!(s.lights[1].points()[0].intensity, Rgb::new(7.0, 7.0, 7.0));
    assert_eq!(s.lights[1].points()[0].position, Vec3::new(1.0, 5.0, 0.0));
    let c = &s.camera;
    assert_eq!(
        (c.width, c.height, c.fov, c.fov_axis),
        (320, 240, 35.0, FovAxis::Y)
    );
    assert_eq!(c.origin, Vec3::new(0.0, 1.0, 6.0));
    assert!(close(c.forward, Vec3::new(0.0, -1.0, -6.0).normalize()));
    let (_, ty) = c.tan_half_fov();
    assert!((ty - 17.5f64.to_radians().tan()).abs() < 1e-14);
    let chains: Vec<String> = s.render.chains.iter().map(|c| c.to_string()).collect();
    assert_eq!(chains, ["TT", "R"]);
    assert_eq!((s.render.spp, s.render.max_depth), (4, 3));

    // Meshes: counts, names, materials, ranges.
    let counts: Vec<u32> = s.meshes.iter().map(|m| m.triangle_count).collect();
    assert_eq!(counts, [1, 1, 4, 2, 1]);
    assert_eq!(s.triangles.len(), 9);
    let names: Vec<&str> = s.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["slab", "tri", "tetra", "quad", "bin"]);
    let mats: Vec<u32> = s.meshes.iter().map(|m| m.material).collect();
    assert_eq!(mats, [2, 2, 3, 1, 4]);
    let firsts: Vec<u32> = s.meshes.iter().map(|m| m.first_triangle).collect();
    assert_eq!(firsts, [0, 1, 2, 6, 8]);
    let computed: Vec<bool> = s.meshes.iter().map(|m| m.computed_normals).collect();
    assert_eq!(computed, [false, false, true, false, true]);
    for (i, t) in s.triangles.iter().enumerate() {
        let (m, _) = s.locate(i as u32).unwrap();
        assert_eq!(
            t.mesh as usize,
            s.meshes.iter().position(|x| x.name == m.name).unwrap()
        );
        assert_eq!(t.material, m.material);
        for n in t.n {
            assert!((n.norm() - 1.0).abs() < 1e-12);
        }
    }

    // Mesh 0: scale x by 2, rotate 90 degrees about z, translate +x.
    // (1,0,0) -> (2,0,0) -> (0,2,0) -> (1,2,0); normal (1,0,1) -> A^-T:
    // (1/2,0,1) -> (0,1/2,1), normalized.
    let t = &s.triangles[0];
    assert!(close(t.p[0], Vec3::new(1.0, 0.0, 0.0)));
    assert!(close(t.p[1], Vec3::new(1.0, 2.0, 0.0)));
    assert!(close(t.p[2], Vec3::new(0.0, 0.0, 0.0)));
    assert!(close(t.n[1], Vec3::new(0.0, 0.5, 1.0).normalize()));
    assert!(close(t.geometric_normal(), Vec3::z()));

    // Mesh 1: mirror x (det < 0): vertices 1 and 2 swap so the geometric
    // normal stays +z, on the side of the transformed normal (-1,0,1)/sqrt2.
    let t = &s.triangles[1];
    assert!(close(t.p[1], Vec3::new(0.0, 1.0, 0.0)));
    assert!(close(t.p[2], Vec3::new(-1.0, 0.0, 0.0)));
    assert!(close(t.geometric_normal(), Vec3::z()));
    for n in t.n {
        assert!(close(n, Vec3::new(-1.0, 0.0, 1.0).normalize()));
        assert!(n.dot(&t.geometric_normal()) > 0.0);
    }

    // Mesh 2: tetrahedron moved by +5 in x; the area-weighted normal at
    // (1,0,0) is -z + -y + (1,1,1) = (1,0,0); at the origin (-1,-1,-1)/sqrt3.
    let tet = &s.triangles[2..6];
    let at = |p: Vec3| -> Vec<Vec3> {
        tet.iter()
            .flat_map(|t| {
                (0..3)
                    .filter(move |&k| close(t.p[k], p))
                    .map(move |k| t.n[k])
            })
            .collect()
    };
    let ns = at(Vec3::new(6.0, 0.0, 0.0));
    assert_eq!(ns.len(), 3);
    assert!(ns.iter().all(|&n| close(n, Vec3::x())), "{ns:?}");
    let ns = at(Vec3::new(5.0, 0.0, 0.0));
    assert_eq!(ns.len(), 3);
    assert!(
        ns.iter()
            .all(|&n| close(n, -Vec3::new(1.0, 1.0, 1.0).normalize()))
    );
    for t in tet {
        let centroid = (t.p[0] + t.p[1] + t.p[2]) / 3.0;
        let inside = Vec3::new(5.25, 0.25, 0.25);
        assert!(
            t.geometric_normal().dot(&(centroid - inside)) > 0.0,
            "outward"
        );
    }

    // Mesh 3: the quad, fan-triangulated and flipped: normals and geometric
    // normals -z.
    for t in &s.triangles[6..8] {
        assert!(close(t.geometric_normal(), -Vec3::z()));
        assert!(t.n.iter().all(|&n| close(n, -Vec3::z())));
    }
    assert!((s.triangles[6].area() + s.triangles[7].area() - 1.0).abs() < 1e-12);

    // Mesh 4: binary PLY in x = 0, face normals: +x.
    let t = &s.triangles[8];
    assert!(close(t.p[1], Vec3::new(0.0, 1.0, 0.0)));
    assert!(t.n.iter().all(|&n| close(n, Vec3::x())));

    // Warnings: computed normals for the tetrahedron, face normals for bin.
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("tetra") && warnings[0].contains("computed"));
    assert!(warnings[1].contains("bin") && warnings[1].contains("face_normals"));
}

#[test]
fn mesh_files_load_directly() {
    let dir = tempfile::tempdir().unwrap();
    let raw = load_mesh_file(&write(dir.path(), "t.obj", TETRA_OBJ)).unwrap();
    assert_eq!((raw.positions.len(), raw.indices.len()), (4, 4));
    assert!(raw.normals.is_none());
    // Polylines are not surfaces: ignored.
    let text = format!("{TETRA_OBJ}l 1 2 3\n");
    let raw = load_mesh_file(&write(dir.path(), "l.obj", text)).unwrap();
    assert_eq!(raw.indices.len(), 4);
    // Texture coordinates do not split vertices: a UV seam keeps 3 shared
    // vertices between the two faces, so 4 vertices in all.
    let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0.5 0.5\n\
f 1/1 2/2 3/3\nf 1/4 3/4 4/4\n";
    let raw = load_mesh_file(&write(dir.path(), "uv.obj", text)).unwrap();
    assert_eq!((raw.positions.len(), raw.indices.len()), (4, 2));
    let raw = load_mesh_file(&write(dir.path(), "q.ply", QUAD_PLY)).unwrap();
    assert_eq!(raw.indices, [[0, 1, 2], [0, 2, 3]]);
    assert_eq!(raw.normals.unwrap()[3], Vec3::z());
    let e = load_mesh_file(&dir.path().join("none.ply"))
        .unwrap_err()
        .to_string();
    assert_names(&e, "none.ply", None, &[]);
    let e = load_mesh_file(&write(dir.path(), "m.stl", "solid"))
        .unwrap_err()
        .to_string();
    assert_names(&e, "m.stl", None, &["extension"]);
}

#[test]
fn parse_from_string_reads_meshes_next_to_path() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.obj", TRI_OBJ);
    let text = scene_with(TRI_MESH);
    let loaded = parse_scene_str(&text, &dir.path().join("virtual.toml")).unwrap();
    assert_eq!(loaded.scene.triangles.len(), 1);
    assert!(loaded.warnings.is_empty(), "{:?}", loaded.warnings);
}

// ---------------------------------------------------------------- errors

#[test]
fn missing_scene_file_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let e = load(&dir.path().join("nope.toml")).unwrap_err().to_string();
    assert_names(&e, "nope.toml", None, &[]);
    let e = load(&write(dir.path(), "scene.dae", "<scene/>"))
        .unwrap_err()
        .to_string();
    assert_names(&e, "scene.dae", None, &["'.dae'", ".toml"]);
}

#[test]
fn missing_mesh_file_is_named_with_the_scene_line() {
    let text = scene_with("[[mesh]]\nfile = \"meshes/gone.obj\"\nmaterial = \"floor\"\n");
    let e = load_err(&text);
    assert_names(
        &e,
        "scene.toml",
        Some(line_of(&text, "gone.obj")),
        &["gone.obj"],
    );
}

#[test]
fn malformed_toml_names_the_line() {
    let text = HEADER.replace("fov = 40.0", "fov = 40.0 41.0");
    let e = load_err(&text);
    assert_names(&e, "scene.toml", Some(line_of(&text, "fov =")), &[]);
    let text = HEADER.replace("fov = 40.0", "fov = \"wide\"");
    let e = load_err(&text);
    assert_names(&e, "scene.toml", Some(line_of(&text, "fov =")), &[]);
}

#[test]
fn unknown_keys_name_the_line() {
    for (text, marker) in [
        (HEADER.replace("[camera]", "colour = 1\n[camera]"), "colour"),
        (HEADER.replace("fov = 40.0", "fov = 40.0\nzoom = 2"), "zoom"),
        (
            scene_with(&format!("{TRI_MESH}flip = true\n")),
            "flip = true",
        ),
        (
            HEADER.replace("albedo = 0.8", "albedo = 0.8\nroughness = 0.1"),
            "roughness",
        ),
        (
            scene_with(&format!("{TRI_MESH}transform = [{{ skew = 1.0 }}]\n")),
            "skew",
        ),
    ] {
        let e = load_err(&text);
        let key = marker.split(' ').next().unwrap();
        assert_names(&e, "scene.toml", Some(line_of(&text, marker)), &[key]);
    }
}

#[test]
fn version_must_be_one() {
    let text = HEADER.replace("version = 1", "version = 2");
    let e = load_err(&text);
    assert_names(&e, "scene.toml", Some(1), &["version 2"]);
    let text = HEADER.replace("version = 1", "# no version");
    let e = load_err(&text);
    assert_names(&e, "scene.toml", None, &["missing", "version"]);
}

#[test]
fn camera_values_are_range_checked() {
    for (from, to, word) in [
        (
            "resolution = [32, 24]",
            "resolution = [0, 24]",
            "resolution",
        ),
        (
            "resolution = [32, 24]",
            "resolution = [32, 16385]",
            "resolution",
        ),
        (
            "resolution = [32, 24]",
            "resolution = [-3, 24]",
            "resolution",
        ),
        ("fov = 40.0", "fov = 0.0", "field of view"),
        ("fov = 40.0", "fov = 180", "field of view"),
        ("fov = 40.0", "fov = -5", "field of view"),
        ("fov = 40.0", "fov = nan", "field of view"),
        ("fov = 40.0", "fov = 40.0\nfov_axis = \"z\"", "fov_axis"),
        (
            "origin = [0.0, 2.0, 5.0]",
            "origin = [0.0, inf, 5.0]",
            "not finite",
        ),
        (
            "target = [0.0, 0.0, 0.0]",
            "target = [0.0, 2.0, 5.0]",
            "degenerate",
        ),
    ] {
        let text = HEADER.replace(from, to);
        let e = load_err(&text);
        let marker = to.lines().last().unwrap();
        assert_names(&e, "scene.toml", Some(line_of(&text, marker)), &[word]);
    }
    let e = load_err(&HEADER.replace("[camera]", "[cam]"));
    assert_names(&e, "scene.toml", None, &["cam"]);
}

#[test]
fn material_and_light_values_are_checked() {
    for (from, to, word) in [
        ("albedo = 0.8", "albedo = [0.5, 1.5, 0.5]", "albedo"),
        ("albedo = 0.8", "albedo = -0.1", "albedo"),
        ("albedo = 0.8", "albedo = [0.5, 0.5]", "3"),
        ("type = \"diffuse\"", "type = \"velvet\"", "velvet"),
        ("albedo = 0.8", "int_ior = 1.5", "int_ior"),
        ("intensity = 100", "intensity = -1", "intensity"),
        ("intensity = 100", "intensity = [1, nan, 1]", "intensity"),
        ("intensity = 100", "intensity = inf", "intensity"),
    ] {
        let text = scene_with(TRI_MESH).replace(from, to);
        let e = load_err(&text);
        assert_names(&e, "scene.toml", Some(line_of(&text, to)), &[word]);
    }
}

#[test]
fn unknown_material_and_metal_are_named() {
    let text = scene_with(&TRI_MESH.replace("\"floor\"", "\"marble\""));
    let e = load_err(&text);
    assert_names(
        &e,
        "scene.toml",
        Some(line_of(&text, "marble")),
        &["marble", "floor"],
    );
    let text = scene_with(&format!(
        "[materials.m]\ntype = \"conductor\"\nmetal = \"Unobtainium\"\n{}",
        TRI_MESH.replace("floor", "m")
    ));
    let e = load_err(&text);
    assert_names(
        &e,
        "scene.toml",
        Some(line_of(&text, "Unobtainium")),
        &["Unobtainium", "Au"],
    );
}

#[test]
fn render_settings_are_checked() {
    for (block, marker, word) in [
        ("[render]\nchains = [\"TX\"]\n", "chains", "TX"),
        ("[render]\nspp = 0\n", "spp", "spp"),
        ("[render]\nspp = 5000\n", "spp", "spp"),
        ("[render]\nmax_depth = 65\n", "max_depth", "max_depth"),
    ] {
        let text = scene_with(block);
        let e = load_err(&text);
        assert_names(&e, "scene.toml", Some(line_of(&text, marker)), &[word]);
    }
}

#[test]
fn singular_transform_names_the_line() {
    for op in [
        "{ scale = [1.0, 0.0, 1.0] }",
        "{ rotate = { axis = [0.0, 0.0, 0.0], angle = 3.0 } }",
        "{ translate = [nan, 0, 0] }",
        "{ matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]] }",
    ] {
        let text = scene_with(&format!(
            "{TRI_MESH}transform = [\n  {{ scale = 2 }},\n  {op},\n]\n"
        ));
        let e = load_err(&text);
        assert_names(&e, "scene.toml", Some(line_of(&text, op)), &["transform"]);
    }
}

/// Writes `mesh` as `name` next to a scene using it and returns the error.
fn mesh_err(name: &str, mesh: impl AsRef<[u8]>) -> String {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), name, mesh);
    let text = scene_with(&TRI_MESH.replace("tri.obj", name));
    match try_load(dir.path(), &text) {
        Ok(_) => panic!("expected an error for {name}"),
        Err(e) => e,
    }
}

#[test]
fn malformed_obj_names_the_line() {
    let e = mesh_err("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 abc 0\nf 1 2 3\n");
    assert_names(&e, "bad.obj", Some(3), &["abc", "scene.toml"]);
    let e = mesh_err("bad.obj", "v 0 0 0\nv 1 0\n");
    assert_names(&e, "bad.obj", Some(2), &[]);
    let e = mesh_err("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n");
    assert_names(&e, "bad.obj", Some(4), &["face"]);
    let e = mesh_err("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n");
    assert_names(&e, "bad.obj", Some(4), &["'x'"]);
    // Faces with and without normals mixed.
    let e = mesh_err(
        "bad.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 2\n",
    );
    assert_names(&e, "bad.obj", Some(6), &["normal"]);
}

#[test]
fn non_finite_obj_coordinates_name_the_line() {
    let e = mesh_err("nan.obj", "v 0 0 0\n# c\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_names(&e, "nan.obj", Some(3), &["non-finite"]);
    let e = mesh_err(
        "inf.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 -inf 1\nf 1//1 2//1 3//1\n",
    );
    assert_names(&e, "inf.obj", Some(4), &["non-finite", "normal"]);
    let e = mesh_err("big.obj", "v 0 0 0\nv 1e400 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_names(&e, "big.obj", Some(2), &["non-finite"]);
    // A texture coordinate that is not a finite number.
    let e = mesh_err(
        "vt.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt nan 1\nvt 1 x\nf 1/1 2/2 3/3\n",
    );
    assert_names(&e, "vt.obj", Some(5), &["texture coordinate"]);
}

#[test]
fn out_of_range_indices_name_the_file() {
    let e = mesh_err("oor.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n");
    assert_names(&e, "oor.obj", Some(4), &["out of range"]);
    let e = mesh_err("zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    assert_names(&e, "zero.obj", Some(4), &["out of range"]);
    let e = mesh_err("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n");
    assert_names(&e, "rel.obj", Some(4), &["out of range"]);
    let e = mesh_err(
        "oor.ply",
        binary_ply(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[&[0, 1, 7]]),
    );
    assert_names(&e, "oor.ply", None, &["face 0", "7", "out of range"]);
    let e = mesh_err(
        "neg.ply",
        binary_ply(
            &[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[&[0, -1, 2]],
        ),
    );
    assert_names(&e, "neg.ply", None, &["face 0", "-1"]);
}

#[test]
fn malformed_and_non_finite_ply_are_named() {
    // Header: a count that is not a number.
    let e = mesh_err(
        "hdr.ply",
        QUAD_PLY.replace("element vertex 4", "element vertex four"),
    );
    assert_names(&e, "hdr.ply", Some(4), &["malformed PLY"]);
    // Not a PLY file at all.
    let e = mesh_err("junk.ply", "hello\n");
    assert_names(&e, "junk.ply", Some(1), &["malformed PLY", "magic"]);
    // Truncated binary payload.
    let mut bytes = binary_ply(&[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], &[&[0, 1, 2]]);
    bytes.truncate(bytes.len() - 6);
    let e = mesh_err("short.ply", bytes);
    assert_names(&e, "short.ply", None, &["malformed PLY"]);
    // Missing face list.
    let e = mesh_err("noidx.ply", QUAD_PLY.replace("vertex_indices", "corners"));
    assert_names(&e, "noidx.ply", None, &["vertex_indices"]);
    // NaN in binary, inf in ASCII (1e39 overflows f32).
    let e = mesh_err(
        "nan.ply",
        binary_ply(
            &[[0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[&[0, 1, 2]],
        ),
    );
    assert_names(&e, "nan.ply", None, &["vertex 1", "non-finite"]);
    let e = mesh_err("inf.ply", QUAD_PLY.replace("1 1 0 0 0 1", "1 1e39 0 0 0 1"));
    assert_names(&e, "inf.ply", None, &["vertex 2", "non-finite"]);
    let e = mesh_err(
        "infn.ply",
        QUAD_PLY.replace("1 1 0 0 0 1", "1 1 0 0 -1e39 1"),
    );
    assert_names(&e, "infn.ply", None, &["vertex 2", "non-finite normal"]);
}

#[test]
fn zero_area_triangles_are_dropped_counted_and_warned_once() {
    let dir = tempfile::tempdir().unwrap();
    // Two good triangles, one collinear, one with a repeated vertex, one
    // sliver of relative area 1e-14.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 0.5 1e-14 0\n\
f 1 2 3\nf 1 3 4\nf 1 2 5\nf 1 1 3\nf 1 2 6\n";
    write(dir.path(), "deg.obj", obj);
    let text = scene_with(&TRI_MESH.replace("tri.obj", "deg.obj"));
    let Loaded { scene, warnings } = try_load(dir.path(), &text).unwrap();
    assert_eq!(scene.meshes[0].triangle_count, 2);
    assert_eq!(scene.meshes[0].dropped_degenerate, 3);
    assert_eq!(scene.triangles.len(), 2);
    let dropped: Vec<&String> = warnings.iter().filter(|w| w.contains("dropped")).collect();
    assert_eq!(dropped.len(), 1, "{warnings:?}");
    assert!(dropped[0].contains("3 zero-area") && dropped[0].contains("deg.obj"));
    // Every triangle dropped: an empty mesh is a warning, not an error.
    write(
        dir.path(),
        "flat.obj",
        "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n",
    );
    let text = scene_with(&TRI_MESH.replace("tri.obj", "flat.obj"));
    let Loaded { scene, warnings } = try_load(dir.path(), &text).unwrap();
    assert_eq!(
        (
            scene.meshes[0].triangle_count,
            scene.meshes[0].dropped_degenerate
        ),
        (0, 1)
    );
    assert!(warnings.iter().any(|w| w.contains("empty")), "{warnings:?}");
}

#[test]
fn zero_length_normals_are_replaced_and_warned() {
    let dir = tempfile::tempdir().unwrap();
    // File normals: vertex 2's is zero.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 0\nf 1//1 2//2 3//1\n";
    write(dir.path(), "zn.obj", obj);
    let text = scene_with(&TRI_MESH.replace("tri.obj", "zn.obj"));
    let Loaded { scene, warnings } = try_load(dir.path(), &text).unwrap();
    let t = &scene.triangles[0];
    assert_eq!(t.n[1], t.geometric_normal());
    let w: Vec<&String> = warnings
        .iter()
        .filter(|w| w.contains("zero-length"))
        .collect();
    assert_eq!(w.len(), 1, "{warnings:?}");
    assert!(w[0].contains("replaced 1 ") && w[0].contains("zn.obj"));
    // Computed normals that cancel: a two-sided sheet, both windings on the
    // same three vertices. Each triangle gets its own geometric normal.
    write(
        dir.path(),
        "sheet.obj",
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 3 2\n",
    );
    let text = scene_with(&TRI_MESH.replace("tri.obj", "sheet.obj"));
    let Loaded { scene, warnings } = try_load(dir.path(), &text).unwrap();
    for t in &scene.triangles {
        assert!(t.n.iter().all(|&n| n == t.geometric_normal()));
    }
    assert!(
        warnings.iter().any(|w| w.contains("replaced 6 ")),
        "{warnings:?}"
    );
    assert!(
        warnings.iter().any(|w| w.contains("computed")),
        "{warnings:?}"
    );
}

#[test]
fn a_scene_without_lights_warns() {
    let text = scene_with(TRI_MESH).replace(
        "[[light]]\nposition = [0.0, 5.0, 0.0]\nintensity = 100\n",
        "",
    );
    let dir = tempfile::tempdir().unwrap();
    let Loaded { scene, warnings } = try_load(dir.path(), &text).unwrap();
    assert!(scene.lights.is_empty());
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].contains("no lights") && warnings[0].contains("scene.toml"));
}
