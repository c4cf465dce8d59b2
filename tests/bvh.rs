//! The bounding volume hierarchy against brute force, watertightness on
//! shared edges and vertices, the structural invariants, subsets and
//! determinism.

use pathcuts::bvh::{Bvh, Hit, MAX_LEAF_SIZE, intersect_triangle};
use pathcuts::math::{Ray, Vec3};
use pathcuts::scene::Triangle;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(7),
        failure_persistence: None,
        ..Config::default()
    }
}

fn tri(p: [Vec3; 3], n: [Vec3; 3]) -> Triangle {
    Triangle {
        p,
        n,
        material: 0,
        mesh: 0,
    }
}

/// The closest hit over all of `ids` by testing each triangle.
fn brute_closest(tris: &[Triangle], ids: &[u32], ray: &Ray) -> Option<Hit> {
    let mut best: Option<Hit> = None;
    for &id in ids {
        let p = &tris[id as usize].p;
        if let Some((t, u, v)) = intersect_triangle(ray, &p[0], &p[1], &p[2])
            && best.is_none_or(|b| t < b.t)
        {
            best = Some(Hit { t, tri: id, u, v });
        }
    }
    best
}

/// Checks the BVH's closest hit and occlusion of `ray` against brute force.
fn check_ray(bvh: &Bvh, tris: &[Triangle], ids: &[u32], ray: &Ray) {
    let want = brute_closest(tris, ids, ray);
    let got = bvh.intersect(tris, ray);
    match (got, want) {
        (None, None) => {}
        (Some(g), Some(w)) => {
            // Same distance; ties between triangles may pick either, but the
            // reported triangle must really be hit there.
            assert_eq!(g.t, w.t, "{ray:?}");
            assert!(ids.contains(&g.tri));
            let p = &tris[g.tri as usize].p;
            let (t, u, v) = intersect_triangle(ray, &p[0], &p[1], &p[2]).expect("hit");
            assert_eq!((t, u, v), (g.t, g.u, g.v));
        }
        (g, w) => panic!("bvh {g:?} vs brute force {w:?} for {ray:?}"),
    }
    assert_eq!(bvh.occluded(tris, ray), want.is_some(), "{ray:?}");
}

