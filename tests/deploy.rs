//! The farm contract of `deploy/`, run here as separate processes: the
//! Kubernetes Indexed Job's own container commands (read from the
//! manifest) and the Slurm scripts (through `submit.sh`, with a stand-in
//! `sbatch` that runs an array's tasks in a shuffled order and the merge
//! after them), some parts killed and rerun; the merged frame equals the
//! single render bit for bit. The manifest's schema is checked by
//! `deploy/check` (kubernetes-validate), which `.ci/run` runs.
#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use pathcuts::render::output::read_exr;
use yaml_rust2::{Yaml, YamlLoader};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const BIN: &str = env!("CARGO_BIN_EXE_pathcuts");

/// The scene every run here renders, small: its own defaults otherwise.
fn scene_file() -> String {
    format!("{ROOT}/scenes/ring.toml")
}
const SIZE: &str = "40x40";

/// A `PATH` whose first entry holds `pathcuts` (a link to the binary
/// under test) and `sbatch` (the stand-in), as a node's image would.
fn bin_dir(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    // The scene is rendered at SIZE: the wrapper adds --size to `render`.
    let wrapper = format!(
        "#!/bin/sh\nif [ \"$1\" = render ]; then shift; exec '{BIN}' render --size {SIZE} \"$@\"; fi\nexec '{BIN}' \"$@\"\n"
    );
    write_script(&bin.join("pathcuts"), &wrapper);
    bin
}

fn write_script(path: &Path, text: &str) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(path, text).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).unwrap();
}

fn path_with(bin: &Path) -> String {
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

/// The single-process render the merged frame must equal.
fn whole(dir: &Path) -> pathcuts::render::Film {
    let out = dir.join("whole.exr");
    let st = Command::new(BIN)
        .args(["render", &scene_file(), "--size", SIZE, "--exr"])
        .arg(&out)
        .stderr(Stdio::null())
        .status()
        .unwrap();
    assert!(st.success());
    read_exr(&out).unwrap()
}

/// Every Job of the manifest, by name.
fn jobs() -> Vec<(String, Yaml)> {
    let text = std::fs::read_to_string(format!("{ROOT}/deploy/kubernetes/pathcuts.yaml")).unwrap();
    YamlLoader::load_from_str(&text)
        .expect("the manifest is YAML")
        .into_iter()
        .filter(|d| d["kind"].as_str() == Some("Job"))
        .map(|d| (d["metadata"]["name"].as_str().unwrap().to_string(), d))
        .collect()
}

/// A container's `sh -c` script and its environment.
fn container(c: &Yaml) -> (String, Vec<(String, String)>) {
    assert_eq!(c["command"][0].as_str(), Some("/bin/sh"));
    assert_eq!(c["command"][1].as_str(), Some("-c"));
    let script = c["args"][0].as_str().unwrap().to_string();
    let env = c["env"]
        .as_vec()
        .map(|v| {
            v.iter()
                .map(|e| {
                    let name = e["name"].as_str().unwrap().to_string();
                    (name, e["value"].as_str().unwrap().to_string())
                })
                .collect()
        })
        .unwrap_or_default();
    (script, env)
}

fn sh(script: &str, env: &[(String, String)], extra: &[(&str, String)], path: &str) -> Command {
    let mut c = Command::new("/bin/sh");
    c.arg("-c").arg(script).env("PATH", path);
    for (k, v) in env {
        c.env(k, v);
    }
    for (k, v) in extra {
        c.env(k, v);
    }
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

#[test]
fn the_indexed_job_renders_parts_that_merge_into_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let path = path_with(&bin_dir(d));
    let jobs = jobs();
    let parts_job = &jobs.iter().find(|(n, _)| n == "pathcuts-parts").unwrap().1;
    let merge_job = &jobs.iter().find(|(n, _)| n == "pathcuts-merge").unwrap().1;
    // The manifest agrees with itself: an Indexed Job of PARTS completions.
    let spec = &parts_job["spec"];
    assert_eq!(spec["completionMode"].as_str(), Some("Indexed"));
    let (script, env) = container(&spec["template"]["spec"]["containers"][0]);
    let parts: i64 = env
        .iter()
        .find(|(k, _)| k == "PARTS")
        .unwrap()
        .1
        .parse()
        .unwrap();
    assert_eq!(spec["completions"].as_i64(), Some(parts));
    let wait = container(&merge_job["spec"]["template"]["spec"]["initContainers"][0]);
    assert!(wait.1.contains(&("PARTS".into(), parts.to_string())));
    // Run here with 3 parts: the manifest's commands, our paths.
    let n = 3;
    let out = d.join("frames");
    std::fs::create_dir_all(&out).unwrap();
    let local = |i: u32| {
        [
            ("JOB_COMPLETION_INDEX", i.to_string()),
            ("PARTS", n.to_string()),
            ("SCENE", scene_file()),
            ("OUT", out.display().to_string()),
        ]
    };
    // A pod killed mid-render leaves no part file, only its hidden
    // temporary at most: the merge's wait does not count it.
    let mut killed = sh(&script, &env, &local(1), &path).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(150));
    let _ = killed.kill();
    let _ = killed.wait();
    assert!(
        !out.join("part_1.exr").exists(),
        "a killed part left a file"
    );
    let (wscript, wenv) = wait;
    let mut waiter = sh(&wscript, &wenv, &local(0), &path).spawn().unwrap();
    // The pods in any order (and pod 1 retried).
    for i in [2, 0, 1] {
        let o = sh(&script, &env, &local(i), &path).output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        if i != 1 {
            std::thread::sleep(Duration::from_millis(50));
            assert!(
                waiter.try_wait().unwrap().is_none(),
                "the merge did not wait"
            );
        }
    }
    // The merge's init container sees every part (it polls every 10 s).
    let t = Instant::now();
    while waiter.try_wait().unwrap().is_none() {
        assert!(
            t.elapsed() < Duration::from_secs(30),
            "the wait never ended"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    let (mscript, menv) = container(&merge_job["spec"]["template"]["spec"]["containers"][0]);
    let o = sh(&mscript, &menv, &local(0), &path).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read_exr(&out.join("frame.exr")).unwrap(), whole(d));
}

/// A stand-in for Slurm's `sbatch`: `--array=a-b` runs the script once per
/// task (as `SLURM_ARRAY_TASK_ID`), in a shuffled order, the first try of
/// task 1 killed and rerun; `--dependency=afterok:ID` runs the script only
/// if every task of job ID succeeded. Prints job ids as `--parsable` does.
const SBATCH: &str = r#"#!/bin/bash
set -u
array=""; dep=""; script=""
for a in "$@"; do
  case "$a" in
    --array=*) array="${a#--array=}" ;;
    --dependency=*) dep="${a#--dependency=}" ;;
    --parsable|--export=*) ;;
    -*) echo "sbatch stand-in: unknown option $a" >&2; exit 1 ;;
    *) script="$a" ;;
  esac
