//! Light-side splatting of the caustics (`render --splat`) against the
//! unbiased light tracer restricted to the same chains, on coarse versions
//! of the shipped scenes: the relMSE is within twice the reference's own
//! noise plus a small floor, and the relative bias is below 1%. The plates
//! check the beams that pass the edge of an occluder between the corners
//! of a beam (chains dark at every corner follow the others down).

mod common;

use pathcuts::render::adaptive::Adaptive;
use pathcuts::render::caustics::{CausticSettings, TupleFinder};
use pathcuts::render::compare::compare;
use pathcuts::render::reference::{ReferenceOptions, light_trace_halves};
use pathcuts::render::splat::SplatOptions;
use pathcuts::render::{self, Film, RenderOptions, RenderStats, World};
use pathcuts::scene::{ChainType, Scene};
use pathcuts::solve::SolveOptions;

fn options(chains: &[ChainType], splat: Option<SplatOptions>, max_depth: u32) -> RenderOptions {
    RenderOptions {
        spp: 1,
        caustics: Some(CausticSettings {
            chains: chains.to_vec(),
            solve: SolveOptions::default(),
            tuples: TupleFinder::Brute,
        }),
        direct_light: false,
        splat,
        path: render::camera_paths::PathSettings {
            max_depth,
            ..Default::default()
        },
        ..RenderOptions::default()
    }
}

fn splatted(scene: &Scene, chains: &[ChainType], o: SplatOptions) -> (Film, RenderStats) {
    let world = World::new(scene);
    render::render(&world, &options(chains, Some(o), 0), &|_| {})
}

/// The light tracer restricted to `chains` (seed 13, two halves): its
/// image, the noise of that image, and its brightest pixel's luminance.
fn light_traced(world: &World, chains: &[ChainType], photons: u64) -> (Film, f64, f64) {
    let ro = ReferenceOptions {
        photons,
        seed: 13,
        chains: Some(chains.to_vec()),
        max_depth: 64,
        ..ReferenceOptions::default()
    };
    let (r, rs) = light_trace_halves(world, &ro, &|_| {});
    let max = r.pixels.iter().map(|p| p.luminance()).fold(0.0, f64::max);
    (r, rs.noise.unwrap(), max)
}

fn check(name: &str, scene: &Scene, chains: &[ChainType], o: SplatOptions, photons: u64) {
    checked(name, scene, chains, o, photons);
}

/// Checks the splat against the light tracer and returns its image.
fn checked(name: &str, scene: &Scene, chains: &[ChainType], o: SplatOptions, photons: u64) -> Film {
    let (det, stats) = splatted(scene, chains, o);
    assert!(det.is_valid(), "{name}: invalid pixel");
    assert!(stats.splat.beams > 0, "{name}: no beam splatted");
    assert_eq!(
        stats.caustics.shading_points, 0,
        "{name}: a camera sample gathered"
    );
    let world = World::new(scene);
    let (r, noise, max) = light_traced(&world, chains, photons);
    assert!(max > 0.0, "{name}: the reference has no caustic");
    let m = compare(&det, &r, 0.01 * max).unwrap();
    eprintln!(
        "{name}: relmse {:.3e}, reference noise {noise:.3e}, bias {:+.3}% over {} px; {} beams, {} point splats",
        m.relmse,
        100.0 * m.bias,
        m.pixels_above,
        stats.splat.beams,
        stats.splat.points
    );
    assert!(m.pixels_above > 20, "{name}: caustic too small to judge");
    assert!(
        m.relmse <= 2.0 * noise,
        "{name}: relmse {} > 2 x noise {noise}",
        m.relmse
    );
    assert!(m.bias.abs() < 0.01, "{name}: bias {}", m.bias);
    det
}

fn chains(s: &str) -> Vec<ChainType> {
    s.split(',').map(|c| c.parse().unwrap()).collect()
}

#[test]
fn ring_splat_matches_light_tracer() {
    let (s, _d) = common::coarse("ring", 48, 32);
    check("ring", &s, &chains("R"), SplatOptions::default(), 1 << 21);
}

#[test]
fn slab_splat_matches_light_tracer() {
    // The slab's caustic is a net of folds (1/sqrt(d) irradiance): the
    // gathering renderer needs 256 spp here, splatting needs no samples.
    let (s, _d) = common::coarse("slab", 4, 32);
    check("slab", &s, &chains("TT"), SplatOptions::default(), 1 << 21);
}

