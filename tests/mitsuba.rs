//! Mitsuba XML import and export: the published example scenes, every
//! supported element and its errors, and the round trip TOML -> Mitsuba 3
//! XML -> scene for every shipped scene.

use std::path::{Path, PathBuf};

use pathcuts::Error;
use pathcuts::math::{Rgb, Vec3};
use pathcuts::scene::mitsuba::{
    ExportOptions, MitsubaOptions, PlyFormat, export_mitsuba, load_mitsuba,
};
use pathcuts::scene::{Distribution, FovAxis, Light, Material, PointLight, Roughness, Scene, load};

const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes");

fn shared() -> Option<PathBuf> {
    let p = PathBuf::from(SHARED);
    if p.is_dir() {
        Some(p)
    } else {
        println!("skipped: ../shared/scenes absent");
        None
    }
}

fn opts() -> MitsubaOptions {
    MitsubaOptions::default()
}

fn lenient() -> MitsubaOptions {
    MitsubaOptions {
        lenient: true,
        ..MitsubaOptions::default()
    }
}

/// Writes `files` (name, content) into a fresh temporary folder.
fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let p = d.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    d
}

const SENSOR: &str = r#"<sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="32"/></film>
  </sensor>"#;

/// A version-3 scene with the sensor and `body`.
fn scene3(body: &str) -> String {
    format!("<scene version=\"3.0.0\">\n  {SENSOR}\n{body}\n</scene>\n")
}

fn load_str(
    body: &str,
    o: &MitsubaOptions,
) -> (tempfile::TempDir, Result<pathcuts::scene::Loaded, Error>) {
    let d = dir_with(&[("s.xml", &scene3(body))]);
    let r = load_mitsuba(&d.path().join("s.xml"), o);
    (d, r)
}

fn err_text(r: Result<pathcuts::scene::Loaded, Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn plane_scene_loads_with_its_missing_texture_reported() {
    let Some(root) = shared() else { return };
    let path = root.join("spoly/sp_plane/mytestcau.xml");
    let l = load_mitsuba(&path, &opts()).unwrap();
    let s = &l.scene;
    assert_eq!(s.meshes.len(), 2);
    assert_eq!(s.meshes[0].name, "slab1ss");
    assert_eq!(s.meshes[0].triangle_count, 1194);
    // The slab is gold, translated up by 1.
    let gold = s.material_of(0);
    assert!(matches!(gold, Material::Conductor { .. }));
    assert_eq!(s.material_names[s.meshes[0].material as usize], "metal");
    // The floor: the rectangle scaled by 8 and rotated to y = 0, facing +y.
    let floor = &s.triangles[s.meshes[1].first_triangle as usize];
    for p in floor.p {
        assert!(p.y.abs() < 1e-12 && (p.x.abs() - 8.0).abs() < 1e-12);
    }
    assert!((floor.geometric_normal() - Vec3::y()).norm() < 1e-12);
    // spp: the main file's default (5) wins over the included one (1).
    assert_eq!(s.render.spp, 5);
    assert_eq!((s.camera.width, s.camera.height), (512, 512));
    assert_eq!((s.camera.fov, s.camera.fov_axis), (36.0, FovAxis::Larger));
    // The 0.1 x 0.1 area light of radiance 24000 is one area light, stood
    // for by M cosine-lobe points at z = 7 within the square, each with
    // L A / M along its normal.
    let m = pathcuts::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS;
    assert_eq!(s.lights.len(), 1);
    assert!(matches!(s.lights[0], Light::Area(_)));
    assert_eq!(s.point_lights().count(), m as usize);
    for light in s.point_lights() {
        let p = light.position;
        assert!(
            (p.z - 7.0).abs() < 1e-12 && (p.x - 3.0).abs() <= 0.05 && (p.y - 3.0).abs() <= 0.05
        );
        assert!((light.intensity.0[0] - 24000.0 * 0.01 / m as f64).abs() < 1e-9);
        assert!(light.normal.is_some_and(|n| n.z.abs() > 1.0 - 1e-12));
    }
    let w = l.warnings.join("\n");
    assert!(
        w.contains("Tiles71_col.jpg") && w.contains("mytestcau_mts1core.xml:72"),
        "{w}"
    );
    assert!(w.contains("integrator 'path_cuts_path' is mapped"), "{w}");
    // Its maxDepth 4 (path segments): chains of up to two reflections.
    assert_eq!(
        s.render.chains,
        vec!["R".parse().unwrap(), "RR".parse().unwrap()]
    );
    assert!(w.contains(&format!("{m} cosine-lobe points")), "{w}");
    // The generic loader dispatches .xml here too.
    assert_eq!(
        load(&path).unwrap().scene.triangles.len(),
        s.triangles.len()
    );
}

#[test]
fn defines_override_defaults_and_area_options() {
    let Some(root) = shared() else { return };
    let path = root.join("spoly/sp_plane/mytestcau_tiny.xml");
    let o = MitsubaOptions {
        defines: vec![("spp".into(), "9".into())],
        area_light_points: 4,
        ..opts()
    };
    let s = load_mitsuba(&path, &o).unwrap().scene;
    assert_eq!(s.render.spp, 9);
    assert_eq!(s.meshes[0].triangle_count, 29);
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.point_lights().count(), 4);
    // The flux pi L A, carried by the lobes together.
    let want = std::f64::consts::PI * 15000.0 * 0.01;
    let total: f64 = s.point_lights().map(|l| l.flux().0[0]).sum();
    assert!((total - want).abs() < 1e-9 * want, "{total}");
    assert!((s.lights[0].flux().0[0] - want).abs() < 1e-9 * want);
}

