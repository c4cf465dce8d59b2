//! The points an area light is stood for by come from the render's
//! budget (`render::budget::area_light_points`): the command line's
//! render takes them, and its spec records them.

mod common;

use std::path::Path;

/// An area light is stood for by the budget's points under `--seconds`
/// (16), by 64 without one, and by `--area-light-points` where it is
/// given; the spec records the count the render took (the pool under a
/// sphere light, 16 x 16).
#[test]
fn a_budget_takes_fewer_area_light_points() {
    let dir = tempfile::tempdir().unwrap();
    let xml = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mitsuba_refs/pool/scene.xml");
    let xml = xml.display().to_string();
    let points = |extra: &[&str], name: &str| {
        let stats = dir.path().join(format!("{name}.json"));
        let stats_s = stats.display().to_string();
        let exr = dir.path().join(format!("{name}.exr")).display().to_string();
        let mut args = vec![
            "render",
            &xml,
            "--size",
            "16x16",
            "--photons",
            "8192",
            "--stats",
            &stats_s,
            "--exr",
            &exr,
        ];
        args.extend(extra);
        common::pathcuts_ok(&args);
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
        s["spec"]["area_light_points"].as_u64().unwrap()
    };
    assert_eq!(points(&["--seconds", "1"], "budget"), 16);
    assert_eq!(points(&["--passes", "1"], "whole"), 64);
    assert_eq!(
        points(&["--seconds", "1", "--area-light-points", "8"], "given"),
        8
    );
}
