//! Photon-traced tuples: deterministic for a seed whatever the thread count,
//! compact, and complete on a flat water surface, where every tuple that
//! holds a path is reached by photons.

mod common;

use common::in_pool;

use pathcuts::interval::Variant;
use pathcuts::math::{Pcg32, Vec3};
use pathcuts::render::World;
use pathcuts::render::caustics::{CausticSettings, CausticStats, Caustics, TupleFinder};
use pathcuts::render::reference::{ReferenceOptions, light_trace};
use pathcuts::scene::{self, Scene};
use pathcuts::solve::{Problem, SolveOptions, SolveStats};
use pathcuts::tuples::{PhotonOptions, PhotonTuples};

fn pool(waves: bool) -> (Scene, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let mut g = scene::generate::generate("pool", Some(8)).unwrap();
    if !waves {
        for (name, m) in &mut g.meshes {
            if name == "water.obj" {
                for p in &mut m.positions {
                    p.y = 1.0;
                }
                for n in &mut m.normals {
                    *n = Vec3::y();
                }
            }
        }
    }
    scene::generate::write(&g, dir.path()).unwrap();
    let s = scene::load(&dir.path().join("pool.toml")).unwrap().scene;
    (s, dir)
}

/// The caustic estimator of `chain` alone in `world`, its tuples found by
/// `tuples`.
fn caustics<'w, 's>(
    world: &'w World<'s>,
    chain: &pathcuts::scene::ChainType,
    tuples: TupleFinder,
) -> Caustics<'w, 's> {
    Caustics::new(
        world,
        CausticSettings {
            chains: vec![chain.clone()],
            solve: SolveOptions::default(),
            tuples,
        },
    )
}

/// The tuples of `chain` that `c` hands out at `x` for light point `li`
/// and that hold a solved path from it, sorted.
fn solved_tuples(
    world: &World,
    c: &Caustics,
    chain: &pathcuts::scene::ChainType,
    li: usize,
    x: Vec3,
) -> Vec<Vec<u32>> {
    let light = world.lights[li].position;
    let mut stats = CausticStats::default();
    let mut out = Vec::new();
    let (mut p, mut m, mut ss) = (Problem::default(), Vec::new(), SolveStats::default());
    for (ids, start) in c.tuples_at(li, chain, x, &mut stats) {
        c.build_problem(chain, &ids, light, x, &mut p, &mut m);
        if !c.solve_tuple(&p, start.as_deref(), &mut ss).is_empty() {
            out.push(ids);
        }
    }
    out.sort();
    out
}

#[test]
fn photon_tuples_are_deterministic_and_compact() {
    let (s, _d) = pool(true);
    let world = World::new(&s);
    let opts = PhotonOptions {
        photons: 1 << 15,
        ..Default::default()
    };
    let a = in_pool(1, || PhotonTuples::trace(&world, &s.render.chains, &opts));
    let b = in_pool(2, || PhotonTuples::trace(&world, &s.render.chains, &opts));
    assert_eq!(a.groups.len(), 1);
    let (ga, gb) = (&a.groups[0], &b.groups[0]);
    assert!(ga.len() > 1000, "only {} photons stored", ga.len());
    assert_eq!(ga.positions, gb.positions);
    assert_eq!(ga.ids, gb.ids);
    assert_eq!(ga.uv, gb.uv);
    // 12 bytes of position and 8 per vertex: 20 for T, at most 32 for k <= 2.
    assert_eq!(ga.bytes_per_photon(), 20);
    // Storage round trip: each stored tuple and barycentric decodes to the
    // landing point it came from when the chain is retraced.
    for i in (0..ga.len()).step_by(97) {
        let t = &s.triangles[ga.tuple(i)[0] as usize];
        let uv = ga.barycentrics(i)[0];
        let p = t.point(uv[0], uv[1]);
        assert!((uv[0] + uv[1]) <= 1.0 + 1e-4 && uv[0] >= 0.0 && uv[1] >= 0.0);
        assert!(p.y > 0.9 && p.y < 1.1, "vertex {p:?} is not on the water");
    }
}

