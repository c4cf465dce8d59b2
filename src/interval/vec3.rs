//! Interval 3-vectors and the plain operations on them: each operation is
//! the composition of outward-rounded scalar interval operations, with no
//! knowledge of the dependencies between its operands (the talk's
//! "use interval arithmetic for all values and vectors").

use std::ops::{Add, Neg, Sub};

use super::{Interval, contains_zero, point};
use crate::math::{Aabb, Float, Vec3};

/// A box of 3-vectors, one [`Interval`] per axis. Units are those of what it
/// bounds (scene units for positions, none for directions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IVec3(pub [Interval; 3]);

/// What a refraction bound says about total internal reflection: whether
/// the square-root argument `D` (see [`IVec3::refract`]) can be negative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tir {
    /// `D >= 0` everywhere: every ray in the box refracts.
    Impossible,
    /// `D` may be negative somewhere: the bound covers only the points
    /// that refract.
    Possible,
    /// `D < 0` everywhere: every ray in the box is totally reflected.
    Certain,
}

/// A bound on a normalization-free refracted direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Refracted {
    /// Encloses `w_t` for every point of the inputs that refracts (empty
    /// when [`Tir::Certain`]).
    pub dir: IVec3,
    /// Whether total internal reflection is impossible, possible or certain.
    pub tir: Tir,
}

impl Tir {
    /// Classifies the interval of the square-root argument `D`.
    pub fn of_discriminant(d: Interval) -> Tir {
        if d.is_empty() || d.sup() < 0.0 {
            Tir::Certain
        } else if d.inf() < 0.0 {
            Tir::Possible
        } else {
            Tir::Impossible
        }
    }
}

impl IVec3 {
    /// The box `[min, max]` (empty components for an empty box).
    pub fn from_aabb(b: &Aabb) -> Self {
        let c = |i: usize| Interval::try_from((b.min[i], b.max[i])).unwrap_or(Interval::EMPTY);
        IVec3([c(0), c(1), c(2)])
    }

    /// The degenerate box of one point.
    pub fn from_point(p: &Vec3) -> Self {
        IVec3([point(p.x), point(p.y), point(p.z)])
    }

    /// `[-1, 1]^3`: every unit vector.
    pub fn unit_cube() -> Self {
        let u = super::ival(-1.0, 1.0);
        IVec3([u; 3])
    }

    /// The box of all of space.
    pub fn entire() -> Self {
        IVec3([Interval::ENTIRE; 3])
    }

    /// True when `p` lies in the box.
    pub fn contains(&self, p: &Vec3) -> bool {
        (0..3).all(|i| self.0[i].contains(p[i]))
    }

    /// True when some component is empty (the box holds no vector).
    pub fn is_empty(&self) -> bool {
        self.0.iter().any(|c| c.is_empty())
    }

    /// True when the box may hold the zero vector: every component contains 0.
    pub fn contains_zero(&self) -> bool {
        self.0.iter().all(|&c| contains_zero(c))
    }

    /// Component-wise intersection.
    pub fn intersection(&self, o: &IVec3) -> IVec3 {
        IVec3(std::array::from_fn(|i| self.0[i].intersection(o.0[i])))
    }

    /// Component-wise convex hull.
    pub fn hull(&self, o: &IVec3) -> IVec3 {
        IVec3(std::array::from_fn(|i| self.0[i].convex_hull(o.0[i])))
    }

    /// The sum of the widths of the components (a size measure).
    pub fn total_width(&self) -> Float {
        self.0.iter().map(|c| c.wid()).sum()
    }

    /// `s v` for an interval scalar `s`.
    pub fn scale(&self, s: Interval) -> IVec3 {
        IVec3(self.0.map(|c| c * s))
    }

    /// `s v` for an exact scalar `s`.
    pub fn scale_f(&self, s: Float) -> IVec3 {
        self.scale(point(s))
    }

    /// `a . b` as the sum of three interval products.
    pub fn dot(&self, o: &IVec3) -> Interval {
        self.0[0] * o.0[0] + self.0[1] * o.0[1] + self.0[2] * o.0[2]
    }

