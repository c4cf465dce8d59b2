//! The refinement of the splat's beams, in three phases of fixed chunks:
//! the roots, then rounds of splits by falling thresholds of flux at
//! stake (the global order under a budget; without one exactly at the
//! tolerance's floor), then the completion of what is still open
//! ([`super::complete`]); and the tests of geometry that split a sub-triangle
//! beyond what its corners say (near a mesh's border, wide on the image,
//! landing wide). A stop (Ctrl-C, or the stop point to render to) leaves
//! each phase at a count of chunks or groups, dropping the one in flight.

use rayon::prelude::*;

use crate::math::{Float, Vec3};
use crate::scene::PointLight;

use super::beam::Corners;
use super::shared::Shared;
use super::{
    BORDER_REACH, COST_PROBES, Ctx, GROUP, Open, Policy, ROOTS_PER_CHUNK, SplatStats, Unit,
    max_open,
};
use crate::render::exact::ExactFilm;

/// How a round of splits ended.
enum RoundEnd {
    /// Every selected sub-triangle split: the next round.
    Next,
    /// A budget or a replayed stop point ended the rounds; what is open is
    /// completed.
    Stop,
    /// A stop that drops the work in flight.
    Halt,
}

impl Ctx<'_, '_> {
    /// The roots, then rounds of splits by falling thresholds, then the
    /// completion of what is still open.
    pub(super) fn refine(&self, film: &mut ExactFilm, stats: &mut SplatStats, scale: Float) {
        let fixed = self.complete_by.is_none();
        let mut open: Vec<Open> = Vec::new();
        let ids: Vec<u32> = (0..self.roots.len() as u32)
            .filter(|&r| self.part.owns(u64::from(r)))
            .collect();
        let shared = self.share_corners(&ids, stats);
        // Stopped (Ctrl-C or the stop point): what is open is dropped, not
        // completed, and no work in flight is kept half done.
        let mut halted = self.refine_roots(&shared, &ids, film, stats, &mut open);
        let scale = if scale > 0.0 || halted {
            scale
        } else {
            self.roots_scale(&shared, &open)
        };
        drop(shared);
        let floor = if fixed {
            self.options.tolerance * scale
        } else {
            1e-12 * scale
        };
        stats.threshold = self.rounds(film, stats, &mut open, scale, floor, &mut halted);
        stats.open = open.len() as u64;
        if halted {
            return;
        }
        self.complete_all(open, film, stats);
    }

    /// The roots of this part (`ids`), chunk by chunk, into `open`;
    /// `true` if a stop came first.
    fn refine_roots(
        &self,
        shared: &Shared,
        ids: &[u32],
        film: &mut ExactFilm,
        stats: &mut SplatStats,
        open: &mut Vec<Open>,
    ) -> bool {
        for chunk in ids.chunks(ROOTS_PER_CHUNK) {
            let n = stats.reached.root_chunks;
            if self.halted(|u| n >= u.root_chunks) {
                return true;
            }
            for u in self.root_units(shared, chunk) {
                absorb(film, stats, open, u);
            }
            stats.reached.root_chunks += 1;
        }
        false
    }

    /// The scale of the stakes when the census saw nothing: the roots' own
    /// stakes per pixel, summed per root and then over all the roots in
    /// their order (a part traces the others' roots for it, so that every
    /// part has the same).
    fn roots_scale(&self, shared: &Shared, open: &[Open]) -> Float {
        let cam = &self.world.scene.camera;
        let mut per_root = vec![0.0; self.roots.len()];
        let mut add = |open: &[Open]| {
            for o in open.iter().filter(|o| o.error.is_finite()) {
                per_root[o.root as usize] += o.error;
            }
        };
        add(open);
        let others: Vec<u32> = (0..self.roots.len() as u32)
            .filter(|&r| !self.part.owns(u64::from(r)))
            .collect();
        for chunk in others.chunks(ROOTS_PER_CHUNK) {
            for u in self.root_units(shared, chunk) {
                add(&u.open);
            }
        }
        per_root.iter().sum::<Float>() / (cam.width as Float * cam.height as Float)
    }

    /// A replay of a stop in the completion: the budget ended the rounds
    /// after this many groups (at a round's start, or part way).
    fn replay_ended(&self, groups: u64) -> bool {
        self.until
            .is_some_and(|u| u.completion_samples > 0 && groups >= u.groups)
    }

