//! How a time budget is shared between the splat and the indirect light's
//! two Monte Carlo estimators, from pilots of their noise and cost.
//!
//! The camera's paths and the light trace of the caustics that land and
//! reflect on each have an image relMSE that falls as `1 / t` with the time
//! `t` they get: `r_i(t) = a_i / t`, where `a_i` (relMSE x seconds) is the
//! pilot's predicted relMSE of one unit of work times the unit's measured
//! cost ([`noise_pilot::paths_relmse`] for one path per pixel,
//! [`indirect::reflected_pilot`] for the default photons). Each gets its
//! fixed share `f_i` of the budget `T` ([`crate::render::splat::PATHS_SHARE`],
//! [`Indirect::SHARE`]: tuned together on the field's tuning set), less
//! where the pilot predicts its error negligible there:
//!
//! `s_i = clamp(a_i / (NOISE T), MIN_SHARE, f_i)`,
//!
//! the share at which its predicted relMSE is [`NOISE`]. The splat keeps
//! the rest. So a scene whose indirect light is faint (a metal ring on a
//! floor, which no path from the floor reaches back through: its band is
//! upright) leaves nearly the whole budget to its caustic, and the others
//! keep the tuned shares. (Moving time between the two by Neyman's
//! allocation, `t_i ~ sqrt(a_i)`, raised the tuning slab's error 1.3x to
//! 1.4x at 4 s and 16 s: the pilots' costs are not that exact.)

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
    /// The camera's paths' pilot: relMSE x seconds of one path per pixel
    /// over the image (`a` of the module's `r(t) = a / t`), which the
    /// splat's rounds weigh against theirs
    /// ([`crate::render::splat::Handoff`]).
    pub paths_cost: Float,
}

/// The predicted relMSE below which an estimator's share is cut (about a
/// seventieth of the field's reference noise at 256 x 256; chosen, not
/// tuned).
pub const NOISE: Float = 1e-5;

/// The least share of an estimator with work.
pub const MIN_SHARE: Float = 0.02;

/// The shares of a `seconds` budget for a render whose camera's paths take
/// the diffuse class (`settings`), the light trace's pilot `pilot` (timed)
/// where it has work: the module's rule, the paths' pilot run and timed
/// here.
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
    let a_traced = pilot.map(|p| {
        let default = indirect::Indirect::default_photons(pixels as u64) as Float;
        let per_photon = p.seconds / p.photons as Float;
        finite(p.traced * default * per_photon)
    });
    allocate(a_paths, a_traced, seconds)
}

/// The module's rule for a `seconds` budget and the costs `a_paths` and
/// `a_traced` (relMSE x seconds; `None`: no light trace).
pub fn allocate(a_paths: Float, a_traced: Option<Float>, seconds: Float) -> Shares {
    let share = |a: Float, fixed: Float| {
        if seconds > 0.0 {
            (a / (NOISE * seconds)).clamp(MIN_SHARE, fixed)
        } else {
            fixed
        }
    };
    Shares {
        paths: share(a_paths, crate::render::splat::PATHS_SHARE),
        traced: a_traced.map_or(0.0, |a| share(a, Indirect::SHARE)),
        paths_cost: a_paths,
    }
}

/// `x` where finite and positive, else 0.
fn finite(x: Float) -> Float {
    if x.is_finite() && x > 0.0 { x } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A component keeps its fixed share where its predicted error there
    /// is above NOISE, takes the share that predicts NOISE below it, and
    /// at least the least share; without a light trace it gets none.
    #[test]
    fn each_share_is_the_fixed_one_unless_the_pilot_finds_it_idle() {
        use crate::render::splat::PATHS_SHARE;
        let t = 4.0;
        let busy = allocate(1e-3, Some(1e-3), t);
        assert_eq!((busy.paths, busy.traced), (PATHS_SHARE, Indirect::SHARE));
        let idle = allocate(0.0, Some(0.0), t);
        assert_eq!((idle.paths, idle.traced), (MIN_SHARE, MIN_SHARE));
        let some = allocate(4e-6, None, t);
        assert!(
            some.paths > MIN_SHARE && some.paths < PATHS_SHARE,
            "{some:?}"
        );
        assert!((4e-6 / (some.paths * t) - NOISE).abs() < 1e-12, "{some:?}");
        assert_eq!(some.traced, 0.0);
    }
}
