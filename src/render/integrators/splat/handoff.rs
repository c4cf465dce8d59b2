//! Under a budget, when the splat's rounds stop and hand the rest of their
//! share to the camera's passes.
//!
//! The budget gives the splat a fixed share ([`super::PATHS_SHARE`] left to
//! the passes where they trace paths). Where the caustic converges early
//! (the water seen from under its surface: its splat alone at 1 s is
//! within a relMSE of 9e-6 of its converged image), the image's error is
//! the paths' noise, and each further round takes off almost nothing.
//!
//! After each round the splat compares two rates (relMSE per second):
//!
//! - **the rounds'**: stopped now, the completion of what is open leaves
//!   an error `E_s = V / m` with `m` photons for each one of a
//!   completion by one each, of relMSE `V` (estimated by completing a
//!   sample twice with independent photons: `E|A - B|^2 = 2 Var`); the
//!   next round is taken to halve it (one halving of the threshold) in
//!   the last round's time `dt`: `E_s / (2 dt)`;
//! - **the passes'**: their paths' relMSE `a / t` after `t` seconds
//!   (the pilot's, [`crate::render::budget`]) falls at `a / t^2`.
//!
//! The rounds stop once theirs is the smaller, and the completion takes
//! the multiple `m` that minimises `V / m + a / (t + L - m c)` (`L` the
//! share's seconds left, `c` a completion by one each):
//! `m = (t + L) / (c + sqrt(a c / V))`, between 1 and what `L` allows. The rest
//! goes to the passes. Nothing changes the completion's unbiasedness:
//! only how far the rounds split and how many photons complete them.

use std::sync::atomic::Ordering::Relaxed;

use crate::math::Float;
use crate::render::compare::relmse_term;
use crate::render::exact::ExactFilm;
use crate::render::film::Film;

use super::complete::MAX_SAMPLES;
use super::{COMPLETION_MARGIN, COST_PROBES, Ctx, Open, SplatStats};

/// Under a budget, what the camera's passes would do with the time the
/// splat's rounds leave them: their paths' pilot and the seconds the
/// passes have now.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Handoff {
    /// relMSE x seconds of the passes' paths, `a` of `a / t`
    /// ([`crate::render::budget::Shares::paths_cost`]).
    pub paths_cost: Float,
    /// The seconds of the budget the passes have.
    pub passes_seconds: Float,
}

/// The bits the second completion of the noise's sample flips in each
/// key, its photons' stream (`Pcg32` shifts the stream left by one: they
/// stay inside it). A key, `4 * parent + child + 1`, stays below `2^34`
/// at the 16 splits `--splat-depth` allows at most.
const TWIN_STREAM: u64 = 0x2aaa << 48;

impl Handoff {
    /// The passes' rate after `extra` seconds more: `a / t^2`, relMSE per
    /// second.
    fn rate(&self, extra: Float) -> Float {
        let t = self.passes_seconds + extra;
        self.paths_cost / (t * t).max(Float::MIN_POSITIVE)
    }

    /// The completion's multiple of one photon each that least adds its
    /// error `noise / m` to the passes' `a / (t + left - m cost)`, between
    /// 1 and `room`.
    fn multiple(&self, noise: Float, cost: Float, left: Float, room: Float) -> Float {
        // (Where its derivative `-V / m^2 + a c / (t + L - m c)^2` is zero.)
        let m = (self.passes_seconds + left) / (cost + (self.paths_cost * cost / noise).sqrt());
        if m.is_finite() {
            m.floor().clamp(1.0, room)
        } else {
            room
        }
    }
}

