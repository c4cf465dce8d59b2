//! Area emitters as the camera and the direct light meet them: sampled
//! exactly for the direct light, and seen by camera paths.
//!
//! - **Direct light.** At a diffuse point `x` an area light's irradiance is
//!   `E = int L cos(theta_x) V dw` over the directions towards the emitter.
//!   It is estimated by `M` samples (`M` the light's point count,
//!   `--area-light-points`) of a stratified set over the emitter: the
//!   triangle picked by `(i + 1/2) / M` along the areas and the point in it
//!   by the Sobol' (0, 2)-sequence, both randomized (a rotation, Cranley
//!   and Patterson 1976, and a digital shift) by a hash of the point:
//!   unbiased at each point, and converging to the integral as the
//!   camera's passes meet new points. Triangles are sampled uniformly by
//!   area (`pdf = 1 / A`, so the weight is `L A cos(theta_l) / d^2`), a
//!   sphere uniformly over the cone it subtends (`pdf = 1 / (2 pi (1 -
//!   cos(theta_max)))`, Shirley and Wang 1996; pbrt-v4's `Sphere::Sample`).
//!   The caustics still see the light as its fixed points
//!   ([`crate::scene::Light::points`]).
//! - **Seen by camera paths.** A camera path (directly or after specular
//!   bounces) that meets an emitter before the scene's geometry sees its
//!   radiance `L` on its emitting side and black behind it; the emitter is
//!   not part of the scene's hierarchy, so it casts no shadow (Mitsuba's
//!   emitting shape does). Paths after a diffuse vertex take the light by
//!   next-event estimation instead, so they do not look for it.

use crate::bvh::Bvh;
use crate::math::{Float, Frame, Pcg32, Ray, Rgb, Vec3};
use crate::scene::{AreaLight, Environment, Light, Scene, Triangle};

use super::camera_paths::DiffusePoint;
use super::sampling::{sobol_02, uniform_cone};
use super::world::World;

/// The area emitters of a scene, for camera paths to meet.
pub struct Emitters {
    /// Every triangle emitter's triangles (world space).
    triangles: Vec<Triangle>,
    /// The radiance of each of `triangles`' lights, parallel to it.
    radiance: Vec<Rgb>,
    /// The hierarchy over `triangles`.
    bvh: Option<Bvh>,
    /// The spheres: centre, radius and radiance.
    spheres: Vec<(Vec3, Float, Rgb)>,
    /// The index in the scene's lights of each of `triangles`, then of
    /// each of `spheres`.
    lights: Vec<usize>,
    /// The environment, seen by the paths that leave the scene.
    pub environment: Option<Environment>,
}

impl Emitters {
    /// The area lights of `scene`.
    pub fn new(scene: &Scene) -> Self {
        let mut e = Emitters {
            triangles: Vec::new(),
            radiance: Vec::new(),
            bvh: None,
            spheres: Vec::new(),
            lights: Vec::new(),
            environment: None,
        };
        let mut sphere_lights = Vec::new();
        for (index, light) in scene.lights.iter().enumerate() {
            if let Light::Environment(env) = light {
                e.environment = Some(env.clone());
            }
            let Light::Area(a) = light else { continue };
            match a.sphere {
                Some((c, r)) => {
                    e.spheres.push((c, r, a.radiance));
                    sphere_lights.push(index);
                }
                None => {
                    e.lights
                        .extend(std::iter::repeat_n(index, a.triangles.len()));
                    e.triangles.extend(a.triangles.iter().copied());
                    e.radiance
                        .extend(std::iter::repeat_n(a.radiance, a.triangles.len()));
                }
            }
        }
        e.lights.extend(sphere_lights);
        if !e.triangles.is_empty() {
            e.bvh = Some(Bvh::build(&e.triangles));
        }
        e
    }

    /// [`Emitters::seen`] with the index in the scene's lights of the
    /// emitter seen, the point it is seen at and its unit normal there.
    pub fn seen_at(&self, ray: &Ray, t_max: Float) -> Option<(Rgb, usize, Vec3, Vec3)> {
        let mut best: Option<(Float, Rgb, usize, Vec3)> = None;
        if let Some(bvh) = &self.bvh {
            let r = Ray::segment(ray.origin, ray.dir, ray.t_min, ray.t_max.min(t_max));
            if let Some(h) = bvh.intersect(&self.triangles, &r)
                && h.t < t_max
            {
                let t = &self.triangles[h.tri as usize];
                let front = t.geometric_normal().dot(&ray.dir) < 0.0;
                let l = if front {
                    self.radiance[h.tri as usize]
                } else {
                    Rgb::ZERO
                };
                best = Some((h.t, l, self.lights[h.tri as usize], t.geometric_normal()));
            }
        }
        for (k, &(c, r, l)) in self.spheres.iter().enumerate() {
            let limit = best.map_or(t_max.min(ray.t_max), |b| b.0);
            if let Some((t, outside)) = sphere_hit(ray, c, r)
                && t < limit
            {
                let l = if outside { l } else { Rgb::ZERO };
                let n = (ray.at(t) - c) / r;
                best = Some((t, l, self.lights[self.triangles.len() + k], n));
            }
        }
        best.map(|(t, l, i, n)| (l, i, ray.at(t), n))
    }

