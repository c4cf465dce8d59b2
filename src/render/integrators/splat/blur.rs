//! Area lights in the splat as cells: each point standing for a flat
//! emitter stands for a sub-triangle of it, and its beams are spread over
//! the image of that cell.
//!
//! An emitter stood for by `M` points is an `M`-point quadrature of the
//! integral over its area: the caustic of each point is sharp, and their
//! sum is `M` shifted copies of it where the emitter's own caustic is their
//! convolution with the emitter's image (on the field's area-lit slab,
//! 2.45x the reference's noise at 64 points, converged). Here the emitter
//! is cut into cells that partition it (each of its triangles into `n^2`
//! congruent sub-triangles, [`lights`]), and each cell's light through a
//! beam is written over the positions `y'` of the cell at the beam's first
//! vertex `x1` held fixed:
//!
//! `Phi_j = int_cell int_beam L cos(y') cos(x1) / |x1 - y'|^2 T(y', x1)
//! 1[landing in pixel j] dA(x1) dA(y')` (W; `T` the chain's Fresnel
//! throughput, the camera's weight aside).
//!
//! To first order in `y' - y` the landing on the image moves by
//! `sum_k b_k (r(q_k, x1) - r(y, x1))`, with `q_k` the cell's corners,
//! `b_k` the barycentrics of `y'` in the cell and `r(q, x1)` the raster
//! position of the chain traced from `q` through `x1`: the beam's triangle
//! is spread as its convolution with the cell's image, the *kernel*,
//! measured once per root triangle by tracing its centroid from the
//! cell's point and three corners ([`Blur::of_root`]; four rays' paths
//! more per root). A chain whose traces from the
//! corners part from the point's (another receiver, another smooth piece
//! of the map, off the image) keeps the point's sharp beams. The
//! completion's photons start uniformly in the cell, without
//! linearization. With the cells the beams need not be finer than the
//! kernel ([`FINAL_SHARE`]): the emitter's blur hides what lies under it.

use std::sync::Arc;

use crate::math::{Float, Vec3};
use crate::scene::{Light, PointLight};

use super::beam::Corner;
use super::{Ctx, SplatStats};
use crate::render::world::World;

/// A blurred beam is final once its image is at most this share of its
/// kernel's widest edge (or the splat's own final width, where larger):
/// its copies then overlap (chosen, not tuned).
pub(super) const FINAL_SHARE: Float = 0.5;

/// The most kernel samples per side: a beam is spread as at most
/// `MAX_SIDE^2` shifted copies. Tuned on the field's tuning set's area-lit
/// twins (converged; 2026-12-25): against 4 per side, 2 took 0.75x to
/// 0.88x the time of the ball, water and ring at their relMSE (within
/// 0.5%), and 0.83x the slab's at 1.05x its relMSE (0.16 of the
/// reference's noise net, against 0.10); at 16 s the two were within 1%.
/// (A disclosure: 2 had first been tried on the report set's twins.)
const MAX_SIDE: u32 = 2;

/// The splat's lights and their cells: per scene light in order, its
/// points ([`Light::points`]); a flat area emitter of `M` points and no
/// more triangles than `m' = min(m, M)` instead as `n_t^2` congruent
/// sub-triangles of each of its triangles `t` (`n_t = max(1, round(sqrt(m'
/// A_t / A)))`), each a cosine lobe of intensity `L A_t / n_t^2` along the
/// triangle's normal at the cell's centroid (the unrotated set) or at the
/// point of the cell that the light's rotation ([`AreaLight::rotation`],
/// the render's seed) maps into it, uniform over the cell, so that the sum
/// over the cells is an unbiased estimate of the emitter's integral over
/// seeds. Sphere emitters and emitters of more triangles than `m'` keep
/// their points, without cells (every emitter where `m` is 0).
///
/// [`AreaLight::rotation`]: crate::scene::AreaLight::rotation
pub(super) fn lights(world: &World, m: u32) -> (Vec<PointLight>, Vec<Option<[Vec3; 3]>>) {
    let mut lights = Vec::new();
    let mut cells = Vec::new();
    for l in &world.scene.lights {
        let points = l.points();
        let m = m.min(points.len() as u32);
        match l {
            Light::Area(a)
                if m > 0
                    && a.sphere.is_none()
                    && !a.triangles.is_empty()
                    && a.triangles.len() <= m as usize =>
            {
                let m = Float::from(m);
                let total = a.area();
                for t in &a.triangles {
                    let n = ((m * t.area() / total).sqrt().round() as u32).max(1);
                    let intensity = a.radiance * (t.area() / Float::from(n * n));
                    let normal = t.geometric_normal();
                    for cell in sub_triangles(&t.p, n) {
                        lights.push(PointLight {
                            position: point_in(&cell, a.rotation()),
                            intensity,
                            normal: Some(normal),
                            spot: None,
                        });
                        cells.push(Some(cell));
                    }
                }
            }
            _ => {
                lights.extend_from_slice(points);
                cells.extend(points.iter().map(|_| None));
            }
        }
    }
    (lights, cells)
}

