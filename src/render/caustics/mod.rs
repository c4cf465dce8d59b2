//! The caustic at a diffuse point: for each light and chain type, every
//! solution of every admissible tuple, checked for visibility and weighted
//! by its exact contribution.

use crate::interval::{Region, Variant};
use crate::math::Float;
use crate::math::{Rgb, Vec3};
use crate::scene::{ChainType, Material};
use crate::solve::{self, Problem, SolveOptions, SolveStats};
use crate::tuples::brute::BruteStats;
use crate::tuples::{
    Adjacency, BruteForce, Candidates, HybridCounters, HybridMode, HybridStats, HybridTuples,
    NewtonStart, PathCutStats, PathCuts, PhotonOptions, PhotonStats, PhotonTuples,
    SpecularHierarchy, TileTuples,
};

use super::camera_paths::DiffusePoint;
use super::world::World;

/// A candidate tuple (global triangle ids, light side first) and, when
/// the finder has one, Newton's starting barycentrics.
pub type Candidate = (Vec<u32>, Option<Vec<[Float; 2]>>);

/// Which tuple finder feeds the solver.
#[derive(Clone, Debug)]
pub enum TupleFinder {
    /// Every tuple past exact plane-side tests.
    Brute,
    /// Path cuts with the given bounding arithmetic.
    PathCuts(Variant),
    /// Photon-traced tuples, each solved from its photon's barycentrics.
    Photons(PhotonOptions),
    /// Photon tuples and path cuts together ([`crate::tuples::hybrid`]).
    Hybrid(HybridOptions),
}

/// Options of the hybrid finder.
#[derive(Clone, Debug)]
pub struct HybridOptions {
    /// The photons.
    pub photons: PhotonOptions,
    /// The bounding arithmetic of path cuts.
    pub variant: Variant,
    /// Union of both finders, or path cuts seeded by photons.
    pub mode: HybridMode,
}

impl Default for HybridOptions {
    /// The default photons, plain intervals, the union.
    fn default() -> Self {
        HybridOptions {
            photons: PhotonOptions::default(),
            variant: Variant::Plain,
            mode: HybridMode::Union,
        }
    }
}

/// How caustics are found.
#[derive(Clone, Debug)]
pub struct CausticSettings {
    /// Chain types to render.
    pub chains: Vec<ChainType>,
    /// Solver settings (the length scale is set from the scene).
    pub solve: SolveOptions,
    /// The tuple finder.
    pub tuples: TupleFinder,
}

/// Counts of caustic work, summed over shading points.
#[derive(Clone, Debug, Default)]
pub struct CausticStats {
    /// Brute-force enumeration.
    pub tuples: BruteStats,
    /// Path-cuts traversal.
    pub path_cuts: PathCutStats,
    /// Photon tracing (largest over merges) and gathering (summed).
    pub photons: PhotonStats,
    /// Hybrid finding.
    pub hybrid: HybridStats,
    /// Shading points at which caustics were evaluated.
    pub shading_points: u64,
    /// Light points gathered from, summed over the shading points (an area
    /// light's drawn ones, [`points_drawn`]; a point light's one).
    pub light_points: u64,
    /// Solver counts (rejections by reason).
    pub solve: SolveStats,
    /// Solutions found by the solver.
    pub solutions: u64,
    /// Solutions blocked by geometry.
    pub occluded: u64,
    /// Solutions that arrived from the wrong side of the receiver.
    pub wrong_side: u64,
    /// Solutions whose differential trace failed.
    pub trace_failed: u64,
    /// Solutions that contributed.
    pub accepted: u64,
    /// Thread time per stage, summed over threads.
    pub time: StageTimes,
    /// The first non-finite solution or non-finite or negative contribution
    /// (stage, tuple, shading point, value), checked in every build (a few
    /// comparisons per solution).
    pub first_invalid: Option<String>,
}

/// Thread time spent in each caustic stage, in nanoseconds summed over
/// worker threads (so a share of the total, not wall time).
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct StageTimes {
    /// Finding candidate tuples (enumeration, traversal or photon gather).
    pub tuples_ns: u64,
    /// Newton's method on each tuple.
    pub solve_ns: u64,
    /// Visibility and the contribution (Fresnel, geometric term) of each solution.
    pub contribution_ns: u64,
}

