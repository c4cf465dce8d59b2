//! Light with more than one diffuse vertex, each class counted once: the
//! camera-side path tracer against the light tracer restricted to the same
//! class, and the default render against the light tracer of every path,
//! on a coarse closed box (coloured walls, a glass and a gold ball, a
//! point light), where most of the light has two or more diffuse vertices.
//!
//! Each side's noise is estimated from two independent halves
//! (`relMSE(A, B) / 4` for their mean): two estimates of the same image
//! differ by relMSE about the sum of their noises, and a missing or
//! doubled class shows as a bias of several per cent.

mod common;

use pathcuts::math::Float;
use pathcuts::render::camera_paths::{self, PathSettings};
use pathcuts::render::compare::compare;
use pathcuts::render::indirect::{self, Indirect};
use pathcuts::render::reference::{LaterLandings, ReferenceOptions, light_trace_halves};
use pathcuts::render::{Film, World, sampling};
use pathcuts::scene::Scene;

/// The mean of `shade` at every diffuse point the camera sees directly,
/// `spp` stratified samples per pixel.
fn seen_directly(
    scene: &Scene,
    spp: u32,
    shade: &dyn Fn(&World, &camera_paths::DiffusePoint) -> pathcuts::math::Rgb,
) -> Film {
    let world = World::new(scene);
    let cam = &scene.camera;
    let mut film = Film::new(cam.width, cam.height);
    let path = PathSettings {
        max_depth: 0,
        ..Default::default()
    };
    for y in 0..cam.height {
        for x in 0..cam.width {
            let mut sum = pathcuts::math::Rgb::ZERO;
            for s in 0..spp {
                let (dx, dy) = sampling::pixel_sample(s, spp);
                let ray = cam.ray(x as Float + dx, y as Float + dy);
                sum += camera_paths::radiance(&world, &ray, &path, &mut |dp| shade(&world, dp));
            }
            *film.get_mut(x, y) = sum / spp as Float;
        }
    }
    film
}

/// The camera's path-traced indirect light at every diffuse point it sees
/// directly, `spp` stratified samples per pixel.
fn path_traced(scene: &Scene, settings: &Indirect, spp: u32) -> Film {
    seen_directly(scene, spp, &|world, dp| {
        indirect::path_traced(world, dp, settings, None)
    })
}

/// The mean of two path-traced halves (seeds 1 and 2) and its noise.
fn path_traced_halves(scene: &Scene, paths: u32, spp: u32, max_vertices: u32) -> (Film, Float) {
    let half = |seed| {
        path_traced(
            scene,
            &Indirect {
                photons: 0,
                paths,
                max_vertices,
                seed,
                diffuse: indirect::DiffuseBy::Paths,
                reflected: indirect::ReflectedBy::Photons,
                noise: None,
                paths_noise: None,
            },
            spp,
        )
    };
    let (a, b) = (half(1), half(2));
    let noise = compare(&a, &b, 0.0).unwrap().relmse / 4.0;
    let mut mean = a;
    for (p, q) in mean.pixels.iter_mut().zip(&b.pixels) {
        *p = (*p + *q) * 0.5;
    }
    (mean, noise)
}

/// The path tracer renders exactly the light tracer's landings after a
/// diffuse vertex of photons whose first vertex is diffuse (the class of
/// paths whose vertex next to the light is diffuse): the images agree to
/// their noise, and in total to 1%.
#[test]
fn camera_paths_render_the_light_tracers_diffuse_class() {
    let (scene, _d) = common::coarse("box", 12, 24);
    // Mitsuba's max_depth 6: five scattering vertices.
    let max_vertices = 5;
    let (pt, pt_noise) = path_traced_halves(&scene, 64, 16, max_vertices);
    let world = World::new(&scene);
    let (lt, s) = light_trace_halves(
        &world,
        &ReferenceOptions {
            photons: 1 << 21,
            seed: 7,
            chains: Some(Vec::new()),
            later: LaterLandings::LightDiffuse,
            max_depth: max_vertices - 1,
            ..ReferenceOptions::default()
        },
        &|_| {},
    );
    let lt_noise = s.noise.unwrap();
    let m = compare(&pt, &lt, 0.0).unwrap();
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<Float>();
    let ratio = total(&pt) / total(&lt);
    eprintln!(
        "box 24x24: relMSE {:.3e}, noise {:.3e} + {:.3e}, totals' ratio {ratio:.4}",
        m.relmse, pt_noise, lt_noise
    );
    assert!(total(&lt) > 0.0);
    assert!(
        m.relmse < 1.5 * (pt_noise + lt_noise),
        "relMSE {} against noises {} + {}",
        m.relmse,
        pt_noise,
        lt_noise
    );
    assert!((ratio - 1.0).abs() < 0.01, "totals' ratio {ratio}");
}

