//! Area lights against closed forms and against the light tracer, which
//! samples the emitter exactly:
//! - the irradiance of a Mitsuba `rectangle` and `disk` emitter at on-axis,
//!   off-axis and grazing floor points matches Lambert's formula for the
//!   polygon within 1% at the default point count, and nothing lights what
//!   lies behind the one-sided emitter;
//! - the emitted flux is `pi L A`;
//! - emitters seen by the camera, directly and in a mirror, and a sphere
//!   emitter's penumbra (their caustics: `tests/area_caustics.rs`).

mod common;

use pathcuts::math::{Float, Rgb, Vec3};
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};
use pathcuts::scene::{Light, Scene};

/// Lambert's formula: the irradiance at `x` (normal `n`) from a Lambertian
/// polygon `poly` of radiance `l` wholly above `x`'s horizon,
/// `E = L/2 sum_i theta_i (n . g_i)` with `g_i` the unit normal of the
/// plane through `x` and edge `i` (sign fixed by the winding).
fn lambert(x: Vec3, n: Vec3, poly: &[Vec3], l: Float) -> Float {
    let mut s = 0.0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i] - x, poly[(i + 1) % poly.len()] - x);
        let g = a.cross(&b);
        s += g.norm().atan2(a.dot(&b)) * n.dot(&g.normalize());
    }
    0.5 * l * s.abs()
}

/// A floor at y = 0 (diffuse, albedo 1), a ceiling at y = 2 facing down,
/// and `emitter` (a Mitsuba shape with an area emitter of radiance 10)
/// at y = 1 facing down.
fn scene(emitter: &str) -> (tempfile::TempDir, Scene) {
    let xml = format!(
        r#"<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="0, 5, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
  </sensor>
  <bsdf type="diffuse" id="white"><rgb name="reflectance" value="1"/></bsdf>
  <shape type="rectangle">
    <transform name="to_world"><scale value="20"/><rotate x="1" angle="-90"/></transform>
    <ref id="white"/>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="20"/><rotate x="1" angle="90"/><translate y="2"/></transform>
    <ref id="white"/>
  </shape>
  {emitter}
</scene>"#
    );
    common::mitsuba_scene(&xml)
}

/// The irradiance the renderer's direct light gives at `x` on the surface
/// hit by a ray from `from` (albedo 1: `E = pi L_o`), the mean of 64
/// estimates, from `from` moved along x (each point and direction draws
/// its own rotation of the light's samples).
fn irradiance(world: &World, from: Vec3, x: Vec3) -> Float {
    (0..64)
        .map(|k| common::direct_irradiance(world, from + Vec3::x() * (1e-3 * k as Float), x))
        .sum::<Float>()
        / 64.0
}

fn check_floor(name: &str, s: &Scene, poly: &[Vec3]) {
    let world = World::new(s);
    // On-axis, off-axis (2 units away at height 1) and grazing (6 away:
    // 80 degrees off the floor's normal).
    for x in [0.0, 0.4, 2.0, 6.0] {
        let p = Vec3::new(x, 0.0, 0.0);
        let want = lambert(p, Vec3::y(), poly, 10.0);
        let got = irradiance(&world, Vec3::new(x, 0.5, 0.3), p);
        eprintln!("{name}: floor x = {x}: {got:.6e} vs Lambert {want:.6e}");
        assert!(
            (got / want - 1.0).abs() < 0.01,
            "{name} at x = {x}: {got} vs Lambert {want}"
        );
    }
    // Behind the one-sided emitter: the ceiling above it gets nothing.
    for x in [0.0, 1.0] {
        let p = Vec3::new(x, 2.0, 0.0);
        let got = irradiance(&world, Vec3::new(x, 1.5, 0.3), p);
        assert_eq!(got, 0.0, "{name}: the ceiling at x = {x} is lit: {got}");
    }
}

/// Mitsuba's rectangle `[-1, 1]^2` (normal +z) scaled to 0.5 x 0.5 and
/// turned to face down (-y) at y = 1, an area emitter of radiance 10.
const RECTANGLE: &str = r#"<shape type="rectangle">
    <transform name="to_world"><scale value="0.25"/><rotate x="1" angle="90"/><translate y="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>"#;