impl StageTimes {
    /// Adds `o` into `self`.
    pub fn merge(&mut self, o: &StageTimes) {
        self.tuples_ns += o.tuples_ns;
        self.solve_ns += o.solve_ns;
        self.contribution_ns += o.contribution_ns;
    }
}

/// Nanoseconds since `t`, added to `acc`; returns now.
fn lap(t: std::time::Instant, acc: &mut u64) -> std::time::Instant {
    let now = std::time::Instant::now();
    *acc += (now - t).as_nanos() as u64;
    now
}

impl CausticStats {
    /// Tuples admitted by whichever finder ran.
    pub fn admitted(&self) -> u64 {
        if self.hybrid.queries > 0 {
            self.hybrid.handed_out
        } else {
            self.tuples.admitted + self.path_cuts.admissible + self.photons.tuples
        }
    }

    /// Adds `o` into `self`.
    pub fn merge(&mut self, o: &CausticStats) {
        self.tuples.visited += o.tuples.visited;
        self.tuples.admitted += o.tuples.admitted;
        self.path_cuts.merge(&o.path_cuts);
        self.photons.merge(&o.photons);
        self.hybrid.merge(&o.hybrid);
        self.shading_points += o.shading_points;
        self.light_points += o.light_points;
        self.solve.merge(&o.solve);
        self.solutions += o.solutions;
        self.occluded += o.occluded;
        self.wrong_side += o.wrong_side;
        self.trace_failed += o.trace_failed;
        self.accepted += o.accepted;
        self.time.merge(&o.time);
        if self.first_invalid.is_none() {
            self.first_invalid.clone_from(&o.first_invalid);
        }
    }
}

/// True when a further Newton start is not explained by a solution already
/// found: every found solution lies more than 0.25 from it in some
/// barycentric coordinate (a start that close converges to that solution;
/// measured on the sphere at 512x512, 57% of second starts were such
/// duplicates). A start after a failure always runs.
fn unexplained(found: &[solve::Solution], start: &[[Float; 2]]) -> bool {
    found.iter().all(|s| {
        s.uv.iter()
            .zip(start)
            .any(|(a, b)| (a[0] - b[0]).abs() > 0.25 || (a[1] - b[1]).abs() > 0.25)
    })
}

/// The uniform number in `[0, 1)` that draws the area lights' points at
/// the shading point `dp` ([`points_drawn`]): from the point's stream
/// (a hash of the point, its outgoing direction and the render's seed), so
/// that it depends on the camera sample alone, not on the thread or the
/// order of work.
pub fn point_draw(dp: &DiffusePoint, seed: u64) -> Float {
    let seed = super::sampling::derive_seed(0x7069_636b_706f_696e, seed);
    let (s, t) = super::indirect::stream_of(dp, seed);
    crate::math::Pcg32::new(s, t).uniform()
}

/// The points of one emitter's range `points` (indices of
/// `World::lights`, `M` of them) a shading point gathers from, each with
/// its weight: all of them with weight 1 where `k` is `None` or at least
/// `M`; else one point in each of `k` equal strata of the indices, point
/// `floor((j + u) M / k)` of stratum `j` for the draw `u`, weighted `M /
/// k`. Each point is then drawn with probability `k / M`, so the weighted
/// sum is an unbiased estimate of the `M`-point sum; the points of an area
/// light are stratified over the emitter in index order
/// ([`crate::scene::light_points::stratified_points`], [`crate::scene::light_points::ball_points`]), so
/// the `k` drawn are spread over it.
pub fn points_drawn(
    points: std::ops::Range<usize>,
    k: Option<u32>,
    u: Float,
) -> impl Iterator<Item = (usize, Float)> {
    let m = points.len();
    let k = k.map_or(m, |k| (k.max(1) as usize).min(m));
    let weight = m as Float / k.max(1) as Float;
    (0..k).map(move |j| {
        let i = (((j as Float + u) * m as Float / k as Float) as usize).min(m - 1);
        (points.start + i, weight)
    })
}

/// Where [`Caustics`] takes a shading point's candidate tuples from:
/// `(light, chain index, chain, point, stats) -> candidates`.
type TupleSource<'a> =
    &'a mut dyn FnMut(usize, usize, &ChainType, Vec3, &mut CausticStats) -> Vec<Candidate>;

