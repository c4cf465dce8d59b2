//! What the camera sees in each pixel, at a few points of it: a beam
//! spread whole while several pixels wide puts its light only where the
//! camera sees the beam's receiver, not on the rim of a ring standing in
//! front of the caustic inside it.
//!
//! A beam's corners are tested for visibility one by one, but an occluder's
//! silhouette may cross the beam between them. Each pixel is probed by the
//! camera's rays through its centre and its corners; where they all hit
//! one smooth patch the pixel is *plain* and its centre stands for it,
//! else it is *mixed* and probed on a `SUB x SUB` grid. A wide beam's share
//! of a pixel is then counted only where the probe sees its receiver: on
//! the plane of its landing triangle (within `1e-3` of the depth: an
//! unwelded floor still counts as one), or on its receiver's patch near
//! that plane (a curved receiver). On a mixed pixel each sub-cell's share
//! of the beam is weighed by its own probe, so an edge is resolved to
//! `1 / SUB` pixel. Beams narrower than that keep their corners' own
//! visibility ([`super::Ctx`]'s `splat_beam`).

use rayon::prelude::*;

use crate::math::{Float, Vec3};
use crate::scene::Camera;

use super::coverage::{area, cells};
use crate::render::world::World;

/// Probes per side of a mixed pixel.
pub(super) const SUB: u32 = 4;

/// A probe that hit nothing.
const MISS: u32 = u32::MAX;

/// A probe on the receiver's plane counts within this share of its depth.
const ON_PLANE: Float = 1e-3;

/// A probe on the receiver's own patch counts within this share of its
/// depth from the landing triangle's plane (a chord of a curved receiver).
const ON_PATCH: Float = 0.05;

/// The most memory the probes of a `w x h` image take: every pixel mixed.
pub fn bytes(w: u32, h: u32) -> u64 {
    let probe = std::mem::size_of::<Probe>() as u64;
    u64::from(w) * u64::from(h) * (4 + probe * u64::from(SUB * SUB))
}

/// One camera probe: the smooth patch it hit and how far along the ray
/// (an image buffer, so `f32`).
#[derive(Clone, Copy, Debug)]
struct Probe {
    patch: u32,
    t: f32,
}

/// The probes of every pixel.
pub(super) struct Mask {
    width: u32,
    /// Pixel `i`'s probes are `probes[first[i]..first[i + 1]]`: one (its
    /// centre) for a plain pixel, `SUB * SUB` (row by row) for a mixed one.
    first: Vec<u32>,
    probes: Vec<Probe>,
    rays: u64,
}

/// The receiver of a beam: the smooth patch its corners landed on and the
/// plane of its landing triangle (`n.x = d`; `None` when degenerate).
pub(super) struct Receiver {
    pub patch: u32,
    pub plane: Option<(Vec3, Float)>,
}

impl Receiver {
    /// The receiver of landing points `p` on `patch`.
    pub fn new(patch: u32, p: &[Vec3; 3]) -> Self {
        let n = (p[1] - p[0]).cross(&(p[2] - p[0]));
        let len = n.norm();
        let scale = (p[1] - p[0])
            .norm_squared()
            .max((p[2] - p[0]).norm_squared());
        let plane = (len > 1e-12 * scale && len.is_finite()).then(|| {
            let n = n / len;
            (n, n.dot(&p[0]))
        });
        Receiver { patch, plane }
    }
}