    /// The radiance `ray` sees on the nearest emitter closer than `t_max`
    /// (in the ray's parameter): `L` on its emitting side (a triangle's
    /// geometric normal's, a sphere's outside), black behind; `None` when
    /// it meets none first.
    pub fn seen(&self, ray: &Ray, t_max: Float) -> Option<Rgb> {
        self.seen_at(ray, t_max).map(|(l, ..)| l)
    }
}

/// The first parameter `t >= t_min` where `ray` meets the sphere `(c, r)`,
/// and whether it arrives from outside.
fn sphere_hit(ray: &Ray, c: Vec3, r: Float) -> Option<(Float, bool)> {
    let o = ray.origin - c;
    let a = ray.dir.norm_squared();
    let b = o.dot(&ray.dir);
    let k = o.norm_squared() - r * r;
    let disc = b * b - a * k;
    if a == 0.0 || disc < 0.0 {
        return None;
    }
    let s = disc.sqrt();
    // The nearer root without cancellation (Numerical Recipes 5.6).
    let q = -(b + s.copysign(b));
    let (t0, t1) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        let (x, y) = (q / a, k / q);
        (x.min(y), x.max(y))
    };
    if t0 >= ray.t_min {
        Some((t0, k > 0.0))
    } else if t1 >= ray.t_min {
        Some((t1, false))
    } else {
        None
    }
}

/// A sample of an emitter towards a receiver.
#[derive(Clone, Copy, Debug)]
pub struct EmitterSample {
    /// The point on the emitter.
    pub point: Vec3,
    /// Unit direction from the receiver to it.
    pub wi: Vec3,
    /// The radiance it sends along `-wi` over the sample's density in
    /// solid angle at the receiver (W/(m^2), per sample).
    pub weight: Rgb,
    /// That density ([`density_towards`]).
    pub density: Float,
}

/// The cone the sphere `(c, r)` subtends at `x`: the distance to the
/// centre, `cos(theta_max)` and `1 - cos(theta_max)` (without cancellation
/// for a small sphere); `None` from inside.
fn cone(c: Vec3, r: Float, x: Vec3) -> Option<(Float, Float, Float)> {
    let d2 = (c - x).norm_squared();
    if d2 <= r * r {
        return None;
    }
    let sin2 = r * r / d2;
    let cos_max = (1.0 - sin2).max(0.0).sqrt();
    Some((d2.sqrt(), cos_max, sin2 / (1.0 + cos_max)))
}

/// The emitter `a` sampled towards the receiver `x` for the uniform
/// numbers `u`: uniform by area on triangles (`u[2]` picks the triangle,
/// [`AreaLight::point_in`]), uniform over the subtended cone on a sphere
/// (`u[2]` unused; the module docs). `None` where the sample sends
/// nothing towards `x` (behind a one-sided triangle, `x` inside a sphere).
pub fn sample_towards(a: &AreaLight, x: Vec3, u: [Float; 3]) -> Option<EmitterSample> {
    if let Some((c, r)) = a.sphere {
        let (d, cos_max, omega_over) = cone(c, r, x)?;
        let dc = c - x;
        let wi = uniform_cone(&Frame::from_normal(dc / d), omega_over, [u[0], u[1]]);
        let ray = Ray::new(x, wi);
        // (At the cone's rim the ray grazes: the tangent point.)
        let t = sphere_hit(&ray, c, r).map_or(d * cos_max, |h| h.0);
        return Some(EmitterSample {
            point: x + wi * t,
            wi,
            weight: a.radiance * (std::f64::consts::TAU * omega_over),
            density: 1.0 / (std::f64::consts::TAU * omega_over),
        });
    }
    let (p, n) = a.point_in(u[2], [u[0], u[1]])?;
    let to = p - x;
    let d2 = to.norm_squared();
    if d2 == 0.0 {
        return None;
    }
    let wi = to / d2.sqrt();
    let cos_l = -n.dot(&wi);
    if cos_l <= 0.0 {
        return None;
    }
    Some(EmitterSample {
        point: p,
        wi,
        weight: a.radiance * (a.area() * cos_l / d2),
        density: d2 / (a.area() * cos_l),
    })
}

