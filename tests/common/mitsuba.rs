//! Helpers of the Mitsuba import and export tests: the published scenes'
//! folder, loader options, and scenes written into temporary folders.

use std::path::PathBuf;

use pathcuts::Error;
use pathcuts::math::Vec3;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba};

pub const SHARED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/scenes");

pub fn shared() -> Option<PathBuf> {
    let p = PathBuf::from(SHARED);
    if p.is_dir() {
        Some(p)
    } else {
        println!("skipped: ../shared/scenes absent");
        None
    }
}

pub fn opts() -> MitsubaOptions {
    MitsubaOptions::default()
}

pub fn lenient() -> MitsubaOptions {
    MitsubaOptions {
        lenient: true,
        ..MitsubaOptions::default()
    }
}

/// Writes `files` (name, content) into a fresh temporary folder.
pub fn dir_with(files: &[(&str, &str)]) -> tempfile::TempDir {
    let d = tempfile::tempdir().unwrap();
    for (name, text) in files {
        let p = d.path().join(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    d
}

pub const SENSOR: &str = r#"<sensor type="perspective">
    <float name="fov" value="40"/>
    <transform name="to_world"><lookat origin="0, 0, 5" target="0, 0, 0" up="0, 1, 0"/></transform>
    <film type="hdrfilm"><integer name="width" value="64"/><integer name="height" value="32"/></film>
  </sensor>"#;

/// A version-3 scene with the sensor and `body`.
pub fn scene3(body: &str) -> String {
    format!("<scene version=\"3.0.0\">\n  {SENSOR}\n{body}\n</scene>\n")
}

pub fn load_str(
    body: &str,
    o: &MitsubaOptions,
) -> (tempfile::TempDir, Result<pathcuts::scene::Loaded, Error>) {
    let d = dir_with(&[("s.xml", &scene3(body))]);
    let r = load_mitsuba(&d.path().join("s.xml"), o);
    (d, r)
}

pub fn err_text(r: Result<pathcuts::scene::Loaded, Error>) -> String {
    match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

/// True where `a` and `b` agree to 1e-9 of the larger.
pub fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).norm() <= 1e-9 * a.norm().max(b.norm()).max(1e-300)
}
