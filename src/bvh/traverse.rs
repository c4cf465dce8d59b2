//! Ray queries: closest hit and occlusion.
//!
//! The queries walk the 4-wide tree (see `wide`): at a node the ray is
//! tested against all four child boxes at once, the children it meets are
//! sorted by entry distance, the nearest is visited next and the others are
//! pushed with their entry distance; a popped entry farther than the current
//! closest hit is skipped. The slab test (Kay, Kajiya 1986) runs in `f64` on
//! the outward-rounded `f32` boxes (converted exactly) with the inverse
//! direction precomputed, and widens the far distance by `2 gamma_3`
//! (Ize 2013, "Robust BVH Ray Traversal"; Pharr et al., PBRT 3 sec. 3.9) so
//! that rounding never culls a box the ray meets: `near <= far (1 + 2
//! gamma_3)` for `far >= 0`. A zero direction component gives an infinite
//! inverse; the `0 * inf = NaN` of an origin on a slab plane is ignored by
//! the comparisons (`t > near` and `t < far` are false for NaN), i.e. such a
//! ray counts as inside the slab. The skip of a popped entry uses the same
//! widened bound, so it culls only what the box test itself would cull.

use super::Bvh;
use super::triangle::RayTri;
use super::wide::{EMPTY, Wide};
use crate::math::{Float, Ray};
use crate::scene::Triangle;

/// Stack depth of the traversal: each wide node visit pushes at most three
/// entries, and the wide tree is no deeper than the binary tree, whose depth
/// stays below `MAX_SAH_DEPTH + 32 = 88` (see the build).
const STACK: usize = 3 * 96;

/// Wide trees of at most this many levels traverse with a stack of
/// `3 * SHALLOW` entries.
const SHALLOW: u32 = 16;

/// `2 gamma_3 = 6 eps / (1 - 3 eps)` with `eps = 2^-53`: the relative
/// widening of the far slab distance.
const WIDEN: Float = 6.0 * (f64::EPSILON / 2.0) / (1.0 - 3.0 * (f64::EPSILON / 2.0));

/// The widened far distance `t + |t| 2 gamma_3` (monotone in `t`).
#[inline(always)]
fn widen(t: Float) -> Float {
    t + t.abs() * WIDEN
}

/// The closest hit of a ray.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit (in units of `|d|`).
    pub t: Float,
    /// Global id of the triangle hit (index into the build's slice).
    pub tri: u32,
    /// Barycentric of `p1`: the point is `(1-u-v) p0 + u p1 + v p2`.
    pub u: Float,
    /// Barycentric of `p2`.
    pub v: Float,
}

/// The per-ray part of the slab test.
#[derive(Clone, Copy, Debug)]
struct RayBox {
    origin: [Float; 3],
    inv: [Float; 3],
    /// Per axis, the row of [`Wide::b`] met first (the lower bound for a
    /// positive direction) and the row met last.
    rows: [(usize, usize); 3],
}

impl RayBox {
    #[inline]
    fn new(ray: &Ray) -> Self {
        let inv = [1.0 / ray.dir.x, 1.0 / ray.dir.y, 1.0 / ray.dir.z];
        let rows = [0, 1, 2].map(|a| {
            if inv[a].is_sign_negative() {
                (a + 3, a)
            } else {
                (a, a + 3)
            }
        });
        RayBox {
            origin: [ray.origin.x, ray.origin.y, ray.origin.z],
            inv,
            rows,
        }
    }