/// [`RECTANGLE`]'s corners.
const RECTANGLE_CORNERS: [Vec3; 4] = [
    Vec3::new(-0.25, 1.0, -0.25),
    Vec3::new(0.25, 1.0, -0.25),
    Vec3::new(0.25, 1.0, 0.25),
    Vec3::new(-0.25, 1.0, 0.25),
];

#[test]
fn rectangle_emitter_matches_lamberts_formula() {
    let (_d, s) = scene(RECTANGLE);
    let Light::Area(a) = &s.lights[0] else {
        panic!("not an area light")
    };
    // One-sided, facing down; the flux pi L A.
    assert!(a.points.iter().all(|p| p.normal == Some(-Vec3::y())));
    let flux = s.lights[0].flux().0[0];
    assert!(
        (flux - std::f64::consts::PI * 10.0 * 0.25).abs() < 1e-12,
        "{flux}"
    );
    let poly = RECTANGLE_CORNERS;
    check_floor("rectangle", &s, &poly);
}

#[test]
fn disk_emitter_matches_lamberts_formula() {
    // Mitsuba's unit disk scaled to radius 0.3, facing down at y = 1. The
    // closed form is the circle's (a 2048-gon); the loaded disk is a
    // 64-gon, 0.16% smaller.
    let (_d, s) = scene(
        r#"<shape type="disk">
    <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>"#,
    );
    let poly: Vec<Vec3> = (0..2048)
        .map(|i| {
            let a = std::f64::consts::TAU * i as Float / 2048.0;
            Vec3::new(0.3 * a.cos(), 1.0, 0.3 * a.sin())
        })
        .collect();
    // On the axis, the disk's closed form itself: pi L r^2 / (h^2 + r^2).
    let on_axis = std::f64::consts::PI * 10.0 * 0.09 / (1.0 + 0.09);
    assert!((lambert(Vec3::zeros(), Vec3::y(), &poly, 10.0) / on_axis - 1.0).abs() < 1e-5);
    check_floor("disk", &s, &poly);
}

#[test]
fn the_light_tracer_emits_pi_l_a_from_the_front_only() {
    // With the rectangle emitter, the light tracer's direct light on the
    // floor and ceiling (seen by a camera between them) against the lobes'
    // direct light: the same image within the tracer's noise. The sphere
    // lights both, the rectangle only the floor.
    for shape in [RECTANGLE, SPHERE] {
        let (_d, mut s) = scene(shape);
        s.camera = pathcuts::scene::Camera::look_at(
            Vec3::new(0.0, 1.9, 3.0),
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::y(),
            70.0,
            pathcuts::scene::FovAxis::X,
            32,
            32,
        )
        .unwrap();
        let world = World::new(&s);
        let o = RenderOptions {
            spp: 16,
            ..RenderOptions::default()
        };
        let (det, _) = render::render(&world, &o, &|_| {});
        let ro = ReferenceOptions {
            photons: 1 << 21,
            seed: 5,
            ..ReferenceOptions::default()
        };
        let (r, rs) = light_trace_halves(&world, &ro, &|_| {});
        let noise = rs.noise.unwrap();
        let m = compare(&det, &r, 0.0).unwrap();
        eprintln!(
            "direct light: relmse {:.3e}, noise {noise:.3e}, bias {:+.3}%",
            m.relmse,
            100.0 * m.bias
        );
        assert!(m.bias.abs() < 0.01, "bias {}", m.bias);
        assert!(m.relmse < 3.0 * noise + 1e-3, "relmse {}", m.relmse);
    }
}

const SPHERE: &str = r#"<shape type="sphere">
    <point name="center" x="0" y="1" z="0"/>
    <float name="radius" value="0.2"/>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>"#;

#[test]
fn an_area_light_exports_as_an_emitting_shape() {
    use pathcuts::scene::mitsuba::{ExportOptions, export_mitsuba};
    for shape in [
        r#"<shape type="disk">
    <transform name="to_world"><scale value="0.3"/><rotate x="1" angle="90"/><translate y="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>"#,
        SPHERE,
    ] {
        let (_d, s) = scene(shape);
        let d = tempfile::tempdir().unwrap();
        let out = d.path().join("e.xml");
        export_mitsuba(&s, &out, &ExportOptions::default()).unwrap();
        let x = std::fs::read_to_string(&out).unwrap();
        assert!(x.contains("<emitter type=\"area\">"), "{x}");
        let back = load_mitsuba(&out, &MitsubaOptions::default())
            .unwrap()
            .scene;
        let (Light::Area(a), Light::Area(b)) = (&s.lights[0], &back.lights[0]) else {
            panic!("the area light did not come back")
        };
        assert_eq!(a.radiance, b.radiance);
        assert_eq!(a.triangles.len(), b.triangles.len());
        for (p, q) in a.triangles.iter().zip(&b.triangles) {
            assert_eq!(p.p, q.p);
        }
        assert_eq!(a.points, b.points);
        assert_eq!(a.sphere, b.sphere);
    }
}