    /// Rounds of splits of the open sub-triangles whose stake is at least a
    /// threshold that halves from the largest stake down to `floor`; the
    /// last threshold. Sets `halted` on a stop that drops the work.
    fn rounds(
        &self,
        film: &mut ExactFilm,
        stats: &mut SplatStats,
        open: &mut Vec<Open>,
        scale: Float,
        floor: Float,
        halted: &mut bool,
    ) -> Float {
        let mut theta = open.iter().map(|o| o.error).fold(0.0, Float::max);
        while !*halted && !open.is_empty() && scale > 0.0 && !self.stopped() {
            if self.replay_ended(stats.reached.groups) {
                break;
            }
            let take = |o: &Open| o.error >= theta && theta >= floor;
            if !open.iter().any(take) {
                if theta < floor {
                    break;
                }
                theta *= 0.5;
                continue;
            }
            let selected = self.select(open, &take);
            let clock = std::time::Instant::now();
            match self.split_round(film, stats, open, selected, theta.max(floor), floor) {
                RoundEnd::Next => {
                    let seconds = clock.elapsed().as_secs_f64();
                    if self.hand_on(open, film, seconds, stats) {
                        break;
                    }
                }
                RoundEnd::Stop => break,
                RoundEnd::Halt => {
                    *halted = true;
                    break;
                }
            }
            // (Never below the floor: the last round splits at the floor
            // itself, whatever the largest stake was.)
            let top = open.iter().map(|o| o.error).fold(0.0, Float::max);
            theta = (0.5 * theta).min(top).max(floor);
        }
        theta
    }

    /// The open sub-triangles `take` selects, taken out of `open`, in the
    /// order a round splits them. Under a budget the round may end part
    /// way: the largest stakes first (in a total order, so that a stop
    /// point replays it). Without one every selected sub-triangle splits,
    /// and the exact sums do not depend on the order.
    ///
    /// The forced round's stakes are all infinite: its roots go by the flux
    /// their completion would leave to photons, so that a budget ending in
    /// it leaves unsplit those whose beams are spread as well whole (ranked
    /// only there: the other rounds sort in place).
    fn select(&self, open: &mut Vec<Open>, take: &dyn Fn(&Open) -> bool) -> Vec<Open> {
        let fixed = self.complete_by.is_none();
        // (In place: the open list may hold a million sub-triangles.)
        let mut selected = Vec::with_capacity(open.iter().filter(|o| take(o)).count());
        selected.extend(open.extract_if(.., |o| take(o)));
        let order = |a: &Open, b: &Open| {
            b.error
                .total_cmp(&a.error)
                .then(a.root.cmp(&b.root))
                .then(a.key.cmp(&b.key))
        };
        if !fixed && selected.iter().any(|o| o.error.is_infinite()) {
            let mut keyed: Vec<(Float, Open)> = selected
                .into_par_iter()
                .map(|o| {
                    let rank = if o.error.is_infinite() {
                        self.completion_stake(&o)
                    } else {
                        0.0
                    };
                    (rank, o)
                })
                .collect();
            keyed.par_sort_unstable_by(|(ra, a), (rb, b)| {
                b.error
                    .total_cmp(&a.error)
                    .then(rb.total_cmp(ra))
                    .then(order(a, b))
            });
            selected = keyed.into_iter().map(|(_, o)| o).collect();
        } else if !fixed {
            selected.sort_unstable_by(order);
        }
        selected
    }

