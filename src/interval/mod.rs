//! Rigorous bounding arithmetic for the path-cuts admissibility checks.
//!
//! The path-cuts traversal (Wang, Hasan, Yan, "Path Cuts", TOG 2020; the
//! talk `shared/seeds/path-cuts-talk.md`, "[Stage 1] finding admissible
//! tuples") bounds, for a box of positions and a box of normals, every
//! quantity of the specular-vertex constraint and cuts the box when the
//! bound proves that no specular path can pass through it. A cut must never
//! be wrong: every bound here is an enclosure of the exact real-valued
//! range, with floating-point rounding accounted for.
//!
//! Three arithmetics, from loosest to tightest on typical boxes:
//!
//! - [`vec3`]: plain outward-rounded interval arithmetic (`inari`), each
//!   operation composed from its scalar parts ("plain" in the talk);
//! - [`specialized`]: the talk's remedy "specialize some functions": `sqr`,
//!   squared norm, the exact box of unit vectors of a box (normalize),
//!   reflection and refraction rearranged so that each variable appears
//!   as few times as possible, the dot product of unit-direction boxes;
//! - [`affine`] and [`affine_vec`]: affine arithmetic, whose noise symbols
//!   keep track of which inputs a quantity depends on, so that `x - x` is 0
//!   and a direction and its own length are not bounded independently.
//!
//! [`critical`] adds the critical-cone cut for refraction (Snell's law
//! bounds the direction on the dense side of an interface).
//!
//! [`admissible`] is the API the traversal calls: one function per check
//! and [`admissible_vertex`] for all of them, in any [`Variant`].

pub mod admissible;
pub mod affine;
pub mod affine_vec;
mod checks;
pub mod critical;
pub mod specialized;
pub mod vec3;

pub use admissible::{
    CutReason, Ior, Region, Variant, Verdict, Vertex, admissible_directions, admissible_vertex,
};
pub use affine::Affine;
pub use affine_vec::{AVec3, SymbolBlock};
pub use critical::{CriticalCone, critical_cut, misses_cone};
pub use vec3::{IVec3, Refracted, Tir};

use crate::math::Float;

/// An outward-rounded closed interval of `f64` (the `inari` crate): every
/// operation returns an interval that contains the exact real result for
/// all real points of its inputs.
pub type Interval = inari::Interval;

/// The interval `[lo, hi]`; the entire line when the bounds are not a valid
/// interval (NaN, `lo > hi`, infinite in the wrong direction), so that a
/// malformed input can only make a bound looser, never cut.
pub fn ival(lo: Float, hi: Float) -> Interval {
    Interval::try_from((lo, hi)).unwrap_or(Interval::ENTIRE)
}

/// The singleton `[x, x]` (the entire line for a non-finite `x`).
pub fn point(x: Float) -> Interval {
    ival(x, x)
}

/// True when `x` contains 0 (false for the empty interval).
pub fn contains_zero(x: Interval) -> bool {
    x.contains(0.0)
}

/// True when every element of `x` is `> 0`.
pub fn certainly_positive(x: Interval) -> bool {
    !x.is_empty() && x.inf() > 0.0
}

/// True when every element of `x` is `< 0`.
pub fn certainly_negative(x: Interval) -> bool {
    !x.is_empty() && x.sup() < 0.0
}
