//! The command line's settings: flags that do not apply are refused, a
//! scene file's integrator table, the resolved spec, the statistics, the
//! seed and the help.

mod common;

use std::path::Path;

use common::cli::*;

/// A flag that does not apply to the render the other flags ask for is
/// refused, saying why, with exit 2 and nothing written.
#[test]
fn flags_that_do_not_apply_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ring = scene("ring");
    let cases: &[(&[&str], &str)] = &[
        (
            &["--tuples", "pathcuts", "--photons", "4096"],
            "--photons does not apply",
        ),
        (
            &["--tuples", "brute", "--radius", "0.1"],
            "--radius does not apply",
        ),
        (&["--tuples", "pathcuts", "--k", "8"], "--k does not apply"),
        (
            &["--tuples", "brute", "--photon-walk", "0"],
            "--photon-walk",
        ),
        (
            &["--tuples", "pathcuts", "--newton-start", "grid"],
            "--newton-start",
        ),
        (
            &["--variant", "plain"],
            "--variant does not apply: path cuts are not used",
        ),
        (
            &["--tuples", "brute", "--variant", "plain"],
            "--variant does not apply",
        ),
        (
            &["--gather", "--splat-edge", "1"],
            "--splat-edge does not apply",
        ),
        (
            &["--gather", "--splat-depth", "4"],
            "--splat-depth does not apply",
        ),
        (
            &["--gather", "--splat-tolerance", "0.1"],
            "--splat-tolerance does not apply",
        ),
        (
            &["--adaptive-threshold", "0.1"],
            "--adaptive-threshold does not apply",
        ),
        (
            &["--adaptive", "0", "--adaptive-threshold", "0.1"],
            "--adaptive-threshold",
        ),
        (
            &["--chains", "none", "--tuples", "pathcuts"],
            "no caustic chains",
        ),
        (&["--chains", "none", "--splat"], "--splat does not apply"),
        (
            &[
                "--indirect-paths",
                "0",
                "--indirect-photons",
                "0",
                "--indirect-seed",
                "3",
            ],
            "--indirect-seed does not apply",
        ),
        (
            &["--splat", "--max-depth", "0", "--cost", "path-cuts"],
            "no camera sample gathers",
        ),
        (
            &["--splat", "--max-depth", "0", "--photons", "4096"],
            "no camera sample gathers",
        ),
    ];
    for (flags, want) in cases {
        let mut args = vec![ring.as_str(), "--size", "8x8"];
        args.extend_from_slice(flags);
        assert_rejected(&args, d, want);
    }
    // --exposure without a PNG.
    let exr = d.join("e.exr");
    let o = pathcuts(&[
        "render",
        &ring,
        "--exr",
        exr.to_str().unwrap(),
        "--exposure",
        "1",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("--exposure does not apply"),
        "{}",
        stderr(&o)
    );
    assert!(!exr.exists());
    // The same flags where they apply are taken.
    for flags in [
        &["--tuples", "pathcuts", "--variant", "plain"][..],
        &["--splat", "--splat-depth", "4", "--max-depth", "0"][..],
        &[
            "--adaptive",
            "1",
            "--adaptive-threshold",
            "0.1",
            "--photons",
            "4096",
        ][..],
    ] {
        let mut args = vec!["render", ring.as_str(), "--size", "8x8", "--exr"];
        let p = d.join("ok.exr").display().to_string();
        args.push(&p);
        args.extend_from_slice(flags);
        let o = pathcuts(&args);
        assert!(o.status.success(), "{flags:?}: {}", stderr(&o));
    }
}

/// The resolved settings of a render are in its EXR header and its stats,
/// defaults included, and the comment is the command line.
#[test]
fn the_resolved_spec_is_written_with_the_image() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("s.exr");
    let stats = dir.path().join("s.json");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "--size",
        "12x12",
        "--spp",
        "2",
        "--gather",
        "--photons",
        "8192",
        "--exr",
        exr.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let spec = pathcuts::render::output::read_exr_spec(&exr)
        .unwrap()
        .expect("no spec in the EXR");
    assert_eq!(spec["version"], 1);
    assert_eq!(spec["integrator"], "gather");
    assert_eq!(spec["spp"], 2);
    assert_eq!(spec["camera_specular_depth"], 8);
    assert_eq!(spec["caustics"]["chains"][0], "R");
    assert_eq!(spec["caustics"]["tuples"]["finder"], "photons");
    assert_eq!(spec["caustics"]["tuples"]["photons"], 8192);
    assert_eq!(spec["caustics"]["tuples"]["k"], 128);
    assert!(spec["splat"].is_null() && spec["adaptive"].is_null());
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    assert_eq!(s["spec"], spec);
}

