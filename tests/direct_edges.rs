//! The direct light integrated over the pixels where it has an edge
//! (`render::direct_edges`, the default of a one-pass `pathcuts render`):
//! against the same renderer's 1024-sample pixel integral (a different
//! pattern: the brute-force oracle), and a part of the image equal to the
//! whole's pixels.

use pathcuts::render::compare::compare;
use pathcuts::render::direct_edges::DirectEdges;
use pathcuts::render::parts::Part;
use pathcuts::render::{self, Film, RenderOptions, RenderStats, World};
use pathcuts::scene::Scene;

/// The shipped scene `name` at `size`^2 pixels.
fn shipped(name: &str, size: u32) -> Scene {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/{name}.toml"));
    let mut s = pathcuts::scene::load(&path).unwrap().scene;
    s.camera.set_resolution(size, size).unwrap();
    s
}

fn run(scene: &Scene, options: &RenderOptions) -> (Film, RenderStats) {
    render::render(&World::new(scene), options, &|_| {})
}

/// Direct light only, seen directly and through the camera's bounces.
fn direct(spp: u32, edges: Option<DirectEdges>) -> RenderOptions {
    RenderOptions {
        spp,
        direct_edges: edges,
        ..RenderOptions::default()
    }
}

/// On every shipped scene (the sphere's and ring's shadows and
/// silhouettes, the slab's and pool's refracted floor), integrating the
/// edges cuts the error of one sample per pixel against the 1024-sample
/// integral at least tenfold; every pixel off an edge is left as it was.
#[test]
fn edges_integrate_to_the_pixel_integral() {
    for name in ["sphere", "ring", "slab", "pool"] {
        let scene = shipped(name, 40);
        let (reference, _) = run(&scene, &direct(1024, None));
        let (one, _) = run(&scene, &direct(1, None));
        let (edged, stats) = run(&scene, &direct(1, Some(DirectEdges::default())));
        let e1 = compare(&one, &reference, 1e-3).unwrap().relmse;
        let e2 = compare(&edged, &reference, 1e-3).unwrap().relmse;
        println!(
            "{name}: relMSE 1 spp {e1:.3e}, edges integrated {e2:.3e} ({} of {} pixels, {} rays)",
            stats.edge_pixels,
            one.pixels.len(),
            stats.edge_rays
        );
        assert!(stats.edge_pixels > 0, "{name}");
        assert!(e2 * 10.0 < e1, "{name}: {e2:e} vs {e1:e}");
        let changed = one
            .pixels
            .iter()
            .zip(&edged.pixels)
            .filter(|(a, b)| a != b)
            .count() as u64;
        assert!(changed <= stats.edge_pixels, "{name}");
    }
}

/// The edge test reads centres traced per tile (with a border), not the
/// neighbouring tiles' results: the tiles of a 3-part render are the
/// whole render's, bit for bit.
#[test]
fn a_part_integrates_the_same_edges() {
    let scene = shipped("ring", 40);
    let whole = run(&scene, &direct(1, Some(DirectEdges::default()))).0;
    let mut sum = vec![pathcuts::math::Rgb::ZERO; whole.pixels.len()];
    for i in 0..3 {
        let o = RenderOptions {
            part: Part::new(i, 3).unwrap(),
            ..direct(1, Some(DirectEdges::default()))
        };
        for (s, p) in sum.iter_mut().zip(&run(&scene, &o).0.pixels) {
            *s += *p;
        }
    }
    let differing = sum
        .iter()
        .zip(&whole.pixels)
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(differing, 0);
}

