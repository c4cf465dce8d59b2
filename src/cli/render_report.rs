//! What `pathcuts render` reports: the summary lines on stderr and the
//! `--stats` JSON, both read from the statistics the stages counted where
//! their work happened ([`render::RenderStats`]).

use std::path::Path;

use crate::error::Result;
use crate::render::{self, output};

use super::commands::solve_stats_json;

/// The share by which a process may outlast its `--seconds` budget before
/// [`overrun`] says so (the field race's rule).
pub(super) const OVERRUN: f64 = 0.05;

/// Where the process took `took` seconds of a `budget` longer by more than
/// [`OVERRUN`], the warning that says so, with where the time went: the
/// work that always ends whole (the setup, the splat's roots, the camera's
/// first pass) is not cut by the clock. `None` within the budget or
/// without one.
pub(super) fn overrun(
    budget: Option<f64>,
    took: f64,
    stats: &render::RenderStats,
) -> Option<String> {
    let budget = budget?;
    (took > (1.0 + OVERRUN) * budget).then(|| {
        format!(
            "warning: the budget of {budget} s was overrun: the process took {took:.2} s (setup {:.2} s, splat {:.2} s, {} camera pass(es)); the setup, the splat's roots and the first pass end whole",
            stats.setup_seconds, stats.splat.seconds, stats.passes
        )
    })
}

/// Prints the render's summary on stderr: its size, passes and time, then
/// a line per stage that did work.
pub(super) fn print(stats: &render::RenderStats, (w, h): (u32, u32), spp: u32) {
    eprintln!(
        "rendered {}x{}, {} pass(es) of {} spp in {:.2} s ({:.2} us/pixel; setup {:.2} s)",
        w,
        h,
        stats.passes,
        spp,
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
    print_splat(&stats.splat);
    if stats.edge_pixels > 0 {
        eprintln!(
            "direct light: {} pixels on an edge integrated ({} camera rays)",
            stats.edge_pixels, stats.edge_rays
        );
    }
    print_indirect(stats);
    if let Some(s) = stats.shares {
        eprintln!(
            "budget: {:.0}% to the camera's passes, {:.0}% to the light trace (from the pilots' noise and cost), the splat the rest",
            100.0 * s.paths,
            100.0 * s.traced
        );
    }
    if stats.caustic_map_photons > 0 {
        eprintln!(
            "caustic photon map: {} landings (caustics that reflect on diffusely, {})",
            stats.caustic_map_photons,
            if stats.indirect_reflected == Some(render::indirect::ReflectedBy::Map) {
                "seen directly and behind camera bounces"
            } else {
                "behind camera bounces"
            }
        );
    }
    if let Some(u) = &stats.ungathered {
        eprintln!(
            "behind camera bounces: {} chains not gathered ({:.2}% of the caustics' landed flux: about that share of the caustics seen through the camera's bounces is missing)",
            u.chains,
            100.0 * u.share
        );
    }
    print_caustics(stats);
}

/// The splat's lines of [`print`]: its roots, beams and rounds, and the
/// chains it beamed and light-traced.
fn print_splat(sp: &render::splat::SplatStats) {
    if sp.roots == 0 {
        return;
    }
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
    if sp.handed_on > 0.0 {
        eprintln!(
            "splat: its rounds handed {:.2} s of its share on to the camera's paths (the completion's predicted relMSE {:.1e})",
            sp.handed_on, sp.handoff_noise
        );
    }
}

/// The indirect light's line of [`print`]: its paths and photons, and which
/// estimator took which class.
fn print_indirect(stats: &render::RenderStats) {
    let Some(d) = stats.indirect_diffuse else {
        return;
    };
    use render::indirect::{DiffuseBy, ReflectedBy};
    let mapped = stats.indirect_reflected == Some(ReflectedBy::Map);
    let traced = if d == DiffuseBy::Photons {
        "every landing after a diffuse vertex, seen directly"
    } else if mapped {
        "none"
    } else {
        "caustics that reflect on diffusely, seen directly"
    };
    let by = |photons: bool| {
        if photons {
            "the light tracer"
        } else {
            "the camera's paths"
        }
    };
    eprintln!(
        "indirect light: {} paths per pixel, {} photons per light light-traced ({traced}); seen directly, diffuse interreflection by {}, caustics that reflect on by {}",
        stats.indirect_paths,
        stats.indirect_photons,
        by(d == DiffuseBy::Photons),
        if mapped {
            "the camera's paths through the caustic map"
        } else {
            by(true)
        }
    );
}

/// The caustic gather's lines of [`print`]: its tuples and solutions, and
/// the stages' shares of the time.
fn print_caustics(stats: &render::RenderStats) {
    let c = &stats.caustics;
    let admitted = c.admitted();
    if admitted > 0 {
        eprintln!(
            "caustics: {} tuples admitted, {} solutions, {} accepted, {} occluded ({} shading points, {:.1} light points gathered at each)",
            admitted,
            c.solutions,
            c.accepted,
            c.occluded,
            c.shading_points,
            c.light_points as f64 / c.shading_points.max(1) as f64
        );
    }
    let shares = stage_shares(stats);
    if admitted > 0 || stats.splat.roots > 0 {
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
}

/// Writes the `--stats` JSON to `path`: the resolved settings `spec`, the
/// times and every stage's counts.
pub(super) fn write_stats(
    path: &Path,
    spec: &serde_json::Value,
    stats: &render::RenderStats,
) -> Result<()> {
    let c = &stats.caustics;
    let admitted = c.admitted();
    let shares = stage_shares(stats);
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
        "indirect_paths": stats.indirect_paths,
        "budget_shares": stats.shares,
        "caustic_map_photons": stats.caustic_map_photons,
        "indirect_diffuse": stats.indirect_diffuse,
        "indirect_reflected": stats.indirect_reflected,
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
        "light_points": c.light_points,
        "photons": c.photons,
        "hybrid": c.hybrid,
        "solutions": c.solutions,
        "accepted": c.accepted,
        "occluded": c.occluded,
        "wrong_side": c.wrong_side,
        "trace_failed": c.trace_failed,
        "solver": solve_stats_json(&c.solve),
    });
    output::write_atomically(path, |w| {
        serde_json::to_writer_pretty(&mut *w, &json).map_err(|e| e.to_string())
    })?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The warning comes past the budget's 5%, never within it or without
    /// a budget, and names the time taken.
    #[test]
    fn an_overrun_is_said_past_five_percent() {
        let stats = render::RenderStats::default();
        assert_eq!(overrun(None, 100.0, &stats), None);
        assert_eq!(overrun(Some(4.0), 4.0, &stats), None);
        assert_eq!(overrun(Some(4.0), 4.19, &stats), None);
        let w = overrun(Some(4.0), 4.21, &stats).expect("4.21 s of 4 s is over 5%");
        assert!(w.contains("4.21 s"), "{w}");
    }
}