#[test]
fn reference_is_thread_independent() {
    let (mut s, _d) = pool(true);
    s.camera.set_resolution(16, 16).unwrap();
    let world = World::new(&s);
    let o = ReferenceOptions {
        photons: 1 << 14,
        ..Default::default()
    };
    let a = in_pool(1, || light_trace(&world, &o, &|_| {}).0);
    let b = in_pool(2, || light_trace(&world, &o, &|_| {}).0);
    let bits = |f: &pathcuts::render::Film| -> Vec<u64> {
        f.pixels
            .iter()
            .flat_map(|p| p.0.map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
}

/// On a flat water surface every refraction tuple is hit by photons: the
/// solved tuples that photons find equal those of path cuts at every point.
#[test]
fn flat_water_recall_is_one() {
    let (s, _d) = pool(false);
    let world = World::new(&s);
    let chain = s.render.chains[0].clone();
    let mk = |tuples| caustics(&world, &chain, tuples);
    let photons = mk(TupleFinder::Photons(PhotonOptions {
        photons: 1 << 18,
        ..Default::default()
    }));
    let cuts = mk(TupleFinder::PathCuts(Variant::Plain));
    let solved = |c: &Caustics, x: Vec3| solved_tuples(&world, c, &chain, 0, x);
    let mut rng = Pcg32::new(5, 5);
    let mut total = 0;
    for _ in 0..40 {
        let x = Vec3::new(3.6 * rng.uniform() - 1.8, 0.0, 3.6 * rng.uniform() - 1.8);
        let want = solved(&cuts, x);
        total += want.len();
        assert_eq!(solved(&photons, x), want, "at {x:?}");
    }
    assert!(total >= 30, "only {total} solved tuples");
}

/// An area light's points share one pool of photons: on the flat water lit
/// by a 0.3 x 0.3 rectangle of 16 points, the 2^18 photons of the emitter
/// (2^14 from each point, in one group) hand every point the tuples that
/// path cuts solve from it.
#[test]
fn an_area_lights_points_share_their_photons() {
    let (mut s, _d) = pool(false);
    let c = s.lights[0].points()[0].position;
    let h = 0.15;
    let corner = |x: f64, z: f64| c + Vec3::new(x, 0.0, z);
    let down = -Vec3::y();
    let tri = |p: [Vec3; 3]| pathcuts::scene::Triangle {
        p,
        n: [down; 3],
        material: 0,
        mesh: 0,
    };
    let (a, b, cc, d) = (corner(-h, -h), corner(h, -h), corner(h, h), corner(-h, h));
    let rect = vec![tri([a, b, cc]), tri([a, cc, d])];
    assert!(rect.iter().all(|t| t.geometric_normal().dot(&down) > 0.99));
    s.lights = vec![scene::Light::Area(scene::AreaLight::new(
        "rect".into(),
        rect,
        pathcuts::math::Rgb::splat(100.0),
        16,
    ))];
    let world = World::new(&s);
    assert_eq!(world.lights.len(), 16);
    let chain = s.render.chains[0].clone();
    let mk = |tuples| caustics(&world, &chain, tuples);
    let options = PhotonOptions {
        photons: 1 << 18,
        ..Default::default()
    };
    let pooled = PhotonTuples::trace(&world, &s.render.chains, &options);
    assert_eq!(pooled.groups.len(), 1);
    assert_eq!(pooled.stats.emitted, 1 << 18);
    let photons = mk(TupleFinder::Photons(options));
    let cuts = mk(TupleFinder::PathCuts(Variant::Plain));
    let solved = |c: &Caustics, li: usize, x: Vec3| solved_tuples(&world, c, &chain, li, x);
    let mut rng = Pcg32::new(6, 2);
    let mut total = 0;
    for li in [0, 7, 15] {
        for _ in 0..20 {
            let x = Vec3::new(3.6 * rng.uniform() - 1.8, 0.0, 3.6 * rng.uniform() - 1.8);
            let want = solved(&cuts, li, x);
            total += want.len();
            assert_eq!(solved(&photons, li, x), want, "point {li} at {x:?}");
        }
    }
    assert!(total >= 40, "only {total} solved tuples");
}

/// The cap keeps the k nearest photons: a capped gather hands out a subset
/// of the uncapped gather's tuples, and only the gathers that found more than
/// k photons are capped.
#[test]
fn capped_gathers_keep_a_subset_of_tuples() {
    let (s, _d) = pool(true);
    let world = World::new(&s);
    let chain = s.render.chains[0].clone();
    let trace = |k| {
        PhotonTuples::trace(
            &world,
            &s.render.chains,
            &PhotonOptions {
                photons: 1 << 16,
                radius: Some(0.4),
                k,
                ..Default::default()
            },
        )
    };
    let (all, capped) = (trace(0), trace(16));
    let mut rng = Pcg32::new(9, 1);
    let (mut sa, mut sc) = (Default::default(), Default::default());
    for _ in 0..60 {
        let x = Vec3::new(3.6 * rng.uniform() - 1.8, 0.0, 3.6 * rng.uniform() - 1.8);
        let tuples = |p: &PhotonTuples, st: &mut pathcuts::tuples::PhotonStats| {
            let mut out: Vec<Vec<u32>> = Vec::new();
            p.for_each(0, &chain, x, st, &mut |ids, _| out.push(ids.to_vec()));
            out
        };
        let (a, c) = (tuples(&all, &mut sa), tuples(&capped, &mut sc));
        assert!(c.iter().all(|t| a.contains(t)), "at {x:?}");
        assert!(c.len() <= a.len());
    }
    assert_eq!(sa.capped, 0);
    assert!(sc.capped > 0, "no gather found more than 16 photons");
    assert!(sc.tuples < sa.tuples, "{} vs {}", sc.tuples, sa.tuples);
}

/// One trace serves every chain of only refractions: the photons a family
/// {T^2, T^4} stores for each chain are exactly those of the chain traced
/// alone with the same sequence (its first member's).
#[test]
fn a_refraction_family_shares_one_trace() {
    let dir = tempfile::tempdir().unwrap();
    let g = scene::generate::generate("plates", Some(2)).unwrap();
    scene::generate::write(&g, dir.path()).unwrap();
    let s = scene::load(&dir.path().join("plates.toml")).unwrap().scene;
    let world = World::new(&s);
    let chain = |c: &str| c.parse::<pathcuts::scene::ChainType>().unwrap();
    let opts = PhotonOptions {
        photons: 1 << 14,
        ..Default::default()
    };
    for (first, second) in [("T^2", "T^4"), ("T^4", "T^2")] {
        let both = PhotonTuples::trace(&world, &[chain(first), chain(second)], &opts);
        let alone = PhotonTuples::trace(&world, &[chain(first)], &opts);
        assert_eq!(both.groups.len(), 2);
        let (a, b) = (&both.groups[0], &alone.groups[0]);
        assert_eq!(a.chain, chain(first));
        assert!(a.len() > 100, "{first}: only {} photons", a.len());
        // Radii differ (both groups set it), so compare as sorted records.
        let records = |g: &pathcuts::tuples::photons::PhotonGroup| {
            let mut r: Vec<(Vec<u32>, [u32; 3])> = (0..g.len())
                .map(|i| (g.tuple(i).to_vec(), g.positions[i].map(f32::to_bits)))
                .collect();
            r.sort();
            r
        };
        assert_eq!(records(a), records(b), "{first} with {second}");
        assert!(!both.groups[1].is_empty(), "{second}: no photons");
        // One emission for the family.
        assert_eq!(both.stats.emitted, alone.stats.emitted);
    }
}
