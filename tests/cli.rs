//! The command line: bad input exits with status 2, names the problem, and
//! creates or overwrites no output file; good input writes the image (the
//! flags' and scene files' settings: `tests/cli_settings.rs`).

mod common;

use common::cli::*;

#[test]
fn renders_a_shipped_scene_to_png_and_exr() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("ring.png");
    let exr = dir.path().join("ring.exr");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "-o",
        png.to_str().unwrap(),
        "--exr",
        exr.to_str().unwrap(),
        "--size",
        "32x24",
        "--threads",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (32, 24));
    let film = pathcuts::render::output::read_exr(&exr).unwrap();
    assert_eq!((film.width, film.height), (32, 24));
    assert!(film.is_valid());
}

#[test]
fn bad_inputs_exit_2_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("nope.toml").display().to_string();
    assert_rejected(&[&missing], d, "nope.toml");
    let cam = |extra: &str| format!("origin = [0.0, 3.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n{extra}");
    let cases = [
        (cam("fov = 0.0\nresolution = [8, 8]"), "s.toml:5"),
        (cam("fov = 180.0\nresolution = [8, 8]"), "s.toml:5"),
        (cam("fov = 40.0\nresolution = [0, 8]"), "s.toml:6"),
        (cam("fov = 40.0\nresolution = [16385, 8]"), "s.toml:6"),
        (cam("fov = 40.0\nresolution = [8, 8]\nzoom = 2"), "s.toml:7"),
    ];
    for (camera, want) in cases {
        let sub = tempfile::tempdir().unwrap();
        let p = scene_with_camera(sub.path(), &camera);
        assert_rejected(&[p.to_str().unwrap()], sub.path(), want);
    }
    let good = scene("ring");
    assert_rejected(&[&good, "--size", "0x8"], d, "size");
    assert_rejected(&[&good, "--size", "16385x8"], d, "size");
    assert_rejected(&[&good, "--spp", "0"], d, "spp");
    assert_rejected(&[&good, "--threads", "0"], d, "threads");
    assert_rejected(&[&good, "--exposure", "nan"], d, "exposure");
    assert_rejected(&[&good, "--radius=-1"], d, "radius");
    assert_rejected(&[&good, "--photons", "0"], d, "--photons");
    assert_rejected(&[&good, "--chains", "TQ"], d, "chain");
    assert_rejected(&[&good, "--seconds", "0"], d, "seconds");
    assert_rejected(&[&good, "--seconds", "nan"], d, "seconds");
    assert_rejected(&[&good, "--passes", "0"], d, "passes");
    assert_rejected(&[&good, "--max-specular", "0"], d, "max-specular");
    assert_rejected(&[&good, "--photon-walk", "65"], d, "photon-walk");
    assert_rejected(&[&good, "--k=-1"], d, "k");
    assert_rejected(&[&good, "--solver", "lu"], d, "solver");
    assert_rejected(&[&good, "--adaptive", "9"], d, "adaptive");
    assert_rejected(
        &[&good, "--adaptive-threshold", "0"],
        d,
        "adaptive-threshold",
    );
    assert_rejected(
        &[&good, "--adaptive-threshold", "nan"],
        d,
        "adaptive-threshold",
    );
    assert_rejected(&[&good, "--splat", "--splat-edge", "0"], d, "splat-edge");
    assert_rejected(&[&good, "--splat", "--splat-edge", "nan"], d, "splat-edge");
    assert_rejected(&[&good, "--splat", "--splat-depth", "17"], d, "splat-depth");
    assert_rejected(
        &[&good, "--max-specular", "2", "--chains", "R"],
        d,
        "chains",
    );
}

/// `--max-specular 2` on a scene whose only specular material is a
/// conductor renders exactly the chains R and RR.
#[test]
fn max_specular_enumerates_the_chains_the_materials_allow() {
    let dir = tempfile::tempdir().unwrap();
    let exr = |n: &str| dir.path().join(n).display().to_string();
    let common = [
        "--size",
        "24x24",
        "--gather",
        "--photons",
        "65536",
        "--max-depth",
        "0",
    ];
    for (flags, out) in [
        (["--max-specular", "2"], "a.exr"),
        (["--chains", "R,RR"], "b.exr"),
    ] {
        let (ring, path) = (scene("ring"), exr(out));
        let mut args = vec!["render", &ring, "--exr", &path];
        args.extend(flags);
        args.extend(common);
        let o = pathcuts(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let a = pathcuts::render::output::read_exr(std::path::Path::new(&exr("a.exr"))).unwrap();
    let b = pathcuts::render::output::read_exr(std::path::Path::new(&exr("b.exr"))).unwrap();
    assert_eq!(a, b);
}

/// `--seconds` writes at least one whole pass (and may stop in a later
/// one), and says how many in the stats.
#[test]
fn a_time_budget_writes_whole_passes() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("t.exr");
    let stats = dir.path().join("t.json");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "--size",
        "16x16",
        "--seconds",
        "0.5",
        "--exr",
        exr.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    let passes = s["passes"].as_u64().unwrap();
    assert!(passes >= 1);
    let samples = s["samples"].as_u64().unwrap();
    assert!(
        (16 * 16 * passes..16 * 16 * (passes + 1)).contains(&samples),
        "{samples}"
    );
    assert!(pathcuts::render::output::read_exr(&exr).unwrap().is_valid());
}

/// A budget shorter than the setup is overrun, and the command says so
/// (the image is still written, with its one whole pass). (Within 5% of
/// the budget nothing is said: `render_report`'s unit test.)
#[test]
fn an_overrun_budget_is_said() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("o.exr");
    let ring = scene("ring");
    let o = pathcuts(&[
        "render",
        &ring,
        "--size",
        "16x16",
        "--seconds",
        "0.001",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("budget of 0.001 s was overrun"),
        "{}",
        stderr(&o)
    );
    assert!(pathcuts::render::output::read_exr(&exr).unwrap().is_valid());
}

/// `--adaptive` counts the refined pixels and their samples in the stats,
/// and the samples add up: the pass's plus the quadtrees'.
#[test]
fn adaptive_refinement_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("a.exr");
    let stats = dir.path().join("a.json");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "--size",
        "24x24",
        "--gather",
        "--max-depth",
        "0",
        "--adaptive",
        "3",
        "--photons",
        "65536",
        "--exr",
        exr.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    let refined = s["adaptive"]["samples"].as_u64().unwrap();
    assert!(s["adaptive"]["pixels"].as_u64().unwrap() > 0, "{s}");
    assert!(
        refined >= 4 * s["adaptive"]["pixels"].as_u64().unwrap(),
        "{s}"
    );
    assert_eq!(s["samples"].as_u64().unwrap(), 24 * 24 + refined);
    assert!(pathcuts::render::output::read_exr(&exr).unwrap().is_valid());
}