#[test]
fn pool_scene_names_every_missing_mesh() {
    let Some(root) = shared() else { return };
    let path = root.join("spoly/sp_pool/mytestcau_pool_ours.xml");
    let e = err_text(load_mitsuba(&path, &opts()));
    for f in [
        "opsr_new.obj",
        "ladder_steps.obj",
        "ladder_metal.obj",
        "floor2.obj",
        "mesh_pool_simple/pool_inside.obj",
        "mesh_pool_simple/pool_border.obj",
    ] {
        assert!(e.contains(f), "{f} not in {e}");
    }
    assert!(e.contains("mytestcau_pool_mts1core.xml:70"), "{e}");
    assert!(!e.contains("floor1.obj"), "{e}");
    // Lenient: the one published mesh (floor1, found next to the main file's
    // folder as Mitsuba's resolver does) and the point light remain.
    let l = load_mitsuba(&path, &lenient()).unwrap();
    let s = &l.scene;
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.meshes[0].name, "floor1");
    assert_eq!(s.lights.len(), 1);
    assert_eq!(
        s.lights[0],
        Light::Point(PointLight::isotropic(
            Vec3::new(0.0, -0.25, 2.0),
            Rgb::splat(50.0)
        ))
    );
    assert_eq!(s.render.spp, 14);
    // The unused dielectric "metal" has Mitsuba's default indices.
    let i = s.material_names.iter().position(|n| n == "metal").unwrap();
    assert_eq!(
        s.materials[i],
        Material::Dielectric {
            int_ior: 1.5046,
            ext_ior: 1.000277,
            tint: [Rgb::ONE; 2],
        }
    );
    let w = l.warnings.join("\n");
    assert!(w.matches("not found").count() >= 6, "{w}");
}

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

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).norm() <= 1e-9 * a.norm().max(b.norm()).max(1e-300)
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

