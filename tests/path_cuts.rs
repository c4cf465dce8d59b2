//! Path cuts never lose a tuple that holds a solution: on small meshes,
//! brute force over all triangle tuples with the solver's seed grid is the
//! oracle, and every tuple in which it finds an accepted solution is
//! admitted by every variant (recall 1.0). False positives are printed.

use std::collections::BTreeSet;

use pathcuts::interval::Variant;
use pathcuts::math::{Pcg32, Vec3};
use pathcuts::render::World;
use pathcuts::render::caustics::{CausticSettings, CausticStats, Caustics, TupleFinder};
use pathcuts::scene::{self, ChainType, Scene};
use pathcuts::solve::{Problem, SolveOptions, SolveStats};

fn coarse(name: &str, res: u32) -> (Scene, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let g = scene::generate::generate(name, Some(res)).unwrap();
    scene::generate::write(&g, dir.path()).unwrap();
    let s = scene::load(&dir.path().join(format!("{name}.toml")))
        .unwrap()
        .scene;
    (s, dir)
}

fn finder<'w, 's>(
    world: &'w World<'s>,
    chain: &ChainType,
    tuples: TupleFinder,
) -> Caustics<'w, 's> {
    let settings = CausticSettings {
        chains: vec![chain.clone()],
        solve: SolveOptions {
            seed_grid: 3,
            ..SolveOptions::default()
        },
        tuples,
    };
    Caustics::new(world, settings)
}

fn solved_and_admitted(
    c: &Caustics,
    chain: &ChainType,
    light: Vec3,
    x: Vec3,
) -> (BTreeSet<Vec<u32>>, BTreeSet<Vec<u32>>) {
    let mut stats = CausticStats::default();
    let mut admitted = BTreeSet::new();
    let mut solved = BTreeSet::new();
    let mut problem = Problem::default();
    let mut materials = Vec::new();
    let mut ss = SolveStats::default();
    for (ids, start) in c.tuples_at(0, chain, x, &mut stats) {
        c.build_problem(chain, &ids, light, x, &mut problem, &mut materials);
        if !c
            .solve_tuple(&problem, start.as_deref(), &mut ss)
            .is_empty()
        {
            solved.insert(ids.clone());
        }
        admitted.insert(ids);
    }
    (solved, admitted)
}

