//! The camera's paths of the indirect light: at each diffuse point a
//! cosine-sampled segment through the specular chain to the next vertex,
//! next-event estimation there and the caustic photon map's radiance,
//! Russian roulette after the first bounces ([`path`]), and the pixel
//! integral of a tile's paths ([`integrate_tile`]).

use crate::math::{Float, Pcg32, Rgb};
use crate::transport::{self, Carried};

use super::{DiffuseBy, Indirect, ReflectedBy};
use crate::render::camera_paths::{self, DiffusePoint};
use crate::render::caustic_map::CausticMap;
use crate::render::world::World;

/// The indirect light of the pixels `[x0, x1) x [y0, y1)` (row by row,
/// as `out` holds them), added to `out`: each pixel's integral over its
/// area, `settings.paths` camera rays through a stratified pattern of the
/// pixel (shifted by the pass's `offset`) with one path each, so that the
/// indirect light of a pixel on an edge is its pixel integral as the
/// other integrators' light is. `None` once `stop` says so (checked
/// between pixels).
pub(crate) fn integrate_tile(
    world: &World,
    options: &crate::render::RenderOptions,
    settings: &Indirect,
    (x0, y0, x1, y1): (u32, u32, u32, u32),
    offset: (Float, Float),
    out: &mut [Rgb],
    stop: &dyn Fn() -> bool,
) -> Option<()> {
    let n = settings.paths;
    if n == 0 {
        return Some(());
    }
    let cam = &world.scene.camera;
    let one = Indirect {
        paths: 1,
        ..*settings
    };
    // (The emitters these camera paths meet are the main pass's.)
    let path = crate::render::camera_paths::PathSettings {
        emitters: false,
        ..options.path
    };
    let mut i = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            if stop() {
                return None;
            }
            let mut sum = Rgb::ZERO;
            for k in 0..n {
                let (dx, dy) = crate::render::sampling::pixel_sample(k, n);
                let (dx, dy) = ((dx + offset.0).fract(), (dy + offset.1).fract());
                let ray = cam.ray(x as Float + dx, y as Float + dy);
                sum += camera_paths::radiance_with_throughput(world, &ray, &path, &mut |dp, t| {
                    path_traced_branch(world, dp, t, &one, options.caustic_map.as_deref())
                });
            }
            out[i] += sum / n as Float;
            i += 1;
        }
    }
    Some(())
}

/// The stream of the point `dp`: a hash (SplitMix64's finalizer over the
/// bits of the point and of its outgoing direction) with `seed`.
pub(crate) fn stream_of(dp: &DiffusePoint, seed: u64) -> (u64, u64) {
    let mix = crate::render::sampling::mix64;
    let mut h = mix(seed ^ 0x9e37_79b9_7f4a_7c15);
    for c in dp.hit.p.iter().chain(dp.wo.iter()) {
        h = mix(h ^ c.to_bits());
    }
    (h, mix(h ^ 0x2545_f491_4f6c_dd1d))
}

/// The camera throughput below which a branch's paths are played by
/// Russian roulette ([`path_traced_branch`]; chosen, not tuned).
pub const BRANCH_THROUGHPUT: Float = 0.5;

/// [`path_traced`] at a point the camera reaches with throughput `t`
/// (behind its own specular bounces, where each bounce splits the camera
/// path into its reflected and refracted branches): traced with
/// probability `p = min(1, max_c t_c / BRANCH_THROUGHPUT)` and weighted
/// `1 / p`, so that a faint branch (a Fresnel reflection off glass, a few
/// per cent) costs its share of the light, not a path. Unbiased; the
/// branch's weight `t / p` is at most [`BRANCH_THROUGHPUT`]. The roulette
/// draws from its own stream of the point.
pub fn path_traced_branch(
    world: &World,
    dp: &DiffusePoint,
    t: Rgb,
    settings: &Indirect,
    map: Option<&CausticMap>,
) -> Rgb {
    let p = (t.max_channel() / BRANCH_THROUGHPUT).min(1.0);
    if p >= 1.0 {
        return path_traced(world, dp, settings, map);
    }
    let (seed, stream) = stream_of(dp, settings.seed ^ 0xb4a9_c4e1);
    if Pcg32::new(seed, stream).uniform() >= p {
        return Rgb::ZERO;
    }
    path_traced(world, dp, settings, map) / p
}

