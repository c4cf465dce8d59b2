//! Helpers of the command-line tests: the binary run with arguments, the
//! shipped scenes' paths, and a bad input's refusal checked.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn pathcuts(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pathcuts"))
        .args(args)
        .output()
        .expect("run pathcuts")
}

pub fn scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("scenes/{name}.toml"))
        .display()
        .to_string()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Writes a scene whose camera block is `camera` (and a valid rest) into `dir`.
pub fn scene_with_camera(dir: &Path, camera: &str) -> PathBuf {
    std::fs::write(dir.join("quad.obj"), "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 3 2\n").unwrap();
    let text = format!(
        "version = 1\n[camera]\n{camera}\n[materials.m]\ntype = \"diffuse\"\nalbedo = 0.5\n\
         [[light]]\nposition = [0.0, 2.0, 0.0]\nintensity = 1.0\n\
         [[mesh]]\nfile = \"quad.obj\"\nmaterial = \"m\"\n"
    );
    let p = dir.join("s.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs `render` on a bad input and checks exit status 2, the message, and
/// that the pre-existing output file is untouched and no other file appears.
pub fn assert_rejected(args: &[&str], dir: &Path, want: &str) {
    let out = dir.join("out.png");
    std::fs::write(&out, b"old").unwrap();
    let before: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    let mut full = vec!["render"];
    full.extend_from_slice(args);
    let o_arg = out.display().to_string();
    full.extend_from_slice(&["-o", &o_arg]);
    let o = pathcuts(&full);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    assert!(
        stderr(&o).contains(want),
        "{args:?}: '{}' lacks '{want}'",
        stderr(&o)
    );
    assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    assert_eq!(
        std::fs::read(&out).unwrap(),
        b"old",
        "{args:?} overwrote the output"
    );
    let after: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(
        before.len(),
        after.len(),
        "{args:?} left a file behind: {after:?}"
    );
}
