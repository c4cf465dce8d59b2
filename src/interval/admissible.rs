//! The admissibility API that the path-cuts traversal calls: can a specular
//! path pass through a vertex whose position lies in a box `X` and whose
//! shading normal lies in a box `N`, between a previous vertex in `A` and a
//! next vertex in `B`?
//!
//! Every check is conservative: it answers [`Verdict::Cut`] only when the
//! bound proves that no point of the inputs satisfies the condition, so a
//! cut never loses a valid path. [`Variant`] picks the arithmetic.

use super::checks::{self, Aff, Plain, Special};
use crate::math::{Aabb, Float, Vec3};
use crate::scene::Interaction;

/// Which bounding arithmetic a check runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variant {
    /// Plain interval arithmetic ([`super::vec3`]), as in the original path cuts.
    Plain,
    /// Specialised interval operations ([`super::specialized`]); at tuples
    /// of single triangles also the critical cone of refraction
    /// ([`super::critical`]).
    Specialized,
    /// Affine arithmetic with shared noise symbols ([`super::affine_vec`]).
    Affine,
    /// Cut when any of the other three cuts (each is an enclosure, so their
    /// conjunction is one too).
    Combined,
    /// Specialised intervals on hierarchy nodes, and at tuples of single
    /// triangles a branch and bound over the triangles' barycentric domains
    /// (`crate::tuples::refine`): each triangle is split into sub-triangles
    /// whose position and Phong-normal boxes are much smaller than the
    /// triangle's, and the tuple is admitted only when some tuple of pieces
    /// survives every check. The checks themselves run in
    /// [`Variant::Specialized`] arithmetic.
    Refined,
}

impl Variant {
    /// All variants, in the order of their cost.
    pub const ALL: [Variant; 5] = [
        Variant::Plain,
        Variant::Specialized,
        Variant::Affine,
        Variant::Combined,
        Variant::Refined,
    ];
}

/// A neighbour vertex: a point (the light, a shading point) or a box (a
/// hierarchy node's positions, a box of shading points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// One point, in scene units.
    Point(Vec3),
    /// A box of points, in scene units.
    Box(Aabb),
}

/// The indices of refraction on the two sides of a dielectric surface; the
/// normals (and their box) point outside. Ignored for reflection.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ior {
    /// Index on the side the normal points to.
    pub outside: Float,
    /// Index on the other side.
    pub inside: Float,
}

/// Which check proved that no specular path passes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CutReason {
    /// The directions lie on the wrong sides of every normal (both above
    /// for reflection, opposite sides for refraction).
    Sidedness,
    /// Every incident direction is totally internally reflected.
    Tir,
    /// The path-cuts half-vector cost `n^ - h^` cannot be 0.
    HalfVector,
    /// The normalization-free cost `w_t x (B - X)` cannot be 0, or `w_t`
    /// points away from `B`.
    NormFreeCost,
    /// The direction on the dense side of a refraction lies outside the
    /// critical cone of Snell's law ([`super::critical`]).
    CriticalCone,
}

/// The answer of a check.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// A specular path may pass: keep (or split) the tuple.
    Admissible,
    /// No specular path passes, proved by the given check.
    Cut(CutReason),
}

impl Verdict {
    /// True for [`Verdict::Cut`].
    pub fn is_cut(&self) -> bool {
        matches!(self, Verdict::Cut(_))
    }

    fn from(reason: Option<CutReason>) -> Verdict {
        reason.map_or(Verdict::Admissible, Verdict::Cut)
    }
}

/// One specular vertex to check: the interaction, the media, the previous
/// region `A`, the box of positions `X`, the box of normals `N` (not
/// necessarily unit: Phong-interpolated normals) and the next region `B`.
///
/// For refraction the side of `w_i = A - X` decides whether the ray enters
/// (`eta_i = outside`) or leaves; where `(A - X) . N` can take both signs,
/// both cases are checked and the vertex is cut only when both are.
#[derive(Clone, Copy, Debug)]
pub struct Vertex<'a> {
    /// Reflection or refraction.
    pub kind: Interaction,
    /// The indices of refraction (refraction only).
    pub ior: Ior,
    /// The previous vertex `A` (towards the light).
    pub prev: &'a Region,
    /// The box of positions `X`.
    pub x: &'a Aabb,
    /// The box of shading normals `N`.
    pub n: &'a Aabb,
    /// The next vertex `B` (towards the receiver).
    pub next: &'a Region,
}

