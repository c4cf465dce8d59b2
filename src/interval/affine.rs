//! Affine arithmetic (Comba and Stolfi 1993; Stolfi and de Figueiredo,
//! "Self-validated numerical methods", 1997), with rigorous rounding.
//!
//! An affine form `x = x_0 + sum_i x_i e_i + r e_x` stands for every value it
//! takes as the noise symbols `e_i` range over `[-1, 1]`. The first
//! [`NSYM`] symbols are shared between forms (they name the inputs: a box
//! `[c - h, c + h]` is `c + h e_i`); `e_x` is private to the form and
//! collects both the non-affine remainders and the floating-point rounding
//! errors. Merging each operation's new noise symbol into the private term
//! (instead of appending a new shared symbol) forgets correlations between
//! remainders, which can only loosen a bound, and keeps the form `Copy` and
//! of fixed size.
//!
//! Rounding: every coefficient is computed in round-to-nearest; the error of
//! each coefficient operation is at most `|result| u` (`u = 2^-53`) plus an
//! underflow term, and is bounded by `EPSILON` (`2 u`) times the magnitudes
//! of the operands and result. These bounds, the carried error terms and the
//! non-affine remainders are summed and the sum scaled by `1 + 2^-40`, which
//! covers the relative error of any naive summation of up to `2^12` terms.

use super::{Interval, ival, point};
use crate::math::Float;

/// The number of shared noise symbols (4 blocks of 3: see
/// [`super::SymbolBlock`]).
pub const NSYM: usize = 12;

/// Bounds the absolute rounding error of an underflowing operation.
const TINY: Float = 1e-300;

/// Scales a naive sum of non-negative error terms up to a rigorous bound.
fn finish(acc: Float) -> Float {
    acc * (1.0 + 1.0 / (1u64 << 40) as Float) + TINY
}

/// A bound on the rounding error of one operation with result `r`.
fn rnd(r: Float) -> Float {
    r.abs() * Float::EPSILON
}

/// An affine form `center + sum_i coeffs[i] e_i + err e_x`, `err >= 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Affine {
    /// The central value `x_0`.
    pub center: Float,
    /// The partial deviations `x_i` of the shared symbols.
    pub coeffs: [Float; NSYM],
    /// The radius of the private error term (`+inf` for an unbounded form).
    pub err: Float,
}

impl Affine {
    /// The exact constant `c` (unbounded for a non-finite `c`).
    pub fn constant(c: Float) -> Self {
        Affine {
            center: c,
            coeffs: [0.0; NSYM],
            err: 0.0,
        }
        .checked()
    }

    /// The form of all reals: `[-inf, inf]`.
    pub fn unbounded() -> Self {
        Affine {
            center: 0.0,
            coeffs: [0.0; NSYM],
            err: Float::INFINITY,
        }
    }

    /// The input interval `[lo, hi]` as `c + h e_sym`, with `c` the rounded
    /// midpoint and `h` rounded up so that `[c - h, c + h]` holds `[lo, hi]`.
    pub fn input(lo: Float, hi: Float, sym: usize) -> Self {
        let c = 0.5 * lo + 0.5 * hi;
        let h = (hi - c).max(c - lo).max(0.0);
        let mut a = Affine::constant(c);
        if sym < NSYM && h > 0.0 {
            a.coeffs[sym] = h.next_up();
        } else if h > 0.0 {
            a.err = h.next_up();
        }
        a.checked()
    }

    /// Any interval as a form with only a private error term.
    pub fn from_interval(x: Interval) -> Self {
        if x.is_empty() || !x.inf().is_finite() || !x.sup().is_finite() {
            return Affine::unbounded();
        }
        Affine::input(x.inf(), x.sup(), NSYM)
    }

    /// True when the form is bounded.
    pub fn is_bounded(&self) -> bool {
        self.err.is_finite()
    }

    /// Replaces a form with a non-finite part by [`Affine::unbounded`].
    fn checked(self) -> Self {
        if self.center.is_finite()
            && !self.err.is_nan()
            && self.err < Float::INFINITY
            && self.coeffs.iter().all(|c| c.is_finite())
        {
            self
        } else {
            Affine::unbounded()
        }
    }