/// The caustic estimator of one scene.
pub struct Caustics<'w, 's> {
    world: &'w World<'s>,
    settings: CausticSettings,
    candidates: Candidates,
    hierarchy: SpecularHierarchy,
    photons: PhotonTuples,
    /// Edge-adjacency of the scene's triangles for the photon walk (empty
    /// unless the finder is photons with `walk > 0`).
    adjacency: Adjacency,
    /// The range of `World::lights` standing for each emitter.
    emitters: Vec<std::ops::Range<usize>>,
    /// Of the `M` points standing for an area light, how many each
    /// shading point gathers from ([`points_drawn`]); `None`: all of them.
    points_per_gather: Option<u32>,
}

impl<'w, 's> Caustics<'w, 's> {
    /// Prepares the tuple finders of `world`'s scene.
    pub fn new(world: &'w World<'s>, settings: CausticSettings) -> Self {
        Self::new_until(world, settings, None)
    }

    /// [`Caustics::new`] whose photon tracing stops early once `stop` is
    /// raised (the render is then not drawn).
    pub fn new_until(
        world: &'w World<'s>,
        mut settings: CausticSettings,
        stop: Option<&std::sync::atomic::AtomicBool>,
    ) -> Self {
        settings.solve.length_scale = world.scene.bounds().diagonal().max(1e-300);
        let hierarchy = match settings.tuples {
            TupleFinder::PathCuts(_) | TupleFinder::Hybrid(_) => {
                SpecularHierarchy::build(world.scene)
            }
            _ => SpecularHierarchy::default(),
        };
        let photons = match &settings.tuples {
            TupleFinder::Photons(o) => PhotonTuples::trace_until(world, &settings.chains, o, stop),
            TupleFinder::Hybrid(o) => {
                PhotonTuples::trace_until(world, &settings.chains, &o.photons, stop)
            }
            _ => PhotonTuples::default(),
        };
        let adjacency = match &settings.tuples {
            TupleFinder::Photons(o) if o.walk > 0 && o.start == NewtonStart::Photon => {
                Adjacency::build(&world.scene.triangles)
            }
            _ => Adjacency::default(),
        };
        Caustics {
            world,
            settings,
            candidates: Candidates::of(world.scene),
            hierarchy,
            photons,
            adjacency,
            emitters: crate::tuples::photons::emitters(world),
            points_per_gather: None,
        }
    }

    /// The estimator gathering, at each shading point, from `k` of the
    /// points of each area light ([`points_drawn`]; `None`: all of them).
    pub fn with_points_per_gather(mut self, k: Option<u32>) -> Self {
        self.set_points_per_gather(k);
        self
    }

    /// Gathers from `k` of the points of each area light from now on
    /// ([`Caustics::with_points_per_gather`]).
    pub fn set_points_per_gather(&mut self, k: Option<u32>) {
        self.points_per_gather = k;
    }

    /// Counts of the photon tracing (zero unless photons find the tuples,
    /// alone or in the hybrid).
    pub fn photon_stats(&self) -> &PhotonStats {
        &self.photons.stats
    }

    /// The chain types rendered.
    pub fn chains(&self) -> &[ChainType] {
        &self.settings.chains
    }

    /// Diffuse radiance at `dp` towards the camera from every caustic path:
    /// `albedo / pi * sum E` over lights, chains, tuples and solutions.
    pub fn radiance(&self, dp: &DiffusePoint, stats: &mut CausticStats) -> Rgb {
        self.radiance_drawn(dp, point_draw(dp, self.world.seed), stats)
    }

    /// [`Caustics::radiance`] with the area lights' points drawn by `u` in
    /// `[0, 1)` ([`points_drawn`]) instead of by the point's own draw.
    pub fn radiance_drawn(&self, dp: &DiffusePoint, u: Float, stats: &mut CausticStats) -> Rgb {
        self.radiance_with(dp, u, stats, &mut |li, _, chain, x, stats| {
            self.tuples_at(li, chain, x, stats)
        })
    }

    /// True when the finder is path cuts, whose traversal pays to share
    /// over a pixel tile ([`Caustics::tile_tuples`]): the renderer then
    /// traverses once per tile, light and chain.
    pub fn per_tile(&self) -> bool {
        matches!(self.settings.tuples, TupleFinder::PathCuts(_))
    }