#[test]
fn sphere_splat_matches_light_tracer() {
    let (s, _d) = common::coarse("sphere", 16, 48);
    check(
        "sphere",
        &s,
        &chains("TT"),
        SplatOptions::default(),
        1 << 21,
    );
}

/// 15 plates of two open faces each: T^2k lands where the light passes k
/// plates, T^1 and odd chains leak through the open borders, and the camera
/// sees the floor in strips between the plates.
///
/// The plates' light passes some plates and not others in thin beams
/// between the corners of the top plate's beams; with subdivision the
/// image's total is the light tracer's to 1%. That agreement is not met by
/// a coarse splat by chance: without subdivision (depth 0) the total is off
/// by more than 10%.
#[test]
fn plates_splat_matches_light_tracer_and_needs_subdivision() {
    let (s, _d) = common::coarse("plates", 1, 32);
    let all: Vec<String> = (1..=30).map(|k| format!("T^{k}")).collect();
    let c = chains(&all.join(","));
    let o = SplatOptions {
        max_depth: 12,
        ..SplatOptions::default()
    };
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<f64>();
    let deep = total(&checked("plates", &s, &c, o, 1 << 21));
    let flat = SplatOptions {
        min_depth: 0,
        max_depth: 0,
        ..SplatOptions::default()
    };
    let shallow = total(&splatted(&s, &c, flat).0);
    eprintln!("plates total: depth 12 {deep:.4}, depth 0 {shallow:.4}");
    assert!(deep > 0.0 && (shallow - deep).abs() > 0.1 * deep);
}

#[test]
fn splat_is_the_same_for_any_thread_count() {
    let (s, _d) = common::ring(32);
    let c = chains("R");
    let one = common::in_pool(1, || splatted(&s, &c, SplatOptions::default()).0);
    let three = common::in_pool(3, || splatted(&s, &c, SplatOptions::default()).0);
    assert!(one.pixels.iter().any(|p| p.luminance() > 0.0));
    assert_eq!(one.pixels, three.pixels);
}

/// Behind the camera's own specular bounces (the pool's floor seen through
/// its water) the camera samples still gather: splatting changes only the
/// points the camera sees directly. With the splat and with gathering, the
/// through-water caustics are the same computation, so the images agree
/// wherever the camera's first hit is specular, and the splat adds the rest.
#[test]
fn splat_keeps_gathering_behind_camera_bounces() {
    let (s, _d) = common::coarse("pool", 6, 24);
    let world = World::new(&s);
    let c = chains("T");
    let mut gather = options(&c, None, 8);
    gather.caustics.as_mut().unwrap().tuples = TupleFinder::Brute;
    let (g, gs) = render::render(&world, &gather, &|_| {});
    let splat = options(&c, Some(SplatOptions::default()), 8);
    let (p, ps) = render::render(&world, &splat, &|_| {});
    assert!(gs.caustics.shading_points > ps.caustics.shading_points);
    assert!(ps.caustics.accepted > 0, "no caustic behind the water");
    let sp = pathcuts::render::splat::splat_caustics(&world, &c, &SplatOptions::default()).0;
    // Pixels whose camera ray first hits the water: the same pass value
    // (the image less the splatted part).
    let cam = &s.camera;
    let mut through = 0;
    for y in 0..cam.height {
        for x in 0..cam.width {
            let ray = cam.ray(x as f64 + 0.5, y as f64 + 0.5);
            let Some(hit) = world.intersect(&ray) else {
                continue;
            };
            if world.material(&hit).is_specular() {
                through += 1;
                let (a, b, c) = (g.get(x, y), p.get(x, y), sp.get(x, y));
                for k in 0..3 {
                    let d = (b.0[k] - c.0[k] - a.0[k]).abs();
                    assert!(
                        d <= 1e-12 * (1.0 + b.0[k]),
                        "pixel ({x}, {y}): {a:?} vs {b:?} - {c:?}"
                    );
                }
            }
        }
    }
    assert!(through > 50, "{through} pixels see the water");
}