    /// The entry distances of the ray into the four child boxes of `w`
    /// within `[t0, t1]`, and the bit mask of the children it meets (AVX:
    /// four `f64` lanes; `max_pd(t, near)` returns `near` when `t` is NaN,
    /// as the portable version's comparisons do).
    #[cfg(target_feature = "avx")]
    #[inline(always)]
    fn hits4(&self, w: &Wide, t0: Float, t1: Float) -> ([Float; 4], u32) {
        use core::arch::x86_64::*;
        // SAFETY: AVX is enabled at compile time (this function exists only
        // under `target_feature = "avx"`); the loads read the 16-byte
        // aligned rows of four f32 of `w` (a 64-byte aligned node with
        // 16-byte rows) and the store writes the four f64 of `out`.
        unsafe {
            let mut near = _mm256_set1_pd(t0);
            let mut far = _mm256_set1_pd(t1);
            for a in 0..3 {
                let (first, last) = self.rows[a];
                // The rows are 16-byte aligned arrays of four f32 (the node is
                // 64-byte aligned and the rows are 16 bytes each).
                let lo = _mm256_cvtps_pd(_mm_load_ps(w.b[first].as_ptr()));
                let hi = _mm256_cvtps_pd(_mm_load_ps(w.b[last].as_ptr()));
                let o = _mm256_set1_pd(self.origin[a]);
                let inv = _mm256_set1_pd(self.inv[a]);
                near = _mm256_max_pd(_mm256_mul_pd(_mm256_sub_pd(lo, o), inv), near);
                far = _mm256_min_pd(_mm256_mul_pd(_mm256_sub_pd(hi, o), inv), far);
            }
            let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), far);
            let wide_far = _mm256_add_pd(far, _mm256_mul_pd(abs, _mm256_set1_pd(WIDEN)));
            let mask = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(near, wide_far)) as u32;
            let mut out = [0.0; 4];
            // `out` has room for four f64 (unaligned store).
            _mm256_storeu_pd(out.as_mut_ptr(), near);
            (out, mask)
        }
    }

    /// The portable version of the AVX `hits4` (the same results bit for
    /// bit, checked by a test).
    #[cfg(any(test, not(target_feature = "avx")))]
    #[inline(always)]
    fn hits4_portable(&self, w: &Wide, t0: Float, t1: Float) -> ([Float; 4], u32) {
        let mut near = [t0; 4];
        let mut far = [t1; 4];
        for a in 0..3 {
            let (first, last) = self.rows[a];
            let (lo, hi) = (&w.b[first], &w.b[last]);
            let (o, inv) = (self.origin[a], self.inv[a]);
            for i in 0..4 {
                let tn = (lo[i] as Float - o) * inv;
                let tf = (hi[i] as Float - o) * inv;
                near[i] = if tn > near[i] { tn } else { near[i] };
                far[i] = if tf < far[i] { tf } else { far[i] };
            }
        }
        let mut mask = 0;
        for i in 0..4 {
            mask |= ((near[i] <= widen(far[i])) as u32) << i;
        }
        (near, mask)
    }

    /// Without AVX: the portable version.
    #[cfg(not(target_feature = "avx"))]
    #[inline(always)]
    fn hits4(&self, w: &Wide, t0: Float, t1: Float) -> ([Float; 4], u32) {
        self.hits4_portable(w, t0, t1)
    }
}

/// One pending child: a wide node (`count == 0`) or a leaf's triangles
/// `first..first + count`, with the ray's entry distance into its box.
#[derive(Clone, Copy, Debug)]
struct Entry {
    near: Float,
    child: u32,
    count: u32,
}

impl Bvh {
    /// The closest hit of `ray` with `t_min < t < t_max`, or `None`.
    /// `tris` must be the slice given to the build.
    pub fn intersect(&self, tris: &[Triangle], ray: &Ray) -> Option<Hit> {
        let rt = RayTri::new(ray);
        let mut best = None;
        let mut t_max = ray.t_max;
        debug_assert_eq!(tris.len(), self.source_len, "not the build's slice");
        self.traverse(ray, |k| {
            let p = &self.verts[k];
            if let Some((t, u, v)) = rt.hit(&p[0], &p[1], &p[2], ray.t_min, t_max) {
                t_max = t;
                best = Some(Hit {
                    t,
                    tri: self.ids[k],
                    u,
                    v,
                });
            }
            (false, t_max)
        });
        best
    }

    /// True when `ray` hits any triangle with `t_min < t < t_max` (a shadow
    /// ray). `tris` must be the slice given to the build.
    pub fn occluded(&self, tris: &[Triangle], ray: &Ray) -> bool {
        let rt = RayTri::new(ray);
        let mut hit = false;
        debug_assert_eq!(tris.len(), self.source_len, "not the build's slice");
        self.traverse(ray, |k| {
            let p = &self.verts[k];
            hit = rt.hit(&p[0], &p[1], &p[2], ray.t_min, ray.t_max).is_some();
            (hit, ray.t_max)
        });
        hit
    }

    /// Visits the leaves the ray meets, nearest box first, calling `test` on
    /// each of their triangles (by index `k` into `ids` and `verts`); `test`
    /// returns `(stop, t_max)`: whether to stop and the (possibly shrunk)
    /// upper bound of the ray interval.
    #[inline(always)]
    fn traverse(&self, ray: &Ray, test: impl FnMut(usize) -> (bool, Float)) {
        // The stack is zeroed per ray: the smallest that the tree needs
        // (a full one costs more than a shallow tree's whole traversal).
        if self.wide_depth <= SHALLOW {
            self.traverse_with::<{ 3 * SHALLOW as usize }>(ray, test)
        } else {
            self.traverse_with::<STACK>(ray, test)
        }
    }

