//! The critical-cone cut for refraction.
//!
//! Snell's law with the shading normal `n` (`eta_i sin_i = eta_t sin_t`):
//! on the denser side of a refracting vertex (index `n_dense > n_thin`) the
//! segment's direction `d` makes an angle of at most the critical angle
//! with the normal line,
//!
//! `|d . n| >= c |d| |n|`,  `c = sqrt(1 - (n_thin / n_dense)^2)`
//!
//! (dimensionless; `c = 0.745` for glass 1.5 in air): light entering the
//! dense medium is refracted into that cone, light leaving it must arrive
//! inside it or be totally internally reflected. The direction on the thin
//! side is unrestricted. Source: Snell's law and the critical angle (any
//! optics text, e.g. Hecht, *Optics*, 4.7); the solver's acceptance
//! (`solve::accept`) is the model the cut is made against.
//!
//! Which neighbour is on the dense side follows the solver: it takes the
//! incident medium from the side of `w_i` relative to the **geometric**
//! normal (outside, the `ext_ior` side, when `w_i . n_g > 0`), and applies
//! Snell's law with the **shading** normal. So the side comes from `n_g`
//! (only where its sign is certain) and the cone is about `n`; with the side
//! unknown, a vertex is cut only when both neighbours' directions miss the
//! cone. The cone itself is never taken about `n_g`: with Phong normals the
//! solver's Snell's law does not bound the angle to `n_g`.
//!
//! The bound ([`misses_cone`]): the directions are given as the convex hull
//! `M` of generators `g = q_j - p_i` (corners of the neighbour minus corners
//! of the vertex's own piece, so `M` holds every `q - p`), the normals as a
//! box `N`. A unit vector `w` with `w . g <= eps` for every generator and
//! `cos(angle(w, n) + theta_c) >= rho > 0` for every `n` in `N` proves that
//! every `d` in `M` inside the cone has `rho |d| <= w . d <= eps`, so
//! `|d| <= eps / rho`: shorter than the solver's shortest segment
//! (`1e-12` times the scene's diagonal, `solve::accept`), no path. `w` is
//! found in floating point (the direction in the polar cone of the
//! generators nearest the normal); `eps` and `rho` are bounded with
//! outward rounding. Unlike a box of directions, this handles two pieces
//! that share an edge, whose directions include both directions along it.

// A NaN must fail every test of a bound, hence `!(x > 0.0)` rather than `x <= 0.0`.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::admissible::Ior;
use super::{IVec3, Interval, point, specialized};
use crate::math::{Aabb, Float, Vec3};

/// Subtracted from the critical cosine `c`: covers the solver's angular
/// residual (`SolveOptions::max_residual`, a sine, `1e-9`: the accepted
/// next segment is within that angle of the refracted direction) and the
/// rounding of its total-internal-reflection test, with room to spare.
pub const COSINE_MARGIN: Float = 1e-6;

/// The critical cone of one dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalCone {
    /// A lower bound of the critical cosine `sqrt(1 - (n_thin/n_dense)^2)`,
    /// lowered by [`COSINE_MARGIN`]; in `(0, 1)`.
    pub cosine: Float,
    /// An upper bound of `sqrt(1 - cosine^2)`, the sine of the critical angle.
    pub sine: Float,
    /// True when the inside (`int_ior`, opposite the geometric normal) is
    /// the denser medium.
    pub inside_dense: bool,
}

impl CriticalCone {
    /// The cone of an interface with indices `ior`; `None` for equal (or
    /// invalid) indices, where Snell's law bounds no direction.
    pub fn new(ior: Ior) -> Option<CriticalCone> {
        let (o, i) = (ior.outside, ior.inside);
        if !(o > 0.0 && i > 0.0 && o.is_finite() && i.is_finite()) || o == i {
            return None;
        }
        let (thin, dense) = if i > o { (o, i) } else { (i, o) };
        let r = point(thin) / point(dense);
        let c = (point(1.0) - r.sqr()).sqrt().inf() - COSINE_MARGIN;
        if !(c > 0.0) {
            return None;
        }
        let sine = (point(1.0) - point(c).sqr()).sqrt().sup();
        Some(CriticalCone {
            cosine: c,
            sine,
            inside_dense: i > o,
        })
    }
}