/// The mean of `settings.paths` paths from `dp` (black when the camera
/// path has used every vertex): the indirect light whose vertex next to
/// the light is diffuse.
pub fn path_traced(
    world: &World,
    dp: &DiffusePoint,
    settings: &Indirect,
    map: Option<&CausticMap>,
) -> Rgb {
    // x_1 is vertex depth + 1; a further diffuse vertex needs one more.
    let used = dp.depth + 1;
    let photons_here = dp.depth == 0 && settings.diffuse == DiffuseBy::Photons;
    if settings.paths == 0 || used >= settings.max_vertices || photons_here {
        return Rgb::ZERO;
    }
    let (seed, stream) = stream_of(dp, settings.seed);
    let mut rng = Pcg32::new(seed, stream);
    // The caustics landing on a glossy point come from the map alone (no
    // chain ends on a glossy lobe), seen directly or not.
    let mut sum = Rgb::ZERO;
    if let Some(map) = map.filter(|_| dp.glossy) {
        sum += map.radiance(world, dp, settings.max_vertices - used) * settings.paths as Float;
    }
    // Behind the camera's bounces the caustics that land and reflect on
    // come from the map (the light tracer's reach the points seen directly,
    // along paths with no glossy vertex, unless the map takes them there
    // too).
    let adds = Adds {
        map,
        diffuse_map: dp.depth > 0 || dp.glossy || settings.reflected == ReflectedBy::Map,
        direct: true,
        split: true,
    };
    for _ in 0..settings.paths {
        sum += path(world, dp, used, settings.max_vertices, adds, &mut rng);
    }
    sum / settings.paths as Float
}

/// What a path adds at the diffuse points it reaches.
#[derive(Clone, Copy)]
pub(crate) struct Adds<'m> {
    /// The caustic map, for the caustics that land and reflect on.
    pub map: Option<&'m CausticMap>,
    /// Whether the map's radiance is added at diffuse points too (else at
    /// glossy ones alone, and at any past a glossy vertex).
    pub diffuse_map: bool,
    /// Whether the direct light is added (off: the map's radiance alone).
    pub direct: bool,
    /// Whether a segment's first [`SPLITS`] dielectrics send both branches
    /// on ([`path`]; off: the Fresnel pick alone, the tests' comparison).
    pub split: bool,
}

/// One path from `dp` (its `used` vertices so far): the sum of its
/// throughput times the direct light at each diffuse point it reaches,
/// and the caustic radiance of the map there, as `adds` says.
///
/// **Both branches of the first dielectrics.** Where a segment between
/// two diffuse points meets a dielectric whose two branches both go on,
/// the path goes on down the one picked by its Fresnel share `p`, and the
/// other branch is traced to its next diffuse point too, which adds its
/// light there (the direct light and the map's) and ends; so at the first
/// [`SPLITS`] such dielectrics along each branch. Each branch's light
/// there takes its own weight `w` (the tint, with the reflectance or
/// transmittance: the product over the segment's vertices; a faint one,
/// under [`SIDE_WEIGHT`], by roulette), the continuation past it `w / p`:
/// the expectation is the Fresnel pick's, without its noise in the light
/// of the next point (a floor under a glass slab that sees the lit floor
/// through the glass, its entry and exit each picked, is a firefly).
/// Later dielectrics are picked.
pub(crate) fn path(
    world: &World,
    dp: &DiffusePoint,
    mut used: u32,
    max: u32,
    adds: Adds<'_>,
    rng: &mut Pcg32,
) -> Rgb {
    let Adds {
        map,
        mut diffuse_map,
        direct,
        split,
    } = adds;
    let mut at = *dp;
    let mut beta = Rgb::ONE;
    let mut sum = Rgb::ZERO;
    // The split-off branches of a segment (empty between segments).
    let mut sides = Vec::new();
    // The light a path adds at the diffuse point `next` with throughput `b`.
    let light_at = |next: &DiffusePoint, b: Rgb, used: u32, diffuse_map: bool| {
        let mut l = Rgb::ZERO;
        if direct {
            l += b * camera_paths::direct_light(world, next);
        }
        // (A caustic photon has a specular vertex: none fits a path
        // without one left.)
        let wanted = next.glossy || diffuse_map;
        if let Some(map) = map.filter(|_| used < max && wanted) {
            l += b * map.radiance(world, next, max - used);
        }
        l
    };
    for bounce in 0.. {
        if bounce > 0 {
            match transport::diffuse::roulette(beta, rng.uniform()) {
                Some(b) => beta = b,
                None => break,
            }
        }
        let u = [rng.uniform(), rng.uniform()];
        let bounced = if at.glossy {
            crate::render::glossy::sample(world, &at, [u[0], u[1], rng.uniform()])
        } else if world.guide.is_empty() {
            transport::diffuse::bounce(at.ng, at.ns, at.wo, at.albedo, Carried::Radiance, u)
        } else {
            let u = [u[0], u[1], rng.uniform()];
            world.guide.bounce(at.hit.p, at.ng, at.ns, at.albedo, u)
        };
        let Some((dir, w)) = bounced else {
            break;
        };
        beta *= w;
        // (Past a glossy vertex the light tracer's landings do not reach.)
        diffuse_map |= at.glossy;
        let ray = world.spawn(at.hit.p, at.hit.ng, dir);
        let mut seg = Segment {
            used,
            beta,
            pick: 1.0,
            splits: if split { SPLITS } else { 0 },
        };
        let next = seg.trace(world, ray, max, rng, &mut sides);
        while let Some((ray, mut other)) = sides.pop() {
            if let Some(next) = other.trace(world, ray, max, rng, &mut sides) {
                sum += light_at(&next, other.beta * other.pick, other.used, diffuse_map);
            }
        }
        Segment { used, beta, .. } = seg;
        let Some(next) = next else {
            break;
        };
        // The picked branch's light takes its weight `w`, its
        // continuation `w / p`.
        sum += light_at(&next, beta * seg.pick, used, diffuse_map);
        if used >= max {
            break;
        }
        at = next;
    }
    sum
}

