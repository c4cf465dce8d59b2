//! Indirect light: the light that reaches a diffuse point the camera sees
//! after one or more further diffuse vertices.
//!
//! At a diffuse point `x_1` the camera reaches (directly or behind its own
//! specular bounces), the radiance towards the camera is
//!
//! `L(x_1) = L_direct + L_caustic + L_indirect`,
//!
//! the first two carried by light with no other diffuse vertex (direct
//! light, [`super::integrator::direct_light`], and the caustics of the
//! gather and the splat). `L_indirect` holds every path with at least one
//! more diffuse vertex. Two estimators share it, by what the camera sees:
//!
//! - **Seen directly** (`x_1` the camera's first hit): the light tracer's
//!   landings after a photon's first diffuse vertex
//!   ([`super::reference::LaterLandings::All`]), connected to the camera
//!   as Mitsuba's `ptracer` connects them: every such path, whatever
//!   vertex is next to the light ([`Indirect::photons`] per light).
//! - **Behind the camera's specular bounces**, where no light path can
//!   connect to the pinhole: a path tracer with next-event estimation from
//!   `x_1` ([`radiance`], [`Indirect::paths`] per point). It renders the
//!   paths whose vertex next to the light is diffuse; a point light cannot
//!   be hit, so those whose vertex next to the light is specular (a
//!   caustic that lands, reflects diffusely and is then seen in glass) are
//!   not rendered.
//!
//! The path tracer: `L_indirect(x_1) = int albedo/pi L(x_2 -> x_1) cos dw`,
//! with `x_2` reached through any specular vertices, and at each later
//! diffuse point `x_k` the direct light `L_direct(x_k)` plus the same
//! integral again. Each path leaves `x_k` in a cosine-distributed direction
//! ([`crate::transport::diffuse::bounce`]: the factor is the albedo),
//! picks each specular branch by its Fresnel weight (the factor is then
//! `(n_i/n_t)^2` on refraction, one on reflection, the conductor's
//! reflectance), adds its throughput times `L_direct` at every diffuse
//! point it lands on, and goes on with Russian roulette from the second
//! diffuse bounce ([`crate::transport::diffuse::roulette`]: every weight
//! is at most the path's albedo product before it, so no weight is
//! unbounded). A path has at most [`Indirect::max_vertices`] scattering
//! vertices in all, the camera's specular bounces included (Mitsuba's
//! `max_depth - 1`, its path segments less the one to the light).
//!
//! Determinism: each diffuse point draws from its own stream, seeded by a
//! hash of the point and its outgoing direction, so the estimate depends on
//! nothing but the point (the same for any thread count, tile or part);
//! the light tracer's batches are seeded and summed exactly.

use crate::math::{Float, Pcg32, Rgb};
use crate::scene::Material;
use crate::transport::{self, Carried};

use super::integrator::{self, DiffusePoint};
use super::world::World;

/// Settings of the indirect light.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Indirect {
    /// Photons per light light-traced for the diffuse points the camera
    /// sees directly, without a time budget (with one, the trace runs for
    /// [`Indirect::SHARE`] of it).
    pub photons: u64,
    /// Paths traced from each diffuse point the camera reaches behind its
    /// own specular bounces.
    pub paths: u32,
    /// The most scattering vertices of a whole path (Mitsuba's `max_depth
    /// - 1`).
    pub max_vertices: u32,
    /// Seed of the paths' streams.
    pub seed: u64,
}

impl Indirect {
    /// The default paths per diffuse point behind the camera's bounces.
    pub const PATHS: u32 = 64;
    /// The default photons per light (2^22).
    pub const PHOTONS: u64 = 1 << 22;
    /// The share of a time budget the light trace runs for.
    pub const SHARE: Float = 0.15;
    /// The seed of the light trace and of the paths.
    pub const SEED: u64 = 0x1d1_7ec7;
}

