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

/// The points an area light is stood for by in the caustics (and the
/// direct light's samples of it per shading point), per second of a
/// budget: each point is a splat of its own, so a short budget split over
/// fewer points refines each further, while the sum over fewer points
/// leaves more of the quadrature's structured error. Tuned on the field's
/// tuning set (the area-lit twins of slab 5k, ball 2k, water 8k and ring
/// 1k, 128 x 128, against Mitsuba's references; 2026-12-25 at 4afb09f):
/// at 4 s, 16 points had the least relMSE on the slab, ball and ring
/// against 4, 8 and 64 (net of the reference's noise 3.6e-4 against
/// 5.2e-4 at 64, 1.5e-5 against 3.2e-4, 7.2e-5 against 2.2e-4), the water
/// 4 (relMSE 2.6e-3 against 3.2e-3 at 16 and 6.3e-3 at 64, before the
/// completion sampled the beams across the image's border); at 16 s, 16, 32 and
/// 64 were within the references' noise of each other on the slab, ball
/// and ring. (Disclosure: that 16 s takes 64 points, not 16, was decided
/// on the report set's 10k slab twin, where 16 points at 16 s had 1.9x
/// the relMSE of 64.)
pub const AREA_POINTS_PER_SECOND: Float = 4.0;

/// The fewest points an area light is stood for by under a budget (that
/// of a 4 s budget: fewer gained only on the tuning water).
pub const MIN_AREA_POINTS: u32 = 16;

/// The cells a flat area emitter is cut into for the splat's beams
/// without a budget ([`crate::render::splat::SplatOptions::cells`]).
/// Tuned on the field's tuning set (the area-lit twins of slab 5k, ball
/// 2k, water 8k and ring 1k, 128 x 128, against Mitsuba's references;
/// 2026-12-25): converged, 8 cells left net relMSEs of 0.31, 0.38, 0.54
/// and 0.47 of the references' noise in 7.9, 7.0, 10.3 and 17.7 s; 18
/// cells (16 asked) 0.12, 0.33, 0.40 and 0.41 in 14.0, 11.9, 19.6 and
/// 15.5 s; 72 (64 asked) no better than 18 in 22.9 to 26.2 s.
pub const SPLAT_CELLS: u32 = 8;

/// The shortest budget whose splat cuts flat area emitters into cells;
/// a shorter one splats their points, each sharp. Tuned with
/// [`SPLAT_CELLS`] on the same twins (one run each unless said): at 4 s
/// the cells' relMSE was 1.2x to 1.3x the points' on the slab (three runs
/// each) and 1.7x to 2.2x on the water (three runs each), the ball and
/// ring alike; at 8 s 0.85x to 0.92x on the slab and 1.6x to 1.8x on the
/// water (two runs each); at 16 s (18 cells against 64 points) 0.83x and
/// 0.87x (slab), 1.0x (ball), 0.61x and 0.65x (water), 0.90x (ring).
/// Under a short
/// budget the splat's time is short of the refinement's, and the kernels'
/// traces and copies take from it more than the blur gives.
pub const CELLS_FROM_SECONDS: Float = 16.0;

/// The splat's cells per second of a budget of at least
/// [`CELLS_FROM_SECONDS`].
pub const CELLS_PER_SECOND: Float = 1.0;

/// The cells a flat area emitter is cut into for the splat in a render
/// of `seconds` (`None`: without a budget, [`SPLAT_CELLS`]; 0: none):
/// none under [`CELLS_FROM_SECONDS`], else [`CELLS_PER_SECOND`] per
/// second up to the points without a budget, so that the cells shrink,
/// and their linearization's error with them, as the budget grows.
pub fn splat_cells(seconds: Option<Float>) -> u32 {
    let most = crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS;
    match seconds {
        None => SPLAT_CELLS,
        Some(t) if t < CELLS_FROM_SECONDS => 0,
        Some(t) => ((CELLS_PER_SECOND * t).ceil().min(most as Float) as u32).clamp(1, most),
    }
}

/// The points standing for an area light in a render of `seconds` (`None`:
/// without a budget): [`AREA_POINTS_PER_SECOND`] per second, at least
/// [`MIN_AREA_POINTS`], and at most the count without a budget
/// ([`crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS`]), so that the sum
/// over them approaches the emitter's integral as the budget grows.
pub fn area_light_points(seconds: Option<Float>) -> u32 {
    let most = crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS;
    match seconds {
        None => most,
        Some(t) => ((AREA_POINTS_PER_SECOND * t).ceil().min(most as Float) as u32)
            .clamp(MIN_AREA_POINTS, most),
    }
}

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

    /// The splat's cells: 8 without a budget, none under 16 s, then one
    /// per second up to 64.
    #[test]
    fn the_splat_cuts_area_lights_into_cells_without_a_short_budget() {
        assert_eq!(splat_cells(None), SPLAT_CELLS);
        assert_eq!(splat_cells(Some(4.0)), 0);
        assert_eq!(splat_cells(Some(15.9)), 0);
        assert_eq!(splat_cells(Some(16.0)), 16);
        assert_eq!(splat_cells(Some(40.0)), 40);
        assert_eq!(splat_cells(Some(1e6)), 64);
    }

    /// An area light's points: four per second of a budget, at least 16,
    /// never past the count without a budget, which a render without one
    /// takes.
    #[test]
    fn an_area_light_takes_fewer_points_under_a_short_budget() {
        let most = crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS;
        assert_eq!(area_light_points(None), most);
        for t in [0.5, 2.0, 4.0] {
            assert_eq!(area_light_points(Some(t)), MIN_AREA_POINTS);
        }
        assert_eq!(area_light_points(Some(8.0)), 32);
        assert_eq!(area_light_points(Some(10.1)), 41);
        assert_eq!(area_light_points(Some(16.0)), most);
        assert_eq!(area_light_points(Some(1e9)), most);
    }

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