/// Under a budget, where the camera's passes render direct light alone
/// (the splat renders the caustics, the camera takes no specular bounce)
/// they keep the timed cost of `splat::DIRECT_PASSES` passes, which on a
/// 40 x 40 image is far below `splat::CAMERA_SHARE` of 1000 s; where they
/// gather caustics behind the camera's bounces they keep the whole share,
/// and so does a render without a budget.
#[test]
fn direct_light_alone_keeps_the_time_of_its_passes() {
    use pathcuts::render::caustics::{CausticSettings, TupleFinder};
    use pathcuts::render::gather::Gather;
    use pathcuts::render::schedule::Schedule;
    use pathcuts::render::splat::{self, SplatOptions};
    let scene = shipped("slab", 40);
    let world = World::new(&scene);
    let budget = Schedule::new(u32::MAX, Some(1000.0), None);
    let mut o = RenderOptions {
        splat: Some(SplatOptions::default()),
        caustics: Some(CausticSettings {
            chains: vec!["TT".parse().unwrap()],
            solve: pathcuts::solve::SolveOptions::default(),
            tuples: TupleFinder::Photons(pathcuts::tuples::PhotonOptions::default()),
        }),
        direct_edges: Some(DirectEdges::default()),
        ..RenderOptions::default()
    };
    o.path.max_depth = 0;
    let alone = Gather::new(&world, &o).camera_share(&budget);
    assert!(
        alone > 0.0 && alone < splat::CAMERA_SHARE,
        "direct light alone: {alone}"
    );
    let unbudgeted = Schedule::new(1, None, None);
    assert_eq!(
        Gather::new(&world, &o).camera_share(&unbudgeted),
        splat::CAMERA_SHARE
    );
    o.path.max_depth = 4;
    let gathering = Gather::new(&world, &o).camera_share(&budget);
    assert_eq!(gathering, splat::CAMERA_SHARE);
}

/// The reserve of direct light alone estimates one pass's error from two
/// probe passes of different patterns: on the shipped slab at 64 x 64
/// (every tile probed) the estimate agrees within 3x with the mean of the
/// two passes' relMSE against the 1024-sample pixel integral, measured on
/// renders of one and of two passes; and it asks for the passes that
/// bring that error to `splat::DIRECT_ERROR`.
#[test]
fn the_reserve_estimates_the_error_of_a_pass() {
    use pathcuts::render::gather::Gather;
    use pathcuts::render::splat::{self, SplatOptions};
    let scene = shipped("slab", 64);
    let world = World::new(&scene);
    let mut edged = RenderOptions {
        splat: Some(SplatOptions::default()),
        direct_edges: Some(DirectEdges::default()),
        ..RenderOptions::default()
    };
    edged.path.max_depth = 0;
    let r = Gather::new(&world, &edged).direct_reserve().unwrap();
    let mut reference = direct(1024, None);
    reference.path.max_depth = 0;
    let truth = run(&scene, &reference).0;
    let mut direct_only = RenderOptions {
        splat: None,
        caustics: None,
        ..edged.clone()
    };
    let first = run(&scene, &direct_only).0;
    direct_only.passes = 2;
    let both = run(&scene, &direct_only).0;
    let mut second = both.clone();
    for (s, (b, f)) in second
        .pixels
        .iter_mut()
        .zip(both.pixels.iter().zip(&first.pixels))
    {
        *s = *b * 2.0 + *f * -1.0;
    }
    let e0 = compare(&first, &truth, 1e-3).unwrap().relmse;
    let e1 = compare(&second, &truth, 1e-3).unwrap().relmse;
    let measured = 0.5 * (e0 + e1);
    println!(
        "estimated {:.3e}, measured {e0:.3e} / {e1:.3e}; {} passes of {:.2e} s",
        r.pass_error, r.passes, r.pass_seconds
    );
    assert!(
        r.pass_error < 3.0 * measured && measured < 3.0 * r.pass_error,
        "estimated {:e}, measured {measured:e}",
        r.pass_error
    );
    let wanted = (r.pass_error / splat::DIRECT_ERROR).ceil() as u32;
    assert_eq!(r.passes, wanted.max(splat::DIRECT_PASSES));
    assert!(r.pass_seconds > 0.0);
}

