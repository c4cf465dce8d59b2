//! Interruption: Ctrl-C (SIGINT) during `render` stops every stage (the
//! setup, the splat, a long pass) within a second or two and writes a
//! valid image of the work done, with its stop point in the EXR metadata:
//! `render --stop-at` that EXR renders the same image bit for bit. During
//! `reference` it writes the photons traced. A second Ctrl-C exits at once
//! with status 130 and leaves no file, partial or temporary. (Unix:
//! signals are sent with `kill`.)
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
    // (How far it got depends on the machine's load: the splat, or some
    // passes; the stop point says.)
    let passes = pathcuts::render::output::read_exr_passes(&exr)
        .unwrap()
        .unwrap();
    assert!(passes < 1_000_000, "{passes} passes");
    let point: pathcuts::render::schedule::StopPoint =
        pathcuts::render::output::read_exr_json(&exr, pathcuts::render::output::STOP_ATTRIBUTE)
            .unwrap()
            .expect("a stop point");
    assert!(point.tiles >= 4 * u64::from(passes), "{point:?}");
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
    // The second signal goes once the first was handled (two signals sent
    // before the handler runs are one), and before the stop is done: that
    // takes at least the work in flight, a group of beams.
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        use std::io::BufRead;
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            if line.contains("interrupted") {
                let _ = tx.send(());
            }
        }
    });
    sigint(&child);
    rx.recv_timeout(Duration::from_secs(10))
        .expect("the first Ctrl-C was not handled");
    let t = Instant::now();
    sigint(&child);
    let out = child.wait_with_output().unwrap();
    assert!(t.elapsed() < Duration::from_secs(5), "did not exit at once");
    assert_eq!(out.status.code(), Some(130));
    let left: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert!(left.is_empty(), "left files behind: {left:?}");
}

/// Renders `args` (plus `--exr`), interrupts it after `after`, and checks
/// that it exits within 2 s with a valid image whose stop point passes
/// `check`, and that `--stop-at` renders the same pixels again.
fn interrupt_and_replay(
    args: &[&str],
    after: Duration,
    check: impl Fn(&pathcuts::render::schedule::StopPoint) -> bool,
) {
    use pathcuts::render::output::{STOP_ATTRIBUTE, read_exr, read_exr_json};
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("stopped.exr");
    let exr_s = exr.display().to_string();
    let mut first: Vec<&str> = args.to_vec();
    first.extend(["--exr", &exr_s]);
    let mut child = spawn(&first);
    wait_a_little(&mut child, after);
    sigint(&child);
    let t = Instant::now();
    let out = child.wait_with_output().unwrap();
    let took = t.elapsed();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        took < Duration::from_secs(2),
        "took {took:?} to stop: {err}"
    );
    let film = read_exr(&exr).unwrap();
    assert!(film.is_valid());
    let point: pathcuts::render::schedule::StopPoint = read_exr_json(&exr, STOP_ATTRIBUTE)
        .unwrap()
        .expect("a stop point");
    assert!(check(&point), "{point:?}");
    let again = dir.path().join("again.exr");
    let again_s = again.display().to_string();
    let mut replay: Vec<&str> = args.to_vec();
    replay.extend(["--stop-at", &exr_s, "--exr", &again_s]);
    let out = Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args(&replay)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(read_exr(&again).unwrap(), film, "{point:?}");
    let p2: pathcuts::render::schedule::StopPoint =
        read_exr_json(&again, STOP_ATTRIBUTE).unwrap().unwrap();
    assert_eq!(p2, point);
}

#[test]
fn ctrl_c_during_the_setup_stops_and_replays() {
    let s = scene("sphere");
    interrupt_and_replay(
        &["render", &s, "--size", "512x512"],
        Duration::from_millis(300),
        |p| p.setup,
    );
}

#[test]
fn ctrl_c_during_the_splat_stops_and_replays() {
    let s = scene("sphere");
    interrupt_and_replay(
        &["render", &s, "--size", "512x512", "--spp", "64"],
        Duration::from_millis(6000),
        |p| !p.setup && p.root_chunks > 0 && p.tiles == 0,
    );
}

#[test]
fn ctrl_c_during_the_indirect_light_trace_stops_and_replays() {
    // The gather has no splat before the light trace of the caustics that
    // reflect on; 2^34 photons per light: minutes, stopped in its rounds.
    // The setup (photon tuples, the caustic map, the pilots) takes 1.2 s
    // alone with 2^16 photon tuples; the signal comes well after it, even
    // with the other tests of this file loading the machine.
    let s = scene("sphere");
    interrupt_and_replay(
        &[
            "render",
            &s,
            "--size",
            "64x64",
            "--gather",
            "--photons",
            "65536",
            "--indirect-photons",
            "17179869184",
        ],
        Duration::from_millis(8000),
        |p| !p.setup && p.indirect_batches > 0 && p.tiles == 0,
    );
}

#[test]
fn ctrl_c_during_a_long_pass_stops_and_replays() {
    // One pass of 4096 samples per pixel: minutes, stopped in its tiles.
    let s = scene("sphere");
    interrupt_and_replay(
        &[
            "render", &s, "--size", "256x256", "--spp", "4096", "--chains", "none",
        ],
        Duration::from_millis(5000),
        |p| p.tiles > 0 && p.tiles < 256,
    );
}

#[test]
fn stop_at_refuses_a_file_of_another_render() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.exr");
    let s = scene("ring");
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_pathcuts"))
            .args(args)
            .output()
            .unwrap()
    };
    let a_s = a.display().to_string();
    assert!(
        run(&["render", &s, "--size", "8x8", "--exr", &a_s])
            .status
            .success()
    );
    let b = dir.path().join("b.exr").display().to_string();
    let o = run(&[
        "render",
        &s,
        "--size",
        "8x8",
        "--stop-at",
        &a_s,
        "--exr",
        &b,
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not an interrupted render"));
}