/// The default `pathcuts render` (light-side splat, direct light, the
/// indirect light's paths and photons) against `pathcuts reference` of
/// every path, with
/// the camera's own bounces off (what a light tracer sees): every class of
/// path is there once, so the bias is within the noise (|bias| < 1%) and
/// the relMSE is the two images' noise.
#[test]
fn the_default_render_has_every_path_once() {
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::generate("box", Some(12)).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    // More paths than the default's for a bias test that can tell 1%.
    agrees_with_the_light_tracer(dir.path(), "box", 24, 1024, &|_| {});
}

/// The default render of `dir/NAME.toml` at `size`^2 with the camera's own
/// bounces off and `paths` indirect paths per pixel, against the light
/// tracer of every path (two halves of 2M photons): two seeds of the
/// indirect light give the render's own noise (relMSE(A, B) / 2 for
/// either), and the relMSE is within 1.5x the two noises, the bias under
/// 1%. `check` sees each render's `--stats`.
fn agrees_with_the_light_tracer(
    dir: &std::path::Path,
    name: &str,
    size: u32,
    paths: u32,
    check: &dyn Fn(&serde_json::Value),
) {
    let run = common::pathcuts_ok;
    let path = |f: &str| dir.join(f).to_str().unwrap().to_string();
    let s = path(&format!("{name}.toml"));
    let size = format!("{size}x{size}");
    let render = |seed: &str, out: &str| {
        let json = path(&format!("{out}.json"));
        let paths = paths.to_string();
        run(&[
            "render",
            &s,
            "--size",
            &size,
            "--camera-specular-depth",
            "0",
            "--indirect-paths",
            &paths,
            "--indirect-seed",
            seed,
            "--exr",
            &path(out),
            "--stats",
            &json,
        ]);
        check(&serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap());
    };
    render("1", "a.exr");
    render("2", "b.exr");
    let r = run(&[
        "reference",
        &s,
        "--size",
        &size,
        "--photons",
        "4000000",
        "--halves",
        "--json",
        "--exr",
        &path("reference.exr"),
    ]);
    let stats: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    let noise = stats["noise"].as_f64().unwrap();
    let load =
        |f: &str| pathcuts::render::output::read_exr(std::path::Path::new(&path(f))).unwrap();
    let (a, b, reference) = (load("a.exr"), load("b.exr"), load("reference.exr"));
    let own = compare(&a, &b, 0.0).unwrap().relmse / 2.0;
    let m = compare(&a, &reference, 0.0).unwrap();
    eprintln!(
        "{name} {size}: relMSE {:.3e} against noises {noise:.3e} (reference) + {own:.3e} (render), bias {:+.3}%",
        m.relmse,
        100.0 * m.bias
    );
    let bound = 1.5 * (noise + own);
    assert!(m.relmse < bound, "relMSE {} bound {bound}", m.relmse);
    assert!(m.bias.abs() < 0.01, "bias {}", m.bias);
}

