//! The hierarchies that path cuts traverse: one BVH per specular material
//! and facing (the axis and sign of the geometric normal's largest
//! component, [`facing`]), over those triangles only, with a box of
//! positions and a box of vertex normals per node (Wang et al. 2020, sec.
//! 4; the split by facing is this project's).

use crate::bvh::Bvh;
use crate::interval::Ior;
use crate::math::Aabb;
use crate::scene::{Interaction, Material, Scene, Triangle};

/// One material's triangles of one facing and their hierarchy.
#[derive(Clone, Debug)]
pub struct MaterialTree {
    /// The material's index in the scene.
    pub material: u32,
    /// The [`facing`] of its triangles.
    pub facing: u8,
    /// The hierarchy over the material's triangles (global ids in leaves).
    pub bvh: Bvh,
    /// Per node, the box of every vertex normal below it.
    pub normal_boxes: Vec<Aabb>,
    /// Per node: the box of its triangles' unit geometric normals.
    pub geometric_boxes: Vec<Aabb>,
    /// Indices of refraction (outside = the geometric normal's side).
    pub ior: Ior,
    /// Whether the material reflects.
    pub reflects: bool,
    /// Whether the material refracts.
    pub refracts: bool,
}

impl MaterialTree {
    /// Whether a vertex of `kind` can lie on this material.
    pub fn allows(&self, kind: Interaction) -> bool {
        match kind {
            Interaction::Reflect => self.reflects,
            Interaction::Refract => self.refracts,
        }
    }
}

/// The per-material hierarchies of a scene's specular triangles.
#[derive(Clone, Debug, Default)]
pub struct SpecularHierarchy {
    /// One tree per specular material and facing that has triangles.
    pub trees: Vec<MaterialTree>,
    /// True when every dielectric mesh is closed and every light is outside
    /// them all ([`media_are_closed`]): a light path is then inside a
    /// dielectric material after an odd number of its refractions there,
    /// and path cuts may check on which side of each surface the path
    /// arrives (an unoccluded path always arrives on that side).
    pub closed_media: bool,
}

/// The facing of a triangle: the axis and sign of its geometric normal's
/// largest component, `2 axis + (1 if negative)` (0..6). A tree per
/// material and facing keeps a slab's top and bottom apart from the root:
/// a node of a tree over both is a column through the slab, and no check
/// cuts a pair of columns, each holding both surfaces.
pub fn facing(t: &Triangle) -> u8 {
    let n = t.geometric_normal_unnormalized();
    let k = (0..3)
        .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    (2 * k + usize::from(n[k] < 0.0)) as u8
}

impl SpecularHierarchy {
    /// Builds the trees of `scene` (once per scene).
    pub fn build(scene: &Scene) -> Self {
        let mut trees = Vec::new();
        for (mi, m) in scene.materials.iter().enumerate() {
            if !m.is_specular() {
                continue;
            }
            let ior = match m {
                Material::Dielectric {
                    int_ior, ext_ior, ..
                } => Ior {
                    outside: *ext_ior,
                    inside: *int_ior,
                },
                _ => Ior {
                    outside: 1.0,
                    inside: 1.0,
                },
            };
            let mut classes: Vec<Vec<u32>> = vec![Vec::new(); 6];
            for (i, t) in scene.triangles.iter().enumerate() {
                if t.material as usize == mi {
                    classes[facing(t) as usize].push(i as u32);
                }
            }
            for (f, ids) in classes.iter().enumerate().filter(|(_, c)| !c.is_empty()) {
                let bvh = Bvh::build_subset(&scene.triangles, ids);
                let normal_boxes = bvh.normal_bounds(&scene.triangles);
                let geometric_boxes = bvh.geometric_normal_bounds(&scene.triangles);
                trees.push(MaterialTree {
                    material: mi as u32,
                    facing: f as u8,
                    bvh,
                    normal_boxes,
                    geometric_boxes,
                    ior,
                    reflects: m.can_reflect(),
                    refracts: m.can_refract(),
                });
            }
        }
        SpecularHierarchy {
            trees,
            closed_media: media_are_closed(scene),
        }
    }

    /// The number of triangles held.
    pub fn triangle_count(&self) -> usize {
        self.trees.iter().map(|t| t.bvh.len()).sum()
    }
}

