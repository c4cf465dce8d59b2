//! Caustics integrated over each pixel from the light side: the beam
//! tracing of caustics (Watt 1990), deterministic, error-driven and
//! anytime, with an unbiased tail.
//!
//! | parameter (flag, `[integrator]` key) | default | meaning |
//! |---|---|---|
//! | `splat_edge` | 0.5 | widest image of a splatted beam, pixels ([`SplatOptions::max_edge`]) |
//! | `splat_tolerance` | 0.005 | without a budget, the stake below which an open beam is completed by photons ([`TOLERANCE`]) |
//! | `splat_depth` | 16 | most splits of a root triangle ([`SplatOptions::max_depth`]) |
//! | `splat_tail_share` | 0.05 | under a budget, the tail's share of it ([`TAIL_SHARE`], [`SplatOptions::tail_share`]) |
//! | `--seconds` | none | the budget: rounds stop when the splat's share ([`CAMERA_SHARE`], [`PATHS_SHARE`]) is spent |
//!
//! A pixel's value is the integral of the radiance over its footprint. On a
//! caustic fold the irradiance grows as `1/sqrt(d)` towards the fold, and a
//! point-sampled pixel integral converges no faster than Monte Carlo there.
//! The same integral is smooth when written over the light's directions:
//! the flux that lands in the pixel's footprint is
//!
//! `Phi_j = int_{w : x(w) in footprint_j} I T(w) dw`
//!
//! with `x(w)` the landing point of the specular chain leaving the light
//! along `w` and `T` its Fresnel throughput.
//!
//! **Beams.** Each specular triangle that the light sees first is the root
//! of a tree of sub-triangles (midpoint subdivision); the corners are
//! traced forward along the major chains ([`census`]: a trie, so `T^1 ..
//! T^30` share their prefixes), and a sub-triangle whose three corners
//! land by the same meshes on the same receiver, seen by the camera, is a
//! *beam*: its flux `I * Omega` (the sub-triangle's exact solid angle, Van
//! Oosterom and Strackee 1983) times the corners' mean weight is spread
//! over the pixels in proportion to the area of the projected landing
//! triangle in each (the piecewise-linear map is exact to second order in
//! the beam's size) once its image is at most `max_edge` pixels across.
//!
//! **Error-driven refinement.** A sub-triangle that is not yet such a beam
//! (its image too wide, its corners disagreeing at a silhouette, a shadow,
//! total internal reflection or a border, or all dark while wide on the
//! image) stays *open*, with the flux at stake: `lum(I Omega)` times the
//! largest weight of its corners (or the chain's mean weight from the
//! census). Rounds split the open sub-triangles whose stake is at least a
//! threshold that halves each round: the largest errors first, from one
//! global order. Without a time budget the rounds stop at a threshold of
//! `tolerance` times the image's mean caustic pixel; with one they go on
//! until the time is spent, less what the completion will take (timed each
//! round). Every sub-triangle still open at the end is *completed without
//! bias*: a smooth one is splatted as a beam (where the camera's probes see
//! its receiver, [`mask`]: a wide beam may hide an occluder's silhouette
//! between its corners), the rest by seeded photons uniform over the
//! sub-triangle, each carrying `I(w) cos / d^2 * area / n` (the
//! sub-triangle's flux integral written over its area), so a budget trades
//! noise on discontinuities for time, never bias. Under a budget their
//! count is in proportion to the flux at stake ([`complete`]: the least
//! variance for the photons the clock allows).
//!
//! **The tail.** The minor chains are light-traced
//! ([`crate::render::reference::light_trace`], restricted to their chain types),
//! with a photon count that grows with their share, or for their share of
//! a time budget.
//!
//! The weight of flux landing at `x` is the light tracer's camera weight
//! ([`crate::render::reference`]), so the image has the same measure as the
//! camera-side renderer's box-filtered pixel. Work units (roots, then the
//! open sub-triangles of each round in their fixed order) are added in
//! order: the image does not depend on threads.

mod beam;
mod blur;
mod census;
mod complete;
mod coverage;
mod handoff;
mod mask;
mod options;
mod refine;
mod shared;

