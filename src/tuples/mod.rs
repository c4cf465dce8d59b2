//! Stage 1: which triangle tuples can carry a specular chain between a
//! light and a shading point.
//!
//! Every finder hands out tuples of global triangle ids, light side first,
//! one per specular vertex of the chain type:
//! - [`brute`]: every tuple that survives exact plane-side tests (the oracle);
//! - [`path_cuts`]: a traversal of [`hierarchy`] pruned by interval and
//!   affine bounds, with [`refine`] (barycentric branch and bound at leaf
//!   tuples, the `refined` variant) and [`tile`] (one traversal per pixel
//!   tile, a re-test per pixel);
//! - [`photons`]: the tuples of photons landing near the point, with
//!   [`walk`] moving a tuple's vertex across an edge where Newton converged
//!   just outside its triangle;
//! - [`hybrid`]: photons and path cuts together (their union, or path cuts
//!   seeded by photons).

pub mod brute;
pub mod hierarchy;
pub mod hybrid;
pub mod path_cuts;
pub mod photons;
pub mod refine;
pub mod tile;
pub mod walk;

pub use brute::BruteForce;
pub use hierarchy::SpecularHierarchy;
pub use hybrid::{HybridCounters, HybridMode, HybridStats, HybridTuples};
pub use path_cuts::{PathCutStats, PathCuts};
pub use photons::{NewtonStart, PhotonOptions, PhotonStats, PhotonTuples, RENDER_PHOTONS};
pub use tile::TileTuples;
pub use walk::Adjacency;

use crate::scene::{Interaction, Scene};

/// The triangles that can hold each kind of specular vertex.
#[derive(Clone, Debug, Default)]
pub struct Candidates {
    /// Triangles whose material reflects (conductors, mirrors, dielectrics).
    pub reflect: Vec<u32>,
    /// Triangles whose material refracts (dielectrics).
    pub refract: Vec<u32>,
}

impl Candidates {
    /// Sorts the scene's triangles by what their material can do.
    pub fn of(scene: &Scene) -> Self {
        let mut c = Candidates::default();
        for (i, t) in scene.triangles.iter().enumerate() {
            let m = &scene.materials[t.material as usize];
            if m.can_reflect() {
                c.reflect.push(i as u32);
            }
            if m.can_refract() {
                c.refract.push(i as u32);
            }
        }
        c
    }

    /// The candidates for one interaction.
    pub fn for_kind(&self, kind: Interaction) -> &[u32] {
        match kind {
            Interaction::Reflect => &self.reflect,
            Interaction::Refract => &self.refract,
        }
    }
}
