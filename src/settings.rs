//! The integrator's settings, declared once: each field of
//! [`IntegratorSettings`] is a `pathcuts render` flag (clap's derive: its
//! name, type, range or choices, and help) and a key of a TOML scene's
//! `[integrator]` table (the field's name), whose value is parsed by the
//! same flag's parser, so that the two cannot disagree. The command line
//! wins over the table, the table over the default; the default of each
//! lives with the code that uses it (named in its help). Adding a setting
//! is adding a field here, and reading it where the render is set up.
//!
//! (`--splat` and `--gather`, the two ways of rendering the directly seen
//! caustics, are one TOML key, `splat = true | false`: a mode, not a
//! setting of either.)

use clap::{Args, FromArgMatches};

/// Declares [`IntegratorSettings`] and what the list of its fields gives:
/// the keys, the fallback of one set of settings to another, the names of
/// those given. (A macro because the field list is the declaration: no
/// crate derives a per-field `or` for a clap struct.)
macro_rules! integrator_settings {
    (
        $(#[$meta:meta])*
        pub struct $name:ident {
            $(
                $(#[$field_meta:meta])*
                [$($applies:ident),*]
                pub $field:ident: Option<$ty:ty>,
            )*
        }
    ) => {
        $(#[$meta])*
        pub struct $name {
            $(
                $(#[$field_meta])*
                pub $field: Option<$ty>,
            )*
        }

        impl $name {
            /// The settings' names: the TOML keys, and the flags with `-`
            /// for `_`.
            pub const KEYS: &'static [&'static str] = &[$(stringify!($field)),*];

            /// Each setting from `self` where given, else from `fallback`
            /// (the command line over the scene file).
            pub fn or(self, fallback: &Self) -> Self {
                $name {
                    $($field: self.$field.or_else(|| fallback.$field.clone()),)*
                }
            }

            /// The settings given, each with what it needs of the render
            /// to apply ([`Applies`]).
            pub fn given_with_needs(&self) -> Vec<(&'static str, &'static [Applies])> {
                let mut given = Vec::new();
                $(
                    if self.$field.is_some() {
                        given.push((stringify!($field), &[$(Applies::$applies),*][..]));
                    }
                )*
                given
            }

            /// The names of the settings given.
            pub fn given(&self) -> Vec<&'static str> {
                let mut names = Vec::new();
                $(
                    if self.$field.is_some() {
                        names.push(stringify!($field));
                    }
                )*
                names
            }
        }
    };
}

integrator_settings! {
    /// The integrator's settings (module docs): each `None` where not given.
    #[derive(Clone, Debug, Default, PartialEq, Args, serde::Serialize)]
    #[command(next_help_heading = "Integrator settings (also the keys of a TOML scene's [integrator] table)")]
    pub struct IntegratorSettings {
        /// How triangle tuples are found (default photons).
        #[arg(hide = true, long, value_enum)]
        [Gather]
        pub tuples: Option<TupleMethod>,
        /// The bounding arithmetic of path cuts for `--tuples
        /// pathcuts|hybrid|seeded` (default specialized: the specialised
        /// operations and the critical and medium checks; plain: the talk's).
        #[arg(hide = true, long, value_enum)]
        [Gather, PathCuts]
        pub variant: Option<VariantArg>,
        /// Photons per light and chain for `--tuples photons|hybrid|seeded`
        /// (default 2^21: at 512x512, 4 spp, 2^20 is 1.2x slower on the
        /// sphere, whose larger gather radius hands out more tuples, for no
        /// more energy).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u64).range(1..=(1u64 << 32)))]
        [Gather, PhotonTuples]
        pub photons: Option<u64>,
        /// Gather radius for `--tuples photons|hybrid|seeded` (scene units;
        /// default: about 64 photons per gather).
        #[arg(hide = true, long, value_parser = parse_positive)]
        [Gather, PhotonTuples]
        pub radius: Option<f64>,
        /// At most the k nearest photons within the radius per gather
        /// (default 128; 0: no cap).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u32).range(0..=(1 << 20)))]
        [Gather, PhotonTuples]
        pub k: Option<u32>,
        /// Steps of the photon walk for `--tuples photons` (default 4):
        /// where Newton, started at a photon, converges with a vertex just
        /// outside its triangle, move it to the triangle across that edge
        /// and solve again (0: off).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u32).range(0..=64))]
        [Gather, PhotonTuples]
        pub photon_walk: Option<u32>,
        /// The cost function Newton drives to zero (default
        /// normalization-free).
        #[arg(hide = true, long, value_enum)]
        [Gather]
        pub cost: Option<CostArg>,
        /// The least-squares solver of each Newton step (default auto).
        #[arg(hide = true, long, value_enum)]
        [Gather]
        pub solver: Option<SolverArg>,
        /// How each start is solved: full-path Newton restarted by the walk
        /// from the first vertex where it ends rejected (auto), either alone
        /// (default auto).
        #[arg(hide = true, long, value_enum)]
        [Gather]
        pub solve_method: Option<MethodArg>,
        /// Where Newton starts on a photon-found tuple: at the photon's
        /// barycentrics, or at the solver's seed grid (the centroid (1/3,
        /// 1/3)), the talk's start for comparing the costs (default photon).
        #[arg(hide = true, long, value_enum)]
        [Gather, PhotonTuples]
        pub newton_start: Option<StartArg>,
        /// Adaptive refinement: after each pass, re-integrate the pixels off
        /// the line through their neighbours (a second difference) over a
        /// quadtree of cells down to 2^-L of a pixel side, splitting where a
        /// cell is off the line through its neighbours (default 0: off).
        #[arg(long, value_parser = clap::value_parser!(u32).range(0..=8))]
        []
        pub adaptive: Option<u32>,
        /// The threshold of `--adaptive`: a value is off the line when a
        /// channel's distance from it exceeds this times the largest value
        /// plus a tenth of the image's mean (default 0.05).
        #[arg(hide = true, long, value_parser = parse_positive)]
        [Adaptive]
        pub adaptive_threshold: Option<f64>,
        /// The widest image of a splatted beam, in pixels (default 0.5).
        #[arg(hide = true, long, value_parser = parse_edge)]
        [Splat]
        pub splat_edge: Option<f64>,
        /// The splat's stopping rule without `--seconds`: sub-triangles whose
        /// flux at stake is below this share of the image's mean caustic
        /// pixel are completed by seeded photons instead of split (default
        /// 0.005).
        #[arg(hide = true, long, value_parser = parse_positive)]
        [Splat]
        pub splat_tolerance: Option<f64>,
        /// Under --seconds, the share of the budget the splat's tail (the
        /// caustics of the minor chains, light-traced) traces for, in (0, 1]
        /// (default 0.05, less for a tail under 0.1% of the caustics; a
        /// study setting, for tuning).
        #[arg(hide = true, long, value_parser = parse_share)]
        [Splat]
        pub splat_tail_share: Option<f64>,
        /// The most times a splatted root triangle is split (default 16: an
        /// upper limit; the flux at stake decides).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u32).range(0..=16))]
        [Splat]
        pub splat_depth: Option<u32>,
        /// Paths traced from each diffuse point the camera reaches for its
        /// indirect light whose vertex next to the light is diffuse (diffuse
        /// interreflection; next-event estimation at each diffuse vertex;
        /// default: as many as a pilot predicts for an image noise of relMSE
        /// 1e-4, from 4 to 64, and 4 per pass under --seconds or --passes;
        /// 0: none).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u32).range(0..=65536))]
        []
        pub indirect_paths: Option<u32>,
        /// Photons per light light-traced, aimed at the specular objects, for
        /// the indirect light whose vertex next to the light is specular (a
        /// caustic that reflects on diffusely), at the diffuse points the
        /// camera sees directly (default 64 per pixel, 2^22 at 256x256, fewer
        /// where a pilot predicts their noise under relMSE 2.5e-5; in a
        /// closed room, where the light tracer takes the diffuse
        /// interreflection too, as many as a pilot predicts for an image noise
        /// of relMSE 1e-3, at most 1,024 per pixel; under --seconds the trace
        /// runs for 30% of the budget instead; none where a pilot gives the
        /// class to the camera's paths through the caustic map; 0: none).
        #[arg(hide = true, long, value_parser = clap::value_parser!(u64).range(0..=(1u64 << 36)))]
        []
        pub indirect_photons: Option<u64>,
        /// The seed of the indirect light's paths and photons (default fixed):
        /// renders with two seeds are independent estimates of it, for its
        /// noise.
        #[arg(hide = true, long)]
        []
        pub indirect_seed: Option<u64>,
        /// Progressive passes of `--spp` samples per pixel each (the pattern
        /// shifts per pass); the image is their mean (default 1; with
        /// `--seconds`, unlimited). One pass without `--seconds` or
        /// `--adaptive` integrates the direct light over the pixels where it
        /// has an edge (an 8x8 grid of rays there).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
        []
        pub passes: Option<u32>,
        /// The seed of every seeded estimator: the census, the splat's and the
        /// gather's photons, the direct light's samples of area lights and the
        /// environment, the indirect light (unless --indirect-seed), the
        /// rotation of the points that stand for area lights in the caustics
        /// (so the mean over seeds converges to the emitter's integral).
        /// Renders with two seeds are independent images; 0 (the default)
        /// keeps the fixed seeds, so that a render is reproducible.
        #[arg(long)]
        []
        pub seed: Option<u64>,
    }
}

/// What a setting needs of the render to apply; a setting given where it
/// does not apply is refused, with the reason, instead of ignored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Applies {
    /// A camera sample that gathers caustics (chains, and camera bounces
    /// where the splat takes the directly seen caustics).
    Gather,
    /// Photon tuples (`--tuples photons|hybrid|seeded`).
    PhotonTuples,
    /// Path cuts (`--tuples pathcuts|hybrid|seeded`).
    PathCuts,
    /// The light-side splat.
    Splat,
    /// Adaptive refinement (`--adaptive L`, `L >= 1`).
    Adaptive,
}

impl IntegratorSettings {
    /// The setting `key` with `value` spelled as on the command line, parsed
    /// by its flag's parser (a TOML `[integrator]` key): `Err` with the
    /// reason, an unknown key's included.
    pub fn parse_key(key: &str, value: &str) -> Result<Self, String> {
        if !Self::KEYS.contains(&key) {
            return Err(format!(
                "unknown key '{key}': expected splat or one of {}",
                Self::KEYS.join(", ")
            ));
        }
        let command = Self::augment_args(clap::Command::new("integrator").no_binary_name(true));
        let flag = format!("--{}={value}", key.replace('_', "-"));
        let reason = |e: clap::Error| {
            let text = e.to_string();
            let first = text.lines().next().unwrap_or_default();
            first.strip_prefix("error: ").unwrap_or(first).to_string()
        };
        let matches = command.try_get_matches_from([flag]).map_err(reason)?;
        Self::from_arg_matches(&matches).map_err(reason)
    }
}

/// A beam width in pixels, in [1e-3, 1e3].
fn parse_edge(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if (1e-3..=1e3).contains(&t) => Ok(t),
        _ => Err(format!(
            "`{s}` is not a width in pixels between 0.001 and 1000"
        )),
    }
}