done
id=$(( $(cat "$SBATCH_STATE/next" 2>/dev/null || echo 100) + 1 ))
echo "$id" > "$SBATCH_STATE/next"
if [ -n "$dep" ]; then
  [ -f "$SBATCH_STATE/ok_${dep#afterok:}" ] || { echo "dependency never satisfied" >&2; exit 1; }
  SLURM_JOB_ID=$id bash "$script" >&2 || exit 1
elif [ -n "$array" ]; then
  first=${array%-*}; last=${array#*-}
  ok=1
  timeout -s KILL 0.15 env SLURM_ARRAY_TASK_ID=1 bash "$script" >/dev/null 2>&1
  for t in $(seq "$first" "$last" | sort -r); do
    SLURM_ARRAY_JOB_ID=$id SLURM_ARRAY_TASK_ID=$t SLURM_CPUS_PER_TASK=2 bash "$script" >&2 || ok=0
  done
  [ "$ok" = 1 ] && touch "$SBATCH_STATE/ok_$id"
fi
echo "$id"
"#;

#[test]
fn the_slurm_array_and_its_afterok_merge_render_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bin = bin_dir(d);
    write_script(&bin.join("sbatch"), SBATCH);
    let state = d.join("sbatch");
    std::fs::create_dir_all(&state).unwrap();
    let out = d.join("frames");
    let o = Command::new("bash")
        .arg(format!("{ROOT}/deploy/slurm/submit.sh"))
        .env("PATH", path_with(&bin))
        .env("SBATCH_STATE", &state)
        .env("SCENE", scene_file())
        .env("OUT", &out)
        .env("PARTS", "3")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let files: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|f| f.starts_with("part_"))
        .collect();
    assert_eq!(files.len(), 3, "{files:?}");
    assert_eq!(read_exr(&out.join("frame.exr")).unwrap(), whole(d));
}

#[test]
fn a_part_task_without_its_settings_refuses() {
    let o = Command::new("bash")
        .arg(format!("{ROOT}/deploy/slurm/render.sbatch"))
        .env_remove("PARTS")
        .env("SCENE", scene_file())
        .env("OUT", "/nonexistent")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("PARTS"));
}