/// The density in solid angle at `x` with which [`sample_towards`] draws
/// the direction `wi` towards the point `p` (unit normal `n`) of the
/// emitter `a`: `d^2 / (A cos(theta_l))` on triangles (zero behind them),
/// `1 / (2 pi (1 - cos(theta_max)))` inside a sphere's cone.
pub fn density_towards(a: &AreaLight, x: Vec3, p: Vec3, n: Vec3, wi: Vec3) -> Float {
    if let Some((c, r)) = a.sphere {
        return cone(c, r, x).map_or(0.0, |(_, _, o)| 1.0 / (std::f64::consts::TAU * o));
    }
    let cos_l = -n.dot(&wi);
    let area = a.area();
    if cos_l <= 0.0 || area <= 0.0 {
        return 0.0;
    }
    (p - x).norm_squared() / (area * cos_l)
}

/// Seed of the rotations of the direct light's sample sets.
const SEED: u64 = 0x0a2e_a115_d1ec_7000;

/// A share of an area light's `M` direct-light samples for one of the `R`
/// camera rays that integrate a pixel together ([`super::direct_edges`]):
/// ray `r` takes the samples `i = r (mod R)` of the set (sample `r mod M`
/// where `M < R`), and every ray of the pixel the same rotation of it
/// (`stream`), so that the `R` rays together take the whole stratified set,
/// each sample at another position in the pixel, where `R` rays of `M`
/// samples each would cost `R` times as many shadow rays. Each sample is
/// uniform over the emitter, so every ray's estimate stays unbiased.
#[derive(Clone, Copy, Debug)]
pub struct Share {
    /// The stream of the pixel's rotation of the set.
    pub stream: (u64, u64),
    /// This ray's index `r`.
    pub ray: u32,
    /// The pixel's rays `R`.
    pub rays: u32,
}

/// The irradiance at the diffuse point `dp` from the area light `a` (the
/// module docs), with shadow rays: `E = 1/M sum_i w_i cos(theta_x,i) V_i`
/// over `M` rotated stratified samples (the light's point count), or the
/// mean over the samples of `share` ([`Share`]).
pub fn irradiance(world: &World, a: &AreaLight, dp: &DiffusePoint, share: Option<Share>) -> Rgb {
    let m = a.points.len().max(1);
    let (s, t) = share.map_or_else(
        || super::indirect::stream_of(dp, super::sampling::derive_seed(SEED, world.seed)),
        |s| s.stream,
    );
    let mut rng = Pcg32::new(s, t);
    let shift = (rng.next_u32(), rng.next_u32());
    let pick = rng.uniform();
    let (first, step) = match share {
        Some(s) if (s.rays as usize) < m => (s.ray as usize, s.rays as usize),
        Some(s) => (s.ray as usize % m, m),
        None => (0, 1),
    };
    let x = dp.hit.p;
    let origin = x + dp.ng * world.eps;
    let mut e = Rgb::ZERO;
    let mut taken = 0;
    for i in (first..m).step_by(step) {
        taken += 1;
        let (u0, u1) = sobol_02(i as u32, shift);
        let u = [u0, u1, ((i as Float + 0.5) / m as Float + pick).fract()];
        let Some(smp) = sample_towards(a, x, u) else {
            continue;
        };
        if smp.wi.dot(&dp.ng) <= 0.0 {
            continue;
        }
        let cos = smp.wi.dot(&dp.ns);
        if cos <= 0.0 {
            continue;
        }
        if world.visible(origin, smp.point) {
            e += smp.weight * cos;
        }
    }
    e / taken.max(1) as Float
}

/// Cosine-weighted directions per shading point for the environment.
pub const ENVIRONMENT_SAMPLES: u32 = 64;

