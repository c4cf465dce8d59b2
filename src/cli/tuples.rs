//! `pathcuts tuples`: one tuple finder at one shading point, as JSON.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::render::caustics::{CausticSettings, CausticStats, Caustics};
use crate::render::{World, integrator};
use crate::scene::ChainType;
use crate::solve::{Problem, SolveOptions};

use super::args::TuplesArgs;
use super::commands::{load_scene_sized, tuple_finder};

/// Parses `i,j` or `x,y,z` into numbers.
fn numbers(s: &str, n: usize, what: &str) -> Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            Error::Invalid(format!(
                "{what} '{s}': expected {n} comma-separated numbers"
            ))
        })?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        return Err(Error::Invalid(format!(
            "{what} '{s}': expected {n} finite comma-separated numbers"
        )));
    }
    Ok(v)
}

/// `pathcuts tuples`.
pub fn tuples(a: TuplesArgs) -> Result<()> {
    let chain: ChainType = a.chain.parse().map_err(Error::Invalid)?;
    let scene = load_scene_sized(&a.scene, a.size)?;
    let world = World::new(&scene);
    // The shading point: given, or the diffuse point a pixel's centre sees.
    let x: Vec3 = match (&a.at, &a.pixel) {
        (Some(at), None) => {
            let v = numbers(at, 3, "--at")?;
            Vec3::new(v[0], v[1], v[2])
        }
        (None, Some(px)) => {
            let v = numbers(px, 2, "--pixel")?;
            let (i, j) = (v[0], v[1]);
            let (w, h) = (scene.camera.width as f64, scene.camera.height as f64);
            if i < 0.0 || j < 0.0 || i >= w || j >= h || i.fract() != 0.0 || j.fract() != 0.0 {
                return Err(Error::Invalid(format!(
                    "--pixel {px} is outside the {w}x{h} image"
                )));
            }
            let ray = scene.camera.ray(i + 0.5, j + 0.5);
            let mut seen = None;
            let settings = integrator::PathSettings {
                max_depth: 0,
                ..Default::default()
            };
            integrator::radiance(&world, &ray, &settings, &mut |dp| {
                seen = Some(dp.hit.p);
                crate::math::Rgb::ZERO
            });
            seen.ok_or_else(|| {
                Error::Invalid(format!("pixel {px} sees no diffuse surface directly"))
            })?
        }
        _ => {
            return Err(Error::Invalid(
                "give exactly one of --pixel i,j and --at x,y,z".into(),
            ));
        }
    };
    if a.light >= scene.lights.len() {
        return Err(Error::Invalid(format!(
            "{}: light {} does not exist (the scene has {})",
            a.scene.display(),
            a.light,
            scene.lights.len()
        )));
    }
    let finder = tuple_finder(a.method, a.variant, a.photons, a.radius)?;
    let caustics = Caustics::new(
        &world,
        CausticSettings {
            chains: vec![chain.clone()],
            solve: SolveOptions {
                seed_grid: a.seed_grid,
                ..SolveOptions::default()
            },
            tuples: finder,
        },
    );
    let mut stats = CausticStats::default();
    let start = Instant::now();
    let found = caustics.tuples_at(a.light, &chain, x, &mut stats);
    let micros = start.elapsed().as_secs_f64() * 1e6;
    let light = scene.lights[a.light].position;
    let mut problem = Problem::default();
    let mut materials = Vec::new();
    let mut solved = Vec::new();
    let mut solutions = Vec::new();
    for (ids, start) in &found {
        caustics.build_problem(&chain, ids, light, x, &mut problem, &mut materials);
        let s = caustics.solve_candidate(&problem, start.as_deref(), &mut stats);
        if !s.is_empty() {
            solved.push(ids.clone());
        }
        for sol in s {
            solutions.push(serde_json::json!({
                "tuple": ids,
                "uv": sol.uv,
                "points": sol.points.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
                "iterations": sol.iterations,
            }));
        }
    }
    let method = format!("{:?}", a.method).to_lowercase();
    let nodes = stats.path_cuts.nodes_visited + stats.tuples.visited + stats.photons.gathered;
    // The tracing counts with this query's gathering counts.
    stats.photons.merge(caustics.photon_stats());
    let json = serde_json::json!({
        "chain": chain.to_string(),
        "method": method,
        "variant": format!("{:?}", a.variant).to_lowercase(),
        "shading_point": [x.x, x.y, x.z],
        "admissible": found.len(),
        "with_solution": solved.len(),
        "solutions": solutions.len(),
        "nodes_visited": nodes,
        "microseconds": micros,
        "path_cuts": stats.path_cuts,
        "photons": stats.photons,
        "hybrid": stats.hybrid,
        "tuples": found.iter().map(|(t, _)| t.clone()).collect::<Vec<_>>(),
        "solved": solved,
        "solution_points": solutions,
    });
    println!(
        "{}",
        serde_json::to_string(&json).map_err(|e| Error::Invalid(e.to_string()))?
    );
    Ok(())
}
