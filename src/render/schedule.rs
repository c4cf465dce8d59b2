//! Scheduling, written once for every integrator: the image's tiles, the
//! progressive passes, the time budget and the stop flag (Ctrl-C).
//!
//! Work is split into fixed units (tiles of a pass, root triangles of the
//! splat, batches of the light tracer) whose results are added in a fixed
//! order, so that no image depends on the thread count or on the order in
//! which units finish.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::math::Float;

/// Where a render stopped early, in the fixed order of its work: the
/// image depends on nothing else, so a render told to stop at the same
/// point ([`Schedule::until`]) gives the same image bit for bit. Work in
/// flight when the stop came (a tile, a group of beams) is dropped, not
/// kept half done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopPoint {
    /// The stop came during the setup: nothing was rendered.
    pub setup: bool,
    /// Photon batches of the splat's light-traced tail done (of the part's).
    pub tail_batches: u64,
    /// Chunks of the splat's root triangles made.
    pub root_chunks: u64,
    /// Groups of the splat's refinement rounds split.
    pub groups: u64,
    /// Chunks of the splat's completion of what was open done (none once
    /// the rounds were stopped: what is open then is dropped).
    pub completion_chunks: u64,
    /// Under a budget, the photons of the splat's completion as a
    /// multiple of one per open sub-triangle (roulette aside), spread in
    /// proportion to the stakes (0: the completion of a render without a
    /// budget, or none reached).
    #[serde(default)]
    pub completion_samples: u32,
    /// Photon batches of the light-traced indirect light done (of the part's).
    #[serde(default)]
    pub indirect_batches: u64,
    /// Camera tiles done, pass by pass (a pass's tiles in their order).
    pub tiles: u64,
}

/// When a render stops: a budget of passes, of seconds, a stop flag, and
/// a stop point to render to.
#[derive(Clone, Debug)]
pub struct Schedule {
    /// When the render started (setup included).
    pub start: Instant,
    /// Progressive passes to run at most.
    pub passes: u32,
    /// Stop once this many seconds have passed since `start`.
    pub seconds: Option<Float>,
    /// Stop once this flag is raised.
    pub stop: Option<Arc<AtomicBool>>,
    /// Stop where an interrupted render stopped (its [`StopPoint`]).
    pub until: Option<StopPoint>,
}

impl Schedule {
    /// A schedule starting now.
    pub fn new(passes: u32, seconds: Option<Float>, stop: Option<Arc<AtomicBool>>) -> Self {
        Schedule {
            start: Instant::now(),
            passes: passes.max(1),
            seconds,
            stop,
            until: None,
        }
    }

    /// True once the stop flag is raised (Ctrl-C): every stage stops at
    /// its next unit of work.
    pub fn interrupted(&self) -> bool {
        raised(self.stop.as_deref())
    }

    /// True once the time budget is spent or the stop flag raised.
    pub fn should_stop(&self) -> bool {
        should_stop(self.start, self.seconds, self.stop.as_deref())
    }

    /// Seconds since the start.
    pub fn elapsed(&self) -> Float {
        self.start.elapsed().as_secs_f64()
    }

    /// The schedule of the stages after a setup of `setup` seconds: it
    /// starts when the setup ended and its budget is what the setup left
    /// (none once the setup took it all), so that the stages' shares are
    /// shares of the rest and the budget still ends when it did.
    pub fn after(&self, setup: Float) -> Schedule {
        let setup = setup.max(0.0);
        Schedule {
            start: self.start + std::time::Duration::from_secs_f64(setup),
            seconds: self.seconds.map(|t| (t - setup).max(0.0)),
            ..self.clone()
        }
    }
}

/// True once `seconds` have passed since `start` or `stop` is raised: the
/// end of a progressive render (checked between passes) or of a light
/// trace (between rounds of batches).
pub fn should_stop(start: Instant, seconds: Option<Float>, stop: Option<&AtomicBool>) -> bool {
    seconds.is_some_and(|s| start.elapsed().as_secs_f64() >= s) || raised(stop)
}

/// True once the stop flag `stop` (Ctrl-C) is raised: the one check of it
/// that every stage makes at its next unit of work.
pub fn raised(stop: Option<&AtomicBool>) -> bool {
    stop.is_some_and(|f| f.load(Ordering::SeqCst))
}

/// The top-left pixels of the `ts x ts` tiles of a `w x h` image, row by row.
pub fn tile_origins(w: u32, h: u32, ts: u32) -> Vec<(u32, u32)> {
    (0..h.div_ceil(ts))
        .flat_map(|ty| (0..w.div_ceil(ts)).map(move |tx| (tx * ts, ty * ts)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_cover_the_image_once() {
        let (w, h, ts) = (37, 20, 16);
        let mut seen = vec![0u32; (w * h) as usize];
        for (x0, y0) in tile_origins(w, h, ts) {
            for y in y0..(y0 + ts).min(h) {
                for x in x0..(x0 + ts).min(w) {
                    seen[(y * w + x) as usize] += 1;
                }
            }
        }
        assert!(seen.iter().all(|&n| n == 1));
    }

    #[test]
    fn the_stages_after_the_setup_share_what_it_left() {
        let s = Schedule::new(1, Some(4.0), None);
        let after = s.after(1.5);
        assert_eq!(after.seconds, Some(2.5));
        let end = |s: &Schedule| s.start + std::time::Duration::from_secs_f64(s.seconds.unwrap());
        assert_eq!(end(&after), end(&s));
        assert_eq!(s.after(6.0).seconds, Some(0.0));
        assert_eq!(Schedule::new(1, None, None).after(1.0).seconds, None);
    }

    #[test]
    fn a_raised_flag_or_a_spent_budget_stops() {
        let flag = Arc::new(AtomicBool::new(false));
        let s = Schedule::new(1, None, Some(flag.clone()));
        assert!(!s.should_stop());
        flag.store(true, Ordering::SeqCst);
        assert!(s.should_stop());
        assert!(Schedule::new(1, Some(0.0), None).should_stop());
    }
}