/// Which signs `d . n` may take over a set of directions and normals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signs {
    /// `d . n > 0` possible.
    pub positive: bool,
    /// `d . n < 0` possible.
    pub negative: bool,
}

impl Signs {
    /// Both signs.
    pub const BOTH: Signs = Signs {
        positive: true,
        negative: true,
    };
}

/// The signs `d . n` may take for `d` in the convex hull of `gens` and `n`
/// in the box `n`: a sign is excluded when every generator's interval
/// `g . N` excludes it (then so does every convex combination).
pub fn signs_of(gens: &[IVec3], n: &IVec3) -> Signs {
    let mut s = Signs {
        positive: false,
        negative: false,
    };
    for g in gens {
        let x = g.dot(n);
        if x.is_empty() {
            return Signs::BOTH;
        }
        s.positive |= x.sup() > 0.0;
        s.negative |= x.inf() < 0.0;
    }
    s
}

/// The side of the neighbour whose directions are the hull of `gens`
/// relative to the geometric normal `ng`: `Some(true)` outside (every
/// `g . ng > 0`), `Some(false)` inside, `None` when not certain.
pub fn side_of(gens: &[IVec3], ng: &IVec3) -> Option<bool> {
    let s = signs_of(gens, ng);
    match (s.positive, s.negative) {
        (true, false) => Some(true),
        (false, true) => Some(false),
        _ => None,
    }
}

fn mid(v: &IVec3) -> Vec3 {
    Vec3::new(v.0[0].mid(), v.0[1].mid(), v.0[2].mid())
}

/// A unit vector `w` near `m` with `w . g <= 0` (up to rounding) for every
/// generator: `m` minus its projection onto the cone of `gens` (Moreau),
/// the projection found among the projections onto the cone's rays and
/// 2-faces (spanned by pairs of generators). `None` when `m` lies in the
/// cone (no such `w`).
fn polar_direction(gens: &[Vec3], m: &Vec3) -> Option<Vec3> {
    let feasible = |w: &Vec3| gens.iter().all(|g| w.dot(g) <= 1e-14 * g.norm() * w.norm());
    let mut best: Option<(Float, Vec3)> = None;
    let mut consider = |p: Vec3| {
        let w = m - p;
        let len = w.norm();
        if !(len > 1e-12) || !len.is_finite() {
            return;
        }
        let w = w / len;
        let score = w.dot(m);
        if best.is_none_or(|(s, _)| score > s) && feasible(&w) {
            best = Some((score, w));
        }
    };
    consider(Vec3::zeros());
    for (i, a) in gens.iter().enumerate() {
        let aa = a.dot(a);
        let ma = m.dot(a);
        if aa > 0.0 && ma > 0.0 {
            consider(a * (ma / aa));
        }
        for b in &gens[i + 1..] {
            let (ab, bb, mb) = (a.dot(b), b.dot(b), m.dot(b));
            let det = aa * bb - ab * ab;
            if !(det > 1e-24 * aa * bb) {
                continue;
            }
            let x = (ma * bb - mb * ab) / det;
            let y = (mb * aa - ma * ab) / det;
            if x >= 0.0 && y >= 0.0 {
                consider(a * x + b * y);
            }
        }
    }
    best.map(|(_, w)| w)
}