pub use census::{ChainSplit, MAJOR_SHARE, split_chains};
pub use coverage::coverage;
pub use handoff::Handoff;
pub use mask::bytes as mask_bytes;
pub use options::{SplatOptions, SplatStats, TOLERANCE};

/// The most memory the refinement's open sub-triangles take, in bytes,
/// for at most `chains` major chains: the queue holds at most
/// [`max_open`] of them (past that the work goes depth first, whatever
/// `--splat-depth` allows), and a round adds at most four per selected one
/// of a group before it looks again. Bounded by [`MAX_OPEN_BYTES`] and a
/// group's children, however many of the chains the census finds major.
pub fn open_bytes(chains: usize) -> u64 {
    ((max_open(chains) + 4 * GROUP) * open_entry_bytes(chains)) as u64
}

/// The bytes of one open sub-triangle of `chains` major chains: the
/// entry, its chains, and a share of three traced corners with a landing
/// per chain.
const fn open_entry_bytes(chains: usize) -> usize {
    let corner = std::mem::size_of::<Corner>() + chains * std::mem::size_of::<beam::Landing>();
    std::mem::size_of::<Open>() + chains * 4 + 2 * corner
}

/// The most open sub-triangles held at once for `chains` major chains:
/// [`MAX_OPEN`], fewer where their landings would take more than
/// [`MAX_OPEN_BYTES`] (more than 8 major chains).
fn max_open(chains: usize) -> usize {
    (MAX_OPEN_BYTES / open_entry_bytes(chains)).min(MAX_OPEN)
}

use std::sync::Arc;

use crate::math::{Float, Rgb, Vec3};
use crate::scene::{ChainType, PointLight};
use crate::tuples::walk::Adjacency;

use beam::{Beam, Corner, Corners, Tracer, beam};
use mask::Mask;

use crate::render::exact::ExactFilm;
use crate::render::film::Film;
use crate::render::parts::Part;
use crate::render::reference::{self, ReferenceOptions};
use crate::render::schedule::{Schedule, StopPoint};
use crate::render::world::World;

/// A beam splits while a corner's path passes within this many beam widths
/// of an open mesh's border: a thin beam through the border (light leaking
/// out of a plate's open side) may lie between corners that all agree.
const BORDER_REACH: Float = 2.0;

/// Beams near a border split to `max_depth - BORDER_SLACK` only.
const BORDER_SLACK: u32 = 2;

/// The stake of a dark sub-triangle, as a share of its flux times the
/// chain's mean weight: light passes between its corners only near an
/// occluder's edge.
const DARK_STAKE: Float = 0.1;

/// The most open sub-triangles held at once (about 1 KiB each).
const MAX_OPEN: usize = 1 << 20;

/// The most memory the queue of open sub-triangles takes: [`MAX_OPEN`] of
/// them with 8 major chains each ([`max_open`]).
const MAX_OPEN_BYTES: usize = MAX_OPEN * open_entry_bytes(8);

/// Roots traced in parallel before their sums are added to the image.
const ROOTS_PER_CHUNK: usize = 4096;

/// Open sub-triangles split between two looks at the clock.
const GROUP: usize = 4096;

/// Open sub-triangles completed (and thrown away) each round to time the
/// completion.
const COST_PROBES: usize = 4096;

/// The completion's timed cost ([`Ctx::reserve`]) is taken this many times
/// over: its probes time the work on all threads but not the adding of
/// its splats to the image, on one, and a sample of 4096 of a few hundred
/// thousand open sub-triangles errs by some 10%.
const COMPLETION_MARGIN: Float = 1.25;

/// Tail photons per light for a tail of 1% of the image (without a budget).
/// Each follows both branches at its first dielectric vertices
/// ([`crate::render::branching::trace_branching`]): on the field tuning slab (256 x 256,
/// no budget, a tail of 0.21%) the 885k photons of four times this count
/// took 0.5 s more than as many picking one branch each (4.5 s against
/// 4.0 s, relMSE 4.7e-5 against 7.5e-5); this count took 4.1 s for
/// 5.0e-5.
const TAIL_PHOTONS: u64 = 1 << 20;

/// The seed of the completion photons and of the tail.
const SEED: u64 = 0x005e_ed0f_bea3;