/// The stream of the point `dp`: a hash (SplitMix64's finalizer over the
/// bits of the point and of its outgoing direction) with `seed`.
fn stream_of(dp: &DiffusePoint, seed: u64) -> (u64, u64) {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let mut h = mix(seed ^ 0x9e37_79b9_7f4a_7c15);
    for c in dp.hit.p.iter().chain(dp.wo.iter()) {
        h = mix(h ^ c.to_bits());
    }
    (h, mix(h ^ 0x2545_f491_4f6c_dd1d))
}

/// The path-traced indirect radiance leaving `dp` towards the previous
/// vertex of its camera path, where the light tracer cannot connect: black
/// where the camera sees `dp` directly.
pub fn radiance(world: &World, dp: &DiffusePoint, settings: &Indirect) -> Rgb {
    if dp.depth == 0 {
        return Rgb::ZERO;
    }
    path_traced(world, dp, settings)
}

/// The mean of `settings.paths` paths from `dp` (black when the camera
/// path has used every vertex): the indirect light whose vertex next to
/// the light is diffuse.
pub fn path_traced(world: &World, dp: &DiffusePoint, settings: &Indirect) -> Rgb {
    // x_1 is vertex depth + 1; a further diffuse vertex needs one more.
    let used = dp.depth + 1;
    if settings.paths == 0 || used >= settings.max_vertices {
        return Rgb::ZERO;
    }
    let (seed, stream) = stream_of(dp, settings.seed);
    let mut rng = Pcg32::new(seed, stream);
    let mut sum = Rgb::ZERO;
    for _ in 0..settings.paths {
        sum += path(world, dp, used, settings.max_vertices, &mut rng);
    }
    sum / settings.paths as Float
}

/// One path from `dp` (its `used` vertices so far): the sum of its
/// throughput times the direct light at each diffuse point it reaches.
fn path(world: &World, dp: &DiffusePoint, mut used: u32, max: u32, rng: &mut Pcg32) -> Rgb {
    let mut at = *dp;
    let mut beta = Rgb::ONE;
    let mut sum = Rgb::ZERO;
    for bounce in 0.. {
        if bounce > 0 {
            match transport::diffuse::roulette(beta, rng.uniform()) {
                Some(b) => beta = b,
                None => break,
            }
        }
        let u = [rng.uniform(), rng.uniform()];
        let Some((dir, w)) =
            transport::diffuse::bounce(at.ng, at.ns, at.wo, at.albedo, Carried::Radiance, u)
        else {
            break;
        };
        beta *= w;
        let mut ray = world.spawn(at.hit.p, at.hit.ng, dir);
        // Through the specular vertices to the next diffuse point.
        let next = loop {
            let Some(hit) = world.intersect(&ray) else {
                break None;
            };
            used += 1;
            if used > max {
                break None;
            }
            let fc = hit.facing(ray.dir);
            let material = world.material(&hit);
            if let Material::Diffuse { albedo } = material {
                break Some(DiffusePoint {
                    hit,
                    wo: -fc.d,
                    ng: fc.ng,
                    ns: fc.ns,
                    albedo: *albedo,
                    depth: 0,
                });
            }
            let [reflect, refract] = transport::branches(material, &fc, Carried::Radiance);
            let branch = match (reflect, refract) {
                // The pick is the Fresnel fraction of flux: the reflected
                // weight cancels, the refracted keeps `(n_i/n_t)^2`.
                (Some(r), Some(t)) => {
                    let pr = r.weight.0[0];
                    if rng.uniform() < pr {
                        r
                    } else {
                        beta *= t.weight * (1.0 / (1.0 - pr));
                        t
                    }
                }
                (Some(b), None) | (None, Some(b)) => {
                    beta *= b.weight;
                    b
                }
                (None, None) => break None,
            };
            if branch.blocked || beta.is_black() {
                break None;
            }
            ray = world.spawn(hit.p, hit.ng, branch.dir);
        };
        let Some(next) = next else {
            break;
        };
        sum += beta * integrator::direct_light(world, &next);
        if used >= max {
            break;
        }
        at = next;
    }
    sum
}