/// The light-side image adds to the direct light of the camera pass with
/// adaptive refinement (which refines the pass's own image).
#[test]
fn splat_adds_to_direct_light_and_adaptive() {
    let (s, _d) = common::ring(24);
    let world = World::new(&s);
    let c = chains("R");
    let mut both = options(&c, Some(SplatOptions::default()), 0);
    both.direct_light = true;
    both.adaptive = Some(Adaptive::default());
    let (b, _) = render::render(&world, &both, &|_| {});
    let mut direct = both.clone();
    direct.caustics = None;
    direct.splat = None;
    let (d, _) = render::render(&world, &direct, &|_| {});
    let (sp, _) = splatted(&s, &c, SplatOptions::default());
    for ((b, d), sp) in b.pixels.iter().zip(&d.pixels).zip(&sp.pixels) {
        let sum = *d + *sp;
        for k in 0..3 {
            assert!((b.0[k] - sum.0[k]).abs() <= 1e-12 * (1.0 + sum.0[k]));
        }
    }
}

/// Every chain of up to four vertices on the glass ball: the census gives
/// the beams the chains that carry the image (TT, R) and light-traces the
/// rest (TRT, TRRT, ...), and the sum matches the light tracer over the
/// same chains.
#[test]
fn deep_chains_split_between_beams_and_the_tail() {
    let (s, _d) = common::coarse("sphere", 16, 48);
    let c = pathcuts::scene::chain::all_chains(4, true, true);
    let (_, stats) = splatted(&s, &c, SplatOptions::default());
    let sp = &stats.splat;
    eprintln!(
        "majors {:?}, tail share {:.4}, {} tail photons",
        sp.major_chains, sp.tail_share, sp.tail_photons
    );
    assert!(sp.major_chains.iter().any(|m| m == "TT"), "{sp:?}");
    assert!(sp.major_chains.len() < c.len() && sp.tail_photons > 0);
    assert!(sp.tail_share > 0.0 && sp.tail_share < 0.2);
    check("sphere, depth 4", &s, &c, SplatOptions::default(), 1 << 22);
}

/// Stopped at once (the budget spent before the first round), the splat
/// still completes every root without bias: smooth beams spread whole,
/// the rest by seeded photons. Its image is noisier than the refined one,
/// but its total is the light tracer's.
#[test]
fn a_splat_stopped_early_is_complete() {
    let (s, _d) = common::coarse("slab", 4, 32);
    let c = chains("TT");
    let world = World::new(&s);
    let mut o = options(&c, Some(SplatOptions::default()), 0);
    // A budget spent at once: the roots, then the completion of what is
    // open, with no round of splits.
    o.seconds = Some(1e-9);
    let (early, st) = render::render(&world, &o, &|_| {});
    assert_eq!(st.splat.rounds, 0, "the budget was not honoured");
    assert!(st.splat.open > 0);
    let (full, _) = splatted(&s, &c, SplatOptions::default());
    let (r, noise, max) = light_traced(&world, &c, 1 << 21);
    let e = compare(&early, &r, 0.01 * max).unwrap();
    let f = compare(&full, &r, 0.01 * max).unwrap();
    eprintln!(
        "early: relmse {:.3e}, bias {:+.3}%; full: relmse {:.3e}, bias {:+.3}%; noise {:.3e}",
        e.relmse,
        100.0 * e.bias,
        f.relmse,
        100.0 * f.bias,
        noise
    );
    assert!(e.relmse > f.relmse, "refinement did not help");
    assert!(e.bias.abs() < 0.02, "early bias {}", e.bias);
}

