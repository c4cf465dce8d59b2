//! The environment (Mitsuba's `constant` and `envmap` emitters) against
//! closed forms:
//! - a diffuse floor under a constant sky of radiance `L` is `rho L`, and
//!   the sky seen directly is `L`;
//! - under a square roof the floor's irradiance is `pi L` less `L` times
//!   the roof's projected solid angle (Lambert's formula);
//! - a latitude-longitude map is looked up at Mitsuba's coordinates: the
//!   camera looking at a texel's place (Mitsuba 3's `envmap`: column `i`
//!   at `u = (i + 1/2) / w`, row `j` at `v = j / (h - 1)`) sees that texel,
//!   also after the emitter's rotation and after an export and back;
//! - a small sun in a map is sampled by its radiance (the floor's
//!   irradiance against a quadrature of the map).

mod common;

use pathcuts::math::{Float, Rgb, Vec3};
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::Scene;
use pathcuts::scene::light::projected_solid_angle;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};

/// A scene of `body` (Mitsuba 3 XML) with a 9 x 9 camera at `origin`
/// looking at `target`, loaded from a temporary folder (kept alive).
fn load(body: &str, origin: Vec3, target: Vec3, dir: &tempfile::TempDir) -> Scene {
    let up = if (target - origin).normalize().y.abs() > 0.9 {
        "0, 0, 1"
    } else {
        "0, 1, 0"
    };
    let xml = format!(
        r#"<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="30"/>
    <transform name="to_world"><lookat origin="{}, {}, {}" target="{}, {}, {}" up="{up}"/></transform>
    <film type="hdrfilm"><integer name="width" value="9"/><integer name="height" value="9"/></film>
  </sensor>
  {body}
</scene>"#,
        origin.x, origin.y, origin.z, target.x, target.y, target.z
    );
    let p = dir.path().join("s.xml");
    std::fs::write(&p, xml).unwrap();
    load_mitsuba(&p, &MitsubaOptions::default()).unwrap().scene
}

const FLOOR: &str = r#"<shape type="rectangle">
    <transform name="to_world"><scale value="50"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0.5, 0.25, 0.8"/></bsdf>
  </shape>"#;

fn centre(scene: &Scene) -> Rgb {
    let world = World::new(scene);
    render::render(&world, &RenderOptions::default(), &|_| {})
        .0
        .get(4, 4)
}

#[test]
fn a_floor_under_a_constant_sky_is_its_albedo_times_the_sky() {
    let d = tempfile::tempdir().unwrap();
    let sky = r#"<emitter type="constant"><rgb name="radiance" value="2, 3, 4"/></emitter>"#;
    let s = load(
        &format!("{FLOOR}\n{sky}"),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        &d,
    );
    // Every cosine-weighted direction of the open hemisphere sees L: the
    // estimate is exact.
    let got = centre(&s);
    let want = Rgb::new(0.5 * 2.0, 0.25 * 3.0, 0.8 * 4.0);
    for c in 0..3 {
        assert!(
            (got.0[c] / want.0[c] - 1.0).abs() < 1e-12,
            "{got:?} vs {want:?}"
        );
    }
    // Looking up, the camera sees the sky itself.
    let up = load(
        &format!("{FLOOR}\n{sky}"),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 2.0, 0.0),
        &d,
    );
    assert_eq!(centre(&up), Rgb::new(2.0, 3.0, 4.0));
}