impl Ctx<'_, '_> {
    /// After a round of `seconds`, with `open` left: true where the rounds
    /// hand on (the module's rule), with the completion's multiple in the
    /// stop point and the seconds handed on counted in `stats`. False without a
    /// [`Handoff`] (no budget, a replay, or passes without paths).
    pub(super) fn hand_on(
        &self,
        open: &[Open],
        film: &ExactFilm,
        seconds: Float,
        stats: &mut SplatStats,
    ) -> bool {
        let (Some(h), Some(by)) = (self.handoff, self.complete_by) else {
            return false;
        };
        // What the last round timed: completing `open` by one photon each.
        let cost = self.reserve.load(Relaxed) as Float * 1e-9;
        // (A sub-triangle above the least depth would spread its wide
        // beams whole, an error that the photons' noise does not show.)
        let shallow = |o: &Open| o.depth < self.options.min_depth;
        if open.is_empty() || cost <= 0.0 || open.iter().any(shallow) {
            return false;
        }
        let left = by
            .saturating_duration_since(std::time::Instant::now())
            .as_secs_f64();
        let room = (left / (cost * COMPLETION_MARGIN))
            .floor()
            .clamp(1.0, Float::from(MAX_SAMPLES));
        let noise = self.completion_noise(open, COST_PROBES, &film.to_film());
        let m = h.multiple(noise, cost, left, room);
        let handed = (left - m * cost * COMPLETION_MARGIN).max(0.0);
        if 0.5 * noise / m / seconds.max(1e-9) >= h.rate(handed) {
            return false;
        }
        // (The completion's multiple, in the stop point a replay reads.)
        stats.reached.completion_samples = m as u32;
        stats.handed_on = handed;
        stats.handoff_noise = noise / m;
        true
    }

    /// The image relMSE that completing `open` by one photon each leaves:
    /// `probes` evenly spaced ones completed twice with independent
    /// photons, `sum_p |A_p - B_p|^2 / (2 (v_p^2 + 0.01))` over the pixels
    /// ([`relmse_term`])
    /// and channels (`v` the image so far plus the sample's mean: the
    /// relMSE's weights, from below where the rest of what is open or
    /// other light adds to it), times `open / probes`, over the pixels and
    /// channels.
    pub(super) fn completion_noise(&self, open: &[Open], probes: usize, film: &Film) -> Float {
        let probes = open.len().min(probes);
        if probes == 0 {
            return 0.0;
        }
        // Per pixel and channel: A - B, and the image so far plus the
        // sample's mean (A + B) / 2.
        let mut diff = vec![[0.0; 3]; film.pixels.len()];
        let mut value: Vec<[Float; 3]> = film.pixels.iter().map(|v| v.0).collect();
        for (stream, sign) in [(0, 1.0), (TWIN_STREAM, -1.0)] {
            for (_, u) in self.complete_probes(open, probes, stream) {
                for (i, v) in u.out {
                    let i = i as usize;
                    for c in 0..3 {
                        diff[i][c] += sign * v.0[c];
                        value[i][c] += 0.5 * v.0[c];
                    }
                }
            }
        }
        let sum: Float = diff
            .iter()
            .zip(&value)
            .map(|(d, v)| (0..3).map(|c| relmse_term(d[c], 0.0, v[c])).sum::<Float>())
            .sum();
        let samples = 3.0 * film.pixels.len() as Float;
        0.5 * sum * (open.len() as Float / probes as Float) / samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The completion's multiple is the least of `V / m + a / (t + L - m
    /// c)` over the integers it may take, and the passes' rate is `a /
    /// t^2`.
    #[test]
    fn the_multiple_minimises_the_sum_of_the_two_errors() {
        let h = Handoff {
            paths_cost: 4e-3,
            passes_seconds: 1.2,
        };
        assert!((h.rate(0.8) - 4e-3 / 4.0).abs() < 1e-15);
        let cases: [(Float, Float, Float); 3] =
            [(1e-4, 0.01, 2.0), (5e-2, 0.002, 2.5), (1e-6, 0.05, 1.0)];
        for (noise, cost, left) in cases {
            let room = (left / cost).floor().min(Float::from(MAX_SAMPLES));
            let total = |m: Float| noise / m + h.paths_cost / (h.passes_seconds + left - m * cost);
            let best = (1..=room as u32)
                .map(Float::from)
                .min_by(|a, b| total(*a).total_cmp(&total(*b)))
                .unwrap();
            let m = h.multiple(noise, cost, left, room);
            // The continuous optimum floored: within one of the best.
            assert!(
                (m - best).abs() <= 1.0,
                "{noise} {cost} {left}: {m} vs {best}"
            );
            assert!(
                total(m) <= total(best) * 1.001,
                "{m}: {} vs {}",
                total(m),
                total(best)
            );
        }
    }
}
