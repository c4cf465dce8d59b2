//! Seeded property tests of the bounding arithmetic in `pathcuts::interval`:
//! every bound encloses the `f64` value of the same formula at random points
//! of its inputs, and no variant of the admissibility checks ever cuts a
//! box that contains a real reflection or refraction.

use pathcuts::interval::{
    AVec3, Affine, IVec3, Interval, Ior, Region, SymbolBlock, Tir, Variant, Verdict, Vertex,
    admissible_vertex, ival, specialized,
};
use pathcuts::math::{Aabb, Vec3};
use pathcuts::scene::Interaction;

/// SplitMix64: a small seeded generator (no dependency, reproducible).
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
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
    /// A random box around `c` with half-extents up to `h` per axis.
    fn box_around(&mut self, c: Vec3, h: f64) -> Aabb {
        let lo = c - self.vec(0.1 * h, h);
        let hi = c + self.vec(0.1 * h, h);
        Aabb { min: lo, max: hi }
    }
    /// A random box, and a random point inside it.
    fn box_and_point(&mut self, scale: f64) -> (Aabb, Vec3) {
        let c = self.vec(-2.0, 2.0);
        let b = self.box_around(c, scale);
        let p = Vec3::new(
            self.range(b.min.x, b.max.x),
            self.range(b.min.y, b.max.y),
            self.range(b.min.z, b.max.z),
        );
        (b, p)
    }
}

const CASES: usize = 2000;

fn has(i: Interval, x: f64) -> bool {
    i.contains(x)
}

fn has_v(b: &IVec3, p: &Vec3) -> bool {
    b.contains(p)
}

fn reflect_pt(w: &Vec3, n: &Vec3) -> Vec3 {
    n * (2.0 * w.dot(n)) - w * n.dot(n)
}

fn refract_pt(w: &Vec3, n: &Vec3, eta: f64) -> Option<Vec3> {
    let (nn, wn) = (n.dot(n), w.dot(n));
    let d = w.dot(w) * nn * (eta * eta - 1.0) + wn * wn;
    (d >= 0.0).then(|| n * (wn - d.sqrt()) - w * nn)
}

#[test]
fn plain_and_specialized_ops_enclose_point_values() {
    let mut rng = Rng(1);
    for case in 0..CASES {
        let scale = [0.01, 0.3, 1.5][case % 3];
        let (ba, a) = rng.box_and_point(scale);
        let (bb, b) = rng.box_and_point(scale);
        let (ia, ib) = (IVec3::from_aabb(&ba), IVec3::from_aabb(&bb));
        let s = rng.range(-3.0, 3.0);
        assert!(has_v(&(ia + ib), &(a + b)));
        assert!(has_v(&(ia - ib), &(a - b)));
        assert!(has_v(&ia.scale_f(s), &(a * s)));
        assert!(has(ia.dot(&ib), a.dot(&b)));
        assert!(has_v(&ia.cross(&ib), &a.cross(&b)));
        assert!(has(ia.norm2(), a.dot(&a)));
        assert!(has(ia.norm(), a.norm()));
        assert!(has_v(&ia.normalize(), &a.normalize()), "case {case}");
        assert!(has_v(&ia.reflect(&ib), &reflect_pt(&a, &b)));
        assert!(has(specialized::sqr(ia.0[0]), a.x * a.x));
        assert!(has(specialized::norm2(&ia), a.dot(&a)));
        assert!(has(specialized::norm(&ia), a.norm()));
        assert!(
            has_v(&specialized::normalize(&ia), &a.normalize()),
            "case {case}"
        );
        assert!(has_v(&specialized::reflect(&ia, &ib), &reflect_pt(&a, &b)));
        for eta in [1.5, 1.0 / 1.5, 1.33] {
            let (pl, sp) = (ia.refract(&ib, eta), specialized::refract(&ia, &ib, eta));
            match refract_pt(&a, &b, eta) {
                Some(t) => {
                    assert!(has_v(&pl.dir, &t) && pl.tir != Tir::Certain, "case {case}");
                    assert!(has_v(&sp.dir, &t) && sp.tir != Tir::Certain, "case {case}");
                }
                None => {
                    assert!(pl.tir != Tir::Impossible && sp.tir != Tir::Impossible);
                }
            }
        }
        // Unit-direction boxes: boxes around two unit vectors.
        let (u, v) = (rng.dir(), rng.dir());
        let bu = IVec3::from_aabb(&rng.box_around(u, scale * 0.2));
        let bv = IVec3::from_aabb(&rng.box_around(v, scale * 0.2));
        assert!(has(specialized::unit_dot(&bu, &bv), u.dot(&v)));
    }
}

