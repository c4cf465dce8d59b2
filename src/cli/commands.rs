//! The subcommands' bodies.

use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::{Error, Result};
use crate::render::{self, RenderOptions, World, output};
use crate::scene::{self, ChainType, Scene};

use super::args::{
    CompareArgs, CostArg, ExportArgs, GenerateArgs, InfoArgs, ReferenceArgs, RenderArgs, SolveArgs,
    SolverArg, TupleMethod,
};

static SCENE_OPTIONS: std::sync::OnceLock<scene::mitsuba::MitsubaOptions> =
    std::sync::OnceLock::new();

/// Sets the scene-loading options of this process (once, from the command line).
pub fn set_scene_options(o: scene::mitsuba::MitsubaOptions) {
    let _ = SCENE_OPTIONS.set(o);
}

/// Loads a scene (TOML or Mitsuba XML) and prints its warnings to stderr.
pub fn load_scene(path: &Path) -> Result<Scene> {
    let loaded = scene::mitsuba::load_scene(path, SCENE_OPTIONS.get_or_init(Default::default))?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    Ok(loaded.scene)
}

/// Loads a scene and applies a `--size WxH` override.
pub fn load_scene_sized(path: &Path, size: Option<(u32, u32)>) -> Result<Scene> {
    let mut scene = load_scene(path)?;
    if let Some((w, h)) = size {
        scene
            .camera
            .set_resolution(w, h)
            .map_err(|e| Error::Invalid(e.to_string()))?;
    }
    Ok(scene)
}

/// The tuple finder named on the command line, with its photon options checked.
pub fn tuple_finder(
    method: TupleMethod,
    variant: super::args::VariantArg,
    photons: u64,
    radius: Option<f64>,
) -> Result<render::caustics::TupleFinder> {
    Ok(match method {
        TupleMethod::Brute => render::caustics::TupleFinder::Brute,
        TupleMethod::Pathcuts => render::caustics::TupleFinder::PathCuts(variant.variant()),
        TupleMethod::Photons | TupleMethod::Hybrid | TupleMethod::Seeded => {
            if photons == 0 || photons > 1 << 32 {
                return Err(Error::Invalid(format!(
                    "photon count {photons} is outside 1..=2^32"
                )));
            }
            if let Some(r) = radius
                && !(r.is_finite() && r > 0.0)
            {
                return Err(Error::Invalid(format!("--radius {r} must be positive")));
            }
            let photons = crate::tuples::PhotonOptions {
                photons,
                radius,
                ..Default::default()
            };
            let hybrid = |mode| {
                render::caustics::TupleFinder::Hybrid(render::caustics::HybridOptions {
                    photons: photons.clone(),
                    variant: variant.variant(),
                    mode,
                })
            };
            match method {
                TupleMethod::Hybrid => hybrid(crate::tuples::HybridMode::Union),
                TupleMethod::Seeded => hybrid(crate::tuples::HybridMode::Seeded),
                _ => render::caustics::TupleFinder::Photons(photons.clone()),
            }
        }
    })
}

/// Fails unless `path`'s folder exists and its extension is `ext`, so that
/// bad output paths are found before any work is done.
fn check_output(path: &Path, ext: &str) -> Result<()> {
    let ok = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext));
    if !ok {
        return Err(Error::Invalid(format!(
            "{}: output file must end in .{ext}",
            path.display()
        )));
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
    if let Some(d) = dir
        && !d.is_dir()
    {
        return Err(Error::Invalid(format!(
            "{}: folder {} does not exist",
            path.display(),
            d.display()
        )));
    }
    Ok(())
}

/// A progress bar on stderr, drawn only when stderr is a terminal.
pub fn progress_bar(total: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{what} [{{elapsed_precise}}] {{wide_bar}} {{percent}}% (eta {{eta}})"
    )) {
        pb.set_style(style);
    }
    pb
}