/// The camera's rays against Mitsuba 3's perspective camera written out
/// from its definition (perspective.cpp): sample `(sx, sy)` in `[0,1]^2`
/// maps to camera-space `(-(2 sx - 1) tx, -(2 sy - 1) ty, 1)` (camera +x is
/// the image's left, +y its top), then to the world by the lookat matrix
/// with columns `(up x dir, dir x (up x dir), dir)`.
#[test]
fn camera_matches_mitsubas_convention() {
    let body = r#"<sensor type="perspective">
    <float name="fov" value="50"/>
    <string name="fov_axis" value="y"/>
    <transform name="to_world"><lookat origin="1, 2, 3" target="-1, 0.5, 0" up="0.1, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="80"/><integer name="height" value="40"/></film>
  </sensor>"#;
    let d = dir_with(&[("s.xml", &format!("<scene version=\"3.0.0\">{body}</scene>"))]);
    let s = load_mitsuba(&d.path().join("s.xml"), &opts())
        .unwrap()
        .scene;
    let (o, t, up) = (
        Vec3::new(1.0, 2.0, 3.0),
        Vec3::new(-1.0, 0.5, 0.0),
        Vec3::new(0.1, 1.0, 0.0),
    );
    let dir = (t - o).normalize();
    let left = up.cross(&dir).normalize();
    let new_up = dir.cross(&left);
    let ty = (25f64).to_radians().tan();
    let tx = ty * 2.0;
    for (sx, sy) in [(0.0, 0.0), (0.25, 0.8), (1.0, 1.0), (0.5, 0.5)] {
        let c = Vec3::new(-(2.0 * sx - 1.0) * tx, -(2.0 * sy - 1.0) * ty, 1.0);
        let want = (left * c.x + new_up * c.y + dir * c.z).normalize();
        let r = s.camera.ray(sx * 80.0, sy * 40.0);
        assert!(
            (r.dir - want).norm() < 1e-12,
            "({sx}, {sy}): {:?} vs {want:?}",
            r.dir
        );
        assert!(close(r.origin, o));
    }
    assert_eq!(s.render.spp, 4, "Mitsuba's default sample count");
}

#[test]
fn shapes_transforms_and_materials() {
    let body = r#"
  <bsdf type="dielectric" id="glass"><string name="intIOR" value="water"/><float name="extIOR" value="1.0"/></bsdf>
  <bsdf type="conductor" id="cu"><rgb name="eta" value="0.2, 0.9, 1.1"/><spectrum name="k" value="3"/></bsdf>
  <shape type="rectangle">
    <transform name="toWorld"><scale x="2" y="3"/><rotate x="1" angle="90"/><translate value="0 1 0"/></transform>
    <boolean name="flipNormals" value="true"/>
    <ref id="glass"/>
  </shape>
  <shape type="cube"><bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.2, 0.4, 0.6"/></bsdf></bsdf></shape>
  <shape type="sphere"><point name="center" x="5" y="0" z="0"/><float name="radius" value="2"/><ref id="cu"/></shape>
  <shape type="disk"><bsdf type="roughconductor"><string name="material" value="Ag"/><float name="alpha" value="0.1"/></bsdf></shape>
  <shape type="rectangle"><bsdf type="plastic"><srgb name="diffuse_reflectance" value="1, 1, 1"/></bsdf></shape>
  <shape type="rectangle"><bsdf type="conductor"/></shape>
  <emitter type="point"><point name="position" value="1, 2, 3"/><rgb name="intensity" value="4, 5, 6"/></emitter>
  <emitter type="point"><transform name="to_world"><translate x="7"/></transform></emitter>
  <integrator type="path"><integer name="max_depth" value="3"/></integrator>"#;
    let (_d, r) = load_str(body, &opts());
    let l = r.unwrap();
    let s = &l.scene;
    assert_eq!(
        s.materials[0],
        Material::Dielectric {
            int_ior: 1.333,
            ext_ior: 1.0,
            tint: [Rgb::ONE; 2],
        }
    );
    assert_eq!(
        s.materials[1],
        Material::Conductor {
            eta: Rgb::new(0.2, 0.9, 1.1),
            k: Rgb::splat(3.0),
            tint: Rgb::ONE,
            // A bare conductor is one-sided, as in Mitsuba.
            two_sided: false,
        }
    );
    // The rectangle: (x, y) scaled by (2, 3), rotated +90 about x (y -> z),
    // translated up by 1; its +z normal goes to -y, then flipped to +y.
    let m0 = &s.meshes[0];
    let t = &s.triangles[m0.first_triangle as usize];
    for p in t.p {
        assert!(
            (p.y - 1.0).abs() < 1e-12
                && (p.x.abs() - 2.0).abs() < 1e-12
                && (p.z.abs() - 3.0).abs() < 1e-12,
            "{p:?}"
        );
    }
    assert!(
        (t.geometric_normal() - Vec3::y()).norm() < 1e-12,
        "{:?}",
        t.geometric_normal()
    );
    assert!((t.n[0] - Vec3::y()).norm() < 1e-12);
    assert_eq!(s.meshes[1].triangle_count, 12);
    assert_eq!(
        *s.material_of(s.meshes[1].first_triangle),
        Material::diffuse(Rgb::new(0.2, 0.4, 0.6))
    );
    // The sphere: every vertex at distance 2 from (5, 0, 0), normals radial.
    let m2 = &s.meshes[2];
    for t in
        &s.triangles[m2.first_triangle as usize..(m2.first_triangle + m2.triangle_count) as usize]
    {
        for i in 0..3 {
            let r = t.p[i] - Vec3::new(5.0, 0.0, 0.0);
            assert!((r.norm() - 2.0).abs() < 1e-12 && (r / 2.0 - t.n[i]).norm() < 1e-12);
        }
    }
    // roughconductor: Mitsuba's defaults (Beckmann, visible normals).
    let Material::RoughConductor { roughness, .. } = s.material_of(s.meshes[3].first_triangle)
    else {
        panic!()
    };
    assert_eq!(
        *roughness,
        Roughness::isotropic(Distribution::Beckmann, 0.1)
    );
    // plastic: a smooth coating of polypropylene over its diffuse base;
    // srgb 1 decodes to 1.
    let Material::Plastic {
        diffuse,
        int_ior,
        roughness: None,
        ..
    } = s.material_of(s.meshes[4].first_triangle)
    else {
        panic!()
    };
    assert!((diffuse.mean().0[0] - 1.0).abs() < 1e-12 && *int_ior == 1.49);
    // Mitsuba 3's default conductor is a perfect mirror (one-sided, bare).
    assert_eq!(
        *s.material_of(s.meshes[5].first_triangle),
        Material::Mirror { two_sided: false }
    );
    let p = |v, i| Light::Point(PointLight::isotropic(v, i));
    assert_eq!(
        s.lights[0],
        p(Vec3::new(1.0, 2.0, 3.0), Rgb::new(4.0, 5.0, 6.0))
    );
    assert_eq!(s.lights[1], p(Vec3::new(7.0, 0.0, 0.0), Rgb::ONE));
    let w = l.warnings.join("\n");
    assert!(!w.contains("rough") && !w.contains("plastic"), "{w}");
    // `<integrator type="path">` with max_depth 3: one-vertex chains.
    assert!(!s.render.chains.is_empty() && s.render.chains.iter().all(|c| c.len() == 1));
}