    /// [`Caustics::radiance`] with the tuples of a tile's traversals:
    /// `tiles[light * chains + chain]` from [`Caustics::tile_tuples`].
    pub fn radiance_in_tile(
        &self,
        dp: &DiffusePoint,
        tiles: &[Option<TileTuples>],
        stats: &mut CausticStats,
    ) -> Rgb {
        let n = self.settings.chains.len();
        self.radiance_with(
            dp,
            point_draw(dp, self.world.seed),
            stats,
            &mut |li, ci, _, x, stats| match tiles.get(li * n + ci) {
                Some(Some(t)) => self.tuples_in_tile(t, x, stats),
                _ => Vec::new(),
            },
        )
    }

    /// The caustic radiance at `dp` with the candidate tuples of light `li`,
    /// chain `ci` at the point `x` from `tuples`, the area lights' points
    /// drawn by `draw` ([`points_drawn`]).
    fn radiance_with(
        &self,
        dp: &DiffusePoint,
        draw: Float,
        stats: &mut CausticStats,
        tuples: TupleSource<'_>,
    ) -> Rgb {
        let x = dp.hit.p;
        let mut e = Rgb::ZERO;
        let mut problem = Problem::default();
        let mut materials: Vec<&Material> = Vec::new();
        stats.shading_points += 1;
        let drawn = self
            .emitters
            .iter()
            .flat_map(|points| points_drawn(points.clone(), self.points_per_gather, draw));
        for (li, weight) in drawn {
            stats.light_points += 1;
            let light = &self.world.lights[li];
            for (ci, chain) in self.settings.chains.iter().enumerate() {
                let t = std::time::Instant::now();
                let found = tuples(li, ci, chain, x, stats);
                lap(t, &mut stats.time.tuples_ns);
                let t = std::time::Instant::now();
                let solved = self.solve_candidates(chain, light.position, x, found, stats);
                let t = lap(t, &mut stats.time.solve_ns);
                for (ids, solutions) in solved {
                    self.build_problem(
                        chain,
                        &ids,
                        light.position,
                        x,
                        &mut problem,
                        &mut materials,
                    );
                    for s in solutions {
                        stats.solutions += 1;
                        if stats.first_invalid.is_none()
                            && !s.points.iter().all(|p| p.iter().all(|c| c.is_finite()))
                        {
                            stats.first_invalid = Some(format!(
                                "stage solve: tuple {ids:?} ({chain}) at {x:?}: vertices {:?}",
                                s.points
                            ));
                        }
                        let c = self.contribution(light, &problem, &materials, &s, dp, stats);
                        if stats.first_invalid.is_none()
                            && !(c.is_finite() && c.0.iter().all(|&v| v >= 0.0))
                        {
                            stats.first_invalid = Some(format!(
                                "stage contribution: tuple {ids:?} ({chain}) at {x:?}: irradiance {c:?}"
                            ));
                        }
                        e += c * weight;
                    }
                }
                lap(t, &mut stats.time.contribution_ns);
            }
        }
        dp.albedo * e * std::f64::consts::FRAC_1_PI
    }

    /// The candidate tuples of `chain` from light `light` to the shading
    /// point `x`, each with Newton's start when the finder has one.
    pub fn tuples_at(
        &self,
        light: usize,
        chain: &ChainType,
        x: Vec3,
        stats: &mut CausticStats,
    ) -> Vec<Candidate> {
        let scene = self.world.scene;
        let position = self.world.lights[light].position;
        let mut out: Vec<Candidate> = Vec::new();
        let mut push = |ids: &[u32]| out.push((ids.to_vec(), None));
        match &self.settings.tuples {
            TupleFinder::Photons(_) => self.photons.for_each(
                light as u32,
                chain,
                x,
                &mut stats.photons,
                &mut |ids, uv| out.push((ids.to_vec(), Some(uv.to_vec()))),
            ),
            TupleFinder::Brute => BruteForce::new(&scene.triangles, &self.candidates).for_each(
                chain,
                position,
                x,
                &mut stats.tuples,
                &mut push,
            ),
            TupleFinder::PathCuts(variant) => {
                PathCuts::new(&self.hierarchy, &scene.triangles, *variant).for_each(
                    chain,
                    position,
                    &Region::Point(x),
                    &mut stats.path_cuts,
                    &mut push,
                )
            }
            TupleFinder::Hybrid(o) => HybridTuples::new(
                &self.photons,
                PathCuts::new(&self.hierarchy, &scene.triangles, o.variant),
                o.mode,
            )
            .for_each(
                light as u32,
                position,
                chain,
                x,
                HybridCounters {
                    hybrid: &mut stats.hybrid,
                    photons: &mut stats.photons,
                    path_cuts: &mut stats.path_cuts,
                },
                &mut |ids, start| out.push((ids.to_vec(), start.map(<[_]>::to_vec))),
            ),
        }
        out
    }