    /// The total deviation `sum_i |x_i| + err`, rounded up.
    pub fn radius(&self) -> Float {
        finish(self.coeffs.iter().map(|c| c.abs()).sum::<Float>() + self.err)
    }

    /// The interval `[x_0 - rad, x_0 + rad]`, outward-rounded: the range
    /// of the form.
    pub fn to_interval(&self) -> Interval {
        if !self.is_bounded() {
            return Interval::ENTIRE;
        }
        let r = self.radius();
        ival((self.center - r).next_down(), (self.center + r).next_up())
    }

    /// `a x + b y + k` with rounding accounted for (the shared core of
    /// add, sub, scale and the linear part of every other operation).
    /// `extra` is a further error radius to add (a non-affine remainder).
    pub fn lin(a: Float, x: &Affine, b: Float, y: &Affine, k: Float, extra: Float) -> Affine {
        if !x.is_bounded() || !y.is_bounded() || !extra.is_finite() {
            return Affine::unbounded();
        }
        let (ax, by) = (a * x.center, b * y.center);
        let center = ax + by + k;
        let mut acc = rnd(ax) + rnd(by) + rnd(ax + by) + rnd(center);
        acc += a.abs() * x.err + b.abs() * y.err + extra;
        let mut coeffs = [0.0; NSYM];
        for (i, c) in coeffs.iter_mut().enumerate() {
            let (p, q) = (a * x.coeffs[i], b * y.coeffs[i]);
            *c = p + q;
            acc += rnd(p) + rnd(q) + rnd(*c);
        }
        Affine {
            center,
            coeffs,
            err: finish(acc),
        }
        .checked()
    }

    /// `x + y`.
    pub fn add(&self, y: &Affine) -> Affine {
        Affine::lin(1.0, self, 1.0, y, 0.0, 0.0)
    }

    /// `x - y`: exactly 0 for `x - x` (the dependency plain intervals lose).
    pub fn sub(&self, y: &Affine) -> Affine {
        Affine::lin(1.0, self, -1.0, y, 0.0, 0.0)
    }

    /// `-x`.
    pub fn neg(&self) -> Affine {
        self.scale(-1.0)
    }

    /// `s x` for an exact scalar `s`.
    pub fn scale(&self, s: Float) -> Affine {
        Affine::lin(s, self, 0.0, &Affine::constant(0.0), 0.0, 0.0)
    }

    /// `x + k` for an exact scalar `k`.
    pub fn add_f(&self, k: Float) -> Affine {
        Affine::lin(1.0, self, 0.0, &Affine::constant(0.0), k, 0.0)
    }

    /// `x y` with the standard linearisation: with `dx = x - x_0`,
    /// `x y = x_0 y_0 + x_0 dy + y_0 dx + dx dy`; the first three terms are
    /// affine, and `|dx dy| <= rad(x) rad(y)` goes to the error term (the
    /// new noise symbol), where `rad` is [`Affine::radius`].
    pub fn mul(&self, y: &Affine) -> Affine {
        if !self.is_bounded() || !y.is_bounded() {
            return Affine::unbounded();
        }
        let c = self.center * y.center;
        // x_0 y + y_0 x = 2 x_0 y_0 + x_0 dy + y_0 dx; subtract x_0 y_0 back.
        let quad = self.radius() * y.radius();
        let l = Affine::lin(self.center, y, y.center, self, -c, quad + rnd(c));
        l.checked()
    }

    /// `x^2`, tighter than `x x`: `x^2 = x_0^2 + 2 x_0 dx + dx^2` with
    /// `dx^2` in `[0, rad^2]`, so `rad^2 / 2` goes to the centre and
    /// `rad^2 / 2` to the error term (instead of `rad^2`).
    pub fn sqr(&self) -> Affine {
        if !self.is_bounded() {
            return Affine::unbounded();
        }
        let r = self.radius();
        let half_r2 = finish(0.5 * r * r);
        let c = self.center * self.center;
        let k = half_r2 - c;
        let extra = half_r2 + rnd(c) + rnd(k);
        Affine::lin(
            2.0 * self.center,
            self,
            0.0,
            &Affine::constant(0.0),
            k,
            extra,
        )
    }

