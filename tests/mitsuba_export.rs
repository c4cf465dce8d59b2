//! Mitsuba XML export: the round trip TOML -> Mitsuba 3 XML -> scene for
//! every shipped scene, the export's options, textures and rough
//! materials.

mod common;

use std::path::Path;

use pathcuts::math::Rgb;
use pathcuts::scene::mitsuba::{ExportOptions, PlyFormat, export_mitsuba, load_mitsuba};
use pathcuts::scene::{Material, Scene, load};

use common::mitsuba::*;

/// Every shipped scene: export to Mitsuba 3 and load back.
#[test]
fn round_trip_every_shipped_scene() {
    let scenes = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes"));
    let mut n = 0;
    for entry in std::fs::read_dir(scenes).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let a = load(&p).unwrap().scene;
        for ply in [PlyFormat::Binary, PlyFormat::Ascii] {
            let d = tempfile::tempdir().unwrap();
            let out = d.path().join("x.xml");
            let eo = ExportOptions {
                ply,
                max_depth: Some(4),
                ..Default::default()
            };
            let files = export_mitsuba(&a, &out, &eo).unwrap();
            // The file, its meshes, and a copy of each bitmap texture.
            let images = files
                .iter()
                .filter(|f| {
                    Path::new(f)
                        .extension()
                        .is_some_and(|e| e == "png" || e == "exr" || e == "jpg")
                })
                .count();
            assert_eq!(files.len() - images, 1 + a.meshes.len(), "{files:?}");
            let b = load_mitsuba(&out, &opts()).unwrap().scene;
            same_scene(&a, &b, &p);
        }
        n += 1;
    }
    assert!(n >= 5, "only {n} shipped scenes");
}

fn same_scene(a: &Scene, b: &Scene, p: &Path) {
    assert_eq!(a.triangles.len(), b.triangles.len(), "{p:?}");
    for (s, t) in a.triangles.iter().zip(&b.triangles) {
        for i in 0..3 {
            assert!(
                close(s.p[i], t.p[i]) && close(s.n[i], t.n[i]),
                "{p:?}: {s:?} vs {t:?}"
            );
        }
        assert_eq!(
            a.material_names[s.material as usize],
            b.material_names[t.material as usize]
        );
    }
    // A bitmap is read back from the export's copy: the same texels, filter
    // and mapping under another path.
    let without_paths = |s: &Scene| {
        let text = format!("{:?}", s.materials);
        let mut out = String::new();
        let mut rest = text.as_str();
        while let Some(i) = rest.find("path: \"") {
            out.push_str(&rest[..i]);
            let tail = &rest[i + 7..];
            rest = &tail[tail.find('"').map_or(tail.len(), |j| j + 1)..];
        }
        out + rest
    };
    assert!(
        without_paths(a) == without_paths(b),
        "{p:?}: the materials differ"
    );
    assert_eq!(a.material_names, b.material_names, "{p:?}");
    let names = |s: &Scene| s.meshes.iter().map(|m| m.name.clone()).collect::<Vec<_>>();
    assert_eq!(names(a), names(b));
    assert_eq!(a.lights, b.lights, "{p:?}");
    assert_eq!(a.render.spp, b.render.spp);
    let (ca, cb) = (&a.camera, &b.camera);
    assert_eq!(
        (ca.width, ca.height, ca.fov, ca.fov_axis),
        (cb.width, cb.height, cb.fov, cb.fov_axis)
    );
    for (x, y) in [
        (0.0, 0.0),
        (0.5, 0.5),
        (ca.width as f64, 0.0),
        (17.25, ca.height as f64 - 3.5),
    ] {
        let (ra, rb) = (ca.ray(x, y), cb.ray(x, y));
        assert!(
            close(ra.origin, rb.origin) && (ra.dir - rb.dir).norm() < 1e-12,
            "{p:?} ({x}, {y})"
        );
    }
}