/// The irradiance at `dp` from the environment `env`: `E = int L(w)
/// cos(theta_s) V(w) dw` over the shading hemisphere, by
/// [`ENVIRONMENT_SAMPLES`] cosine-weighted directions about the shading
/// normal (Malley's method on the Sobol' (0, 2)-points, digitally shifted
/// by a hash of the point: `pdf = cos(theta_s) / pi`, so `E = pi / N sum_i
/// L(w_i) V(w_i)`), those below the geometric horizon counting zero. A
/// direction is visible when its ray leaves the scene (the area emitters
/// do not block it).
///
/// A map ([`Environment::importance`]) is sampled by its radiance instead:
/// `E = 1/N sum_i L(w_i) cos(theta_s) V(w_i) / pdf(w_i)`, the density's
/// weights bounding `L / pdf` (no firefly from a small bright sun that
/// cosine-weighted directions would meet rarely).
pub fn environment_irradiance(world: &World, env: &Environment, dp: &DiffusePoint) -> Rgb {
    let (s, t) =
        super::indirect::stream_of(dp, super::sampling::derive_seed(SEED, world.seed) ^ 0xe4);
    let mut rng = Pcg32::new(s, t);
    let shift = (rng.next_u32(), rng.next_u32());
    if let Some(imp) = env.importance() {
        let mut e = Rgb::ZERO;
        for i in 0..ENVIRONMENT_SAMPLES {
            let (u0, u1) = sobol_02(i, shift);
            let (uv, pdf_uv) = imp.sample([u0, u1]);
            let wi = env.direction(uv);
            let sin = (std::f64::consts::PI * uv[1]).sin();
            let cos = wi.dot(&dp.ns);
            if cos <= 0.0 || wi.dot(&dp.ng) <= 0.0 || sin <= 0.0 || pdf_uv <= 0.0 {
                continue;
            }
            let ray = world.spawn(dp.hit.p, dp.ng, wi);
            if !world.bvh.occluded(&world.scene.triangles, &ray) {
                let pdf = pdf_uv / (2.0 * std::f64::consts::PI * std::f64::consts::PI * sin);
                e += env.radiance(wi) * (cos / pdf);
            }
        }
        return e / Float::from(ENVIRONMENT_SAMPLES);
    }
    let frame = Frame::from_normal(dp.ns);
    let mut e = Rgb::ZERO;
    for i in 0..ENVIRONMENT_SAMPLES {
        let (u0, u1) = sobol_02(i, shift);
        let r = u0.sqrt();
        let phi = std::f64::consts::TAU * u1;
        let wi = frame.to_world(Vec3::new(
            r * phi.cos(),
            r * phi.sin(),
            (1.0 - u0).max(0.0).sqrt(),
        ));
        if wi.dot(&dp.ng) <= 0.0 {
            continue;
        }
        let ray = world.spawn(dp.hit.p, dp.ng, wi);
        if !world.bvh.occluded(&world.scene.triangles, &ray) {
            e += env.radiance(wi);
        }
    }
    e * (std::f64::consts::PI / Float::from(ENVIRONMENT_SAMPLES))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cone_sample_hits_the_sphere_and_weighs_its_solid_angle() {
        // Every direction of the cone meets the sphere; the weight is L
        // times the cone's solid angle 2 pi (1 - cos(theta_max)).
        let a = AreaLight::sphere(
            "s".into(),
            Vec::new(),
            Rgb::splat(2.0),
            Vec3::new(0.0, 0.0, 5.0),
            1.0,
            1,
        );
        let x = Vec3::new(0.3, -0.2, 0.0);
        let d2 = (Vec3::new(0.0, 0.0, 5.0) - x).norm_squared();
        let omega = std::f64::consts::TAU * (1.0 - (1.0 - 1.0 / d2).sqrt());
        let mut rng = Pcg32::new(3, 1);
        for _ in 0..1000 {
            let s = sample_towards(&a, x, [rng.uniform(), rng.uniform(), 0.0]).unwrap();
            let on = (s.point - Vec3::new(0.0, 0.0, 5.0)).norm();
            assert!((on - 1.0).abs() < 1e-9, "{on}");
            assert!(((s.point - x).normalize() - s.wi).norm() < 1e-9);
            assert!((s.weight.0[0] / (2.0 * omega) - 1.0).abs() < 1e-12);
        }
        // Inside: nothing.
        assert!(sample_towards(&a, Vec3::new(0.0, 0.0, 5.5), [0.5, 0.5, 0.5]).is_none());
    }

    #[test]
    fn a_ray_meets_a_sphere_at_its_nearer_root() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, -3.0), Vec3::z());
        let (t, outside) = sphere_hit(&ray, Vec3::zeros(), 1.0).unwrap();
        assert!((t - 2.0).abs() < 1e-12 && outside);
        let inner = Ray::new(Vec3::zeros(), Vec3::z());
        let (t, outside) = sphere_hit(&inner, Vec3::zeros(), 1.0).unwrap();
        assert!((t - 1.0).abs() < 1e-12 && !outside);
        let miss = Ray::new(Vec3::new(0.0, 2.0, -3.0), Vec3::z());
        assert!(sphere_hit(&miss, Vec3::zeros(), 1.0).is_none());
        let behind = Ray::new(Vec3::new(0.0, 0.0, 3.0), Vec3::z());
        assert!(sphere_hit(&behind, Vec3::zeros(), 1.0).is_none());
    }
}
