//! The resolved settings of a render ([`RenderSpec`]): what `pathcuts
//! render` writes, as JSON, into the EXR header (attribute `pathcuts.spec`)
//! and into `--stats` (`spec`), so that an image says how it was made.
//! Every value is the one the render used, defaults included; a setting
//! that does not apply to the render is left out.

use serde::Serialize;

use super::RenderOptions;
use super::adaptive::Adaptive;
use super::caustics::TupleFinder;
use super::splat::SplatOptions;
use crate::math::Float;
use crate::tuples::PhotonOptions;

/// The version of the document's layout.
pub const VERSION: u32 = 1;

/// A render's resolved settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RenderSpec {
    /// [`VERSION`].
    pub version: u32,
    /// The integrators summed: `gather`, `adaptive gather`, `splat +
    /// gather`, `splat + adaptive gather`.
    pub integrator: &'static str,
    /// Samples per pixel and pass.
    pub spp: u32,
    /// Passes asked for (the EXR's `passes` says how many were done).
    pub passes: u32,
    /// The time budget, seconds.
    pub seconds: Option<Float>,
    /// The most specular bounces of the camera's paths.
    pub camera_specular_depth: u32,
    /// Camera branches below this throughput are dropped.
    pub min_throughput: Float,
    /// Direct light is added.
    pub direct_light: bool,
    /// The indirect light (paths with more diffuse vertices).
    pub indirect: Option<super::indirect::Indirect>,
    /// The caustics, when the render has chains.
    pub caustics: Option<CausticsSpec>,
    /// Adaptive refinement.
    pub adaptive: Option<Adaptive>,
    /// The light-side splat.
    pub splat: Option<SplatOptions>,
    /// Cosine-lobe points standing for an area light.
    pub area_light_points: u32,
    /// Tile side, pixels.
    pub tile: u32,
    /// The render's seed (`--seed`; 0: every estimator's fixed seed).
    pub seed: u64,
}

/// The caustics' settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CausticsSpec {
    /// The chain types, light side first.
    pub chains: Vec<String>,
    /// Newton's cost and least squares, where a camera sample gathers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solve: Option<SolveSpec>,
    /// The tuple finder, where a camera sample gathers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tuples: Option<TuplesSpec>,
}

/// Newton's settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SolveSpec {
    /// The cost.
    pub cost: String,
    /// The least-squares method of a step.
    pub least_squares: String,
}

/// The tuple finder's settings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TuplesSpec {
    /// `brute`, `pathcuts`, `photons`, `union` (hybrid) or `seeded`.
    pub finder: String,
    /// Path cuts' bounding arithmetic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub variant: Option<String>,
    /// Photons per light point and chain family.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub photons: Option<u64>,
    /// The gather radius (`null`: chosen per scene).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radius: Option<Option<Float>>,
    /// The nearest photons kept per gather.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub k: Option<usize>,
    /// Steps of the photon walk.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub walk: Option<u32>,
    /// Where Newton starts on a photon's tuple.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub newton_start: Option<String>,
    /// The photons' emission seed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

fn lower(d: impl std::fmt::Debug) -> String {
    format!("{d:?}").to_lowercase()
}

impl TuplesSpec {
    fn finder(finder: &str, variant: Option<String>) -> Self {
        TuplesSpec {
            finder: finder.into(),
            variant,
            photons: None,
            radius: None,
            k: None,
            walk: None,
            newton_start: None,
            seed: None,
        }
    }

    fn with_photons(self, o: &PhotonOptions) -> Self {
        TuplesSpec {
            photons: Some(o.photons),
            radius: Some(o.radius),
            k: Some(o.k),
            walk: Some(o.walk),
            newton_start: Some(lower(o.start)),
            seed: Some(o.seed),
            ..self
        }
    }
}

impl RenderSpec {
    /// The spec of `options`, with the number of cosine-lobe points an
    /// area light is stood for by.
    pub fn of(options: &RenderOptions, area_light_points: u32) -> Self {
        let gathers = options.splat.is_none() || options.path.max_depth > 0;
        let caustics = options.caustics.as_ref().map(|c| {
            let gather = gathers && !c.chains.is_empty();
            CausticsSpec {
                chains: c.chains.iter().map(|c| c.to_string()).collect(),
                solve: gather.then(|| SolveSpec {
                    cost: format!("{:?}", c.solve.cost),
                    least_squares: format!("{:?}", c.solve.solver),
                }),
                tuples: gather.then(|| match &c.tuples {
                    TupleFinder::Brute => TuplesSpec::finder("brute", None),
                    TupleFinder::PathCuts(v) => TuplesSpec::finder("pathcuts", Some(lower(v))),
                    TupleFinder::Photons(p) => TuplesSpec::finder("photons", None).with_photons(p),
                    TupleFinder::Hybrid(h) => {
                        TuplesSpec::finder(&lower(h.mode), Some(lower(h.variant)))
                            .with_photons(&h.photons)
                    }
                }),
            }
        });
        let integrator = match (&options.splat, &options.adaptive) {
            (Some(_), Some(_)) => "splat + adaptive gather",
            (Some(_), None) => "splat + gather",
            (None, Some(_)) => "adaptive gather",
            (None, None) => "gather",
        };
        RenderSpec {
            version: VERSION,
            integrator,
            spp: options.spp,
            passes: options.passes,
            seconds: options.seconds,
            camera_specular_depth: options.path.max_depth,
            min_throughput: options.path.min_throughput,
            direct_light: options.direct_light,
            indirect: options.indirect,
            caustics,
            adaptive: options.adaptive,
            splat: options.splat,
            area_light_points,
            tile: options.tile,
            seed: 0,
        }
    }

    /// The spec as JSON.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a render spec is plain data")
    }
}