#[test]
fn a_roof_shades_the_floor_by_its_projected_solid_angle() {
    // A square roof of half-side 0.5 at height 1 over the floor: at a
    // floor point x, E = pi L - L PSA(roof), by Lambert's formula. The
    // mean of 64 estimates (each a rotation of the 64 directions) within
    // 1%.
    let d = tempfile::tempdir().unwrap();
    let roof = r#"<shape type="rectangle">
    <transform name="to_world"><scale value="0.5"/><rotate x="1" angle="90"/><translate y="1"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf>
  </shape>
  <emitter type="constant"><rgb name="radiance" value="1"/></emitter>"#;
    let s = load(
        &format!("{FLOOR}\n{roof}"),
        Vec3::new(0.0, 0.5, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        &d,
    );
    let world = World::new(&s);
    let corners = [
        Vec3::new(-0.5, 1.0, -0.5),
        Vec3::new(0.5, 1.0, -0.5),
        Vec3::new(0.5, 1.0, 0.5),
        Vec3::new(-0.5, 1.0, 0.5),
    ];
    for x in [0.0, 0.4, 1.5] {
        let p = Vec3::new(x, 0.0, 0.1);
        let psa = projected_solid_angle(p, Vec3::y(), &[corners[0], corners[1], corners[2]])
            + projected_solid_angle(p, Vec3::y(), &[corners[0], corners[2], corners[3]]);
        let want = std::f64::consts::PI - psa;
        let mut sum = 0.0;
        for k in 0..64 {
            let from = Vec3::new(x + 1e-3 * k as Float, 0.5, 0.3);
            sum += common::direct_irradiance(&world, from, p);
        }
        let got = sum / 64.0;
        eprintln!("roof: x = {x}: E {got:.6} vs {want:.6}");
        assert!((got / want - 1.0).abs() < 0.01, "x = {x}: {got} vs {want}");
    }
}

/// A 4 x 3 linear EXR whose texel `(i, j)` is `(i + 1, j + 1, 2)`.
fn texels(path: &std::path::Path) {
    exr::prelude::write_rgb_file(path, 4, 3, |x, y| (x as f32 + 1.0, y as f32 + 1.0, 2.0)).unwrap();
}

/// Mitsuba's direction (in the emitter's frame) of the map's `(u, v)`.
fn direction(u: Float, v: Float) -> Vec3 {
    let (phi, theta) = (std::f64::consts::TAU * u, std::f64::consts::PI * v);
    Vec3::new(
        theta.sin() * phi.sin(),
        theta.cos(),
        -theta.sin() * phi.cos(),
    )
}

#[test]
fn an_envmap_is_seen_at_mitsubas_coordinates_also_after_export() {
    let d = tempfile::tempdir().unwrap();
    texels(&d.path().join("sky.exr"));
    for (rotation, turn) in [
        ("", None),
        (
            r#"<transform name="to_world"><rotate y="1" angle="90"/></transform>"#,
            Some(()),
        ),
    ] {
        let env = format!(
            r#"<emitter type="envmap"><string name="filename" value="sky.exr"/><float name="scale" value="0.5"/>{rotation}</emitter>"#
        );
        // Mitsuba's texel (i, j) at u = (i + 1/2) / w, v = j / (h - 1):
        // the middle row is the horizon, the others the poles.
        for i in 0..4 {
            for j in 0..3 {
                let mut dir = direction((i as Float + 0.5) / 4.0, j as Float / 2.0);
                if j != 1 {
                    // (At a pole every column meets: the row's texels
                    // blended as Mitsuba blends them, not one texel.)
                    continue;
                }
                if turn.is_some() {
                    // A right-handed turn by 90 degrees about y: x -> -z.
                    dir = Vec3::new(dir.z, dir.y, -dir.x);
                }
                let s = load(&env, Vec3::zeros(), dir, &d);
                let want = Rgb::new(0.5 * (i as Float + 1.0), 0.5 * (j as Float + 1.0), 1.0);
                let got = centre(&s);
                assert!(
                    (0..3).all(|c| (got.0[c] - want.0[c]).abs() < 1e-9),
                    "texel ({i}, {j}), turned {}: {got:?} vs {want:?}",
                    turn.is_some()
                );
                if i == 1 {
                    let out = d.path().join(format!("out{}", turn.is_some()));
                    std::fs::create_dir_all(&out).unwrap();
                    pathcuts::scene::mitsuba::export_mitsuba(
                        &s,
                        &out.join("e.xml"),
                        &Default::default(),
                    )
                    .unwrap();
                    let back = load_mitsuba(&out.join("e.xml"), &MitsubaOptions::default())
                        .unwrap()
                        .scene;
                    assert_eq!(centre(&back), got, "after the export");
                }
            }
        }
    }
}

#[test]
fn a_suns_light_is_sampled_by_its_radiance() {
    // A 32 x 16 map: a dim sky of 0.1 and a one-texel sun of 2000 (its
    // bilinear footprint 2 x 2 texels, 40 degrees from the zenith). The
    // floor's irradiance, E = int L(w) cos(theta) dw over the upper
    // hemisphere, by a fine quadrature of the map's own lookups against the
    // direct light's estimates at 64 points: their mean within 1%, each
    // within 10% (cosine-weighted directions would meet the sun about once
    // in two estimates).
    let d = tempfile::tempdir().unwrap();
    let (w, h) = (32usize, 16usize);
    let sun = (5usize, 3usize);
    exr::prelude::write_rgb_file(d.path().join("sun.exr"), w, h, |x, y| {
        if (x, y) == sun {
            (2000.0, 1800.0, 1500.0)
        } else {
            (0.1, 0.1, 0.1)
        }
    })
    .unwrap();
    let env = r#"<emitter type="envmap"><string name="filename" value="sun.exr"/></emitter>"#;
    let s = load(
        &format!("{FLOOR}\n{env}"),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 0.0),
        &d,
    );
    let Some(pathcuts::scene::Light::Environment(e)) = s.lights.first() else {
        panic!("no environment")
    };
    // The quadrature: 2048 x 1024 cells of the map's square, each
    // 2 pi^2 sin(theta) du dv of solid angle.
    let (n, m) = (2048, 1024);
    let mut want = 0.0;
    for j in 0..m {
        let v = (j as Float + 0.5) / m as Float;
        for i in 0..n {
            let u = (i as Float + 0.5) / n as Float;
            let dir = e.direction([u, v]);
            if dir.y > 0.0 {
                let sin = (std::f64::consts::PI * v).sin();
                want += e.radiance(dir).0[0] * dir.y * 2.0 * std::f64::consts::PI.powi(2) * sin
                    / (n * m) as Float;
            }
        }
    }
    let world = World::new(&s);
    let mut got = Vec::new();
    for k in 0..64 {
        let p = Vec3::new(0.01 * k as Float, 0.0, 0.0);
        let from = p + Vec3::new(0.0, 0.5, 0.3);
        got.push(common::direct_irradiance(&world, from, p));
    }
    let mean = got.iter().sum::<Float>() / got.len() as Float;
    eprintln!("sun: E {mean:.4} vs quadrature {want:.4}");
    assert!((mean / want - 1.0).abs() < 0.01, "{mean} vs {want}");
    for g in &got {
        assert!((g / want - 1.0).abs() < 0.1, "one estimate {g} vs {want}");
    }
}