/// The ring scene with `extra` appended to its file, in a fresh folder.
fn ring_with(extra: &str) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    std::fs::create_dir(dir.path().join("ring")).unwrap();
    for f in ["floor.obj", "ring.obj"] {
        std::fs::copy(src.join("ring").join(f), dir.path().join("ring").join(f)).unwrap();
    }
    let text = std::fs::read_to_string(src.join("ring.toml")).unwrap() + extra;
    let p = dir.path().join("ring.toml");
    std::fs::write(&p, text).unwrap();
    (dir, p.display().to_string())
}

/// A scene file's `[integrator]` table sets the render flags it names:
/// the image is the one the flags give, a flag on the command line wins,
/// and a key that does not apply, an unknown key or a bad value is refused
/// with the file's line.
#[test]
fn the_scene_files_integrator_table_sets_the_flags() {
    let (dir, with_table) =
        ring_with("\n[integrator]\nsplat = true\nsplat_depth = 5\ntuples = \"brute\"\n");
    let exr = |n: &str| dir.path().join(n).display().to_string();
    let render = |scene: &str, out: &str, flags: &[&str]| {
        let p = exr(out);
        let mut args = vec!["render", scene, "--size", "16x16", "--exr", &p];
        args.extend_from_slice(flags);
        let o = pathcuts(&args);
        assert!(o.status.success(), "{flags:?}: {}", stderr(&o));
        pathcuts::render::output::read_exr(Path::new(&p)).unwrap()
    };
    let from_file = render(&with_table, "a.exr", &[]);
    let from_flags = render(
        &scene("ring"),
        "b.exr",
        &["--splat", "--splat-depth", "5", "--tuples", "brute"],
    );
    assert_eq!(from_file, from_flags);
    let spec = pathcuts::render::output::read_exr_spec(Path::new(&exr("a.exr")))
        .unwrap()
        .unwrap();
    assert_eq!(spec["splat"]["max_depth"], 5);
    // The command line wins over the file.
    let over = render(&with_table, "c.exr", &["--splat-depth", "3"]);
    let flags3 = render(
        &scene("ring"),
        "d.exr",
        &["--splat", "--splat-depth", "3", "--tuples", "brute"],
    );
    assert_eq!(over, flags3);
    // Every setting is a key: the splat's tolerance and the solve method,
    // read as their flags are, reach the spec.
    let (d3, keys) = ring_with(
        "\n[integrator]\nsplat_tolerance = 0.01\nsolve_method = \"full-path\"\nindirect_paths = 3\nindirect_seed = 9\npasses = 2\nseed = 5\n",
    );
    let p = d3.path().join("k.exr").display().to_string();
    let o = pathcuts(&["render", &keys, "--size", "16x16", "--exr", &p]);
    assert!(o.status.success(), "{}", stderr(&o));
    let spec = pathcuts::render::output::read_exr_spec(Path::new(&p))
        .unwrap()
        .unwrap();
    assert_eq!(spec["splat"]["tolerance"], 0.01);
    assert_eq!(spec["indirect"]["paths"], 3);
    assert_eq!(spec["indirect"]["seed"], 9);
    assert_eq!(spec["passes"], 2);
    assert_eq!(spec["seed"], 5);
    // A key that does not apply, with the flags' reason.
    let (d2, moot) = ring_with("\n[integrator]\ntuples = \"pathcuts\"\nphotons = 4096\n");
    assert_rejected(&[&moot], d2.path(), "--photons does not apply");
    // Unknown keys and bad values name the file's line.
    for (extra, want) in [
        ("\n[integrator]\nsplat_dpeth = 4\n", "ring.toml:40"),
        ("\n[integrator]\ntuples = \"fast\"\n", "ring.toml:40"),
        ("\n[integrator]\nsplat_depth = 17\n", "ring.toml:40"),
        ("\n[integrator]\nphotons = 0\n", "ring.toml:40"),
        ("\n[integrator]\nindirect_paths = -1\n", "ring.toml:40"),
    ] {
        let (d, p) = ring_with(extra);
        assert_rejected(&[&p], d.path(), want);
    }
}

