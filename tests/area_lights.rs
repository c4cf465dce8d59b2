//! Area lights against closed forms and against the light tracer, which
//! samples the emitter exactly:
//! - the irradiance of a Mitsuba `rectangle` and `disk` emitter at on-axis,
//!   off-axis and grazing floor points matches Lambert's formula for the
//!   polygon within 1% at the default point count, and nothing lights what
//!   lies behind the one-sided emitter;
//! - the emitted flux is `pi L A`;
//! - the caustic of an area light (the ring's cardioid) matches the light
//!   tracer within its noise, by gather and by the light-side splat, and
//!   the splat's error falls to that noise as the points grow.

mod common;

use pathcuts::math::{Float, Rgb, Vec3};
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};
use pathcuts::scene::{AreaLight, ChainType, Light, Scene, Triangle};
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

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

/// The ring with its point light replaced by a 0.3 x 0.3 area emitter at
/// the same place facing the ring, of on-axis intensity `L A` equal to the
/// point light's.
fn ring_with_area_light() -> (Scene, tempfile::TempDir) {
    ring_with_area_light_of(16)
}

/// [`ring_with_area_light`] stood for by `m` points.
fn ring_with_area_light_of(m: u32) -> (Scene, tempfile::TempDir) {
    let (mut s, d) = common::ring(40);
    let c = s.lights[0].points()[0].position;
    let n = (-c).normalize();
    let u = n.cross(&Vec3::y()).normalize();
    let v = u.cross(&n);
    let h = 0.15;
    let corner = |a: Float, b: Float| c + u * (a * h) + v * (b * h);
    let (p00, p10, p11, p01) = (
        corner(-1.0, -1.0),
        corner(1.0, -1.0),
        corner(1.0, 1.0),
        corner(-1.0, 1.0),
    );
    let tri = |p: [Vec3; 3]| {
        let t = Triangle {
            p,
            n: [n; 3],
            material: 0,
            mesh: 0,
        };
        assert!((t.geometric_normal() - n).norm() < 1e-9, "winding");
        t
    };
    let tris = vec![tri([p00, p01, p11]), tri([p00, p11, p10])];
    let radiance = Rgb::splat(80.0 / (4.0 * h * h));
    s.lights = vec![Light::Area(AreaLight::new(
        "panel".into(),
        tris,
        radiance,
        m,
    ))];
    (s, d)
}