/// Stopped at once, the ring's beams are still wide when they are spread
/// whole, across the ring's own silhouette: none of their light may land
/// on a pixel where the camera sees no diffuse surface (tested at the
/// 9 x 9 points `(i + a/8, j + b/8)` of each pixel), while the caustic's
/// total stays the light tracer's: the beams across the image's border are
/// sampled by seeded photons, so over eight seeds the mean bias is within
/// 2% and three of its standard errors (at most 1% each) of zero.
#[test]
fn wide_beams_put_no_light_where_the_receiver_is_hidden() {
    use pathcuts::scene::Material;
    let (s, _d) = common::ring(48);
    let c = chains("R");
    let world = World::new(&s);
    let mut o = options(&c, Some(SplatOptions::default()), 0);
    // A budget spent at once: the roots, then the completion of what is
    // open, with no round of splits.
    o.seconds = Some(1e-9);
    let (early, st) = render::render(&world, &o, &|_| {});
    assert_eq!(st.splat.rounds, 0, "the budget was not honoured");
    assert!(st.splat.masked > 0, "no beam was spread wide");
    let cam = &s.camera;
    let (mut hidden, mut leaked, mut total) = (0, 0.0, 0.0);
    for j in 0..cam.height {
        for i in 0..cam.width {
            let v = early.pixels[(j * cam.width + i) as usize].luminance();
            total += v;
            let floor = (0..=8).any(|a| {
                (0..=8).any(|b| {
                    let r = cam.ray(i as f64 + a as f64 / 8.0, j as f64 + b as f64 / 8.0);
                    world
                        .intersect(&r)
                        .is_some_and(|h| matches!(world.material(&h), Material::Diffuse { .. }))
                })
            });
            if !floor {
                hidden += 1;
                leaked += v;
            }
        }
    }
    eprintln!("{hidden} pixels see no floor; they hold {leaked:.3e} of {total:.3e}");
    assert!(hidden > 50, "the ring hides too little to judge");
    assert!(
        leaked <= 1e-4 * total,
        "{leaked} of {total} on hidden pixels"
    );
    let (r, _, max) = light_traced(&world, &c, 1 << 21);
    let biases: Vec<f64> = (0..8)
        .map(|seed| {
            let mut w = World::new(&s);
            w.seed = seed;
            let (e, _) = render::render(&w, &o, &|_| {});
            compare(&e, &r, 0.01 * max).unwrap().bias
        })
        .collect();
    let n = biases.len() as f64;
    let mean = biases.iter().sum::<f64>() / n;
    let se = (biases.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    eprintln!(
        "early ring: mean bias {:+.3}% (standard error {:.3}%) over seeds: {biases:?}",
        100.0 * mean,
        100.0 * se
    );
    assert!(
        mean.abs() < 0.02 + 3.0 * se.min(0.01),
        "early bias {mean} (standard error {se})"
    );
}

/// Coincident faces: the ring's gold surface twice, as a second mesh on
/// the first. The light tracer's photon reflects off one of them once; the
/// splat's corners are accepted by the root triangle they hit, not by the
/// distance to it, so the twins carry the caustic once between them (by
/// distance, both would, and the caustic would be twice as bright).
#[test]
fn coincident_faces_carry_the_light_once() {
    let (mut s, _d) = common::coarse("ring", 48, 32);
    let mesh = s.meshes.len() as u32;
    let twins: Vec<_> = s
        .triangles
        .iter()
        .filter(|t| s.materials[t.material as usize].is_specular())
        .map(|t| pathcuts::scene::Triangle { mesh, ..*t })
        .collect();
    assert!(!twins.is_empty());
    s.triangles.extend(twins);
    check(
        "ring twice",
        &s,
        &chains("R"),
        SplatOptions::default(),
        1 << 21,
    );
}

/// A light inside a glass ball: every path leaves the glass by one
/// refraction (T, the inner reflection TIR-limited) or reflects inside
/// first (RT); the splat's roots are the inside faces the light sees.
#[test]
fn a_light_inside_glass_matches_the_light_tracer() {
    let (mut s, _d) = common::coarse("sphere", 16, 48);
    let glass: Vec<_> = s
        .triangles
        .iter()
        .filter(|t| s.materials[t.material as usize].is_specular())
        .flat_map(|t| t.p)
        .collect();
    let centre = glass
        .iter()
        .fold(pathcuts::math::Vec3::zeros(), |a, p| a + p)
        / glass.len() as f64;
    let light = s.lights[0].as_point_mut().expect("a point light");
    light.position = centre;
    check(
        "light inside the ball",
        &s,
        &chains("T"),
        SplatOptions::default(),
        1 << 21,
    );
}

/// The camera inside the ring, its back to the wall that reflects the
/// light: every beam starts behind the camera, and its corners land in
/// front of it, behind it (no raster position) or off the image; such
/// beams are split by their landing, and the caustic in view is the light
/// tracer's.
#[test]
fn a_mirror_behind_the_camera_matches_the_light_tracer() {
    use pathcuts::math::Vec3;
    use pathcuts::scene::camera::{Camera, FovAxis};
    let (mut s, _d) = common::coarse("ring", 48, 32);
    s.camera = Camera::look_at(
        Vec3::new(-0.7, 0.6, 0.0),
        Vec3::new(0.6, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        70.0,
        FovAxis::X,
        32,
        32,
    )
    .unwrap();
    check(
        "ring from inside",
        &s,
        &chains("R"),
        SplatOptions::default(),
        1 << 21,
    );
}

/// A budget that ends the rounds part way: the completion's photons,
/// spread over what is open in proportion to the stakes, are recorded in
/// the stop point, and a replay to that point (the clock no longer
/// deciding) gives the same image bit for bit, whatever the threads.
#[test]
fn a_budgeted_splat_replays_from_its_stop_point() {
    use pathcuts::render::Part;
    use pathcuts::render::schedule::Schedule;
    use pathcuts::render::splat::{splat_scheduled, split_chains};
    let (s, _d) = common::coarse("slab", 16, 96);
    let world = World::new(&s);
    let split = split_chains(&world, &chains("R,TT,TRT"));
    let o = SplatOptions::default();
    let budget = Some(0.4);
    let (first, st) = splat_scheduled(
        &world,
        &split,
        &o,
        &Schedule::new(1, budget, None),
        0.15,
        None,
        Part::WHOLE,
    );
    eprintln!("{:?}, rounds {}, open {}", st.reached, st.rounds, st.open);
    assert!(st.open > 0, "the budget did not end the rounds");
    assert!(st.reached.completion_samples > 0);
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut replay = Schedule::new(1, budget, None);
        replay.until = Some(st.reached);
        let (again, st2) =
            pool.install(|| splat_scheduled(&world, &split, &o, &replay, 0.15, None, Part::WHOLE));
        assert_eq!(st2.reached, st.reached);
        assert!(again == first, "the replay on {threads} threads differs");
    }
}

/// A budget that ends in the forced round (every root split once) leaves
/// unsplit the roots whose completion leaves the least flux to photons:
/// replayed to each group of that round (then completed with one photon
/// each), a field slab's image comes nearer, group by group, to the one
/// of the whole round and two more, and the first of its three groups
/// (4096 roots) already takes away most of the error.
#[test]
fn the_forced_round_splits_the_largest_stakes_first() {
    use pathcuts::render::Part;
    use pathcuts::render::schedule::{Schedule, StopPoint};
    use pathcuts::render::splat::{splat_scheduled, split_chains};
    let (s, _d) = field_slab(10_000, 5, 64);
    let world = World::new(&s);
    let split = split_chains(&world, &chains("R,TT"));
    assert!(split.minors.is_empty(), "a tail: {:?}", split.minors);
    let o = SplatOptions::default();
    let at = |groups: u64| {
        let mut schedule = Schedule::new(1, Some(1e3), None);
        schedule.until = Some(StopPoint {
            tail_batches: 0,
            root_chunks: u64::MAX,
            groups,
            completion_chunks: u64::MAX,
            completion_samples: 1,
            ..StopPoint::default()
        });
        let (f, st) = splat_scheduled(&world, &split, &o, &schedule, 0.15, None, Part::WHOLE);
        (f.to_film(), st)
    };
    let (last, st) = at(5);
    assert!(
        st.roots > 2 * 4096,
        "{} roots: fewer than three groups",
        st.roots
    );
    let max = last
        .pixels
        .iter()
        .map(|p| p.luminance())
        .fold(0.0, f64::max);
    let e: Vec<f64> = (0..=3)
        .map(|g| compare(&at(g).0, &last, 0.01 * max).unwrap().relmse)
        .collect();
    eprintln!("relmse by groups of the forced round: {e:?}");
    assert!(e.windows(2).all(|w| w[1] < w[0]), "not monotone: {e:?}");
    assert!(e[1] < 0.4 * e[0], "the first group took too little: {e:?}");
}

/// The field slab's scene at `triangles`, seed `seed`, at `size`^2 pixels.
fn field_slab(triangles: u64, seed: u64, size: u32) -> (Scene, tempfile::TempDir) {
    use pathcuts::scene::generate::{field, write};
    let dir = tempfile::tempdir().unwrap();
    write(
        &field("wavy-slab", Some(triangles), seed).unwrap(),
        dir.path(),
    )
    .unwrap();
    let path = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|e| e == "toml"))
        .unwrap();
    let mut s = pathcuts::scene::load(&path).unwrap().scene;
    s.camera.set_resolution(size, size).unwrap();
    (s, dir)
}

