//! Scenes like the field's, for racing renderers on scenes no constant was
//! tuned on: a wavy glass slab, a glass ball, a water surface with the
//! floor seen directly from under it, and a metal ring, each at a triangle
//! count and from a seed of the caller's choosing.
//!
//! The scene files name no chains: they render every chain up to six
//! specular vertices (`max_depth = 6`, Mitsuba's `max_depth` 8 once
//! exported), the way a scene from elsewhere does. The seed draws the
//! waves, the light's position and the camera's, so that scenes kept for
//! tuning and scenes reported on differ in more than their size.

use crate::error::{Error, Result};
use crate::math::{Float, Pcg32, Vec3};

use super::mesh::{Waves, annulus, cylinder, heightfield, sphere};
use super::scenes::{
    FLOOR, GLASS, GOLD, GeneratedScene, TILES, WATER, assemble, floor, head, symmetric, wavy_slab,
};

/// Names accepted by [`field`].
pub const FIELD_NAMES: &[&str] = &["wavy-slab", "glass-ball", "water", "metal-ring"];

/// The default triangle count of each field scene (the smallest size the
/// race uses).
fn default_triangles(name: &str) -> u64 {
    match name {
        "wavy-slab" => 10_000,
        "glass-ball" => 1_000,
        "water" => 4_000,
        _ => 2_000,
    }
}

/// Makes field scene `name` with about `triangles` triangles from `seed`.
pub fn field(name: &str, triangles: Option<u64>, seed: u64) -> Result<GeneratedScene> {
    if !FIELD_NAMES.contains(&name) {
        return Err(Error::Invalid(format!(
            "unknown field scene '{name}': expected one of {}",
            FIELD_NAMES.join(", ")
        )));
    }
    let t = triangles.unwrap_or_else(|| default_triangles(name));
    if !(16..=4_000_000).contains(&t) {
        return Err(Error::Invalid(format!(
            "--triangles {t} is outside 16..=4000000"
        )));
    }
    let mut rng = Pcg32::new(seed, 0x5eed);
    Ok(match name {
        "wavy-slab" => slab(t, seed, &mut rng),
        "glass-ball" => ball(t, seed, &mut rng),
        "water" => water(t, seed, &mut rng),
        _ => ring(t, seed, &mut rng),
    })
}

/// `k` sine waves of amplitudes about `a` and wavenumbers up to `kmax`.
fn waves(rng: &mut Pcg32, k: usize, a: Float, kmax: Float) -> Waves {
    Waves(
        (0..k)
            .map(|i| {
                let amp = a * (0.5 + rng.uniform()) / (1.0 + i as Float);
                let ang = std::f64::consts::TAU * rng.uniform();
                let kk = kmax * (0.3 + 0.7 * rng.uniform());
                [
                    amp,
                    kk * ang.cos(),
                    kk * ang.sin(),
                    std::f64::consts::TAU * rng.uniform(),
                ]
            })
            .collect(),
    )
}

/// A point near `p`, each coordinate moved by up to `a`.
fn jitter(rng: &mut Pcg32, p: Vec3, a: Float) -> Vec3 {
    p + Vec3::new(symmetric(rng, a), symmetric(rng, a), symmetric(rng, a))
}

fn name_of(base: &str, triangles: u64, seed: u64) -> String {
    format!("{base}-{triangles}-s{seed}")
}

fn slab(t: u64, seed: u64, rng: &mut Pcg32) -> GeneratedScene {
    // The top has 2 n^2 triangles, the bottom n^2 / 8 and the walls 8 n.
    let n = ((t as Float / 2.13).sqrt().round() as u32).max(2);
    let w = waves(rng, 4, 0.03, 12.0);
    let name = name_of("wavy-slab", t, seed);
    let toml = head(
        &name,
        "a glass slab with a wavy top over a diffuse floor, lit from the side",
        jitter(rng, Vec3::new(0.0, 3.4, 4.4), 0.3),
        Vec3::new(0.6, 0.2, -0.4),
        45.0,
        None,
        jitter(rng, Vec3::new(-2.2, 4.0, 1.2), 0.3),
        60.0,
    );
    let meshes = vec![
        ("floor.obj", "floor", floor(5.0)),
        ("slab.obj", "glass", wavy_slab(n, &w)),
    ];
    assemble(&name, n, toml, &[FLOOR, GLASS], meshes, Vec::new())
}