/// True when every dielectric mesh is closed (see [`borders_covered`]) and
/// oriented outwards ([`oriented_outwards`]), and every light lies outside each
/// dielectric material's volume: rays from the light along three fixed
/// directions each cross that material's triangles an even number of
/// times. A light inside, or a ray that grazes an edge, makes it false,
/// which only turns the check off.
pub fn media_are_closed(scene: &Scene) -> bool {
    let dielectric = |t: &crate::scene::Triangle| {
        matches!(
            scene.materials[t.material as usize],
            Material::Dielectric { .. }
        )
    };
    let adjacency = super::walk::Adjacency::build(&scene.triangles);
    if !borders_covered(scene, &adjacency, &dielectric)
        || !oriented_outwards(scene, &adjacency, &dielectric)
    {
        return false;
    }
    let dirs = [
        crate::math::Vec3::new(0.3141, 0.8123, 0.4911),
        crate::math::Vec3::new(-0.6021, 0.2339, -0.7637),
        crate::math::Vec3::new(0.1732, -0.9511, 0.2566),
    ];
    scene.point_lights().all(|light| {
        (0..scene.materials.len()).all(|m| {
            let counts: Vec<usize> = dirs
                .iter()
                .map(|d| {
                    let ray = crate::math::Ray::new(light.position, d.normalize());
                    scene
                        .triangles
                        .iter()
                        .filter(|t| t.material as usize == m && dielectric(t))
                        .filter(|t| {
                            crate::bvh::intersect_triangle(&ray, &t.p[0], &t.p[1], &t.p[2])
                                .is_some()
                        })
                        .count()
                })
                .collect();
            counts.iter().all(|c| c % 2 == 0)
        })
    })
}

/// True when every edge of a dielectric triangle without an exact twin (a
/// triangle of the same mesh and material across it) is covered by such
/// unmatched edges lying along it: the mesh is closed, T-junctions allowed
/// (a slab whose fine top meets a coarse bottom along its sides). The test
/// compares unmatched edges pairwise: more than 4,000 of them answer false,
/// which only turns the check off.
fn borders_covered(
    scene: &Scene,
    adjacency: &super::walk::Adjacency,
    dielectric: &dyn Fn(&crate::scene::Triangle) -> bool,
) -> bool {
    let mut open: Vec<(u32, crate::math::Vec3, crate::math::Vec3)> = Vec::new();
    for (i, t) in scene.triangles.iter().enumerate() {
        if !dielectric(t) {
            continue;
        }
        for e in 0..3 {
            if adjacency.neighbour(i as u32, e).is_none() {
                open.push((t.mesh, t.p[(e + 1) % 3], t.p[(e + 2) % 3]));
            }
        }
    }
    if open.len() > 4_000 {
        return false;
    }
    open.iter().enumerate().all(|(i, &(mesh, a, b))| {
        let ab = b - a;
        let len = ab.norm();
        if len == 0.0 {
            return true;
        }
        let tol = 1e-9 * len.max(1.0);
        // The other unmatched edges of the mesh on the segment's line: their
        // overlaps with it add up to its length.
        let covered: f64 = open
            .iter()
            .enumerate()
            .filter(|&(j, &(m, _, _))| j != i && m == mesh)
            .filter_map(|(_, &(_, c, d))| {
                let t = [c, d].map(|p| (p - a).dot(&ab) / (len * len));
                let on_line = [c, d]
                    .iter()
                    .zip(t)
                    .all(|(p, t)| (a + ab * t - p).norm() <= tol);
                on_line.then(|| (t[0].max(t[1]).min(1.0) - t[0].min(t[1]).max(0.0)).max(0.0) * len)
            })
            .sum();
        (covered - len).abs() <= 1e-6 * len
    })
}

/// True when every dielectric mesh's geometric normals point outwards: each
/// edge shared with a neighbour is traversed in opposite directions by the
/// two triangles (a consistent winding), and the mesh's signed volume
/// `sum p0 . (p1 x p2) / 6` is positive.
fn oriented_outwards(
    scene: &Scene,
    adjacency: &super::walk::Adjacency,
    dielectric: &dyn Fn(&crate::scene::Triangle) -> bool,
) -> bool {
    let tris = &scene.triangles;
    let consistent = tris
        .iter()
        .enumerate()
        .filter(|(_, t)| dielectric(t))
        .all(|(i, t)| {
            (0..3).all(|e| {
                let Some(n) = adjacency.neighbour(i as u32, e) else {
                    return true;
                };
                let (a, b) = (t.p[(e + 1) % 3], t.p[(e + 2) % 3]);
                let q = &tris[n as usize].p;
                (0..3).any(|k| q[k] == b && q[(k + 1) % 3] == a)
            })
        });
    let mut volume = vec![0.0; scene.meshes.len()];
    for t in tris.iter().filter(|t| dielectric(t)) {
        if let Some(v) = volume.get_mut(t.mesh as usize) {
            *v += t.p[0].dot(&t.p[1].cross(&t.p[2])) / 6.0;
        }
    }
    let meshes: std::collections::BTreeSet<u32> = tris
        .iter()
        .filter(|t| dielectric(t))
        .map(|t| t.mesh)
        .collect();
    consistent
        && meshes
            .iter()
            .all(|&m| volume.get(m as usize).is_some_and(|v| *v > 0.0))
}
