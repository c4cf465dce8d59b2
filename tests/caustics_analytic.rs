//! Caustic irradiance against closed forms, and the two geometric-term
//! methods against each other.
//!
//! Flat interfaces have closed forms. A point light at height `h` above a
//! flat interface `y = 0` between air and a medium of index `n`, a receiver
//! plane at depth `D` below it: a ray leaving the light at angle `theta_1`
//! from the vertical meets the interface at radius `h tan theta_1`, refracts
//! to `theta_2` (`sin theta_1 = n sin theta_2`) and lands at
//! `r = h tan theta_1 + D tan theta_2`. Emission solid angle
//! `d omega = sin theta_1 d theta_1 d phi` lands on area `dA = r dr d phi`, so
//!
//! `|d omega / d A| = sin theta_1 / (r dr/d theta_1)`,
//! `dr/d theta_1 = h / cos^2 theta_1 + D cos theta_1 / (n cos^3 theta_2)`
//!
//! (using `d theta_2 / d theta_1 = cos theta_1 / (n cos theta_2)`), and
//! `E = I (1 - F(theta_1)) |d omega / d A|`. A slab of thickness `t` adds a
//! second interface: `r = (h + D) tan theta_1 + t tan theta_2`,
//! `dr/d theta_1 = (h + D) / cos^2 theta_1 + t cos theta_1 / (n cos^3 theta_2)`,
//! `E = I T_1 T_2 |d omega / d A|`. A plane mirror is the image method:
//! `E = I cos theta_x / |x - y'|^2` with `y'` the light mirrored in the plane.

use pathcuts::contribution::{fresnel, geometric, implicit};
use pathcuts::math::{Float, Pcg32, Rgb, Vec3};
use pathcuts::render::camera_paths::DiffusePoint;
use pathcuts::render::caustics::{CausticSettings, CausticStats, Caustics, TupleFinder};
use pathcuts::render::world::{SurfaceHit, World};
use pathcuts::scene::{
    Camera, ChainType, FovAxis, Light, Material, Mesh, PointLight, RenderSettings, Scene, Triangle,
};
use pathcuts::solve::{self, Cost, Problem, SolveOptions, SolveStats, SpecularVertex};

/// A square `[-s, s]^2` in the plane `y`, facing `up` (+y) or down.
fn square(y: Float, s: Float, up: bool, material: u32, mesh: u32) -> [Triangle; 2] {
    let p = [
        Vec3::new(-s, y, -s),
        Vec3::new(s, y, -s),
        Vec3::new(s, y, s),
        Vec3::new(-s, y, s),
    ];
    let n = if up { Vec3::y() } else { -Vec3::y() };
    let tri = |a: usize, b: usize, c: usize| {
        let (a, b, c) = if up { (a, c, b) } else { (a, b, c) };
        Triangle {
            p: [p[a], p[b], p[c]],
            n: [n; 3],
            material,
            mesh,
        }
    };
    [tri(0, 1, 2), tri(0, 2, 3)]
}

fn scene(triangles: Vec<Triangle>, materials: Vec<Material>, light: Vec3) -> Scene {
    let names = (0..materials.len()).map(|i| format!("m{i}")).collect();
    Scene {
        meshes: vec![Mesh {
            name: "all".into(),
            material: 0,
            first_triangle: 0,
            triangle_count: triangles.len() as u32,
            dropped_degenerate: 0,
            computed_normals: false,
            texcoords: false,
        }],
        triangles,
        texcoords: Vec::new(),
        materials,
        material_names: names,
        lights: vec![Light::Point(PointLight::isotropic(light, Rgb::splat(1.0)))],
        camera: Camera::look_at(
            Vec3::new(0.0, 5.0, 5.0),
            Vec3::zeros(),
            Vec3::y(),
            40.0,
            FovAxis::X,
            8,
            8,
        )
        .unwrap(),
        render: RenderSettings::default(),
    }
}

