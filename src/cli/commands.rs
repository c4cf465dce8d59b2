//! The subcommands' bodies.

use std::path::Path;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::error::{Error, Result};
use crate::render::{self, World, output};
use crate::scene::{self, ChainType, Light, Scene};

use super::args::{
    CompareArgs, ExportArgs, GenerateArgs, InfoArgs, ReferenceArgs, SolveArgs, TupleMethod,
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
    start: crate::tuples::NewtonStart,
    (walk, k): (u32, usize),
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
                start,
                walk,
                k,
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

static MAX_MEMORY: std::sync::OnceLock<Option<u64>> = std::sync::OnceLock::new();

/// Sets the memory cap of this process's runs (`--max-memory`).
pub fn set_max_memory(cap: Option<u64>) {
    let _ = MAX_MEMORY.set(cap);
}

pub(super) fn max_memory() -> Option<u64> {
    MAX_MEMORY.get().copied().flatten()
}

static AREA_LIGHT_POINTS: std::sync::OnceLock<Option<u32>> = std::sync::OnceLock::new();

/// Sets the points an area light is stood for by, where the command line
/// gives them (`--area-light-points`; else the render's budget decides).
pub fn set_area_light_points(m: Option<u32>) {
    let _ = AREA_LIGHT_POINTS.set(m);
}

/// The command line's `--area-light-points`, where it gives them.
fn area_light_points_flag() -> Option<u32> {
    AREA_LIGHT_POINTS.get().copied().flatten()
}

/// The points an area light is stood for by in a render of `seconds`:
/// the command line's, else [`render::budget::area_light_points`].
pub(super) fn area_light_points(seconds: Option<f64>) -> u32 {
    area_light_points_flag().unwrap_or_else(|| render::budget::area_light_points(seconds))
}

/// The cells a flat area emitter is cut into for the splat in a render of
/// `seconds`: the command line's points where it gives them, else
/// [`render::budget::splat_cells`].
pub(super) fn splat_cells(seconds: Option<f64>) -> u32 {
    area_light_points_flag().unwrap_or_else(|| render::budget::splat_cells(seconds))
}

/// Fails unless `path`'s folder exists and its extension is `ext`, so that
/// bad output paths are found before any work is done.
pub(super) fn check_output(path: &Path, ext: &str) -> Result<()> {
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
        "{what} [{{elapsed_precise}}] {{wide_bar}} {{percent}}% (eta {{eta}}) {{msg}}"
    )) {
        pb.set_style(style);
    }
    pb
}

/// A spinner (no known total) with the elapsed time and a message.
pub fn progress_spinner(what: &str) -> ProgressBar {
    let pb = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{what} [{{elapsed_precise}}] {{pos}} pixels {{msg}}"
    )) {
        pb.set_style(style);
    }
    pb
}

/// The process's Ctrl-C flag: the first SIGINT sets it (a render or
/// reference finishes its current pass and writes what it has); a second
/// one exits at once with status 130, leaving no partial output (images
/// are written to a temporary file and renamed).
pub fn interrupt_flag() -> std::sync::Arc<std::sync::atomic::AtomicBool> {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, OnceLock};
    static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let f = flag.clone();
        // Failing to install the handler (another one exists) only loses the
        // graceful stop: Ctrl-C then ends the process as usual.
        let _ = ctrlc::set_handler(move || {
            if f.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
            eprintln!("\ninterrupted: stopping, to write the work done (Ctrl-C again to quit)");
        });
        flag
    })
    .clone()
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

