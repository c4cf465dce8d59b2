//! The direct light at glossy points against brute force: the renderer's
//! estimate (the area light's samples and the lobe's, combined by multiple
//! importance sampling) is unbiased for `int f(wo, wi) |cos| L dw` over the
//! emitter, computed here by a fine midpoint rule over its area with the
//! lobe's own `eval`, for lobes narrow and wide, reflecting and refracting.

mod common;

use pathcuts::math::{Float, Ray, Rgb, Vec3};
use pathcuts::render::camera_paths::{DiffusePoint, direct_light};
use pathcuts::render::{World, glossy};
use pathcuts::transport::glossy as lobe;

/// A unit floor of `bsdf` at `y = 0` under a one-sided 0.4 x 0.4 light of
/// radiance 10 at height 1.5, facing down, off to one side.
fn scene(bsdf: &str) -> String {
    format!(
        r#"<scene version="3.0.0">
  <sensor type="perspective"><transform name="to_world"><lookat origin="0, 3, 3" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>
  <shape type="rectangle"><transform name="to_world"><rotate x="1" angle="-90"/></transform>{bsdf}</shape>
  <shape type="rectangle"><transform name="to_world"><scale value="0.2"/><rotate x="1" angle="90"/><translate x="0.3" y="1.5" z="-0.2"/></transform>
    <emitter type="area"><rgb name="radiance" value="10"/></emitter></shape>
</scene>"#
    )
}

/// The glossy point seen from `from` at `x`.
fn point(world: &World, from: Vec3, x: Vec3) -> DiffusePoint {
    let ray = Ray::new(from, (x - from).normalize());
    let hit = world.intersect(&ray).unwrap();
    let fc = hit.facing(ray.dir);
    DiffusePoint {
        hit,
        wo: -fc.d,
        ng: fc.ng,
        ns: fc.ns,
        albedo: Rgb::ZERO,
        depth: 0,
        glossy: true,
    }
}

/// `int f |cos| L dw` over the light by a `k x k` midpoint rule over its
/// area (`dw = cos_l dA / d^2`).
fn brute_force(world: &World, dp: &DiffusePoint, k: usize) -> Float {
    let (lobe_at, frame) = glossy::lobe_at(world, dp).unwrap();
    let wo = frame.to_local(dp.wo);
    let (c, half) = (Vec3::new(0.3, 1.5, -0.2), 0.2);
    let mut sum = 0.0;
    for i in 0..k {
        for j in 0..k {
            let p = c + Vec3::new(
                -half + 2.0 * half * (i as Float + 0.5) / k as Float,
                0.0,
                -half + 2.0 * half * (j as Float + 0.5) / k as Float,
            );
            let to = p - dp.hit.p;
            let d2 = to.norm_squared();
            let w = to / d2.sqrt();
            let f = lobe::eval(&lobe_at, wo, frame.to_local(w)).0[0];
            sum += f * 10.0 * w.y / d2;
        }
    }
    sum * (2.0 * half) * (2.0 * half) / (k * k) as Float
}

#[test]
fn glossy_direct_light_is_unbiased_against_brute_force() {
    for bsdf in [
        r#"<bsdf type="roughconductor"><string name="material" value="none"/><string name="distribution" value="ggx"/><float name="alpha" value="0.08"/></bsdf>"#,
        r#"<bsdf type="roughconductor"><string name="material" value="Au"/><float name="alpha" value="0.4"/></bsdf>"#,
        r#"<bsdf type="roughplastic"><string name="distribution" value="ggx"/><float name="alpha" value="0.15"/></bsdf>"#,
        r#"<bsdf type="plastic"><rgb name="diffuse_reflectance" value="0.8"/></bsdf>"#,
    ] {
        let (_d, s) = common::mitsuba_scene(&scene(bsdf));
        // Where the light's mirror image lies in the lobe, and off it.
        for x in [Vec3::new(0.15, 0.0, -0.1), Vec3::new(-0.4, 0.0, 0.3)] {
            let want = {
                let world = World::new(&s);
                brute_force(&world, &point(&world, Vec3::new(0.0, 3.0, 3.0), x), 400)
            };
            // Independent estimates: the samples' rotations follow the seed.
            let n = 300;
            let (mut sum, mut sum2) = (0.0, 0.0);
            for seed in 0..n {
                let mut world = World::new(&s);
                world.seed = seed;
                let dp = point(&world, Vec3::new(0.0, 3.0, 3.0), x);
                let v = direct_light(&world, &dp).0[0];
                sum += v;
                sum2 += v * v;
            }
            let mean = sum / n as Float;
            let se = ((sum2 / n as Float - mean * mean).max(0.0) / n as Float).sqrt();
            assert!(
                (mean - want).abs() < 4.0 * se + 2e-3 * want,
                "{bsdf} at {x:?}: {mean} +- {se} against {want}"
            );
        }
    }
}
