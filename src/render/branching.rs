//! The splat's tail tracer: a photon followed only along the prefixes of
//! the chains asked for, down both branches of a dielectric where both
//! go on ([`trace_branching`]).

use crate::math::{Ray, Rgb};
use crate::scene::{ChainTrie, Interaction};
use crate::transport::{self, Carried};

use super::light_paths::{Landing, Photon};
use super::world::World;

/// The dielectric vertices of one photon of [`trace_branching`] that
/// follow both branches; past them, one branch is picked.
pub(crate) const SPLITS: u32 = 16;

/// Follows one photon as [`trace_photon`] does, but only along prefixes of
/// the chains asked for (`live`), and with the expectation over a pick
/// where it can afford it:
///
/// - a branch that no chain continues (or that crosses its surface the
///   wrong way) carries nothing and is dropped; where one branch is left,
///   it is taken with its weight as a factor of the flux (`w_R + w_T = 1`,
///   so this is the pick's expectation, with the other branch's zero);
/// - where both are left, the photon follows both, each with its weight,
///   at its first [`SPLITS`] such vertices (depth first, reflection
///   first); past them one is picked with its weight.
///
/// Each is an exact sum or an unbiased sample of the vertex's two
/// branches, so the landings' expected sum is the light tracer's, and no
/// photon follows a branch that cannot end as a chain asked for (it may
/// still land after a prefix of one: not splatted). (The splat's tail: its
/// minor chains are a few per mille of the light, most of it behind rare
/// reflections, e.g. TRRRT in a glass slab, which a Fresnel pick takes
/// once in 10^4 photons, while a photon that follows both branches at each
/// internal bounce lands along it every time it can.)
///
/// `history` and `stack` are scratch space kept from photon to photon;
/// `splits` is the most vertices that follow both branches.
#[allow(clippy::too_many_arguments)]
pub(crate) fn trace_branching(
    world: &World,
    max_depth: u32,
    photon: Photon<'_>,
    stack: &mut Vec<Branching>,
    live: &ChainTrie,
    mut splits: u32,
    land: &mut Landing<'_>,
) {
    let Photon {
        ray,
        flux,
        rng,
        history,
    } = photon;
    stack.clear();
    stack.push((ray, flux, 0, None, 0));
    while let Some((mut ray, mut flux, depth, kind, mut node)) = stack.pop() {
        history.truncate(depth);
        history.extend(kind);
        while let Some(hit) = world.intersect(&ray) {
            let fc = hit.facing(ray.dir);
            let (ng, ns) = (fc.ng, fc.ns);
            let wi = -fc.d;
            let material = world.material(&hit);
            if let Some(albedo) = world.albedo(&hit, fc.front) {
                if live.chain(node).is_some() && !albedo.is_black() {
                    land(history, &hit.p, ng, ns, wi, albedo * flux);
                }
                break;
            }
            if history.len() >= max_depth as usize {
                break;
            }
            let [reflect, refract] = transport::branches(material, &fc, Carried::Flux);
            let open = |b: Option<transport::Branch>, k: Interaction| {
                b.filter(|b| !b.blocked)
                    .and_then(|b| live.step(node, k).map(|n| (b, n)))
            };
            let r = open(reflect, Interaction::Reflect);
            let t = open(refract, Interaction::Refract);
            let (branch, kind, next) = match (r, t) {
                (Some((r, rn)), Some((t, tn))) if splits > 0 => {
                    splits -= 1;
                    let later = world.spawn(hit.p, hit.ng, t.dir);
                    stack.push((
                        later,
                        flux * t.weight,
                        history.len(),
                        Some(Interaction::Refract),
                        tn,
                    ));
                    flux *= r.weight;
                    (r, Interaction::Reflect, rn)
                }
                // The pick is the Fresnel share (the flux keeps the tint).
                (Some((r, rn)), Some((t, tn))) => {
                    let (b, k, n) = if rng.uniform() >= r.fresnel {
                        (t, Interaction::Refract, tn)
                    } else {
                        (r, Interaction::Reflect, rn)
                    };
                    flux *= b.weight / b.fresnel;
                    (b, k, n)
                }
                (Some((b, n)), None) => {
                    flux *= b.weight;
                    (b, Interaction::Reflect, n)
                }
                (None, Some((b, n))) => {
                    flux *= b.weight;
                    (b, Interaction::Refract, n)
                }
                (None, None) => break,
            };
            if flux.is_black() {
                break;
            }
            history.push(kind);
            node = next;
            ray = world.spawn(hit.p, hit.ng, branch.dir);
        }
    }
}

