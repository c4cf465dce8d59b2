//! The deterministic caustic against the unbiased light tracer restricted
//! to the same chain, on coarse versions of the shipped scenes: the relMSE
//! is within twice the reference's own noise and the relative bias over the
//! caustic is below 1%.
//!
//! The reference is the mean of two independent halves `A` and `B`; its
//! noise (relMSE against the truth) is estimated as `relMSE(A, B) / 4`,
//! since `A - B` has twice the variance of each half and the mean of the
//! halves half of it.

mod common;

use pathcuts::render::adaptive::Adaptive;
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace, light_trace_halves};
use pathcuts::render::{self, Film, RenderOptions, World};
use pathcuts::scene::{self, Scene};

fn deterministic(scene: &Scene, spp: u32, adaptive: Option<Adaptive>) -> Film {
    let world = World::new(scene);
    let options = RenderOptions {
        spp,
        adaptive,
        ..common::caustics_only(scene, 1 << 20)
    };
    render::render(&world, &options, &|_| {}).0
}

fn reference_options(scene: &Scene, photons: u64, seed: u64) -> ReferenceOptions {
    ReferenceOptions {
        photons,
        seed,
        chains: Some(scene.render.chains.clone()),
        ..ReferenceOptions::default()
    }
}

/// The mean of two independent halves of `photons` and its noise estimate.
fn reference(scene: &Scene, photons: u64, seed: u64) -> (Film, f64) {
    let world = World::new(scene);
    let (film, stats) =
        light_trace_halves(&world, &reference_options(scene, photons, seed), &|_| {});
    (film, stats.noise.unwrap())
}

fn check(name: &str, scene: &Scene, spp: u32, adaptive: Option<Adaptive>, photons: u64) {
    let det = deterministic(scene, spp, adaptive);
    assert!(det.is_valid(), "{name}: invalid pixel");
    let (r, noise) = reference(scene, 2 * photons, 11);
    let max = r.pixels.iter().map(|p| p.luminance()).fold(0.0, f64::max);
    assert!(max > 0.0, "{name}: the reference has no caustic");
    let threshold = 0.01 * max;
    let m = compare(&det, &r, threshold).unwrap();
    eprintln!(
        "{name}: relmse {:.3e}, reference noise {:.3e}, bias {:+.3}% over {} px",
        m.relmse,
        noise,
        100.0 * m.bias,
        m.pixels_above
    );
    assert!(m.pixels_above > 20, "{name}: caustic too small to judge");
    assert!(
        m.relmse <= 2.0 * noise,
        "{name}: relmse {} > 2 x noise {}",
        m.relmse,
        noise
    );
    assert!(m.bias.abs() < 0.01, "{name}: bias {}", m.bias);
}

#[test]
fn ring_matches_light_tracer() {
    let (s, _d) = common::coarse("ring", 48, 32);
    // The ring's caustic has folds, where the irradiance is singular and a
    // fixed pattern aliases: it took 512 spp (at 256 spp one fold sample
    // alone carried relMSE 1e-4, against a reference of 2^25 photons).
    // Adaptive refinement from 1 spp takes about 24 samples per pixel.
    check("ring", &s, 1, Some(Adaptive::default()), 1 << 21);
}

#[test]
fn pool_matches_light_tracer_from_under_water() {
    // The light tracer cannot see the floor through the water surface, so
    // the camera goes under water, where it sees the floor directly.
    let (mut s, _d) = common::coarse("pool", 6, 32);
    let c = &s.camera;
    s.camera = scene::Camera::look_at(
        pathcuts::math::Vec3::new(0.0, 0.8, 1.8),
        pathcuts::math::Vec3::new(0.0, 0.0, 0.0),
        pathcuts::math::Vec3::y(),
        60.0,
        c.fov_axis,
        c.width,
        c.height,
    )
    .unwrap();
    check("pool", &s, 256, None, 1 << 21);
}

#[test]
fn slab_matches_light_tracer() {
    let (s, _d) = common::coarse("slab", 4, 32);
    check("slab", &s, 256, None, 1 << 21);
}

#[test]
fn sphere_matches_light_tracer() {
    let (s, _d) = common::coarse("sphere", 16, 48);
    check("sphere", &s, 256, None, 1 << 21);
}

/// The halves' noise estimate predicts the mean's actual relMSE against an
/// independent reference of 16x the photons (whose own noise, 1/16 of it,
/// adds to the expectation).
#[test]
fn halves_noise_predicts_the_error() {
    let (s, _d) = common::coarse("ring", 48, 16);
    let (mean, noise) = reference(&s, 1 << 19, 3);
    let world = World::new(&s);
    let big = light_trace(&world, &reference_options(&s, 1 << 23, 4), &|_| {}).0;
    let actual = compare(&mean, &big, 0.0).unwrap().relmse;
    let expected = noise * (1.0 + 1.0 / 16.0);
    eprintln!("ring 16x16: relMSE {actual:.3e}, predicted {expected:.3e}");
    assert!(
        (0.7..1.4).contains(&(actual / expected)),
        "relMSE {actual} against predicted {expected}"
    );
}

/// The noise estimate's standard error describes how two independent
/// estimates of the same photon count differ.
#[test]
fn noise_error_bounds_the_spread_of_noise_estimates() {
    let (s, _d) = common::coarse("ring", 48, 16);
    let world = World::new(&s);
    let est = |seed| {
        let st = light_trace_halves(&world, &reference_options(&s, 1 << 18, seed), &|_| {}).1;
        (st.noise.unwrap(), st.noise_error.unwrap())
    };
    let ((n1, e1), (n2, e2)) = (est(21), est(22));
    eprintln!("noise {n1:.3e} +- {e1:.1e}, {n2:.3e} +- {e2:.1e}");
    assert!(e1 > 0.0 && e1 < 0.5 * n1 && e2 > 0.0 && e2 < 0.5 * n2);
    assert!(
        (n1 - n2).abs() < 4.0 * (e1 * e1 + e2 * e2).sqrt(),
        "{n1} vs {n2} (errors {e1}, {e2})"
    );
}

/// Direct light: the deterministic term against photons splatted with no
/// specular interaction (the empty chain, `reference --chains .. --direct`),
/// which must then be emitted over the whole sphere.
#[test]
fn direct_light_matches_the_light_tracer() {
    let (s, _d) = common::coarse("ring", 48, 32);
    let world = World::new(&s);
    let options = RenderOptions {
        spp: 64,
        caustics: None,
        direct_light: true,
        path: render::camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        },
        ..RenderOptions::default()
    };
    let det = render::render(&world, &options, &|_| {}).0;
    let mut o = reference_options(&s, 1 << 21, 5);
    o.chains = Some(vec![scene::ChainType(Vec::new())]);
    let (r, stats) = light_trace_halves(&world, &o, &|_| {});
    let noise = stats.noise.unwrap();
    let m = compare(&det, &r, 0.01).unwrap();
    eprintln!(
        "ring direct: relmse {:.3e}, noise {noise:.3e}, bias {:+.3}%",
        m.relmse,
        100.0 * m.bias
    );
    assert!(m.pixels_above > 500, "the floor is lit");
    assert!(m.relmse <= 2.0 * noise, "relmse {} > 2 x {noise}", m.relmse);
    assert!(m.bias.abs() < 0.01, "bias {}", m.bias);
}