/// `--splat` reports its beams in the stats, and with `--max-depth 0` no
/// camera sample gathers.
#[test]
fn splat_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("s.exr");
    let stats = dir.path().join("s.json");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "--size",
        "24x24",
        "--max-depth",
        "0",
        "--splat",
        "--exr",
        exr.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("splat: "), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    let sp = &s["splat"];
    assert!(sp["beams"].as_u64().unwrap() > 0, "{s}");
    assert!(
        sp["corners"].as_u64().unwrap() >= 3 * sp["roots"].as_u64().unwrap(),
        "{s}"
    );
    assert_eq!(s["shading_points"].as_u64().unwrap(), 0, "{s}");
    assert!(pathcuts::render::output::read_exr(&exr).unwrap().is_valid());
}

#[test]
fn bad_output_paths_are_refused_before_rendering() {
    let o = pathcuts(&["render", &scene("ring"), "-o", "/nonexistent/dir/x.png"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    let o = pathcuts(&["render", &scene("ring"), "-o", "x.jpg"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".png"), "{}", stderr(&o));
    let o = pathcuts(&["render", &scene("ring")]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("nothing to write"), "{}", stderr(&o));
}

#[test]
fn info_names_meshes_and_triangles() {
    let o = pathcuts(&["info", &scene("slab"), "--triangle", "1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("mesh floor") && s.contains("mesh slab"), "{s}");
    assert!(s.contains("triangle 1: mesh floor face 1"), "{s}");
    assert!(s.contains("bvh:"), "{s}");
    let o = pathcuts(&["info", &scene("slab"), "--triangle", "99999999"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn solve_prints_the_snell_solution_and_rejects_bad_json() {
    let dir = tempfile::tempdir().unwrap();
    // A flat interface y = 0 (normal up, glass below): light at (0, 1, 0),
    // receiver at (0.5, -1, 0.2). Snell: the crossing lies on the segment's
    // plane with sin(t1) = 1.5 sin(t2).
    let p = dir.path().join("p.json");
    std::fs::write(
        &p,
        r#"{"start": [0, 1, 0], "end": [0.5, -1, 0.2], "vertices": [{"kind": "T", "eta": 1.5,
            "positions": [[-2,0,-2],[-2,0,2],[2,0,0]], "normals": [[0,1,0],[0,1,0],[0,1,0]]}]}"#,
    )
    .unwrap();
    let o = pathcuts(&["solve", p.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let x = &v["solutions"][0]["points"][0];
    let (px, pz) = (x[0].as_f64().unwrap(), x[2].as_f64().unwrap());
    let r1 = (px * px + pz * pz).sqrt();
    let (dx, dz) = (0.5 - px, 0.2 - pz);
    let r2 = (dx * dx + dz * dz).sqrt();
    let sin1 = r1 / (r1 * r1 + 1.0).sqrt();
    let sin2 = r2 / (r2 * r2 + 1.0).sqrt();
    assert!((sin1 - 1.5 * sin2).abs() < 1e-10, "{sin1} vs 1.5 * {sin2}");
    std::fs::write(&p, r#"{"start": [0, 1], "end": [0, 0, 0], "vertices": []}"#).unwrap();
    let o = pathcuts(&["solve", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("start"), "{}", stderr(&o));
}

#[test]
fn tuples_finders_agree_on_the_solved_tuple() {
    let mut solved = Vec::new();
    for method in ["brute", "pathcuts", "photons"] {
        let o = pathcuts(&[
            "tuples",
            &scene("pool"),
            "--chain",
            "T",
            "--at",
            "0.3,0,0.2",
            "--method",
            method,
        ]);
        assert!(o.status.success(), "{method}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert!(v["admissible"].as_u64().unwrap() >= v["with_solution"].as_u64().unwrap());
        solved.push(v["solved"].clone());
    }
    assert!(
        !solved[0].as_array().unwrap().is_empty(),
        "no solution under the pool"
    );
    assert_eq!(solved[0], solved[1], "path cuts lost a solved tuple");
    assert_eq!(solved[0], solved[2], "photons lost a solved tuple");
    let o = pathcuts(&["tuples", &scene("pool"), "--chain", "T", "--pixel", "999,0"]);
    assert_eq!(o.status.code(), Some(2));
    let o = pathcuts(&["tuples", &scene("pool"), "--chain", "Q", "--at", "0,0,0"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn export_writes_a_mitsuba_scene_that_loads_back() {
    let dir = tempfile::tempdir().unwrap();
    let xml = dir.path().join("ring.xml");
    let o = pathcuts(&["export", &scene("ring"), "--mitsuba", xml.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = pathcuts(&["info", xml.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("triangles: 770"), "{s}");
}
