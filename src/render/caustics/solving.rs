//! The solving phase of [`Caustics`]: a tuple's problem built, solved by
//! Newton's method (seeded by the photons that found it, rescued by the
//! walk where a start stalls), and each solution checked for visibility
//! and weighted by its exact contribution.

use crate::contribution;
use crate::math::Float;
use crate::math::{Rgb, Vec3};
use crate::scene::{ChainType, Material, PointLight};
use crate::solve::{self, Problem, RejectReason, SolveStats, SpecularVertex};
use crate::tuples::{NewtonStart, PhotonStats};

use crate::render::camera_paths::DiffusePoint;

use super::{Candidate, CausticStats, Caustics, TupleFinder, unexplained};

impl Caustics<'_, '_> {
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
                Material::Dielectric {
                    int_ior, ext_ior, ..
                } => int_ior / ext_ior,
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
        self.solve_counted(problem, start, stats, &mut PhotonStats::default())
    }

    /// [`Caustics::solve_tuple`] counting into `stats`: the solver's counts
    /// and whether a photon's start converged.
    pub fn solve_candidate(
        &self,
        problem: &Problem,
        start: Option<&[[Float; 2]]>,
        stats: &mut CausticStats,
    ) -> Vec<solve::Solution> {
        self.solve_counted(problem, start, &mut stats.solve, &mut stats.photons)
    }

    fn solve_counted(
        &self,
        problem: &Problem,
        start: Option<&[[Float; 2]]>,
        stats: &mut SolveStats,
        photons: &mut PhotonStats,
    ) -> Vec<solve::Solution> {
        match start {
            Some(start) => self.solve_seeded(problem, start, stats, photons),
            None => solve::solve(problem, &self.settings.solve, stats),
        }
    }

    /// Solves from a photon's barycentrics (each of its starts, distinct
    /// solutions kept), and as [`NewtonStart`] says,
    /// from the default starts instead or after a failure.
    fn solve_seeded(
        &self,
        problem: &Problem,
        start: &[[Float; 2]],
        stats: &mut SolveStats,
        photons: &mut PhotonStats,
    ) -> Vec<solve::Solution> {
        let mode = match &self.settings.tuples {
            TupleFinder::Photons(o) => o.start,
            TupleFinder::Hybrid(h) if h.photons.start == NewtonStart::Grid => NewtonStart::Grid,
            _ => NewtonStart::PhotonThenGrid,
        };
        if mode == NewtonStart::Grid {
            return solve::solve(problem, &self.settings.solve, stats);
        }
        // The first start, then the others (a fold's second sheet) that no
        // solution found so far explains.
        let mut found = Vec::new();
        self.solve_more(
            &mut solve::Workspace::new(),
            problem,
            start.chunks(problem.len().max(1)),
            &mut found,
            (stats, photons),
        );
        if found.is_empty() && mode == NewtonStart::PhotonThenGrid {
            photons.fallbacks += 1;
            return solve::solve(problem, &self.settings.solve, stats);
        }
        found
    }

    /// Newton from each of `starts` on `problem` that no solution in `found`
    /// explains ([`unexplained`]; the first always runs when `found` is
    /// empty), keeping in `found` the solutions not already there.
    fn solve_more<'a>(
        &self,
        ws: &mut solve::Workspace,
        problem: &Problem,
        starts: impl Iterator<Item = &'a [[Float; 2]]>,
        found: &mut Vec<solve::Solution>,
        (stats, photons): (&mut SolveStats, &mut PhotonStats),
    ) {
        for start in starts {
            if !unexplained(found, start) {
                photons.second_skipped += 1;
                continue;
            }
            if let Ok(s) = ws.solve_one(problem, start, &self.settings.solve, stats, found) {
                photons.converged += 1;
                found.push(s);
            }
        }
    }

    /// Solves each candidate tuple of `chain` between `light` and `x`: the
    /// tuples with at least one accepted solution, each with its solutions.
    /// A photon's tuple may come back walked to a neighbouring tuple
    /// ([`Caustics::solve_walking`]); every tuple is solved at most once.
    pub fn solve_candidates(
        &self,
        chain: &ChainType,
        light: Vec3,
        x: Vec3,
        found: Vec<Candidate>,
        stats: &mut CausticStats,
    ) -> Vec<(Vec<u32>, Vec<solve::Solution>)> {
        let walk = self.walk_steps();
        let mut seen: Vec<Vec<u32>> = Vec::new();
        if walk > 0 {
            seen.extend(found.iter().map(|(ids, _)| ids.clone()));
        }
        let mut problem = Problem::default();
        let mut materials: Vec<&Material> = Vec::new();
        let mut ws = solve::Workspace::new();
        let mut out = Vec::new();
        for (ids, start) in found {
            match start.as_deref() {
                Some(starts) if walk > 0 && !ids.is_empty() => {
                    // The first start walks; the others (a fold's second
                    // sheet, where Newton from the first may fail: the
                    // Jacobian is singular at the fold) run on this tuple.
                    let mut chunks = starts.chunks(ids.len());
                    let first = chunks.next().unwrap_or_default();
                    let mut walked = ids.clone();
                    self.build_problem(chain, &walked, light, x, &mut problem, &mut materials);
                    let mut here = self.solve_walking(
                        &mut ws,
                        &mut problem,
                        &mut walked,
                        first,
                        walk,
                        &mut seen,
                        stats,
                    );
                    if chunks.len() > 0 {
                        if walked != ids {
                            if !here.is_empty() {
                                out.push((walked, std::mem::take(&mut here)));
                            }
                            walked = ids.clone();
                            self.build_problem(chain, &ids, light, x, &mut problem, &mut materials);
                        }
                        self.solve_more(
                            &mut ws,
                            &problem,
                            chunks,
                            &mut here,
                            (&mut stats.solve, &mut stats.photons),
                        );
                    }
                    if !here.is_empty() {
                        out.push((walked, here));
                    }
                }
                start => {
                    self.build_problem(chain, &ids, light, x, &mut problem, &mut materials);
                    let solutions = self.solve_candidate(&problem, start, stats);
                    if !solutions.is_empty() {
                        out.push((ids, solutions));
                    }
                }
            }
        }
        out
    }

    /// Steps of the photon walk: `walk` of the photon finder's options when
    /// Newton starts at the photons alone, else 0.
    fn walk_steps(&self) -> u32 {
        match &self.settings.tuples {
            TupleFinder::Photons(o) if o.start == NewtonStart::Photon => o.walk,
            _ => 0,
        }
    }

    /// Solves a photon's tuple from its barycentrics; when Newton converges
    /// with vertices outside their triangles, walks them to the neighbours
    /// ([`Adjacency::step`]) and solves again from where it ended, up to
    /// `steps` times. `ids` and `problem` end on the last tuple tried; a
    /// tuple already in `seen` (handed out at this point, or walked to
    /// already) is not solved again, so no path is counted twice.
    ///
    /// The walk is the rescue of a photon's start: each step is one
    /// full-path Newton, not [`solve::Method::Auto`]'s restarts (another
    /// method named by `--solve-method` is kept). Measured on the shipped
    /// scenes with `--gather` at 128 x 128 (ring, slab, glass, sphere: the
    /// same images bit for bit, the solve 3.5x to 4.8x faster) and on the
    /// sphere-lit pool of `tests/mitsuba_refs/pool` at 128 x 128, whose 64
    /// points share their photons, so that most of a point's tuples hold
    /// no path from it: the restarts rescued 23 of 1,018,953 solutions
    /// (relMSE 6e-12) for 6.9x the solve's time.
    #[allow(clippy::too_many_arguments)]
    fn solve_walking(
        &self,
        ws: &mut solve::Workspace,
        problem: &mut Problem,
        ids: &mut [u32],
        start: &[[Float; 2]],
        steps: u32,
        seen: &mut Vec<Vec<u32>>,
        stats: &mut CausticStats,
    ) -> Vec<solve::Solution> {
        let triangles = &self.world.scene.triangles;
        let options = &match self.settings.solve.method {
            solve::Method::Auto => solve::SolveOptions {
                method: solve::Method::FullPath,
                ..self.settings.solve
            },
            _ => self.settings.solve,
        };
        let mut uv = start.to_vec();
        for step in 0..=steps {
            match ws.solve_one(problem, &uv, options, &mut stats.solve, &[]) {
                Ok(s) => {
                    stats.photons.converged += 1;
                    if step > 0 {
                        stats.photons.walked += 1;
                    }
                    return vec![s];
                }
                Err(a) => {
                    if a.result != Err(RejectReason::OutsideTriangle) || step == steps {
                        break;
                    }
                    uv = a.uv;
                    if !self
                        .adjacency
                        .step(triangles, ids, &mut uv, options.barycentric_tolerance)
                        || seen.iter().any(|s| s[..] == ids[..])
                    {
                        break;
                    }
                    seen.push(ids.to_vec());
                    stats.photons.walk_steps += 1;
                    for (vx, &id) in problem.vertices.iter_mut().zip(ids.iter()) {
                        *vx =
                            SpecularVertex::from_triangle(&triangles[id as usize], vx.kind, vx.eta);
                    }
                }
            }
        }
        Vec::new()
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn contribution(
        &self,
        source: &PointLight,
        problem: &Problem,
        materials: &[&Material],
        s: &solve::Solution,
        dp: &DiffusePoint,
        stats: &mut CausticStats,
    ) -> Rgb {
        let (light, x) = (source.position, dp.hit.p);
        let first = *s.points.first().unwrap_or(&x);
        let intensity = source.intensity_towards(first - light);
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
