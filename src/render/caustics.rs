//! The caustic at a diffuse point: for each light and chain type, every
//! solution of every admissible tuple, checked for visibility and weighted
//! by its exact contribution.

use crate::contribution;
use crate::interval::{Region, Variant};
use crate::math::Float;
use crate::math::{Rgb, Vec3};
use crate::scene::{ChainType, Material};
use crate::solve::{self, Problem, SolveOptions, SolveStats, SpecularVertex};
use crate::tuples::brute::BruteStats;
use crate::tuples::{
    BruteForce, Candidates, PathCutStats, PathCuts, PhotonOptions, PhotonStats, PhotonTuples,
    SpecularHierarchy, TileTuples,
};

use super::integrator::DiffusePoint;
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
    /// Photon gathering.
    pub photons: PhotonStats,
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
}

impl CausticStats {
    /// Adds `o` into `self`.
    pub fn merge(&mut self, o: &CausticStats) {
        self.tuples.visited += o.tuples.visited;
        self.tuples.admitted += o.tuples.admitted;
        self.path_cuts.merge(&o.path_cuts);
        self.photons.gathered += o.photons.gathered;
        self.photons.tuples += o.photons.tuples;
        self.photons.duplicates += o.photons.duplicates;
        self.solve.merge(&o.solve);
        self.solutions += o.solutions;
        self.occluded += o.occluded;
        self.wrong_side += o.wrong_side;
        self.trace_failed += o.trace_failed;
        self.accepted += o.accepted;
    }
}

/// The caustic estimator of one scene.
pub struct Caustics<'w, 's> {
    world: &'w World<'s>,
    settings: CausticSettings,
    candidates: Candidates,
    hierarchy: SpecularHierarchy,
    photons: PhotonTuples,
}

impl<'w, 's> Caustics<'w, 's> {
    /// Prepares the tuple finders of `world`'s scene.
    pub fn new(world: &'w World<'s>, mut settings: CausticSettings) -> Self {
        settings.solve.length_scale = world.scene.bounds().diagonal().max(1e-300);
        let hierarchy = match settings.tuples {
            TupleFinder::PathCuts(_) => SpecularHierarchy::build(world.scene),
            _ => SpecularHierarchy::default(),
        };
        let photons = match &settings.tuples {
            TupleFinder::Photons(o) => PhotonTuples::trace(world, &settings.chains, o),
            _ => PhotonTuples::default(),
        };
        Caustics {
            world,
            settings,
            candidates: Candidates::of(world.scene),
            hierarchy,
            photons,
        }
    }

    /// Counts of the photon tracing (zero unless photons find the tuples).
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
        let scene = self.world.scene;
        let x = dp.hit.p;
        let mut e = Rgb::ZERO;
        let mut problem = Problem::default();
        let mut materials: Vec<&Material> = Vec::new();
        for (li, light) in scene.lights.iter().enumerate() {
            for chain in &self.settings.chains {
                for (ids, start) in self.tuples_at(li, chain, x, stats) {
                    self.build_problem(
                        chain,
                        &ids,
                        light.position,
                        x,
                        &mut problem,
                        &mut materials,
                    );
                    for s in self.solve_tuple(&problem, start.as_deref(), &mut stats.solve) {
                        stats.solutions += 1;
                        e += self.contribution(
                            light.position,
                            light.intensity,
                            &problem,
                            &materials,
                            &s,
                            dp,
                            stats,
                        );
                    }
                }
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
        let position = scene.lights[light].position;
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
        }
        out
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
            scene.lights[light].position,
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

    /// Fills `problem` (and the vertices' `materials`) for the tuple `ids`
    /// of `chain` between `light` and `x`.
    pub fn build_problem<'m>(
        &'m self,
        chain: &ChainType,
        ids: &[u32],
        light: Vec3,
        x: Vec3,
        problem: &mut Problem,
        materials: &mut Vec<&'m Material>,
    ) {
        let scene = self.world.scene;
        problem.start = light;
        problem.end = x;
        problem.vertices.clear();
        materials.clear();
        for (&id, &kind) in ids.iter().zip(&chain.0) {
            let t = &scene.triangles[id as usize];
            let m = &scene.materials[t.material as usize];
            let eta = match m {
                Material::Dielectric { int_ior, ext_ior } => int_ior / ext_ior,
                _ => 1.0,
            };
            problem
                .vertices
                .push(SpecularVertex::from_triangle(t, kind, eta));
            materials.push(m);
        }
    }

    /// The accepted solutions of one tuple: from `start` when given (falling
    /// back to the default starts), else from the default starts.
    pub fn solve_tuple(
        &self,
        problem: &Problem,
        start: Option<&[[Float; 2]]>,
        stats: &mut SolveStats,
    ) -> Vec<solve::Solution> {
        match start {
            Some(start) => self.solve_seeded(problem, start, stats),
            None => solve::solve(problem, &self.settings.solve, stats),
        }
    }

    /// Solves from a photon's barycentrics; falls back to the default starts.
    fn solve_seeded(
        &self,
        problem: &Problem,
        start: &[[Float; 2]],
        stats: &mut SolveStats,
    ) -> Vec<solve::Solution> {
        stats.starts += 1;
        match solve::solve_from(problem, start, &self.settings.solve) {
            Ok(s) => {
                stats.iterations += s.iterations as u64;
                stats.solutions += 1;
                vec![s]
            }
            Err(r) => {
                stats.reject(r);
                solve::solve(problem, &self.settings.solve, stats)
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn contribution(
        &self,
        light: Vec3,
        intensity: Rgb,
        problem: &Problem,
        materials: &[&Material],
        s: &solve::Solution,
        dp: &DiffusePoint,
        stats: &mut CausticStats,
    ) -> Rgb {
        let x = dp.hit.p;
        let last = *s.points.last().unwrap_or(&light);
        let w = last - x;
        if w.dot(&dp.ng) <= 0.0 || w.dot(&dp.ns) <= 0.0 {
            stats.wrong_side += 1;
            return Rgb::ZERO;
        }
        let mut prev = light;
        for p in s.points.iter().chain(std::iter::once(&x)) {
            if !self.world.visible(prev, *p) {
                stats.occluded += 1;
                return Rgb::ZERO;
            }
            prev = *p;
        }
        match contribution::irradiance(
            light,
            intensity,
            &problem.vertices,
            materials,
            &s.points,
            &s.uv,
            x,
            dp.ng,
            dp.ns,
        ) {
            Ok(e) => {
                stats.accepted += 1;
                e
            }
            Err(_) => {
                stats.trace_failed += 1;
                Rgb::ZERO
            }
        }
    }
}
