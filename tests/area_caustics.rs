//! The caustics of area lights against the light tracer, which samples
//! the emitter exactly: the ring's cardioid under a rectangle emitter, by
//! gather and by the light-side splat (points and cells), whose error
//! falls to the tracer's noise as the points grow; a gather of some of
//! the points averages to the gather of all.

mod common;

use pathcuts::math::{Float, Rgb, Vec3};
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, RenderOptions, World};
use pathcuts::scene::{AreaLight, ChainType, Light, Scene, Triangle};
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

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