/// True when proved that no direction `d` in the convex hull of `gens`
/// with `|d| >= min_len`, and no normal `n` in the box `n`, satisfy
/// `s (d . n) >= cone.cosine |d| |n|` for an allowed sign `s` (`+1` when
/// `signs.positive`, `-1` when `signs.negative`). See the module docs.
pub fn misses_cone(
    gens: &[IVec3],
    n: &Aabb,
    cone: &CriticalCone,
    signs: Signs,
    min_len: Float,
) -> bool {
    if gens.is_empty() || gens.iter().any(|g| g.is_empty()) {
        return false;
    }
    let nb = IVec3::from_aabb(n);
    if nb.contains_zero() {
        return false;
    }
    let center = n.center();
    let len = center.norm();
    if !(len > 0.0) || !len.is_finite() {
        return false;
    }
    let nh = specialized::normalize(&nb);
    let mids: Vec<Vec3> = gens.iter().map(mid).collect();
    let (c, s) = (point(cone.cosine), point(cone.sine));
    for (allowed, sign) in [(signs.positive, 1.0), (signs.negative, -1.0)] {
        if !allowed {
            continue;
        }
        let m = center * (sign / len);
        let Some(w) = polar_direction(&mids, &m) else {
            return false;
        };
        let wi = IVec3::from_point(&w);
        let mut eps: Float = 0.0;
        for g in gens {
            let x = g.dot(&wi).sup();
            if x.is_nan() {
                return false;
            }
            eps = eps.max(x);
        }
        let signed = if sign > 0.0 { nh } else { -nh };
        let cos_wn = specialized::unit_dot(&specialized::normalize(&wi), &signed).inf();
        if !(cos_wn > 0.0) {
            return false;
        }
        let cb = point(cos_wn);
        let rho: Interval = cb * c - (point(1.0) - cb.sqr()).sqrt() * s;
        let rho = rho.inf();
        if !(rho > 0.0) {
            return false;
        }
        if eps > 0.0 {
            let wlen = wi.norm().inf();
            let longest = (point(eps) / (point(rho) * point(wlen))).sup();
            if !(longest < min_len) {
                return false;
            }
        }
    }
    true
}