/// A pool seen from above whose chains are every chain to Mitsuba's depth
/// (as a Mitsuba scene names none): the camera sees the caustic on the
/// pool's floor only through the water, so the gather behind its bounces
/// takes the chains that land light, not only those seen directly; the
/// image is the one with the caustic's chain named (T), to 1%.
#[test]
fn a_pool_seen_from_above_renders_its_caustic_with_every_chain() {
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::generate("pool", Some(8)).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    let toml = dir.path().join("pool.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    let every: String = text
        .lines()
        .filter(|l| !l.starts_with("chains = "))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&toml, every).unwrap();
    let render = |extra: &[&str], out: &str| {
        let exr = dir.path().join(out);
        let mut args = vec![
            "render",
            toml.to_str().unwrap(),
            "--size",
            "32x32",
            "--indirect-photons",
            "0",
            "--exr",
            exr.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        common::pathcuts_ok(&args);
        pathcuts::render::output::read_exr(&exr).unwrap()
    };
    let all = render(&[], "all.exr");
    let t = render(&["--chains", "T"], "t.exr");
    let direct = render(&["--chains", "none"], "direct.exr");
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<Float>();
    eprintln!(
        "pool: every chain {:.4}, T {:.4}, direct {:.4}",
        total(&all),
        total(&t),
        total(&direct)
    );
    assert!(total(&t) > 1.5 * total(&direct), "no caustic to judge");
    assert!((total(&all) / total(&t) - 1.0).abs() < 0.01);
}

/// Both estimators of the indirect light, the paths (over each pixel and
/// behind the camera's bounces into the glass and gold balls) and the
/// light trace, give the same image bit for bit with 1 and 3 threads, and
/// it is brighter than the direct light alone.
#[test]
fn indirect_light_is_thread_independent() {
    use pathcuts::render::{self, RenderOptions};
    let (scene, _d) = common::coarse("box", 8, 16);
    let options = |indirect| RenderOptions {
        indirect,
        path: PathSettings {
            max_depth: 2,
            ..Default::default()
        },
        ..RenderOptions::default()
    };
    let with = options(Some(Indirect {
        photons: 1 << 16,
        paths: 4,
        max_vertices: 5,
        seed: 3,
        diffuse: indirect::DiffuseBy::Auto,
        reflected: indirect::ReflectedBy::Auto,
        // (The pilots that choose the photons and the estimators are the
        // same on any threads.)
        noise: Some(Indirect::NOISE),
        paths_noise: Some(Indirect::PATHS_NOISE),
    }));
    let run = |threads, o: &RenderOptions| {
        common::in_pool(threads, || {
            let world = World::new(&scene);
            render::render(&world, o, &|_| {}).0
        })
    };
    let bits = |f: &Film| -> Vec<u64> {
        f.pixels
            .iter()
            .flat_map(|p| p.0.map(f64::to_bits))
            .collect()
    };
    let (one, three) = (run(1, &with), run(3, &with));
    assert_eq!(bits(&one), bits(&three), "1 and 3 threads differ");
    let direct = run(2, &options(None));
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<Float>();
    assert!(
        total(&one) > 1.2 * total(&direct),
        "{} vs {}",
        total(&one),
        total(&direct)
    );
}

/// The pilot gives the diffuse class to the light tracer in a closed box,
/// where every photon bounces on and lands seen many times, and to the
/// camera's paths over an open floor under glass, where most photons leave
/// after their first bounce.
#[test]
fn the_pilot_picks_photons_in_a_closed_box_and_paths_in_the_open() {
    let settings = |pixels: u64| Indirect {
        photons: Indirect::default_photons(pixels),
        paths: Indirect::PATHS,
        max_vertices: 7,
        seed: Indirect::SEED,
        diffuse: indirect::DiffuseBy::Auto,
        reflected: indirect::ReflectedBy::Auto,
        noise: None,
        paths_noise: None,
    };
    for (name, res, want) in [
        ("box", 12, indirect::DiffuseBy::Photons),
        ("slab", 4, indirect::DiffuseBy::Paths),
    ] {
        let (scene, _d) = common::coarse(name, res, 64);
        let world = World::new(&scene);
        let got = indirect::resolve(&world, &settings(64 * 64)).diffuse;
        assert_eq!(got, want, "{name}");
    }
}

/// Under water seen from below, the floor's light is all caustic and much
/// of it lands again after a reflection off the water's underside: the
/// pilot gives that class, seen directly, to the camera's paths through
/// the caustic map, and the default render still agrees with the light
/// tracer of every path (each class once) within the two noises, to 1%.
#[test]
fn under_water_the_caustics_that_reflect_on_come_from_the_map_once() {
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::field("water", Some(800), 5).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    agrees_with_the_light_tracer(dir.path(), &g.name, 32, 256, &|stats| {
        assert_eq!(stats["indirect_reflected"], "map", "{stats}");
        assert_eq!(stats["indirect_photons"], 0);
    });
}

/// The paths' pilot predicts their noise: on the glass ball over its floor
/// (32 x 32, the camera's bounces off) its relMSE for one path per pixel,
/// against the pixel's direct and indirect light, is within 0.7x to 3x the
/// noise two seeds of 16 paths per pixel measure, times 16 (it errs high by
/// design: its denominators leave the caustics out). The count it gives
/// for [`Indirect::PATHS_NOISE`] is below the default's there, where the
/// indirect light is faint beside the direct, and at least four times it
/// over the coarse slab, whose floor is lit through the glass.
#[test]
fn the_paths_pilot_predicts_their_noise_and_counts_for_it() {
    use pathcuts::render::{RenderOptions, compare::RELMSE_OFFSET, noise_pilot};
    let options = RenderOptions {
        path: PathSettings {
            max_depth: 0,
            ..Default::default()
        },
        ..Default::default()
    };
    let settings = |paths, seed| Indirect {
        photons: 0,
        paths,
        max_vertices: 9,
        seed,
        diffuse: indirect::DiffuseBy::Paths,
        reflected: indirect::ReflectedBy::Photons,
        noise: None,
        paths_noise: Some(Indirect::PATHS_NOISE),
    };
    let (scene, _d) = common::coarse("glass", 24, 32);
    let world = World::new(&scene);
    let predicted = noise_pilot::paths_relmse(&world, &options, &settings(1, 3));
    let (paths, spp) = (4, 4);
    let a = path_traced(&scene, &settings(paths, 1), spp);
    let b = path_traced(&scene, &settings(paths, 2), spp);
    let direct = seen_directly(&scene, spp, &camera_paths::direct_light);
    let cam = &scene.camera;
    let mut measured = 0.0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let (pa, pb) = (a.get(x, y), b.get(x, y));
            let whole = direct.get(x, y) + (pa + pb) * 0.5;
            for c in 0..3 {
                let d = pa.0[c] - pb.0[c];
                measured += d * d / (whole.0[c] * whole.0[c] + RELMSE_OFFSET);
            }
        }
    }
    let pixels = Float::from(cam.width * cam.height);
    // (Each seed's noise is half the difference's, for paths x spp paths.)
    let measured = measured / (3.0 * pixels) / 2.0 * Float::from(paths * spp);
    eprintln!("glass: predicted {predicted:.3e}, measured {measured:.3e} per path");
    assert!(measured > 0.0);
    assert!(
        predicted > 0.7 * measured && predicted < 3.0 * measured,
        "predicted {predicted:.3e}, measured {measured:.3e}"
    );
    let counted = |scene: &Scene| {
        let world = World::new(scene);
        indirect::resolve_paths(&world, &options, &settings(Indirect::PATHS, Indirect::SEED)).paths
    };
    let glass = counted(&scene);
    assert!(
        (Indirect::PATHS_PER_PASS..Indirect::PATHS).contains(&glass),
        "glass: {glass}"
    );
    // The coarse slab's light through its glass is the noisier: it asks
    // several times the glass's count.
    let (slab, _s) = common::coarse("slab", 4, 32);
    let slab = counted(&slab);
    eprintln!("paths: glass {glass}, slab {slab}");
    assert!(
        slab >= 4 * glass && slab <= Indirect::PATHS,
        "glass {glass}, slab {slab}"
    );
}

