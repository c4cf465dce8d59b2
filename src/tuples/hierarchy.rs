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
                Material::Dielectric { int_ior, ext_ior } => Ior {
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
                trees.push(MaterialTree {
                    material: mi as u32,
                    facing: f as u8,
                    bvh,
                    normal_boxes,
                    ior,
                    reflects: m.can_reflect(),
                    refracts: m.can_refract(),
                });
            }
        }
        SpecularHierarchy { trees }
    }

    /// The number of triangles held.
    pub fn triangle_count(&self) -> usize {
        self.trees.iter().map(|t| t.bvh.len()).sum()
    }
}
