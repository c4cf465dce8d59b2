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
    max_memory, parse_chains, progress_bar, progress_spinner, tuple_finder, with_threads,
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
    let a = super::render_flags::with_scene_integrator(a, &scene.render);
    let seed = a.integrator.seed.unwrap_or(0);
    let area_points = super::commands::area_light_points(a.seconds);
    for light in &mut scene.lights {
        if let crate::scene::Light::Area(l) = light {
            l.redraw_points(area_points, seed);
        }
    }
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
    let tuples = seeded_tuples(&a, seed)?;
    check_memory(&a, &scene, &chains, &tuples, camera_depth)?;
    let caustics = render::caustics::CausticSettings {
        chains,
        solve: solve_options(&a),
        tuples,
    };
    let mut options = render_options(&a, &scene, caustics, stop, seed);
    options.path.max_depth = camera_depth;
    options.path.hide_emitters = scene.render.hide_emitters;
    let spec = render::spec::RenderSpec {
        seed,
        ..render::spec::RenderSpec::of(&options, area_points)
    }
    .to_json();
    let until = match &a.stop_at {
        Some(f) => Some(stop_point_of(f, &spec)?),
        None => None,
    };
    let (exact, stats) = run(&a, &scene, &options, began, until, seed)?;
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
    super::render_report::print(&stats, (film.width, film.height), options.spp);
    let took = began.elapsed().as_secs_f64();
    if let Some(w) = super::render_report::overrun(a.seconds, took, &stats) {
        eprintln!("{w}");
    }
    if let Some(p) = &a.stats {
        super::render_report::write_stats(p, &spec, &stats)?;
    }
    Ok(())
}

/// The solver's settings from `--cost`, `--solver` and `--solve-method`.
fn solve_options(a: &RenderArgs) -> crate::solve::SolveOptions {
    crate::solve::SolveOptions {
        cost: match a.integrator.cost.unwrap_or(CostArg::NormalizationFree) {
            CostArg::NormalizationFree => crate::solve::Cost::NormalizationFree,
            CostArg::PathCuts => crate::solve::Cost::PathCuts,
        },
        solver: match a.integrator.solver.unwrap_or(SolverArg::Auto) {
            SolverArg::Auto => crate::solve::LeastSquares::Auto,
            SolverArg::Qr => crate::solve::LeastSquares::Qr,
            SolverArg::NormalEquations => crate::solve::LeastSquares::NormalEquations,
            SolverArg::Svd => crate::solve::LeastSquares::Svd,
            SolverArg::Banded => crate::solve::LeastSquares::Banded,
        },
        method: match a
            .integrator
            .solve_method
            .unwrap_or(super::args::MethodArg::Auto)
        {
            super::args::MethodArg::Auto => crate::solve::Method::Auto,
            super::args::MethodArg::FullPath => crate::solve::Method::FullPath,
            super::args::MethodArg::Reduced => crate::solve::Method::Reduced,
        },
        ..Default::default()
    }
}