/// A branch of [`trace_branching`] still to follow: ray, flux, the
/// history's length before it and the interaction it adds (the history's
/// prefix is intact when it is popped: the subtree followed first only
/// wrote past it), and its node of the chains' trie.
pub(crate) type Branching = (Ray, Rgb, usize, Option<Interaction>, u32);
#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Float, Pcg32, Vec3};
    use crate::render::light_paths::trace_photon;
    use crate::scene::ChainType;

    /// For the same rays from the light, the landings' flux along a set of
    /// chains has the same expectation whether every branch is picked by
    /// its Fresnel weight ([`trace_photon`]), the chains' prefixes prune
    /// the picks ([`trace_branching`] with no splits), or the branches
    /// split at every vertex: the three totals agree within four of their
    /// standard errors (from each ray's repeated traces), and splitting
    /// has a fraction of the picks' spread.
    #[test]
    fn branching_keeps_the_light_tracers_expectation() {
        let dir = tempfile::tempdir().unwrap();
        let g = crate::scene::generate::generate("slab", Some(8)).unwrap();
        crate::scene::generate::write(&g, dir.path()).unwrap();
        let scene = crate::scene::load(&dir.path().join("slab.toml"))
            .unwrap()
            .scene;
        let world = World::new(&scene);
        let chains: Vec<ChainType> = ["TT", "TRT", "TRRT", "TRRRT", "RT", "R"]
            .iter()
            .map(|c| c.parse().unwrap())
            .collect();
        let wanted: std::collections::HashSet<&[Interaction]> =
            chains.iter().map(|c| c.0.as_slice()).collect();
        let live = ChainTrie::new(&chains);
        let specular: Vec<&crate::scene::Triangle> = scene.specular_triangles().collect();
        let o = world.lights[0].position;
        let mut aim = Pcg32::new(5, 0);
        let (rays, repeats) = (400, 64);
        // Per estimator: the total of the rays' means, and its variance.
        let mut totals = [(0.0, 0.0); 3];
        let (mut history, mut stack) = (Vec::new(), Vec::new());
        for j in 0..rays {
            let t = specular[(aim.uniform() * specular.len() as Float) as usize % specular.len()];
            let (a, b) = (aim.uniform().sqrt(), aim.uniform());
            let x = t.p[0] * (1.0 - a) + t.p[1] * (a * (1.0 - b)) + t.p[2] * (a * b);
            let ray = Ray::new(o, (x - o).normalize());
            for (e, total) in totals.iter_mut().enumerate() {
                let mut rng = Pcg32::new(11 + e as u64, j);
                let samples: Vec<Float> = (0..repeats)
                    .map(|_| {
                        let mut sum = 0.0;
                        let land = &mut |h: &[Interaction], _: &Vec3, _, _, _, w: Rgb| {
                            if wanted.contains(h) {
                                sum += w.luminance();
                            }
                        };
                        history.clear();
                        match e {
                            0 => {
                                let photon = Photon {
                                    ray,
                                    flux: Rgb::ONE,
                                    rng: &mut rng,
                                    history: &mut history,
                                };
                                trace_photon(&world, 8, photon, land)
                            }
                            _ => trace_branching(
                                &world,
                                8,
                                Photon {
                                    ray,
                                    flux: Rgb::ONE,
                                    rng: &mut rng,
                                    history: &mut history,
                                },
                                &mut stack,
                                &live,
                                if e == 1 { 0 } else { SPLITS },
                                land,
                            ),
                        }
                        sum
                    })
                    .collect();
                let n = repeats as Float;
                let mean = samples.iter().sum::<Float>() / n;
                let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<Float>() / (n - 1.0);
                total.0 += mean;
                total.1 += var / n;
            }
        }
        let [(picks, vp), (pruned, v0), (split, vs)] = totals;
        eprintln!(
            "totals: picks {picks:.5} +- {:.5}, pruned {pruned:.5} +- {:.5}, split {split:.5} +- {:.5}",
            vp.sqrt(),
            v0.sqrt(),
            vs.sqrt()
        );
        assert!(split > 0.0);
        assert!(
            (picks - split).abs() < 4.0 * (vp + vs).sqrt(),
            "picks {picks} split {split}"
        );
        assert!(
            (pruned - split).abs() < 4.0 * (v0 + vs).sqrt(),
            "pruned {pruned} split {split}"
        );
        assert!(
            vs < 0.25 * vp,
            "splitting did not cut the spread: {vs} vs {vp}"
        );
    }
}
