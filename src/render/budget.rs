//! How a time budget is shared between the splat and the indirect light's
//! two Monte Carlo estimators, from pilots of their noise and cost.
//!
//! The camera's paths and the light trace of the caustics that land and
//! reflect on each have an image relMSE that falls as `1 / t` with the time
//! `t` they get: `r_i(t) = a_i / t`, where `a_i` (relMSE x seconds) is the
//! pilot's predicted relMSE of one unit of work times the unit's measured
//! cost ([`noise_pilot::paths_relmse`] for one path per pixel,
//! [`indirect::reflected_pilot`] for the default photons). For a total
//! time `S T` (a share `S` of the budget `T`), the sum `a_p / t_p + a_l /
//! t_l` is least at
//!
//! `t_i = S T sqrt(a_i) / (sqrt(a_p) + sqrt(a_l))`, where it is
//! `(sqrt(a_p) + sqrt(a_l))^2 / (S T)`
//!
//! (Lagrange; the allocation of stratified sampling by Neyman). `S` is the
//! least share at which that sum is [`NOISE`], within [`MIN_SHARE`] per
//! estimator and, in all, the sum of the fixed shares tuned before for the
//! estimators with work ([`crate::render::splat::PATHS_SHARE`], and
//! [`Indirect::SHARE`] where the light trace has work): the splat keeps
//! the rest, at least what it kept with the fixed shares (on the tuning
//! water, 0.4 of 4 s left its beams unfinished, 3.6% dark). So a scene whose indirect light is
//! faint (a metal ring on a floor, which no path from the floor reaches
//! back through) leaves nearly the whole budget to its caustic, and one
//! whose indirect light is the image's noise (a floor lit through a wavy
//! slab) gives most of [`MAX_SHARE`] to the paths.

use crate::math::Float;

use super::RenderOptions;
use super::indirect::{self, Indirect, ReflectedPilot};
use super::noise_pilot;
use super::world::World;

/// The shares of a time budget the camera's passes (with their paths) and
/// the light trace of the caustics that reflect on are given.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Shares {
    /// The camera's passes' share.
    pub paths: Float,
    /// The light trace's share (0 where it has no work).
    pub traced: Float,
}

/// The predicted indirect relMSE the share of the budget is sized for (a
/// tenth of the field's reference noise at 256 x 256; chosen, not tuned).
pub const NOISE: Float = 1e-5;

/// The least share of an estimator with work.
pub const MIN_SHARE: Float = 0.02;

/// The most the two estimators take together: the sum of the fixed shares
/// tuned before ([`crate::render::splat::PATHS_SHARE`] and
/// [`Indirect::SHARE`]).
pub const MAX_SHARE: Float = crate::render::splat::PATHS_SHARE + Indirect::SHARE;

/// The shares of a `seconds` budget for a render whose camera's paths take
/// the diffuse class (`settings`), the light trace's pilot `pilot` (timed)
/// where it has work: the module's allocation, the paths' pilot run and
/// timed here.
pub fn shares(
    world: &World,
    options: &RenderOptions,
    settings: &Indirect,
    pilot: Option<&ReflectedPilot>,
    seconds: Float,
) -> Shares {
    let cam = &world.scene.camera;
    let pixels = Float::from(cam.width) * Float::from(cam.height);
    // The paths: one path per pixel's relMSE, times a path per pixel's
    // cost (the pilot's wall time over its paths, times the pixels).
    let clock = std::time::Instant::now();
    let v = noise_pilot::paths_relmse(world, options, settings);
    let per_path = clock.elapsed().as_secs_f64() / Float::from(noise_pilot::PILOT_PATHS);
    let a_paths = finite(v * per_path * pixels);
    // The light trace: its relMSE at the default photons, times their cost.
    let a_traced = pilot.map_or(0.0, |p| {
        let default = indirect::Indirect::default_photons(pixels as u64) as Float;
        let per_photon = p.seconds / p.photons as Float;
        finite(p.traced * default * per_photon)
    });
    allocate(a_paths, pilot.is_some().then_some(a_traced), seconds)
}

/// The module's allocation of a `seconds` budget for the costs `a_paths`
/// and `a_traced` (relMSE x seconds; `None`: no light trace).
pub fn allocate(a_paths: Float, a_traced: Option<Float>, seconds: Float) -> Shares {
    let (sp, sl) = (a_paths.sqrt(), a_traced.unwrap_or(0.0).sqrt());
    let sum = sp + sl;
    let most = if a_traced.is_some() {
        MAX_SHARE
    } else {
        crate::render::splat::PATHS_SHARE
    };
    let total = if sum > 0.0 && seconds > 0.0 {
        (sum * sum / (NOISE * seconds)).min(most)
    } else {
        0.0
    };
    let split = |s: Float| if sum > 0.0 { total * s / sum } else { 0.0 };
    Shares {
        paths: split(sp).max(MIN_SHARE),
        traced: a_traced.map_or(0.0, |_| split(sl).max(MIN_SHARE)),
    }
}

/// `x` where finite and positive, else 0.
fn finite(x: Float) -> Float {
    if x.is_finite() && x > 0.0 { x } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The allocation minimises the predicted sum `a_p / t_p + a_l / t_l`
    /// at its total: moving a little time either way raises it; a scene
    /// without indirect noise gets the least shares; the total is capped at
    /// the fixed shares' of the estimators with work.
    #[test]
    fn the_allocation_is_the_least_sum_and_its_limits_hold() {
        let (ap, al, t) = (4e-5, 1e-5, 4.0);
        let s = allocate(ap, Some(al), t);
        let total = s.paths + s.traced;
        assert!(total <= MAX_SHARE + 1e-12 && total > 0.5, "{s:?}");
        assert!((s.paths / s.traced - 2.0).abs() < 1e-9, "{s:?}");
        let sum = |tp: Float| ap / (tp * t) + al / ((total - tp) * t);
        for d in [-0.01, 0.01] {
            assert!(sum(s.paths + d) > sum(s.paths), "{d}");
        }
        let none = allocate(0.0, Some(0.0), t);
        assert_eq!((none.paths, none.traced), (MIN_SHARE, MIN_SHARE));
        let no_trace = allocate(1e-3, None, t);
        let paths = crate::render::splat::PATHS_SHARE;
        assert_eq!((no_trace.paths, no_trace.traced), (paths, 0.0));
        // Below the cap the total is the least one at which the predicted
        // sum is NOISE.
        let small = allocate(1e-5, Some(0.0), 16.0);
        assert!(
            small.paths > MIN_SHARE && small.paths < MAX_SHARE,
            "{small:?}"
        );
        let predicted = 1e-5 / (small.paths * 16.0);
        assert!((predicted - NOISE).abs() < 1e-12, "{small:?}");
    }
}