/// The tuple finder of `--tuples` and its flags, its photons drawn from
/// `seed`'s stream ([`render::sampling::derive_seed`]).
fn seeded_tuples(a: &RenderArgs, seed: u64) -> Result<render::caustics::TupleFinder> {
    let start = match a
        .integrator
        .newton_start
        .unwrap_or(super::args::StartArg::Photon)
    {
        super::args::StartArg::Photon => crate::tuples::NewtonStart::Photon,
        super::args::StartArg::Grid => crate::tuples::NewtonStart::Grid,
    };
    let defaults = crate::tuples::PhotonOptions::default();
    let mut tuples = tuple_finder(
        a.integrator.tuples.unwrap_or(TupleMethod::Photons),
        a.integrator
            .variant
            .unwrap_or(super::args::VariantArg::Specialized),
        a.integrator
            .photons
            .unwrap_or(crate::tuples::RENDER_PHOTONS),
        a.integrator.radius,
        start,
        (
            a.integrator.photon_walk.unwrap_or(defaults.walk),
            a.integrator.k.map_or(defaults.k, |k| k as usize),
        ),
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
    Ok(tuples)
}

/// The memory the render will take, checked against the machine's before
/// any work: the scene, the images, the splat's probes and open queue, the
/// photon tuples of the chains the camera's samples gather.
fn check_memory(
    a: &RenderArgs,
    scene: &crate::scene::Scene,
    chains: &[ChainType],
    tuples: &render::caustics::TupleFinder,
    camera_depth: u32,
) -> Result<()> {
    let (w, h) = (scene.camera.width, scene.camera.height);
    let mut need = super::limits::Estimate::default();
    need.add("scene", super::limits::scene_bytes(scene))
        .add("images", super::limits::image_bytes(w, h, 3));
    let photon_options = match tuples {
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
        _ => chains,
    };
    if let Some(o) = photon_options {
        need.add(
            "photon tuples",
            scene
                .lights
                .iter()
                .map(|l| l.points().len())
                .filter(|&n| n > 0)
                .map(|n| {
                    let emitted = crate::tuples::photons::emitted_per_emitter(o.photons, n);
                    // An area light's photons also record their point (2 bytes).
                    let source = if n > 1 { 2 * emitted } else { 0 };
                    let families = crate::tuples::photons::families(gathered).len() as u64;
                    super::limits::photon_bytes(emitted, 1, gathered)
                        .saturating_add(source.saturating_mul(families))
                })
                .fold(0, u64::saturating_add),
        );
    }
    need.check(max_memory())
}

/// The render's options from the flags, the scene and the caustics'
/// settings (the camera's depth and emitters are set by the caller).
fn render_options(
    a: &RenderArgs,
    scene: &crate::scene::Scene,
    caustics: render::caustics::CausticSettings,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    seed: u64,
) -> RenderOptions {
    RenderOptions {
        spp: a.spp.unwrap_or(scene.render.spp),
        passes: match (a.integrator.passes, a.seconds) {
            (Some(n), _) => n,
            (None, Some(_)) => u32::MAX,
            (None, None) => 1,
        },
        seconds: a.seconds,
        stop: Some(stop),
        count: a.false_color.map(|f| match f {
            FalseColorArg::Iterations => render::FalseColor::Iterations,
            FalseColorArg::Solutions => render::FalseColor::Solutions,
        }),
        caustics: Some(caustics),
        direct_light: !a.no_direct_light,
        indirect: indirect_settings(a, scene, seed),
        // One pass, or a budget (whose first pass may be all the splat
        // leaves it): the direct light is integrated over the pixels where
        // it has an edge (a fixed number of progressive passes and the
        // adaptive refinement integrate it themselves).
        direct_edges: ((a.seconds.is_some() || a.integrator.passes.unwrap_or(1) == 1)
            && a.integrator.adaptive.unwrap_or(0) == 0
            && !a.no_direct_light)
            .then(render::direct_edges::DirectEdges::default),
        adaptive: a.integrator.adaptive.filter(|&l| l > 0).map(|levels| {
            let d = render::adaptive::Adaptive::default();
            render::adaptive::Adaptive {
                levels,
                threshold: a.integrator.adaptive_threshold.unwrap_or(d.threshold),
            }
        }),
        splat: a.splat.then(|| {
            let d = render::splat::SplatOptions::default();
            render::splat::SplatOptions {
                max_edge: a.integrator.splat_edge.unwrap_or(d.max_edge),
                max_depth: a.integrator.splat_depth.unwrap_or(d.max_depth),
                tolerance: a.integrator.splat_tolerance.unwrap_or(d.tolerance),
                tail_share: a.integrator.splat_tail_share.unwrap_or(d.tail_share),
                cells: super::commands::splat_cells(a.seconds),
                ..d
            }
        }),
        part: a.part.unwrap_or_default(),
        ..RenderOptions::default()
    }
}

/// The indirect light's settings: off with `--no-direct-light` unless
/// asked for (caustics alone, to compare with `reference --chains`).
fn indirect_settings(
    a: &RenderArgs,
    scene: &crate::scene::Scene,
    seed: u64,
) -> Option<render::indirect::Indirect> {
    let pixels = u64::from(scene.camera.width) * u64::from(scene.camera.height);
    (a.integrator
        .indirect_paths
        .map_or(!a.no_direct_light, |n| n > 0)
        || a.integrator
            .indirect_photons
            .map_or(!a.no_direct_light, |n| n > 0))
    .then(|| render::indirect::Indirect {
        paths: a.integrator.indirect_paths.unwrap_or(if a.no_direct_light {
            0
        } else if a.seconds.is_some() || a.integrator.passes.unwrap_or(1) > 1 {
            render::indirect::Indirect::PATHS_PER_PASS
        } else {
            render::indirect::Indirect::PATHS
        }),
        photons: a
            .integrator
            .indirect_photons
            .unwrap_or(if a.no_direct_light {
                0
            } else {
                render::indirect::Indirect::default_photons(pixels)
            }),
        // Mitsuba's max_depth - 1: the specular vertices of the
        // longest chain plus its diffuse one.
        max_vertices: a.max_depth.unwrap_or(scene.render.max_depth) + 1,
        seed: a
            .integrator
            .indirect_seed
            .unwrap_or(render::sampling::derive_seed(
                render::indirect::Indirect::SEED,
                seed,
            )),
        diffuse: render::indirect::DiffuseBy::Auto,
        reflected: render::indirect::ReflectedBy::Auto,
        // (A count given is traced as given; under a budget the trace
        // runs for its share of the time, so no pilot counts photons.)
        noise: (a.integrator.indirect_photons.is_none() && a.seconds.is_none())
            .then_some(render::indirect::Indirect::NOISE),
        paths_noise: (a.integrator.indirect_paths.is_none()
            && a.seconds.is_none()
            && a.integrator.passes.unwrap_or(1) <= 1)
            .then_some(render::indirect::Indirect::PATHS_NOISE),
    })
}

/// Runs the render on `a.threads` threads under its schedule (the budget
/// counted from `began`, a stop point to render to), with a progress bar.
fn run(
    a: &RenderArgs,
    scene: &crate::scene::Scene,
    options: &RenderOptions,
    began: std::time::Instant,
    until: Option<render::schedule::StopPoint>,
    seed: u64,
) -> Result<(render::exact::ExactFilm, render::RenderStats)> {
    with_threads(a.threads, || {
        let mut world = World::new(scene);
        world.seed = seed;
        let per_pass = u64::from(scene.camera.width) * u64::from(scene.camera.height);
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
        let r = render::render_scheduled(&world, options, &schedule, &|t: &render::TileDone| {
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
    })
}
