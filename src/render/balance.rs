//! The balance heuristic between the two estimators of a closed room's
//! diffuse interreflection: the camera's paths with next-event estimation
//! and the light tracer's connections to the camera (Veach 1997, sec. 9.2;
//! the two end strategies of bidirectional path tracing, `s = 1` and
//! `t = 1`).
//!
//! A path `x_1 ... x_n` (`n >= 2` diffuse vertices, `x_1` seen directly,
//! `x_n` next to a point light at `y`) is sampled by both:
//!
//! - **the camera's paths**: `x_1` by the pixel samples, with the density
//!   per unit area `p_E(x_1) = P |w_o.n_g| / (d^2 A_p cos^3 theta_c)` for
//!   `P` paths per pixel ([`crate::transport::camera_density`]), then
//!   bounces towards the light, and the connection to `y` at `x_n`;
//! - **the light tracer**: `x_n` by the photons, with the density
//!   `p_L(x_n) = (N / Omega) |w_i.n_g| / |y - x_n|^2` for `N` photons
//!   uniform over the emission cone of solid angle `Omega`
//!   ([`crate::render::light_paths::emission_cone`]), then bounces towards
//!   the camera, and the connection to the eye at `x_1`.
//!
//! Between the ends both bounce with the cosine lobe, in opposite
//! directions: along a path of diffuse vertices the two densities of each
//! edge are equal (`cos_i cos_j / (pi r^2)` either way), and the ratio of
//! the strategies' densities is that of their ends. Each estimate is
//! weighted by its share, `w_E = p_E / (p_E + p_L)` and `w_L = 1 - w_E`.
//! Any weights that sum to one over the strategies for each path keep the
//! sum unbiased, as both sample every path of the class; roulette, the
//! guide's cones and the specular vertices between make these the balance
//! heuristic's only approximately. The camera's paths take a near-light
//! bounce (the ceiling above a lamp, whose next-event estimate is a
//! firefly), the light tracer the points the eye sees densely.
//!
//! Paths from any other light (an area emitter, the environment) are the
//! camera's alone: `p_L = 0`.

use crate::math::{Aabb, Float, Vec3};
use crate::render::light_paths::emission_cone;
use crate::render::world::World;
use crate::scene::PointLight;

/// The counts of the two strategies ([`crate::render::indirect::Indirect::balance`]).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Balance {
    /// The camera's paths per pixel, `P`.
    pub paths: Float,
    /// Photons per point light over its emission cone, `N`.
    pub photons: Float,
    /// The scene's box, whose bounding sphere the photons are aimed at.
    #[serde(skip)]
    pub bounds: Aabb,
}

impl Balance {
    /// `p_E(x)`, the camera's paths' density at a point `x` seen directly
    /// (m^-2; zero where the camera does not face it).
    pub fn camera_density(&self, world: &World, x: &Vec3, ng: Vec3) -> Float {
        crate::transport::camera_density(world, x, ng).map_or(0.0, |p| self.paths * p)
    }

    /// `p_L(x)`, the photons' density at their first landing `x` from
    /// `light` (m^-2), as the light tracer aims them: uniform over the
    /// cone of the scene's bounding sphere.
    pub fn light_density(&self, light: &PointLight, x: &Vec3, ng: Vec3) -> Float {
        let to = light.position - x;
        let d2 = to.norm_squared();
        if d2 == 0.0 {
            return 0.0;
        }
        let (_, cos_max) = emission_cone(light.position, Some(self.bounds));
        let solid_angle = std::f64::consts::TAU * (1.0 - cos_max);
        let cos = (to.dot(&ng) / d2.sqrt()).abs();
        self.photons / solid_angle * cos / d2
    }

    /// The light tracer's share `p_L / (p_L + p_E)` of a path with these
    /// end densities (zero where neither samples it).
    pub fn light_share(light: Float, camera: Float) -> Float {
        let sum = light + camera;
        if sum > 0.0 { light / sum } else { 0.0 }
    }
}