#[test]
fn sphere_emitter_lights_as_the_cone_it_subtends() {
    // A Lambertian sphere of radius r and radiance L lights a point at
    // distance d whose horizon it is wholly above as an isotropic point of
    // intensity pi L r^2 at its centre would: E = pi L r^2 cos(theta) /
    // d^2 (the direct light samples the cone it subtends).
    let (_d, s) = scene(SPHERE);
    let Light::Area(a) = &s.lights[0] else {
        panic!("not an area light")
    };
    assert_eq!(a.sphere, Some((Vec3::new(0.0, 1.0, 0.0), 0.2)));
    let flux = s.lights[0].flux().0[0];
    let want = std::f64::consts::PI * 10.0 * 4.0 * std::f64::consts::PI * 0.04;
    assert!((flux / want - 1.0).abs() < 1e-12, "{flux} vs {want}");
    let world = World::new(&s);
    let c = Vec3::new(0.0, 1.0, 0.0);
    for x in [0.0, 0.5, 1.5] {
        let p = Vec3::new(x, 0.0, 0.0);
        let to = c - p;
        let want = std::f64::consts::PI * 10.0 * 0.04 * to.normalize().y / to.norm_squared();
        let got = irradiance(&world, Vec3::new(x, 0.5, 0.3), p);
        eprintln!("sphere: floor x = {x}: {got:.6e} vs {want:.6e}");
        assert!((got / want - 1.0).abs() < 0.01, "x = {x}: {got} vs {want}");
    }
}