/// Runs `f` on a pool of `threads` workers (all cores when `None`).
pub fn with_threads<T: Send>(threads: Option<u32>, f: impl FnOnce() -> T + Send) -> Result<T> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        b = b.num_threads(n as usize);
    }
    let pool = b
        .build()
        .map_err(|e| Error::Invalid(format!("cannot start worker threads: {e}")))?;
    Ok(pool.install(f))
}

/// `pathcuts render`.
pub fn render(a: RenderArgs) -> Result<()> {
    if a.output.is_none() && a.exr.is_none() {
        return Err(Error::Invalid(
            "nothing to write: give -o OUT.png and/or --exr OUT.exr".into(),
        ));
    }
    check_exposure(a.exposure)?;
    if let Some(p) = &a.output {
        check_output(p, "png")?;
    }
    if let Some(p) = &a.exr {
        check_output(p, "exr")?;
    }
    let scene = load_scene_sized(&a.scene, a.size)?;
    let chains = match a.chains.as_deref() {
        Some([one]) if one == "none" => Vec::new(),
        Some(list) => parse_chains(list)?,
        None => scene.render.chains.clone(),
    };
    let solve = crate::solve::SolveOptions {
        cost: match a.cost {
            CostArg::NormalizationFree => crate::solve::Cost::NormalizationFree,
            CostArg::PathCuts => crate::solve::Cost::PathCuts,
        },
        solver: match a.solver {
            SolverArg::Qr => crate::solve::LeastSquares::Qr,
            SolverArg::NormalEquations => crate::solve::LeastSquares::NormalEquations,
            SolverArg::Svd => crate::solve::LeastSquares::Svd,
            SolverArg::Banded => crate::solve::LeastSquares::Banded,
        },
        ..Default::default()
    };
    let tuples = tuple_finder(a.tuples, a.variant, a.photons, a.radius)?;
    let mut options = RenderOptions {
        spp: a.spp.unwrap_or(scene.render.spp),
        caustics: Some(render::caustics::CausticSettings {
            chains,
            solve,
            tuples,
        }),
        direct_light: !a.no_direct_light,
        ..RenderOptions::default()
    };
    options.path.max_depth = a.max_depth.unwrap_or(scene.render.max_depth);
    let (w, h) = (scene.camera.width, scene.camera.height);
    let (film, stats) = with_threads(a.threads, || {
        let world = World::new(&scene);
        let pb = progress_bar(w as u64 * h as u64, "render");
        let r = render::render(&world, &options, &|n| pb.inc(n));
        pb.finish_and_clear();
        r
    })?;
    let info = output::ImageInfo {
        comment: format!("pathcuts render {}", a.scene.display()),
        passes: 1,
    };
    if let Some(p) = &a.exr {
        output::write_exr(p, &film, &info)?;
    }
    if let Some(p) = &a.output {
        output::write_png(p, &film, a.exposure)?;
    }
    eprintln!(
        "rendered {}x{} at {} spp in {:.2} s ({:.2} us/pixel)",
        w,
        h,
        options.spp,
        stats.seconds,
        1e6 * stats.seconds / (w as f64 * h as f64)
    );
    let c = &stats.caustics;
    let admitted = if c.hybrid.queries > 0 {
        c.hybrid.handed_out
    } else {
        c.tuples.admitted + c.path_cuts.admissible + c.photons.tuples
    };
    if admitted > 0 {
        eprintln!(
            "caustics: {} tuples admitted, {} solutions, {} accepted, {} occluded",
            admitted, c.solutions, c.accepted, c.occluded
        );
    }
    if let Some(p) = &a.stats {
        let json = serde_json::json!({
            "seconds": stats.seconds,
            "samples": stats.samples,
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

/// `pathcuts info`.
pub fn info(a: InfoArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    println!("scene: {}", a.scene.display());
    println!(
        "triangles: {} in {} meshes",
        scene.triangles.len(),
        scene.meshes.len()
    );
    for m in &scene.meshes {
        println!(
            "  mesh {:<16} triangles {:>8} (ids {}..{})  material {}{}{}",
            m.name,
            m.triangle_count,
            m.first_triangle,
            m.first_triangle + m.triangle_count,
            scene.material_names[m.material as usize],
            if m.dropped_degenerate > 0 {
                format!("  dropped {} degenerate", m.dropped_degenerate)
            } else {
                String::new()
            },
            if m.computed_normals {
                "  computed normals"
            } else {
                ""
            }
        );
    }
    println!("materials:");
    for (name, mat) in scene.material_names.iter().zip(&scene.materials) {
        println!("  {name:<16} {}", mat.describe());
    }
    println!("lights:");
    for l in &scene.lights {
        let (p, i) = (l.position, l.intensity.0);
        println!(
            "  point at ({}, {}, {}) intensity ({}, {}, {}) W/sr",
            p.x, p.y, p.z, i[0], i[1], i[2]
        );
    }
    let c = &scene.camera;
    println!(
        "camera: {}x{}, fov {} ({:?}), at ({}, {}, {})",
        c.width, c.height, c.fov, c.fov_axis, c.origin.x, c.origin.y, c.origin.z
    );
    let chains: Vec<String> = scene.render.chains.iter().map(|c| c.to_string()).collect();
    println!("chains: [{}]", chains.join(", "));
    let start = std::time::Instant::now();
    let world = World::new(&scene);
    println!(
        "bvh: {} (built in {:.1} ms)",
        world.bvh.stats(),
        start.elapsed().as_secs_f64() * 1e3
    );
    if let Some(id) = a.triangle {
        match scene.locate(id) {
            Some((m, face)) => println!("triangle {id}: mesh {} face {face}", m.name),
            None => {
                return Err(Error::Invalid(format!(
                    "triangle id {id} is out of range (the scene has {})",
                    scene.triangles.len()
                )));
            }
        }
    }
    Ok(())
}

/// `pathcuts generate`.
pub fn generate(a: GenerateArgs) -> Result<()> {
    let names: Vec<&str> = if a.name == "all" {
        scene::generate::SCENE_NAMES.to_vec()
    } else {
        vec![a.name.as_str()]
    };
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    for name in names {
        let s = scene::generate::generate(name, a.resolution)?;
        scene::generate::write(&s, &a.out)?;
        let tris: usize = s.meshes.iter().map(|(_, m)| m.triangle_count()).sum();
        eprintln!(
            "wrote {} ({} triangles)",
            a.out.join(format!("{name}.toml")).display(),
            tris
        );
    }
    Ok(())
}

/// Parses chain types given on the command line.
pub fn parse_chains(list: &[String]) -> Result<Vec<ChainType>> {
    list.iter()
        .map(|s| s.parse::<ChainType>().map_err(Error::Invalid))
        .collect()
}

fn check_exposure(e: f64) -> Result<()> {
    if !e.is_finite() || e.abs() > 64.0 {
        return Err(Error::Invalid(format!("exposure {e} is outside [-64, 64]")));
    }
    Ok(())
}

/// `pathcuts reference`.
pub fn reference(a: ReferenceArgs) -> Result<()> {
    check_exposure(a.exposure)?;
    check_output(&a.exr, "exr")?;
    if let Some(p) = &a.output {
        check_output(p, "png")?;
    }
    if a.photons == 0 || a.photons > 1 << 40 {
        return Err(Error::Invalid(format!(
            "photon count {} is outside 1..=2^40",
            a.photons
        )));
    }
    if let Some(s) = a.seconds
        && !(s.is_finite() && s > 0.0)
    {
        return Err(Error::Invalid(format!("--seconds {s} must be positive")));
    }
    let chains = a.chains.as_deref().map(parse_chains).transpose()?;
    let scene = load_scene_sized(&a.scene, a.size)?;
    let options = render::reference::ReferenceOptions {
        photons: a.photons,
        seed: a.seed,
        chains,
        max_depth: a.max_depth,
        seconds: a.seconds,
    };
    let (film, stats) = with_threads(a.threads, || {
        let world = World::new(&scene);
        let total = a.photons.div_ceil(render::reference::BATCH)
            * render::reference::BATCH
            * scene.lights.len().max(1) as u64;
        let pb = progress_bar(total, "photons");
        let r = render::reference::light_trace(&world, &options, &|n| pb.inc(n));
        pb.finish_and_clear();
        r
    })?;
    let info = output::ImageInfo {
        comment: format!(
            "pathcuts reference {} --photons {} --seed {}",
            a.scene.display(),
            stats.photons,
            a.seed
        ),
        passes: (stats.photons / render::reference::BATCH) as u32,
    };
    output::write_exr(&a.exr, &film, &info)?;
    if let Some(p) = &a.output {
        output::write_png(p, &film, a.exposure)?;
    }
    eprintln!(
        "traced {} photons per light in {:.2} s ({:.2} M photons/s), {} splats",
        stats.photons,
        stats.seconds,
        stats.photons as f64 * scene.lights.len() as f64 / stats.seconds / 1e6,
        stats.splats
    );
    Ok(())
}

/// `pathcuts compare`.
pub fn compare(a: CompareArgs) -> Result<()> {
    if let Some(p) = &a.out {
        check_output(p, "png")?;
    }
    let fa = output::read_exr(&a.a)?;
    let fb = output::read_exr(&a.b)?;
    let m = render::compare::compare(&fa, &fb, a.threshold)
        .map_err(|e| Error::Invalid(format!("{} vs {}: {e}", a.a.display(), a.b.display())))?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({"rmse": m.rmse, "relmse": m.relmse, "bias": m.bias})
        );
    } else {
        println!("rmse   {:.6e}", m.rmse);
        println!("relmse {:.6e}", m.relmse);
        println!(
            "bias   {:+.4}% over {} pixels above {}",
            100.0 * m.bias,
            m.pixels_above,
            a.threshold
        );
    }
    if let Some(p) = &a.out {
        let img = render::compare::error_image(&fa, &fb, a.scale);
        output::write_png(p, &img, 0.0)?;
    }
    Ok(())
}

/// Solver counts as JSON: starts, solutions, iterations, rejections by reason.
pub fn solve_stats_json(s: &crate::solve::SolveStats) -> serde_json::Value {
    let rejected: serde_json::Map<String, serde_json::Value> = crate::solve::RejectReason::ALL
        .iter()
        .map(|r| (r.name().to_string(), s.rejected(*r).into()))
        .collect();
    serde_json::json!({
        "starts": s.starts,
        "solutions": s.solutions,
        "iterations": s.iterations,
        "rejected": rejected,
    })
}

/// `pathcuts solve`.
pub fn solve(a: SolveArgs) -> Result<()> {
    let text = if a.problem.as_os_str() == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin(), &mut s)
            .map_err(|e| Error::io("<stdin>", e))?;
        s
    } else {
        std::fs::read_to_string(&a.problem).map_err(|e| Error::io(&a.problem, e))?
    };
    let out = crate::solve::solve_json(&text).map_err(|m| Error::parse(&a.problem, None, m))?;
    println!(
        "{}",
        serde_json::to_string_pretty(&out).map_err(|e| Error::Invalid(e.to_string()))?
    );
    Ok(())
}

/// `pathcuts export`.
pub fn export(a: ExportArgs) -> Result<()> {
    check_output(&a.mitsuba, "xml")?;
    let scene = load_scene(&a.scene)?;
    let options = scene::mitsuba::ExportOptions {
        max_depth: a.max_depth,
        transmission_only: a.transmission_only,
        ply: if a.ascii_ply {
            scene::mitsuba::PlyFormat::Ascii
        } else {
            scene::mitsuba::PlyFormat::Binary
        },
        spp: a.spp,
    };
    for p in scene::mitsuba::export_mitsuba(&scene, &a.mitsuba, &options)? {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}