/// A share in (0, 1].
fn parse_share(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t > 0.0 && t <= 1.0 => Ok(t),
        _ => Err(format!("`{s}` is not a share in (0, 1]")),
    }
}

/// A positive, finite number.
fn parse_positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(t),
        _ => Err(format!("`{s}` is not a positive finite number")),
    }
}

/// Newton's start on photon-found tuples.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum StartArg {
    /// The photon's barycentrics (hybrid finders fall back to the grid).
    Photon,
    /// The solver's seed grid (the centroid).
    Grid,
}

/// Tuple finders.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TupleMethod {
    /// Every tuple of candidate triangles that passes exact plane-side tests.
    Brute,
    /// Path cuts: a hierarchy traversal pruned by interval bounds.
    Pathcuts,
    /// Photon-traced tuples, solved from each photon's barycentrics.
    Photons,
    /// The union of photon tuples and path cuts (photon tuples solved from
    /// their photon's barycentrics, the others from the seed grid).
    Hybrid,
    /// Path cuts, with the tuples photons also reached solved first and from
    /// the photon's barycentrics.
    Seeded,
}

/// Bounding arithmetic of path cuts (see `interval::Variant`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum VariantArg {
    /// Plain intervals, as in the talk.
    Plain,
    /// Specialised interval operations.
    Specialized,
    /// Affine arithmetic.
    Affine,
    /// Cut when any of the three cuts.
    Combined,
    /// Specialised intervals plus barycentric subdivision of leaf tuples.
    Refined,
}