#[test]
fn affine_ops_enclose_point_values() {
    let mut rng = Rng(2);
    let blocks = [
        SymbolBlock::Prev,
        SymbolBlock::Position,
        SymbolBlock::Normal,
    ];
    for case in 0..CASES {
        let scale = [0.01, 0.3, 1.5][case % 3];
        let (ba, a) = rng.box_and_point(scale);
        let (bb, b) = rng.box_and_point(scale);
        let (fa, fb) = (
            AVec3::from_aabb(&ba, blocks[case % 3]),
            AVec3::from_aabb(&bb, SymbolBlock::Next),
        );
        let (x, y) = (fa.0[0], fb.0[1]);
        let (px, py) = (a.x, b.y);
        let r =
            |f: Affine, v: f64| assert!(f.to_interval().contains(v), "case {case}: {f:?} vs {v}");
        r(x.add(&y), px + py);
        r(x.sub(&y), px - py);
        r(x.sub(&x), 0.0);
        r(x.mul(&y), px * py);
        r(x.mul(&x), px * px);
        r(x.sqr(), px * px);
        r(x.scale(-1.7), px * -1.7);
        r(x.add_f(0.3), px + 0.3);
        if let Some(s) = x.sqr().add_f(0.01).sqrt() {
            r(s, (px * px + 0.01).sqrt());
        }
        if py >= 0.0 {
            r(y.sqrt().expect("y >= 0 somewhere"), py.sqrt());
        }
        if !x.to_interval().contains(0.0) {
            r(x.recip(), 1.0 / px);
        }
        if x.to_interval().inf() > 0.0 {
            r(x.rsqrt(), 1.0 / px.sqrt());
        }
        let v = |f: &AVec3, p: &Vec3| assert!(has_v(&f.to_ivec(), p), "case {case}");
        v(&fa.add(&fb), &(a + b));
        v(&fa.sub(&fb), &(a - b));
        v(&fa.cross(&fb), &a.cross(&b));
        r(fa.dot(&fb), a.dot(&b));
        r(fa.norm2(), a.dot(&a));
        v(&fa.normalize(), &a.normalize());
        v(&fa.reflect(&fb), &reflect_pt(&a, &b));
        for eta in [1.5, 1.0 / 1.5] {
            let (dir, tir) = fa.refract(&fb, eta);
            if let Some(t) = refract_pt(&a, &b, eta) {
                assert!(tir != Tir::Certain, "case {case}");
                v(&dir.expect("refracts"), &t);
            }
        }
    }
}

#[test]
fn specialized_normalize_is_strictly_tighter_on_a_typical_box() {
    let b = Aabb {
        min: Vec3::new(0.8, -0.3, 0.4),
        max: Vec3::new(1.2, 0.2, 0.9),
    };
    let (plain, tight) = (
        IVec3::from_aabb(&b).normalize(),
        specialized::normalize(&IVec3::from_aabb(&b)),
    );
    for k in 0..3 {
        assert!(tight.0[k].subset(plain.0[k]), "axis {k}");
    }
    assert!(
        tight.total_width() < 0.8 * plain.total_width(),
        "{tight:?} vs {plain:?}"
    );
    // The tight bound is attained: the corner (1.2, 0.2, 0.4) gives x_y / |x|.
    let c = Vec3::new(0.8, 0.2, 0.4).normalize();
    assert!((tight.0[1].sup() - c.y).abs() < 1e-12);
}

#[test]
fn affine_beats_plain_on_dependent_expressions() {
    let b = Aabb {
        min: Vec3::new(0.95, -0.05, 0.45),
        max: Vec3::new(1.05, 0.05, 0.55),
    };
    let (iv, av) = (
        IVec3::from_aabb(&b),
        AVec3::from_aabb(&b, SymbolBlock::Position),
    );
    // x - x: plain gives [-0.4, 0.4], affine gives (rounding-sized) 0.
    assert!((iv - iv).0[0].wid() > 0.19);
    assert!(av.sub(&av).0[0].to_interval().wid() < 1e-12);
    // |w| / |w| = 1: plain divides two independent intervals.
    let plain = iv.norm() / iv.norm();
    let aff = av
        .norm2()
        .sqrt()
        .expect("positive")
        .mul(&av.norm2().rsqrt());
    assert!(aff.to_interval().contains(1.0));
    assert!(
        aff.to_interval().wid() < 0.5 * plain.wid(),
        "{aff:?} vs {plain:?}"
    );
}