    #[inline(always)]
    fn traverse_with<const N: usize>(
        &self,
        ray: &Ray,
        mut test: impl FnMut(usize) -> (bool, Float),
    ) {
        if self.wide.is_empty() {
            return;
        }
        let rb = RayBox::new(ray);
        let mut t_max = ray.t_max;
        let mut stack = [Entry {
            near: 0.0,
            child: 0,
            count: 0,
        }; N];
        let mut sp = 0;
        let mut cur = Entry {
            near: ray.t_min,
            child: 0,
            count: 0,
        };
        loop {
            if cur.count == 0 {
                let w = &self.wide[cur.child as usize];
                let (near, mut mask) = rb.hits4(w, ray.t_min, t_max);
                // The children met, sorted by entry distance (insertion sort).
                let mut hit = [cur; 4];
                let mut k = 0;
                while mask != 0 {
                    let i = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    if w.child[i] == EMPTY {
                        continue;
                    }
                    let e = Entry {
                        near: near[i],
                        child: w.child[i],
                        count: w.count[i],
                    };
                    let mut j = k;
                    while j > 0 && hit[j - 1].near > e.near {
                        hit[j] = hit[j - 1];
                        j -= 1;
                    }
                    hit[j] = e;
                    k += 1;
                }
                if k > 0 {
                    for e in hit[1..k].iter().rev() {
                        stack[sp] = *e;
                        sp += 1;
                    }
                    cur = hit[0];
                    continue;
                }
            } else {
                let first = cur.child as usize;
                for k in first..first + cur.count as usize {
                    let (stop, t) = test(k);
                    if stop {
                        return;
                    }
                    t_max = t;
                }
            }
            // Pop the nearest pending entry the ray can still reach.
            loop {
                if sp == 0 {
                    return;
                }
                sp -= 1;
                cur = stack[sp];
                if cur.near <= widen(t_max) {
                    break;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// The AVX slab test and the portable one agree bit for bit (entry
    /// distances of the boxes met, and the masks), on random boxes, rays with
    /// zero and signed-zero direction components and origins on slab planes.
    #[test]
    fn simd_slab_test_matches_portable() {
        let mut rnd = crate::bvh::xorshift(0x9E37_79B9_7F4A_7C15);
        let mut met = 0;
        for _ in 0..20_000 {
            let mut w = Wide {
                b: [[0.0; 4]; 6],
                child: [0; 4],
                count: [1; 4],
            };
            for i in 0..4 {
                for a in 0..3 {
                    let (x, y) = (
                        (rnd() * 8.0).round() / 4.0 - 1.0,
                        (rnd() * 8.0).round() / 4.0 - 1.0,
                    );
                    w.b[a][i] = x.min(y) as f32;
                    w.b[a + 3][i] = x.max(y) as f32;
                }
            }
            if rnd() < 0.1 {
                w.b[0][3] = f32::INFINITY;
                w.b[3][3] = f32::NEG_INFINITY;
            }
            let c = |r: f64| match (r * 6.0) as u32 {
                0 => 0.0,
                1 => -0.0,
                _ => r * 2.0 - 1.0,
            };
            let d = Vec3::new(c(rnd()), c(rnd()), c(rnd()));
            let o = Vec3::new(
                (rnd() * 8.0).round() / 4.0 - 1.0,
                rnd() * 2.0 - 1.0,
                rnd() - 0.5,
            );
            let (t0, t1) = if rnd() < 0.5 {
                (0.0, f64::INFINITY)
            } else {
                (rnd(), rnd() * 3.0)
            };
            let rb = RayBox::new(&Ray::segment(o, d, t0, t1));
            let (na, ma) = rb.hits4(&w, t0, t1);
            let (np, mp) = rb.hits4_portable(&w, t0, t1);
            assert_eq!(ma, mp, "{o:?} {d:?}");
            for i in 0..4 {
                if ma >> i & 1 == 1 {
                    assert_eq!(na[i].to_bits(), np[i].to_bits());
                    met += 1;
                }
            }
        }
        assert!(met > 5_000, "{met}");
    }
}