impl Mask {
    /// Probes every pixel of `world`'s camera; `patches` is each
    /// triangle's smooth patch.
    pub fn build(world: &World, patches: &[u32]) -> Self {
        let cam = &world.scene.camera;
        let (w, h) = (cam.width, cam.height);
        let probe = |x: Float, y: Float| match world.intersect(&cam.ray(x, y)) {
            Some(hit) => Probe {
                patch: patches[hit.tri as usize],
                t: hit.t as f32,
            },
            None => Probe {
                patch: MISS,
                t: f32::INFINITY,
            },
        };
        let corners: Vec<u32> = (0..=h)
            .into_par_iter()
            .flat_map_iter(|j| (0..=w).map(move |i| (i, j)))
            .map(|(i, j)| probe(i as Float, j as Float).patch)
            .collect();
        let rows: Vec<(Vec<u32>, Vec<Probe>)> = (0..h)
            .into_par_iter()
            .map(|j| {
                let (mut count, mut out) = (Vec::with_capacity(w as usize), Vec::new());
                for i in 0..w {
                    let centre = probe(i as Float + 0.5, j as Float + 0.5);
                    let at = |a: u32, b: u32| corners[((j + b) * (w + 1) + i + a) as usize];
                    let plain = [at(0, 0), at(1, 0), at(0, 1), at(1, 1)]
                        .iter()
                        .all(|&c| c == centre.patch);
                    if plain {
                        out.push(centre);
                        count.push(1);
                    } else {
                        let s = 1.0 / SUB as Float;
                        for b in 0..SUB {
                            for a in 0..SUB {
                                out.push(probe(
                                    i as Float + (a as Float + 0.5) * s,
                                    j as Float + (b as Float + 0.5) * s,
                                ));
                            }
                        }
                        count.push(SUB * SUB);
                    }
                }
                (count, out)
            })
            .collect();
        let mut first = Vec::with_capacity((w * h + 1) as usize);
        let mut probes = Vec::new();
        for (count, out) in rows {
            let mut at = probes.len() as u32;
            for c in count {
                first.push(at);
                at += c;
            }
            probes.extend(out);
        }
        first.push(probes.len() as u32);
        let rays = corners.len() as u64 + probes.len() as u64;
        Mask {
            width: w,
            first,
            probes,
            rays,
        }
    }

    /// Camera rays traced to build the mask.
    pub fn rays(&self) -> u64 {
        self.rays
    }

    /// The part of `share` (the share of the raster triangle `tri` in pixel
    /// `i`, from [`super::coverage`]) that falls where the camera sees
    /// `receiver`.
    pub fn seen(
        &self,
        cam: &Camera,
        i: u32,
        share: Float,
        tri: &[(Float, Float); 3],
        receiver: &Receiver,
    ) -> Float {
        let (a, b) = (self.first[i as usize], self.first[i as usize + 1]);
        let (px, py) = ((i % self.width) as Float, (i / self.width) as Float);
        let sees = |k: u32, x: Float, y: Float| -> bool {
            sees(cam, &self.probes[k as usize], x, y, receiver)
        };
        if b - a == 1 {
            return if sees(a, px + 0.5, py + 0.5) {
                share
            } else {
                0.0
            };
        }
        let s = 1.0 / SUB as Float;
        let whole = area(tri);
        if whole <= 1e-12 {
            // No area to clip: the probe under the triangle's centroid.
            let cx = (tri[0].0 + tri[1].0 + tri[2].0) / 3.0;
            let cy = (tri[0].1 + tri[1].1 + tri[2].1) / 3.0;
            let sub = |c: Float, p: Float| (((c - p) * SUB as Float) as u32).min(SUB - 1);
            let (u, v) = (sub(cx, px), sub(cy, py));
            let (x, y) = (px + (u as Float + 0.5) * s, py + (v as Float + 0.5) * s);
            return if sees(a + v * SUB + u, x, y) {
                share
            } else {
                0.0
            };
        }
        let mut seen = 0.0;
        let last = (SUB - 1) as Float;
        cells(
            tri,
            (px, py),
            s,
            (0.0, last),
            (0.0, last),
            &mut |u, v, part| {
                let (x, y) = (px + (u as Float + 0.5) * s, py + (v as Float + 0.5) * s);
                if sees(a + v * SUB + u, x, y) {
                    seen += part;
                }
            },
        );
        // The sub-cells' shares of the beam sum to `share`.
        (seen / whole).min(share)
    }
}

/// Whether `probe`, the camera's first hit through raster `(x, y)`, lies on
/// `receiver`.
fn sees(cam: &Camera, probe: &Probe, x: Float, y: Float, receiver: &Receiver) -> bool {
    if probe.patch == MISS {
        return false;
    }
    let Some((n, d)) = receiver.plane else {
        return probe.patch == receiver.patch;
    };
    let ray = cam.ray(x, y);
    let cos = n.dot(&ray.dir);
    if cos.abs() <= 1e-12 {
        return probe.patch == receiver.patch;
    }
    let s = (d - n.dot(&ray.origin)) / cos;
    let off = (Float::from(probe.t) - s).abs();
    off <= ON_PLANE * s.abs() || (probe.patch == receiver.patch && off <= ON_PATCH * s.abs())
}