/// This process's command line, for an image's comment.
pub(super) fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// `pathcuts info`.
pub fn info(a: InfoArgs) -> Result<()> {
    let scene = load_scene(&a.scene)?;
    outln!("scene: {}", a.scene.display());
    outln!(
        "triangles: {} in {} meshes",
        scene.triangles.len(),
        scene.meshes.len()
    );
    for m in &scene.meshes {
        outln!(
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
    let adjacency = crate::tuples::walk::Adjacency::build(&scene.triangles);
    outln!(
        "edges: {} paired by welding (end points within {:e} of the extent, not bit for bit; 0: every shared vertex is shared)",
        adjacency.welded(),
        crate::tuples::walk::WELD
    );
    outln!("materials:");
    for (name, mat) in scene.material_names.iter().zip(&scene.materials) {
        outln!("  {name:<16} {}", mat.describe());
    }
    outln!("lights:");
    for l in &scene.lights {
        match l {
            Light::Point(l) => {
                let (p, i) = (l.position, l.intensity.0);
                outln!(
                    "  point at ({}, {}, {}) intensity ({}, {}, {}) W/sr",
                    p.x,
                    p.y,
                    p.z,
                    i[0],
                    i[1],
                    i[2]
                );
            }
            Light::Area(a) => {
                let (r, f) = (a.radiance.0, l.flux().0);
                outln!(
                    "  area '{}': {} triangles, area {:.6}, radiance ({}, {}, {}) W/(m^2 sr), flux ({:.6}, {:.6}, {:.6}) W, one-sided; {} cosine-lobe points",
                    a.name,
                    a.triangles.len(),
                    a.area(),
                    r[0],
                    r[1],
                    r[2],
                    f[0],
                    f[1],
                    f[2],
                    a.points.len()
                );
            }
            Light::Environment(e) => {
                let m = e.max_radiance().0;
                outln!(
                    "  environment '{}': {}, largest radiance ({}, {}, {}) W/(m^2 sr); direct and indirect light only (no caustics)",
                    e.name,
                    if e.importance().is_some() {
                        "a latitude-longitude map"
                    } else {
                        "constant"
                    },
                    m[0],
                    m[1],
                    m[2]
                );
            }
        }
    }
    let c = &scene.camera;
    outln!(
        "camera: {}x{}, fov {} ({:?}), at ({}, {}, {})",
        c.width,
        c.height,
        c.fov,
        c.fov_axis,
        c.origin.x,
        c.origin.y,
        c.origin.z
    );
    let chains: Vec<String> = scene.render.chains.iter().map(|c| c.to_string()).collect();
    outln!("chains: [{}]", chains.join(", "));
    let start = std::time::Instant::now();
    let world = World::new(&scene);
    outln!(
        "bvh: {} (built in {:.1} ms)",
        world.bvh.stats(),
        start.elapsed().as_secs_f64() * 1e3
    );
    if let Some(id) = a.triangle {
        match scene.locate(id) {
            Some((m, face)) => outln!("triangle {id}: mesh {} face {face}", m.name),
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
    let field = scene::generate::FIELD_NAMES.contains(&a.name.as_str());
    if !field && (a.triangles.is_some() || a.seed.is_some()) {
        return Err(Error::Invalid(format!(
            "--triangles and --seed are for the field-like scenes ({}), not '{}'",
            scene::generate::FIELD_NAMES.join(", "),
            a.name
        )));
    }
    let scenes = if field {
        vec![scene::generate::field(
            &a.name,
            a.triangles,
            a.seed.unwrap_or(1),
        )?]
    } else {
        names
            .iter()
            .map(|n| scene::generate::generate(n, a.resolution))
            .collect::<Result<Vec<_>>>()?
    };
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    for s in scenes {
        scene::generate::write(&s, &a.out)?;
        let tris: usize = s.meshes.iter().map(|(_, m)| m.triangle_count()).sum();
        eprintln!(
            "wrote {} ({} triangles)",
            a.out.join(format!("{}.toml", s.name)).display(),
            tris
        );
    }
    Ok(())
}

/// Every chain the scene's materials allow up to `depth` specular vertices
/// (default: the scene's depth), at most
/// [`scene::mitsuba::MAX_CHAIN_VERTICES`].
pub(super) fn chains_to_depth(scene: &Scene, depth: Option<u32>) -> Vec<ChainType> {
    let k = depth.unwrap_or(scene.render.max_depth);
    let k = k.min(scene::mitsuba::MAX_CHAIN_VERTICES) as usize;
    scene::chain::chains_up_to(k, &scene.materials)
}

/// Parses chain types given on the command line.
pub fn parse_chains(list: &[String]) -> Result<Vec<ChainType>> {
    list.iter()
        .map(|s| s.parse::<ChainType>().map_err(Error::Invalid))
        .collect()
}

pub(super) fn check_exposure(e: f64) -> Result<()> {
    if !e.is_finite() || e.abs() > 64.0 {
        return Err(Error::Invalid(format!("exposure {e} is outside [-64, 64]")));
    }
    Ok(())
}

/// `pathcuts reference`.
pub fn reference(a: ReferenceArgs) -> Result<()> {
    check_reference_args(&a)?;
    let scene = load_scene_sized(&a.scene, a.size)?;
    let (chains, max_depth) = reference_chains(&a, &scene)?;
    let (w, h) = (scene.camera.width, scene.camera.height);
    let mut need = super::limits::Estimate::default();
    need.add("scene", super::limits::scene_bytes(&scene)).add(
        "images",
        super::limits::image_bytes(w, h, if a.halves { 3 } else { 1 }),
    );
    need.check(max_memory())?;
    let every = chains.is_none();
    let options = render::reference::ReferenceOptions {
        photons: a.photons,
        seed: a.seed,
        chains,
        max_depth,
        seconds: a.seconds,
        stop: Some(interrupt_flag()),
        part: a.part.unwrap_or_default(),
        until_batches: None,
        // The reference stays the plain light tracer (Fresnel picks).
        branching: false,
        later: if every || a.indirect {
            render::reference::LaterLandings::All
        } else {
            render::reference::LaterLandings::None
        },
    };
    // What the parts of one reference must agree on.
    let spec = serde_json::json!({
        "reference": {
            "photons": options.photons,
            "seed": options.seed,
            "chains": options.chains.as_ref().map(|cs| cs.iter().map(|c| c.to_string()).collect::<Vec<_>>()),
            "max_depth": options.max_depth,
            "later": format!("{:?}", options.later),
            "seconds": options.seconds,
        }
    })
    .to_string();
    if let Some(part) = a.part {
        return reference_part(&a, &scene, &options, &spec, part);
    }
    let (film, stats) = with_threads(a.threads, || {
        let world = World::new(&scene);
        let batch = render::reference::BATCH;
        let per_light = if a.halves {
            2 * a.photons.div_ceil(2).div_ceil(batch) * batch
        } else {
            a.photons.div_ceil(batch) * batch
        };
        let total = per_light * scene.lights.len().max(1) as u64;
        let pb = progress_bar(total, "photons");
        let r = if a.halves {
            render::reference::light_trace_halves(&world, &options, &|n| pb.inc(n))
        } else {
            render::reference::light_trace(&world, &options, &|n| pb.inc(n))
        };
        pb.finish_and_clear();
        r
    })?;
    let info = output::ImageInfo {
        spec: String::new(),
        comment: format!(
            "pathcuts reference {} --photons {} --seed {}{}",
            a.scene.display(),
            stats.photons,
            a.seed,
            match stats.noise {
                Some(n) => format!(" --halves (noise {n:.3e})"),
                None => String::new(),
            }
        ),
        passes: (stats.photons / render::reference::BATCH) as u32,
        stop: String::new(),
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
    if let Some(n) = stats.noise {
        eprintln!(
            "noise of the mean of two halves: relMSE {n:.3e} (standard error {:.1e})",
            stats.noise_error.unwrap_or(0.0)
        );
    }
    if a.json {
        outln!(
            "{}",
            serde_json::json!({
                "photons": stats.photons,
                "splats": stats.splats,
                "seconds": stats.seconds,
                "noise": stats.noise,
                "noise_error": stats.noise_error,
            })
        );
    }
    Ok(())
}

/// The reference's flags checked before any work.
fn check_reference_args(a: &ReferenceArgs) -> Result<()> {
    check_exposure(a.exposure)?;
    check_output(&a.exr, "exr")?;
    if let Some(p) = &a.output {
        check_output(p, "png")?;
    }
    if let (Some(part), Some(_)) = (a.part, &a.output) {
        return Err(Error::Invalid(format!(
            "--part {part}: a part's image is a share of the photons, not a picture: leave out -o and give it to `pathcuts merge -o`"
        )));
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
    if a.indirect && !a.caustics && a.chains.is_none() {
        return Err(Error::Invalid(
            "--indirect does not apply: without --chains or --caustics every landing is splatted; leave it out".into(),
        ));
    }
    if a.direct && !a.caustics && a.chains.is_none() {
        return Err(Error::Invalid(
            "--direct does not apply: without --chains or --caustics every photon is splatted, direct light included; leave it out".into(),
        ));
    }
    Ok(())
}

/// The chains the reference traces (`None`: every landing) with `--direct`
/// and `--caustics`, and the depth its photons are followed to.
fn reference_chains(a: &ReferenceArgs, scene: &Scene) -> Result<(Option<Vec<ChainType>>, u32)> {
    let mut chains = match a.chains.as_deref() {
        // No first landing: with --indirect, the indirect light alone.
        Some([one]) if one == "none" => Some(Vec::new()),
        list => list.map(parse_chains).transpose()?,
    };
    if a.caustics {
        chains = Some(chains_to_depth(scene, a.max_depth));
    }
    if a.direct
        && let Some(cs) = &mut chains
    {
        cs.push(crate::scene::ChainType(Vec::new()));
    }
    // The photons follow every interaction the chains need.
    let longest = chains.iter().flatten().map(|c| c.len()).max().unwrap_or(0) as u32;
    let max_depth = match a.max_depth {
        Some(d) if d < longest => {
            let c = chains
                .iter()
                .flatten()
                .find(|c| c.len() as u32 > d)
                .unwrap();
            return Err(Error::Invalid(format!(
                "chain {c} has {} specular vertices, more than --max-depth {d}: its paths could not be traced",
                c.len()
            )));
        }
        Some(d) => d,
        // Every path: to the scene's depth, as the render goes.
        None if chains.is_none() => scene.render.max_depth,
        None => longest.max(16),
    };
    Ok((chains, max_depth))
}

/// A part of the reference (`--part`): its share of the photons, written
/// with the fingerprint that `pathcuts merge` checks.
fn reference_part(
    a: &ReferenceArgs,
    scene: &Scene,
    options: &render::reference::ReferenceOptions,
    spec: &str,
    part: render::parts::Part,
) -> Result<()> {
    let (exact, stats) = with_threads(a.threads, || {
        let world = World::new(scene);
        render::reference::light_trace_exact(&world, options, &|_| {})
    })?;
    let info = output::ImageInfo {
        spec: spec.to_string(),
        comment: command_line(),
        passes: (stats.photons / render::reference::BATCH) as u32,
        stop: String::new(),
    };
    let fp = render::parts::fingerprint(scene, spec);
    render::parts::write_part(&a.exr, &exact, &info, part, &fp)?;
    eprintln!(
        "traced part {part}: {} photons per light in {:.2} s",
        stats.photons, stats.seconds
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
        outln!(
            "{}",
            serde_json::json!({"rmse": m.rmse, "relmse": m.relmse, "bias": m.bias})
        );
    } else {
        outln!("rmse   {:.6e}", m.rmse);
        outln!("relmse {:.6e}", m.relmse);
        outln!(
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

/// Solver counts as JSON: starts, solutions (those restarts rescued, by
/// restart), iterations, rejections by reason (every start is a solution
/// or a rejection).
pub fn solve_stats_json(s: &crate::solve::SolveStats) -> serde_json::Value {
    let rejected: serde_json::Map<String, serde_json::Value> = crate::solve::RejectReason::ALL
        .iter()
        .map(|r| (r.name().to_string(), s.rejected(*r).into()))
        .collect();
    let rescued: serde_json::Map<String, serde_json::Value> = crate::solve::method::Restart::ALL
        .iter()
        .map(|r| (r.name().to_string(), s.rescued[r.index()].into()))
        .collect();
    serde_json::json!({
        "starts": s.starts,
        "solutions": s.solutions,
        "iterations": s.iterations,
        "restarts": s.restarts,
        "restarted": s.restarted,
        "rescued": rescued,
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
    outln!(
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
        max_depth: a.mitsuba_max_depth,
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
