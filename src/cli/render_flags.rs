//! The `render` command's flags beyond parsing: the scene file's
//! `[integrator]` table fills those the command line leaves out, and a
//! flag that does not apply to the render the others ask for is refused
//! with the reason (exit 2) instead of being ignored.

use super::args::{RenderArgs, TupleMethod};
use crate::error::Error;
use crate::scene::ChainType;
use crate::settings::Applies;

type Result<T> = std::result::Result<T, Error>;

/// The render flags with those the command line leaves out taken from the
/// scene file's `[integrator]` table (the command line wins).
pub(crate) fn with_scene_integrator(a: RenderArgs, s: &crate::scene::RenderSettings) -> RenderArgs {
    RenderArgs {
        splat: a.splat || (!a.gather && s.splat == Some(true)),
        gather: a.gather || (!a.splat && s.splat == Some(false)),
        integrator: a.integrator.or(&s.integrator),
        ..a
    }
}

/// The flag of the setting `key`.
fn flag(key: &str) -> String {
    format!("--{}", key.replace('_', "-"))
}

/// Whether the render splats the directly seen caustics from the light
/// side: the default wherever there are chains, unless `--gather` (or
/// `--false-color`, which counts the gather's work).
pub(crate) fn splats(a: &RenderArgs, chains: &[ChainType]) -> bool {
    !a.gather && !chains.is_empty() && a.false_color.is_none()
}

/// Refuses a render flag that does not apply to the render the other
/// flags (and the scene) ask for, saying why, instead of ignoring it:
/// `chains` and `camera_depth` are the resolved chains and camera bounces.
pub(crate) fn refuse_moot_flags(
    a: &RenderArgs,
    chains: &[ChainType],
    camera_depth: u32,
) -> Result<()> {
    let splat = splats(a, chains);
    let refuse = |flag: &str, why: String| {
        Err(Error::Invalid(format!(
            "{flag} does not apply: {why}; leave it out (of the command line or the scene's [integrator] table)"
        )))
    };
    let finder = a.integrator.tuples.unwrap_or(TupleMethod::Photons);
    let photons = matches!(
        finder,
        TupleMethod::Photons | TupleMethod::Hybrid | TupleMethod::Seeded
    );
    let bounds = matches!(
        finder,
        TupleMethod::Pathcuts | TupleMethod::Hybrid | TupleMethod::Seeded
    );
    let adaptive = a.integrator.adaptive.unwrap_or(0) > 0;
    // Each setting given, by what its declaration says it needs.
    let needs = a.integrator.given_with_needs();
    let gather_flag = needs
        .iter()
        .find(|(_, n)| n.contains(&Applies::Gather))
        .map(|(k, _)| *k);
    if chains.is_empty() {
        if let Some(k) = gather_flag {
            return refuse(&flag(k), "the render has no caustic chains".into());
        }
        if a.splat {
            return refuse("--splat", "the render has no caustic chains".into());
        }
    }
    let no_photons = a.integrator.indirect_photons == Some(0);
    let no_paths = a.integrator.indirect_paths == Some(0)
        || (a.no_direct_light && a.integrator.indirect_paths.is_none());
    if a.integrator.indirect_seed.is_some() && no_photons && no_paths {
        return refuse(
            "--indirect-seed",
            "the render has no indirect light (no paths and no photons)".into(),
        );
    }
    if splat
        && camera_depth == 0
        && let Some(k) = gather_flag
    {
        return refuse(
            &flag(k),
            "with the light-side splat and no camera bounces (--camera-specular-depth 0) no camera sample gathers caustics"
                .into(),
        );
    }
    for (key, needs) in &needs {
        let why = needs.iter().find_map(|n| match n {
            Applies::PhotonTuples if !photons => {
                Some(format!("photon tuples are not used by --tuples {finder:?}").to_lowercase())
            }
            Applies::PathCuts if !bounds => {
                Some(format!("path cuts are not used by --tuples {finder:?}").to_lowercase())
            }
            Applies::Splat if !splat => Some(
                "it sets the light-side splat, which --gather (or --false-color) turns off".into(),
            ),
            Applies::Adaptive if !adaptive => {
                Some("it sets adaptive refinement, which needs --adaptive L with L >= 1".into())
            }
            _ => None,
        });
        if let Some(why) = why {
            return refuse(&flag(key), why);
        }
    }
    if a.output.is_none() && a.exposure.is_some() {
        return refuse(
            "--exposure",
            "it sets the PNG's tone mapping and no PNG is written (-o)".into(),
        );
    }
    Ok(())
}

/// Refuses what a part of a render (`--part`) cannot do: its file is an
/// EXR of exact sums for `pathcuts merge`, and adaptive refinement and
/// false colour read neighbouring pixels or whole-image statistics that
/// another part holds.
pub(crate) fn refuse_with_part(a: &RenderArgs) -> Result<()> {
    let Some(part) = a.part else {
        return Ok(());
    };
    let refuse = |why: &str| Err(Error::Invalid(format!("--part {part}: {why}")));
    if a.exr.is_none() {
        return refuse("a part is written as an EXR of exact sums: give --exr PART.exr");
    }
    if a.output.is_some() {
        return refuse(
            "a part's image is a share of the work, not a picture: leave out -o and give it to `pathcuts merge -o`",
        );
    }
    if a.integrator.adaptive.unwrap_or(0) > 0 {
        return refuse(
            "adaptive refinement compares pixels with neighbours that other parts render: leave out --adaptive",
        );
    }
    if a.false_color.is_some() {
        return refuse("false colour counts per pixel are not merged: leave out --false-color");
    }
    Ok(())
}
