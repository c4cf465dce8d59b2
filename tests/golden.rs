//! Every shipped scene renders, for each estimator (the photon gather, path
//! cuts' gather, adaptive refinement, the light-side splat, the light
//! tracer), at 48x48, the image stored in `tests/golden/SCENE-ESTIMATOR.exr`
//! (f32), to a tolerance this test derives from the storage's precision: a
//! refactor of the transport or the integrators that changes an image
//! fails here, a port to another libm or CPU does not.
//!
//! **The tolerance.** A port moves f64 results by a few of their last bits
//! (libm's transcendental functions, fused multiply-adds): after rounding
//! to f32, a channel moves by at most an f32 ulp or two, so a channel may
//! differ by [`ULPS`] f32 ulps of the larger value, with a floor of as many
//! ulps of the image's mean. A last-bit change may also flip a discrete
//! decision (a ray grazing an edge, a Newton start at its limit), which
//! moves a few pixels by more: at most [`OUTLIERS`] of the pixels, and
//! together at most [`OUTLIER_FLUX`] of the image's flux. Bit identity is
//! kept where it is a promise, within one build: any thread count
//! (`tests/render_scenes.rs`), parts and their merge (`tests/parts.rs`),
//! `--stop-at` (`tests/interrupt.rs`).
//!
//! A change that is meant to alter images re-records them with
//! `PATHCUTS_BLESS=1 cargo test --release --test golden` and says why in
//! its commit.

use std::path::Path;

use pathcuts::render::adaptive::Adaptive;
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::integrators::{Integrator, LightTracer, Run};
use pathcuts::render::reference::{self, ReferenceOptions};
use pathcuts::render::schedule::Schedule;
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, Film, RenderOptions, World};
use pathcuts::scene;
use pathcuts::solve::SolveOptions;
use pathcuts::tuples::PhotonOptions;

const SCENES: &[&str] = &["slab", "pool", "ring", "sphere", "plates"];
const SIZE: u32 = 48;

/// A channel may differ by this many f32 ulps of the larger value.
const ULPS: f64 = 4.0;

/// The share of the pixels that may differ by more.
const OUTLIERS: f64 = 0.002;

/// The share of the image's flux those pixels may differ by together.
const OUTLIER_FLUX: f64 = 1e-3;

/// Whether `got` is `want` (stored as f32) to the derived tolerance; why
/// not, if not.
fn agree(got: &Film, want: &Film) -> Result<(), String> {
    if (got.width, got.height) != (want.width, want.height) {
        return Err(format!(
            "{}x{} against {}x{}",
            got.width, got.height, want.width, want.height
        ));
    }
    let ulp = ULPS * f64::from(f32::EPSILON);
    let flux: f64 = want.pixels.iter().flat_map(|p| p.0).map(f64::abs).sum();
    let floor = ulp * flux / (3 * want.pixels.len()).max(1) as f64;
    let (mut bad, mut bad_flux, mut worst) = (0usize, 0.0, 0.0f64);
    for (p, q) in got.pixels.iter().zip(&want.pixels) {
        let mut off = false;
        for (x, y) in p.0.iter().zip(&q.0) {
            // The stored image is f32: compare in f32 too.
            let x = *x as f32 as f64;
            let d = (x - y).abs();
            let within = d <= ulp * x.abs().max(y.abs()) + floor;
            if !within {
                off = true;
                bad_flux += if d.is_nan() { f64::INFINITY } else { d };
                worst = worst.max(d / y.abs().max(floor));
            }
        }
        bad += usize::from(off);
    }
    let pixels = got.pixels.len() as f64;
    let flux_within = bad_flux <= OUTLIER_FLUX * flux;
    if bad as f64 > OUTLIERS * pixels || !flux_within {
        return Err(format!(
            "{bad} pixels differ beyond {ULPS} ulps (at most {:.0} may), by {:.3e} of the flux (at most {OUTLIER_FLUX:e}); the worst by {worst:.3e} of its value",
            OUTLIERS * pixels,
            bad_flux / flux.max(f64::MIN_POSITIVE)
        ));
    }
    Ok(())
}

fn photons() -> TupleFinder {
    TupleFinder::Photons(PhotonOptions {
        photons: 1 << 15,
        ..Default::default()
    })
}

fn gather(scene: &scene::Scene, tuples: TupleFinder) -> RenderOptions {
    RenderOptions {
        caustics: Some(CausticSettings {
            chains: scene.render.chains.clone(),
            solve: SolveOptions::default(),
            tuples,
        }),
        ..RenderOptions::default()
    }
}

