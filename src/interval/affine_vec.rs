//! Affine 3-vectors whose noise symbols are shared between the boxes of one
//! specular vertex, so that quantities depending on the same box (a
//! direction and its own length, `w_t` and `B - X`) stay correlated.

use super::affine::{Affine, NSYM};
use super::vec3::Tir;
use super::{IVec3, Interval};
use crate::math::{Aabb, Float, Vec3};

/// Which three shared noise symbols a box uses: one block per input box of
/// a specular-vertex check (`NSYM = 4 * 3`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SymbolBlock {
    /// The previous vertex's box (symbols 0..3).
    Prev,
    /// The vertex's box of positions `X` (symbols 3..6).
    Position,
    /// The vertex's box of normals `N` (symbols 6..9).
    Normal,
    /// The next vertex's box (symbols 9..12).
    Next,
}

impl SymbolBlock {
    /// The index of the block's first symbol.
    pub fn offset(self) -> usize {
        match self {
            SymbolBlock::Prev => 0,
            SymbolBlock::Position => 3,
            SymbolBlock::Normal => 6,
            SymbolBlock::Next => 9,
        }
    }
}

const _: () = assert!(NSYM == 12);

/// A 3-vector of [`Affine`] forms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AVec3(pub [Affine; 3]);

impl AVec3 {
    /// The box `b` as `c + diag(h) (e_o, e_o+1, e_o+2)`, `o` the block's
    /// offset: each axis its own symbol, shared by everything computed
    /// from this box. An empty box gives unbounded forms.
    pub fn from_aabb(b: &Aabb, block: SymbolBlock) -> Self {
        let o = block.offset();
        AVec3(std::array::from_fn(|i| {
            if b.min[i] > b.max[i] {
                Affine::unbounded()
            } else {
                Affine::input(b.min[i], b.max[i], o + i)
            }
        }))
    }

    /// A point: three constants.
    pub fn from_point(p: &Vec3) -> Self {
        AVec3([
            Affine::constant(p.x),
            Affine::constant(p.y),
            Affine::constant(p.z),
        ])
    }

    /// The range as an interval box.
    pub fn to_ivec(&self) -> IVec3 {
        IVec3(self.0.map(|a| a.to_interval()))
    }

    /// `a + b`.
    pub fn add(&self, o: &AVec3) -> AVec3 {
        AVec3(std::array::from_fn(|i| self.0[i].add(&o.0[i])))
    }

    /// `a - b`.
    pub fn sub(&self, o: &AVec3) -> AVec3 {
        AVec3(std::array::from_fn(|i| self.0[i].sub(&o.0[i])))
    }

    /// `-v`.
    pub fn neg(&self) -> AVec3 {
        AVec3(self.0.map(|a| a.neg()))
    }

    /// `s v`, exact scalar `s`.
    pub fn scale_f(&self, s: Float) -> AVec3 {
        AVec3(self.0.map(|a| a.scale(s)))
    }

    /// `s v`, affine scalar `s`.
    pub fn scale(&self, s: &Affine) -> AVec3 {
        AVec3(self.0.map(|a| a.mul(s)))
    }

    /// `a . b`.
    pub fn dot(&self, o: &AVec3) -> Affine {
        let p: [Affine; 3] = std::array::from_fn(|i| self.0[i].mul(&o.0[i]));
        p[0].add(&p[1]).add(&p[2])
    }

    /// `a x b`.
    pub fn cross(&self, o: &AVec3) -> AVec3 {
        let (a, b) = (&self.0, &o.0);
        AVec3([
            a[1].mul(&b[2]).sub(&a[2].mul(&b[1])),
            a[2].mul(&b[0]).sub(&a[0].mul(&b[2])),
            a[0].mul(&b[1]).sub(&a[1].mul(&b[0])),
        ])
    }

    /// `v . v` as a sum of [`Affine::sqr`].
    pub fn norm2(&self) -> Affine {
        self.0[0].sqr().add(&self.0[1].sqr()).add(&self.0[2].sqr())
    }

    /// `v / |v| = v rsqrt(v . v)`: the components and the length share
    /// their symbols, so the unit vector is not bounded as a box divided by
    /// an independent length. Unbounded when `v` may be 0.
    pub fn normalize(&self) -> AVec3 {
        self.scale(&self.norm2().rsqrt())
    }

    /// `w_r = 2 (w.n) n - (n.n) w` (see [`IVec3::reflect`]).
    pub fn reflect(&self, n: &AVec3) -> AVec3 {
        let wn = self.dot(n).scale(2.0);
        n.scale(&wn).sub(&self.scale(&n.norm2()))
    }

    /// `w_t = -(n.n) w + ((w.n) - sqrt(D)) n`,
    /// `D = (w.w)(n.n)(eta^2 - 1) + (w.n)^2` (see [`IVec3::refract`]; `n`
    /// oriented towards `w`, `eta = eta_o / eta_i`), with the TIR class of
    /// `D`; `None` for the direction when TIR is certain.
    pub fn refract(&self, n: &AVec3, eta: Float) -> (Option<AVec3>, Tir) {
        let nn = n.norm2();
        let wn = self.dot(n);
        let e2m1 = Interval::try_from((eta, eta))
            .map(|e| e * e - super::point(1.0))
            .unwrap_or(Interval::ENTIRE);
        let d = self
            .norm2()
            .mul(&nn)
            .mul(&Affine::from_interval(e2m1))
            .add(&wn.sqr());
        let tir = Tir::of_discriminant(d.to_interval());
        let Some(root) = d.sqrt() else {
            return (None, Tir::Certain);
        };
        if tir == Tir::Certain {
            return (None, tir);
        }
        let dir = n.scale(&wn.sub(&root)).sub(&self.scale(&nn));
        (Some(dir), tir)
    }
}
