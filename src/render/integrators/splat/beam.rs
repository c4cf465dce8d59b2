//! One corner of a beam traced from the light along every chain of a trie,
//! and what three corners say about one chain.

use crate::math::{Float, Ray, Rgb, Vec3};
use crate::scene::{ChainTrie, Interaction, PointLight, Triangle};
use crate::transport::{self, Carried};
use crate::tuples::walk::Adjacency;

use super::mask::Receiver;
use crate::render::world::{SurfaceHit, World};

/// Where one corner's chain landed.
#[derive(Clone, Copy, Debug)]
pub(super) struct Landing {
    pub chain: u32,
    /// The smooth patches and sides the path met, hashed: corners that
    /// agree on it lie on one smooth piece of the map from directions to
    /// landings.
    pub signature: u64,
    /// Raster position of the landing point (`None` behind the camera).
    pub raster: Option<(Float, Float)>,
    /// Pixel value per unit of emitted flux, occlusion aside: Fresnel
    /// throughput times albedo times the camera's importance; `None` off
    /// the image, behind the camera or on the back side.
    pub weight: Option<Rgb>,
    /// Whether the camera sees the point (`weight` is `Some` and nothing
    /// occludes it).
    pub seen: bool,
    /// The landing point.
    pub point: Vec3,
    /// The smooth patch of the receiver.
    pub patch: u32,
    /// Whether the receiver's reflectance is a texture: `weight` holds its
    /// mean.
    pub textured: bool,
}

impl Landing {
    /// The pixel value per unit of emitted flux where the camera sees the
    /// point.
    pub fn seen_weight(&self) -> Option<Rgb> {
        self.weight.filter(|_| self.seen)
    }
}

/// One traced corner: where each chain lands, and how close the path came
/// to the border of an open mesh.
#[derive(Clone, Debug)]
pub(super) struct Corner {
    pub lands: Vec<Landing>,
    /// The least, over the path's hits, of the distance to a border edge
    /// (an edge with no neighbour) over the path length to that hit: an
    /// angle, in radians, as seen from the light.
    pub margin: Float,
    /// Rays traced for it (segments of its paths).
    pub rays: u32,
}

/// The three corners of a sub-triangle, shared with its neighbours.
pub(super) type Corners = [std::sync::Arc<Corner>; 3];

impl Corner {
    /// The landing of `chain`, if it lands.
    pub fn of(&self, chain: u32) -> Option<&Landing> {
        self.lands.iter().find(|l| l.chain == chain)
    }
}

/// The smooth patch of each triangle: triangles joined across every edge
/// whose two end points carry the same vertex normals on both sides (a
/// mesh's creases, such as a ring's rim or a slab's edges, separate
/// patches). The landing map of a chain is smooth while its path stays on
/// the same patches, so corners that agree on them bound a beam.
pub(super) fn smooth_patches(tris: &[Triangle], adjacency: &Adjacency) -> Vec<u32> {
    fn find(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let up = parent[parent[i as usize] as usize];
            parent[i as usize] = up;
            i = up;
        }
        i
    }
    let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
    for (t, tri) in tris.iter().enumerate() {
        for e in 0..3 {
            let Some(u) = adjacency.neighbour(t as u32, e) else {
                continue;
            };
            let other = &tris[u as usize];
            let same_normal = |i: usize| {
                (0..3).any(|j| other.p[j] == tri.p[i] && other.n[j].dot(&tri.n[i]) > 1.0 - 1e-9)
            };
            if same_normal((e + 1) % 3) && same_normal((e + 2) % 3) {
                let (a, b) = (find(&mut parent, t as u32), find(&mut parent, u));
                parent[a.max(b) as usize] = a.min(b);
            }
        }
    }
    (0..tris.len() as u32)
        .map(|i| find(&mut parent, i))
        .collect()
}

/// Traces corners: the scene, the trie of the chains, and the mesh
/// adjacency for the border test.
pub(super) struct Tracer<'a, 'w> {
    pub world: &'a World<'w>,
    pub trie: &'a ChainTrie,
    pub adjacency: &'a Adjacency,
    /// Each triangle's smooth patch ([`smooth_patches`]).
    pub patches: &'a [u32],
    /// Landing points this far off the image (in pixels) still count as
    /// seen, for beams across the image's border.
    pub margin_px: Float,
}