fn run(
    variant: Variant,
    q: &Vertex<'_>,
    plain: fn(&Plain, &Vertex<'_>) -> Option<CutReason>,
    special: fn(&Special, &Vertex<'_>) -> Option<CutReason>,
    affine: fn(&Aff, &Vertex<'_>) -> Option<CutReason>,
) -> Verdict {
    Verdict::from(match variant {
        Variant::Plain => plain(&Plain, q),
        Variant::Specialized | Variant::Refined => special(&Special, q),
        Variant::Affine => affine(&Aff, q),
        Variant::Combined => plain(&Plain, q)
            .or_else(|| special(&Special, q))
            .or_else(|| affine(&Aff, q)),
    })
}

impl Vertex<'_> {
    /// The sidedness check: reflection needs both `w_i . n > 0` and
    /// `w_o . n > 0` possible; refraction needs them of opposite signs.
    pub fn sidedness(&self, variant: Variant) -> Verdict {
        run(
            variant,
            self,
            checks::sidedness,
            checks::sidedness,
            checks::sidedness,
        )
    }

    /// The half-vector check: `n/|n| - h/|h|` must be able to contain 0, with
    /// `h` the generalized half vector (see the module `checks`).
    pub fn half_vector(&self, variant: Variant) -> Verdict {
        run(
            variant,
            self,
            checks::half_vector,
            checks::half_vector,
            checks::half_vector,
        )
    }

    /// The normalization-free check: `w_t x (B - X)` must be able to
    /// contain 0 with `w_t . (B - X) >= 0` possible, `w_t` the talk's
    /// normalization-free reflected or refracted direction; certain total
    /// internal reflection is cut as [`CutReason::Tir`].
    pub fn norm_free(&self, variant: Variant) -> Verdict {
        run(
            variant,
            self,
            checks::norm_free,
            checks::norm_free,
            checks::norm_free,
        )
    }

    /// All checks, cheapest first: sidedness, normalization-free cost,
    /// half vector. The first cut is returned.
    pub fn check(&self, variant: Variant) -> Verdict {
        for v in [
            self.sidedness(variant),
            self.norm_free(variant),
            self.half_vector(variant),
        ] {
            if v.is_cut() {
                return v;
            }
        }
        Verdict::Admissible
    }
}

/// Can a specular path of interaction `kind` pass through a vertex in `x`
/// with a normal in `n` between `prev` and `next`? See [`Vertex::check`].
pub fn admissible_vertex(
    variant: Variant,
    kind: Interaction,
    ior: Ior,
    prev: &Region,
    x: &Aabb,
    n: &Aabb,
    next: &Region,
) -> Verdict {
    Vertex {
        kind,
        ior,
        prev,
        x,
        n,
        next,
    }
    .check(variant)
}

/// Can a specular path of interaction `kind` scatter, with a shading normal
/// in `n`, from an incident direction in `wi` into an outgoing direction in
/// `wo`? `wi` and `wo` need not be unit or differences of positions: each
/// must hold a positive multiple of every possible direction (towards the
/// previous and towards the next vertex), since every check is positively
/// homogeneous in each of them (sidedness and the along-test take signs,
/// the half vector normalizes, and the normalization-free direction is of
/// degree 1 in `w_i`, its TIR discriminant of degree 2). This is how a cone
/// of directions between two triangles (`crate::tuples::refine`) is
/// checked. The same checks as [`Vertex::check`], in `variant`'s arithmetic.
pub fn admissible_directions(
    variant: Variant,
    kind: Interaction,
    ior: Ior,
    wi: &super::IVec3,
    n: &Aabb,
    wo: &super::IVec3,
) -> Verdict {
    let plain = || checks::all_of(&Plain, kind, ior, wi, n, wo);
    let special = || checks::all_of(&Special, kind, ior, wi, n, wo);
    let affine = || checks::all_of(&Aff, kind, ior, wi, n, wo);
    Verdict::from(match variant {
        Variant::Plain => plain(),
        Variant::Specialized | Variant::Refined => special(),
        Variant::Affine => affine(),
        Variant::Combined => plain().or_else(special).or_else(affine),
    })
}