/// A faint camera branch's paths are played by Russian roulette without
/// bias: over the points a 96 x 96 camera sees in the box, each taken as
/// reached with throughput 0.1 (traced with probability 0.2, weight 5),
/// the roulette's mean differs from the paths' own by less than four
/// standard errors of the difference, which is itself a few per cent.
#[test]
fn a_faint_branch_plays_its_paths_by_roulette_without_bias() {
    let (scene, _d) = common::coarse("box", 12, 96);
    let world = World::new(&scene);
    let settings = Indirect {
        photons: 0,
        paths: 1,
        max_vertices: 6,
        seed: 11,
        diffuse: indirect::DiffuseBy::Paths,
        reflected: indirect::ReflectedBy::Photons,
        noise: None,
        paths_noise: None,
    };
    let path = PathSettings {
        max_depth: 0,
        ..Default::default()
    };
    let t = pathcuts::math::Rgb::splat(0.1);
    let cam = &scene.camera;
    let (mut full, mut diffs) = (Vec::new(), Vec::new());
    for y in 0..cam.height {
        for x in 0..cam.width {
            for s in 0..4 {
                let (dx, dy) = sampling::pixel_sample(s, 4);
                let ray = cam.ray(x as Float + dx, y as Float + dy);
                camera_paths::radiance(&world, &ray, &path, &mut |dp| {
                    let a = indirect::path_traced(&world, dp, &settings, None).luminance();
                    let b =
                        indirect::path_traced_branch(&world, dp, t, &settings, None).luminance();
                    full.push(a);
                    diffs.push(b - a);
                    pathcuts::math::Rgb::ZERO
                });
            }
        }
    }
    let n = diffs.len() as Float;
    let mean = |v: &[Float]| v.iter().sum::<Float>() / v.len() as Float;
    let (m, d) = (mean(&full), mean(&diffs));
    let var = diffs.iter().map(|x| (x - d).powi(2)).sum::<Float>() / (n - 1.0);
    let se = (var / n).sqrt();
    eprintln!("roulette: mean {m:.4e}, difference {d:.3e} (se {se:.3e}) over {n} points");
    assert!(m > 0.0 && se > 0.0);
    assert!(d.abs() < 4.0 * se, "difference {d:.3e}, se {se:.3e}");
    assert!(se < 0.06 * m, "se {se:.3e} against the mean {m:.3e}");
}

