//! Mitsuba's material conventions. A bare `diffuse` is one-sided: black
//! and absorbing from the back, unless wrapped in `twosided`. The tints of
//! specular materials (Mitsuba's `specular_reflectance` and
//! `specular_transmittance`) are read from a Mitsuba scene and are a factor of
//! every path through the vertex in every estimator. Behind a glass slab
//! (chain TT) whose transmittance is tinted `(0.5, 1, 1)` the caustic's
//! red is a quarter of the untinted one's and its green and blue are
//! unchanged, in the gather (the same solutions) and in the light tracer
//! (the same photons: a branch is picked by its Fresnel share alone).

mod common;

use pathcuts::math::{Float, Rgb};
use pathcuts::render::reference::{ReferenceOptions, light_trace};
use pathcuts::render::{self, Film, World};
use pathcuts::scene::{Material, Scene};

fn tinted(scene: &Scene, transmit: Rgb) -> Scene {
    let mut s = scene.clone();
    for m in &mut s.materials {
        if let Material::Dielectric { tint, .. } = m {
            tint[1] = transmit;
        }
    }
    s
}

fn sums(f: &Film) -> [Float; 3] {
    let mut s = [0.0; 3];
    for p in &f.pixels {
        for (c, v) in s.iter_mut().zip(p.0) {
            *c += v;
        }
    }
    s
}

fn gather(scene: &Scene) -> Film {
    let world = World::new(scene);
    // (Seen directly: through the slab the camera's own radiance is tinted
    // too.)
    let options = common::caustics_only(scene, 1 << 16);
    render::render(&world, &options, &|_| {}).0
}

fn traced(scene: &Scene) -> Film {
    let world = World::new(scene);
    let options = ReferenceOptions {
        photons: 1 << 16,
        chains: Some(scene.render.chains.clone()),
        ..ReferenceOptions::default()
    };
    light_trace(&world, &options, &|_| {}).0
}

#[test]
fn a_tinted_transmittance_scales_each_channel_of_the_caustic() {
    let (scene, _d) = common::coarse("slab", 4, 24);
    let red = tinted(&scene, Rgb::new(0.5, 1.0, 1.0));
    for (name, render) in [
        ("gather", gather as fn(&Scene) -> Film),
        ("light tracer", traced),
    ] {
        let (a, b) = (sums(&render(&scene)), sums(&render(&red)));
        assert!(a[0] > 0.0, "{name}: no caustic");
        let ratio = [b[0] / a[0], b[1] / a[1], b[2] / a[2]];
        eprintln!("{name}: {ratio:?}");
        assert!((ratio[0] - 0.25).abs() < 1e-9, "{name}: {ratio:?}");
        assert!((ratio[1] - 1.0).abs() < 1e-9, "{name}: {ratio:?}");
        assert!((ratio[2] - 1.0).abs() < 1e-9, "{name}: {ratio:?}");
    }
}

/// Mitsuba's `specular_reflectance` and `specular_transmittance` are read
/// (they were ignored), and the export writes them back.
#[test]
fn mitsuba_tints_are_read_and_written() {
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("s.xml");
    std::fs::write(
        &xml,
        r#"<scene version="3.0.0">
  <bsdf type="dielectric" id="glass"><rgb name="specular_transmittance" value="0.5, 0.8, 1"/><float name="specular_reflectance" value="0"/></bsdf>
  <bsdf type="conductor" id="gold"><string name="material" value="Au"/><rgb name="specular_reflectance" value="0.9, 0.6, 0.3"/></bsdf>
  <shape type="rectangle"><ref id="glass"/></shape>
  <shape type="rectangle"><ref id="gold"/></shape>
  <emitter type="point"><point name="position" value="0, 0, 3"/></emitter>
  <sensor type="perspective"><float name="fov" value="45"/><film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
</scene>"#,
    )
    .unwrap();
    let s = pathcuts::scene::load(&xml).unwrap().scene;
    let glass = s.material_names.iter().position(|n| n == "glass").unwrap();
    let gold = s.material_names.iter().position(|n| n == "gold").unwrap();
    match &s.materials[glass] {
        Material::Dielectric { tint, .. } => {
            assert_eq!(*tint, [Rgb::ZERO, Rgb::new(0.5, 0.8, 1.0)]);
        }
        m => panic!("{m:?}"),
    }
    match &s.materials[gold] {
        Material::Conductor { tint, .. } => assert_eq!(*tint, Rgb::new(0.9, 0.6, 0.3)),
        m => panic!("{m:?}"),
    }
    let out = dir.path().join("out.xml");
    common::pathcuts_ok(&[
        "export",
        xml.to_str().unwrap(),
        "--mitsuba",
        out.to_str().unwrap(),
    ]);
    let back = pathcuts::scene::load(&out).unwrap().scene;
    let mut want = s.materials.clone();
    let mut got = back.materials.clone();
    want.sort_by_key(|m| format!("{m:?}"));
    got.sort_by_key(|m| format!("{m:?}"));
    assert_eq!(got, want);
}

