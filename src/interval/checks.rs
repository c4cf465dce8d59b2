//! The three admissibility checks, written once over a bounding arithmetic
//! ([`Domain`]) and instantiated for plain intervals, specialised intervals
//! and affine forms.

use super::admissible::{CutReason, Ior, Region, Vertex};
use super::affine_vec::{AVec3, SymbolBlock};
use super::vec3::Tir;
use super::{IVec3, Interval, specialized};
use crate::math::{Aabb, Float};
use crate::scene::Interaction;

/// A bounding arithmetic on 3-vectors: what the checks need.
pub(crate) trait Domain {
    /// A bounded 3-vector.
    type V: Copy;
    /// A bounded scalar.
    type S: Copy;
    fn load_box(&self, b: &Aabb, block: SymbolBlock) -> Self::V;
    fn load(&self, r: &Region, block: SymbolBlock) -> Self::V;
    fn sub(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn add(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn scale_f(&self, a: &Self::V, s: Float) -> Self::V;
    fn dot(&self, a: &Self::V, b: &Self::V) -> Self::S;
    fn cross(&self, a: &Self::V, b: &Self::V) -> Self::V;
    fn normalize(&self, a: &Self::V) -> Self::V;
    fn reflect(&self, w: &Self::V, n: &Self::V) -> Self::V;
    fn refract(&self, w: &Self::V, n: &Self::V, eta: Float) -> (Option<Self::V>, Tir);
    fn range(&self, s: &Self::S) -> Interval;
    fn range_v(&self, v: &Self::V) -> IVec3;
}

/// Plain interval arithmetic ([`IVec3`]'s own operations).
pub(crate) struct Plain;
/// Specialised interval operations ([`specialized`]).
pub(crate) struct Special;
/// Affine arithmetic ([`AVec3`]) with one symbol block per input box.
pub(crate) struct Aff;

macro_rules! interval_common {
    () => {
        type V = IVec3;
        type S = Interval;
        fn load_box(&self, b: &Aabb, _: SymbolBlock) -> IVec3 {
            IVec3::from_aabb(b)
        }
        fn load(&self, r: &Region, _: SymbolBlock) -> IVec3 {
            match r {
                Region::Point(p) => IVec3::from_point(p),
                Region::Box(b) => IVec3::from_aabb(b),
            }
        }
        fn sub(&self, a: &IVec3, b: &IVec3) -> IVec3 {
            *a - *b
        }
        fn add(&self, a: &IVec3, b: &IVec3) -> IVec3 {
            *a + *b
        }
        fn scale_f(&self, a: &IVec3, s: Float) -> IVec3 {
            a.scale_f(s)
        }
        fn dot(&self, a: &IVec3, b: &IVec3) -> Interval {
            a.dot(b)
        }
        fn cross(&self, a: &IVec3, b: &IVec3) -> IVec3 {
            a.cross(b)
        }
        fn range(&self, s: &Interval) -> Interval {
            *s
        }
        fn range_v(&self, v: &IVec3) -> IVec3 {
            *v
        }
    };
}

impl Domain for Plain {
    interval_common!();
    fn normalize(&self, a: &IVec3) -> IVec3 {
        a.normalize()
    }
    fn reflect(&self, w: &IVec3, n: &IVec3) -> IVec3 {
        w.reflect(n)
    }
    fn refract(&self, w: &IVec3, n: &IVec3, eta: Float) -> (Option<IVec3>, Tir) {
        let r = w.refract(n, eta);
        ((r.tir != Tir::Certain).then_some(r.dir), r.tir)
    }
}

impl Domain for Special {
    interval_common!();
    fn normalize(&self, a: &IVec3) -> IVec3 {
        specialized::normalize(a)
    }
    fn reflect(&self, w: &IVec3, n: &IVec3) -> IVec3 {
        specialized::reflect(w, n)
    }
    fn refract(&self, w: &IVec3, n: &IVec3, eta: Float) -> (Option<IVec3>, Tir) {
        let r = specialized::refract(w, n, eta);
        ((r.tir != Tir::Certain).then_some(r.dir), r.tir)
    }
}

impl Domain for Aff {
    type V = AVec3;
    type S = super::Affine;
    fn load_box(&self, b: &Aabb, block: SymbolBlock) -> AVec3 {
        AVec3::from_aabb(b, block)
    }
    fn load(&self, r: &Region, block: SymbolBlock) -> AVec3 {
        match r {
            Region::Point(p) => AVec3::from_point(p),
            Region::Box(b) => AVec3::from_aabb(b, block),
        }
    }
    fn sub(&self, a: &AVec3, b: &AVec3) -> AVec3 {
        a.sub(b)
    }
    fn add(&self, a: &AVec3, b: &AVec3) -> AVec3 {
        a.add(b)
    }
    fn scale_f(&self, a: &AVec3, s: Float) -> AVec3 {
        a.scale_f(s)
    }
    fn dot(&self, a: &AVec3, b: &AVec3) -> super::Affine {
        a.dot(b)
    }
    fn cross(&self, a: &AVec3, b: &AVec3) -> AVec3 {
        a.cross(b)
    }
    fn normalize(&self, a: &AVec3) -> AVec3 {
        a.normalize()
    }
    fn reflect(&self, w: &AVec3, n: &AVec3) -> AVec3 {
        w.reflect(n)
    }
    fn refract(&self, w: &AVec3, n: &AVec3, eta: Float) -> (Option<AVec3>, Tir) {
        w.refract(n, eta)
    }
    fn range(&self, s: &super::Affine) -> Interval {
        s.to_interval()
    }
    fn range_v(&self, v: &AVec3) -> IVec3 {
        v.to_ivec()
    }
}

/// The loaded inputs of one vertex: `w_i = A - X`, `w_o = B - X`, `N`
/// (or boxes holding a positive multiple of each direction: every check
/// is positively homogeneous in `w_i` and in `w_o`).
pub(crate) struct Loaded<V> {
    wi: V,
    wo: V,
    n: V,
}

/// One vertex to check from its loaded inputs: the interaction, the
/// media and `w_i`, `w_o`, `N`.
pub(crate) struct Loaded2<'a, V> {
    kind: Interaction,
    ior: Ior,
    l: &'a Loaded<V>,
}

/// `check` on the inputs of vertex `q` loaded into the domain `d`.
#[inline]
fn on_vertex<D: Domain>(
    d: &D,
    q: &Vertex<'_>,
    check: impl FnOnce(&D, &Loaded2<'_, D::V>) -> Option<CutReason>,
) -> Option<CutReason> {
    let l = load(d, q);
    check(
        d,
        &Loaded2 {
            kind: q.kind,
            ior: q.ior,
            l: &l,
        },
    )
}

fn load<D: Domain>(d: &D, q: &Vertex<'_>) -> Loaded<D::V> {
    let x = d.load_box(q.x, SymbolBlock::Position);
    let a = d.load(q.prev, SymbolBlock::Prev);
    let b = d.load(q.next, SymbolBlock::Next);
    Loaded {
        wi: d.sub(&a, &x),
        wo: d.sub(&b, &x),
        n: d.load_box(q.n, SymbolBlock::Normal),
    }
}

/// Loads boxes of directions `w_i`, `w_o` (each holding a positive
/// multiple of every direction) and the normal box `N`.
fn load_directions<D: Domain>(d: &D, wi: &IVec3, n: &Aabb, wo: &IVec3) -> Loaded<D::V> {
    let aabb = |v: &IVec3| Aabb {
        min: crate::math::Vec3::new(v.0[0].inf(), v.0[1].inf(), v.0[2].inf()),
        max: crate::math::Vec3::new(v.0[0].sup(), v.0[1].sup(), v.0[2].sup()),
    };
    Loaded {
        wi: d.load_box(&aabb(wi), SymbolBlock::Prev),
        wo: d.load_box(&aabb(wo), SymbolBlock::Next),
        n: d.load_box(n, SymbolBlock::Normal),
    }
}

/// The side of the surface (relative to the normal box, which points
/// outside) that `w_i` may lie on, from the plain interval range of
/// `w_i . N`: `[outside possible, inside possible]`.
fn sides_of<D: Domain>(d: &D, l: &Loaded<D::V>) -> [bool; 2] {
    let s = d.range_v(&l.wi).dot(&d.range_v(&l.n));
    if s.is_empty() {
        return [false, false];
    }
    [s.sup() >= 0.0, s.inf() <= 0.0]
}

/// `(eta_i, eta_o)` for `w_i` outside (`side = 0`) or inside (`side = 1`).
fn etas(ior: Ior, side: usize) -> (Float, Float) {
    if side == 0 {
        (ior.outside, ior.inside)
    } else {
        (ior.inside, ior.outside)
    }
}

/// Sidedness: reflection needs `w_i . n > 0` and `w_o . n > 0`, refraction
/// `w_i . n` and `w_o . n` of opposite signs. Cuts only when a sign is
/// certain (a grazing `w . n = 0` is never cut).
pub(crate) fn sidedness<D: Domain>(d: &D, q: &Vertex<'_>) -> Option<CutReason> {
    on_vertex(d, q, sidedness_of)
}

/// [`sidedness`] on loaded inputs.
pub(crate) fn sidedness_of<D: Domain>(d: &D, q: &Loaded2<'_, D::V>) -> Option<CutReason> {
    let l = q.l;
    let si = d.range(&d.dot(&l.wi, &l.n));
    let so = d.range(&d.dot(&l.wo, &l.n));
    let neg = |s: Interval| s.is_empty() || s.sup() < 0.0;
    let pos = |s: Interval| s.is_empty() || s.inf() > 0.0;
    let cut = match q.kind {
        Interaction::Reflect => neg(si) || neg(so),
        Interaction::Refract => (pos(si) && pos(so)) || (neg(si) && neg(so)),
    };
    cut.then_some(CutReason::Sidedness)
}

/// The path-cuts half-vector cost `n/|n| - h/|h|` must contain 0, with
/// `h = w_i^ + w_o^` (reflection) or, for refraction,
/// `h = sign(eta_out - eta_in) (eta_i w_i^ + eta_o w_o^)`: by Snell's law
/// `eta_i w_i^ + eta_o w_o^ = (eta_i cos_i - eta_o cos_o) n'^` with `n'`
/// towards `w_i`, whose sign is that of `eta_i - eta_o`; in terms of the
/// outward normal both sides give the same orientation factor. Equal
/// indices put no constraint on `n` (never cut).
pub(crate) fn half_vector<D: Domain>(d: &D, q: &Vertex<'_>) -> Option<CutReason> {
    on_vertex(d, q, half_vector_of)
}

/// [`half_vector`] on loaded inputs.
pub(crate) fn half_vector_of<D: Domain>(d: &D, q: &Loaded2<'_, D::V>) -> Option<CutReason> {
    let l = q.l;
    let ui = d.normalize(&l.wi);
    let uo = d.normalize(&l.wo);
    let nh = d.range_v(&d.normalize(&l.n));
    let misses = |h: &D::V| !(nh - d.range_v(&d.normalize(h))).contains_zero();
    let cut = match q.kind {
        Interaction::Reflect => misses(&d.add(&ui, &uo)),
        Interaction::Refract => {
            let orient = q.ior.outside - q.ior.inside;
            if orient == 0.0 || orient.is_nan() {
                return None;
            }
            let sides = sides_of(d, l);
            if !sides.iter().any(|&s| s) {
                return None;
            }
            (0..2).filter(|&s| sides[s]).all(|s| {
                let (ei, eo) = etas(q.ior, s);
                let h = d.add(&d.scale_f(&ui, ei), &d.scale_f(&uo, eo));
                misses(&d.scale_f(&h, orient.signum()))
            })
        }
    };
    cut.then_some(CutReason::HalfVector)
}

/// The talk's normalization-free cost: `C = w_t x (B - X)` must contain 0
/// and `w_t . (B - X)` must be able to be positive (`w_t` points along the
/// outgoing ray), with `w_t` the normalization-free reflection or
/// refraction of `w_i`; refraction with certain TIR is cut as [`CutReason::Tir`].
pub(crate) fn norm_free<D: Domain>(d: &D, q: &Vertex<'_>) -> Option<CutReason> {
    on_vertex(d, q, norm_free_of)
}

/// [`norm_free`] on loaded inputs.
pub(crate) fn norm_free_of<D: Domain>(d: &D, q: &Loaded2<'_, D::V>) -> Option<CutReason> {
    let l = q.l;
    let misses = |w: &D::V| {
        let c = d.range_v(&d.cross(w, &l.wo));
        let along = d.range(&d.dot(w, &l.wo));
        !c.contains_zero() || along.is_empty() || along.sup() < 0.0
    };
    match q.kind {
        Interaction::Reflect => misses(&d.reflect(&l.wi, &l.n)).then_some(CutReason::NormFreeCost),
        Interaction::Refract => {
            let sides = sides_of(d, l);
            if !sides.iter().any(|&s| s) {
                return None;
            }
            let mut all_tir = true;
            for s in (0..2).filter(|&s| sides[s]) {
                let (ei, eo) = etas(q.ior, s);
                let n = if s == 0 { l.n } else { d.scale_f(&l.n, -1.0) };
                match d.refract(&l.wi, &n, eo / ei) {
                    (None, _) => {}
                    (Some(w), _) => {
                        all_tir = false;
                        if !misses(&w) {
                            return None;
                        }
                    }
                }
            }
            Some(if all_tir {
                CutReason::Tir
            } else {
                CutReason::NormFreeCost
            })
        }
    }
}

/// All three checks, cheapest first, on the boxes of directions `wi`, `wo`
/// and of normals `n` loaded into the domain `d` ([`load_directions`]);
/// the first cut.
pub(crate) fn all_of<D: Domain>(
    d: &D,
    kind: Interaction,
    ior: Ior,
    wi: &IVec3,
    n: &Aabb,
    wo: &IVec3,
) -> Option<CutReason> {
    let l = load_directions(d, wi, n, wo);
    let q = Loaded2 { kind, ior, l: &l };
    sidedness_of(d, &q)
        .or_else(|| norm_free_of(d, &q))
        .or_else(|| half_vector_of(d, &q))
}