/// Under a time budget the pilots share it by noise and cost: on the metal
/// ring, whose floor no path reaches back through the ring (its band is
/// upright), the camera's passes and the light trace get the least share
/// and the splat the rest; over the wavy slab, whose floor is lit through
/// the glass, the passes keep their fixed share.
#[test]
fn a_budget_goes_where_the_pilots_find_the_noise() {
    use pathcuts::render::budget;
    let dir = tempfile::tempdir().unwrap();
    let shares = |name: &str| {
        let stats = dir.path().join(format!("{name}.json"));
        let exr = dir.path().join(format!("{name}.exr"));
        common::pathcuts_ok(&[
            "render",
            &dir.path()
                .join(format!("{name}.toml"))
                .display()
                .to_string(),
            "--size",
            "48x48",
            "--camera-specular-depth",
            "0",
            "--seconds",
            "3",
            "--exr",
            &exr.display().to_string(),
            "--stats",
            &stats.display().to_string(),
        ]);
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(stats).unwrap()).unwrap();
        let s = &v["budget_shares"];
        (s["paths"].as_f64().unwrap(), s["traced"].as_f64().unwrap())
    };
    for name in ["ring", "slab"] {
        let g = pathcuts::scene::generate::generate(name, Some(16)).unwrap();
        pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    }
    let (paths, traced) = shares("ring");
    assert_eq!(paths, budget::MIN_SHARE, "ring");
    assert!(traced <= budget::MIN_SHARE, "ring: {traced}");
    let (paths, traced) = shares("slab");
    assert_eq!(paths, pathcuts::render::splat::PATHS_SHARE, "slab");
    assert!(traced <= Indirect::SHARE, "slab: {traced}");
}