/// The tail's light trace (photons along the chains' prefixes only, both
/// branches of a dielectric followed at its first vertices) against the
/// plain light tracer (every branch picked by its Fresnel weight) on the
/// field tuning slab: on chains that the plain tracer converges on (TRT,
/// TRRT, TRRRT), the same image within the two runs' noise and the same
/// total; on the minor chains as the census splits them there (every
/// chain of up to six vertices but R, TT, TRT and TRRT: mostly TRRRRT,
/// which a Fresnel pick takes about once in 10^4 photons), a fraction of
/// the plain tracer's noise at equal photons (each noise from two halves).
#[test]
fn the_tails_branching_trace_matches_the_light_tracer() {
    let (s, _d) = field_slab(5000, 1, 64);
    let world = World::new(&s);
    let run = |chains: &[ChainType], photons: u64, seed: u64, branching: bool| {
        let o = ReferenceOptions {
            photons,
            seed,
            chains: Some(chains.to_vec()),
            max_depth: 6,
            branching,
            ..ReferenceOptions::default()
        };
        let (f, st) = light_trace_halves(&world, &o, &|_| {});
        (f, st.noise.unwrap())
    };
    let total = |f: &Film| f.pixels.iter().map(|p| p.luminance()).sum::<f64>();
    // relMSE of `a` against `b`, as `compare` takes it (bias above 1% of
    // `b`'s brightest pixel).
    let against = |a: &Film, b: &Film| {
        let max = b.pixels.iter().map(|p| p.luminance()).fold(0.0, f64::max);
        compare(a, b, 0.01 * max).unwrap()
    };

    let some = chains("TRT,TRRT,TRRRT");
    let (plain, plain_noise) = run(&some, 1 << 22, 21, false);
    let (tail, tail_noise) = run(&some, 1 << 20, 22, true);
    let m = against(&tail, &plain);
    let ratio = total(&tail) / total(&plain);
    eprintln!(
        "TRT, TRRT, TRRRT: relmse {:.3e}, totals' ratio {ratio:.4}; noise: tail \
         {tail_noise:.3e}, plain {plain_noise:.3e}",
        m.relmse
    );
    assert!(m.relmse < 2.0 * (tail_noise + plain_noise), "{m:?}");
    assert!((ratio - 1.0).abs() < 0.01, "totals' ratio {ratio}");

    let majors = ["R", "TT", "TRT", "TRRT"];
    let mut minors = Vec::new();
    for len in 1..=6u32 {
        for bits in 0..(1u32 << len) {
            let c: String = (0..len)
                .map(|i| if bits >> i & 1 == 1 { 'R' } else { 'T' })
                .collect();
            if !majors.contains(&c.as_str()) {
                minors.push(c.parse::<ChainType>().unwrap());
            }
        }
    }
    let (plain_photons, photons) = (1u64 << 22, 1u64 << 18);
    let (plain, plain_noise) = run(&minors, plain_photons, 21, false);
    let (tail, tail_noise) = run(&minors, photons, 22, true);
    // The plain tracer's noise at the tail's photon count.
    let plain_at = plain_noise * (plain_photons / photons) as f64;
    let m = against(&tail, &plain);
    eprintln!(
        "minor chains: relmse {:.3e}; noise: tail {tail_noise:.3e}, plain {plain_noise:.3e} \
         ({plain_at:.3e} at the tail's photons)",
        m.relmse
    );
    assert!(m.relmse < 2.0 * (tail_noise + plain_noise), "{m:?}");
    assert!(
        tail_noise < 0.1 * plain_at,
        "no gain: {tail_noise} vs {plain_at}"
    );
}

