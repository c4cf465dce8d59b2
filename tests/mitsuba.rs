//! Mitsuba XML import: the published example scenes, every supported
//! element and its errors (the export and its round trips:
//! `tests/mitsuba_export.rs`).

mod common;

use pathcuts::math::{Rgb, Vec3};
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};
use pathcuts::scene::{Distribution, FovAxis, Light, Material, PointLight, Roughness, load};

use common::mitsuba::*;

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