/// Shares of a time budget `T` (counted from the render's start, setup
/// included): the tail traces for `TAIL_SHARE T` (less for a tail under
/// [`TAIL_FULL`] of the caustics), then the beams refine
/// for as long as completing what is open still ends by `(1 - c) T`, then
/// complete, and the camera's passes have the rest: at least the share `c`
/// (see [`CAMERA_SHARE`]).
///
/// The tail's time does not shrink with its share of the image: its
/// photons are light-traced with Fresnel picks, so most of them follow
/// the major chains and are thrown away (on the field report set's 10k
/// slab 135 of 393k photons landed seen). Tuned on the field tuning set
/// (slab 5k, ball 2k, ring 1k, tails of 0.2% to 0.3%; 4 s and 16 s, two
/// seeds, net relMSE against the light tracer's reference; 2026-12-25,
/// with the splat's hand-on and the paths' splits): against 0.2, this
/// share's error was 0.56 / 0.50 (slab at 4 s / 16 s), 0.68 / 0.90
/// (ball), 0.96 (ring at 4 s; at 16 s both within two standard errors of
/// the reference's noise); 0.1 gave 0.82 on their geometric mean, 0.02
/// 2.6x the ring's error at 4 s. (When the paths were plainer, 0.2 had
/// been 0.60 to 0.92 times a quarter of it.)
pub const TAIL_SHARE: Float = 0.05;

/// The tail's share of the caustics (by the census) from which it takes
/// all of [`TAIL_SHARE`] under a budget; a smaller tail's time shrinks in
/// proportion to its share, down to one round of batches for a tail the
/// census saw nothing of (the water's, whose full share of a 4 s budget,
/// a fifth then, traced 4.7M photons for none of the image). Every tail of
/// the tuning set's slab, ball and ring is above it (0.11% to 0.78%).
pub const TAIL_FULL: Float = 1e-3;
/// The seconds of a budget of `t` the tail of `share` of the caustics
/// traces for: `full t` (`full` the options' [`TAIL_SHARE`]), times `share
/// / TAIL_FULL` below [`TAIL_FULL`].
fn tail_seconds(full: Float, t: Float, share: Float) -> Float {
    full * t * (share / TAIL_FULL).clamp(0.0, 1.0)
}

/// The share of a budget left to the camera's passes where they gather
/// caustics or refine pixels adaptively (their error falls with each
/// pass), and the most left to passes of direct light alone, which keep
/// the time of the passes [`DIRECT_ERROR`] asks for.
pub const CAMERA_SHARE: Float = 0.15;
/// The share of a budget left to the camera's passes where they trace
/// paths for the indirect light (their noise is most often the image's).
/// Chosen with [`crate::render::indirect::Indirect::SHARE`] on the field
/// tuning set (`bench/field --set tuning --budgets 4,16 --no-mitsuba`;
/// slab 5k, ball 2k, water 8k, ring 1k), net relMSE at 4 s and 16 s:
/// (paths, light trace) = (0.15, 0.15), the shares before: slab
/// 1.21e-3 / 3.29e-4, ball 2.33e-4 / 3.98e-5, water 5.85e-2 / 1.33e-2,
/// ring 3.1e-5 / < 2.6e-5; (0.3, 0.3): 6.39e-4 / 1.50e-4, 8.5e-5 / <
/// 1.5e-5, 2.01e-2 / 5.04e-3, 1.05e-3 / < 2.6e-5 (kept: the worst ratio to
/// Mitsuba, the water's, up 2.6x to 2.9x, at the ring's cost at 4 s);
/// (0.4, 0.3), (0.3, 0.45), (0.5, 0.15), (0.4, 0.15), (0.3, 0.15) did
/// worse on the water or the ring; at (0.7, 0.15) the splat, left 15%,
/// broke down (the ring's relMSE 15).
pub const PATHS_SHARE: Float = 0.3;
/// The fewest passes of direct light alone that a budget keeps time for
/// after the splat (see [`DIRECT_ERROR`] for more): the second is slack
/// for the completion's estimated time. With the edge pixels integrated
/// over their area ([`crate::render::direct_edges`]) two passes of the
/// field's 20k slab at 256 x 256 have a relMSE of 3.6e-5 against 1024
/// stratified spp, sixteen 3.6e-6.
pub const DIRECT_PASSES: u32 = 2;
/// The relMSE that the passes of direct light alone are given time to
/// reach after the splat ([`crate::render::gather::Gather::direct_reserve`]),
/// within [`CAMERA_SHARE`]. On small images the edge grid's 1/8-pixel
/// strata leave each pass an error of up to 1e-4 (the shipped slab at
/// 128 x 128: 2.0e-4 after two passes, 2.2e-5 after eight). Tuned on the
/// field tuning set (`bench/field --set tuning --size 128` and `256`; slab
/// 5k, ball 2k, ring 1k at 4 s and 16 s): at 128 x 128, 1e-6 had the least
/// error on five of the six against 1e-4, 1e-5, 1e-7 and two passes alone;
/// at 256 x 256 on all six against 1e-5 and two passes. A share balanced
/// against the caustics' error, `sqrt(E_1 P / K)` for a caustic relMSE of
/// `K / t`, was tried (K = 1e-4 and 1e-3) and did no better.
pub const DIRECT_ERROR: Float = 1e-6;