/// The caustic irradiance (albedo 1, so radiance * pi) at `x` with normal `n`.
fn caustic_irradiance(scene: &Scene, chain: &str, x: Vec3, n: Vec3) -> Float {
    let world = World::new(scene);
    let settings = CausticSettings {
        chains: vec![chain.parse::<ChainType>().unwrap()],
        solve: SolveOptions::default(),
        tuples: TupleFinder::Brute,
    };
    let c = Caustics::new(&world, settings);
    let dp = DiffusePoint {
        hit: SurfaceHit {
            t: 1.0,
            p: x,
            ng: n,
            ns: n,
            tri: 0,
            u: 0.0,
            v: 0.0,
        },
        wo: n,
        ng: n,
        ns: n,
        albedo: Rgb::ONE,
        depth: 0,
        glossy: false,
    };
    let mut stats = CausticStats::default();
    c.radiance(&dp, &mut stats).0[0] * std::f64::consts::PI
}

/// Solves `r(theta_1) = r` for the flat-interface geometry by bisection.
fn theta_for(r: Float, f: impl Fn(Float) -> Float) -> Float {
    let (mut lo, mut hi) = (0.0, 1.5);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < r { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn flat_water_surface_t() {
    let (h, d, n) = (1.5, 0.8, 1.333);
    let mut tris = square(0.0, 50.0, true, 1, 0).to_vec();
    tris.extend(square(-d, 50.0, true, 0, 0));
    let s = scene(
        tris,
        vec![
            Material::diffuse(Rgb::ONE),
            Material::Dielectric {
                int_ior: n,
                ext_ior: 1.0,
                tint: [Rgb::ONE; 2],
            },
        ],
        Vec3::new(0.0, h, 0.0),
    );
    for r in [0.05, 0.4, 1.0, 2.5] {
        let x = Vec3::new(r * 0.6, -d, r * 0.8);
        let got = caustic_irradiance(&s, "T", x, Vec3::y());
        let radius = |t1: Float| {
            let t2 = (t1.sin() / n).asin();
            h * t1.tan() + d * t2.tan()
        };
        let t1 = theta_for(r, radius);
        let t2 = (t1.sin() / n).asin();
        let drdt = h / (t1.cos() * t1.cos()) + d * t1.cos() / (n * t2.cos().powi(3));
        let g = t1.sin() / (r * drdt);
        let want = (1.0 - fresnel::dielectric_reflectance(t1.cos(), n)) * g;
        assert!((got - want).abs() <= 1e-6 * want, "r {r}: {got} vs {want}");
    }
}

#[test]
fn flat_glass_slab_tt() {
    let (h, t, d, n) = (1.2, 0.3, 0.9, 1.5);
    let mut tris = square(0.0, 50.0, true, 1, 0).to_vec();
    tris.extend(square(-t, 50.0, false, 1, 0));
    tris.extend(square(-t - d, 50.0, true, 0, 0));
    let s = scene(
        tris,
        vec![
            Material::diffuse(Rgb::ONE),
            Material::Dielectric {
                int_ior: n,
                ext_ior: 1.0,
                tint: [Rgb::ONE; 2],
            },
        ],
        Vec3::new(0.0, h, 0.0),
    );
    for r in [0.1, 0.7, 2.0] {
        let x = Vec3::new(-r, -t - d, 0.0);
        let got = caustic_irradiance(&s, "TT", x, Vec3::y());
        let radius = |t1: Float| (h + d) * t1.tan() + t * (t1.sin() / n).asin().tan();
        let t1 = theta_for(r, radius);
        let t2 = (t1.sin() / n).asin();
        let drdt = (h + d) / (t1.cos() * t1.cos()) + t * t1.cos() / (n * t2.cos().powi(3));
        let g = t1.sin() / (r * drdt);
        let t_in = 1.0 - fresnel::dielectric_reflectance(t1.cos(), n);
        let t_out = 1.0 - fresnel::dielectric_reflectance(t2.cos(), 1.0 / n);
        let want = t_in * t_out * g;
        assert!((got - want).abs() <= 1e-6 * want, "r {r}: {got} vs {want}");
    }
}

#[test]
fn plane_mirror_r() {
    // Mirror y = 0 facing up, light above it, receiver: a ceiling at y = 2 facing down.
    let light = Vec3::new(0.3, 0.7, -0.2);
    let mut tris = square(0.0, 50.0, true, 1, 0).to_vec();
    tris.extend(square(2.0, 50.0, false, 0, 0));
    let s = scene(
        tris,
        vec![Material::diffuse(Rgb::ONE), Material::MIRROR],
        light,
    );
    let image = Vec3::new(light.x, -light.y, light.z);
    for x in [
        Vec3::new(0.0, 2.0, 0.0),
        Vec3::new(1.5, 2.0, -0.7),
        Vec3::new(-4.0, 2.0, 3.0),
    ] {
        let n = -Vec3::y();
        let got = caustic_irradiance(&s, "R", x, n);
        let d = x - image;
        let want = (-d.normalize()).dot(&n) / d.norm_squared();
        assert!((got - want).abs() <= 1e-9 * want, "{x:?}: {got} vs {want}");
    }
}

/// A uniform number in `[-a, a)`.
fn sym(rng: &mut Pcg32, a: Float) -> Float {
    a * (2.0 * rng.uniform() - 1.0)
}

/// A curved triangle near the plane `y = y0` (facing up), with perturbed normals.
fn curved(rng: &mut Pcg32, y0: Float, up: bool) -> SpecularVertex {
    let s = if up { 1.0 } else { -1.0 };
    let p = [
        Vec3::new(
            -0.6 + sym(rng, 0.1),
            y0 + sym(rng, 0.05),
            -0.5 + sym(rng, 0.1),
        ),
        Vec3::new(
            0.6 + sym(rng, 0.1),
            y0 + sym(rng, 0.05),
            -0.4 + sym(rng, 0.1),
        ),
        Vec3::new(sym(rng, 0.1), y0 + sym(rng, 0.05), 0.7 + sym(rng, 0.1)),
    ];
    let p = if up { [p[0], p[2], p[1]] } else { p };
    let n = [0, 1, 2].map(|_| Vec3::new(sym(rng, 0.25), s, sym(rng, 0.25)).normalize());
    SpecularVertex {
        kind: pathcuts::scene::Interaction::Refract,
        eta: 1.5,
        p,
        n,
    }
}

#[test]
fn geometric_term_methods_agree_on_curved_paths() {
    let mut rng = Pcg32::new(0x5EED_0001, 0);
    let mut checked = 0;
    for case in 0..400 {
        let k = 1 + case % 3;
        let mut vertices: Vec<SpecularVertex> = Vec::new();
        for i in 0..k {
            let mut v = curved(&mut rng, -0.4 * i as Float, i % 2 == 0);
            if case % 4 == 3 {
                v.kind = pathcuts::scene::Interaction::Reflect;
            }
            vertices.push(v);
        }
        // Reflections bounce back up: put the receiver on the light's side then.
        let reflect = case % 4 == 3;
        let start = Vec3::new(sym(&mut rng, 0.3), 1.5, sym(&mut rng, 0.3));
        let end_y = if reflect {
            1.2
        } else {
            -0.4 * k as Float - 1.0
        };
        let end = Vec3::new(sym(&mut rng, 0.4), end_y, sym(&mut rng, 0.4));
        let problem = Problem::new(start, end, vertices.clone());
        let mut stats = SolveStats::default();
        let options = SolveOptions {
            seed_grid: 3,
            ..SolveOptions::default()
        };
        for s in solve::solve(&problem, &options, &mut stats) {
            let nx = if reflect { -Vec3::y() } else { Vec3::y() };
            let a = geometric::by_tracing(start, &vertices, &s.points, end, nx).unwrap();
            for cost in [Cost::NormalizationFree, Cost::PathCuts] {
                let b = implicit::by_implicit_function(&problem, &s.uv, nx, cost).unwrap();
                assert!(
                    (a - b).abs() <= 1e-6 * a.abs(),
                    "case {case} k {k} {cost:?}: {a} vs {b}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 50, "only {checked} solved paths");
}