/// Handed on to passes whose paths are far noisier than any caustic, a
/// budget's rounds stop after the forced round, and the completion's
/// predicted relMSE (two completions of a sample with independent photons)
/// is the one measured: over eight seeds, the median of the images' relMSE
/// against the splat without a budget. (Their mean is 3x the prediction:
/// a rare bright photon, which the sample seldom draws, makes a few
/// images' error.) The stop replays bit for bit.
#[test]
fn a_handed_on_splat_predicts_its_completions_noise() {
    use pathcuts::render::Part;
    use pathcuts::render::schedule::Schedule;
    use pathcuts::render::splat::{Handoff, splat_caustics, splat_scheduled, split_chains};
    let (s, _d) = common::coarse("slab", 16, 96);
    let c = chains("R,TT,TRT");
    let o = SplatOptions::default();
    let exact = splat_caustics(&World::new(&s), &c, &o).0;
    let handoff = Some(Handoff {
        paths_cost: 1e15,
        passes_seconds: 1.0,
    });
    let (mut measured, mut predicted) = (Vec::new(), Vec::new());
    for seed in 1..=8 {
        let mut world = World::new(&s);
        world.seed = seed;
        let split = split_chains(&world, &c);
        let schedule = Schedule::new(1, Some(1e3), None);
        let (f, st) = splat_scheduled(&world, &split, &o, &schedule, 0.15, handoff, Part::WHOLE);
        assert!(st.handed_on > 0.0 && st.rounds == 1, "{st:?}");
        let e = compare(&f.to_film(), &exact, 0.0).unwrap().relmse;
        eprintln!(
            "seed {seed}: measured {e:.3e}, predicted {:.3e}",
            st.handoff_noise
        );
        measured.push(e);
        predicted.push(st.handoff_noise);
        if seed == 1 {
            let mut replay = Schedule::new(1, Some(1e3), None);
            replay.until = Some(st.reached);
            let (again, _) =
                splat_scheduled(&world, &split, &o, &replay, 0.15, handoff, Part::WHOLE);
            assert!(again == f, "the replay differs");
        }
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        0.5 * (v[3] + v[4])
    };
    let (measured, predicted) = (median(measured), median(predicted));
    eprintln!("median: measured {measured:.3e}, predicted {predicted:.3e}");
    assert!(
        predicted > 0.5 * measured && predicted < 2.0 * measured,
        "predicted {predicted:.3e}, measured {measured:.3e}"
    );
}

