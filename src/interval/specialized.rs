//! Interval operations specialised to their formula, tighter than the
//! composition of plain operations in [`super::vec3`] (the talk: "specialize
//! some functions of interval arithmetic: square, normalize, reflection").
//!
//! Interval arithmetic is exact (up to rounding) for an expression in which
//! every variable appears once; each loss comes from a variable that appears
//! twice and is treated as two independent ones. Every function here either
//! finds the exact range by an argument about where the extremes lie, or
//! rewrites the formula so that fewer variables repeat, and where two
//! rigorous forms exist it returns their intersection (the intersection of
//! two enclosures is an enclosure).

use super::vec3::{Refracted, refracted_from};
use super::{IVec3, Interval, ival, point};
use crate::math::Float;

/// `x^2` with the knowledge that it is one variable squared: the exact range
/// `[min x^2, max x^2]`, which is `[0, max(lo^2, hi^2)]` when `x` straddles
/// 0. The plain product `x * x` treats the two factors as independent and
/// gives `[lo hi, max(lo^2, hi^2)]`, negative for a straddling `x`.
pub fn sqr(x: Interval) -> Interval {
    x.sqr()
}

/// `v . v` as the sum of the three [`sqr`]: exact, since the three
/// components are independent variables each appearing once.
pub fn norm2(v: &IVec3) -> Interval {
    sqr(v.0[0]) + sqr(v.0[1]) + sqr(v.0[2])
}

/// `|v|` as `sqrt` of [`norm2`] (exact up to rounding; `sqrt` is monotone).
pub fn norm(v: &IVec3) -> Interval {
    norm2(v).sqrt()
}

/// The smallest box holding `x / |x|` for every `x` in the box `v`.
///
/// Derivation, per component `k`: write `f(x) = x_k / sqrt(x_k^2 + rho^2)`
/// with `rho^2 = sum_{j != k} x_j^2`. Over a box, `x_k` and `rho^2` vary
/// independently: `x_k` over `[lo_k, hi_k]` and `rho^2` over
/// `R_k = [m^2, M^2] = sum_{j != k} sqr(v_j)` (exact, see [`norm2`]).
/// `f` increases with `x_k` for fixed `rho^2 > 0`
/// (`df/dx_k = rho^2 / |x|^3`), and for fixed `x_k` it decreases with
/// `rho^2` when `x_k > 0` and increases when `x_k < 0`. So the maximum is at
/// `x_k = hi_k` with `rho^2 = m^2` if `hi_k > 0` and `rho^2 = M^2` if
/// `hi_k <= 0`; that is exactly the upper end of the interval expression
/// `hi_k / sqrt(hi_k^2 + R_k)` (in which `R_k` appears once and `hi_k` is a
/// point). Likewise the minimum is the lower end of
/// `lo_k / sqrt(lo_k^2 + R_k)`. Both are evaluated outward-rounded and the
/// result is clamped to `[-1, 1]`. A box that contains the origin holds
/// every direction: `[-1, 1]^3`.
pub fn normalize(v: &IVec3) -> IVec3 {
    if v.is_empty() {
        return *v;
    }
    if v.contains_zero() {
        return IVec3::unit_cube();
    }
    let s = v.0.map(sqr);
    let unit = ival(-1.0, 1.0);
    IVec3(std::array::from_fn(|k| {
        let r = s[(k + 1) % 3] + s[(k + 2) % 3];
        let (lo, hi) = (point(v.0[k].inf()), point(v.0[k].sup()));
        let top = (hi / (sqr(hi) + r).sqrt()).sup();
        let bottom = (lo / (sqr(lo) + r).sqrt()).inf();
        ival(bottom.max(-1.0), top.min(1.0)).intersection(unit)
    }))
}

/// `u . v` for boxes `u`, `v` that bound **unit** vectors. For unit vectors
/// `u . v = 1 - |u - v|^2 / 2 = |u + v|^2 / 2 - 1` and `|u . v| <= 1`; the
/// result is the intersection of these three enclosures (each squared norm
/// by [`norm2`]) with the plain dot product. Only valid for unit vectors.
pub fn unit_dot(u: &IVec3, v: &IVec3) -> Interval {
    let half = point(0.5);
    let one = point(1.0);
    let by_diff = one - norm2(&(*u - *v)) * half;
    let by_sum = norm2(&(*u + *v)) * half - one;
    u.dot(v)
        .intersection(by_diff)
        .intersection(by_sum)
        .intersection(ival(-1.0, 1.0))
}