impl Tracer<'_, '_> {
    /// Traces the chains from `light` through `target` (on the specular
    /// triangle `root`, which must be the first thing the light hits that
    /// way: a corner is accepted by the triangle it hits, not by the
    /// distance, so that of two coincident faces only the one a photon
    /// would hit carries the light), nudged a hair towards the root's
    /// `centroid`, so that corners on an open mesh's border still hit
    /// their root.
    pub fn trace(&self, light: &PointLight, root: u32, centroid: Vec3, target: Vec3) -> Corner {
        self.trace_accepted(light, root, centroid, target)
            .unwrap_or(Corner {
                lands: Vec::new(),
                margin: Float::INFINITY,
                rays: 1,
            })
    }

    /// [`Self::trace`], `None` where the light's ray meets another
    /// triangle than `root` first, or nothing.
    pub fn trace_accepted(
        &self,
        light: &PointLight,
        root: u32,
        centroid: Vec3,
        target: Vec3,
    ) -> Option<Corner> {
        let mut out = Corner {
            lands: Vec::new(),
            margin: Float::INFINITY,
            rays: 1,
        };
        let from = light.position;
        let target = target + (centroid - target) * 1e-7;
        let d = target - from;
        let dist = d.norm();
        if dist <= 0.0 {
            return None;
        }
        let dir = d / dist;
        let hit = self.world.intersect(&Ray::new(from, dir))?;
        if hit.tri != root {
            return None;
        }
        let path = (Rgb::ONE, 0.0, 0xcbf2_9ce4_8422_2325);
        self.walk(hit, dir, path, 0, &mut out);
        Some(out)
    }

    /// The distance from `hit` to the nearest border edge of its triangle
    /// (infinite where it has none).
    fn border_distance(&self, hit: &SurfaceHit) -> Float {
        let tri = &self.world.scene.triangles[hit.tri as usize];
        (0..3)
            .filter(|&e| self.adjacency.neighbour(hit.tri, e).is_none())
            .map(|e| {
                let (a, b) = (tri.p[(e + 1) % 3], tri.p[(e + 2) % 3]);
                let ab = b - a;
                let t = ((hit.p - a).dot(&ab) / ab.norm_squared().max(1e-300)).clamp(0.0, 1.0);
                (hit.p - (a + ab * t)).norm()
            })
            .fold(Float::INFINITY, Float::min)
    }

    /// Follows trie node `node` from `hit`, reached along `dir` with Fresnel
    /// throughput `through`: the light tracer's interactions, with both
    /// branches of a dielectric weighted instead of chosen.
    fn walk(
        &self,
        hit: SurfaceHit,
        dir: Vec3,
        (through, length, signature): (Rgb, Float, u64),
        node: usize,
        out: &mut Corner,
    ) {
        let world = self.world;
        let fc = hit.facing(dir);
        let length = length + hit.t;
        out.margin = out
            .margin
            .min(self.border_distance(&hit) / length.max(1e-300));
        let patch = u64::from(self.patches[hit.tri as usize]);
        let signature =
            (signature ^ (2 * patch + u64::from(fc.front))).wrapping_mul(0x100_0000_01b3);
        let material = world.material(&hit);
        // A texture's mean stands for it here: the splat multiplies each
        // pixel by the texture's own ratio there (`crate::render::albedo`).
        if let Some(albedo) = material.mean_albedo(fc.front) {
            let Some(chain) = self.trie.chain(node as u32) else {
                return;
            };
            let cam = &world.scene.camera;
            let raster = cam.raster(hit.p);
            let m = 1.0 + self.margin_px;
            let on_image = raster.is_some_and(|(x, y)| {
                x > -m && y > -m && x < cam.width as Float + m && y < cam.height as Float + m
            });
            let weight = on_image
                .then(|| transport::camera_importance(world, &hit.p, fc.ng, fc.ns, -fc.d))
                .flatten()
                .map(|w| through * albedo * w);
            let seen = weight.is_some() && world.visible(hit.p + fc.ng * world.eps, cam.origin);
            out.lands.push(Landing {
                chain,
                signature,
                raster,
                weight,
                seen,
                point: hit.p,
                patch: self.patches[hit.tri as usize],
                textured: material.is_textured(),
            });
            return;
        }
        for (k, next) in self.trie.children(node as u32).into_iter().enumerate() {
            let Some(next) = next else { continue };
            let kind = [Interaction::Reflect, Interaction::Refract][k];
            // Under total internal reflection the reflection carries all of it.
            let Some(b) = transport::scatter(material, &fc, kind, Carried::Flux) else {
                continue;
            };
            // Directions that cross the geometric surface the wrong way carry nothing.
            if b.blocked {
                continue;
            }
            let (d, f) = (b.dir, b.weight);
            let t = through * f;
            if t.is_black() {
                continue;
            }
            let ray = world.spawn(hit.p, hit.ng, d);
            out.rays += 1;
            if let Some(h) = world.intersect(&ray) {
                self.walk(h, d, (t, length, signature), next as usize, out);
            }
        }
    }
}