/// A real specular vertex: returns (a, x, n, b) with `n` the (not unit)
/// normal pointing outside, `a` and `b` the neighbours.
fn valid_config(rng: &mut Rng, kind: Interaction, ior: Ior) -> Option<(Vec3, Vec3, Vec3, Vec3)> {
    let x = rng.vec(-1.0, 1.0);
    let n_hat = rng.dir();
    let n = n_hat * rng.range(0.7, 1.3);
    let mut wi = rng.dir();
    let inside = kind == Interaction::Refract && rng.unit() < 0.5;
    let side = if inside { -1.0 } else { 1.0 };
    if wi.dot(&n_hat) * side < 0.05 {
        wi -= n_hat * (2.0 * wi.dot(&n_hat));
        if wi.dot(&n_hat) * side < 0.05 {
            return None;
        }
    }
    let wo = match kind {
        Interaction::Reflect => n_hat * (2.0 * wi.dot(&n_hat)) - wi,
        Interaction::Refract => {
            let (ei, eo) = if inside {
                (ior.inside, ior.outside)
            } else {
                (ior.outside, ior.inside)
            };
            let no = n_hat * side;
            let eta = eo / ei;
            let cos_i = wi.dot(&no);
            let s2 = (1.0 - cos_i * cos_i) / (eta * eta);
            if s2 >= 0.98 {
                return None;
            }
            -wi / eta + no * (cos_i / eta - (1.0 - s2).sqrt())
        }
    };
    let a = x + wi * rng.range(0.2, 3.0);
    let b = x + wo.normalize() * rng.range(0.2, 3.0);
    Some((a, x, n, b))
}

#[test]
fn no_variant_cuts_a_box_around_a_valid_specular_vertex() {
    let mut rng = Rng(3);
    let mut checked = 0;
    for case in 0..3000 {
        let kind = if case % 2 == 0 {
            Interaction::Reflect
        } else {
            Interaction::Refract
        };
        let ior = if case % 4 < 2 {
            Ior {
                outside: 1.0,
                inside: 1.5,
            }
        } else {
            Ior {
                outside: 1.33,
                inside: 1.0,
            }
        };
        let Some((a, x, n, b)) = valid_config(&mut rng, kind, ior) else {
            continue;
        };
        // Boxes of at least 1e-9: the points are built in f64 and so lie on a
        // valid path only up to rounding.
        let h = [1e-9, 1e-4, 0.01, 0.1, 0.5][case % 5];
        let bx = rng.box_around(x, h);
        let bn = rng.box_around(n, h);
        let pa = if case % 3 == 0 {
            Region::Point(a)
        } else {
            Region::Box(rng.box_around(a, h))
        };
        let pb = if case % 3 == 1 {
            Region::Point(b)
        } else {
            Region::Box(rng.box_around(b, h))
        };
        let q = Vertex {
            kind,
            ior,
            prev: &pa,
            x: &bx,
            n: &bn,
            next: &pb,
        };
        for v in Variant::ALL {
            for (name, verdict) in [
                ("sidedness", q.sidedness(v)),
                ("half vector", q.half_vector(v)),
                ("norm-free", q.norm_free(v)),
                ("all", admissible_vertex(v, kind, ior, &pa, &bx, &bn, &pb)),
            ] {
                assert_eq!(
                    verdict,
                    Verdict::Admissible,
                    "case {case} {v:?} {name}: {a:?} {x:?} {n:?} {b:?} h={h}"
                );
            }
        }
        checked += 1;
    }
    assert!(checked > 2000, "only {checked} valid configurations");
}

#[test]
fn clearly_invalid_configurations_are_cut() {
    // A mirror facing +z at the origin, light above, receiver at the mirror
    // direction rotated by 90 degrees: every variant cuts small boxes.
    let x = Aabb {
        min: Vec3::new(-0.01, -0.01, -0.001),
        max: Vec3::new(0.01, 0.01, 0.001),
    };
    let n = Aabb {
        min: Vec3::new(-0.01, -0.01, 0.99),
        max: Vec3::new(0.01, 0.01, 1.01),
    };
    let a = Region::Point(Vec3::new(-1.0, 0.0, 1.0));
    let good = Region::Point(Vec3::new(1.0, 0.0, 1.0));
    let bad = Region::Point(Vec3::new(0.0, 1.0, 1.0));
    let below = Region::Point(Vec3::new(1.0, 0.0, -1.0));
    let ior = Ior {
        outside: 1.0,
        inside: 1.5,
    };
    for v in Variant::ALL {
        let check = |b: &Region, k| admissible_vertex(v, k, ior, &a, &x, &n, b);
        assert_eq!(check(&good, Interaction::Reflect), Verdict::Admissible);
        assert!(check(&bad, Interaction::Reflect).is_cut(), "{v:?}");
        assert_eq!(
            check(&below, Interaction::Reflect),
            Verdict::Cut(pathcuts::interval::CutReason::Sidedness)
        );
        // Refraction into glass cannot exit straight on along the mirror direction.
        assert!(check(&good, Interaction::Refract).is_cut(), "{v:?}");
        assert!(check(&below, Interaction::Refract).is_cut(), "{v:?}");
    }
    // Leaving the dense side at a grazing angle: total internal reflection.
    let inside = Region::Point(Vec3::new(-1.0, 0.0, -0.2));
    let out = Region::Point(Vec3::new(1.0, 0.0, 0.2));
    let q = Vertex {
        kind: Interaction::Refract,
        ior,
        prev: &inside,
        x: &x,
        n: &n,
        next: &out,
    };
    assert_eq!(
        q.norm_free(Variant::Specialized),
        Verdict::Cut(pathcuts::interval::CutReason::Tir)
    );
    let _ = ival(0.0, 1.0);
}
