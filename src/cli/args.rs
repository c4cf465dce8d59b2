//! Command-line arguments (clap).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub use crate::settings::{CostArg, MethodArg, SolverArg, StartArg, TupleMethod, VariantArg};

/// pathcuts: deterministic specular caustics.
#[derive(Debug, Parser)]
#[command(name = "pathcuts", version, about, long_about = None)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
    /// Mitsuba scene parameter `name=value` (overrides `<default>`), repeatable.
    #[arg(short = 'D', global = true, value_parser = crate::scene::mitsuba::parse_define)]
    pub define: Vec<(String, String)>,
    /// Mitsuba scenes: unknown elements, attributes and missing files are
    /// warnings instead of errors.
    #[arg(long, global = true)]
    pub lenient: bool,
    /// Area lights: the caustics see each as this many points (cosine lobes
    /// stratified over a flat emitter, isotropic points inside a sphere
    /// emitter), and the direct light takes this many
    /// samples of it per shading point (randomized per point); the light
    /// tracer samples it exactly. Default: 64 without `--seconds`; under a
    /// budget four per second of it, 16 to 64.
    #[arg(hide = true, long, global = true,
          value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub area_light_points: Option<u32>,
    /// Refuse runs estimated to need more memory than this (e.g. `8G`);
    /// default: the memory the machine has available.
    #[arg(long, global = true, value_parser = super::limits::parse_memory)]
    pub max_memory: Option<u64>,
}

/// The subcommands.
// (Parsed once per process: the size of the largest variant costs nothing.)
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Render a scene to PNG and/or EXR.
    #[command(
        after_help = "Study and tuning flags (the tuple finders, the solver, the splat's and \
                            the indirect light's constants, chains, false colour): `pathcuts render \
                            --help-all`."
    )]
    Render(RenderArgs),
    /// Print a scene's meshes, materials, lights and hierarchy statistics.
    Info(InfoArgs),
    /// Write one of the project's procedural scenes (scene file and OBJ meshes).
    Generate(GenerateArgs),
    /// Render an unbiased reference with the light tracer.
    Reference(ReferenceArgs),
    /// Compare two EXR images: RMSE, relMSE and relative bias.
    Compare(CompareArgs),
    /// Solve one specular chain problem given as JSON; print the solutions as JSON.
    Solve(SolveArgs),
    /// Find the triangle tuples of one chain at one shading point; print JSON.
    Tuples(TuplesArgs),
    /// Write a scene as a Mitsuba 3 scene (XML and PLY meshes).
    Export(ExportArgs),
    /// Add the parts of a render (`render --part i/n`) into one image.
    Merge(MergeArgs),
}

/// `pathcuts merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The parts' EXR files, each written by `render --part i/n`: all n of
    /// one render, each once, in any order.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Write the merged linear float OpenEXR here.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Write a tone-mapped sRGB PNG here.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// PNG exposure in stops (needs -o).
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f64>,
}

/// `pathcuts export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The scene file (.toml or .xml).
    pub scene: PathBuf,
    /// The Mitsuba 3 XML file to write (meshes go beside it).
    #[arg(long)]
    pub mitsuba: PathBuf,
    /// The `ptracer` integrator's `max_depth` (Mitsuba's path depth in
    /// segments: a path through `k` specular vertices to a diffuse point
    /// seen by the camera has `k + 2`); pathcuts' own `--max-depth` counts
    /// specular bounces instead.
    #[arg(long)]
    pub mitsuba_max_depth: Option<u32>,
    /// Dielectrics only transmit (`specular_reflectance` 0), for T-only chains.
    #[arg(long)]
    pub transmission_only: bool,
    /// Write ASCII PLY instead of binary.
    #[arg(long)]
    pub ascii_ply: bool,
    /// Samples per pixel of the exported sampler.
    #[arg(long)]
    pub spp: Option<u32>,
}