    /// One round: `selected` split in groups of [`GROUP`] (a full queue
    /// sends the rest depth first, down to `local`), their children into
    /// `open`, with the completion's time reserved after each group.
    fn split_round(
        &self,
        film: &mut ExactFilm,
        stats: &mut SplatStats,
        open: &mut Vec<Open>,
        selected: Vec<Open>,
        local: Float,
        floor: Float,
    ) -> RoundEnd {
        let fixed = self.complete_by.is_none();
        // A full queue: the rest of the work goes depth first.
        let policy = if open.len() + 4 * selected.len() > max_open(self.weights.len()) {
            Policy::Local(if fixed { floor } else { local })
        } else {
            Policy::Queue
        };
        // The completion's cost per open sub-triangle, and per selected
        // one should the round end part way: the same, but in the forced
        // round, where nothing else is open: the roots are timed on a few
        // of themselves, and what they leave open after the first group.
        let forced = open.is_empty();
        let mut per_open = self.completion_cost(open, COST_PROBES);
        let mut per_left = if forced {
            self.completion_cost(&selected, COST_PROBES / 8)
        } else {
            per_open
        };
        let mut untimed = forced;

        stats.rounds += 1;
        let mut selected = selected.into_iter();
        loop {
            let group: Vec<Open> = selected.by_ref().take(GROUP).collect();
            if group.is_empty() {
                return RoundEnd::Next;
            }
            let n = stats.reached.groups;
            if self.replay_ended(n) {
                open.extend(group);
                open.extend(selected);
                return RoundEnd::Stop;
            }
            if self.halted(|u| n >= u.groups) {
                return RoundEnd::Halt;
            }
            let units: Vec<Unit> = group
                .into_par_iter()
                .map(|o| {
                    let mut u = Unit::default();
                    self.split(o, policy, &mut u);
                    u
                })
                .collect();
            // Interrupted while the group was split: it is dropped (its
            // depth-first splits may have stopped part way).
            if self.halted(|_| false) {
                return RoundEnd::Halt;
            }
            for u in units {
                absorb(film, stats, open, u);
            }
            stats.reached.groups += 1;
            // (Timed just now: not again before a stop.)
            let mut timed = false;
            if untimed && !fixed && !open.is_empty() {
                per_open = self.completion_cost(open, COST_PROBES / 4);
                (untimed, timed) = (false, true);
            }
            let reserve = |open: &[Open], per_open: Float, per_left: Float, left: usize| {
                self.reserve.store(
                    (per_open * open.len() as Float + per_left * left as Float) as u64,
                    std::sync::atomic::Ordering::Relaxed,
                )
            };
            reserve(open, per_open, per_left, selected.len());
            // Before stopping for the completion's time, its cost is timed
            // again on what is open now: the children of the round's splits
            // cost less to complete than the open list it was timed on
            // (outside the forced round, the ones left in it too).
            if self.stopped() && !fixed && !timed {
                per_open = self.completion_cost(open, COST_PROBES);
                if !forced {
                    per_left = per_open;
                }
                reserve(open, per_open, per_left, selected.len());
            }
            if self.stopped() {
                open.extend(selected);
                return RoundEnd::Stop;
            }
        }
    }

    /// The roots `chunk` (indices into `roots`), each traced at its
    /// corners and made: what is final splatted, the rest open.
    fn root_units(&self, shared: &Shared, chunk: &[u32]) -> Vec<Unit> {
        let all: Vec<u32> = (0..self.weights.len() as u32).collect();
        chunk
            .par_iter()
            .map(|&root| {
                let mut u = Unit::default();
                u.stats.roots = 1;
                let p = self.world.scene.triangles[self.roots[root as usize].1 as usize].p;
                let c: Corners =
                    std::array::from_fn(|k| self.root_corner(shared, root, k, &mut u.stats));
                let blur = self.root_blur(root, &mut u.stats);
                self.make(root, 0, 0, p, c, &all, &blur, Policy::Queue, &mut u);
                u
            })
            .collect()
    }

    /// Under a budget, the wall time in nanoseconds of completing one open
    /// sub-triangle on all threads: `probes` evenly spaced ones of
    /// `open` are completed and thrown away, once to warm the caches (cold,
    /// the estimate was twice the time taken) and once timed, each probe by
    /// itself, their sum shared by the threads (the wall time of the whole
    /// batch, a few milliseconds, varied 1.5 times from one batch to the
    /// next with the threads' waking), plus the time of adding their
    /// splats to a scratch image on one thread, as the completion does.
    /// Zero without a budget.
    pub(super) fn completion_cost(&self, open: &[Open], probes: usize) -> Float {
        let probes = open.len().min(probes);
        if self.complete_by.is_none() || probes == 0 {
            return 0.0;
        }
        let run = || -> (u128, Vec<Unit>) {
            let done = self.complete_probes(open, probes, 0);
            let ns = done.iter().map(|(ns, _)| ns).sum();
            (ns, done.into_iter().map(|(_, u)| u).collect())
        };
        // The serial part: adding the splats to the image (a scratch one,
        // its pages touched by the warming run's).
        let mut scratch = crate::render::exact_film(self.world);
        let mut add = |units: Vec<Unit>| {
            let start = std::time::Instant::now();
            for u in units {
                for (i, v) in u.out {
                    scratch.add(i as usize, v);
                }
            }
            start.elapsed().as_nanos()
        };
        add(run().1);
        let (parallel, units) = run();
        let serial = add(units);
        (parallel as Float / rayon::current_num_threads().max(1) as Float + serial as Float)
            / probes as Float
    }

    /// `probes` evenly spaced ones of `open` completed by one photon each
    /// (by roulette below the threshold) and thrown away, each with its
    /// wall time in nanoseconds; `stream` flips the bits of each one's key
    /// that seed its photons (0: their own photons).
    pub(super) fn complete_probes(
        &self,
        open: &[Open],
        probes: usize,
        stream: u64,
    ) -> Vec<(u128, Unit)> {
        (0..probes)
            .into_par_iter()
            .map(|k| {
                let o = &open[k * open.len() / probes];
                let start = std::time::Instant::now();
                let mut u = Unit::default();
                if stream == 0 {
                    self.complete(o, None, &mut u);
                } else {
                    let twin = Open {
                        key: o.key ^ stream,
                        c: o.c.clone(),
                        chains: o.chains.clone(),
                        blur: o.blur.clone(),
                        ..*o
                    };
                    self.complete(&twin, None, &mut u);
                }
                (start.elapsed().as_nanos(), u)
            })
            .collect()
    }

