//! Ray queries: closest hit and occlusion.
//!
//! Front-to-back traversal with a fixed-size stack: at an interior node the
//! child on the ray's near side of the split axis (by the sign of `d` along
//! it) is visited first and the other pushed. The slab test (Kay, Kajiya
//! 1986) runs in `f64` on the outward-rounded `f32` boxes with the inverse
//! direction precomputed, and widens the far distance by `2 gamma_3`
//! (Ize 2013, "Robust BVH Ray Traversal"; Pharr et al., PBRT 3 sec. 3.9) so
//! that rounding never culls a box the ray meets. A zero direction component
//! gives an infinite inverse; the `0 * inf = NaN` of an origin on a slab plane
//! is ignored by `f64::max`/`min`, i.e. such a ray counts as inside the slab.

use super::triangle::RayTri;
use super::{Bvh, Node};
use crate::math::{Float, Ray};
use crate::scene::Triangle;

/// Stack depth of the traversal: above the deepest tree the build makes
/// (`MAX_SAH_DEPTH + 32`, see the build).
const STACK: usize = 96;

/// `2 gamma_3 = 6 eps / (1 - 3 eps)` with `eps = 2^-53`: the relative
/// widening of the far slab distance.
const WIDEN: Float = 6.0 * (f64::EPSILON / 2.0) / (1.0 - 3.0 * (f64::EPSILON / 2.0));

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
    neg: [bool; 3],
}

impl RayBox {
    #[inline]
    fn new(ray: &Ray) -> Self {
        let inv = [1.0 / ray.dir.x, 1.0 / ray.dir.y, 1.0 / ray.dir.z];
        RayBox {
            origin: [ray.origin.x, ray.origin.y, ray.origin.z],
            inv,
            neg: inv.map(|i| i.is_sign_negative()),
        }
    }

    /// True when the ray meets the node's box within `[t0, t1]` (widened).
    #[inline(always)]
    fn hits(&self, n: &Node, t0: Float, t1: Float) -> bool {
        let (mut near, mut far) = (t0, t1);
        for a in 0..3 {
            let (lo, hi) = if self.neg[a] {
                (n.max[a], n.min[a])
            } else {
                (n.min[a], n.max[a])
            };
            near = ((lo as Float - self.origin[a]) * self.inv[a]).max(near);
            far = ((hi as Float - self.origin[a]) * self.inv[a]).min(far);
        }
        near <= far + far.abs() * WIDEN
    }
}

/// Hints the CPU to load `n` into the cache: the far child is usually
/// visited after the near subtree, by which time its line has arrived.
#[inline(always)]
fn prefetch(n: &Node) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch never faults and has no observable effect; the
    // pointer comes from a reference anyway.
    unsafe {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>((n as *const Node).cast::<i8>());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = n;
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

    /// Visits the leaves the ray meets, front to back, calling `test` on each
    /// of their triangles (by index `k` into `ids` and `verts`); `test` returns `(stop, t_max)`: whether to stop
    /// and the (possibly shrunk) upper bound of the ray interval.
    #[inline(always)]
    fn traverse(&self, ray: &Ray, mut test: impl FnMut(usize) -> (bool, Float)) {
        if self.nodes.is_empty() {
            return;
        }
        let rb = RayBox::new(ray);
        let mut t_max = ray.t_max;
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if rb.hits(n, ray.t_min, t_max) {
                if !n.is_leaf() {
                    let (near, far) = if rb.neg[(n.meta & 3) as usize] {
                        (n.offset as usize, node + 1)
                    } else {
                        (node + 1, n.offset as usize)
                    };
                    prefetch(&self.nodes[far]);
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
                let first = n.offset as usize;
                for k in first..first + n.leaf_len() {
                    let (stop, t) = test(k);
                    if stop {
                        return;
                    }
                    t_max = t;
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }
}
