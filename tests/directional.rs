//! Mitsuba's `directional` emitter, stood for by a far point light, and
//! its `spot`:
//! - a floor facing a directional light at an angle is `rho / pi E
//!   cos(theta)` (to the far point's 0.02%);
//! - a floor under a spot is `rho / pi I f(theta) cos(theta) / d^2` with
//!   Mitsuba's falloff `f` (1 in the beam, linear in the angle to 0 at the
//!   cutoff);
//! - a glass slab's light on the floor, every path by the default render,
//!   matches the light tracer, under either light (the light tracer aims
//!   the far point's photons at the scene).

mod common;

use pathcuts::math::{Float, Vec3};
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::Scene;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};

/// A floor (albedo 0.5) under a directional light of irradiance 2 at 20
/// degrees from the vertical, with `body`, seen from above by a `size`
/// square camera.
fn scene(body: &str, size: u32, dir: &tempfile::TempDir) -> Scene {
    let t = 20.0f64.to_radians();
    let light = format!(
        r#"<emitter type="directional">
    <vector name="direction" value="{}, {}, 0"/>
    <rgb name="irradiance" value="2"/>
  </emitter>"#,
        t.sin(),
        -t.cos()
    );
    scene_lit(&light, body, size, dir)
}

/// A spot of intensity 3 at (0.3, 2, 0) aimed at the floor's origin,
/// cutoff 30 degrees, beam 20.
const SPOT: &str = r#"<emitter type="spot">
    <transform name="to_world"><lookat origin="0.3, 2, 0" target="0, 0, 0" up="0, 0, 1"/></transform>
    <rgb name="intensity" value="3"/>
    <float name="cutoff_angle" value="30"/>
    <float name="beam_width" value="20"/>
  </emitter>"#;

/// The floor of [`scene`] lit by `light` (Mitsuba XML).
fn scene_lit(light: &str, body: &str, size: u32, dir: &tempfile::TempDir) -> Scene {
    let xml = format!(
        r#"<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="50"/>
    <transform name="to_world"><lookat origin="0, 3, 0.01" target="0, 0, 0" up="0, 0, -1"/></transform>
    <film type="hdrfilm"><integer name="width" value="{size}"/><integer name="height" value="{size}"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="4"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5"/></bsdf>
  </shape>
  {light}
  {body}
</scene>"#
    );
    let p = dir.path().join("s.xml");
    std::fs::write(&p, xml).unwrap();
    load_mitsuba(&p, &MitsubaOptions::default()).unwrap().scene
}

#[test]
fn a_floor_under_a_directional_light_is_lit_by_its_cosine() {
    let d = tempfile::tempdir().unwrap();
    let s = scene("", 9, &d);
    let world = World::new(&s);
    let img = render::render(&world, &RenderOptions::default(), &|_| {}).0;
    let want = 0.5 / std::f64::consts::PI * 2.0 * 20.0f64.to_radians().cos();
    for (x, y) in [(4, 4), (0, 0), (8, 3)] {
        let got = img.get(x, y).0[1];
        assert!(
            (got / want - 1.0).abs() < 5e-4,
            "pixel ({x}, {y}): {got} vs {want}"
        );
    }
}

#[test]
fn a_floor_under_a_spot_follows_mitsubas_falloff() {
    let d = tempfile::tempdir().unwrap();
    let s = scene_lit(SPOT, "", 9, &d);
    let world = World::new(&s);
    let img = render::render(&world, &RenderOptions::default(), &|_| {}).0;
    let cam = &s.camera;
    let (o, axis) = (
        Vec3::new(0.3, 2.0, 0.0),
        -Vec3::new(0.3, 2.0, 0.0).normalize(),
    );
    let mut seen = [0; 3];
    for y in 0..9 {
        for x in 0..9 {
            // The floor point the pixel's centre sees.
            let ray = cam.ray(x as Float + 0.5, y as Float + 0.5);
            let p = ray.at(-ray.origin.y / ray.dir.y);
            let w = p - o;
            let theta = axis
                .dot(&w.normalize())
                .clamp(-1.0, 1.0)
                .acos()
                .to_degrees();
            let f = if theta <= 20.0 {
                1.0
            } else if theta >= 30.0 {
                0.0
            } else {
                (30.0 - theta) / 10.0
            };
            seen[if f == 1.0 {
                0
            } else if f > 0.0 {
                1
            } else {
                2
            }] += 1;
            let want = 0.5 / std::f64::consts::PI * 3.0 * f * (-w.normalize().y) / w.norm_squared();
            let got = img.get(x, y).0[0];
            assert!(
                (got - want).abs() <= 1e-9 * want.max(1e-3),
                "pixel ({x}, {y}) at {theta:.2} degrees: {got} vs {want}"
            );
        }
    }
    // The pixels cover the beam, the transition and the dark beyond.
    assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
}

#[test]
fn a_slabs_light_under_a_directional_light_or_a_spot_matches_the_light_tracer() {
    // A glass slab (a cube of 0.8 x 0.1 x 0.8) at height 0.6: the light it
    // passes to the floor (its chains TT, R...) and its shadow's edges, by
    // the default render (`pathcuts render`: the splat's beams, the direct
    // and indirect light) against the light tracer. (The light tracer, as
    // Mitsuba's ptracer, sees no diffuse point through the camera's own
    // specular bounces: neither does the render, with
    // --camera-specular-depth 0.)
    let d = tempfile::tempdir().unwrap();
    let slab = r#"<shape type="cube">
    <transform name="to_world"><scale x="0.4" y="0.05" z="0.4"/><rotate y="1" angle="17"/><translate y="0.6"/></transform>
    <bsdf type="dielectric"><float name="int_ior" value="1.5"/></bsdf>
  </shape>"#;
    for light in ["directional", "spot"] {
        let s = if light == "spot" {
            scene_lit(SPOT, slab, 48, &d)
        } else {
            scene(slab, 48, &d)
        };
        let xml = d.path().join("s.xml");
        let out = d.path().join("r.exr");
        let (xml_s, out_s) = (xml.to_str().unwrap(), out.to_str().unwrap());
        common::pathcuts_ok(&[
            "render",
            xml_s,
            "--exr",
            out_s,
            "--camera-specular-depth",
            "0",
            "--spp",
            "4",
        ]);
        let det = pathcuts::render::output::read_exr(&out).unwrap();
        let world = World::new(&s);
        let ro = ReferenceOptions {
            photons: 1 << 24,
            seed: 3,
            ..ReferenceOptions::default()
        };
        let (r, rs) = light_trace_halves(&world, &ro, &|_| {});
        let noise = rs.noise.unwrap();
        let m = compare(&det, &r, 0.0).unwrap();
        eprintln!(
            "{light} slab: relmse {:.3e}, noise {noise:.3e}, bias {:+.3}%",
            m.relmse,
            100.0 * m.bias
        );
        assert!(m.bias.abs() < 0.01, "{light}: bias {}", m.bias);
        assert!(
            m.relmse < 3.0 * noise + 2e-4,
            "{light}: relmse {}",
            m.relmse
        );
    }
}