    /// True when a corner's path passes within [`BORDER_REACH`] beam widths
    /// (as seen from the light) of an open mesh's border.
    pub(super) fn near_border(&self, light: &PointLight, p: &[Vec3; 3], c: &Corners) -> bool {
        let margin = c.iter().map(|x| x.margin).fold(Float::INFINITY, Float::min);
        if margin.is_infinite() {
            return false;
        }
        let o = light.position;
        let near = p
            .iter()
            .map(|x| (x - o).norm())
            .fold(Float::INFINITY, Float::min);
        let width = (0..3)
            .map(|i| (p[i] - p[(i + 1) % 3]).norm())
            .fold(0.0, Float::max);
        margin < BORDER_REACH * width / near.max(1e-300)
    }

    /// True when the camera's image of the sub-triangle `p` itself (not of
    /// its landings) is wider than `dark_edge` pixels: light may still pass
    /// between its corners (past the edge of an occluder) unseen by them.
    pub(super) fn seen_wide(&self, p: &[Vec3; 3]) -> bool {
        let cam = &self.world.scene.camera;
        let [Some(r0), Some(r1), Some(r2)] = p.map(|x| cam.raster(x)) else {
            return false;
        };
        let r = [r0, r1, r2];
        (0..3).any(|i| {
            let (a, b) = (r[i], r[(i + 1) % 3]);
            (a.0 - b.0).hypot(a.1 - b.1) > self.options.dark_edge
        })
    }

    /// True when `chain`'s landings at the three corners (on one smooth
    /// piece, none seen) lie more than `dark_edge` pixels apart as the
    /// camera sees them, and their cone of directions from the camera meets
    /// the image's: the beam may cross the image between its corners. By
    /// the landings' directions, not their raster positions, so that a
    /// beam whose corners land behind the camera or off the image, or
    /// whose mirror is behind the camera ([`Self::seen_wide`] cannot tell
    /// then), is split where it may light what the camera sees.
    pub(super) fn landing_wide(&self, c: &Corners, chain: u32) -> bool {
        let cam = &self.world.scene.camera;
        let [Some(a), Some(b), Some(d)] = c.each_ref().map(|x| x.of(chain).map(|l| l.point)) else {
            return false;
        };
        let dirs = [a, b, d].map(|p| (p - cam.origin).normalize());
        if dirs.iter().any(|v| !v.iter().all(|c| c.is_finite())) {
            return false;
        }
        let angle = |u: &Vec3, v: &Vec3| u.dot(v).clamp(-1.0, 1.0).acos();
        let (tx, ty) = cam.tan_half_fov();
        let per_radian = cam.width as Float / (2.0 * tx.atan());
        let spread = (0..3)
            .map(|i| angle(&dirs[i], &dirs[(i + 1) % 3]))
            .fold(0.0, Float::max);
        if spread * per_radian <= self.options.dark_edge {
            return false;
        }
        let sum = dirs[0] + dirs[1] + dirs[2];
        if sum.norm() < 1e-9 {
            return true;
        }
        let axis = sum.normalize();
        let half = dirs.iter().map(|v| angle(&axis, v)).fold(0.0, Float::max);
        angle(&axis, &cam.forward) <= half + tx.hypot(ty).atan()
    }
}

/// Frees what was open on a thread of its own, beside the camera's passes
/// that follow (dropped here, the 300k open sub-triangles of a 4 s budget
/// on the field's 40k slab took 0.2 s on one thread, past the time the
/// completion was given), or here if no thread can be started.
pub(super) fn free_aside(open: Vec<Open>) {
    // (Where the thread cannot start, the closure and `open` with it are
    // dropped here.)
    let _ = std::thread::Builder::new()
        .name("splat-free".into())
        .spawn(move || drop(open));
}

/// Adds a unit's splats to the image, its counts to `stats` and its open
/// sub-triangles to `open`, in order.
pub(super) fn absorb(film: &mut ExactFilm, stats: &mut SplatStats, open: &mut Vec<Open>, u: Unit) {
    for (i, v) in u.out {
        film.add(i as usize, v);
    }
    stats.add(&u.stats);
    open.extend(u.open);
}
