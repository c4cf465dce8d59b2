//! Textures and surface coordinates as Mitsuba 3 reads them, judged by
//! Mitsuba's own values: `tests/mitsuba_refs/textures/` holds Mitsuba
//! 3.9.1's lookups of bitmap and checkerboard textures at seeded UVs, and
//! the UVs its shapes give seeded rays' hits (made by
//! `bench/mitsuba/textures.py`).

use std::path::{Path, PathBuf};

use pathcuts::math::{Float, Ray, Vec3};
use pathcuts::render::World;
use pathcuts::scene::Material;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};
use serde_json::Value;

fn refs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mitsuba_refs/textures")
}

fn json(name: &str) -> Value {
    let text = std::fs::read_to_string(refs().join(name)).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn floats(v: &Value) -> Vec<Float> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// A scene of one `shape` (XML), seen by a camera and lit by a point,
/// written beside the references so that their files resolve.
fn load(shape: &str, name: &str) -> pathcuts::scene::Scene {
    let xml = format!(
        r#"<scene version="3.0.0">
  <sensor type="perspective"><float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <emitter type="point"><point name="position" value="0, 0, 3"/></emitter>
  {shape}
</scene>"#
    );
    let dir = tempfile::tempdir_in(refs()).unwrap();
    let path = dir.path().join(format!("{name}.xml"));
    std::fs::write(&path, xml).unwrap();
    // The scene's files are named relative to the references' folder.
    let l = load_mitsuba(&path, &MitsubaOptions::default()).unwrap();
    l.scene
}

/// Every lookup of every texture within 1e-5 of Mitsuba's (f32 texels).
#[test]
fn bitmap_and_checkerboard_lookups_match_mitsuba() {
    let cases = json("textures.json");
    let cases = cases["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 7);
    for (k, case) in cases.iter().enumerate() {
        let tex = case["xml"].as_str().unwrap();
        // The files are named relative to the scene, one folder up.
        let tex = tex.replace("value=\"t.", "value=\"../t.");
        let shape = format!(r#"<shape type="rectangle"><bsdf type="diffuse">{tex}</bsdf></shape>"#);
        let scene = load(&shape, &format!("case{k}"));
        let Material::Diffuse { albedo, .. } = &scene.materials[0] else {
            panic!("case {k}: not diffuse");
        };
        assert!(albedo.varies(), "case {k}: read as a constant");
        let (uv, rgb) = (
            case["uv"].as_array().unwrap(),
            case["rgb"].as_array().unwrap(),
        );
        for (u, want) in uv.iter().zip(rgb) {
            let (u, want) = (floats(u), floats(want));
            let got = albedo.eval([u[0], u[1]]);
            for c in 0..3 {
                assert!(
                    (got.0[c] - want[c]).abs() <= 1e-5,
                    "case {k} ({tex}) at uv {u:?}: {:?} vs Mitsuba's {want:?}",
                    got.0
                );
            }
        }
    }
}

/// The UV at each ray's hit matches Mitsuba's: exactly on the rectangle,
/// the cube, an OBJ's `vt` (flipped) and a PLY's `u`, `v`; on the
/// tessellated disk and sphere to within their facets' chords.
#[test]
fn shapes_and_meshes_give_mitsubas_uvs() {
    let shapes = json("shapes.json");
    let shapes = shapes["shapes"].as_array().unwrap();
    assert_eq!(shapes.len(), 6);
    for (k, s) in shapes.iter().enumerate() {
        let xml = s["xml"]
            .as_str()
            .unwrap()
            .replace("value=\"uv.", "value=\"../uv.");
        let scene = load(&xml, &format!("shape{k}"));
        let world = World::new(&scene);
        let tessellated = xml.contains("disk") || xml.contains("sphere");
        let mut worst: Float = 0.0;
        let mut hits = 0;
        for r in s["rays"].as_array().unwrap() {
            let (o, d, want) = (floats(&r["o"]), floats(&r["d"]), floats(&r["uv"]));
            let ray = Ray::new(Vec3::new(o[0], o[1], o[2]), Vec3::new(d[0], d[1], d[2]));
            let Some(hit) = world.intersect(&ray) else {
                // A ray grazing the polygon's rim may miss it.
                assert!(tessellated, "{xml}: a ray Mitsuba hit misses");
                continue;
            };
            hits += 1;
            let got = scene.uv(hit.tri, hit.u, hit.v);
            // The sphere's and disk's u wraps at the seam.
            let du = {
                let d = (got[0] - want[0]).abs();
                if tessellated {
                    d.min((d - 1.0).abs())
                } else {
                    d
                }
            };
            // On the disk, u is the radius and v the angle: v wraps.
            let dv = {
                let d = (got[1] - want[1]).abs();
                if xml.contains("disk") {
                    d.min((d - 1.0).abs())
                } else {
                    d
                }
            };
            worst = worst.max(du.max(dv));
        }
        assert!(hits >= 35, "{xml}: {hits} hits");
        let tol = if tessellated { 2e-2 } else { 1e-6 };
        assert!(worst <= tol, "{xml}: worst uv difference {worst}");
    }
}