fn ball(t: u64, seed: u64, rng: &mut Pcg32) -> GeneratedScene {
    // A UV sphere of n segments has about n^2 triangles.
    let n = ((t as Float).sqrt().round() as u32).max(4);
    let name = name_of("glass-ball", t, seed);
    let r = 0.5 + symmetric(rng, 0.05);
    let toml = head(
        &name,
        "a glass ball over a diffuse floor, its caustic beside its shadow",
        jitter(rng, Vec3::new(-2.6, 2.6, 2.8), 0.2),
        Vec3::new(0.3, 0.2, 0.2),
        42.0,
        None,
        jitter(rng, Vec3::new(-1.6, 3.4, -1.0), 0.3),
        30.0,
    );
    let meshes = vec![
        ("floor.obj", "floor", floor(4.0)),
        ("ball.obj", "glass", sphere(Vec3::new(0.0, 1.0, 0.0), r, n)),
    ];
    assemble(&name, n, toml, &[FLOOR, GLASS], meshes, Vec::new())
}

fn water(t: u64, seed: u64, rng: &mut Pcg32) -> GeneratedScene {
    let n = ((t as Float / 2.0).sqrt().round() as u32).max(2);
    let w = waves(rng, 5, 0.035, 6.0);
    let name = name_of("water", t, seed);
    // The camera is under the surface and sees the floor directly.
    let toml = head(
        &name,
        "a water surface over a floor, seen from under it",
        jitter(rng, Vec3::new(0.0, 0.75, 2.4), 0.1),
        Vec3::new(0.0, 0.0, -0.3),
        60.0,
        None,
        jitter(rng, Vec3::new(0.5, 5.0, -0.6), 0.4),
        60.0,
    );
    let meshes = vec![
        ("floor.obj", "tiles", floor(3.0)),
        (
            "water.obj",
            "water",
            heightfield(n, (-3.0, 3.0), (-3.0, 3.0), 1.0, &w),
        ),
    ];
    assemble(&name, n, toml, &[TILES, WATER], meshes, Vec::new())
}

fn ring(t: u64, seed: u64, rng: &mut Pcg32) -> GeneratedScene {
    // Inner and outer walls of n quads each and a top annulus: 6 n triangles.
    let n = ((t / 6) as u32).max(3);
    let name = name_of("metal-ring", t, seed);
    let (r0, h) = (1.0 + symmetric(rng, 0.1), 0.5 + symmetric(rng, 0.1));
    let r1 = r0 * 1.06;
    let mut m = cylinder(r0, 0.0, h, n, true);
    m.append(&cylinder(r1, 0.0, h, n, false));
    m.append(&annulus(r0, r1, h, n));
    let toml = head(
        &name,
        "a gold ring on a diffuse floor: reflections of every order inside it",
        jitter(rng, Vec3::new(0.0, 4.2, 2.2), 0.2),
        Vec3::new(0.0, 0.0, 0.0),
        40.0,
        None,
        jitter(rng, Vec3::new(4.0, 1.6, 0.0), 0.3),
        80.0,
    );
    let meshes = vec![("floor.obj", "floor", floor(3.0)), ("ring.obj", "gold", m)];
    assemble(&name, n, toml, &[FLOOR, GOLD], meshes, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The triangle counts are near the asked ones, the seed changes the
    /// scene, and the same seed gives the same scene.
    #[test]
    fn sizes_and_seeds() {
        for (name, t) in [
            ("wavy-slab", 10_000u64),
            ("glass-ball", 5_000),
            ("water", 4_000),
            ("metal-ring", 2_000),
        ] {
            let a = field(name, Some(t), 1).unwrap();
            let got: usize = a
                .meshes
                .iter()
                .filter(|(f, _)| f != "floor.obj")
                .map(|(_, m)| m.triangle_count())
                .sum();
            let ratio = got as Float / t as Float;
            assert!((0.85..1.2).contains(&ratio), "{name}: {got} for {t}");
            let b = field(name, Some(t), 2).unwrap();
            assert_ne!(a.toml, b.toml, "{name}: the seed changes nothing");
            assert_eq!(a.toml, field(name, Some(t), 1).unwrap().toml);
            assert!(!a.toml.contains("chains"), "{name} names its chains");
        }
        assert!(field("nope", None, 1).is_err());
        assert!(field("water", Some(3), 1).is_err());
    }
}
