//! The resolved settings of a render, as one JSON document: what
//! `pathcuts render` writes into the EXR header (attribute
//! `pathcuts.spec`) and into `--stats` (`spec`), so that an image says how
//! it was made. Every value is the one the render used, defaults
//! included; a setting that does not apply to the render is absent.

use serde_json::{Value, json};

use super::RenderOptions;
use super::caustics::TupleFinder;
use crate::tuples::PhotonOptions;

/// The version of the document's layout.
pub const VERSION: u32 = 1;

fn photons(o: &PhotonOptions) -> Value {
    json!({
        "photons": o.photons,
        "radius": o.radius,
        "k": o.k,
        "walk": o.walk,
        "newton_start": format!("{:?}", o.start).to_lowercase(),
        "seed": o.seed,
    })
}

/// The spec of `options`, with the number of cosine-lobe points an area
/// light is stood for by.
pub fn resolved(options: &RenderOptions, area_light_points: u32) -> Value {
    let gathers = options.splat.is_none() || options.path.max_depth > 0;
    let caustics = options.caustics.as_ref().map(|c| {
        let mut v = json!({
            "chains": c.chains.iter().map(|c| c.to_string()).collect::<Vec<_>>(),
        });
        if gathers && !c.chains.is_empty() {
            v["solve"] = json!({
                "cost": format!("{:?}", c.solve.cost),
                "least_squares": format!("{:?}", c.solve.solver),
            });
            v["tuples"] = match &c.tuples {
                TupleFinder::Brute => json!({"finder": "brute"}),
                TupleFinder::PathCuts(variant) => {
                    json!({"finder": "pathcuts", "variant": format!("{variant:?}").to_lowercase()})
                }
                TupleFinder::Photons(p) => {
                    let mut v = photons(p);
                    v["finder"] = json!("photons");
                    v
                }
                TupleFinder::Hybrid(h) => {
                    let mut v = photons(&h.photons);
                    v["finder"] = json!(format!("{:?}", h.mode).to_lowercase());
                    v["variant"] = json!(format!("{:?}", h.variant).to_lowercase());
                    v
                }
            };
        }
        v
    });
    let integrator = match (&options.splat, &options.adaptive) {
        (Some(_), Some(_)) => "splat + adaptive gather",
        (Some(_), None) => "splat + gather",
        (None, Some(_)) => "adaptive gather",
        (None, None) => "gather",
    };
    json!({
        "version": VERSION,
        "integrator": integrator,
        "spp": options.spp,
        "passes": options.passes,
        "seconds": options.seconds,
        "camera_specular_depth": options.path.max_depth,
        "min_throughput": options.path.min_throughput,
        "direct_light": options.direct_light,
        "caustics": caustics,
        "adaptive": options.adaptive.map(|a| json!({"levels": a.levels, "threshold": a.threshold})),
        "splat": options.splat.map(|s| json!({
            "max_edge": s.max_edge,
            "dark_edge": s.dark_edge,
            "min_depth": s.min_depth,
            "max_depth": s.max_depth,
        })),
        "area_light_points": area_light_points,
        "tile": options.tile,
    })
}
