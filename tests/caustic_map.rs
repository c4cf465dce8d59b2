//! The caustic photon map against a closed form: a point light of
//! intensity `I` under a mirror ceiling lights a white floor through the
//! mirror as its image would, `E(x) = I h / d^3` with `h` the image's
//! height over the floor and `d` its distance to `x`; the map's radiance
//! at floor points is `E / pi` (albedo 1), within the density estimate's
//! noise. Photons that need more specular vertices than a path has left
//! do not count.

use pathcuts::math::{Float, Rgb, Vec3};
use pathcuts::render::World;
use pathcuts::render::camera_paths::DiffusePoint;
use pathcuts::render::caustic_map::CausticMap;
use pathcuts::scene::Scene;

mod common;

/// A white floor at y = 0, a one-sided mirror at y = 2 facing down, and a
/// point light of intensity 10 at y = 1: its image lies at y = 3.
fn scene() -> (tempfile::TempDir, Scene) {
    let xml = r#"<scene version="3.0.0">
  <sensor type="perspective">
    <float name="fov" value="60"/>
    <transform name="to_world"><lookat origin="0, 1.5, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film>
  </sensor>
  <shape type="rectangle">
    <transform name="to_world"><scale value="20"/><rotate x="1" angle="-90"/></transform>
    <bsdf type="diffuse"><rgb name="reflectance" value="1"/></bsdf>
  </shape>
  <shape type="rectangle">
    <transform name="to_world"><scale value="20"/><rotate x="1" angle="90"/><translate y="2"/></transform>
    <bsdf type="conductor"><string name="material" value="none"/></bsdf>
  </shape>
  <emitter type="point">
    <point name="position" value="0, 1, 0"/>
    <rgb name="intensity" value="10"/>
  </emitter>
</scene>"#;
    common::mitsuba_scene(xml)
}

/// The floor point `(x, 0, z)` as a camera path reaches it from above.
fn floor(world: &World, x: Float, z: Float) -> DiffusePoint {
    common::diffuse_point(world, Vec3::new(x, 0.5, z), Vec3::new(x, 0.0, z), 1)
}

#[test]
fn the_map_lights_a_floor_as_the_mirror_image_of_its_light() {
    let (_d, s) = scene();
    let world = World::new(&s);
    let map = CausticMap::build(&world, 1 << 20, 11, 7).unwrap();
    // Every photon that reaches the mirror lands on the floor: about half.
    assert!(map.len() > 400_000 && map.len() < 600_000, "{}", map.len());
    let (mut got, mut want) = (0.0, 0.0);
    let n = 20;
    for i in 0..n {
        for j in 0..n {
            let (x, z) = (
                -2.0 + 4.0 * (i as Float + 0.5) / n as Float,
                -2.0 + 4.0 * (j as Float + 0.5) / n as Float,
            );
            let dp = floor(&world, x, z);
            let l = map.radiance(&world, &dp, 6).0[0];
            let d = (x * x + z * z + 9.0).sqrt();
            let e = 10.0 * 3.0 / (d * d * d);
            got += l * std::f64::consts::PI;
            want += e;
            // Each estimate holds 31 photons: within 5 of their relative
            // standard deviation 1/sqrt(31).
            assert!(
                (l * std::f64::consts::PI / e - 1.0).abs() < 0.9,
                "({x}, {z}): {l} vs {e}"
            );
        }
    }
    // The mean of 400 estimates: within 4 standard deviations (0.9%).
    let ratio = got / want;
    eprintln!("map over closed form: {ratio:.4} ({} photons)", map.len());
    assert!((ratio - 1.0).abs() < 0.036, "mean ratio {ratio}");
    // A path with no specular vertex left takes none of them.
    assert_eq!(map.radiance(&world, &floor(&world, 0.0, 0.0), 0), Rgb::ZERO);
}

/// The map, and so its estimates, is the same for any thread count.
#[test]
fn the_map_is_thread_independent() {
    let (_d, s) = scene();
    let world = World::new(&s);
    let estimates = |threads: usize| -> Vec<u64> {
        let map = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| CausticMap::build(&world, 1 << 16, 5, 7).unwrap());
        (0..50)
            .flat_map(|i| {
                let x = -1.0 + 0.04 * i as Float;
                map.radiance(&world, &floor(&world, x, 0.3 * x), 6)
                    .0
                    .map(f64::to_bits)
            })
            .collect()
    };
    assert_eq!(estimates(1), estimates(3));
}
