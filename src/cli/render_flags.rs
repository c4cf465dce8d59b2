//! The `render` command's flags beyond parsing: the scene file's
//! `[integrator]` table fills those the command line leaves out, and a
//! flag that does not apply to the render the others ask for is refused
//! with the reason (exit 2) instead of being ignored.

use super::args::{RenderArgs, TupleMethod};
use crate::error::Error;
use crate::scene::ChainType;

type Result<T> = std::result::Result<T, Error>;

/// The render flags with those the command line leaves out taken from the
/// scene file's `[integrator]` table (the command line wins).
pub(crate) fn with_scene_integrator(
    a: RenderArgs,
    s: &crate::scene::IntegratorSettings,
) -> Result<RenderArgs> {
    fn pick<T: clap::ValueEnum + Clone>(
        flag: Option<T>,
        key: &Option<String>,
    ) -> Result<Option<T>> {
        match (flag, key) {
            (Some(f), _) => Ok(Some(f)),
            (None, Some(k)) => T::from_str(k, false)
                .map(Some)
                .map_err(|e| Error::Invalid(format!("[integrator]: {e}"))),
            (None, None) => Ok(None),
        }
    }
    Ok(RenderArgs {
        splat: a.splat || (!a.gather && s.splat == Some(true)),
        gather: a.gather || (!a.splat && s.splat == Some(false)),
        splat_edge: a.splat_edge.or(s.splat_edge),
        splat_depth: a.splat_depth.or(s.splat_depth),
        adaptive: a.adaptive.or(s.adaptive),
        adaptive_threshold: a.adaptive_threshold.or(s.adaptive_threshold),
        tuples: pick(a.tuples, &s.tuples)?,
        variant: pick(a.variant, &s.variant)?,
        photons: a.photons.or(s.photons),
        radius: a.radius.or(s.radius),
        k: a.k.or(s.k),
        photon_walk: a.photon_walk.or(s.photon_walk),
        cost: pick(a.cost, &s.cost)?,
        solver: pick(a.solver, &s.solver)?,
        newton_start: pick(a.newton_start, &s.newton_start)?,
        ..a
    })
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
    let finder = a.tuples.unwrap_or(TupleMethod::Photons);
    let photons = matches!(
        finder,
        TupleMethod::Photons | TupleMethod::Hybrid | TupleMethod::Seeded
    );
    let bounds = matches!(
        finder,
        TupleMethod::Pathcuts | TupleMethod::Hybrid | TupleMethod::Seeded
    );
    // Flags of the gather (tuples, solver), by name and whether given.
    let gather_flags = [
        ("--tuples", a.tuples.is_some()),
        ("--variant", a.variant.is_some()),
        ("--photons", a.photons.is_some()),
        ("--radius", a.radius.is_some()),
        ("--k", a.k.is_some()),
        ("--photon-walk", a.photon_walk.is_some()),
        ("--newton-start", a.newton_start.is_some()),
        ("--cost", a.cost.is_some()),
        ("--solver", a.solver.is_some()),
        ("--solve-method", a.solve_method.is_some()),
    ];
    let given = |list: &[(&'static str, bool)]| list.iter().find(|(_, g)| *g).map(|(f, _)| *f);
    if chains.is_empty() {
        if let Some(f) = given(&gather_flags) {
            return refuse(f, "the render has no caustic chains".into());
        }
        if a.splat {
            return refuse("--splat", "the render has no caustic chains".into());
        }
    }
    let no_photons = a.indirect_photons == Some(0);
    let no_paths = a.indirect_paths == Some(0) || (a.no_direct_light && a.indirect_paths.is_none());
    if a.indirect_seed.is_some() && no_photons && no_paths {
        return refuse(
            "--indirect-seed",
            "the render has no indirect light (no paths and no photons)".into(),
        );
    }
    if splat
        && camera_depth == 0
        && let Some(f) = given(&gather_flags)
    {
        return refuse(
            f,
            "with the light-side splat and no camera bounces (--camera-specular-depth 0) no camera sample gathers caustics"
                .into(),
        );
    }
    if !photons {
        for (f, g) in [
            ("--photons", a.photons.is_some()),
            ("--radius", a.radius.is_some()),
            ("--k", a.k.is_some()),
            ("--photon-walk", a.photon_walk.is_some()),
            ("--newton-start", a.newton_start.is_some()),
        ] {
            if g {
                return refuse(
                    f,
                    format!("photon tuples are not used by --tuples {finder:?}").to_lowercase(),
                );
            }
        }
    }
    if !bounds && a.variant.is_some() {
        return refuse(
            "--variant",
            format!("path cuts are not used by --tuples {finder:?}").to_lowercase(),
        );
    }
    if !splat {
        for (f, g) in [
            ("--splat-edge", a.splat_edge.is_some()),
            ("--splat-depth", a.splat_depth.is_some()),
            ("--splat-tolerance", a.splat_tolerance.is_some()),
        ] {
            if g {
                return refuse(
                    f,
                    "it sets the light-side splat, which --gather (or --false-color) turns off"
                        .into(),
                );
            }
        }
    }
    if a.adaptive.unwrap_or(0) == 0 && a.adaptive_threshold.is_some() {
        return refuse(
            "--adaptive-threshold",
            "it sets adaptive refinement, which needs --adaptive L with L >= 1".into(),
        );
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
    if a.adaptive.unwrap_or(0) > 0 {
        return refuse(
            "adaptive refinement compares pixels with neighbours that other parts render: leave out --adaptive",
        );
    }
    if a.false_color.is_some() {
        return refuse("false colour counts per pixel are not merged: leave out --false-color");
    }
    Ok(())
}