fn vec3(r: f64) -> impl Strategy<Value = Vec3> {
    (-r..r, -r..r, -r..r).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Directions with frequent zero (and negative zero) components.
fn dir() -> impl Strategy<Value = Vec3> {
    let c = || prop_oneof![1 => Just(0.0), 1 => Just(-0.0), 4 => -1.0..1.0f64];
    (c(), c(), c()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn ray() -> impl Strategy<Value = Ray> {
    let t_min = prop_oneof![2 => Just(0.0), 1 => 0.0..2.0f64];
    let t_max = prop_oneof![2 => Just(f64::INFINITY), 1 => 0.0..4.0f64];
    (vec3(2.0), dir(), t_min, t_max).prop_map(|(o, d, a, b)| Ray::segment(o, d, a, b))
}

/// A soup of `n`-ish small random triangles in `[-1, 1]^3` with random unit normals.
fn soup() -> impl Strategy<Value = Vec<Triangle>> {
    let one = (
        vec3(1.0),
        vec3(0.4),
        vec3(0.4),
        vec3(1.0),
        vec3(1.0),
        vec3(1.0),
    );
    prop::collection::vec(one, 0..160).prop_map(|v| {
        v.into_iter()
            .map(|(c, a, b, n0, n1, n2)| {
                let unit = |n: Vec3| n.try_normalize(1e-9).unwrap_or(Vec3::z());
                tri([c, c + a, c + b], [unit(n0), unit(n1), unit(n2)])
            })
            .collect()
    })
}

/// Triangles with vertices and rays with origins and directions on a coarse
/// lattice: rays in triangle planes, origins on box faces, zero components.
fn lattice() -> impl Strategy<Value = (Vec<Triangle>, Vec<Ray>)> {
    let k = || (-2i32..=2).prop_map(|i| i as f64 * 0.5);
    let p = move || (k(), k(), k()).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    let d = || (-2i32..=2).prop_map(|i| i as f64 * 0.5);
    let dv = move || (d(), d(), d()).prop_map(|(x, y, z)| Vec3::new(x, y, z));
    let tris = prop::collection::vec((p(), p(), p()), 1..60).prop_map(|v| {
        v.into_iter()
            .map(|(a, b, c)| tri([a, b, c], [Vec3::z(); 3]))
            .collect()
    });
    let rays = prop::collection::vec((p(), dv()).prop_map(|(o, d)| Ray::new(o, d)), 40);
    (tris, rays)
}

/// A heightfield `z = h(x, y)` over `[0, 1]^2` on an `n x n` grid (`n` a
/// power of two, so grid points are exact), two triangles per cell sharing
/// bitwise-identical vertices, with unit normals.
fn heightfield(n: usize) -> Vec<Triangle> {
    let h = |x: f64, y: f64| 0.2 * (7.0 * x).sin() * (5.0 * y).cos();
    let pt = |i: usize, j: usize| {
        let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
        Vec3::new(x, y, h(x, y))
    };
    let nrm = |i: usize, j: usize| {
        let (x, y) = (i as f64 / n as f64, j as f64 / n as f64);
        let dx = 1.4 * (7.0 * x).cos() * (5.0 * y).cos();
        let dy = -(7.0 * x).sin() * (5.0 * y).sin();
        Vec3::new(-dx, -dy, 1.0).normalize()
    };
    let mut out = Vec::with_capacity(2 * n * n);
    for i in 0..n {
        for j in 0..n {
            let c = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            for [a, b, d] in [[0, 1, 2], [0, 2, 3]] {
                let idx = [c[a], c[b], c[d]];
                out.push(tri(idx.map(|(i, j)| pt(i, j)), idx.map(|(i, j)| nrm(i, j))));
            }
        }
    }
    out
}

fn all_ids(tris: &[Triangle]) -> Vec<u32> {
    (0..tris.len() as u32).collect()
}

/// Checks layout, enclosure of positions and normals, and leaf sizes.
fn check_structure(bvh: &Bvh, tris: &[Triangle], ids: &[u32]) {
    let mut held = bvh.triangle_ids().to_vec();
    held.sort_unstable();
    let mut want = ids.to_vec();
    want.sort_unstable();
    assert_eq!(held, want);
    let normals = bvh.normal_bounds(tris);
    assert_eq!(normals.len(), bvh.nodes().len());
    let mut leaf_total = 0;
    for (i, node) in bvh.nodes().iter().enumerate() {
        let b = node.bounds();
        for &id in bvh.subtree_triangles(i) {
            let t = &tris[id as usize];
            assert!(t.p.iter().all(|p| b.contains(p)), "node {i} misses {id}");
            assert!(t.n.iter().all(|n| normals[i].contains(n)));
        }
        match bvh.children(i) {
            Some([l, r]) => {
                assert!(!node.is_leaf() && l == i + 1 && r > l);
                assert!(bvh.leaf_triangles(i).is_empty());
                let (sl, sr) = (bvh.subtree_triangles(l), bvh.subtree_triangles(r));
                assert_eq!(sl.len() + sr.len(), bvh.subtree_triangles(i).len());
                assert_eq!(normals[i], normals[l].union(&normals[r]));
            }
            None => {
                let leaf = bvh.leaf_triangles(i);
                assert!(node.is_leaf() && !leaf.is_empty() && leaf.len() <= MAX_LEAF_SIZE);
                assert_eq!(leaf, bvh.subtree_triangles(i));
                leaf_total += leaf.len();
            }
        }
    }
    assert_eq!(leaf_total, ids.len());
    let s = bvh.stats();
    assert_eq!(s.nodes, bvh.nodes().len());
    assert!(s.max_leaf_size <= MAX_LEAF_SIZE);
    if !ids.is_empty() {
        assert_eq!(s.nodes, 2 * s.leaves - 1);
        assert!(s.sah_cost >= 1.0);
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn soup_matches_brute_force(tris in soup(), rays in prop::collection::vec(ray(), 32)) {
        let bvh = Bvh::build(&tris);
        let ids = all_ids(&tris);
        check_structure(&bvh, &tris, &ids);
        for r in &rays {
            check_ray(&bvh, &tris, &ids, r);
        }
    }

    #[test]
    fn lattice_matches_brute_force((tris, rays) in lattice()) {
        let bvh = Bvh::build(&tris);
        let ids = all_ids(&tris);
        check_structure(&bvh, &tris, &ids);
        for r in &rays {
            check_ray(&bvh, &tris, &ids, r);
        }
    }

    #[test]
    fn subset_holds_only_its_ids(
        tris in soup(),
        pick in prop::collection::vec(0u32..200, 0..120),
        rays in prop::collection::vec(ray(), 16),
    ) {
        let bvh = Bvh::build_subset(&tris, &pick);
        let mut ids: Vec<u32> = pick.iter().copied().filter(|&i| (i as usize) < tris.len()).collect();
        ids.sort_unstable();
        ids.dedup();
        check_structure(&bvh, &tris, &ids);
        for r in &rays {
            check_ray(&bvh, &tris, &ids, r);
        }
    }
}

proptest! {
    #![proptest_config(config(64))]

    #[test]
    fn mesh_matches_brute_force(
        rays in prop::collection::vec((vec3(1.5), dir(), 0.0..1.0f64), 64),
    ) {
        let tris = heightfield(32);
        let bvh = Bvh::build(&tris);
        let ids = all_ids(&tris);
        for (o, d, t_min) in &rays {
            let o = o + Vec3::new(0.5, 0.5, 0.0);
            check_ray(&bvh, &tris, &ids, &Ray::new(o, *d));
            check_ray(&bvh, &tris, &ids, &Ray::segment(o, *d, *t_min, 1.0 + t_min));
        }
    }
}

#[test]
fn mesh_structure() {
    let tris = heightfield(64);
    let bvh = Bvh::build(&tris);
    check_structure(&bvh, &tris, &all_ids(&tris));
    assert!(bvh.stats().max_depth < 30, "{}", bvh.stats());
}

/// A ray exactly through the shared diagonal of a quad hits one of its two
/// triangles, whatever its direction.
#[test]
fn shared_edge_is_watertight() {
    let (a, b, c, d) = (
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(1.0, 0.0, 0.25),
        Vec3::new(1.0, 1.0, 0.5),
        Vec3::new(0.0, 1.0, 0.25),
    );
    let tris = [
        tri([a, b, c], [Vec3::z(); 3]),
        tri([a, c, d], [Vec3::z(); 3]),
    ];
    let bvh = Bvh::build(&tris);
    let mut hits = 0;
    for k in 1..64 {
        // Exact point on the diagonal a-c (dyadic coordinates).
        let s = k as f64 / 64.0;
        let p = Vec3::new(s, s, 0.5 * s);
        for d in [
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.25, -0.125, -1.0),
            Vec3::new(-0.5, 0.375, 1.0),
            Vec3::new(0.125, 0.125, -0.5),
        ] {
            let ray = Ray::new(p - d * 2.0, d);
            let hit = bvh
                .intersect(&tris, &ray)
                .expect("ray through the shared edge");
            assert!((hit.t - 2.0).abs() < 1e-12);
            assert!(bvh.occluded(&tris, &ray));
            hits += 1;
        }
    }
    assert_eq!(hits, 63 * 4);
}

/// Rays from below aimed at grid vertices and edge points of a heightfield
/// (and vertical rays exactly through them) never fall through.
#[test]
fn heightfield_has_no_cracks() {
    let n = 32;
    let tris = heightfield(n);
    let bvh = Bvh::build(&tris);
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut rnd = || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let g = n as f64;
    for _ in 0..20_000 {
        let (i, j) = (
            (4.0 + rnd() * (g - 8.0)).floor(),
            (4.0 + rnd() * (g - 8.0)).floor(),
        );
        // A vertex, a horizontal/vertical edge midpoint or a diagonal midpoint.
        let (di, dj) = [(0.0, 0.0), (0.5, 0.0), (0.0, 0.5), (0.5, 0.5)][(rnd() * 4.0) as usize];
        let (x, y) = ((i + di) / g, (j + dj) / g);
        let vertical = Ray::new(Vec3::new(x, y, -1.0), Vec3::new(0.0, 0.0, 1.0));
        assert!(bvh.intersect(&tris, &vertical).is_some(), "{vertical:?}");
        let target = Vec3::new(x, y, 0.0);
        let origin = target + Vec3::new(rnd() - 0.5, rnd() - 0.5, -1.0) * 0.5;
        let ray = Ray::new(origin, target - origin);
        // Where |z| <= 0.2 (the surface's range) the ray is within 0.1 of the
        // target in xy, hence over the domain: it must cross the surface.
        assert!(bvh.intersect(&tris, &ray).is_some(), "{ray:?}");
        assert!(bvh.occluded(&tris, &ray));
    }
}

/// Every ray from inside a closed cube (12 triangles) hits it, including rays
/// exactly through its corners and edges.
#[test]
fn closed_cube_has_no_cracks() {
    let v = |i: usize| Vec3::new((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
    let quads = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let mut tris = Vec::new();
    for q in quads {
        tris.push(tri([v(q[0]), v(q[1]), v(q[2])], [Vec3::z(); 3]));
        tris.push(tri([v(q[0]), v(q[2]), v(q[3])], [Vec3::z(); 3]));
    }
    let bvh = Bvh::build(&tris);
    let o = Vec3::new(0.5, 0.5, 0.5);
    for a in 0..=4 {
        for b in 0..=4 {
            for c in 0..=4 {
                let target = Vec3::new(a as f64, b as f64, c as f64) * 0.25;
                if target == o {
                    continue;
                }
                let ray = Ray::new(o, target - o);
                assert!(bvh.intersect(&tris, &ray).is_some(), "{ray:?}");
            }
        }
    }
}

#[test]
fn build_is_deterministic_across_thread_counts() {
    let tris = heightfield(96);
    let serial = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool")
        .install(|| Bvh::build(&tris));
    let parallel = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .expect("pool")
        .install(|| Bvh::build(&tris));
    assert!(tris.len() > 10_000);
    assert_eq!(serial, parallel);
    assert_eq!(serial, Bvh::build(&tris));
}

#[test]
fn non_finite_triangles_are_left_out() {
    let mut tris = heightfield(4);
    tris[3].p[1].x = f64::NAN;
    tris[5].p[0].z = f64::INFINITY;
    let bvh = Bvh::build(&tris);
    let ids: Vec<u32> = (0..tris.len() as u32)
        .filter(|&i| i != 3 && i != 5)
        .collect();
    check_structure(&bvh, &tris, &ids);
    let only_bad = Bvh::build_subset(&tris, &[3, 5]);
    assert!(only_bad.is_empty() && only_bad.root().is_none());
    let ray = Ray::new(Vec3::new(0.5, 0.5, -1.0), Vec3::z());
    assert!(only_bad.intersect(&tris, &ray).is_none());
    assert!(bvh.intersect(&tris, &ray).is_some());
}

#[test]
fn stats_display_is_one_line() {
    let tris = heightfield(16);
    let s = Bvh::build(&tris).stats();
    let line = s.to_string();
    assert!(!line.contains('\n'));
    assert!(line.contains(&format!("{} nodes", s.nodes)));
    assert!((s.mean_leaf_size * s.leaves as f64 - tris.len() as f64).abs() < 1e-9);
}
