//! The hierarchies that path cuts traverse: one BVH per specular material
//! and facing (the axis and sign of the geometric normal's largest
//! component, [`facing_classes`]), over those triangles only, with a box of
//! positions and a box of vertex normals per node (Wang et al. 2020, sec.
//! 4; the split by facing is this project's).

use crate::bvh::Bvh;
use crate::interval::Ior;
use crate::math::Aabb;
use crate::scene::{Interaction, Material, Scene};

/// One material's triangles of one facing and their hierarchy.
#[derive(Clone, Debug)]
pub struct MaterialTree {
    /// The material's index in the scene.
    pub material: u32,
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
    /// The tree of each triangle (global id).
    pub tree_of: std::collections::HashMap<u32, u16>,
}

/// The triangles `ids` split by the facing of their geometric normal: the
/// axis and sign of its largest component (six classes, empty ones left
/// out). A tree per facing keeps a slab's top and bottom apart from the
/// root: a node of a tree over both is a column through the slab, and no
/// check cuts a pair of columns, each holding both surfaces.
fn facing_classes(scene: &Scene, ids: &[u32]) -> Vec<Vec<u32>> {
    let mut classes: Vec<Vec<u32>> = vec![Vec::new(); 6];
    for &id in ids {
        let n = scene.triangles[id as usize].geometric_normal_unnormalized();
        let k = (0..3)
            .max_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
            .unwrap_or(0);
        classes[2 * k + usize::from(n[k] < 0.0)].push(id);
    }
    classes.retain(|c| !c.is_empty());
    classes
}

impl SpecularHierarchy {
    /// Builds the trees of `scene` (once per scene).
    pub fn build(scene: &Scene) -> Self {
        let mut trees = Vec::new();
        let mut tree_of = std::collections::HashMap::new();
        for (mi, m) in scene.materials.iter().enumerate() {
            if !m.is_specular() {
                continue;
            }
            let all: Vec<u32> = scene
                .triangles
                .iter()
                .enumerate()
                .filter(|(_, t)| t.material as usize == mi)
                .map(|(i, _)| i as u32)
                .collect();
            for ids in facing_classes(scene, &all) {
                let bvh = Bvh::build_subset(&scene.triangles, &ids);
                let normal_boxes = bvh.normal_bounds(&scene.triangles);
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
                for &id in &ids {
                    tree_of.insert(id, trees.len() as u16);
                }
                trees.push(MaterialTree {
                    material: mi as u32,
                    bvh,
                    normal_boxes,
                    ior,
                    reflects: m.can_reflect(),
                    refracts: m.can_refract(),
                });
            }
        }
        SpecularHierarchy { trees, tree_of }
    }

    /// The number of triangles held.
    pub fn triangle_count(&self) -> usize {
        self.trees.iter().map(|t| t.bvh.len()).sum()
    }
}