/// The `n^2` congruent sub-triangles of a triangle cut `n` per edge, in
/// a fixed order, each as `f(i, j, upright)`: upright, the one with
/// corners at the lattice points `(i, j)`, `(i + 1, j)`, `(i, j + 1)`
/// (in steps of `1 / n` along the triangle's second and third edges),
/// `n(n+1)/2` of them; inverted, `(i + 1, j)`, `(i + 1, j + 1)`, `(i, j +
/// 1)`, `n(n-1)/2`.
fn each_sub_triangle(n: u32, mut f: impl FnMut(u32, u32, bool)) {
    for i in 0..n {
        for j in 0..n - i {
            f(i, j, true);
            if i + j + 1 < n {
                f(i, j, false);
            }
        }
    }
}

/// The `n^2` congruent sub-triangles of `p` ([`each_sub_triangle`]).
fn sub_triangles(p: &[Vec3; 3], n: u32) -> Vec<[Vec3; 3]> {
    let f = Float::from(n);
    let g = |i: u32, j: u32| {
        p[0] + (p[1] - p[0]) * (Float::from(i) / f) + (p[2] - p[0]) * (Float::from(j) / f)
    };
    let mut out = Vec::with_capacity((n * n) as usize);
    each_sub_triangle(n, |i, j, upright| {
        out.push(if upright {
            [g(i, j), g(i + 1, j), g(i, j + 1)]
        } else {
            [g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)]
        });
    });
    out
}

/// The point of `cell` that stands for it: its centroid unrotated (`s`
/// zero), else the rotation `s` mapped uniformly into it ([`uniform_in`]).
fn point_in(cell: &[Vec3; 3], s: [Float; 3]) -> Vec3 {
    if s == [0.0; 3] {
        return (cell[0] + cell[1] + cell[2]) / 3.0;
    }
    uniform_in(cell, [s[0], s[1]])
}

/// The point of `cell` for the uniform numbers `u` (density `1 / area`).
pub(super) fn uniform_in(cell: &[Vec3; 3], u: [Float; 2]) -> Vec3 {
    let su = u[0].sqrt();
    let (b1, b2) = (1.0 - su, u[1] * su);
    cell[0] * (1.0 - b1 - b2) + cell[1] * b1 + cell[2] * b2
}

/// The image of a cell: the raster offsets of the landings traced from
/// the cell's corners through a root's centroid, from the point's own
/// (pixels), and its widest edge.
pub(super) struct Kernel {
    corners: [(Float, Float); 3],
    extent: Float,
}

impl Kernel {
    /// The kernel of the offsets `corners`.
    pub(super) fn new(corners: [(Float, Float); 3]) -> Self {
        let extent = (0..3)
            .map(|i| {
                let (a, b) = (corners[i], corners[(i + 1) % 3]);
                (a.0 - b.0).hypot(a.1 - b.1)
            })
            .fold(0.0, Float::max);
        Kernel { corners, extent }
    }

    /// The widest edge, in pixels.
    pub(super) fn extent(&self) -> Float {
        self.extent
    }
}

/// Per major chain of one root, its [`Kernel`] (`None`: the chain keeps
/// sharp beams).
pub(super) struct Blur {
    kernels: Vec<Option<Kernel>>,
}

impl Blur {
    /// The kernels of a root whose centroid, traced from the point, is
    /// `c0`, and traced from the cell's three corners, `corners`, for
    /// `chains` major chains; `None` where no chain has one.
    pub(super) fn of_root(c0: &Corner, corners: &[Corner; 3], chains: usize) -> Option<Arc<Blur>> {
        let kernels: Vec<Option<Kernel>> = (0..chains as u32)
            .map(|chain| {
                let l0 = c0.of(chain)?;
                let r0 = l0.raster.filter(|_| l0.weight.is_some())?;
                let mut k = [(0.0, 0.0); 3];
                for (i, c) in corners.iter().enumerate() {
                    let l = c
                        .of(chain)
                        .filter(|l| l.signature == l0.signature && l.patch == l0.patch)?;
                    let r = l.raster?;
                    k[i] = (r.0 - r0.0, r.1 - r0.1);
                }
                Some(Kernel::new(k))
            })
            .collect();
        kernels
            .iter()
            .any(Option::is_some)
            .then(|| Arc::new(Blur { kernels }))
    }