impl VariantArg {
    /// The library's variant.
    pub fn variant(self) -> crate::interval::Variant {
        match self {
            VariantArg::Plain => crate::interval::Variant::Plain,
            VariantArg::Specialized => crate::interval::Variant::Specialized,
            VariantArg::Affine => crate::interval::Variant::Affine,
            VariantArg::Combined => crate::interval::Variant::Combined,
            VariantArg::Refined => crate::interval::Variant::Refined,
        }
    }
}

/// Cost functions (see `solve::Cost`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum CostArg {
    /// The talk's normalization-free cost `w_t x (v_{i+1} - v_i)`.
    NormalizationFree,
    /// The Path Cuts cost `n_hat - h / |h|`.
    PathCuts,
}

/// Solve methods (see `solve::Method`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum MethodArg {
    /// Full-path Newton, restarted by the walk where it ends rejected.
    Auto,
    /// Full-path Newton only (the talk's solver).
    FullPath,
    /// The walk from the first vertex only (variable reduction).
    Reduced,
}

/// Least-squares solvers (see `solve::LeastSquares`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverArg {
    /// QR up to three vertices, banded above.
    Auto,
    /// Householder QR.
    Qr,
    /// Normal equations with Cholesky.
    NormalEquations,
    /// SVD.
    Svd,
    /// Banded block-tridiagonal QR.
    Banded,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A TOML key parses as its flag does: the same value, the same range,
    /// the same choices; an unknown key is refused with the keys there are.
    #[test]
    fn a_key_parses_as_its_flag() {
        let s = IntegratorSettings::parse_key("splat_depth", "5").unwrap();
        assert_eq!(s.splat_depth, Some(5));
        assert_eq!(s.given(), vec!["splat_depth"]);
        let e = IntegratorSettings::parse_key("splat_depth", "17").unwrap_err();
        assert!(e.contains("17"), "{e}");
        let s = IntegratorSettings::parse_key("solve_method", "full-path").unwrap();
        assert_eq!(s.solve_method, Some(MethodArg::FullPath));
        let e = IntegratorSettings::parse_key("tuples", "fast").unwrap_err();
        assert!(e.contains("fast"), "{e}");
        let e = IntegratorSettings::parse_key("splat_dpeth", "4").unwrap_err();
        assert!(e.contains("unknown key 'splat_dpeth'"), "{e}");
        assert!(IntegratorSettings::parse_key("radius", "-1").is_err());
        // Every key is a flag of the render command's parser.
        for key in IntegratorSettings::KEYS {
            let flag = key.replace('_', "-");
            let command = IntegratorSettings::augment_args(clap::Command::new("integrator"));
            assert!(
                command
                    .get_arguments()
                    .any(|a| a.get_long() == Some(flag.as_str())),
                "{key}"
            );
        }
    }

    /// The command line's settings win; the scene's fill the rest.
    #[test]
    fn or_takes_the_first_given() {
        let cli = IntegratorSettings {
            splat_depth: Some(3),
            ..Default::default()
        };
        let file = IntegratorSettings {
            splat_depth: Some(5),
            photons: Some(4096),
            ..Default::default()
        };
        let both = cli.or(&file);
        assert_eq!((both.splat_depth, both.photons), (Some(3), Some(4096)));
        assert_eq!(both.given(), vec!["photons", "splat_depth"]);
    }
}