    /// `a x b`, each component the difference of two interval products.
    pub fn cross(&self, o: &IVec3) -> IVec3 {
        let (a, b) = (&self.0, &o.0);
        IVec3([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }

    /// `v . v` computed as [`IVec3::dot`] of `v` with itself: each `x * x`
    /// is treated as a product of two independent intervals, so a component
    /// straddling 0 gives a negative lower bound (compare
    /// [`super::specialized::norm2`]).
    pub fn norm2(&self) -> Interval {
        self.dot(self)
    }

    /// `|v| = sqrt(v . v)` from [`IVec3::norm2`].
    pub fn norm(&self) -> Interval {
        self.norm2().sqrt()
    }

    /// `v / |v|`, each component divided by [`IVec3::norm`]; the entire
    /// space when the norm interval contains 0 (no direction is excluded).
    pub fn normalize(&self) -> IVec3 {
        let n = self.norm();
        if n.is_empty() || n.inf() <= 0.0 {
            return IVec3::entire();
        }
        IVec3(self.0.map(|c| c / n))
    }

    /// The normalization-free mirror direction of `w` (pointing away from
    /// the surface, as `w` does) about the unnormalized normal `n`:
    /// `w_r = 2 (w.n) n - (n.n) w = |n|^2 (2 (w.n^) n^ - w)`
    /// (the talk, "normalization free form", scaled by `|n|^2 > 0`).
    pub fn reflect(&self, n: &IVec3) -> IVec3 {
        let wn2 = self.dot(n) * point(2.0);
        n.scale(wn2) - self.scale(n.norm2())
    }

    /// The normalization-free refracted direction of `w` (pointing away from
    /// the surface on the side of `n`) with the relative index
    /// `eta = eta_o / eta_i` (`eta_i` on `w`'s side), from the talk:
    ///
    /// `w_t = -(n.n) w + ((w.n) - sqrt(D)) n`,
    /// `D = (w.w)(n.n)(eta^2 - 1) + (w.n)^2`,
    ///
    /// which is `|w| |n|^2 eta` times pbrt's unit refracted direction
    /// `-w^/eta + (cos_i/eta - cos_t) n^` and so points along the outgoing
    /// ray. `n` must be oriented towards `w` (`w . n > 0`): for a `w` below
    /// the surface pass `-n`. `D < 0` is total internal reflection; `sqrt`
    /// is taken of `D ∩ [0, inf)`, which bounds every point that refracts.
    pub fn refract(&self, n: &IVec3, eta: Float) -> Refracted {
        let nn = n.norm2();
        let wn = self.dot(n);
        let e = point(eta);
        let d = self.norm2() * nn * (e * e - point(1.0)) + wn * wn;
        refracted_from(self, n, nn, wn, d)
    }
}

/// `w_t = -(n.n) w + ((w.n) - sqrt(D)) n` from its parts, classifying TIR.
pub(crate) fn refracted_from(
    w: &IVec3,
    n: &IVec3,
    nn: Interval,
    wn: Interval,
    d: Interval,
) -> Refracted {
    let tir = Tir::of_discriminant(d);
    if tir == Tir::Certain {
        return Refracted {
            dir: IVec3([Interval::EMPTY; 3]),
            tir,
        };
    }
    let dir = n.scale(wn - d.sqrt()) - w.scale(nn);
    Refracted { dir, tir }
}

impl Add for IVec3 {
    type Output = IVec3;
    fn add(self, o: IVec3) -> IVec3 {
        IVec3(std::array::from_fn(|i| self.0[i] + o.0[i]))
    }
}

impl Sub for IVec3 {
    type Output = IVec3;
    fn sub(self, o: IVec3) -> IVec3 {
        IVec3(std::array::from_fn(|i| self.0[i] - o.0[i]))
    }
}

impl Neg for IVec3 {
    type Output = IVec3;
    fn neg(self) -> IVec3 {
        IVec3(self.0.map(|c| -c))
    }
}