    /// [`Caustics::tile_tuples`] for every light and chain, in the layout
    /// [`Caustics::radiance_in_tile`] takes (`light * chains + chain`), the
    /// time counted as the tuple stage's.
    pub fn all_tile_tuples(
        &self,
        points: &[Vec3],
        stats: &mut CausticStats,
    ) -> Vec<Option<TileTuples>> {
        let t = std::time::Instant::now();
        let tiles = (0..self.world.lights.len())
            .flat_map(|li| self.chains().iter().map(move |c| (li, c)))
            .map(|(li, chain)| self.tile_tuples(li, chain, points, stats))
            .collect();
        stats.time.tuples_ns += t.elapsed().as_nanos() as u64;
        tiles
    }

    /// Per-tile path cuts: one traversal of `chain` from light `light` to
    /// the box of a tile's shading points `points` (`None` unless the finder
    /// is path cuts, or without points). Each point then takes its tuples
    /// from [`Caustics::tuples_in_tile`].
    pub fn tile_tuples(
        &self,
        light: usize,
        chain: &ChainType,
        points: &[Vec3],
        stats: &mut CausticStats,
    ) -> Option<TileTuples> {
        let TupleFinder::PathCuts(variant) = self.settings.tuples else {
            return None;
        };
        let scene = self.world.scene;
        PathCuts::new(&self.hierarchy, &scene.triangles, variant).tile(
            chain,
            self.world.lights[light].position,
            points,
            &mut stats.path_cuts,
        )
    }

    /// The candidate tuples at the shading point `x` of a tile: those of
    /// `tile` that pass the exact-point test (see [`crate::tuples::tile`]).
    pub fn tuples_in_tile(
        &self,
        tile: &TileTuples,
        x: Vec3,
        stats: &mut CausticStats,
    ) -> Vec<Candidate> {
        let variant = match self.settings.tuples {
            TupleFinder::PathCuts(v) => v,
            _ => Variant::Plain,
        };
        let mut out: Vec<Candidate> = Vec::new();
        PathCuts::new(&self.hierarchy, &self.world.scene.triangles, variant).for_each_in_tile(
            tile,
            x,
            &mut stats.path_cuts,
            &mut |ids| out.push((ids.to_vec(), None)),
        );
        out
    }
}

mod solving;

#[cfg(test)]
mod tests {
    use super::points_drawn;
    use crate::math::Float;

    /// Over a grid of draws `u` the weighted sum of any values of the points
    /// is their whole sum (each point is drawn with probability `k / M` and
    /// weighted `M / k`), and one draw takes `k` distinct points in range.
    #[test]
    fn drawn_points_sum_to_all_of_them_over_the_draws() {
        let value = |i: usize| ((i * i) % 7) as Float + 0.5 * i as Float;
        for (m, k) in [(64usize, 4u32), (64, 1), (16, 3), (5, 2), (7, 7), (4, 9)] {
            let range = 10..10 + m;
            let all: Float = range.clone().map(|i| value(i - 10)).sum();
            let n = 4096;
            let mut mean = 0.0;
            for t in 0..n {
                let u = (t as Float + 0.5) / n as Float;
                let drawn: Vec<(usize, Float)> = points_drawn(range.clone(), Some(k), u).collect();
                assert_eq!(drawn.len(), (k as usize).min(m));
                assert!(drawn.windows(2).all(|w| w[0].0 < w[1].0), "{drawn:?}");
                assert!(drawn.iter().all(|(i, _)| range.contains(i)));
                mean += drawn.iter().map(|&(i, w)| w * value(i - 10)).sum::<Float>();
            }
            mean /= n as Float;
            assert!(
                (mean - all).abs() <= 1e-3 * all,
                "M = {m}, k = {k}: {mean} against {all}"
            );
        }
        let every: Vec<_> = points_drawn(3..8, None, 0.9).collect();
        assert_eq!(every, (3..8).map(|i| (i, 1.0)).collect::<Vec<_>>());
    }
}