/// Light-side splatting of every chain's caustic onto the diffuse points
/// the camera sees directly, with no time budget. Returns the image (the
/// mean radiance per pixel) and its counts.
pub fn splat_caustics(
    world: &World,
    chains: &[ChainType],
    options: &SplatOptions,
) -> (Film, SplatStats) {
    let split = split_chains(world, chains);
    let (f, s) = splat_scheduled(
        world,
        &split,
        options,
        &Schedule::new(1, None, None),
        CAMERA_SHARE,
        None,
        Part::WHOLE,
    );
    (f.to_film(), s)
}

/// An open sub-triangle of a root: its corners and the chains still open.
struct Open {
    root: u32,
    /// The path from the root: `4 * parent + child + 1`.
    key: u64,
    depth: u32,
    p: [Vec3; 3],
    c: Corners,
    chains: Vec<u32>,
    /// The flux at stake (infinite: must split, below `min_depth`).
    error: Float,
    /// The root's kernels, where its light stands for a cell ([`blur`]).
    blur: Option<Arc<blur::Blur>>,
}

/// What [`Ctx::make`] does with a sub-triangle that stays open.
#[derive(Clone, Copy)]
enum Policy {
    /// Queue it for the rounds (the global order decides).
    Queue,
    /// Split it at once while its stake is at least this, else complete
    /// it: depth first, in bounded memory, once the queue is full.
    Local(Float),
}

/// The work of one unit, added to the image (exact sums: in any order).
#[derive(Default)]
struct Unit {
    out: Vec<(u32, Rgb)>,
    open: Vec<Open>,
    stats: SplatStats,
}

