//! `pathcuts tuples`: one tuple finder at one shading point, as JSON.

use std::time::Instant;

use crate::error::{Error, Result};
use crate::math::Vec3;
use crate::render::caustics::{CausticSettings, CausticStats, Caustics};
use crate::render::{World, camera_paths};
use crate::scene::ChainType;
use crate::solve::{Problem, SolveOptions, SolveStats};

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

/// The diffuse point that pixel `(i, j)`'s centre sees directly.
fn diffuse_point(world: &World, i: u32, j: u32) -> Option<Vec3> {
    let ray = world.scene.camera.ray(i as f64 + 0.5, j as f64 + 0.5);
    let mut seen = None;
    let settings = camera_paths::PathSettings {
        max_depth: 0,
        ..Default::default()
    };
    camera_paths::radiance(world, &ray, &settings, &mut |dp| {
        seen = Some(dp.hit.p);
        crate::math::Rgb::ZERO
    });
    seen
}

/// The tuples of each pixel's shading point, as a set per pixel, and the
/// number of them that hold a solution.
fn solved_count(
    caustics: &Caustics,
    chain: &ChainType,
    light: Vec3,
    x: Vec3,
    found: &[crate::render::caustics::Candidate],
) -> usize {
    let mut problem = Problem::default();
    let mut materials = Vec::new();
    let mut ss = SolveStats::default();
    found
        .iter()
        .filter(|(ids, start)| {
            caustics.build_problem(chain, ids, light, x, &mut problem, &mut materials);
            !caustics
                .solve_tuple(&problem, start.as_deref(), &mut ss)
                .is_empty()
        })
        .count()
}

/// An error where the scene has no light point `--light`.
fn check_light(a: &TuplesArgs, world: &World) -> Result<()> {
    if a.light >= world.lights.len() {
        return Err(Error::Invalid(format!(
            "{}: light {} does not exist (the scene has {} light points)",
            a.scene.display(),
            a.light,
            world.lights.len()
        )));
    }
    Ok(())
}

/// The caustic estimator of `chain` with the finder and solver options of
/// the command line.
fn caustics_for<'w, 's>(
    a: &TuplesArgs,
    world: &'w World<'s>,
    chain: &ChainType,
) -> Result<Caustics<'w, 's>> {
    let finder = tuple_finder(
        a.method,
        a.variant,
        a.photons,
        a.radius,
        crate::tuples::NewtonStart::Photon,
        (a.photon_walk, a.k),
    )?;
    Ok(Caustics::new(
        world,
        CausticSettings {
            chains: vec![chain.clone()],
            solve: SolveOptions {
                seed_grid: a.seed_grid,
                ..SolveOptions::default()
            },
            tuples: finder,
        },
    ))
}

/// `pathcuts tuples --tile N`: per-pixel against per-tile path cuts on the
/// N x N tile from pixel `first`, as one JSON object.
fn tile(
    a: &TuplesArgs,
    scene: &crate::scene::Scene,
    world: &World,
    chain: &ChainType,
    first: (u32, u32),
    n: u32,
) -> Result<()> {
    check_light(a, world)?;
    let (w, h) = (scene.camera.width, scene.camera.height);
    let points: Vec<Vec3> = (first.1..(first.1 + n).min(h))
        .flat_map(|j| (first.0..(first.0 + n).min(w)).map(move |i| (i, j)))
        .filter_map(|(i, j)| diffuse_point(world, i, j))
        .collect();
    let caustics = caustics_for(a, world, chain)?;
    let light = world.lights[a.light].position;
    // Per pixel: one traversal each.
    let mut pixel_stats = CausticStats::default();
    let start = Instant::now();
    let per_pixel: Vec<_> = points
        .iter()
        .map(|&x| caustics.tuples_at(a.light, chain, x, &mut pixel_stats))
        .collect();
    let pixel_us = start.elapsed().as_secs_f64() * 1e6;
    // Per tile: one traversal, then a re-test per pixel.
    let mut tile_stats = CausticStats::default();
    let start = Instant::now();
    let tile = caustics.tile_tuples(a.light, chain, &points, &mut tile_stats);
    let traversal_us = start.elapsed().as_secs_f64() * 1e6;
    let traversal_nodes = tile_stats.path_cuts.nodes_visited;
    let per_tile: Vec<_> = points
        .iter()
        .map(|&x| match &tile {
            Some(t) => caustics.tuples_in_tile(t, x, &mut tile_stats),
            None => Vec::new(),
        })
        .collect();
    let tile_us = start.elapsed().as_secs_f64() * 1e6;
    let superset = per_pixel.iter().zip(&per_tile).all(|(p, t)| {
        let t: std::collections::BTreeSet<&Vec<u32>> = t.iter().map(|(ids, _)| ids).collect();
        p.iter().all(|(ids, _)| t.contains(ids))
    });
    let count = |v: &[Vec<crate::render::caustics::Candidate>]| -> usize {
        v.iter().map(|c| c.len()).sum()
    };
    let solved = |v: &[Vec<crate::render::caustics::Candidate>]| -> usize {
        points
            .iter()
            .zip(v)
            .map(|(&x, c)| solved_count(&caustics, chain, light, x, c))
            .sum()
    };
    let json = serde_json::json!({
        "chain": chain.to_string(),
        "variant": format!("{:?}", a.variant).to_lowercase(),
        "tile": n,
        "first_pixel": [first.0, first.1],
        "pixels": points.len(),
        "per_pixel": {
            "admissible": count(&per_pixel),
            "with_solution": solved(&per_pixel),
            "tested": pixel_stats.path_cuts.nodes_visited,
            "microseconds": pixel_us,
        },
        "per_tile": {
            "tile_tuples": tile.as_ref().map_or(0, |t| t.len()),
            "traversal_nodes": traversal_nodes,
            "traversal_microseconds": traversal_us,
            "retested": tile_stats.path_cuts.retested,
            "admissible": count(&per_tile),
            "with_solution": solved(&per_tile),
            "tested": tile_stats.path_cuts.nodes_visited + tile_stats.path_cuts.retested,
            "microseconds": tile_us,
        },
        "superset": superset,
    });
    outln!(
        "{}",
        serde_json::to_string(&json).map_err(|e| Error::Invalid(e.to_string()))?
    );
    Ok(())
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
            if let Some(n) = a.tile {
                return tile(&a, &scene, &world, &chain, (i as u32, j as u32), n);
            }
            diffuse_point(&world, i as u32, j as u32).ok_or_else(|| {
                Error::Invalid(format!("pixel {px} sees no diffuse surface directly"))
            })?
        }
        _ => {
            return Err(Error::Invalid(
                "give exactly one of --pixel i,j and --at x,y,z".into(),
            ));
        }
    };
    check_light(&a, &world)?;
    let caustics = caustics_for(&a, &world, &chain)?;
    let mut stats = CausticStats::default();
    let start = Instant::now();
    let found = caustics.tuples_at(a.light, &chain, x, &mut stats);
    let micros = start.elapsed().as_secs_f64() * 1e6;
    let light = world.lights[a.light].position;
    let mut solved = Vec::new();
    let mut solutions = Vec::new();
    for (ids, s) in caustics.solve_candidates(&chain, light, x, found.clone(), &mut stats) {
        for sol in s {
            solutions.push(serde_json::json!({
                "tuple": ids,
                "uv": sol.uv,
                "points": sol.points.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>(),
                "iterations": sol.iterations,
            }));
        }
        solved.push(ids);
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
    outln!(
        "{}",
        serde_json::to_string(&json).map_err(|e| Error::Invalid(e.to_string()))?
    );
    Ok(())
}