/// `pathcuts tuples`.
#[derive(Debug, Args)]
pub struct TuplesArgs {
    /// The scene file.
    pub scene: PathBuf,
    /// The chain type, e.g. `TT`.
    #[arg(long)]
    pub chain: String,
    /// The shading point seen through pixel `i,j` (column, row).
    #[arg(long)]
    pub pixel: Option<String>,
    /// The shading point `x,y,z` (on a diffuse surface).
    #[arg(long)]
    pub at: Option<String>,
    /// Override the scene's resolution, WxH (for `--pixel`).
    #[arg(long, value_parser = super::parse_size)]
    pub size: Option<(u32, u32)>,
    /// The tuple finder.
    #[arg(long, value_enum, default_value_t = TupleMethod::Pathcuts)]
    pub method: TupleMethod,
    /// Bounding arithmetic of path cuts (specialized: the specialised
    /// operations and the critical and medium checks; plain: the talk's).
    #[arg(long, value_enum, default_value_t = VariantArg::Specialized)]
    pub variant: VariantArg,
    /// Photons per emitter and chain for `--method photons|hybrid|seeded`
    /// (an area light's points share them, and their tuples).
    #[arg(long, default_value_t = 1 << 21, value_parser = clap::value_parser!(u64).range(1..=1 << 32))]
    pub photons: u64,
    /// Gather radius for `--method photons|hybrid|seeded`.
    #[arg(long)]
    pub radius: Option<f64>,
    /// At most the k nearest photons within the radius per gather (0: no cap).
    #[arg(long, default_value_t = 128)]
    pub k: usize,
    /// Steps of the photon walk: where Newton, started at a photon,
    /// converges with a vertex just outside its triangle, move it to the
    /// triangle across that edge and solve again (0: off).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(0..=64))]
    pub photon_walk: u32,
    /// Index of the light.
    #[arg(long, default_value_t = 0)]
    pub light: usize,
    /// Newton starts per tuple: the n(n+1)/2 points of a barycentric grid.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub seed_grid: u32,
    /// Per-tile path cuts: the N x N pixel tile whose first pixel is
    /// `--pixel`, found per pixel and per tile (one traversal to the box of
    /// the tile's shading points, then a re-test per pixel); prints the
    /// counts and times of both.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub tile: Option<u32>,
}

/// `pathcuts solve`.
#[derive(Debug, Args)]
pub struct SolveArgs {
    /// The problem file (JSON; `-` for standard input).
    pub problem: PathBuf,
}

/// `pathcuts render`.
#[derive(Clone, Debug, Args)]
pub struct RenderArgs {
    /// The scene file (.toml).
    pub scene: PathBuf,
    /// Write a tone-mapped sRGB PNG here.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Write a linear float OpenEXR here.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// Override the scene's resolution, WxH.
    #[arg(long, value_parser = super::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Render only part `i` of `n` of the work (`i` from 0: the gather's
    /// tiles, the splat's roots and batches dealt round-robin) into an EXR
    /// that holds its exact sums; `pathcuts merge` adds the n parts into
    /// the image one process makes, bit for bit. Needs `--exr`.
    #[arg(long)]
    pub part: Option<crate::render::Part>,
    /// Samples per pixel (a fixed stratified pattern).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub spp: Option<u32>,
    /// The most specular vertices of a path (default: the scene's; a TOML
    /// scene's `max_depth`, 8 if it names none; a Mitsuba scene's
    /// `max_depth - 2`): the caustic chains of a scene that names none are
    /// every chain up to this length, and the camera's own specular
    /// bounces stop here too. As in `reference`, it counts specular
    /// interactions, not path segments.
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=12))]
    pub max_depth: Option<u32>,
    /// The most specular bounces of the camera's own paths (default
    /// `--max-depth`; 0: diffuse points seen directly only, as Mitsuba's
    /// `ptracer` renders them).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=64))]
    pub camera_specular_depth: Option<u32>,
    /// Stop after the pass during which this many seconds have passed
    /// since the command started (loading the scene included) and write
    /// the passes done (at least one); with `--seconds`, `--passes`
    /// defaults to unlimited.
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Render to the point where the render that wrote this EXR was
    /// interrupted (its `pathcuts.stop` attribute; same scene and flags):
    /// the same image, bit for bit.
    #[arg(long, conflicts_with = "seconds")]
    pub stop_at: Option<PathBuf>,
    /// Write a false-colour image of Newton iterations or accepted solutions
    /// per camera sample instead of the radiance (`--exr` holds the counts).
    #[arg(hide = true, long, value_enum)]
    pub false_color: Option<FalseColorArg>,
    /// Render every chain type over R and T of 1..=k specular vertices that
    /// the scene's materials allow (a dielectric reflects and refracts, a
    /// conductor or mirror only reflects), instead of `--chains`.
    #[arg(hide = true, long, conflicts_with = "chains", value_parser = clap::value_parser!(u32).range(1..=12))]
    pub max_specular: Option<u32>,
    /// PNG exposure in stops: pixels are scaled by 2^exposure before tone
    /// mapping (default 0; needs -o).
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f64>,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Caustic chain types, comma-separated (e.g. `T,TT,RT`; `none` for
    /// direct light only); default: the scene file's `chains`.
    #[arg(hide = true, long, value_delimiter = ',')]
    pub chains: Option<Vec<String>>,
    /// Write per-stage counts and times as JSON here.
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// Leave out direct light (caustics only, as `reference --chains` renders).
    #[arg(hide = true, long)]
    pub no_direct_light: bool,
    /// Integrate the caustics that the camera sees directly over each
    /// pixel from the light side (beams of light directions split until
    /// their image is at most `--splat-edge` pixels across) instead of at
    /// the camera's samples; points seen through the camera's own specular
    /// bounces still gather with `--tuples`.
    /// (The default wherever there are chains; spelled out, it refuses
    /// `--gather`.)
    #[arg(hide = true, long, conflicts_with = "gather")]
    pub splat: bool,
    /// Gather every caustic at the camera's samples (tuples, Newton and
    /// contributions, the talk's renderer) instead of splatting the
    /// directly seen ones from the light side.
    #[arg(hide = true, long)]
    pub gather: bool,
    /// The integrator's settings (also a TOML scene's `[integrator]` keys).
    #[command(flatten)]
    pub integrator: crate::settings::IntegratorSettings,
}

