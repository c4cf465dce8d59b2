//! Interruption: Ctrl-C (SIGINT) during `render` or `reference` finishes
//! the current pass and writes a valid image of the passes done (their
//! number in the EXR metadata); a second Ctrl-C exits at once with status
//! 130 and leaves no file, partial or temporary. (Unix: signals are sent
//! with `kill`.)
#![cfg(unix)]

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("scenes/{name}.toml"))
        .display()
        .to_string()
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run pathcuts")
}

fn sigint(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill")
        .success();
    assert!(ok, "kill -INT failed");
}

/// Lets the child work for `d`, failing if it exits first.
fn wait_a_little(child: &mut Child, d: Duration) {
    let t = Instant::now();
    while t.elapsed() < d {
        assert!(
            child.try_wait().unwrap().is_none(),
            "exited before the signal"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn ctrl_c_during_render_writes_the_passes_done() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("r.exr");
    let mut child = spawn(&[
        "render",
        &scene("ring"),
        "--size",
        "32x32",
        "--passes",
        "1000000",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    wait_a_little(&mut child, Duration::from_millis(2500));
    sigint(&child);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let film = pathcuts::render::output::read_exr(&exr).unwrap();
    assert!(film.is_valid());
    let passes = pathcuts::render::output::read_exr_passes(&exr)
        .unwrap()
        .unwrap();
    assert!((1..1_000_000).contains(&passes), "{passes} passes");
}

#[test]
fn ctrl_c_during_reference_writes_the_photons_traced() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("ref.exr");
    let mut child = spawn(&[
        "reference",
        &scene("ring"),
        "--size",
        "32x32",
        "--photons",
        "1099511627776",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    wait_a_little(&mut child, Duration::from_millis(2500));
    sigint(&child);
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    let film = pathcuts::render::output::read_exr(&exr).unwrap();
    assert!(film.is_valid());
    assert!(film.pixels.iter().any(|p| p.max_channel() > 0.0));
}

#[test]
fn a_second_ctrl_c_exits_at_once_without_output() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("r.exr");
    let png = dir.path().join("r.png");
    // One pass of this takes far longer than the test waits.
    let mut child = spawn(&[
        "render",
        &scene("sphere"),
        "--size",
        "512x512",
        "--spp",
        "256",
        "--exr",
        exr.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
    ]);
    wait_a_little(&mut child, Duration::from_millis(2000));
    sigint(&child);
    std::thread::sleep(Duration::from_millis(300));
    let t = Instant::now();
    sigint(&child);
    let out = child.wait_with_output().unwrap();
    assert!(t.elapsed() < Duration::from_secs(5), "did not exit at once");
    assert_eq!(out.status.code(), Some(130));
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "left files behind: {left:?}");
}