/// A segment of a camera path through specular vertices to its next
/// diffuse (or glossy) point.
struct Segment {
    /// Scattering vertices used.
    used: u32,
    /// The throughput of the continuation (the light at the next point
    /// takes `beta * pick`).
    beta: Rgb,
    /// The product of the Fresnel shares of the branches picked where the
    /// other went on too.
    pick: Float,
    /// The dielectrics left whose two branches both go on.
    splits: u32,
}

/// The dielectrics of a segment (counted along each branch) whose two
/// branches both go on ([`path`]). On the field's tuning slab (5k
/// triangles, 256 x 256, 4 paths per pixel, the relMSE between two
/// seeds): the Fresnel pick alone 2.2e-3, one 1.0e-3, two 3.8e-4, three
/// and four 4.5e-4.
pub const SPLITS: u32 = 2;

/// The weight below which a split-off branch is traced by Russian
/// roulette, with probability `w / SIDE_WEIGHT` and weight its inverse
/// ([`path`]). Chosen on the field's tuning slab and water (relMSE times
/// the paths' thread seconds, against the Fresnel pick alone): the slab
/// 4.0x lower without the roulette, 3.7x at 0.1, 2.7x at 0.2; the water,
/// whose split-off reflections under its surface each look up the caustic
/// map, 1.45x higher without, 1.3x at 0.1, 1.1x at 0.2.
pub const SIDE_WEIGHT: Float = 0.1;

