//! The scene: triangle meshes with Phong-interpolated normals, materials,
//! point lights and a perspective camera, loaded from versioned TOML scene
//! files with OBJ and PLY meshes.
//!
//! Every mesh is flattened into one array of [`Triangle`]s; a triangle's
//! index in that array is its global id (what `pathcuts info` and the tuple
//! finders print).

pub mod camera;
pub mod chain;
pub mod environment;
pub mod generate;
pub mod light;
pub mod light_points;
pub mod load;
pub mod material;
pub mod mitsuba;
pub mod texture;
mod triangle;

pub use camera::{Camera, FovAxis};
pub use chain::{ChainTrie, ChainType, Interaction};
pub use environment::Environment;
pub use light::{AreaLight, Light, PointLight};
pub use load::{Loaded, load};
pub use material::{Coat, Distribution, Material, MaterialId, Roughness};
pub use texture::Texture;
pub use triangle::Triangle;

use crate::math::{Aabb, Float};

/// One mesh as loaded: a named range of the scene's triangles with one material.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// The name (the file's stem, or the name given in the scene file).
    pub name: String,
    /// Index into [`Scene::materials`].
    pub material: MaterialId,
    /// Global id of the first triangle.
    pub first_triangle: u32,
    /// Number of triangles kept (after dropping degenerate ones).
    pub triangle_count: u32,
    /// Zero-area triangles dropped at load time.
    pub dropped_degenerate: u32,
    /// True when the file had no normals and area-weighted vertex normals
    /// were computed.
    pub computed_normals: bool,
    /// True when the file gave surface coordinates (UV).
    pub texcoords: bool,
}

/// Settings a scene file carries for rendering; the command line overrides them.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Chain types of caustics to render (e.g. `TT`).
    pub chains: Vec<ChainType>,
    /// Whether the scene file names its chains (a TOML `chains` key):
    /// else the render takes every chain up to the depth.
    pub chains_named: bool,
    /// Samples (stratified sub-pixel positions) per pixel.
    pub spp: u32,
    /// Depth limit of the camera's own specular bounces.
    pub max_depth: u32,
    /// The integrator's settings the scene file gives (`[integrator]`).
    pub integrator: crate::settings::IntegratorSettings,
    /// `[integrator] splat`: the directly seen caustics splatted (`true`,
    /// `render --splat`) or gathered (`false`, `--gather`).
    pub splat: Option<bool>,
    /// Hide the emitters the camera sees directly (Mitsuba's integrators'
    /// `hide_emitters`); their reflections stay.
    pub hide_emitters: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        RenderSettings {
            chains: Vec::new(),
            chains_named: false,
            spp: 1,
            max_depth: 8,
            integrator: crate::settings::IntegratorSettings::default(),
            splat: None,
            hide_emitters: false,
        }
    }
}

/// A whole scene, ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// All triangles of all meshes, in mesh order.
    pub triangles: Vec<Triangle>,
    /// Per triangle, the surface coordinates `(u, v)` of its three
    /// corners, parallel to `triangles`; empty when no mesh has any (then
    /// a point's coordinates are its barycentrics, as in Mitsuba).
    pub texcoords: Vec<[[Float; 2]; 3]>,
    /// The meshes, in file order.
    pub meshes: Vec<Mesh>,
    /// Materials, indexed by [`MaterialId`].
    pub materials: Vec<Material>,
    /// Names of the materials, parallel to `materials`.
    pub material_names: Vec<String>,
    /// Lights.
    pub lights: Vec<Light>,
    /// The camera.
    pub camera: Camera,
    /// Render settings from the scene file.
    pub render: RenderSettings,
}

impl Scene {
    /// The box of every triangle.
    pub fn bounds(&self) -> Aabb {
        self.triangles
            .iter()
            .fold(Aabb::EMPTY, |b, t| b.union(&t.bounds()))
    }

    /// The triangles of a specular material (smooth conductors and
    /// dielectrics, mirrors, smooth plastic): the vertices of the chains.
    pub fn specular_triangles(&self) -> impl Iterator<Item = &Triangle> {
        self.triangles
            .iter()
            .filter(|t| self.materials[t.material as usize].is_specular())
    }

    /// The box of the specular triangles (empty without any).
    pub fn specular_bounds(&self) -> Aabb {
        self.specular_triangles()
            .fold(Aabb::EMPTY, |b, t| b.union(&t.bounds()))
    }

    /// True when the scene has a specular triangle (else no chain, no
    /// caustic, and no class of light that starts with one).
    pub fn has_specular(&self) -> bool {
        self.specular_triangles().next().is_some()
    }

    /// The points standing for every light, in light order
    /// ([`Light::points`]).
    pub fn point_lights(&self) -> impl Iterator<Item = &PointLight> {
        self.lights.iter().flat_map(Light::points)
    }

    /// The material of triangle `id`.
    pub fn material_of(&self, id: u32) -> &Material {
        &self.materials[self.triangles[id as usize].material as usize]
    }

    /// The surface coordinates of the point at barycentrics `(u, v)` of
    /// triangle `id`: its corners' coordinates interpolated, or `(u, v)`
    /// itself for a mesh without any (Mitsuba's default).
    pub fn uv(&self, id: u32, u: Float, v: Float) -> [Float; 2] {
        match self.texcoords.get(id as usize) {
            Some(t) => {
                let w = 1.0 - u - v;
                [
                    w * t[0][0] + u * t[1][0] + v * t[2][0],
                    w * t[0][1] + u * t[1][1] + v * t[2][1],
                ]
            }
            None => [u, v],
        }
    }

    /// The mesh holding triangle `id` and the face index within it.
    pub fn locate(&self, id: u32) -> Option<(&Mesh, u32)> {
        self.meshes
            .iter()
            .find(|m| id >= m.first_triangle && id < m.first_triangle + m.triangle_count)
            .map(|m| (m, id - m.first_triangle))
    }
}