/// What `render --false-color` shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum FalseColorArg {
    /// Newton trial steps per camera sample.
    Iterations,
    /// Accepted solutions per camera sample.
    Solutions,
}

/// `pathcuts info`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The scene file (.toml).
    pub scene: PathBuf,
    /// Also name the mesh and face of this global triangle id.
    #[arg(long)]
    pub triangle: Option<u32>,
}

/// `pathcuts generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Scene name: a shipped scene (slab, pool, ring, sphere, plates) or
    /// `all`, or a field-like scene (wavy-slab, glass-ball, water,
    /// metal-ring) written as NAME-TRIANGLES-sSEED.
    pub name: String,
    /// Output folder: writes NAME.toml and NAME/*.obj there.
    #[arg(long, default_value = "scenes")]
    pub out: PathBuf,
    /// Tessellation: quads per heightfield side, segments of a ring or sphere,
    /// quads per plate side (default: the shipped scenes' value).
    #[arg(long, conflicts_with_all = ["triangles", "seed"])]
    pub resolution: Option<u32>,
    /// Field-like scenes: about this many specular triangles.
    #[arg(long)]
    pub triangles: Option<u64>,
    /// Field-like scenes: the seed of the waves, light and camera.
    #[arg(long)]
    pub seed: Option<u64>,
}

/// `pathcuts reference`.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// The scene file (.toml).
    pub scene: PathBuf,
    /// Write the linear float OpenEXR here.
    #[arg(long)]
    pub exr: PathBuf,
    /// Write a tone-mapped sRGB PNG here too.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Photons per light (rounded up to batches of 4096).
    #[arg(long, default_value_t = 1 << 22)]
    pub photons: u64,
    /// Stop after this many seconds (the image is rescaled to the photons traced).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Only splat photons whose specular history is one of these chain types
    /// (comma-separated, e.g. `TT,T`); default: every photon, direct light included.
    #[arg(long, value_delimiter = ',')]
    pub chains: Option<Vec<String>>,
    /// Only splat photons that took at least one specular interaction (every
    /// caustic up to `--max-depth`; with `--direct`, direct light too).
    #[arg(long, conflicts_with = "chains")]
    pub caustics: bool,
    /// With `--chains` or `--caustics`: also splat photons that land with no specular
    /// interaction (direct light), as a renderer without the restriction
    /// does (e.g. Mitsuba's `ptracer`).
    #[arg(long)]
    pub direct: bool,
    /// With `--chains` or `--caustics`: also splat the landings after a
    /// photon's first diffuse vertex (light with more diffuse vertices), as
    /// a renderer without the restriction does; without them every landing
    /// is splatted.
    #[arg(long)]
    pub indirect: bool,
    /// Seed of the random streams.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The most specular bounces a photon's path takes (default 16, or
    /// the longest of `--chains` when longer; a chain longer than a given
    /// depth is refused).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=64))]
    pub max_depth: Option<u32>,
    /// Trace the photons as two independent halves, write their mean, and
    /// report the mean's noise, relMSE(A, B) / 4 (also in the EXR comment).
    #[arg(long)]
    pub halves: bool,
    /// Trace only part `i` of `n` of the photon batches (`i` from 0) into
    /// an EXR of exact sums, for `pathcuts merge` (not with `--halves`).
    #[arg(long, conflicts_with = "halves")]
    pub part: Option<crate::render::Part>,
    /// Print the run's statistics as one JSON object on stdout
    /// (`photons`, `splats`, `seconds`, and `noise` with `--halves`).
    #[arg(long)]
    pub json: bool,
    /// Override the scene's resolution, WxH.
    #[arg(long, value_parser = super::parse_size)]
    pub size: Option<(u32, u32)>,
    /// PNG exposure in stops.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f64,
    /// Worker threads (default: all cores). The image does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

/// `pathcuts compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The image to test (.exr).
    pub a: PathBuf,
    /// The reference (.exr).
    pub b: PathBuf,
    /// Bias is measured over pixels whose reference luminance exceeds this.
    #[arg(long, default_value_t = 1e-3)]
    pub threshold: f64,
    /// Write a false-colour PNG of the relative error here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Relative error at which the false colour saturates.
    #[arg(long, default_value_t = 0.5)]
    pub scale: f64,
    /// Print `{"rmse", "relmse", "bias"}` as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}