/// `reference --chains` follows photons as deep as the longest chain (the
/// plates' T^30 lands), and refuses a chain deeper than a given depth.
#[test]
fn reference_follows_the_chains_depth() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("r.exr");
    let base = [
        "reference",
        &scene("plates"),
        "--chains",
        "T^30",
        "--size",
        "16x16",
        "--photons",
        "65536",
        "--exr",
        exr.to_str().unwrap(),
    ];
    let o = pathcuts(&base);
    assert!(o.status.success(), "{}", stderr(&o));
    let film = pathcuts::render::output::read_exr(&exr).unwrap();
    assert!(
        film.pixels.iter().any(|p| p.max_channel() > 0.0),
        "T^30 is black"
    );
    std::fs::remove_file(&exr).unwrap();
    let mut deep = base.to_vec();
    deep.extend(["--max-depth", "16"]);
    let o = pathcuts(&deep);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("more than --max-depth 16"),
        "{}",
        stderr(&o)
    );
    assert!(!exr.exists());
}

/// The memory estimate checked before a render allocates counts the
/// splat's open sub-triangles (bounded by its queue, whatever
/// `--splat-depth` allows) and the camera probes, and refuses a limit
/// below it, naming each part, without writing anything.
#[test]
fn the_memory_estimate_counts_the_splat() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("m.exr");
    let o = pathcuts(&[
        "--max-memory",
        "64M",
        "render",
        &scene("ring"),
        "--size",
        "16x16",
        "--splat-depth",
        "16",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(err.contains("splat open sub-triangles"), "{err}");
    assert!(err.contains("splat camera probes"), "{err}");
    assert!(!exr.exists());
}

/// Behind the camera's own bounces the gather solves only the census'
/// major chains and those that land at least 1% of the caustics' flux,
/// where there are many; `--stats` says how many chains it left out and
/// the share of the landed flux they carry (below the splat's tail share
/// of the seen image plus the landed chains'), and says nothing where the
/// camera has no bounces.
#[test]
fn stats_report_the_chains_left_out_behind_camera_bounces() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let o = pathcuts(&[
        "generate",
        "glass-ball",
        "--triangles",
        "300",
        "--seed",
        "3",
        "--out",
        d,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let toml = dir.path().join("glass-ball-300-s3.toml");
    let toml = toml.to_str().unwrap();
    let run = |extra: &[&str]| {
        let stats = dir.path().join("s.json");
        let exr = dir.path().join("b.exr");
        let mut args = vec![
            "render",
            toml,
            "--size",
            "24x24",
            "--exr",
            exr.to_str().unwrap(),
            "--stats",
            stats.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = pathcuts(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
        (s, stderr(&o))
    };
    let (s, err) = run(&[]);
    let chains = s["ungathered"]["chains"].as_u64().expect("chains left out");
    // Depth 6 of a closed glass ball: R, TT and far more chains in all.
    assert!(chains > 20, "{s}");
    let share = s["ungathered"]["share"].as_f64().unwrap();
    assert!(share > 0.0 && share < 0.05, "{share}");
    assert!(
        err.contains(&format!("{chains} chains not gathered")),
        "{err}"
    );
    let (s, err) = run(&["--camera-specular-depth", "0"]);
    assert!(s["ungathered"].is_null(), "{s}");
    assert!(!err.contains("behind camera bounces"), "{err}");
}

/// `--stats` accounts for every start of the solver: each is a solution
/// or a rejection by reason, and the starts the restarts rescued are
/// counted by the restart that did it.
#[test]
fn stats_count_every_start_by_how_it_ended() {
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("s.exr");
    let stats = dir.path().join("s.json");
    let o = pathcuts(&[
        "render",
        &scene("ring"),
        "--size",
        "16x16",
        "--gather",
        "--exr",
        exr.to_str().unwrap(),
        "--stats",
        stats.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
    let solver = &s["solver"];
    let n = |v: &serde_json::Value| v.as_u64().unwrap();
    let sum = |v: &serde_json::Value| v.as_object().unwrap().values().map(n).sum::<u64>();
    assert!(n(&solver["starts"]) > 0);
    assert_eq!(
        n(&solver["starts"]),
        n(&solver["solutions"]) + sum(&solver["rejected"]),
        "{solver}"
    );
    let rescued = solver["rescued"].as_object().unwrap();
    for k in [
        "levenberg-marquardt",
        "walk",
        "walk-spread",
        "walk-back",
        "other-cost",
    ] {
        assert!(rescued.contains_key(k), "{solver}");
    }
    assert_eq!(sum(&solver["rescued"]), n(&solver["restarted"]), "{solver}");
    // (A rescued root may still be a duplicate of one found before.)
    assert!(
        n(&solver["restarted"]) <= n(&solver["solutions"]) + n(&solver["rejected"]["duplicate"]),
        "{solver}"
    );
}

/// `--seed` draws an independent image from every seeded estimator (the
/// pool under a sphere light: the direct light's samples of the sphere,
/// the census, the splat's and the gather's photons, the indirect light):
/// seed 0 is the default bit for bit, two other seeds differ from it and
/// from each other, their means agree with the default's to the noise
/// (relMSE of the seeds' images against the default, and between them,
/// within a factor of two), and the spec records the seed.
#[test]
fn a_seed_draws_an_independent_image() {
    use pathcuts::render::compare::compare;
    use pathcuts::render::output::read_exr;
    let dir = tempfile::tempdir().unwrap();
    let xml = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mitsuba_refs/pool/scene.xml");
    let render = |seed: Option<&str>, name: &str| {
        let exr = dir.path().join(format!("{name}.exr"));
        let stats = dir.path().join(format!("{name}.json"));
        let mut args = vec![
            "--area-light-points".to_string(),
            "8".into(),
            "render".into(),
            xml.display().to_string(),
            "--size".into(),
            "32x32".into(),
            // (Fewer photon tuples than the default's 2^21, for time.)
            "--photons".into(),
            "131072".into(),
            "--exr".into(),
            exr.display().to_string(),
            "--stats".into(),
            stats.display().to_string(),
        ];
        if let Some(s) = seed {
            args.extend(["--seed".to_string(), s.to_string()]);
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = pathcuts(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let s: serde_json::Value = serde_json::from_slice(&std::fs::read(&stats).unwrap()).unwrap();
        (read_exr(&exr).unwrap(), s["spec"]["seed"].as_u64().unwrap())
    };
    let (default, s0) = render(None, "default");
    let (zero, z0) = render(Some("0"), "zero");
    let (one, s1) = render(Some("1"), "one");
    let (two, s2) = render(Some("2"), "two");
    assert_eq!(default, zero);
    assert_eq!((s0, z0, s1, s2), (0, 0, 1, 2));
    assert_ne!(one, default);
    assert_ne!(one, two);
    let between = compare(&one, &two, 0.0).unwrap().relmse;
    for (name, f) in [("1", &one), ("2", &two)] {
        let m = compare(f, &default, 0.0).unwrap();
        assert!(
            m.relmse > 0.0 && m.relmse < 2.0 * between,
            "seed {name}: {} vs {between}",
            m.relmse
        );
        assert!(m.bias.abs() < 0.02, "seed {name}: bias {}", m.bias);
    }
}

/// `render --help` is a user's first screen: the study and tuning flags
/// are hidden there and listed by `--help-all`, and a hidden flag is
/// still accepted.
#[test]
fn help_hides_the_study_flags_that_help_all_lists() {
    let text = |args: &[&str]| {
        let o = pathcuts(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let short = text(&["render", "--help"]);
    let all = text(&["render", "--help-all"]);
    for user in ["--seconds", "--exr", "--seed", "--passes", "--help-all"] {
        assert!(short.contains(user), "--help lacks {user}");
    }
    for study in [
        "--tuples",
        "--splat-tail-share",
        "--false-color",
        "--chains",
    ] {
        assert!(!short.contains(study), "--help shows {study}");
        assert!(all.contains(study), "--help-all lacks {study}");
    }
    assert!(short.lines().count() < all.lines().count() / 2);
    // Hidden flags parse: the missing scene is what the command refuses.
    let dir = tempfile::tempdir().unwrap();
    let exr = dir.path().join("h.exr");
    let o = pathcuts(&[
        "render",
        "/nonexistent/hidden.toml",
        "--tuples",
        "photons",
        "--splat-tail-share",
        "0.1",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("hidden.toml"), "{}", stderr(&o));
}