#[test]
fn export_writes_transmission_only_and_max_depth() {
    let scenes = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/pool.toml"));
    let a = load(scenes).unwrap().scene;
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("pool.xml");
    let eo = ExportOptions {
        transmission_only: true,
        max_depth: Some(3),
        spp: Some(64),
        ..Default::default()
    };
    export_mitsuba(&a, &out, &eo).unwrap();
    let x = std::fs::read_to_string(&out).unwrap();
    assert!(
        x.contains("<integrator type=\"ptracer\">") && x.contains("name=\"max_depth\" value=\"3\"")
    );
    assert!(x.contains("name=\"specular_reflectance\" value=\"0\""));
    assert!(
        x.contains("name=\"sample_count\" value=\"64\"") && x.contains("<rfilter type=\"box\"/>")
    );
    let l = load_mitsuba(&out, &opts()).unwrap();
    assert_eq!(l.scene.render.spp, 64);
    // The transmission-only dielectric reads back as one: its reflection
    // tinted black (the tint was ignored with a warning before).
    assert!(l.scene.materials.iter().any(|m| matches!(
        m,
        Material::Dielectric { tint, .. } if tint[0] == Rgb::ZERO && tint[1] == Rgb::ONE
    )));
    assert!(
        !l.warnings
            .iter()
            .any(|w| w.contains("specular_reflectance"))
    );
}