/// The estimators recorded per scene, by name.
fn images(name: &str, scene: &scene::Scene) -> Vec<(&'static str, Film)> {
    let world = World::new(scene);
    let run = |o: &RenderOptions| render::render(&world, o, &|_| {}).0;
    let mut out = vec![("gather", run(&gather(scene, photons())))];
    // Path cuts cost a second or more per point on the closed glass meshes
    // (slab, sphere) and on T^30 (plates): their gather is recorded where it
    // is cheap.
    if matches!(name, "pool" | "ring") {
        let pc = gather(
            scene,
            TupleFinder::PathCuts(pathcuts::interval::Variant::Specialized),
        );
        out.push(("pathcuts", run(&pc)));
        let refined = RenderOptions {
            adaptive: Some(Adaptive {
                levels: 2,
                ..Adaptive::default()
            }),
            ..pc
        };
        out.push(("adaptive_pathcuts", run(&refined)));
    }
    let adaptive = RenderOptions {
        adaptive: Some(Adaptive {
            levels: 2,
            ..Adaptive::default()
        }),
        ..gather(scene, photons())
    };
    out.push(("adaptive", run(&adaptive)));
    let splat = RenderOptions {
        splat: Some(SplatOptions {
            max_depth: 6,
            ..SplatOptions::default()
        }),
        ..gather(scene, photons())
    };
    out.push(("splat", run(&splat)));
    let light = ReferenceOptions {
        photons: 1 << 16,
        ..ReferenceOptions::default()
    };
    // The light tracer behind the integrators' seam: the same image as
    // calling it directly.
    let direct = reference::light_trace(&world, &light, &|_| {}).0;
    let tracer = LightTracer {
        world: &world,
        options: light,
    };
    let mut exact = render::exact_film(&world);
    let mut stats = render::RenderStats::default();
    let run = Run {
        schedule: &Schedule::new(1, None, None),
        progress: &|_| {},
    };
    tracer.render_into(&run, &mut exact, &mut stats);
    let film = exact.to_film();
    assert_eq!(film, direct);
    assert_eq!(stats.samples, 1 << 16);
    out.push(("light_tracer", film));
    out
}

#[test]
fn shipped_scenes_render_the_recorded_images() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden");
    let bless = std::env::var_os("PATHCUTS_BLESS").is_some();
    let mut differ = Vec::new();
    for name in SCENES {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
        let mut loaded = scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        loaded.scene.camera.set_resolution(SIZE, SIZE).unwrap();
        for (estimator, film) in images(name, &loaded.scene) {
            assert!(film.is_valid(), "{name} {estimator}: invalid pixel");
            let file = dir.join(format!("{name}-{estimator}.exr"));
            if bless {
                let info = render::output::ImageInfo {
                    comment: format!("tests/golden.rs: scenes/{name}.toml, {estimator}"),
                    ..Default::default()
                };
                render::output::write_exr(&file, &film, &info).unwrap();
                continue;
            }
            let want = render::output::read_exr(&file)
                .unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            if let Err(why) = agree(&film, &want) {
                differ.push(format!("{name} {estimator}: {why}"));
            }
        }
    }
    assert!(
        differ.is_empty(),
        "images differ from the recorded ones:\n{}",
        differ.join("\n")
    );
}

/// The tolerance catches a real change and lets a port's last bits pass.
#[test]
fn the_tolerance_passes_last_bits_and_fails_a_change() {
    let mut want = Film::new(48, 48);
    for (i, p) in want.pixels.iter_mut().enumerate() {
        let v = 0.1 + (i as f64 * 0.37).sin().abs();
        *p = pathcuts::math::Rgb::new(v, 0.5 * v, 0.0);
    }
    // Stored as f32.
    let stored = |f: &Film| {
        let mut g = f.clone();
        for p in &mut g.pixels {
            for c in &mut p.0 {
                *c = *c as f32 as f64;
            }
        }
        g
    };
    let want32 = stored(&want);
    assert!(agree(&want, &want32).is_ok());
    // A few f64 ulps everywhere: passes.
    let mut ported = want.clone();
    for p in &mut ported.pixels {
        for c in &mut p.0 {
            *c *= 1.0 + 8.0 * f64::EPSILON;
        }
    }
    assert!(agree(&ported, &want32).is_ok());
    // 0.1% brighter everywhere (a changed Fresnel term): fails.
    let mut brighter = want.clone();
    for p in &mut brighter.pixels {
        *p *= 1.001;
    }
    assert!(agree(&brighter, &want32).is_err());
    // One pixel moved by 1% of itself (a flipped decision): passes; the
    // same in 2% of the pixels: fails.
    let mut one = want.clone();
    one.pixels[17] *= 1.01;
    assert!(agree(&one, &want32).is_ok());
    let mut many = want.clone();
    for i in (0..many.pixels.len()).step_by(40) {
        many.pixels[i] *= 1.01;
    }
    assert!(agree(&many, &want32).is_err());
    // A NaN fails.
    let mut nan = want.clone();
    nan.pixels[3].0[1] = f64::NAN;
    assert!(agree(&nan, &want32).is_err());
}
