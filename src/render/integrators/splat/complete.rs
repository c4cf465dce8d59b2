//! The completion of what the refinement left open: each open
//! sub-triangle's smooth chains splatted as beams, the rest by seeded
//! photons uniform over it, without bias.
//!
//! **Photons in proportion to the stake.** A sub-triangle's photon estimate
//! of its flux `s` (the flux at stake) by `n` photons puts an error of
//! about `s^2 / n` on the pixels; under a total of `N` photons the sum
//! `sum_o s_o^2 / n_o` is least for `e_o = s_o / U`, `U` such that the
//! `e_o` add up to `N`. Under a budget the completion traces `m` times the
//! photons that one per open sub-triangle (by roulette below the
//! threshold) would, `m` what the time left allows (one where the rounds'
//! clock ran to the end), spread so: `e_o = s_o / U` expected photons,
//! between [`MIN_SURVIVAL`] and [`MAX_SAMPLES`]. A root never split keeps
//! its `m` photons ([`Ctx::shares`]). On the field tuning slab at 4 s, half
//! the stake left open lay in the top 4% of sub-triangles, each given one
//! photon by a uniform count.
//!
//! **Systematic sampling of the counts.** The counts are drawn in the open
//! list's order by one seeded offset `u` in `[0, 1)`: the sub-triangle
//! whose expected counts, summed before it, run from `E` to `E + e_o`
//! traces `floor(u + E + e_o) - floor(u + E)` photons, `floor(e_o)` or one
//! more, `e_o` on average, each weighted by `1 / e_o` (Horvitz and
//! Thompson 1952): unbiased, with the `N` photons asked to within one, and
//! no noise in how many are traced.

use rayon::prelude::*;

use crate::math::{Float, Pcg32, Vec3};
use crate::scene::PointLight;

use super::beam::{self, Beam, beam};
use super::refine::{absorb, free_aside};
use crate::render::sampling::derive_seed;

use super::{COMPLETION_MARGIN, COST_PROBES, Ctx, DARK_STAKE, GROUP, Open, SEED, SplatStats, Unit};
use crate::render::exact::ExactFilm;

/// The least survival probability of a completion photon's roulette, and
/// the fewest expected photons of an open sub-triangle.
const MIN_SURVIVAL: Float = 1.0 / 256.0;

/// The most photons per completed sub-triangle under a budget.
pub(super) const MAX_SAMPLES: u32 = 256;

/// How near the completion's photons come to the count asked, relatively.
const UNIT_TOLERANCE: Float = 1e-4;

/// The sub-triangles whose stakes are summed in one task: sums in fixed
/// chunks, added in order, do not depend on the thread count.
const SUM_CHUNK: usize = 4096;

/// The stream of the seeded offset of the completion's counts.
const COUNT_STREAM: u64 = 0xc0;

/// An open sub-triangle's share of a budget's completion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Share {
    /// Photons to trace.
    photons: u32,
    /// Their expected count: each photon carries `1 / expected` of the
    /// sub-triangle's flux.
    expected: Float,
    /// The completion has time to spare: beams still wider than final
    /// above the least depth are sampled, not spread whole.
    wide: bool,
}

/// The expected photons of a stake under `unit` (flux at stake per photon),
/// between [`MIN_SURVIVAL`] and `cap`.
fn expected(stake: Float, unit: Float, cap: u32) -> Float {
    (stake / unit).clamp(MIN_SURVIVAL, cap as Float)
}

/// The sum of `f` over `stakes`, in fixed chunks added in order.
fn sum(stakes: &[Float], f: impl Fn(Float) -> Float + Sync) -> Float {
    stakes
        .par_chunks(SUM_CHUNK)
        .map(|c| c.iter().map(|&s| f(s)).sum::<Float>())
        .collect::<Vec<Float>>()
        .iter()
        .sum()
}