/// The rough plugins as Mitsuba 3 reads them: `alpha` or `alpha_u` and
/// `alpha_v`, `distribution`, `sample_visible`, the named and numeric
/// indices, `twosided`; and a clear error naming the line for an unknown
/// distribution, half an anisotropic pair, a non-positive alpha or an
/// anisotropic `roughplastic`.
#[test]
fn rough_materials_are_read_as_mitsuba_defines_them() {
    let body = r#"
  <shape type="rectangle"><bsdf type="roughdielectric"><string name="distribution" value="ggx"/><float name="alpha_u" value="0.05"/><float name="alpha_v" value="0.3"/><boolean name="sample_visible" value="false"/><string name="int_ior" value="water"/></bsdf></shape>
  <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughplastic"><float name="alpha" value="0.3"/><rgb name="diffuse_reflectance" value="0.2, 0.4, 0.6"/><boolean name="nonlinear" value="true"/></bsdf></bsdf></shape>
  <shape type="rectangle"><bsdf type="twosided"><bsdf type="roughconductor"><string name="material" value="Au"/></bsdf></bsdf></shape>"#;
    let (_d, r) = load_str(body, &opts());
    let s = r.unwrap().scene;
    let m = |i: usize| s.material_of(s.meshes[i].first_triangle).clone();
    let Material::RoughDielectric {
        int_ior, roughness, ..
    } = m(0)
    else {
        panic!("{:?}", m(0))
    };
    assert_eq!(int_ior, 1.333);
    assert_eq!(
        roughness,
        Roughness {
            distribution: Distribution::Ggx,
            alpha_u: 0.05,
            alpha_v: 0.3,
            sample_visible: false,
        }
    );
    let Material::Plastic {
        two_sided: true,
        nonlinear: true,
        roughness: Some(r),
        coat,
        ..
    } = m(1)
    else {
        panic!("{:?}", m(1))
    };
    assert_eq!(r, Roughness::isotropic(Distribution::Beckmann, 0.3));
    // The rough coating lets less through at grazing than at normal incidence.
    assert!(coat.transmittance[0] < coat.transmittance[63] && coat.transmittance[63] < 1.0);
    assert!(matches!(
        m(2),
        Material::RoughConductor {
            two_sided: true,
            ..
        }
    ));
    for (bad, says) in [
        (
            r#"<string name="distribution" value="phong"/>"#,
            "distribution 'phong'",
        ),
        (
            r#"<float name="alpha_u" value="0.1"/>"#,
            "alpha_u and alpha_v",
        ),
        (r#"<float name="alpha" value="0"/>"#, "must be a positive"),
    ] {
        let body = format!(
            "\n  <shape type=\"rectangle\"><bsdf type=\"roughconductor\">{bad}</bsdf></shape>"
        );
        let (_d, r) = load_str(&body, &opts());
        let e = err_text(r);
        assert!(e.contains(says) && e.contains("s.xml:8"), "{bad}: {e}");
    }
    let body = r#"
  <shape type="rectangle"><bsdf type="roughplastic"><float name="alpha_u" value="0.1"/><float name="alpha_v" value="0.2"/></bsdf></shape>"#;
    let (_d, r) = load_str(body, &opts());
    assert!(r.err().unwrap().to_string().contains("isotropic"));
}

#[test]
fn mesh_files_and_bitmap_textures() {
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let d = dir_with(&[
        ("m/tri.obj", obj),
        (
            "s.xml",
            &scene3(
                r#"<shape type="obj"><string name="filename" value="m/tri.obj"/><boolean name="face_normals" value="true"/>
  <bsdf type="diffuse"><texture type="bitmap" name="reflectance"><string name="filename" value="t.png"/></texture></bsdf></shape>"#,
            ),
        ),
    ]);
    // A 2x1 image: sRGB 255 and 0 (mean linear 0.5), red channel only.
    let img = image::RgbImage::from_fn(2, 1, |x, _| {
        image::Rgb([if x == 0 { 255 } else { 0 }, 0, 0])
    });
    img.save(d.path().join("t.png")).unwrap();
    let l = load_mitsuba(&d.path().join("s.xml"), &opts()).unwrap();
    assert_eq!(l.scene.meshes[0].name, "tri");
    let Material::Diffuse { albedo, .. } = l.scene.material_of(0) else {
        panic!()
    };
    // Read as the texture it is: its mean linear 0.5; the left texel
    // (bilinear, at its centre u = 1/4) 1, the right one 0.
    let m = albedo.mean();
    assert!((m.0[0] - 0.5).abs() < 1e-6 && m.0[1] == 0.0, "{albedo:?}");
    assert!((albedo.eval([0.25, 0.5]).0[0] - 1.0).abs() < 1e-6);
    assert!(albedo.eval([0.75, 0.5]).0[0].abs() < 1e-6);
    assert!(albedo.varies());
}

#[test]
fn errors_name_file_and_line() {
    // Unknown attribute on a parameter (line 7: the scene, 5 sensor lines, the shape).
    let (_d, r) = load_str(
        r#"<shape type="cube"><boolean name="flip_normals" value="true" colour="red"/></shape>"#,
        &opts(),
    );
    let e = err_text(r);
    assert!(
        e.contains("s.xml:7") && e.contains("unknown attribute 'colour'"),
        "{e}"
    );
    // Unknown parameter of a supported plugin.
    let (_d, r) = load_str(
        "<shape type=\"cube\">\n<float name=\"wobble\" value=\"1\"/></shape>",
        &opts(),
    );
    let e = err_text(r);
    assert!(
        e.contains("s.xml:8") && e.contains("unknown parameter 'wobble'"),
        "{e}"
    );
    // ... a warning when lenient.
    let (_d, r) = load_str(
        "<shape type=\"cube\">\n<float name=\"wobble\" value=\"1\"/></shape>",
        &lenient(),
    );
    assert!(r.unwrap().warnings.iter().any(|w| w.contains("wobble")));
    // Unknown plugin types and elements.
    let (_d, r) = load_str(r#"<shape type="hair"/>"#, &opts());
    assert!(err_text(r).contains("unsupported shape type 'hair'"));
    let (_d, r) = load_str(r#"<bsdf type="blendbsdf" id="b"/>"#, &opts());
    assert!(err_text(r).contains("unsupported bsdf type 'blendbsdf'"));
    let (_d, r) = load_str(r#"<emitter type="sunsky"/>"#, &opts());
    assert!(err_text(r).contains("unsupported emitter type 'sunsky'"));
    let (_d, r) = load_str(r#"<thing/>"#, &opts());
    assert!(err_text(r).contains("s.xml:7: unknown element <thing>"));
    let (_d, r) = load_str(r#"<thing/>"#, &lenient());
    assert!(r.is_ok());
    // A missing mesh file: named, with its line.
    let (_d, r) = load_str(
        "\n<shape type=\"ply\"><string name=\"filename\" value=\"gone.ply\"/></shape>",
        &opts(),
    );
    let e = err_text(r);
    assert!(e.contains("s.xml:8") && e.contains("gone.ply"), "{e}");
    // A bad value, an unknown IOR name and an unknown metal.
    let (_d, r) = load_str(
        r#"<shape type="sphere"><float name="radius" value="big"/></shape>"#,
        &opts(),
    );
    assert!(err_text(r).contains("'big' is not a finite number"));
    let (_d, r) = load_str(
        r#"<bsdf type="dielectric"><string name="int_ior" value="unobtainium"/></bsdf>"#,
        &opts(),
    );
    assert!(err_text(r).contains("unknown IOR name 'unobtainium'"));
    let (_d, r) = load_str(
        r#"<bsdf type="conductor"><string name="material" value="Xx"/></bsdf>"#,
        &opts(),
    );
    assert!(err_text(r).contains("unknown conductor material 'Xx'"));
    // A ref to nothing, a malformed XML file.
    let (_d, r) = load_str(r#"<shape type="cube"><ref id="nope"/></shape>"#, &opts());
    assert!(err_text(r).contains("<ref id=\"nope\"> names no element"));
    let (_d, r) = load_str(r#"<shape type="cube">"#, &opts());
    assert!(err_text(r).contains("malformed XML"));
}

#[test]
fn parameters_defaults_defines_and_includes() {
    // $name without a value.
    let (_d, r) = load_str(
        "\n<shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>",
        &opts(),
    );
    let e = err_text(r);
    assert!(
        e.contains("s.xml:8") && e.contains("$r has no value"),
        "{e}"
    );
    // A default, and -D overriding it.
    let body = "<default name=\"r\" value=\"2\"/>\n<shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape>";
    let radius = |o: &MitsubaOptions| {
        let (_d, r) = load_str(body, o);
        r.unwrap().scene.triangles[0].p[0].norm()
    };
    assert!((radius(&opts()) - 2.0).abs() < 1e-12);
    let o = MitsubaOptions {
        defines: vec![("r".into(), "3".into())],
        ..opts()
    };
    assert!((radius(&o) - 3.0).abs() < 1e-12);
    // Includes are relative to the including file; the includer's default wins.
    let d = dir_with(&[
        (
            "main.xml",
            &format!(
                "<scene version=\"0.6.0\"><default name=\"r\" value=\"4\"/>{SENSOR}<include filename=\"sub/a.xml\"/></scene>"
            ),
        ),
        (
            "sub/a.xml",
            "<scene version=\"0.6.0\"><default name=\"r\" value=\"1\"/><include filename=\"b.xml\"/></scene>",
        ),
        (
            "sub/b.xml",
            "<scene version=\"0.6.0\"><shape type=\"sphere\"><float name=\"radius\" value=\"$r\"/></shape></scene>",
        ),
    ]);
    let s = load_mitsuba(&d.path().join("main.xml"), &opts())
        .unwrap()
        .scene;
    assert!((s.triangles[0].p[0].norm() - 4.0).abs() < 1e-12);
    // An include cycle names the chain.
    let d = dir_with(&[
        (
            "a.xml",
            &format!("<scene version=\"3.0.0\">{SENSOR}<include filename=\"b.xml\"/></scene>"),
        ),
        (
            "b.xml",
            "<scene version=\"3.0.0\">\n<include filename=\"a.xml\"/></scene>",
        ),
    ]);
    let e = err_text(load_mitsuba(&d.path().join("a.xml"), &opts()));
    assert!(e.contains("include cycle") && e.contains("b.xml:2"), "{e}");
    // A missing include.
    let d = dir_with(&[(
        "a.xml",
        "<scene version=\"3.0.0\"><include filename=\"none.xml\"/></scene>",
    )]);
    let e = err_text(load_mitsuba(&d.path().join("a.xml"), &opts()));
    assert!(e.contains("a.xml:1") && e.contains("none.xml"), "{e}");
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

#[test]
fn integrator_max_depth_sets_the_chains() {
    // A glass slab: max_depth D (path segments) admits chains of up to
    // D - 2 specular vertices, so T (3 segments) is in at D = 3 and TT
    // (4 segments) is not; at D = 4 both are.
    let body = |d: &str| {
        format!(
            r#"<integrator type="ptracer"><integer name="max_depth" value="{d}"/></integrator>
  <emitter type="point"><point name="position" value="0, 3, 0"/></emitter>
  <shape type="cube"><bsdf type="dielectric"/></shape>
  <shape type="rectangle"><transform name="to_world"><scale value="5"/><rotate x="1" angle="-90"/><translate y="-2"/></transform></shape>"#
        )
    };
    let chains = |d: &str| {
        let (_d, r) = load_str(&body(d), &opts());
        let s = r.unwrap().scene;
        (s.render.chains, s.render.max_depth)
    };
    let names = |v: Vec<pathcuts::scene::ChainType>| -> Vec<String> {
        v.iter().map(|c| c.to_string()).collect()
    };
    let (c3, m3) = chains("3");
    assert_eq!(names(c3), ["R", "T"]);
    assert_eq!(m3, 1);
    let (c4, _) = chains("4");
    assert!(names(c4.clone()).contains(&"TT".to_string()), "{c4:?}");
    assert_eq!(c4.len(), 6);
    // Direct light only at 2; unlimited (Mitsuba's default): max_depth 8,
    // every chain of up to six vertices, with a warning.
    assert!(chains("2").0.is_empty());
    let (_d, r) = load_str(&body("-1"), &opts());
    let l = r.unwrap();
    assert_eq!(l.scene.render.max_depth, 6);
    assert_eq!(l.scene.render.chains.len(), 126);
    assert!(l.warnings.iter().any(|w| w.contains("finite max_depth")));
    // A bad depth is refused with its line.
    let (_d, r) = load_str(&body("0"), &opts());
    let e = err_text(r);
    assert!(e.contains("max_depth 0") && e.contains("s.xml:"), "{e}");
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

/// A perspective sensor without a `fov` has Mitsuba 3's `focal_length`
/// (default 50mm, a 35 mm camera's diagonal): the horizontal fields of
/// view are the `x_fov` Mitsuba 3.9 reports for the same sensors (42.3117
/// degrees at 50mm and 57.8712 at 35mm on a 96 x 48 film); both a `fov`
/// and a `focal_length`, or a focal length that is no length, are errors.
#[test]
fn a_sensor_without_a_fov_has_mitsubas_focal_length() {
    let sensor = |extra: &str| {
        format!(
            r#"<scene version="3.0.0"><sensor type="perspective">{extra}<film type="hdrfilm"><integer name="width" value="96"/><integer name="height" value="48"/></film></sensor></scene>"#
        )
    };
    for (extra, x_fov) in [
        ("", 42.311_714_172_363_28),
        (
            r#"<string name="focal_length" value="35mm"/>"#,
            57.871_192_932_128_906,
        ),
    ] {
        let d = dir_with(&[("s.xml", &sensor(extra))]);
        let s = load_mitsuba(&d.path().join("s.xml"), &opts())
            .unwrap()
            .scene;
        let got = (2.0 * s.camera.tan_half_fov().0.atan()).to_degrees();
        assert!((got - x_fov).abs() < 1e-4, "{extra}: {got} vs {x_fov}");
    }
    for bad in [
        r#"<float name="fov" value="40"/><string name="focal_length" value="35mm"/>"#,
        r#"<string name="focal_length" value="wide"/>"#,
    ] {
        let d = dir_with(&[("s.xml", &sensor(bad))]);
        let e = load_mitsuba(&d.path().join("s.xml"), &opts())
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("s.xml") && e.contains("focal_length"), "{e}");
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