    /// `alpha x + zeta` plus a remainder in `[-delta, delta]`, for a
    /// non-affine function approximated on the range of `x`.
    fn approx(&self, alpha: Float, resid: Interval) -> Affine {
        let (lo, hi) = (resid.inf(), resid.sup());
        let zeta = 0.5 * lo + 0.5 * hi;
        let delta = (hi - zeta).max(zeta - lo).next_up();
        Affine::lin(alpha, self, 0.0, &Affine::constant(0.0), zeta, delta)
    }

    /// `sqrt(x)` by the Chebyshev (minimax) linear approximation on
    /// `[a, b]`, the range of `x` clipped to `a >= 0`: `alpha` is the slope
    /// of the chord, `1 / (sqrt a + sqrt b)`. The residual
    /// `r(t) = sqrt t - alpha t` is concave: its minimum over `[a, b]` is at
    /// an end, and its maximum is at most `max_s (s - alpha s^2) = 1 / (4 alpha)`
    /// (attained inside `[a, b]` for the chord slope). Both are evaluated in
    /// interval arithmetic, so the bound holds for the rounded `alpha` too.
    /// The result bounds `sqrt` at the points where `x >= 0` (the points
    /// where the square root is defined); `None` when `x < 0` everywhere.
    pub fn sqrt(&self) -> Option<Affine> {
        let x = self.to_interval();
        if x.sup() < 0.0 {
            return None;
        }
        if !x.sup().is_finite() {
            return Some(Affine::unbounded());
        }
        let (a, b) = (x.inf().max(0.0), x.sup());
        if b == 0.0 {
            return Some(Affine::constant(0.0));
        }
        let (ia, ib) = (point(a), point(b));
        let alpha = (ia.sqrt() + ib.sqrt()).recip().mid();
        let al = point(alpha);
        let ends = (ia.sqrt() - al * ia).convex_hull(ib.sqrt() - al * ib);
        let top = (point(4.0) * al).recip();
        let resid = ival(ends.inf(), ends.sup().max(top.sup()));
        Some(self.approx(alpha, resid))
    }

    /// A min-range approximation of a convex decreasing `f` on `[a, b]`,
    /// `a > 0`: the slope `alpha >= f'(b)` (rounded up) makes the residual
    /// `f(t) - alpha t` non-increasing (`f' <= f'(b) <= alpha`), so its range
    /// is `[r(b), r(a)]`, evaluated with intervals.
    fn min_range_decreasing(
        &self,
        a: Float,
        b: Float,
        f: impl Fn(Interval) -> Interval,
        fprime_b: Interval,
    ) -> Affine {
        let alpha = fprime_b.sup();
        let al = point(alpha);
        let (ia, ib) = (point(a), point(b));
        let ra = f(ia) - al * ia;
        let rb = f(ib) - al * ib;
        self.approx(alpha, rb.convex_hull(ra))
    }

    /// `1 / x` by the min-range approximation (slope `-1/b^2`) on the range
    /// `[a, b]` of `x`, which must exclude 0 (else [`Affine::unbounded`]);
    /// for `x < 0`, `-(1 / -x)`.
    pub fn recip(&self) -> Affine {
        let x = self.to_interval();
        if x.contains(0.0) || !x.inf().is_finite() || !x.sup().is_finite() {
            return Affine::unbounded();
        }
        if x.sup() < 0.0 {
            return self.neg().recip().neg();
        }
        let (a, b) = (x.inf(), x.sup());
        let ib = point(b);
        self.min_range_decreasing(a, b, |t| t.recip(), -(ib.sqr().recip()))
    }

    /// `1 / sqrt(x)` by the min-range approximation (slope
    /// `-1 / (2 b^{3/2})`) on the range `[a, b]` of `x`, `a > 0`; unbounded
    /// when the range reaches 0 or below.
    pub fn rsqrt(&self) -> Affine {
        let x = self.to_interval();
        if x.inf() <= 0.0 || !x.sup().is_finite() {
            return Affine::unbounded();
        }
        let (a, b) = (x.inf(), x.sup());
        let ib = point(b);
        let fp = -(point(0.5) * (ib * ib.sqrt()).recip());
        self.min_range_decreasing(a, b, |t| t.sqrt().recip(), fp)
    }
}
