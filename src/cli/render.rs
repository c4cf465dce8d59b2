//! `pathcuts render` and `pathcuts merge`: the flags resolved into render
//! options, the memory estimate checked, the render run under its
//! schedule (a stop point to render to, `--stop-at`), and the image, a
//! part of one (`--part`) or the merge of parts written with its
//! statistics.

use std::path::Path;

use crate::error::{Error, Result};
use crate::render::{self, RenderOptions, World, output};
use crate::scene::ChainType;

use super::args::{CostArg, FalseColorArg, MergeArgs, RenderArgs, SolverArg, TupleMethod};
use super::commands::{
    chains_to_depth, check_exposure, check_output, command_line, interrupt_flag, load_scene_sized,
    max_memory, parse_chains, progress_bar, progress_spinner, scene_options, solve_stats_json,
    tuple_finder, with_threads,
};

/// Checks an image command's outputs (a PNG `-o`, an EXR, at least one)
/// and PNG exposure before any work; returns the exposure.
fn check_image_outputs(
    png: Option<&Path>,
    exr: Option<&Path>,
    exposure: Option<f64>,
) -> Result<f64> {
    if png.is_none() && exr.is_none() {
        return Err(Error::Invalid(
            "nothing to write: give -o OUT.png and/or --exr OUT.exr".into(),
        ));
    }
    let exposure = exposure.unwrap_or(0.0);
    check_exposure(exposure)?;
    if let Some(p) = png {
        check_output(p, "png")?;
    }
    if let Some(p) = exr {
        check_output(p, "exr")?;
    }
    Ok(exposure)
}

/// `pathcuts merge`: the parts of a render added into its image.
pub fn merge(a: MergeArgs) -> Result<()> {
    let exposure = check_image_outputs(a.output.as_deref(), a.exr.as_deref(), a.exposure)?;
    if a.output.is_none() && a.exposure.is_some() {
        return Err(Error::Invalid(
            "--exposure sets the PNG's tone mapping and no PNG is written (-o)".into(),
        ));
    }
    let (film, info) = render::parts::merge(&a.parts)?;
    let info = output::ImageInfo {
        comment: command_line(),
        ..info
    };
    if let Some(p) = &a.exr {
        output::write_exr(p, &film, &info)?;
    }
    if let Some(p) = &a.output {
        output::write_png(p, &film, exposure)?;
    }
    eprintln!(
        "merged {} parts into {}x{}",
        a.parts.len(),
        film.width,
        film.height
    );
    Ok(())
}

/// The stop point the EXR `file` of an interrupted render holds, checked
/// to be of a render with the settings `spec`.
fn stop_point_of(file: &Path, spec: &serde_json::Value) -> Result<render::schedule::StopPoint> {
    let point: Option<render::schedule::StopPoint> =
        output::read_exr_json(file, output::STOP_ATTRIBUTE)?;
    let point = point.ok_or_else(|| {
        Error::Invalid(format!(
            "{}: not an interrupted render (no {} attribute)",
            file.display(),
            output::STOP_ATTRIBUTE
        ))
    })?;
    if output::read_exr_spec(file)?.as_ref() != Some(spec) {
        return Err(Error::Invalid(format!(
            "{}: rendered with other settings than these (its {} differs): give the same scene and flags",
            file.display(),
            output::SPEC_ATTRIBUTE
        )));
    }
    Ok(point)
}

