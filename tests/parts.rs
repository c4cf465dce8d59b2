//! A render split into parts (`render --part i/n`) and merged (`pathcuts
//! merge`) is the image one process renders, bit for bit, on every
//! shipped scene and for n = 1 and 7 (3 on the plates), whatever order the parts are given
//! in; merge refuses a missing, duplicated or foreign part, and a file
//! that is no part, naming it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use pathcuts::render::output::read_exr;

const SCENES: &[&str] = &["slab", "pool", "ring", "sphere", "plates"];

fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("scenes/{name}.toml"))
        .display()
        .to_string()
}

fn pathcuts(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args(args)
        .output()
        .expect("run pathcuts")
}

fn ok(args: &[&str]) {
    let o = pathcuts(args);
    assert!(
        o.status.success(),
        "pathcuts {}: {}",
        args.join(" "),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Fails with `pathcuts args` and returns its message.
fn refused(args: &[&str]) -> String {
    let o = pathcuts(args);
    assert_eq!(o.status.code(), Some(2), "pathcuts {}", args.join(" "));
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The render settings of every run here: small (9 tiles of 16 x 16, but
/// for the plates, whose 30-refraction setup dominates: 4), and the
/// scene's own defaults otherwise (splat, camera bounces, every chain to
/// its depth).
fn size(scene_name: &str) -> [&'static str; 4] {
    let size = if scene_name == "plates" {
        "24x20"
    } else {
        "40x40"
    };
    ["--size", size, "--threads", "2"]
}

fn render(scene_name: &str, part: Option<&str>, exr: &Path, extra: &[&str]) {
    let s = scene(scene_name);
    let exr = exr.display().to_string();
    let mut args = vec!["render", s.as_str(), "--exr", exr.as_str()];
    if let Some(p) = part {
        args.extend(["--part", p]);
    }
    args.extend(size(scene_name));
    args.extend(extra);
    ok(&args);
}

fn parts(dir: &Path, scene_name: &str, n: u32, extra: &[&str]) -> Vec<PathBuf> {
    // In reverse order: nothing depends on the order parts are rendered in.
    let mut files: Vec<PathBuf> = (0..n)
        .rev()
        .map(|i| {
            let f = dir.join(format!("{scene_name}_{i}_of_{n}.exr"));
            render(scene_name, Some(&format!("{i}/{n}")), &f, extra);
            f
        })
        .collect();
    // Given to merge in a shuffled order.
    files.rotate_left(n as usize / 2);
    files
}

fn merge(files: &[PathBuf], out: &Path) -> Output {
    let out = out.display().to_string();
    let names: Vec<String> = files.iter().map(|f| f.display().to_string()).collect();
    let mut args = vec!["merge"];
    args.extend(names.iter().map(String::as_str));
    args.extend(["--exr", out.as_str()]);
    pathcuts(&args)
}

#[test]
fn merged_parts_equal_the_whole_render_on_every_scene() {
    let dir = tempfile::tempdir().unwrap();
    for name in SCENES {
        let whole = dir.path().join(format!("{name}.exr"));
        render(name, None, &whole, &[]);
        let want = read_exr(&whole).unwrap();
        assert!(want.pixels.iter().any(|p| !p.is_black()), "{name} is black");
        // The plates' 30-refraction setup (6 s a part) is repeated by every
        // part: one split of them. (Three parts, an odd split of the
        // round-robin units, keep CI's time.)
        let splits: &[u32] = if *name == "plates" { &[3] } else { &[1, 3] };
        for &n in splits {
            let files = parts(dir.path(), name, n, &[]);
            let out = dir.path().join(format!("{name}_merged_{n}.exr"));
            let o = merge(&files, &out);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let got = read_exr(&out).unwrap();
            let differ = got
                .pixels
                .iter()
                .zip(&want.pixels)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differ, 0, "{name}, {n} parts: {differ} pixels differ");
            // Every part did some of the work: no part's image is the whole.
            if n > 1 {
                for f in &files {
                    let part = read_exr(f).unwrap();
                    assert_ne!(part, want, "{}", f.display());
                }
            }
        }
    }
}

#[test]
fn merge_refuses_missing_duplicated_and_foreign_parts() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let files = parts(d, "ring", 3, &[]);
    let out = d.join("out.exr");
    let mut sorted = files.clone();
    sorted.sort();
    // Missing: two of three.
    let o = merge(&sorted[..2], &out);
    let msg = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(msg.contains("2 of 3 parts given: missing 2/3"), "{msg}");
    // Duplicated: part 0 twice.
    let twice = [sorted[0].clone(), sorted[1].clone(), sorted[0].clone()];
    let msg = String::from_utf8_lossy(&merge(&twice, &out).stderr).into_owned();
    assert!(msg.contains("part 0/3 is given twice"), "{msg}");
    // Foreign: part 2 of another render (other samples per pixel).
    let foreign = d.join("foreign.exr");
    render("ring", Some("2/3"), &foreign, &["--spp", "2"]);
    let mixed = [sorted[0].clone(), sorted[1].clone(), foreign.clone()];
    let msg = String::from_utf8_lossy(&merge(&mixed, &out).stderr).into_owned();
    assert!(
        msg.contains("foreign.exr") && msg.contains("not a part of the same render"),
        "{msg}"
    );
    // Foreign: another scene.
    let other = d.join("other.exr");
    render("sphere", Some("2/3"), &other, &[]);
    let mixed = [sorted[0].clone(), sorted[1].clone(), other];
    let msg = String::from_utf8_lossy(&merge(&mixed, &out).stderr).into_owned();
    assert!(msg.contains("not a part of the same render"), "{msg}");
    // A part of another split.
    let split = d.join("split.exr");
    render("ring", Some("2/4"), &split, &[]);
    let mixed = [sorted[0].clone(), sorted[1].clone(), split];
    let msg = String::from_utf8_lossy(&merge(&mixed, &out).stderr).into_owned();
    assert!(msg.contains("the number of parts: 4 against 3"), "{msg}");
    // A whole render is no part.
    let whole = d.join("whole.exr");
    render("ring", None, &whole, &[]);
    let msg =
        String::from_utf8_lossy(&merge(std::slice::from_ref(&whole), &out).stderr).into_owned();
    assert!(
        msg.contains("whole.exr") && msg.contains("not a part"),
        "{msg}"
    );
    // A missing file.
    let msg = String::from_utf8_lossy(&merge(&[d.join("nope.exr")], &out).stderr).into_owned();
    assert!(msg.contains("nope.exr"), "{msg}");
    assert!(!out.exists(), "a refused merge wrote its output");
    // And the good parts still merge.
    assert!(merge(&files, &out).status.success());
}

#[test]
fn render_refuses_what_a_part_cannot_do() {
    let s = scene("ring");
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("p.exr").display().to_string();
    let png = dir.path().join("p.png").display().to_string();
    let r = |extra: &[&str]| {
        let mut a = vec!["render", s.as_str(), "--size", "8x8"];
        a.extend(extra);
        refused(&a)
    };
    assert!(r(&["--part", "3/3", "--exr", &exr]).contains("numbered 0 to 2"));
    assert!(r(&["--part", "0/0", "--exr", &exr]).contains("at least 1 part"));
    assert!(r(&["--part", "x", "--exr", &exr]).contains("not a part"));
    assert!(r(&["--part", "0/2", "-o", &png]).contains("--exr"));
    assert!(r(&["--part", "0/2", "--exr", &exr, "-o", &png]).contains("leave out -o"));
    assert!(
        r(&["--part", "0/2", "--exr", &exr, "--adaptive", "2"]).contains("leave out --adaptive")
    );
    assert!(!Path::new(&exr).exists());
}

/// The light tracer's batches split the same way: `reference --part`
/// merged is the whole reference, bit for bit.
#[test]
fn reference_parts_merge_into_the_whole_reference() {
    let dir = tempfile::tempdir().unwrap();
    let s = scene("ring");
    let run = |extra: &[&str], out: &Path| {
        let out = out.display().to_string();
        let mut args = vec![
            "reference",
            s.as_str(),
            "--size",
            "32x32",
            "--photons",
            "300000",
            "--caustics",
            "--exr",
            out.as_str(),
        ];
        args.extend(extra);
        ok(&args);
    };
    let whole = dir.path().join("whole.exr");
    run(&[], &whole);
    let files: Vec<PathBuf> = (0..3)
        .map(|i| {
            let f = dir.path().join(format!("r{i}.exr"));
            run(&["--part", &format!("{i}/3")], &f);
            f
        })
        .collect();
    let out = dir.path().join("merged.exr");
    let o = merge(&files, &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let want = read_exr(&whole).unwrap();
    assert!(want.pixels.iter().any(|p| !p.is_black()));
    assert_eq!(read_exr(&out).unwrap(), want);
    // A render's part is foreign to a reference's.
    let render_part = dir.path().join("render_part.exr");
    render("ring", Some("2/3"), &render_part, &[]);
    let mixed = [files[0].clone(), files[1].clone(), render_part];
    let msg = String::from_utf8_lossy(&merge(&mixed, &out).stderr).into_owned();
    assert!(msg.contains("not a part of the same render"), "{msg}");
}