/// A rectangle facing away from the camera and the light: bare `diffuse`
/// (one-sided) it is black to the default render and to the light tracer,
/// wrapped in `twosided` it is lit.
/// The image totals (luminance) of the default render and of `pathcuts
/// reference` with `photons`, of the Mitsuba 3 scene whose body (shapes and
/// emitters) is `body`, seen by a `size`^2 camera at `origin` looking at
/// `target`, written as `name` in `dir`.
fn totals(
    dir: &std::path::Path,
    name: &str,
    body: &str,
    (origin, target, size): (&str, &str, u32),
    photons: &str,
) -> (Float, Float) {
    let xml = dir.join(format!("{name}.xml"));
    std::fs::write(
        &xml,
        format!(
            r#"<scene version="3.0.0">
  {body}
  <sensor type="perspective"><float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="{origin}" target="{target}" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="{size}"/><integer name="height" value="{size}"/></film></sensor>
</scene>"#
        ),
    )
    .unwrap();
    let total = |args: &[&str], out: &str| {
        let exr = dir.join(out);
        let mut a = args.to_vec();
        a.extend([xml.to_str().unwrap(), "--exr", exr.to_str().unwrap()]);
        common::pathcuts_ok(&a);
        let f = pathcuts::render::output::read_exr(&exr).unwrap();
        f.pixels.iter().map(|p| p.luminance()).sum::<Float>()
    };
    (
        total(&["render"], &format!("{name}-render.exr")),
        total(
            &["reference", "--photons", photons],
            &format!("{name}-reference.exr"),
        ),
    )
}

#[test]
fn a_bare_diffuse_is_black_from_the_back() {
    let dir = tempfile::tempdir().unwrap();
    let run = |bsdf: &str, name: &str| {
        let body = format!(
            r#"<shape type="rectangle">{bsdf}</shape>
  <emitter type="point"><point name="position" value="0.3, 0.2, -2"/><rgb name="intensity" value="5, 5, 5"/></emitter>"#
        );
        totals(dir.path(), name, &body, ("0, 0, -3", "0, 0, 0", 8), "65536")
    };
    let diffuse = r#"<bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.5, 0.5"/></bsdf>"#;
    let (render, reference) = run(diffuse, "one");
    assert_eq!((render, reference), (0.0, 0.0));
    let (render, reference) = run(&format!(r#"<bsdf type="twosided">{diffuse}</bsdf>"#), "two");
    assert!(render > 0.0 && reference > 0.0, "{render} {reference}");
    assert!(
        (render / reference - 1.0).abs() < 0.05,
        "{render} {reference}"
    );
}

/// A bare `conductor` is one-sided too: a mirror whose back faces the light
/// casts no caustic on the floor in front of it (the render and the light
/// tracer see the floor's direct light alone, as without the mirror), and
/// inside `twosided` it casts one, the render's and the light tracer's
/// alike.
#[test]
fn a_bare_conductor_is_black_from_the_back() {
    let dir = tempfile::tempdir().unwrap();
    let run = |mirror: &str, name: &str| {
        let body = format!(
            r#"{mirror}
  <shape type="rectangle"><transform name="to_world"><scale value="3"/><translate z="-4"/></transform>
    <bsdf type="twosided"><bsdf type="diffuse"/></bsdf></shape>
  <emitter type="point"><point name="position" value="0.3, 0.2, -1.5"/><rgb name="intensity" value="5, 5, 5"/></emitter>"#
        );
        totals(
            dir.path(),
            name,
            &body,
            ("0, 0, -1", "0, 0, -4", 16),
            "1048576",
        )
    };
    // The mirror's front (+z) faces away from the light and the floor.
    let mirror = r#"<shape type="rectangle"><bsdf type="conductor"/></shape>"#;
    let (none, none_ref) = run("", "none");
    let (one, one_ref) = run(mirror, "one");
    let (two, two_ref) = run(
        &mirror.replace(
            r#"<bsdf type="conductor"/>"#,
            r#"<bsdf type="twosided"><bsdf type="conductor"/></bsdf>"#,
        ),
        "two",
    );
    eprintln!(
        "no mirror {none} / {none_ref}, one-sided {one} / {one_ref}, two-sided {two} / {two_ref}"
    );
    assert!((one / none - 1.0).abs() < 1e-3, "{one} {none}");
    assert!(
        (one_ref / none_ref - 1.0).abs() < 0.02,
        "{one_ref} {none_ref}"
    );
    assert!(
        two > 1.2 * one,
        "the two-sided mirror's caustic: {two} against {one}"
    );
    assert!((two / two_ref - 1.0).abs() < 0.05, "{two} {two_ref}");
}