#[test]
fn an_area_lights_caustic_matches_the_light_tracer() {
    let (s, _d) = ring_with_area_light();
    let chains = vec!["R".parse::<ChainType>().unwrap()];
    let world = World::new(&s);
    let gather = RenderOptions {
        spp: 4,
        caustics: Some(CausticSettings {
            chains: chains.clone(),
            solve: SolveOptions::default(),
            // The render's default tuples: brute force over the ring's
            // triangles for each of the 16 light points took 140 s.
            tuples: TupleFinder::Photons(PhotonOptions::default()),
        }),
        direct_light: false,
        ..RenderOptions::default()
    };
    let splat = RenderOptions {
        spp: 1,
        splat: Some(SplatOptions::default()),
        path: render::camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        },
        ..gather.clone()
    };
    let ro = ReferenceOptions {
        photons: 1 << 23,
        seed: 11,
        chains: Some(chains.clone()),
        ..ReferenceOptions::default()
    };
    let (r, rs) = light_trace_halves(&world, &ro, &|_| {});
    let noise = rs.noise.unwrap();
    let max = r.pixels.iter().map(|p| p.luminance()).fold(0.0, f64::max);
    assert!(max > 0.0, "the reference has no caustic");
    // The splat integrates the cardioid's fold over each pixel and must sit
    // at the reference's noise; the gather point-samples the fold (relMSE
    // about 0.2 and a bias of about 1% with the point light too), so only
    // its total is held to the light tracer's: +3.7% with photon tuples,
    // +2.5% with brute-force tuples (from each triangle's centroid, they
    // miss paths near the triangles' edges that photons start beside).
    let mut sixteen = Float::NAN;
    for (name, o, tolerance) in [("gather", &gather, 0.05), ("splat", &splat, 0.005)] {
        let (det, _) = render::render(&world, o, &|_| {});
        assert!(det.is_valid());
        let m = compare(&det, &r, 0.01 * max).unwrap();
        eprintln!(
            "{name}: relmse {:.3e}, reference noise {noise:.3e}, bias {:+.3}% over {} px",
            m.relmse,
            100.0 * m.bias,
            m.pixels_above
        );
        assert!(m.pixels_above > 20, "{name}: caustic too small to judge");
        assert!(m.bias.abs() < tolerance, "{name}: bias {}", m.bias);
        if name == "splat" {
            sixteen = m.relmse;
            assert!(
                m.relmse <= 2.0 * noise + 1e-4,
                "{name}: relmse {} vs noise {noise}",
                m.relmse
            );
        }
    }
    // The splat with 1 and 4 points against the same reference (the tracer
    // samples the panel exactly, whatever the points): the error falls to
    // the reference's noise at 16 (the default, above, with the splat's 8
    // cells, [`SplatOptions::cells`]; at 4 it takes 2 cells, one per
    // triangle, and at 1 the point).
    let noise_error = rs.noise_error.unwrap();
    let mut errors = Vec::new();
    for m in [1, 4] {
        let (s, _d) = ring_with_area_light_of(m);
        let world = World::new(&s);
        let t = std::time::Instant::now();
        let (det, _) = render::render(&world, &splat, &|_| {});
        let m_ = compare(&det, &r, 0.01 * max).unwrap();
        eprintln!(
            "M = {m}: relmse {:.3e} (reference noise {noise:.3e} +- {noise_error:.1e}), bias {:+.3}%, {:.2} s",
            m_.relmse,
            100.0 * m_.bias,
            t.elapsed().as_secs_f64()
        );
        errors.push(m_.relmse);
    }
    errors.push(sixteen);
    assert!(errors[2] < errors[1] && errors[1] < errors[0], "{errors:?}");
    // At one count, 8, the splat's cells (each beam spread over the image
    // of the panel's eighth it stands for; the default above) and its
    // points (8 sharp cardioids side by side): both at the light tracer's
    // noise. (On this coarse ring, 40 segments whose triangles reach from
    // the floor to the rim, one kernel per root triangle, measured at its
    // centroid, is a coarse account of a shift that grows from nothing at
    // the floor: the cells read 5.9e-4 against the points' 3.9e-4, noise
    // 2.6e-4; BENCHMARKS.md has them on the field's finer meshes.)
    let (s8, _d) = ring_with_area_light_of(8);
    let world8 = World::new(&s8);
    let eight = |cells: u32| {
        let o = RenderOptions {
            splat: Some(SplatOptions {
                cells,
                ..SplatOptions::default()
            }),
            ..splat.clone()
        };
        let (det, _) = render::render(&world8, &o, &|_| {});
        compare(&det, &r, 0.01 * max).unwrap()
    };
    for (name, cells) in [("8 cells", 8), ("8 points", 0)] {
        let m = eight(cells);
        eprintln!(
            "{name}: relmse {:.3e}, bias {:+.3}%",
            m.relmse,
            100.0 * m.bias
        );
        assert!(
            m.relmse <= 2.0 * noise + 1e-4,
            "{name}: {} vs noise {noise}",
            m.relmse
        );
        assert!(m.bias.abs() < 0.005, "{name}: bias {}", m.bias);
    }
    // One point under 16 rotations ([`AreaLight::rotate_points`]): each
    // render is an unbiased estimate of the panel's caustic, so their mean
    // falls below the fixed 4-point set's error (it is a 16-point random
    // set), where a fixed point stays at its own error however often it is
    // rendered.
    let (s1, _d) = ring_with_area_light_of(1);
    let rounds = 16;
    let mut mean = render::film::Film::new(r.width, r.height);
    let mut moved = 0;
    let mut biases = Vec::new();
    for seed in 1..=rounds {
        let mut s = s1.clone();
        if let Light::Area(a) = &mut s.lights[0] {
            a.rotate_points(seed);
            moved += usize::from(a.points[0] != s1.lights[0].points()[0]);
        }
        let (det, _) = render::render(&World::new(&s), &splat, &|_| {});
        biases.push(compare(&det, &r, 0.01 * max).unwrap().bias);
        for (m, p) in mean.pixels.iter_mut().zip(&det.pixels) {
            *m += *p / rounds as Float;
        }
    }
    assert_eq!(moved, rounds as usize);
    let m = compare(&mean, &r, 0.01 * max).unwrap();
    // The bias's standard error from the rotations' spread (the pixels
    // above the threshold are the reference's, the same in every round, so
    // the mean's bias is the mean of the rounds').
    let b = biases.iter().sum::<Float>() / rounds as Float;
    let var = biases.iter().map(|x| (x - b).powi(2)).sum::<Float>() / (rounds - 1) as Float;
    let se = (var / rounds as Float).sqrt();
    eprintln!(
        "mean of {rounds} rotations of 1 point: relmse {:.3e}, bias {:+.3}% (SE {:.3}%)",
        m.relmse,
        100.0 * m.bias,
        100.0 * se
    );
    assert!(
        m.relmse < errors[1],
        "{} vs fixed 4 points {}",
        m.relmse,
        errors[1]
    );
    assert!((m.bias - b).abs() < 1e-9, "{} vs {b}", m.bias);
    assert!(m.bias.abs() < 3.0 * se + 0.002, "bias {} SE {se}", m.bias);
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