/// Under a budget (whose grid rays share an area light's samples and play
/// their specular trees by roulette) the edges of the slab's and pool's
/// refracted floor still integrate to the pixel integral: the error of one
/// sample per pixel against the 1024-sample integral falls at least
/// tenfold (on the slab 1.4e-3 against the whole tree's 5.5e-4: the
/// roulette's noise, which the passes average).
#[test]
fn edges_under_a_budget_integrate_to_the_pixel_integral() {
    for name in ["slab", "pool"] {
        let scene = shipped(name, 40);
        let (reference, _) = run(&scene, &direct(1024, None));
        let (one, _) = run(&scene, &direct(1, None));
        let budget = RenderOptions {
            seconds: Some(1e6),
            ..direct(1, Some(DirectEdges::default()))
        };
        let (edged, stats) = run(&scene, &budget);
        let e1 = compare(&one, &reference, 1e-3).unwrap().relmse;
        let e2 = compare(&edged, &reference, 1e-3).unwrap().relmse;
        println!(
            "{name}: relMSE 1 spp {e1:.3e}, edges under a budget {e2:.3e} ({} pixels)",
            stats.edge_pixels
        );
        assert!(stats.edge_pixels > 0, "{name}");
        assert!(e2 * 10.0 < e1, "{name}: {e2:e} vs {e1:e}");
    }
}

/// Under a budget a grid ray plays its specular tree by Russian roulette
/// (`camera_paths::radiance_rouletted`): over seeds its mean is the
/// tree's, ray by ray, through the pool's water and the slab's and ball's
/// glass (Fresnel branches at every interface), within five standard
/// errors (and 0.5% of the brightest ray's, for a branch too faint for
/// 4,000 draws to meet: one ray of the ball's meets its light 6 times in
/// 10,000), and over the image within four.
#[test]
fn the_rouletted_tree_keeps_the_trees_expectation() {
    use pathcuts::math::Pcg32;
    use pathcuts::render::camera_paths;
    for name in ["pool", "slab", "glass"] {
        let scene = shipped(name, 8);
        let world = World::new(&scene);
        let settings = RenderOptions::default().path;
        let shade = &mut |dp: &camera_paths::DiffusePoint| camera_paths::direct_light(&world, dp);
        let rays: Vec<_> = (0..64u32)
            .map(|i| scene.camera.ray((i % 8) as f64 + 0.5, (i / 8) as f64 + 0.5))
            .collect();
        let trees: Vec<f64> = rays
            .iter()
            .map(|ray| camera_paths::radiance(&world, ray, &settings, shade).luminance())
            .collect();
        let floor = 5e-3 * trees.iter().cloned().fold(0.0, f64::max);
        let (mut tree_sum, mut mean_sum, mut var_sum, mut branched) = (0.0, 0.0, 0.0, 0);
        for y in 0..8u32 {
            for x in 0..8u32 {
                let i = (y * 8 + x) as usize;
                let (ray, tree) = (&rays[i], trees[i]);
                let n = 4000;
                let (mut s, mut s2) = (0.0, 0.0);
                for k in 0..n {
                    let mut rng = Pcg32::new(u64::from(y * 8 + x), k);
                    let v =
                        camera_paths::radiance_rouletted(&world, ray, &settings, &mut rng, shade)
                            .luminance();
                    s += v;
                    s2 += v * v;
                }
                let mean = s / n as f64;
                let var = (s2 / n as f64 - mean * mean).max(0.0) / n as f64;
                branched += usize::from(var > 0.0);
                assert!(
                    (mean - tree).abs() <= 5.0 * var.sqrt() + floor,
                    "{name} ({x}, {y}): rouletted {mean} +- {} against the tree's {tree}",
                    var.sqrt()
                );
                tree_sum += tree;
                mean_sum += mean;
                var_sum += var;
            }
        }
        println!(
            "{name}: tree {tree_sum:.6}, rouletted {mean_sum:.6} +- {:.6} ({branched} rays played)",
            var_sum.sqrt()
        );
        assert!(branched > 0, "{name}: no ray met a faint branch");
        assert!(
            (mean_sum - tree_sum).abs() <= 4.0 * var_sum.sqrt(),
            "{name}"
        );
    }
}