/// [`splat_caustics`] of the chains `split` under `schedule`: its time
/// budget shared as [`TAIL_SHARE`] says, the share `camera` of it left to
/// the camera's passes (more once `handoff` says they gain more from the
/// rounds' time), its stop flag honoured between
/// groups; of the roots and the tail's batches `part` owns, as exact sums.
///
/// Without a budget every sub-triangle splits exactly when its stake is at
/// least the tolerance's floor, whatever the other roots hold, so that
/// the parts' images add up to the whole's.
pub fn splat_scheduled(
    world: &World,
    split: &ChainSplit,
    options: &SplatOptions,
    schedule: &Schedule,
    camera: Float,
    handoff: Option<Handoff>,
    part: Part,
) -> (ExactFilm, SplatStats) {
    let start = std::time::Instant::now();
    let scene = world.scene;
    let cam = &scene.camera;
    let mut film = crate::render::exact_film(world);
    let mut stats = SplatStats {
        major_chains: split.majors.iter().map(|c| c.to_string()).collect(),
        tail_share: split.tail_share,
        ..SplatStats::default()
    };
    let budget = schedule.seconds;
    // The tail first, for its share of a budget: the minor chains,
    // light-traced.
    if !split.minors.is_empty() {
        let share = split.tail_share;
        let seconds = budget.map(|t| tail_seconds(options.tail_share, t, share));
        let photons = if seconds.is_some() {
            1 << 40
        } else {
            ((TAIL_PHOTONS as Float * share / 0.01) as u64).clamp(1 << 16, 1 << 22)
        };
        let (f, s) = reference::light_trace_exact(
            world,
            &ReferenceOptions {
                photons,
                seed: crate::render::sampling::derive_seed(SEED, world.seed),
                chains: Some(split.minors.clone()),
                max_depth: split.depth,
                // (In a replay the stop point says where the tail ended.)
                seconds: seconds.filter(|_| schedule.until.is_none()),
                stop: schedule.stop.clone(),
                part,
                until_batches: schedule.until.map(|u| u.tail_batches),
                branching: true,
                later: crate::render::reference::LaterLandings::None,
            },
            &|_| {},
        );
        stats.tail_photons = s.photons;
        stats.reached.tail_batches = s.photons / reference::BATCH;
        film.merge(&f);
    }
    if !split.majors.is_empty() {
        // The mean caustic pixel: the scale of every stake.
        let scale = split.mass / (cam.width as Float * cam.height as Float);
        let trie = crate::scene::ChainTrie::new(&split.majors);
        let adjacency = Adjacency::build(&scene.triangles);
        let patches = beam::smooth_patches(&scene.triangles, &adjacency);
        // (In this order: the images are recorded bit for bit.)
        let roulette = options.tolerance * split.mass / (cam.width as Float * cam.height as Float);
        let (lights, cells) = blur::lights(world, options.cells);
        let ctx = Ctx {
            world,
            tracer: Tracer {
                world,
                trie: &trie,
                adjacency: &adjacency,
                patches: &patches,
                margin_px: options.max_edge,
            },
            options,
            weights: &split.weights,
            mask: Mask::build(world, &patches),
            roots: roots(world, &lights),
            lights,
            cells,
            part,
            stop: schedule.stop.as_deref(),
            until: schedule.until,
            complete_by: budget.map(|t| {
                schedule.start
                    + std::time::Duration::from_secs_f64(
                        (1.0 - camera.clamp(0.0, 1.0)) * t.max(0.0),
                    )
            }),
            roulette,
            reserve: std::sync::atomic::AtomicU64::new(0),
            handoff: handoff.filter(|_| budget.is_some() && schedule.until.is_none()),
        };
        ctx.refine(&mut film, &mut stats, scale);
        stats.probes = ctx.mask.rays();
    }
    stats.seconds = start.elapsed().as_secs_f64();
    (film, stats)
}

/// The root triangles: every specular triangle, per light (a lobe's roots
/// behind it, and a spot's outside its cone, carry nothing).
fn roots(world: &World, lights: &[PointLight]) -> Vec<(usize, u32)> {
    let scene = world.scene;
    (0..lights.len())
        .flat_map(|li| {
            scene
                .triangles
                .iter()
                .enumerate()
                .filter(move |(_, t)| {
                    scene.materials[t.material as usize].is_specular()
                        && (lights[li].normal.is_none() && lights[li].spot.is_none()
                            || !lights[li].beam_flux(&t.p).is_black())
                })
                .map(move |(ti, _)| (li, ti as u32))
        })
        .collect()
}

/// The widest a seen beam's image may be to be splatted: its own final
/// width ([`beam::Seen::final_edge`]), or under a kernel [`blur::FINAL_SHARE`]
/// of the kernel's widest edge where that is more.
fn final_width(b: &beam::Seen, kernel: Option<&blur::Kernel>, max_edge: Float) -> Float {
    let own = b.final_edge(max_edge);
    kernel.map_or(own, |k| own.max(blur::FINAL_SHARE * k.extent()))
}