/// Under a budget a shading point gathers from `k` of an area light's `M`
/// points, weighted `M / k` (`caustics::points_drawn`): over a grid of
/// draws whose size `M / k` divides, the mean is the `M` points' gather to
/// rounding, at every floor point the camera sees inside the ring, and
/// one draw costs `k / M` of the solves.
#[test]
fn a_gather_of_some_points_averages_to_the_gather_of_all() {
    use pathcuts::render::camera_paths::{self, DiffusePoint, PathSettings};
    use pathcuts::render::caustics::{CausticStats, Caustics};
    let (s, _d) = ring_with_area_light();
    let world = World::new(&s);
    let settings = CausticSettings {
        chains: vec!["R".parse::<ChainType>().unwrap()],
        solve: SolveOptions::default(),
        tuples: TupleFinder::Photons(PhotonOptions {
            photons: 1 << 18,
            ..PhotonOptions::default()
        }),
    };
    let mut c = Caustics::new(&world, settings);
    let cam = &s.camera;
    let mut points: Vec<DiffusePoint> = Vec::new();
    for y in (0..cam.height).step_by(3) {
        for x in (0..cam.width).step_by(3) {
            let ray = cam.ray(x as Float + 0.5, y as Float + 0.5);
            let path = PathSettings {
                max_depth: 0,
                ..Default::default()
            };
            camera_paths::radiance(&world, &ray, &path, &mut |dp| {
                points.push(*dp);
                Rgb::ZERO
            });
        }
    }
    let (m, k) = (16, 4);
    let mut lit = 0;
    for dp in &points {
        c.set_points_per_gather(None);
        let mut all_stats = CausticStats::default();
        let all = c.radiance(dp, &mut all_stats).luminance();
        if all <= 0.0 {
            continue;
        }
        lit += 1;
        c.set_points_per_gather(Some(k));
        let n = 8 * m / k as usize;
        let mut mean = 0.0;
        let mut some_stats = CausticStats::default();
        for t in 0..n {
            let u = (t as Float + 0.5) / n as Float;
            mean += c.radiance_drawn(dp, u, &mut some_stats).luminance() / n as Float;
        }
        assert!(
            (mean - all).abs() <= 1e-9 * all,
            "at {:?}: the draws' mean {mean} against all points' {all}",
            dp.hit.p
        );
        assert_eq!(
            some_stats.shading_points, n as u64,
            "one shading point per draw"
        );
        assert_eq!(
            (all_stats.light_points, some_stats.light_points),
            (m as u64, (n * k as usize) as u64),
            "the light points gathered"
        );
        assert_eq!(
            all_stats.admitted() * (k as u64) * n as u64,
            some_stats.admitted() * m as u64,
            "each draw solves the tuples of k of the M points"
        );
    }
    assert!(lit >= 20, "only {lit} of {} floor points lit", points.len());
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
