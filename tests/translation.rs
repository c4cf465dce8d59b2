//! The light tracer's image (every light path, the project's unbiased
//! check) does not depend on where the scene sits. A ray leaving a
//! surface starts off it by a distance that scales with the scene's size,
//! not with the point's distance from the origin, so that the light
//! passing a few hundredths past an occluder's edge is the same wherever
//! the scene is. (Mitsuba 3 starts a ray `(1 + max |p|) 8.9e-5` off its
//! surface, in single precision: its image of the shipped plates, whose
//! glass lies 0.017 above the next plate, loses 1% to 2% of the light in
//! the bands past the plates' edges, and 4% to 9% with the scene moved
//! 20 units; BENCHMARKS.md, "The shipped scenes".)

mod common;

use pathcuts::math::Vec3;
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace};
use pathcuts::render::{Film, World};
use pathcuts::scene::{Light, Scene};

fn moved(scene: &Scene, by: Vec3) -> Scene {
    let mut s = scene.clone();
    for t in &mut s.triangles {
        for p in &mut t.p {
            *p += by;
        }
    }
    for l in &mut s.lights {
        match l {
            Light::Point(p) => p.position += by,
            _ => panic!("the plates are lit by a point light"),
        }
    }
    s.camera.origin += by;
    s
}

fn traced(scene: &Scene, seed: u64) -> Film {
    let world = World::new(scene);
    let options = ReferenceOptions {
        photons: 1 << 20,
        seed,
        ..ReferenceOptions::default()
    };
    light_trace(&world, &options, &|_| {}).0
}

/// The light tracer's image of the plates (every light path to its depth)
/// moved 20 units along x and z: the same photons (one seed) land within
/// a hundredth of the noise between two seeds.
#[test]
fn the_image_does_not_depend_on_where_the_scene_sits() {
    let (scene, _d) = common::coarse("plates", 8, 32);
    let here = traced(&scene, 1);
    let there = traced(&moved(&scene, Vec3::new(20.0, 0.0, -20.0)), 1);
    let noise = compare(&here, &traced(&scene, 2), 0.01).unwrap().relmse;
    let drift = compare(&there, &here, 0.01).unwrap().relmse;
    assert!(noise > 0.0, "two seeds gave the same image");
    assert!(
        drift < 0.01 * noise,
        "moved: relMSE {drift:e}, noise {noise:e}"
    );
}