/// What every unit of the refinement shares.
struct Ctx<'a, 'w> {
    world: &'a World<'w>,
    tracer: Tracer<'a, 'w>,
    options: &'a SplatOptions,
    /// Per major chain, the census' mean weight.
    weights: &'a [Float],
    /// What the camera sees in each pixel.
    mask: Mask,
    /// The points the splat traces from ([`blur::lights`]): the scene's,
    /// flat area emitters' as cells.
    lights: Vec<PointLight>,
    /// Per point, the cell of its emitter it stands for (`None`: a point).
    cells: Vec<Option<[Vec3; 3]>>,
    roots: Vec<(usize, u32)>,
    /// The share of the roots to splat (by their index in `roots`).
    part: Part,
    /// Ctrl-C: nothing splits any more once it is raised.
    stop: Option<&'a std::sync::atomic::AtomicBool>,
    /// The stop point to splat to (an interrupted render's).
    until: Option<StopPoint>,
    /// During the rounds and without a budget, a completion photon of
    /// smaller stake is traced with probability `stake / roulette` (at
    /// least 1/256) and weighted by its inverse: Russian roulette with a
    /// seeded pattern ([`complete`]).
    roulette: Float,
    /// With a budget: the completion of what is open ends by this instant,
    /// so nothing splits once what is open would take the time left (the
    /// rounds read it between groups, the depth-first policy between
    /// sub-triangles). `None`: no budget.
    complete_by: Option<std::time::Instant>,
    /// Under a budget, the estimated wall time (nanoseconds) of completing
    /// what is open: the rounds stop that much before `complete_by`.
    reserve: std::sync::atomic::AtomicU64,
    /// Under a budget (not in a replay), the camera's passes that the
    /// rounds may hand their time on to.
    handoff: Option<Handoff>,
}

impl Ctx<'_, '_> {
    fn light(&self, root: u32) -> &PointLight {
        &self.lights[self.roots[root as usize].0]
    }

    /// The cell the light of `root` stands for, if it stands for one.
    fn cell(&self, root: u32) -> Option<&[Vec3; 3]> {
        self.cells[self.roots[root as usize].0].as_ref()
    }

    fn centroid(&self, root: u32) -> Vec3 {
        let p = self.world.scene.triangles[self.roots[root as usize].1 as usize].p;
        (p[0] + p[1] + p[2]) / 3.0
    }

    /// True once the time left before `complete_by` is what completing the
    /// open ones takes ([`Self::reserve`]), or the stop flag raised. Never
    /// by the clock in a replay: its stop point says where the rounds
    /// ended.
    fn stopped(&self) -> bool {
        let reserve = std::time::Duration::from_nanos(
            self.reserve.load(std::sync::atomic::Ordering::Relaxed),
        );
        let now = std::time::Instant::now();
        (self.until.is_none()
            && self
                .complete_by
                .is_some_and(|d| now + reserve.mul_f64(COMPLETION_MARGIN) >= d))
            || crate::render::schedule::raised(self.stop)
    }

    /// True once Ctrl-C was raised, or the stop point's count `reached`
    /// says the work to render to is done.
    fn halted(&self, reached: impl Fn(&StopPoint) -> bool) -> bool {
        crate::render::schedule::raised(self.stop) || self.until.as_ref().is_some_and(reached)
    }

    fn trace(&self, root: u32, x: Vec3, stats: &mut SplatStats) -> Corner {
        self.trace_from(self.light(root), root, x, stats)
    }

    /// [`Self::trace`] from `light` instead of the root's own.
    fn trace_from(&self, light: &PointLight, root: u32, x: Vec3, stats: &mut SplatStats) -> Corner {
        stats.corners += 1;
        let tri = self.roots[root as usize].1;
        let c = self.tracer.trace(light, tri, self.centroid(root), x);
        stats.segments += u64::from(c.rays);
        c
    }

    /// The flux at stake of `chain` on the sub-triangle `p` with corners `c`.
    fn stake(&self, flux: Float, c: &Corners, chain: u32) -> Float {
        let w = c
            .iter()
            .filter_map(|x| x.of(chain).and_then(|l| l.seen_weight()))
            .map(|w| w.luminance())
            .fold(self.weights[chain as usize], Float::max);
        flux * w
    }