/// The critical-cone test of one refraction vertex: `wi` and `wo` the
/// generators of the directions to the previous and the next vertex (see
/// [`misses_cone`]), `n` the box of shading normals, `ng` the exact
/// geometric normal when known. True (cut) when no path with segments of
/// at least `min_len` can refract there: the shading normal must separate
/// the neighbours, and the one on the dense side must lie in the cone.
pub fn critical_cut(
    cone: &CriticalCone,
    wi: &[IVec3],
    wo: &[IVec3],
    n: &Aabb,
    ng: Option<&IVec3>,
    min_len: Float,
) -> bool {
    let nb = IVec3::from_aabb(n);
    let (si, so) = (signs_of(wi, &nb), signs_of(wo, &nb));
    // Opposite sides of the shading normal: the sign of one bounds the other.
    let sig_i = Signs {
        positive: si.positive && so.negative,
        negative: si.negative && so.positive,
    };
    let sig_o = Signs {
        positive: so.positive && si.negative,
        negative: so.negative && si.positive,
    };
    if !(sig_i.positive || sig_i.negative) {
        return true;
    }
    let prev_outside = ng.and_then(|g| side_of(wi, g).or_else(|| side_of(wo, g).map(|o| !o)));
    let prev_misses = || misses_cone(wi, n, cone, sig_i, min_len);
    let next_misses = || misses_cone(wo, n, cone, sig_o, min_len);
    match prev_outside {
        // The previous vertex is on the dense side when it is outside and
        // the outside is dense, or inside and the inside is dense.
        Some(outside) if outside != cone.inside_dense => prev_misses(),
        Some(_) => next_misses(),
        None => prev_misses() && next_misses(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pcg32;

    fn unit(rng: &mut Pcg32) -> Vec3 {
        loop {
            let v = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0
                - Vec3::new(1.0, 1.0, 1.0);
            let l = v.norm();
            if l > 0.1 && l < 1.0 {
                return v / l;
            }
        }
    }

    /// A random point of the triangle `t`.
    fn in_triangle(rng: &mut Pcg32, t: &[Vec3; 3]) -> Vec3 {
        let (mut u, mut v) = (rng.uniform(), rng.uniform());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        t[0] + (t[1] - t[0]) * u + (t[2] - t[0]) * v
    }

    /// Seeded property test: for random pairs of triangles (sharing an
    /// edge, a vertex, or nothing; creased by slopes up to 1.5), random
    /// normal boxes and indices, whenever [`misses_cone`] cuts, no sampled
    /// pair of points `p`, `q` and normal `n` in the box (corners included)
    /// has `s (q - p) . n >= c |q - p| |n|` for an allowed sign with
    /// `|q - p| >= min_len`. Both outcomes occur.
    #[test]
    fn misses_cone_is_conservative() {
        let mut rng = Pcg32::new(2026, 12);
        let (mut cut, mut kept) = (0, 0);
        for case in 0..600 {
            let n0 = unit(&mut rng);
            let t1 = {
                let a = unit(&mut rng);
                (a - n0 * a.dot(&n0)).normalize()
            };
            let t2 = n0.cross(&t1);
            let scale = 0.1 + 2.0 * rng.uniform();
            let o = Vec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 3.0;
            let crease = 3.0 * (rng.uniform() - 0.5);
            let lift = |x: Float, y: Float, tilt: Float| {
                o + (t1 * x + t2 * y) * scale + n0 * (scale * tilt * y.abs())
            };
            let s0 = lift(-1.0, 0.0, 0.0);
            let s1 = lift(1.0, 0.0, 0.0);
            let a = lift(2.0 * rng.uniform() - 1.0, -1.0 - rng.uniform(), crease);
            let b = lift(2.0 * rng.uniform() - 1.0, 1.0 + rng.uniform(), -crease);
            let p: [Vec3; 3] = [s0, s1, a];
            let q: [Vec3; 3] = match case % 3 {
                0 => [s0, s1, b],
                1 => [s1, lift(2.5, 0.7, 0.1), b],
                _ => [b, b + t1 * scale, b + t2 * (0.3 * scale)],
            };
            let spread = 0.3 * rng.uniform();
            let nc = (n0 + unit(&mut rng) * (0.6 * rng.uniform())) * (0.5 + rng.uniform());
            let r = Vec3::new(spread, spread, spread) * rng.uniform();
            let nbox = Aabb {
                min: nc - r,
                max: nc + r,
            };
            let ior = Ior {
                outside: 1.0,
                inside: 1.05 + 1.5 * rng.uniform(),
            };
            let cone = CriticalCone::new(ior).expect("distinct indices");
            let signs = match case % 4 {
                0 => Signs {
                    positive: true,
                    negative: false,
                },
                1 => Signs {
                    positive: false,
                    negative: true,
                },
                _ => Signs::BOTH,
            };
            let pi = p.map(|x| IVec3::from_point(&x));
            let qi = q.map(|x| IVec3::from_point(&x));
            let gens: Vec<IVec3> = pi
                .iter()
                .flat_map(|a| qi.iter().map(move |b| *b - *a))
                .collect();
            let min_len = 1e-12 * scale;
            if !misses_cone(&gens, &nbox, &cone, signs, min_len) {
                kept += 1;
                continue;
            }
            cut += 1;
            for _ in 0..400 {
                let d = in_triangle(&mut rng, &q) - in_triangle(&mut rng, &p);
                let n = if rng.uniform() < 0.3 {
                    Vec3::new(
                        if rng.uniform() < 0.5 {
                            nbox.min.x
                        } else {
                            nbox.max.x
                        },
                        if rng.uniform() < 0.5 {
                            nbox.min.y
                        } else {
                            nbox.max.y
                        },
                        if rng.uniform() < 0.5 {
                            nbox.min.z
                        } else {
                            nbox.max.z
                        },
                    )
                } else {
                    nbox.min
                        + (nbox.max - nbox.min).component_mul(&Vec3::new(
                            rng.uniform(),
                            rng.uniform(),
                            rng.uniform(),
                        ))
                };
                let dn = d.dot(&n);
                let bound = cone.cosine * d.norm() * n.norm();
                if d.norm() < min_len {
                    continue;
                }
                assert!(
                    !((signs.positive && dn >= bound) || (signs.negative && -dn >= bound)),
                    "case {case}: cut, but d = {d:?}, n = {n:?} lies in the cone"
                );
            }
        }
        assert!(cut > 60 && kept > 60, "cut {cut}, kept {kept}");
    }

    /// The critical cosine of glass in air is `sqrt(1 - 1/1.5^2)`, lowered
    /// by the margin; the inside is dense; equal indices give no cone.
    #[test]
    fn glass_cosine() {
        let c = CriticalCone::new(Ior {
            outside: 1.0,
            inside: 1.5,
        })
        .unwrap();
        let exact = (1.0 - 1.0 / 2.25_f64).sqrt();
        assert!(c.cosine < exact && c.cosine > exact - 2.0 * COSINE_MARGIN);
        assert!(c.sine >= (1.0 - c.cosine * c.cosine).sqrt());
        assert!(c.inside_dense);
        let water_below = CriticalCone::new(Ior {
            outside: 1.333,
            inside: 1.0,
        })
        .unwrap();
        assert!(!water_below.inside_dense);
        let same = Ior {
            outside: 1.2,
            inside: 1.2,
        };
        assert!(CriticalCone::new(same).is_none());
    }
}