#[test]
fn a_toml_mesh_with_an_emitter_is_an_area_light() {
    // The rectangle emitter of the Mitsuba test, as a TOML scene's mesh
    // with `emitter` instead of a material: the same closed forms hold.
    let d = tempfile::tempdir().unwrap();
    let w = |name: &str, text: &str| std::fs::write(d.path().join(name), text).unwrap();
    w(
        "floor.obj",
        "v -20 0 -20\nv -20 0 20\nv 20 0 20\nv 20 0 -20\nf 1 2 3\nf 1 3 4\n",
    );
    w(
        "ceiling.obj",
        "v -20 2 -20\nv -20 2 20\nv 20 2 20\nv 20 2 -20\nf 1 3 2\nf 1 4 3\n",
    );
    w(
        "panel.obj",
        "v -0.25 1 -0.25\nv 0.25 1 -0.25\nv 0.25 1 0.25\nv -0.25 1 0.25\nf 1 2 3\nf 1 3 4\n",
    );
    w(
        "s.toml",
        r#"version = 1
[camera]
origin = [0.0, 5.0, 5.0]
target = [0.0, 0.0, 0.0]
fov = 60.0
resolution = [8, 8]
[materials.white]
type = "diffuse"
albedo = 1.0
[[mesh]]
file = "floor.obj"
material = "white"
[[mesh]]
file = "ceiling.obj"
material = "white"
[[mesh]]
file = "panel.obj"
emitter = { radiance = 10.0 }
"#,
    );
    let l = pathcuts::scene::load(&d.path().join("s.toml")).unwrap();
    let s = l.scene;
    assert_eq!(s.meshes.len(), 2, "the emitter is not geometry");
    assert!(
        !l.warnings.iter().any(|w| w.contains("no lights")),
        "{:?}",
        l.warnings
    );
    let Light::Area(a) = &s.lights[0] else {
        panic!("not an area light")
    };
    assert!(a.points.iter().all(|p| p.normal == Some(-Vec3::y())));
    let poly = RECTANGLE_CORNERS;
    check_floor("toml rectangle", &s, &poly);
    // Both a material and an emitter, or neither, is refused with the line.
    let text = std::fs::read_to_string(d.path().join("s.toml")).unwrap();
    std::fs::write(
        d.path().join("b.toml"),
        text.replace("emitter = {", "material = \"white\"\nemitter = {"),
    )
    .unwrap();
    let e = pathcuts::scene::load(&d.path().join("b.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("b.toml:19") && e.contains("not both"), "{e}");
    std::fs::write(
        d.path().join("c.toml"),
        text.replace("emitter = { radiance = 10.0 }\n", ""),
    )
    .unwrap();
    let e = pathcuts::scene::load(&d.path().join("c.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("c.toml:17") && e.contains("needs a material"),
        "{e}"
    );
}

/// The scene of [`scene`] with `emitter`, seen by a 9 x 9 camera at
/// `origin` looking at `target`, rendered at 1 spp; `hide` sets the
/// integrator's `hide_emitters`.
fn seen(emitter: &str, origin: Vec3, target: Vec3, hide: bool) -> render::film::Film {
    let (_d, mut s) = scene(emitter);
    let up = if (target - origin).normalize().y.abs() > 0.9 {
        Vec3::z()
    } else {
        Vec3::y()
    };
    s.camera = pathcuts::scene::Camera::look_at(
        origin,
        target,
        up,
        30.0,
        pathcuts::scene::FovAxis::X,
        9,
        9,
    )
    .unwrap();
    let world = World::new(&s);
    let mut o = RenderOptions::default();
    o.path.hide_emitters = hide;
    render::render(&world, &o, &|_| {}).0
}

const MIRROR: &str = r#"<shape type="rectangle">
    <transform name="to_world"><scale value="0.25"/><rotate x="1" angle="90"/><translate y="1"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="3"/><rotate y="1" angle="-90"/><translate x="2"/></transform>
    <bsdf type="conductor"><string name="material" value="none"/></bsdf>
  </shape>"#;

#[test]
fn camera_paths_see_an_emitters_radiance_on_its_front_only() {
    // Looking up at the rectangle emitter (facing down, radiance 10) from
    // below: its front, exactly L; from above: its back, black (the
    // ceiling above it faces down, away from that camera, and is black
    // too).
    let rect = RECTANGLE;
    let below = seen(
        rect,
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        false,
    );
    assert_eq!(below.get(4, 4), Rgb::splat(10.0));
    let above = seen(
        rect,
        Vec3::new(0.0, 1.8, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        false,
    );
    assert_eq!(above.get(4, 4), Rgb::ZERO);
    // hide_emitters hides it from the camera.
    let hidden = seen(
        rect,
        Vec3::new(0.0, 0.2, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        true,
    );
    assert_eq!(hidden.get(4, 4), Rgb::ZERO);
    // The sphere emitter (radiance 10) seen head-on from outside.
    let sphere = seen(
        SPHERE,
        Vec3::new(0.0, 1.0, 1.5),
        Vec3::new(0.0, 1.0, 0.0),
        false,
    );
    assert_eq!(sphere.get(4, 4), Rgb::splat(10.0));
}

#[test]
fn an_emitter_seen_in_a_mirror_keeps_its_radiance_even_when_hidden() {
    // A perfect mirror in the plane x = 2 (facing -x): a camera at x = 1,
    // below the emitter, looking at the mirror point whose reflection
    // reaches the emitter's centre, sees L through it; hide_emitters hides
    // only what the camera sees directly (Mitsuba's convention).
    let origin = Vec3::new(1.0, 0.5, 0.0);
    // The emitter's image in the mirror is at x = 4; aim at it.
    let target = Vec3::new(4.0, 1.0, 0.0);
    for hide in [false, true] {
        let f = seen(MIRROR, origin, target, hide);
        assert_eq!(f.get(4, 4), Rgb::splat(10.0), "hide_emitters {hide}");
    }
}

#[test]
fn mitsubas_hide_emitters_is_read_and_written() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("s.xml");
    std::fs::write(
        &p,
        r#"<scene version="3.0.0">
  <integrator type="path"><boolean name="hide_emitters" value="true"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="40"/>
    <film type="hdrfilm"><integer name="width" value="4"/><integer name="height" value="4"/></film>
  </sensor>
  <shape type="rectangle"><emitter type="area"><rgb name="radiance" value="1"/></emitter></shape>
</scene>"#,
    )
    .unwrap();
    let s = load_mitsuba(&p, &MitsubaOptions::default()).unwrap().scene;
    assert!(s.render.hide_emitters);
    let out = d.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    pathcuts::scene::mitsuba::export_mitsuba(&s, &out.join("e.xml"), &Default::default()).unwrap();
    let back = load_mitsuba(&out.join("e.xml"), &MitsubaOptions::default())
        .unwrap()
        .scene;
    assert!(back.render.hide_emitters);
}

#[test]
fn a_sphere_emitters_penumbra_matches_the_light_tracer() {
    // The sphere emitter (radius 0.2 at height 1) over an occluder, a
    // diffuse square of side 0.3 at height 0.5: the floor's shadow has a
    // penumbra as wide as the umbra (a point at the centre would cast a
    // hard one). The render's direct light against the light tracer, which
    // samples the sphere exactly, over the shadow.
    let occluder = r#"<shape type="rectangle">
    <transform name="to_world"><scale value="0.15"/><rotate x="1" angle="-90"/><translate y="0.5"/></transform>
    <ref id="white"/>
  </shape>"#;
    let (_d, mut s) = scene(&format!("{SPHERE}\n{occluder}"));
    s.camera = pathcuts::scene::Camera::look_at(
        Vec3::new(0.0, 0.45, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::z(),
        120.0,
        pathcuts::scene::FovAxis::X,
        24,
        24,
    )
    .unwrap();
    let world = World::new(&s);
    let o = RenderOptions {
        spp: 16,
        ..RenderOptions::default()
    };
    let (det, _) = render::render(&world, &o, &|_| {});
    let ro = ReferenceOptions {
        photons: 1 << 24,
        seed: 9,
        ..ReferenceOptions::default()
    };
    let (r, rs) = light_trace_halves(&world, &ro, &|_| {});
    let noise = rs.noise.unwrap();
    let m = compare(&det, &r, 0.0).unwrap();
    eprintln!(
        "penumbra: relmse {:.3e}, noise {noise:.3e}, bias {:+.3}%",
        m.relmse,
        100.0 * m.bias
    );
    // The umbra's centre is dark, the penumbra between dark and lit.
    let (centre, edge) = (det.get(12, 12).0[0], det.get(12, 3).0[0]);
    assert!(centre < 0.05 * edge, "centre {centre}, edge {edge}");
    assert!(m.bias.abs() < 0.01, "bias {}", m.bias);
    assert!(m.relmse < 3.0 * noise + 1e-4, "relmse {}", m.relmse);
}

/// The rays that integrate a pixel together (`direct_edges` under a
/// budget) share an area light's samples (`emitters::Share`): whether
/// there are fewer rays than samples, as many, or more, their mean is the
/// whole set's estimate to rounding, each ray's alone differs from it, and
/// the whole set agrees with Lambert's formula.
#[test]
fn a_pixels_rays_sharing_an_area_lights_samples_take_the_whole_set() {
    use pathcuts::render::emitters::{Share, irradiance};
    let (_d, s) = scene(RECTANGLE);
    let world = World::new(&s);
    let Light::Area(a) = &s.lights[0] else {
        panic!("not an area light")
    };
    assert_eq!(a.points.len(), 64);
    let x = Vec3::new(0.4, 0.0, 0.1);
    let dp = common::diffuse_point(&world, x + Vec3::y(), x, 1);
    let stream = (0x1234_5678, 0x9abc);
    let share =
        |ray: u32, rays: u32| irradiance(&world, a, &dp, Some(Share { stream, ray, rays })).0[0];
    let whole = share(0, 1);
    let poly = RECTANGLE_CORNERS;
    let want = lambert(x, Vec3::y(), &poly, 10.0);
    assert!(
        (whole / want - 1.0).abs() < 0.01,
        "{whole} vs Lambert {want}"
    );
    for rays in [16, 64, 256] {
        let each: Vec<Float> = (0..rays).map(|r| share(r, rays)).collect();
        let mean = each.iter().sum::<Float>() / rays as Float;
        assert!(
            (mean / whole - 1.0).abs() < 1e-12,
            "{rays} rays: {mean} vs {whole}"
        );
        assert!(
            each.iter().any(|e| (e / whole - 1.0).abs() > 1e-3),
            "{rays} rays: every ray took the whole set"
        );
    }
}