/// Stopped at once, the water's beams are still wide where its caustic
/// runs off the image. Spread whole, a beam across the image's border
/// would spread its off-image corner's zero weight over the pixels it
/// covers (the image's outer three rings of pixels then held 15% less
/// light than the light tracer's); sampled by seeded photons, their light
/// is the light tracer's: over eight seeds the mean ratio is within 2% and
/// three of its standard errors (at most 1% each) of one.
#[test]
fn wide_beams_across_the_image_border_keep_their_light() {
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::field("water", Some(2000), 1).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    let mut s = pathcuts::scene::load(&dir.path().join(format!("{}.toml", g.name)))
        .unwrap()
        .scene;
    s.camera.set_resolution(48, 48).unwrap();
    let c = chains("T");
    let mut o = options(&c, Some(SplatOptions::default()), 0);
    o.seconds = Some(1e-9);
    let (w, h) = (s.camera.width, s.camera.height);
    // The outer three rings of pixels (a beam of the roots is several
    // pixels wide there).
    let outer = |f: &Film| -> f64 {
        let mut sum = 0.0;
        for j in 0..h {
            for i in 0..w {
                if i.min(j).min(w - 1 - i).min(h - 1 - j) < 3 {
                    sum += f.pixels[(j * w + i) as usize].luminance();
                }
            }
        }
        sum
    };
    let (r, _, _) = light_traced(&World::new(&s), &c, 1 << 22);
    let reference = outer(&r);
    assert!(reference > 0.0, "no caustic reaches the image's border");
    let ratios: Vec<f64> = (0..8)
        .map(|seed| {
            let mut world = World::new(&s);
            world.seed = seed;
            let (early, st) = render::render(&world, &o, &|_| {});
            assert_eq!(st.splat.rounds, 0, "the budget was not honoured");
            outer(&early) / reference
        })
        .collect();
    let n = ratios.len() as f64;
    let mean = ratios.iter().sum::<f64>() / n;
    let se = (ratios.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0) / n).sqrt();
    eprintln!(
        "the outer rings over the light tracer's: {mean:.4} (standard error {se:.4}): {ratios:?}"
    );
    assert!(
        (mean - 1.0).abs() < 0.02 + 3.0 * se.min(0.01),
        "the outer rings: {mean} (standard error {se})"
    );
}
