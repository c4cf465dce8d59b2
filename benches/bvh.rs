//! BVH build time and closest-hit throughput on a ~1M-triangle bumpy sphere:
//! coherent primary rays from a pinhole camera (1024 x 1024, in 16 x 16
//! tiles) and incoherent
//! rays (uniform origins in the mesh's box, uniform directions), each on one
//! thread and with rayon on all cores.
//!
//! `cargo bench --bench bvh -- --warm-up-time 1 --measurement-time 3`
//!
//! Fixed work for CPU-time measurements (see `fixed_work`):
//! `BVH_FIXED=coherent_1thread:4 perf stat -e task-clock target/release/deps/bvh-HASH --bench`

use std::hint::black_box;

use criterion::{Criterion, SamplingMode, Throughput, criterion_group, criterion_main};
use pathcuts::bvh::Bvh;
use pathcuts::math::{Ray, Vec3};
use pathcuts::scene::Triangle;
use rayon::prelude::*;

/// Latitude bands and longitude segments: `2 * LAT * LON - 2 * LON`
/// triangles (one per quad at the poles) = 1,046,528.
const LAT: usize = 512;
const LON: usize = 1024;
/// Image side of the primary rays.
const SIDE: usize = 1024;

/// The displaced sphere `r = 1 + 0.03 sin(24 theta) sin(24 phi)`.
fn bumpy_sphere() -> Vec<Triangle> {
    let point = |i: usize, j: usize| {
        let theta = std::f64::consts::PI * i as f64 / LAT as f64;
        let phi = 2.0 * std::f64::consts::PI * (j % LON) as f64 / LON as f64;
        let r = 1.0 + 0.03 * (24.0 * theta).sin() * (24.0 * phi).sin();
        let d = Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        (d * r, d)
    };
    let mut tris = Vec::with_capacity(2 * LAT * LON);
    let mut push = |c: [(usize, usize); 3]| {
        let v = c.map(|(i, j)| point(i, j));
        tris.push(Triangle {
            p: v.map(|x| x.0),
            n: v.map(|x| x.1),
            material: 0,
            mesh: 0,
        });
    };
    for i in 0..LAT {
        for j in 0..LON {
            let (a, b, c, d) = ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1));
            if i != 0 {
                push([a, b, d]);
            }
            if i != LAT - 1 {
                push([b, c, d]);
            }
        }
    }
    tris
}

/// Pinhole camera at `(0, 0, 3)` looking down `-z`, a 1024 x 1024 image
/// with a field of view of 2 atan(0.4) (the sphere fills ~70% of it); rays
/// in the order of 16 x 16 pixel tiles, as a tiled renderer traces them.
fn primary_rays() -> Vec<Ray> {
    const TILE: usize = 16;
    let o = Vec3::new(0.0, 0.0, 3.0);
    let s = 0.8 / SIDE as f64;
    let mut rays = Vec::with_capacity(SIDE * SIDE);
    for ty in (0..SIDE).step_by(TILE) {
        for tx in (0..SIDE).step_by(TILE) {
            for y in ty..ty + TILE {
                for x in tx..tx + TILE {
                    let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                    rays.push(Ray::new(o, Vec3::new(px * s - 0.4, 0.4 - py * s, -1.0)));
                }
            }
        }
    }
    rays
}

/// `n` rays with uniform origins in `[-1.03, 1.03]^3` and uniform unit
/// directions, from a seeded xorshift generator.
fn random_rays(n: usize) -> Vec<Ray> {
    let mut s = 0x9E37_79B9_7F4A_7C15u64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let o = Vec3::new(rnd(), rnd(), rnd()).map(|c| 2.06 * c - 1.03);
            let z = 2.0 * rnd() - 1.0;
            let phi = 2.0 * std::f64::consts::PI * rnd();
            let r = (1.0 - z * z).sqrt();
            Ray::new(o, Vec3::new(r * phi.cos(), r * phi.sin(), z))
        })
        .collect()
}

fn count_hits_serial(bvh: &Bvh, tris: &[Triangle], rays: &[Ray]) -> usize {
    rays.iter()
        .filter(|r| bvh.intersect(tris, r).is_some())
        .count()
}

fn count_hits_parallel(bvh: &Bvh, tris: &[Triangle], rays: &[Ray]) -> usize {
    rays.par_iter()
        .with_min_len(1024)
        .filter(|r| bvh.intersect(tris, r).is_some())
        .count()
}

/// `BVH_FIXED=CASE:PASSES` (e.g. `coherent_1thread:4`): instead of the
/// criterion runs, trace the rays of one case `PASSES` times and exit, so that
/// `perf stat -e task-clock` measures the CPU time of a fixed amount of work
/// (subtract a run with 0 passes for the scene and build); on a loaded
/// machine that is a fairer figure than wall-clock time.
fn fixed_work(bvh: &Bvh, tris: &[Triangle], primary: &[Ray], random: &[Ray], spec: &str) {
    let (case, passes) = spec.split_once(':').unwrap_or((spec, "1"));
    let passes: usize = passes.parse().unwrap_or(1);
    let rays = if case.starts_with("incoherent") {
        random
    } else {
        primary
    };
    let start = std::time::Instant::now();
    let mut hits = 0;
    for _ in 0..passes {
        hits += if case.ends_with("rayon") {
            count_hits_parallel(bvh, tris, rays)
        } else {
            count_hits_serial(bvh, tris, rays)
        };
    }
    let wall = start.elapsed().as_secs_f64();
    eprintln!(
        "fixed {case}: {passes} passes, {hits} hits, {wall:.3} s wall, {:.3} M rays/s wall",
        (passes * rays.len()) as f64 / wall.max(1e-9) / 1e6
    );
}

fn bench(c: &mut Criterion) {
    let tris = bumpy_sphere();
    let bvh = Bvh::build(&tris);
    let primary = primary_rays();
    let random = random_rays(SIDE * SIDE);
    eprintln!(
        "{} triangles, {} threads; {}",
        tris.len(),
        rayon::current_num_threads(),
        bvh.stats()
    );
    eprintln!(
        "hits: primary {} / {}, random {} / {}",
        count_hits_serial(&bvh, &tris, &primary),
        primary.len(),
        count_hits_serial(&bvh, &tris, &random),
        random.len()
    );

    if let Ok(spec) = std::env::var("BVH_FIXED") {
        fixed_work(&bvh, &tris, &primary, &random, &spec);
        return;
    }
    let mut g = c.benchmark_group("bvh_build");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    g.throughput(Throughput::Elements(tris.len() as u64));
    g.bench_function("build_1M", |b| b.iter(|| Bvh::build(black_box(&tris))));
    g.finish();

    let mut g = c.benchmark_group("bvh_closest_hit");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    for (name, rays) in [("coherent", &primary), ("incoherent", &random)] {
        g.throughput(Throughput::Elements(rays.len() as u64));
        g.bench_function(format!("{name}_1thread"), |b| {
            b.iter(|| count_hits_serial(&bvh, &tris, black_box(rays)))
        });
        g.bench_function(format!("{name}_rayon"), |b| {
            b.iter(|| count_hits_parallel(&bvh, &tris, black_box(rays)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