/// `w_r = 2 (w.n) n - (n.n) w` (see [`IVec3::reflect`]) rearranged per
/// component so that the `k = j` terms cancel symbolically:
///
/// `w_r,k = n_k^2 w_k + sum_{j != k} n_j (2 w_j n_k - n_j w_k)`
/// `      = sqr(n_k) w_k + sum_{j != k} (2 (w_j n_j) n_k - sqr(n_j) w_k)`.
///
/// The plain form counts `w_k n_k^2` twice with opposite signs (once in
/// `2 (w.n) n_k`, once in `(n.n) w_k`), as independent intervals. The result
/// is the intersection of both rearrangements with the plain form.
pub fn reflect(w: &IVec3, n: &IVec3) -> IVec3 {
    let two = point(2.0);
    let (wv, nv) = (&w.0, &n.0);
    let plain = w.reflect(n);
    IVec3(std::array::from_fn(|k| {
        let (j1, j2) = ((k + 1) % 3, (k + 2) % 3);
        let base = sqr(nv[k]) * wv[k];
        let term_a = |j: usize| nv[j] * (two * wv[j] * nv[k] - nv[j] * wv[k]);
        let term_b = |j: usize| two * (wv[j] * nv[j]) * nv[k] - sqr(nv[j]) * wv[k];
        let a = base + term_a(j1) + term_a(j2);
        let b = base + term_b(j1) + term_b(j2);
        a.intersection(b).intersection(plain.0[k])
    }))
}

/// The normalization-free refraction of [`IVec3::refract`] (`n` oriented
/// towards `w`, `eta = eta_o / eta_i`), specialised twice:
///
/// - the square-root argument by Lagrange's identity
///   `(w.w)(n.n) = (w.n)^2 + |w x n|^2`:
///   `D = eta^2 sqr(w.n) + (eta^2 - 1) |w x n|^2`, intersected with the
///   talk's form `(w.w)(n.n)(eta^2 - 1) + sqr(w.n)` evaluated with [`norm2`].
///   Each component of `w x n` has four distinct variables (exact);
/// - `w_t = -(n.n) w + (w.n) n - sqrt(D) n` per component, where the
///   `j = k` terms `-n_k^2 w_k + w_k n_k n_k` cancel symbolically:
///   `w_t,k = sum_{j != k} n_j (w_j n_k - n_j w_k) - sqrt(D) n_k`
///   `      = sum_{j != k} ((w_j n_j) n_k - sqr(n_j) w_k) - sqrt(D) n_k`,
///   intersected with each other and with the plain form.
pub fn refract(w: &IVec3, n: &IVec3, eta: Float) -> Refracted {
    let e = point(eta);
    let e2 = sqr(e);
    let wn = w.dot(n);
    let nn = norm2(n);
    let d_talk = norm2(w) * nn * (e2 - point(1.0)) + sqr(wn);
    let d_lagrange = e2 * sqr(wn) + (e2 - point(1.0)) * norm2(&w.cross(n));
    let d = d_talk.intersection(d_lagrange);
    let plain = refracted_from(w, n, nn, wn, d);
    if plain.dir.is_empty() {
        return plain;
    }
    let root = d.sqrt();
    let (wv, nv) = (&w.0, &n.0);
    let dir = IVec3(std::array::from_fn(|k| {
        let (j1, j2) = ((k + 1) % 3, (k + 2) % 3);
        let term_a = |j: usize| nv[j] * (wv[j] * nv[k] - nv[j] * wv[k]);
        let term_b = |j: usize| (wv[j] * nv[j]) * nv[k] - sqr(nv[j]) * wv[k];
        let tail = root * nv[k];
        let a = term_a(j1) + term_a(j2) - tail;
        let b = term_b(j1) + term_b(j2) - tail;
        a.intersection(b).intersection(plain.dir.0[k])
    }));
    Refracted {
        dir,
        tir: plain.tir,
    }
}