impl Segment {
    /// Follows `ray` to the next diffuse or glossy point, picking each
    /// dielectric's branch by its Fresnel share; while `splits` are left,
    /// a dielectric whose two branches both go on pushes the other branch
    /// (its ray and its segment, weighted by its tint alone, with the
    /// splits left) onto `sides`.
    fn trace(
        &mut self,
        world: &World,
        mut ray: crate::math::Ray,
        max: u32,
        rng: &mut Pcg32,
        sides: &mut Vec<(crate::math::Ray, Segment)>,
    ) -> Option<DiffusePoint> {
        loop {
            let hit = world.intersect(&ray)?;
            self.used += 1;
            if self.used > max {
                return None;
            }
            let fc = hit.facing(ray.dir);
            let material = world.material(&hit);
            if let Some(albedo) = world.albedo(&hit, fc.front) {
                if albedo.is_black() {
                    return None;
                }
                return Some(DiffusePoint {
                    hit,
                    wo: -fc.d,
                    ng: fc.ng,
                    ns: fc.ns,
                    albedo,
                    depth: 0,
                    glossy: false,
                });
            }
            // A glossy point, or (on a smooth plastic) its coating's delta
            // reflection, picked with Mitsuba's share.
            let coating = transport::glossy::smooth_coating_share(material, fc.cos_i, fc.front);
            if material.is_glossy() && rng.uniform() >= coating {
                self.beta *= 1.0 / (1.0 - coating);
                return Some(DiffusePoint {
                    hit,
                    wo: -fc.d,
                    ng: fc.ng,
                    ns: fc.ns,
                    albedo: Rgb::ZERO,
                    depth: 0,
                    glossy: true,
                });
            }
            if coating > 0.0 {
                self.beta *= 1.0 / coating;
            }
            let [reflect, refract] = transport::branches(material, &fc, Carried::Radiance);
            let branch = match (reflect, refract) {
                // The pick is the Fresnel share of the flux: the branch
                // keeps its tint, and the refracted one `(n_i/n_t)^2`.
                (Some(r), Some(t)) => {
                    let (b, o) = if rng.uniform() < r.fresnel {
                        (r, t)
                    } else {
                        (t, r)
                    };
                    if self.splits > 0 && !o.blocked {
                        self.splits -= 1;
                        // A faint branch goes on by roulette.
                        let q = (o.weight.max_channel() / SIDE_WEIGHT).min(1.0);
                        if q >= 1.0 || rng.uniform() < q {
                            sides.push((
                                world.spawn(hit.p, hit.ng, o.dir),
                                Segment {
                                    used: self.used,
                                    // (The branch's own weight: the picks
                                    // before it are undone, `beta * pick`.)
                                    beta: self.beta * self.pick * o.weight * (1.0 / q),
                                    pick: 1.0,
                                    splits: self.splits,
                                },
                            ));
                        }
                        self.pick *= b.fresnel;
                    }
                    self.beta *= b.weight / b.fresnel;
                    b
                }
                (Some(b), None) | (None, Some(b)) => {
                    self.beta *= b.weight;
                    b
                }
                (None, None) => return None,
            };
            if branch.blocked || self.beta.is_black() {
                return None;
            }
            ray = world.spawn(hit.p, hit.ng, branch.dir);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean of `n` paths from `dp` with or without the split, and its
    /// standard error (luminance).
    fn mean_of(world: &World, dp: &DiffusePoint, split: bool, n: u32, seed: u64) -> (Float, Float) {
        let adds = Adds {
            map: None,
            diffuse_map: false,
            direct: true,
            split,
        };
        let mut rng = Pcg32::new(seed, 1);
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let v = path(world, dp, 1, 5, adds, &mut rng).luminance();
            s += v;
            s2 += v * v;
        }
        let m = s / Float::from(n);
        (
            m,
            ((s2 / Float::from(n) - m * m).max(0.0) / Float::from(n)).sqrt(),
        )
    }

    /// On the floor under the shipped glass slab, where a camera path
    /// meets the slab's dielectric on its first bounce, the paths that
    /// send both branches on have the Fresnel pick's expectation (within
    /// four standard errors of the difference, 200,000 paths each, summed
    /// over the floor points of two columns of pixels), and a smaller
    /// spread.
    #[test]
    fn both_branches_keep_the_fresnel_picks_expectation() {
        let dir = tempfile::tempdir().unwrap();
        let g = crate::scene::generate::generate("slab", Some(8)).unwrap();
        crate::scene::generate::write(&g, dir.path()).unwrap();
        let mut scene = crate::scene::load(&dir.path().join("slab.toml"))
            .unwrap()
            .scene;
        scene.camera.set_resolution(16, 16).unwrap();
        let world = World::new(&scene);
        let settings = camera_paths::PathSettings {
            max_depth: 0,
            ..Default::default()
        };
        let mut points = Vec::new();
        for (x, y) in (0..16).flat_map(|y| [(4, y), (11, y)]) {
            let ray = scene.camera.ray(x as Float + 0.5, y as Float + 0.5);
            camera_paths::radiance_with_throughput(&world, &ray, &settings, &mut |dp, _| {
                points.push(*dp);
                Rgb::ZERO
            });
        }
        assert!(points.len() > 8, "{} floor points", points.len());
        let (mut diff, mut var, mut spread) = (0.0, 0.0, [0.0; 2]);
        for (k, dp) in points.iter().enumerate() {
            let (a, sa) = mean_of(&world, dp, true, 200_000, 2 * k as u64);
            let (b, sb) = mean_of(&world, dp, false, 200_000, 2 * k as u64 + 1);
            diff += a - b;
            var += sa * sa + sb * sb;
            spread[0] += sa;
            spread[1] += sb;
        }
        let se = var.sqrt();
        eprintln!("split - pick: {diff:.4e} (SE {se:.2e}); spreads {spread:?}");
        assert!(diff.abs() < 4.0 * se, "difference {diff} against SE {se}");
        assert!(spread[0] < spread[1], "spreads {spread:?}");
    }
}