fn check_recall(name: &str, res: u32, points: usize) {
    let (scene, _dir) = coarse(name, res);
    let world = World::new(&scene);
    let chain = scene.render.chains[0].clone();
    let light = scene.lights[0].points()[0].position;
    let brute = finder(&world, &chain, TupleFinder::Brute);
    let variants: Vec<(Variant, Caustics)> = Variant::ALL
        .iter()
        .map(|&v| (v, finder(&world, &chain, TupleFinder::PathCuts(v))))
        .collect();
    // Shading points: seeded random points on the floor (y = 0) within 2 units.
    let mut rng = Pcg32::new(99, name.len() as u64);
    let mut total_solved = 0;
    let mut admitted_per_variant = vec![0usize; variants.len()];
    let mut brute_admitted = 0;
    for _ in 0..points {
        let x = Vec3::new(4.0 * rng.uniform() - 2.0, 0.0, 4.0 * rng.uniform() - 2.0);
        let (truth, all) = solved_and_admitted(&brute, &chain, light, x);
        brute_admitted += all.len();
        total_solved += truth.len();
        for (vi, (v, c)) in variants.iter().enumerate() {
            let (_, admitted) = solved_and_admitted(c, &chain, light, x);
            admitted_per_variant[vi] += admitted.len();
            for t in &truth {
                assert!(
                    admitted.contains(t),
                    "{name}: {v:?} cut tuple {t:?} that has a solution at {x:?}"
                );
            }
        }
    }
    eprintln!(
        "{name} ({chain}): {total_solved} solved tuples over {points} points; admitted: brute {brute_admitted}, {}",
        variants
            .iter()
            .zip(&admitted_per_variant)
            .map(|((v, _), n)| format!("{v:?} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    assert!(
        total_solved > 0,
        "{name}: no solution found at all: the test is vacuous"
    );
}

#[test]
fn recall_slab_tt() {
    check_recall("slab", 3, 12);
}

#[test]
fn recall_pool_t() {
    check_recall("pool", 6, 24);
}

#[test]
fn recall_ring_r() {
    check_recall("ring", 16, 24);
}

#[test]
fn recall_sphere_tt() {
    check_recall("sphere", 8, 12);
}

/// Per-tile traversal (one traversal to the box of a tile's points, then a
/// re-test per point) finds, at every point of the tile, every tuple that
/// point's own traversal admits (the interval variants, whose bounds are
/// inclusion-monotone) and every tuple with a solution (every variant).
fn check_tile(name: &str, res: u32, tiles: usize) {
    let (scene, _dir) = coarse(name, res);
    let world = World::new(&scene);
    let chain = scene.render.chains[0].clone();
    let light = scene.lights[0].points()[0].position;
    let mut rng = Pcg32::new(5, name.len() as u64);
    let mut solved_total = 0;
    for v in Variant::ALL {
        let c = finder(&world, &chain, TupleFinder::PathCuts(v));
        for _ in 0..tiles {
            // A tile: 3 x 3 points on the floor within 0.3 units.
            let (cx, cz) = (3.0 * rng.uniform() - 1.5, 3.0 * rng.uniform() - 1.5);
            let points: Vec<Vec3> = (0..9)
                .map(|i| Vec3::new(cx + 0.15 * (i % 3) as f64, 0.0, cz + 0.15 * (i / 3) as f64))
                .collect();
            let mut stats = CausticStats::default();
            let tile = c
                .tile_tuples(0, &chain, &points, &mut stats)
                .expect("path cuts make tiles");
            for &x in &points {
                let in_tile: BTreeSet<Vec<u32>> = c
                    .tuples_in_tile(&tile, x, &mut stats)
                    .into_iter()
                    .map(|(ids, _)| ids)
                    .collect();
                let (solved, admitted) = solved_and_admitted(&c, &chain, light, x);
                solved_total += solved.len();
                for t in &solved {
                    assert!(
                        in_tile.contains(t),
                        "{name} {v:?}: tile lost solved {t:?} at {x:?}"
                    );
                }
                if matches!(v, Variant::Plain | Variant::Specialized | Variant::Refined) {
                    for t in &admitted {
                        assert!(
                            in_tile.contains(t),
                            "{name} {v:?}: tile lost {t:?} at {x:?}"
                        );
                    }
                }
            }
        }
    }
    assert!(solved_total > 0, "{name}: no solution in any tile: vacuous");
}

#[test]
fn tile_superset_slab_tt() {
    check_tile("slab", 3, 3);
}

#[test]
fn tile_superset_ring_r() {
    check_tile("ring", 16, 3);
}

/// The renderer's per-tile path cuts (one traversal per tile, light and
/// chain) give the image brute force gives: every tuple with a solution
/// survives the tile's traversal and each pixel's re-test.
#[test]
fn per_tile_render_matches_brute_force() {
    use pathcuts::render::caustics::{CausticSettings, TupleFinder};
    use pathcuts::render::{self, RenderOptions, World};
    let dir = tempfile::tempdir().unwrap();
    let g = pathcuts::scene::generate::generate("slab", Some(4)).unwrap();
    pathcuts::scene::generate::write(&g, dir.path()).unwrap();
    let mut s = pathcuts::scene::load(&dir.path().join("slab.toml"))
        .unwrap()
        .scene;
    s.camera.set_resolution(16, 16).unwrap();
    let world = World::new(&s);
    let image = |tuples| {
        let options = RenderOptions {
            tile: 8,
            caustics: Some(CausticSettings {
                chains: s.render.chains.clone(),
                solve: pathcuts::solve::SolveOptions::default(),
                tuples,
            }),
            direct_light: false,
            ..RenderOptions::default()
        };
        render::render(&world, &options, &|_| {})
    };
    let (tiled, ts) = image(TupleFinder::PathCuts(pathcuts::interval::Variant::Plain));
    let (brute, bs) = image(TupleFinder::Brute);
    assert!(ts.caustics.accepted > 20, "too few paths to judge");
    assert!(
        ts.caustics.path_cuts.retested > 0,
        "the tiles were not shared"
    );
    assert_eq!(ts.caustics.accepted, bs.caustics.accepted);
    for (a, b) in tiled.pixels.iter().zip(&brute.pixels) {
        for c in 0..3 {
            assert!(
                (a.0[c] - b.0[c]).abs() <= 1e-9 * b.0[c].abs().max(1e-12),
                "{a:?} vs {b:?}"
            );
        }
    }
}

/// The critical cone of refraction matters on the slab's wavy top (pairs
/// of top triangles, whose directions between them are nearly tangent):
/// it cuts tuples in the specialised, combined and refined variants, and
/// recall against brute force stays 1.0 on a finer slab.
#[test]
fn critical_cone_cuts_slab_tt() {
    check_recall("slab", 6, 6);
    let (scene, _dir) = coarse("slab", 6);
    let world = World::new(&scene);
    let chain = scene.render.chains[0].clone();
    let mut rng = Pcg32::new(17, 6);
    for v in [Variant::Specialized, Variant::Combined, Variant::Refined] {
        let c = finder(&world, &chain, TupleFinder::PathCuts(v));
        let mut stats = CausticStats::default();
        for _ in 0..4 {
            let x = Vec3::new(2.0 * rng.uniform() - 1.0, 0.0, 2.0 * rng.uniform() - 1.0);
            c.tuples_at(0, &chain, x, &mut stats);
        }
        let pc = &stats.path_cuts;
        assert!(
            pc.cut_critical > 0,
            "{v:?}: the critical cone cut nothing ({pc:?})"
        );
    }
    let c = finder(&world, &chain, TupleFinder::PathCuts(Variant::Plain));
    let mut stats = CausticStats::default();
    c.tuples_at(0, &chain, Vec3::new(0.1, 0.0, 0.2), &mut stats);
    assert_eq!(
        stats.path_cuts.cut_critical, 0,
        "plain uses no critical cone"
    );
}

/// The medium check (`SpecularHierarchy::closed_media`): on a closed slab
/// with the light outside, the path arrives at the second refraction from
/// inside and leaves towards the floor outside, so pairs of two top (or two
/// bottom) nodes are cut at the roots. The admitted tuples are the same
/// with it and without it, and it visits at least 3x fewer node tuples. It
/// is off where a dielectric mesh is open (the plates' sheets, the pool's
/// water) or a light is inside one.
#[test]
fn medium_check_cuts_without_losing_tuples() {
    use pathcuts::interval::Region;
    use pathcuts::tuples::hierarchy::{SpecularHierarchy, media_are_closed};
    use pathcuts::tuples::path_cuts::{PathCutStats, PathCuts};
    let (scene, _dir) = coarse("slab", 12);
    let chain = scene.render.chains[0].clone();
    let light = scene.lights[0].points()[0].position;
    let on = SpecularHierarchy::build(&scene);
    assert!(on.closed_media, "the slab is closed");
    let mut off = SpecularHierarchy::build(&scene);
    off.closed_media = false;
    let mut rng = Pcg32::new(5, 12);
    let (mut visited_on, mut visited_off) = (0, 0);
    for _ in 0..4 {
        let x = Vec3::new(2.0 * rng.uniform() - 1.0, 0.0, 2.0 * rng.uniform() - 1.0);
        let found = |h: &SpecularHierarchy, visited: &mut u64| {
            let pc = PathCuts::new(h, &scene.triangles, Variant::Specialized);
            let mut stats = PathCutStats::default();
            let mut tuples = BTreeSet::new();
            pc.for_each(&chain, light, &Region::Point(x), &mut stats, &mut |t| {
                tuples.insert(t.to_vec());
            });
            *visited += stats.nodes_visited;
            tuples
        };
        assert_eq!(found(&on, &mut visited_on), found(&off, &mut visited_off));
    }
    eprintln!("slab TT: {visited_on} node tuples with the medium check, {visited_off} without");
    assert!(
        3 * visited_on < visited_off,
        "{visited_on} vs {visited_off}"
    );
    let (plates, _d) = coarse("plates", 1);
    assert!(!media_are_closed(&plates), "the plates are open sheets");
    let (pool, _d) = coarse("pool", 6);
    assert!(
        !media_are_closed(&pool),
        "the pool's water is an open sheet"
    );
    let (mut sphere, _d) = coarse("sphere", 16);
    assert!(media_are_closed(&sphere), "the sphere is closed");
    let centre = sphere
        .triangles
        .iter()
        .filter(|t| sphere.materials[t.material as usize].is_specular())
        .fold(pathcuts::math::Aabb::EMPTY, |b, t| b.union(&t.bounds()))
        .center();
    let outside = sphere.lights[0].points()[0].position;
    sphere.lights[0].as_point_mut().unwrap().position = centre;
    assert!(!media_are_closed(&sphere), "a light inside the sphere");
    // A sphere turned inside out (every winding reversed): its normals
    // point in, and the check would cut every path.
    sphere.lights[0].as_point_mut().unwrap().position = outside;
    for t in sphere.triangles.iter_mut() {
        t.p.swap(1, 2);
        t.n.swap(1, 2);
    }
    assert!(!media_are_closed(&sphere), "a sphere with inward normals");
}