    /// Splats what is final of the sub-triangle `p` for `chains` and returns
    /// the rest as open (into `u.open`); what may not split further is
    /// completed at once.
    #[allow(clippy::too_many_arguments)]
    fn make(
        &self,
        root: u32,
        key: u64,
        depth: u32,
        p: [Vec3; 3],
        c: Corners,
        chains: &[u32],
        blur: &Option<Arc<blur::Blur>>,
        policy: Policy,
        u: &mut Unit,
    ) {
        let o = self.options;
        let light = self.light(root);
        let flux = light.beam_flux(&p).luminance();
        let deeper = depth < o.max_depth;
        let border = depth + BORDER_SLACK < o.max_depth && self.near_border(light, &p, &c);
        let (mut keep, mut dark, mut finish) = (Vec::new(), Vec::new(), Vec::new());
        // The flux at stake: of what stays open, of what is completed now,
        // and of the dark chains (which follow either).
        let (mut error, mut finish_stake, mut dark_stake) = (0.0, 0.0, 0.0);
        for &chain in chains {
            if depth < o.min_depth {
                keep.push(chain);
                error = Float::INFINITY;
                continue;
            }
            if border {
                keep.push(chain);
                error += self.stake(flux, &c, chain);
                continue;
            }
            match beam(&c, chain) {
                Beam::Seen(b) => {
                    let kernel = blur.as_ref().and_then(|k| k.kernel(chain));
                    if b.width() > final_width(&b, kernel, o.max_edge) && deeper {
                        keep.push(chain);
                        // By its stake alone, with or without a budget: a
                        // tenth of the floor for wide beams (split further
                        // than the tolerance takes the rest) changed the
                        // converged tuning scenes by a relMSE of 1e-6 at
                        // most and cost the metal ring 2.5x its time
                        // (bench/history/BENCHMARKS-2026-12-24.md,
                        // "The unbudgeted splat").
                        error += self.stake(flux, &c, chain);
                    } else if b.wide_with_unweighted_corner(o.max_edge) {
                        // (At the greatest depth: as the completion does.)
                        finish.push(chain);
                        finish_stake += self.stake(flux, &c, chain);
                    } else {
                        self.splat_beam(light, &p, &b, kernel, u);
                    }
                }
                Beam::Dark if deeper && (self.seen_wide(&p) || self.landing_wide(&c, chain)) => {
                    keep.push(chain);
                    error += DARK_STAKE * flux * self.weights[chain as usize];
                }
                Beam::Dark => {
                    dark.push(chain);
                    dark_stake += DARK_STAKE * flux * self.weights[chain as usize];
                }
                Beam::Mixed if deeper => {
                    keep.push(chain);
                    error += self.stake(flux, &c, chain);
                }
                Beam::Mixed => {
                    finish.push(chain);
                    finish_stake += self.stake(flux, &c, chain);
                }
            }
        }
        if keep.is_empty() {
            // Light may still pass between dark corners: one seeded photon
            // tells, without bias.
            finish.extend(dark);
            finish.sort_unstable();
            self.sample(root, key, &p, &finish, finish_stake + dark_stake, u);
            return;
        }
        if !finish.is_empty() {
            self.sample(root, key, &p, &finish, finish_stake, u);
        }
        // The corners are traced for every chain anyway: a chain dark at
        // all three corners follows the others down.
        keep.extend(dark);
        keep.sort_unstable();
        let open = Open {
            root,
            key,
            depth,
            p,
            c,
            chains: keep,
            error,
            blur: blur.clone(),
        };
        match policy {
            Policy::Local(floor) if error >= floor && !self.stopped() => {
                self.split(open, policy, u)
            }
            Policy::Local(_) => self.complete(&open, None, u),
            _ => u.open.push(open),
        }
    }

    /// Splits an open sub-triangle into four at its edges' midpoints.
    fn split(&self, o: Open, policy: Policy, u: &mut Unit) {
        let p = o.p;
        let m = [
            0.5 * (p[0] + p[1]),
            0.5 * (p[1] + p[2]),
            0.5 * (p[2] + p[0]),
        ];
        let [c0, c1, c2] = o.c;
        let [m01, m12, m20] = m.map(|x| Arc::new(self.trace(o.root, x, &mut u.stats)));
        let d = o.depth + 1;
        let k = 4 * o.key;
        let (r, ch, bl) = (o.root, &o.chains, &o.blur);
        let q = policy;
        self.make(
            r,
            k + 1,
            d,
            [p[0], m[0], m[2]],
            [c0, m01.clone(), m20.clone()],
            ch,
            bl,
            q,
            u,
        );
        self.make(
            r,
            k + 2,
            d,
            [m[0], p[1], m[1]],
            [m01.clone(), c1, m12.clone()],
            ch,
            bl,
            q,
            u,
        );
        self.make(
            r,
            k + 3,
            d,
            [m[2], m[1], p[2]],
            [m20.clone(), m12.clone(), c2],
            ch,
            bl,
            q,
            u,
        );
        self.make(r, k + 4, d, m, [m01, m12, m20], ch, bl, q, u);
    }