/// Textures survive the export: a bitmap (its file copied beside the
/// meshes), a 0.6 `scale` around one (Mitsuba 3 has no `scale` texture: a
/// linear EXR of the scaled texels), a checkerboard with its `to_uv`, and
/// an OBJ's UVs (written as PLY `u`, `v`) read back to the same lookups at
/// the same surface points.
#[test]
fn textures_and_uvs_round_trip_through_the_export() {
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.1 0.2\nvt 0.9 0.3\nvt 0.4 0.8\nf 1/1 2/2 3/3\n";
    let bitmap = r#"<texture type="bitmap" name="reflectance"><string name="filename" value="t.png"/><string name="wrap_mode" value="mirror"/></texture>"#;
    let shapes = [
        bitmap.to_string(),
        format!(
            r#"<texture type="scale" name="reflectance"><float name="scale" value="0.5"/>{}</texture>"#,
            bitmap.replace(r#" name="reflectance""#, "")
        ),
        r#"<texture type="checkerboard" name="reflectance"><transform name="to_uv"><scale x="3" y="2"/><translate x="0.25"/></transform></texture>"#
            .to_string(),
    ]
    .map(|t| {
        format!(
            r#"<shape type="obj"><string name="filename" value="m/tri.obj"/><bsdf type="diffuse">{t}</bsdf></shape>"#
        )
    });
    let d = dir_with(&[("m/tri.obj", obj), ("s.xml", &scene3(&shapes.join("\n")))]);
    let img = image::RgbImage::from_fn(3, 2, |x, y| image::Rgb([40 * x as u8, 90 * y as u8, 200]));
    img.save(d.path().join("t.png")).unwrap();
    let a = load_mitsuba(&d.path().join("s.xml"), &opts())
        .unwrap()
        .scene;
    let out = d.path().join("out/x.xml");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    export_mitsuba(&a, &out, &ExportOptions::default()).unwrap();
    let b = load_mitsuba(&out, &opts()).unwrap().scene;
    assert_eq!(a.triangles.len(), b.triangles.len());
    for t in 0..a.triangles.len() as u32 {
        let (ma, mb) = (a.material_of(t), b.material_of(t));
        for (u, v) in [(0.2, 0.3), (0.6, 0.1), (0.1, 0.7), (0.33, 0.33)] {
            let (ua, ub) = (a.uv(t, u, v), b.uv(t, u, v));
            assert!((ua[0] - ub[0]).abs() < 1e-12 && (ua[1] - ub[1]).abs() < 1e-12);
            let (x, y) = (
                ma.diffuse_albedo(true, ua).unwrap(),
                mb.diffuse_albedo(true, ub).unwrap(),
            );
            for c in 0..3 {
                assert!(
                    (x.0[c] - y.0[c]).abs() < 1e-6,
                    "triangle {t}: {x:?} vs {y:?}"
                );
            }
        }
    }
}

/// A TOML scene's rough materials are the ones Mitsuba's plugins of the
/// same parameters make, and its bad roughness keys are errors with their
/// line.
#[test]
fn toml_rough_materials_are_mitsubas() {
    let xml = r#"
  <shape type="rectangle"><bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/><boolean name="sample_visible" value="false"/><float name="int_ior" value="1.333"/></bsdf></shape>
  <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic"><float name="alpha" value="0.3"/><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.6"/><boolean name="nonlinear" value="true"/></bsdf></bsdf></shape>
  <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughconductor"><string name="material" value="Au"/></bsdf></bsdf></shape>
  <shape type="rectangle"><bsdf type="twosided"><bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.5, 0.5, 0.5"/></bsdf></bsdf></shape>"#;
    let (_d, r) = load_str(xml, &opts());
    let m = r.unwrap().scene;
    let materials = r#"
[materials.a]
type = "dielectric"
distribution = "ggx"
alpha_u = 0.05
alpha_v = 0.3
sample_visible = false
int_ior = 1.333

[materials.b]
type = "plastic"
alpha = 0.3
albedo = [0.2, 0.4, 0.6]
nonlinear = true

[materials.c]
type = "conductor"
metal = "Au"
alpha = 0.1

[materials.d]
type = "plastic"
albedo = 0.5
"#;
    let toml = |materials: &str| {
        let mut s = String::from(
            "version = 1\n[camera]\norigin = [0.0, 2.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 40.0\nresolution = [8, 8]\n",
        );
        s.push_str(materials);
        s.push_str("\n[[light]]\nposition = [0.0, 5.0, 0.0]\nintensity = 1.0\n");
        for name in ["a", "b", "c", "d"] {
            s.push_str(&format!(
                "\n[[mesh]]\nfile = \"tri.obj\"\nmaterial = \"{name}\"\n"
            ));
        }
        s
    };
    let obj = "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n";
    let text = toml(materials);
    let d = dir_with(&[("s.toml", text.as_str()), ("tri.obj", obj)]);
    let t = pathcuts::scene::load(&d.path().join("s.toml"))
        .unwrap()
        .scene;
    for i in 0..4 {
        let want = m.material_of(m.meshes[i].first_triangle);
        let got = t.material_of(t.meshes[i].first_triangle);
        assert_eq!(got, want, "material {i}");
    }
    assert!(matches!(
        t.material_of(t.meshes[3].first_triangle),
        Material::Plastic {
            roughness: None,
            ..
        }
    ));
    let au = "type = \"conductor\"\nmetal = \"Au\"";
    for (body, line_of, says) in [
        (
            format!("{au}\ndistribution = \"ggx\""),
            "distribution",
            "applies only with `alpha`",
        ),
        (
            format!("{au}\nalpha = 0.0"),
            "alpha = 0.0",
            "must be finite and > 0",
        ),
        (
            format!("{au}\nalpha_u = 0.1"),
            "alpha_u",
            "both `alpha_u` and `alpha_v`",
        ),
        (
            format!("{au}\ndistribution = \"phong\"\nalpha = 0.1"),
            "phong",
            "unknown distribution 'phong'",
        ),
        (
            "type = \"plastic\"\nalpha_u = 0.1\nalpha_v = 0.2".to_string(),
            "alpha_u",
            "isotropic",
        ),
        (
            "type = \"dielectric\"\nnonlinear = true".to_string(),
            "nonlinear",
            "does not apply",
        ),
    ] {
        let body = format!("[materials.a]\n{body}\n");
        let text = toml(&format!(
            "{body}[materials.b]\ntype = \"mirror\"\n[materials.c]\ntype = \"mirror\"\n[materials.d]\ntype = \"mirror\"\n"
        ));
        let line = 1 + text.lines().position(|l| l.contains(line_of)).unwrap();
        let d = dir_with(&[("s.toml", text.as_str()), ("tri.obj", obj)]);
        let e = pathcuts::scene::load(&d.path().join("s.toml"))
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(says) && e.contains(&format!("s.toml:{line}")),
            "{body}: {e}"
        );
    }
}