/// The share of `max_edge` below which a beam that the camera sees in part
/// is blended rather than split.
const PART_EDGE: Float = 0.125;

/// What the corners of a beam say about one chain.
// (A value of the moment, matched at once: boxing `Seen` would allocate
// per beam.)
#[allow(clippy::large_enum_variant)]
pub(super) enum Beam {
    /// All three land on one smooth piece in front of the camera, and it
    /// sees at least one.
    Seen(Seen),
    /// All three land on one piece unseen, or none lands.
    Dark,
    /// They disagree.
    Mixed,
}

/// A beam whose corners land on one smooth piece.
pub(super) struct Seen {
    /// The corners' raster positions.
    pub raster: [(Float, Float); 3],
    /// Their weights, occlusion aside (zero on the back side and off the
    /// image).
    pub weight: [Rgb; 3],
    /// Whether each has a weight: on the image (within the tracer's
    /// margin), in front of the camera and facing it.
    pub weighted: [bool; 3],
    /// Whether the camera sees each.
    pub seen: [bool; 3],
    /// Where they landed.
    pub points: [Vec3; 3],
    /// The smooth patch they landed on.
    pub patch: u32,
    /// Whether its reflectance is a texture: `weight` holds its mean.
    pub textured: bool,
}

impl Seen {
    /// True when the camera does not see some corner.
    pub fn part(&self) -> bool {
        self.seen.iter().any(|s| !s)
    }

    /// The widest the beam may be on the image, in pixels, to be splatted
    /// with its corners' own visibility: `max_edge`, or
    /// [`PART_EDGE`] of it when the camera sees it in part.
    pub fn final_edge(&self, max_edge: Float) -> Float {
        max_edge * if self.part() { PART_EDGE } else { 1.0 }
    }

    /// True when the beam is wider than final and a corner has no weight
    /// (off the image, the beam across its border, or facing away from
    /// the camera): spread whole, that corner's zero would dim every pixel
    /// it covers, so its light goes to photons instead.
    pub fn wide_with_unweighted_corner(&self, max_edge: Float) -> bool {
        self.width() > self.final_edge(max_edge) && !self.weighted.iter().all(|&w| w)
    }

    /// Where the beam landed, for [`super::mask`] to tell, pixel by pixel,
    /// where the camera sees it.
    pub fn receiver(&self) -> Receiver {
        Receiver::new(self.patch, &self.points)
    }

    /// The longest edge of the landing triangle on the image, in pixels.
    pub fn width(&self) -> Float {
        let r = &self.raster;
        (0..3)
            .map(|i| {
                let (a, b) = (r[i], r[(i + 1) % 3]);
                (a.0 - b.0).hypot(a.1 - b.1)
            })
            .fold(0.0, Float::max)
    }
}

/// What the corners `c` say about `chain`.
pub(super) fn beam(c: &Corners, chain: u32) -> Beam {
    let l = c.each_ref().map(|v| v.of(chain).copied());
    match l {
        [None, None, None] => Beam::Dark,
        [Some(a), Some(b), Some(d)] if a.signature == b.signature && a.signature == d.signature => {
            let l = [a, b, d];
            if l.iter().all(|x| !x.seen) {
                Beam::Dark
            } else if let [Some(ra), Some(rb), Some(rd)] = l.map(|x| x.raster) {
                Beam::Seen(Seen {
                    raster: [ra, rb, rd],
                    weight: l.map(|x| x.weight.unwrap_or(Rgb::ZERO)),
                    weighted: l.map(|x| x.weight.is_some()),
                    seen: l.map(|x| x.seen),
                    points: l.map(|x| x.point),
                    patch: a.patch,
                    textured: a.textured,
                })
            } else {
                Beam::Mixed
            }
        }
        _ => Beam::Mixed,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::light::solid_angle;

    /// The solid angle of one face of a cube seen from its centre is 4 pi / 6;
    /// its two halves (triangles) sum to it.
    #[test]
    fn solid_angle_of_a_cube_face() {
        let o = Vec3::zeros();
        let (a, b, c, d) = (
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(-1.0, 1.0, 1.0),
        );
        let s = solid_angle(o, &[a, b, c]) + solid_angle(o, &[a, c, d]);
        assert!((s - 4.0 * std::f64::consts::PI / 6.0).abs() < 1e-12, "{s}");
    }
}
