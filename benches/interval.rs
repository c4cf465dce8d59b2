//! The admissibility checks on seeded "near miss" vertices: a real
//! reflection or refraction whose outgoing point is rotated off the
//! specular direction by 2 to 10 degrees, boxed with growing half-sizes.
//! Prints the fraction cut by each variant (higher is tighter: a near miss
//! holds no valid path when its boxes are small enough), then times one
//! check per variant with criterion.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pathcuts::interval::{Ior, Region, Variant, admissible_vertex};
use pathcuts::math::{Aabb, Vec3};
use pathcuts::scene::Interaction;

struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next_u64() >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn vec(&mut self, lo: f64, hi: f64) -> Vec3 {
        Vec3::new(self.range(lo, hi), self.range(lo, hi), self.range(lo, hi))
    }
    fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.vec(-1.0, 1.0);
            if v.norm() > 0.1 && v.norm() < 1.0 {
                return v.normalize();
            }
        }
    }
    fn box_around(&mut self, c: Vec3, h: f64) -> Aabb {
        Aabb {
            min: c - self.vec(0.5 * h, h),
            max: c + self.vec(0.5 * h, h),
        }
    }
}

/// One near-miss vertex: (kind, prev, x, n, next).
type Case = (Interaction, Region, Aabb, Aabb, Region);

const IOR: Ior = Ior {
    outside: 1.0,
    inside: 1.5,
};

fn near_miss(rng: &mut Rng, kind: Interaction, h: f64) -> Option<Case> {
    let x = rng.vec(-1.0, 1.0);
    let n = rng.dir();
    let mut wi = rng.dir();
    if wi.dot(&n) < 0.1 {
        wi -= n * (2.0 * wi.dot(&n));
    }
    if wi.dot(&n) < 0.1 {
        return None;
    }
    let wo = match kind {
        Interaction::Reflect => n * (2.0 * wi.dot(&n)) - wi,
        Interaction::Refract => {
            let eta = IOR.inside / IOR.outside;
            let c = wi.dot(&n);
            let s2 = (1.0 - c * c) / (eta * eta);
            -wi / eta + n * (c / eta - (1.0 - s2).sqrt())
        }
    };
    // Rotate w_o by 2..10 degrees about an axis perpendicular to it.
    let axis = wo.cross(&rng.dir()).normalize();
    let ang = rng.range(2.0, 10.0).to_radians();
    let wo = wo * ang.cos() + axis.cross(&wo) * ang.sin();
    let a = x + wi * rng.range(1.0, 3.0);
    let b = x + wo * rng.range(1.0, 3.0);
    Some((
        kind,
        Region::Point(a),
        rng.box_around(x, h),
        rng.box_around(n, h),
        Region::Box(rng.box_around(b, h)),
    ))
}

fn cases(seed: u64, h: f64, count: usize) -> Vec<Case> {
    let mut rng = Rng(seed);
    let mut out = Vec::new();
    while out.len() < count {
        let kind = if out.len() % 2 == 0 {
            Interaction::Reflect
        } else {
            Interaction::Refract
        };
        out.extend(near_miss(&mut rng, kind, h));
    }
    out
}

fn check(v: Variant, c: &Case) -> bool {
    admissible_vertex(v, c.0, IOR, &c.1, &c.2, &c.3, &c.4).is_cut()
}

fn fractions() {
    println!("fraction of near misses cut (1000 per size: 500 R, 500 T)");
    println!("half-size  plain  specialized  affine  combined");
    for h in [0.001, 0.01, 0.03, 0.1, 0.3] {
        let cs = cases(7, h, 1000);
        let f: Vec<f64> = Variant::ALL
            .iter()
            .map(|&v| cs.iter().filter(|c| check(v, c)).count() as f64 / cs.len() as f64)
            .collect();
        println!(
            "{h:<9}  {:.3}  {:.3}        {:.3}   {:.3}",
            f[0], f[1], f[2], f[3]
        );
    }
}

fn bench(c: &mut Criterion) {
    fractions();
    let cs = cases(11, 0.03, 64);
    let mut g = c.benchmark_group("admissible_vertex_x64");
    for v in Variant::ALL {
        g.bench_function(format!("{v:?}"), |b| {
            b.iter(|| cs.iter().filter(|c| check(black_box(v), c)).count())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