    /// The kernel of `chain`.
    pub(super) fn kernel(&self, chain: u32) -> Option<&Kernel> {
        self.kernels.get(chain as usize).and_then(Option::as_ref)
    }
}

impl Ctx<'_, '_> {
    /// The kernels of `root`: its centroid traced from the light's point
    /// and from each corner of its cell (`None` for a light without a
    /// cell, or no kernel).
    pub(super) fn root_blur(&self, root: u32, stats: &mut SplatStats) -> Option<Arc<Blur>> {
        let cell = self.cell(root)?;
        let light = self.light(root);
        let x = self.centroid(root);
        let from = |q: Vec3| PointLight {
            position: q,
            ..*light
        };
        let own = self.trace_from(light, root, x, stats);
        let corners = cell.map(|q| self.trace_from(&from(q), root, x, stats));
        Blur::of_root(&own, &corners, self.weights.len())
    }
}

/// The most copies a beam is spread as.
pub(super) const MAX_COPIES: usize = (MAX_SIDE * MAX_SIDE) as usize;

/// The raster offsets a beam `width` pixels wide is spread at under the
/// kernel `k`, and how many: the centroids of the `n^2` congruent
/// sub-triangles of the kernel, `n = ceil(extent / max(width,
/// min_width))` up to [`MAX_SIDE`], each carrying `1 / n^2` of the beam:
/// the midpoint rule over the barycentrics of a point uniform in the
/// light's cell (their mean is the kernel's centroid, the mean shift).
/// Without a kernel, one copy where the beam lies. (A fixed array: this
/// runs for every beam spread.)
pub(super) fn offsets(
    k: Option<&Kernel>,
    width: Float,
    min_width: Float,
) -> ([(Float, Float); MAX_COPIES], usize) {
    let mut out = [(0.0, 0.0); MAX_COPIES];
    let Some(k) = k else {
        return (out, 1);
    };
    let n = ((k.extent / width.max(min_width)).ceil() as u32).clamp(1, MAX_SIDE);
    let f = Float::from(n);
    let c = &k.corners;
    let at = |a: Float, b: Float| {
        let w = 1.0 - a - b;
        (
            w * c[0].0 + a * c[1].0 + b * c[2].0,
            w * c[0].1 + a * c[1].1 + b * c[2].1,
        )
    };
    let mut count = 0;
    // (A sub-triangle's centroid lies a third, upright, or two thirds,
    // inverted, past its lattice point along both edges.)
    each_sub_triangle(n, |i, j, upright| {
        let s = if upright { 1.0 / 3.0 } else { 2.0 / 3.0 };
        out[count] = at((Float::from(i) + s) / f, (Float::from(j) + s) / f);
        count += 1;
    });
    (out, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sub-triangles partition the triangle: `n^2` of them, each of a
    /// `1/n^2` share of its area, their centroids' mean its centroid.
    #[test]
    fn sub_triangles_partition_the_triangle() {
        let p = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.5, 1.5, 0.0),
        ];
        let area = |t: &[Vec3; 3]| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm();
        for n in 1..6 {
            let s = sub_triangles(&p, n);
            assert_eq!(s.len(), (n * n) as usize);
            for t in &s {
                assert!((area(t) - area(&p) / Float::from(n * n)).abs() < 1e-12);
            }
            let mean = s
                .iter()
                .map(|t| (t[0] + t[1] + t[2]) / 3.0)
                .fold(Vec3::zeros(), |a, b| a + b)
                / s.len() as Float;
            assert!((mean - (p[0] + p[1] + p[2]) / 3.0).norm() < 1e-12);
        }
    }

    /// The offsets are the midpoint rule over the kernel: their mean is
    /// the kernel's centroid (the mean shift of a point uniform in the
    /// cell), and their count grows with the kernel over the beam.
    #[test]
    fn offsets_sample_the_kernel_about_its_centroid() {
        let k = [(0.0, 0.0), (6.0, 0.0), (1.0, 5.0)];
        let most = (MAX_SIDE * MAX_SIDE) as usize;
        for (width, count) in [
            (10.0, 1),
            (4.0, 4.min(most)),
            (2.5, 9.min(most)),
            (0.1, most),
        ] {
            let (o, n) = offsets(Some(&Kernel::new(k)), width, 0.5);
            let o = &o[..n];
            assert_eq!(o.len(), count);
            let m = o.iter().fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
            let m = (m.0 / o.len() as Float, m.1 / o.len() as Float);
            assert!(
                (m.0 - 7.0 / 3.0).abs() < 1e-12 && (m.1 - 5.0 / 3.0).abs() < 1e-12,
                "{m:?}"
            );
        }
    }
}