/// `pathcuts render`.
pub fn render(a: RenderArgs) -> Result<()> {
    // `--seconds` counts from here: loading the scene and building its BVH
    // are part of the budget, as a user timing the command sees it.
    let began = std::time::Instant::now();
    // First, so that a Ctrl-C while the scene loads is the graceful one.
    let stop = interrupt_flag();
    let exposure = check_image_outputs(a.output.as_deref(), a.exr.as_deref(), a.exposure)?;
    if let Some(t) = a.seconds
        && !(t.is_finite() && t > 0.0)
    {
        return Err(Error::Invalid(format!("--seconds {t} must be positive")));
    }
    let mut scene = load_scene_sized(&a.scene, a.size)?;
    for light in &mut scene.lights {
        if let crate::scene::Light::Area(l) = light {
            l.rotate_points(a.seed.unwrap_or(0));
        }
    }
    let a = super::render_flags::with_scene_integrator(a, &scene.render.integrator)?;
    super::render_flags::refuse_with_part(&a)?;
    let chains = match (a.chains.as_deref(), a.max_specular) {
        (_, Some(k)) => crate::scene::chain::chains_up_to(k as usize, &scene.materials),
        (Some([one]), None) if one == "none" => Vec::new(),
        (Some(list), None) => parse_chains(list)?,
        (None, None) if scene.render.chains_named => scene.render.chains.clone(),
        (None, None) => chains_to_depth(&scene, a.max_depth),
    };
    let camera_depth = a
        .camera_specular_depth
        .or(a.max_depth)
        .unwrap_or(scene.render.max_depth);
    super::render_flags::refuse_moot_flags(&a, &chains, camera_depth)?;
    let a = RenderArgs {
        splat: super::render_flags::splats(&a, &chains),
        ..a
    };
    let solve = crate::solve::SolveOptions {
        cost: match a.cost.unwrap_or(CostArg::NormalizationFree) {
            CostArg::NormalizationFree => crate::solve::Cost::NormalizationFree,
            CostArg::PathCuts => crate::solve::Cost::PathCuts,
        },
        solver: match a.solver.unwrap_or(SolverArg::Auto) {
            SolverArg::Auto => crate::solve::LeastSquares::Auto,
            SolverArg::Qr => crate::solve::LeastSquares::Qr,
            SolverArg::NormalEquations => crate::solve::LeastSquares::NormalEquations,
            SolverArg::Svd => crate::solve::LeastSquares::Svd,
            SolverArg::Banded => crate::solve::LeastSquares::Banded,
        },
        method: match a.solve_method.unwrap_or(super::args::MethodArg::Auto) {
            super::args::MethodArg::Auto => crate::solve::Method::Auto,
            super::args::MethodArg::FullPath => crate::solve::Method::FullPath,
            super::args::MethodArg::Reduced => crate::solve::Method::Reduced,
        },
        ..Default::default()
    };
    let start = match a.newton_start.unwrap_or(super::args::StartArg::Photon) {
        super::args::StartArg::Photon => crate::tuples::NewtonStart::Photon,
        super::args::StartArg::Grid => crate::tuples::NewtonStart::Grid,
    };
    let seed = a.seed.unwrap_or(0);
    let mut tuples = tuple_finder(
        a.tuples.unwrap_or(TupleMethod::Photons),
        a.variant.unwrap_or(super::args::VariantArg::Specialized),
        a.photons.unwrap_or(1 << 21),
        a.radius,
        start,
        (a.photon_walk.unwrap_or(4), a.k.unwrap_or(128)),
    )?;
    match &mut tuples {
        render::caustics::TupleFinder::Photons(o) => {
            o.seed = render::sampling::derive_seed(o.seed, seed);
        }
        render::caustics::TupleFinder::Hybrid(h) => {
            h.photons.seed = render::sampling::derive_seed(h.photons.seed, seed);
        }
        _ => {}
    }
    let (w, h) = (scene.camera.width, scene.camera.height);
    let mut need = super::limits::Estimate::default();
    need.add("scene", super::limits::scene_bytes(&scene))
        .add("images", super::limits::image_bytes(w, h, 3));
    let photon_options = match &tuples {
        render::caustics::TupleFinder::Photons(o) => Some(o),
        render::caustics::TupleFinder::Hybrid(h) => Some(&h.photons),
        _ => None,
    };
    // The gather builds photon tuples only where camera samples gather:
    // with the light-side splat, behind the camera's bounces, for the
    // census' major chains (at most the render's chains).
    if a.splat {
        need.add("splat camera probes", render::splat::mask_bytes(w, h))
            .add(
                "splat open sub-triangles",
                // (Bounded in bytes whichever of the chains are major.)
                render::splat::open_bytes(chains.len()),
            );
    }
    let gathered: &[ChainType] = match (a.splat, camera_depth) {
        (true, 0) => &[],
        (true, _) => &chains[..chains.len().min(render::MAJOR_CHAINS_FROM)],
        _ => &chains,
    };
    if let Some(o) = photon_options {
        need.add(
            "photon tuples",
            super::limits::photon_bytes(o.photons, scene.point_lights().count(), gathered),
        );
    }
    need.check(max_memory())?;
    let mut options = RenderOptions {
        spp: a.spp.unwrap_or(scene.render.spp),
        passes: if a.seconds.is_some() && a.passes == 1 {
            u32::MAX
        } else {
            a.passes
        },
        seconds: a.seconds,
        stop: Some(stop),
        count: a.false_color.map(|f| match f {
            FalseColorArg::Iterations => render::FalseColor::Iterations,
            FalseColorArg::Solutions => render::FalseColor::Solutions,
        }),
        caustics: Some(render::caustics::CausticSettings {
            chains,
            solve,
            tuples,
        }),
        direct_light: !a.no_direct_light,
        // Off with --no-direct-light unless asked for (caustics alone, to
        // compare with `reference --chains`).
        indirect: (a.indirect_paths.map_or(!a.no_direct_light, |n| n > 0)
            || a.indirect_photons.map_or(!a.no_direct_light, |n| n > 0))
        .then(|| render::indirect::Indirect {
            paths: a.indirect_paths.unwrap_or(if a.no_direct_light {
                0
            } else if a.seconds.is_some() || a.passes > 1 {
                render::indirect::Indirect::PATHS_PER_PASS
            } else {
                render::indirect::Indirect::PATHS
            }),
            photons: a.indirect_photons.unwrap_or(if a.no_direct_light {
                0
            } else {
                render::indirect::Indirect::default_photons(u64::from(w) * u64::from(h))
            }),
            // Mitsuba's max_depth - 1: the specular vertices of the
            // longest chain plus its diffuse one.
            max_vertices: a.max_depth.unwrap_or(scene.render.max_depth) + 1,
            seed: a.indirect_seed.unwrap_or(render::sampling::derive_seed(
                render::indirect::Indirect::SEED,
                seed,
            )),
            diffuse: render::indirect::DiffuseBy::Auto,
        }),
        // One pass, or a budget (whose first pass may be all the splat
        // leaves it): the direct light is integrated over the pixels where
        // it has an edge (a fixed number of progressive passes and the
        // adaptive refinement integrate it themselves).
        direct_edges: ((a.seconds.is_some() || a.passes == 1)
            && a.adaptive.unwrap_or(0) == 0
            && !a.no_direct_light)
            .then(render::direct_edges::DirectEdges::default),
        adaptive: (a.adaptive.unwrap_or(0) > 0).then_some(render::adaptive::Adaptive {
            levels: a.adaptive.unwrap_or(0),
            threshold: a.adaptive_threshold.unwrap_or(0.05),
        }),
        splat: a.splat.then_some(render::splat::SplatOptions {
            max_edge: a.splat_edge.unwrap_or(0.5),
            max_depth: a.splat_depth.unwrap_or(16),
            tolerance: a.splat_tolerance.unwrap_or(render::splat::TOLERANCE),
            ..render::splat::SplatOptions::default()
        }),
        part: a.part.unwrap_or_default(),
        ..RenderOptions::default()
    };
    options.path.max_depth = camera_depth;
    options.path.hide_emitters = scene.render.hide_emitters;
    let spec = render::spec::RenderSpec {
        seed,
        ..render::spec::RenderSpec::of(&options, scene_options().area_light_points)
    }
    .to_json();
    let until = match &a.stop_at {
        Some(f) => Some(stop_point_of(f, &spec)?),
        None => None,
    };
    let (exact, stats) = with_threads(a.threads, || {
        let mut world = World::new(&scene);
        world.seed = seed;
        let per_pass = w as u64 * h as u64;
        let bar_len = per_pass * (options.passes.min(1 << 20) as u64);
        let pb = if a.seconds.is_some() {
            progress_spinner("render")
        } else {
            progress_bar(bar_len, "render")
        };
        let start = std::time::Instant::now();
        let tuples = std::sync::atomic::AtomicU64::new(0);
        let solutions = std::sync::atomic::AtomicU64::new(0);
        let mut schedule =
            render::schedule::Schedule::new(options.passes, options.seconds, options.stop.clone());
        schedule.start = began;
        schedule.until = until;
        let r = render::render_scheduled(&world, &options, &schedule, &|t: &render::TileDone| {
            use std::sync::atomic::Ordering::Relaxed;
            let n = tuples.fetch_add(t.tuples, Relaxed) + t.tuples;
            let m = solutions.fetch_add(t.solutions, Relaxed) + t.solutions;
            let s = start.elapsed().as_secs_f64().max(1e-9);
            pb.set_message(format!(
                "{:.0} tuples/s, {:.0} solutions/s",
                n as f64 / s,
                m as f64 / s
            ));
            pb.inc(t.pixels);
        });
        pb.finish_and_clear();
        r
    })?;
    if let Some(what) = &stats.first_invalid {
        return Err(Error::Invalid(format!(
            "{}: numerical failure, nothing written: {what}",
            a.scene.display()
        )));
    }
    let film = match &stats.counts {
        _ if a.part.is_some() => exact.to_film(),
        Some(c) => {
            eprintln!(
                "false colour: brightest = {:.1} {} per sample (99th percentile; largest {:.1})",
                c.robust_max(),
                match a.false_color {
                    Some(FalseColorArg::Iterations) => "Newton iterations",
                    _ => "accepted solutions",
                },
                c.max()
            );
            c.to_film(None)
        }
        None => exact.to_film(),
    };
    let info = output::ImageInfo {
        comment: command_line(),
        passes: stats.passes,
        spec: spec.to_string(),
        stop: stats
            .stopped
            .map(|p| serde_json::to_string(&p).unwrap_or_default())
            .unwrap_or_default(),
    };
    match (&a.exr, a.part) {
        (Some(p), Some(part)) => {
            let fp = render::parts::fingerprint(&scene, &spec.to_string());
            render::parts::write_part(p, &exact, &info, part, &fp)?;
        }
        (Some(p), None) => output::write_exr(p, &film, &info)?,
        _ => {}
    }
    if let Some(p) = &a.output {
        output::write_png(p, &film, exposure)?;
    }
    eprintln!(
        "rendered {}x{}, {} pass(es) of {} spp in {:.2} s ({:.2} us/pixel; setup {:.2} s)",
        w,
        h,
        stats.passes,
        options.spp,
        stats.seconds,
        1e6 * stats.seconds / (w as f64 * h as f64),
        stats.setup_seconds
    );
    let ad = &stats.adaptive;
    if ad.pixels > 0 {
        eprintln!(
            "adaptive: {} pixels refined in {} round(s), {} samples ({:.1} per refined pixel), {} cells split",
            ad.pixels,
            ad.rounds,
            ad.samples,
            ad.samples as f64 / ad.pixels as f64,
            ad.splits
        );
    }
    let sp = &stats.splat;
    if sp.roots > 0 {
        eprintln!(
            "splat: {} root triangles, {} corners traced ({} rays, {:.2} M/s), {} beams ({} seen in part; {} camera probes), {} rounds, {} open at the end, {} completed by photons ({} traced after roulette) in {:.2} s",
            sp.roots,
            sp.corners,
            sp.segments,
            1e-6 * sp.segments as f64 / sp.seconds.max(1e-9),
            sp.beams,
            sp.partial,
            sp.probes,
            sp.rounds,
            sp.open,
            sp.unresolved,
            sp.points,
            sp.seconds
        );
        eprintln!(
            "splat chains: beams for {} ({} chains); tail {:.2}% of the caustics, {} photons light-traced",
            sp.major_chains.join(", "),
            sp.major_chains.len(),
            100.0 * sp.tail_share,
            sp.tail_photons
        );
    }
    if stats.edge_pixels > 0 {
        eprintln!(
            "direct light: {} pixels on an edge integrated ({} camera rays)",
            stats.edge_pixels, stats.edge_rays
        );
    }
    if let Some(d) = stats.indirect_diffuse {
        eprintln!(
            "indirect light: {} photons per light light-traced ({}); diffuse interreflection seen directly by {}",
            stats.indirect_photons,
            if d == render::indirect::DiffuseBy::Photons {
                "every landing after a diffuse vertex, seen directly"
            } else {
                "caustics that reflect on diffusely, seen directly"
            },
            if d == render::indirect::DiffuseBy::Photons {
                "the light tracer"
            } else {
                "the camera's paths"
            }
        );
    }
    if stats.caustic_map_photons > 0 {
        eprintln!(
            "indirect light behind camera bounces: a caustic photon map of {} landings (caustics that reflect on diffusely)",
            stats.caustic_map_photons
        );
    }
    if let Some(u) = &stats.ungathered {
        eprintln!(
            "behind camera bounces: {} chains not gathered ({:.2}% of the caustics' landed flux: about that share of the caustics seen through the camera's bounces is missing)",
            u.chains,
            100.0 * u.share
        );
    }
    let c = &stats.caustics;
    let admitted = c.admitted();
    if admitted > 0 {
        eprintln!(
            "caustics: {} tuples admitted, {} solutions, {} accepted, {} occluded",
            admitted, c.solutions, c.accepted, c.occluded
        );
    }
    let shares = stage_shares(&stats);
    if admitted > 0 || sp.roots > 0 {
        eprintln!(
            "time: setup {:.0}%, splat {:.0}%, tuples {:.0}%, solve {:.0}%, contribution {:.0}%, camera paths and direct light {:.0}%",
            100.0 * shares[0].1,
            100.0 * shares[1].1,
            100.0 * shares[2].1,
            100.0 * shares[3].1,
            100.0 * shares[4].1,
            100.0 * shares[5].1
        );
    }
    if let Some(p) = &a.stats {
        let json = serde_json::json!({
            "spec": spec,
            "seconds": stats.seconds,
            "setup_seconds": stats.setup_seconds,
            "passes": stats.passes,
            "samples": stats.samples,
            "adaptive": stats.adaptive,
            "splat": stats.splat,
            "ungathered": stats.ungathered,
            "edge_pixels": stats.edge_pixels,
            "edge_rays": stats.edge_rays,
            "indirect_photons": stats.indirect_photons,
            "caustic_map_photons": stats.caustic_map_photons,
            "indirect_diffuse": stats.indirect_diffuse,
            "stage_share": shares.iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect::<serde_json::Map<_, _>>(),
            "stage_thread_seconds": {
                "tiles": stats.tile_ns as f64 * 1e-9,
                "tuples": c.time.tuples_ns as f64 * 1e-9,
                "solve": c.time.solve_ns as f64 * 1e-9,
                "contribution": c.time.contribution_ns as f64 * 1e-9,
            },
            "tuples_visited": c.tuples.visited,
            "tuples_admitted": admitted,
            "path_cuts": c.path_cuts,
            "shading_points": c.shading_points,
            "photons": c.photons,
            "hybrid": c.hybrid,
            "solutions": c.solutions,
            "accepted": c.accepted,
            "occluded": c.occluded,
            "wrong_side": c.wrong_side,
            "trace_failed": c.trace_failed,
            "solver": solve_stats_json(&c.solve),
        });
        output::write_atomically(p, |w| {
            serde_json::to_writer_pretty(&mut *w, &json).map_err(|e| e.to_string())
        })?;
    }
    Ok(())
}

/// The share of the render's wall time per stage: setup (hierarchies,
/// photon tracing) and the light-side splat by wall time, and the passes
/// split by the stages' shares of thread time (tuples, solve, contribution,
/// and the rest of the tiles: camera paths and direct light).
fn stage_shares(stats: &render::RenderStats) -> [(&'static str, f64); 6] {
    let total = stats.seconds.max(1e-12);
    let setup = stats.setup_seconds / total;
    let splat = stats.splat.seconds / total;
    let t = &stats.caustics.time;
    let tiles = (stats.tile_ns as f64).max(1.0);
    let part = |ns: u64| (1.0 - setup - splat).max(0.0) * ns as f64 / tiles;
    let caustic = t.tuples_ns + t.solve_ns + t.contribution_ns;
    [
        ("setup", setup),
        ("splat", splat),
        ("tuples", part(t.tuples_ns)),
        ("solve", part(t.solve_ns)),
        ("contribution", part(t.contribution_ns)),
        (
            "camera_and_direct",
            part(stats.tile_ns.saturating_sub(caustic)),
        ),
    ]
}