/// The unit of stake per photon at which `stakes` take `total` photons
/// ([`expected`] summed, at most `cap` each) to within [`UNIT_TOLERANCE`]:
/// bisection on its logarithm. `None` when every stake is zero.
fn unit_for(stakes: &[Float], total: Float, cap: u32) -> Option<Float> {
    let top = stakes.iter().copied().fold(0.0, Float::max);
    let least = stakes
        .iter()
        .copied()
        .filter(|&s| s > 0.0)
        .fold(Float::INFINITY, Float::min);
    if top <= 0.0 {
        return None;
    }
    // Below `least / cap` every stake takes `cap` photons, above
    // `top / MIN_SURVIVAL` the fewest: the root lies between.
    let (mut lo, mut hi) = ((least / cap as Float).ln(), (top / MIN_SURVIVAL).ln());
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        let unit = mid.exp();
        let got = sum(stakes, |s| expected(s, unit, cap));
        if (got - total).abs() <= UNIT_TOLERANCE * total {
            return Some(unit);
        }
        if got > total {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((0.5 * (lo + hi)).exp())
}

/// Systematic sampling: per expected count `e`, in order, the integers
/// that `offset + E` passes while the sum `E` of the counts before it
/// grows by `e` (`floor(e)` or one more; `e` on average for an offset
/// uniform in `[0, 1)`).
fn systematic(expected: &[Float], offset: Float) -> Vec<u32> {
    let mut acc = offset;
    expected
        .iter()
        .map(|&e| {
            let next = acc + e;
            let n = next.floor() - acc.floor();
            acc = next;
            n as u32
        })
        .collect()
}

/// The stakes of the open sub-triangles that trace photons: those always
/// sampled, plus the wide beams' where `wide`; `None` for the others.
fn active(stakes: &[[Option<Float>; 2]], wide: bool) -> Vec<Option<Float>> {
    stakes
        .iter()
        .map(|[rest, w]| match (rest, w.filter(|_| wide)) {
            (None, None) => None,
            (a, b) => Some(a.unwrap_or(0.0) + b.unwrap_or(0.0)),
        })
        .collect()
}

impl Ctx<'_, '_> {
    /// The completion of `open`, in chunks of [`GROUP`] added in order.
    /// Under a budget, the photons that one each (the time left before
    /// the camera's share allows a multiple) would take, spread in
    /// proportion to the stakes (a stop point's own count in a replay).
    pub(super) fn complete_all(
        &self,
        open: Vec<Open>,
        film: &mut ExactFilm,
        stats: &mut SplatStats,
    ) {
        let shares = self.shares(&open, stats);
        let mut none = Vec::new();
        for (k, chunk) in open.chunks(GROUP).enumerate() {
            let n = stats.reached.completion_chunks;
            if self.halted(|u| n >= u.completion_chunks) {
                break;
            }
            let units: Vec<Unit> = chunk
                .par_iter()
                .enumerate()
                .map(|(i, o)| {
                    let mut u = Unit::default();
                    let share = shares.as_ref().and_then(|s| s[k * GROUP + i]);
                    self.complete(o, share, &mut u);
                    u
                })
                .collect();
            for u in units {
                absorb(film, stats, &mut none, u);
            }
            stats.reached.completion_chunks += 1;
        }
        free_aside(open);
    }

    /// Under a budget (or in a replay of one), each open sub-triangle's
    /// share of the completion's photons (`None` where it traces none):
    /// `m` times the photons of one each, `m` what the time left allows
    /// (recorded in `stats`' stop point). A root never split keeps its
    /// `m` (its corners, a whole triangle apart, say little of how its
    /// photons' light varies: spread by stake over such roots, the coarse
    /// test slab's total erred by 6%, against 1.7%); the split ones share
    /// theirs by stake. `None` without a budget: a photon each, by
    /// roulette below the threshold.
    fn shares(&self, open: &[Open], stats: &mut SplatStats) -> Option<Vec<Option<Share>>> {
        if open.is_empty() {
            return None;
        }
        let times = match (self.until.map(|u| u.completion_samples), self.complete_by) {
            (Some(0), _) | (None, None) => return None,
            (Some(m), _) => m,
            // The rounds handed on: the multiple they chose.
            (None, Some(_)) if stats.reached.completion_samples > 0 => {
                stats.reached.completion_samples
            }
            (None, Some(by)) => {
                // What the rounds timed last (on this open list), else
                // timed now (no round ran).
                let cost = match self.reserve.load(std::sync::atomic::Ordering::Relaxed) {
                    0 => self.completion_cost(open, COST_PROBES) * open.len() as Float,
                    ns => ns as Float,
                };
                let left = by.saturating_duration_since(std::time::Instant::now());
                let m = left.as_nanos() as Float / (cost * COMPLETION_MARGIN).max(1.0);
                m.floor().clamp(1.0, MAX_SAMPLES as Float) as u32
            }
        };
        stats.reached.completion_samples = times;
        // Twice the photons of one each or more: time to spare.
        let wide = times >= 2;
        let r = self.roulette;
        let one = |s: Float| {
            if r > 0.0 {
                (s / r).clamp(MIN_SURVIVAL, 1.0)
            } else {
                1.0
            }
        };
        // (Read once: a few hundred thousand open ones.)
        let stakes = active(&self.photon_stakes(open), wide);
        let split = |i: usize| open[i].depth >= self.options.min_depth;
        let deep: Vec<Float> = (0..open.len())
            .filter(|&i| split(i))
            .filter_map(|i| stakes[i])
            .collect();
        let total = Float::from(times) * sum(&deep, one);
        let unit = unit_for(&deep, total, MAX_SAMPLES);
        let e: Vec<Option<Float>> = (0..open.len())
            .map(|i| {
                stakes[i].map(|s| match unit {
                    Some(u) if split(i) => expected(s, u, MAX_SAMPLES),
                    _ => Float::from(times) * one(s),
                })
            })
            .collect();
        let live: Vec<Float> = e.iter().copied().flatten().collect();
        let offset = Pcg32::new(derive_seed(SEED, self.world.seed), COUNT_STREAM).uniform();
        let mut counts = systematic(&live, offset).into_iter().zip(live);
        Some(
            e.iter()
                .map(|x| {
                    x.and_then(|_| counts.next())
                        .map(|(photons, expected)| Share {
                            photons,
                            expected,
                            wide,
                        })
                })
                .collect(),
        )
    }

    /// Per open sub-triangle, the stakes of the chains its photons may
    /// carry: those always sampled, and the beams still wider than final
    /// above the least depth (sampled with time to spare,
    /// [`Self::complete`]); `None` where it has no such chain.
    fn photon_stakes(&self, open: &[Open]) -> Vec<[Option<Float>; 2]> {
        open.par_iter()
            .map(|o| {
                let mut s = [None, None];
                self.classify(o, |_, class| {
                    let (k, v) = match class {
                        Class::Spread(_) => return,
                        Class::Wide(_, v) => (1, v),
                        Class::Sampled(v) => (0, v),
                    };
                    *s[k].get_or_insert(0.0) += v;
                });
                s
            })
            .collect()
    }

    /// The flux at stake that completing `o` now leaves to photons (its
    /// chains sampled, and its wide beams above the least depth).
    pub(super) fn completion_stake(&self, o: &Open) -> Float {
        let mut stake = 0.0;
        self.classify(o, |_, class| match class {
            Class::Spread(_) => {}
            Class::Wide(_, v) | Class::Sampled(v) => stake += v,
        });
        stake
    }

    /// An open sub-triangle's chains sorted for its completion.
    fn sort(&self, o: &Open) -> Sorted {
        let mut s = Sorted::default();
        self.classify(o, |chain, class| match class {
            Class::Spread(b) => s.beams.push((chain, b)),
            Class::Wide(b, v) => {
                s.wide_stake += v;
                s.wide.push((chain, b));
            }
            Class::Sampled(v) => {
                s.rest.push(chain);
                s.stake += v;
            }
        });
        s
    }

    /// What the completion does with each of an open sub-triangle's
    /// chains, in order, with the flux at stake of those it may sample.
    fn classify(&self, o: &Open, mut f: impl FnMut(u32, Class)) {
        let flux = self.light(o.root).beam_flux(&o.p).luminance();
        let shallow = o.depth < self.options.min_depth;
        for &chain in &o.chains {
            let class = match beam(&o.c, chain) {
                Beam::Seen(b) if b.wide_with_unweighted_corner(self.options.max_edge) => {
                    Class::Sampled(self.stake(flux, &o.c, chain))
                }
                Beam::Seen(b) if shallow && b.width() > b.final_edge(self.options.max_edge) => {
                    Class::Wide(b, self.stake(flux, &o.c, chain))
                }
                Beam::Seen(b) => Class::Spread(b),
                Beam::Dark => Class::Sampled(DARK_STAKE * flux * self.weights[chain as usize]),
                Beam::Mixed => Class::Sampled(self.stake(flux, &o.c, chain)),
            };
            f(chain, class);
        }
    }

    /// Completes an open sub-triangle: its smooth chains as beams, the
    /// rest by seeded photons, its `share` of a budget's (else one, by
    /// roulette below the threshold).
    ///
    /// Above the least depth (a budget ended before the first splits), a
    /// beam still wider than final is sampled too where the completion has
    /// time to spare (twice the photons of one each): spread whole it
    /// assumes the light between its corners lands as at them, a bias
    /// where it does not (2.5x on the plates' roots). Deeper ones are
    /// spread whole (sampled, the ring's error at 4 s doubled), and so is
    /// every beam where one photon is all there is, unless a corner has no
    /// weight (off the image or facing away): such a wide beam, across the
    /// image's border, is sampled (spread whole, the off-image corner's
    /// zero took 15% to 50% of the light of the field water's outer pixels
    /// at 4 s).
    pub(super) fn complete(&self, o: &Open, share: Option<Share>, u: &mut Unit) {
        let light = self.light(o.root);
        let Sorted {
            beams,
            mut rest,
            mut stake,
            wide,
            wide_stake,
        } = self.sort(o);
        let kernel = |chain: u32| o.blur.as_ref().and_then(|k| k.kernel(chain));
        for (chain, b) in &beams {
            self.splat_beam(light, &o.p, b, kernel(*chain), u);
        }
        if share.is_some_and(|s| s.wide) && !wide.is_empty() {
            rest.extend(wide.iter().map(|(c, _)| *c));
            rest.sort_unstable();
            stake += wide_stake;
        } else {
            for (chain, b) in &wide {
                self.splat_beam(light, &o.p, b, kernel(*chain), u);
            }
        }
        if rest.is_empty() {
            return;
        }
        match share {
            Some(s) => {
                u.stats.unresolved += 1;
                let mut rng = Pcg32::new(
                    derive_seed(SEED, self.world.seed) ^ u64::from(o.root),
                    o.key,
                );
                self.photons(o.root, &o.p, &rest, s.photons, s.expected, &mut rng, u);
            }
            None => self.sample(o.root, o.key, &o.p, &rest, stake, u),
        }
    }

    /// The sub-triangle's flux for `chains` by one seeded photon, traced
    /// with probability `stake / roulette` (at least [`MIN_SURVIVAL`]) and
    /// weighted by its inverse: Russian roulette with a seeded pattern.
    pub(super) fn sample(
        &self,
        root: u32,
        key: u64,
        p: &[Vec3; 3],
        chains: &[u32],
        stake: Float,
        u: &mut Unit,
    ) {
        if chains.is_empty() {
            return;
        }
        u.stats.unresolved += 1;
        let mut rng = Pcg32::new(derive_seed(SEED, self.world.seed) ^ u64::from(root), key);
        let survive = if self.roulette > 0.0 {
            (stake / self.roulette).clamp(MIN_SURVIVAL, 1.0)
        } else {
            1.0
        };
        if survive < 1.0 && rng.uniform() >= survive {
            return;
        }
        self.photons(root, p, chains, 1, survive, &mut rng, u);
    }

    /// `n` photons uniform over the sub-triangle `p`, of `expected` on
    /// average: each carries `I(w) |n.w| / d^2 * area / expected` (`Phi =
    /// int_A I(w(x)) T(x) |n.w| / d^2 dA`), splatted where it lands.
    #[allow(clippy::too_many_arguments)]
    fn photons(
        &self,
        root: u32,
        p: &[Vec3; 3],
        chains: &[u32],
        n: u32,
        expected: Float,
        rng: &mut Pcg32,
        u: &mut Unit,
    ) {
        let light = self.light(root);
        let cam = &self.world.scene.camera;
        let e = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let area = 0.5 * e.norm();
        if area <= 0.0 || n == 0 {
            return;
        }
        let normal = e / (2.0 * area);
        let area = area / expected;
        let cell = self.cell(root);
        for _ in 0..n {
            let (a, b) = (rng.uniform().sqrt(), rng.uniform());
            let x = p[0] * (1.0 - a) + p[1] * (a * (1.0 - b)) + p[2] * (a * b);
            // From a point uniform in the light's cell, where it stands
            // for one ([`super::blur`]).
            let from = cell.map(|c| PointLight {
                position: super::blur::uniform_in(c, [rng.uniform(), rng.uniform()]),
                ..*light
            });
            let light = from.as_ref().unwrap_or(light);
            let corner = self.trace_from(light, root, x, &mut u.stats);
            u.stats.points += 1;
            let d = x - light.position;
            let d2 = d.norm_squared();
            let dir = d / d2.sqrt();
            let f = light.intensity_towards(dir) * (area * normal.dot(&dir).abs() / d2);
            for &chain in chains {
                let Some(l) = corner.of(chain) else { continue };
                let (Some(w), Some((x, y))) = (l.seen_weight(), l.raster) else {
                    continue;
                };
                if x >= 0.0 && y >= 0.0 && x < cam.width as Float && y < cam.height as Float {
                    let i = y as u32 * cam.width + x as u32;
                    u.out.push((i, self.textured(l.textured, i, f * w)));
                }
            }
        }
    }
}

/// What the completion does with one chain of an open sub-triangle.
enum Class {
    /// A seen beam, final or below the least depth's: spread.
    Spread(beam::Seen),
    /// A seen beam still wider than final above the least depth, and its
    /// stake: sampled where the completion has time to spare.
    Wide(beam::Seen, Float),
    /// Dark or mixed, or wide with a corner of no weight: sampled, with
    /// its stake.
    Sampled(Float),
}

/// An open sub-triangle's chains, sorted for its completion.
#[derive(Default)]
struct Sorted {
    /// Seen beams, final or below the least depth's: spread.
    beams: Vec<(u32, beam::Seen)>,
    /// Chains to sample, and their stake.
    rest: Vec<u32>,
    stake: Float,
    /// Seen beams still wider than final above the least depth, and their
    /// stake: sampled where the completion has time to spare.
    wide: Vec<(u32, beam::Seen)>,
    wide_stake: Float,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stakes(n: usize) -> Vec<Float> {
        // Stakes over five decades, seeded.
        let mut rng = Pcg32::new(7, 1);
        (0..n)
            .map(|_| (10.0 as Float).powf(5.0 * rng.uniform() - 3.0))
            .collect()
    }

    #[test]
    fn the_unit_spends_the_photons_asked() {
        let stakes = stakes(10_000);
        for total in [40.0, 10_000.0, 300_000.0] {
            let u = unit_for(&stakes, total, MAX_SAMPLES).unwrap();
            let got = sum(&stakes, |s| expected(s, u, MAX_SAMPLES));
            assert!(
                (got / total - 1.0).abs() <= UNIT_TOLERANCE,
                "{total}: {got}"
            );
            // In proportion where neither bound binds.
            for &s in &stakes {
                let e = expected(s, u, MAX_SAMPLES);
                if e > MIN_SURVIVAL && e < MAX_SAMPLES as Float {
                    assert!((e * u / s - 1.0).abs() < 1e-12);
                } else {
                    assert!(e == MIN_SURVIVAL || e == MAX_SAMPLES as Float);
                }
            }
        }
        assert_eq!(unit_for(&[0.0, 0.0], 5.0, MAX_SAMPLES), None);
    }

    /// Each count is the floor or the ceiling of its expectation, they add
    /// up to the total, and over offsets their mean is the expectation
    /// (to the grid of 4096 offsets' resolution).
    #[test]
    fn systematic_counts_are_unbiased_and_exact_in_total() {
        let u = unit_for(&stakes(2000), 3000.0, MAX_SAMPLES).unwrap();
        let e: Vec<Float> = stakes(2000)
            .iter()
            .map(|&s| expected(s, u, MAX_SAMPLES))
            .collect();
        let total: Float = e.iter().sum();
        let offsets = 4096;
        let mut mean = vec![0.0; e.len()];
        for k in 0..offsets {
            let c = systematic(&e, (k as Float + 0.5) / offsets as Float);
            let n: u32 = c.iter().sum();
            assert!((n as Float - total).abs() <= 1.0, "{n} of {total}");
            for (i, (&c, &e)) in c.iter().zip(&e).enumerate() {
                assert!(c as Float == e.floor() || c as Float == e.floor() + 1.0);
                mean[i] += c as Float / offsets as Float;
            }
        }
        for (m, e) in mean.iter().zip(&e) {
            assert!((m - e).abs() <= 1.0 / offsets as Float, "{m} for {e}");
        }
    }
}