    /// Spreads a seen beam over the pixels its landing triangle covers.
    /// Once at most [`beam::Seen::final_edge`] pixels wide, its corners tell where the camera
    /// sees it: the mean of their weights where seen (past a visibility
    /// edge the blend is the edge's sub-pixel estimate). A wider beam (an
    /// open sub-triangle completed whole) may hide an occluder's silhouette
    /// between its corners: the mean of their weights occlusion aside is
    /// spread where [`Mask::seen`] finds its receiver.
    fn splat_beam(
        &self,
        light: &PointLight,
        p: &[Vec3; 3],
        b: &beam::Seen,
        kernel: Option<&blur::Kernel>,
        u: &mut Unit,
    ) {
        u.stats.beams += 1;
        u.stats.partial += u64::from(b.part());
        // Only a wide beam needs its receiver (a cross product, a norm).
        // (Shifted by a kernel, the copies land off the corners' own
        // visibility: the mask tells too.)
        let receiver = (kernel.is_some() || b.width() > b.final_edge(self.options.max_edge))
            .then(|| b.receiver());
        let wide = receiver.is_some();
        let w = &b.weight;
        let w = if wide {
            [w[0], w[1], w[2]]
        } else {
            std::array::from_fn(|i| if b.seen[i] { w[i] } else { Rgb::ZERO })
        };
        let value = light.beam_flux(p) * (w[0] + w[1] + w[2]) * (1.0 / 3.0);
        if value.is_black() {
            return;
        }
        let cam = &self.world.scene.camera;
        let (offsets, n) = blur::offsets(kernel, b.width(), self.options.max_edge);
        let value = value * (1.0 / n as Float);
        for &(dx, dy) in &offsets[..n] {
            let tri = b.raster.map(|(x, y)| (x + dx, y + dy));
            coverage(tri, cam.width, cam.height, &mut |i, f| {
                let f = match &receiver {
                    Some(r) => {
                        u.stats.masked += 1;
                        self.mask.seen(cam, i, f, &tri, r)
                    }
                    None => f,
                };
                if f > 0.0 {
                    u.out.push((i, self.textured(b.textured, i, value * f)));
                }
            });
        }
    }

    /// `v` deposited on pixel `i` from a landing on a textured receiver
    /// (`textured`), whose weight holds the texture's mean: times the
    /// pixel's ratio to it ([`crate::render::albedo`]).
    fn textured(&self, textured: bool, i: u32, v: Rgb) -> Rgb {
        match (&self.world.albedo_ratios, textured) {
            (Some(r), true) => v * r[i as usize],
            _ => v,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tail_under_the_full_share_traces_in_proportion_to_it() {
        assert_eq!(tail_seconds(TAIL_SHARE, 4.0, 0.005), TAIL_SHARE * 4.0);
        assert_eq!(tail_seconds(0.2, 16.0, TAIL_FULL), 0.2 * 16.0);
        let half = tail_seconds(TAIL_SHARE, 4.0, 0.5 * TAIL_FULL);
        assert!((half - 0.5 * TAIL_SHARE * 4.0).abs() < 1e-12, "{half}");
        assert_eq!(tail_seconds(TAIL_SHARE, 4.0, 0.0), 0.0);
    }

    #[test]
    fn the_open_queue_is_bounded_in_bytes_whatever_the_major_chains() {
        // Up to 8 major chains the queue keeps its full length (the images
        // of those scenes do not change); past that it holds fewer, so the
        // estimate stays near the 8-chain bound even for 100 chains, where
        // a queue of MAX_OPEN entries would take about 7x more.
        for m in 0..=8 {
            assert_eq!(max_open(m), MAX_OPEN, "{m}");
        }
        let eight = open_bytes(8);
        for m in [9, 16, 100] {
            assert!(max_open(m) < MAX_OPEN, "{m}");
            assert!(max_open(m) * open_entry_bytes(m) <= MAX_OPEN_BYTES);
            let b = open_bytes(m) as f64;
            assert!(b <= 1.5 * eight as f64, "{m}: {b} vs {eight}");
        }
        let unbounded = (MAX_OPEN * open_entry_bytes(100)) as f64;
        assert!(unbounded > 4.0 * eight as f64, "{unbounded} vs {eight}");
    }
}
