//! The transport core every estimator shares: how light leaves a light
//! (the scene's lights), how it scatters at a specular surface ([`scatter()`]), and
//! how much a diffuse point seen by the camera adds to a pixel per unit of
//! flux ([`camera`]). The gather, the light-side splat, the light tracer,
//! the photon tuples and the solved paths' contributions are all written
//! against these functions, so a change to the physics is made once.

pub mod camera;
pub mod diffuse;
pub mod glossy;
pub mod microfacet;
pub mod scatter;

pub use camera::{camera_importance, camera_weight};
pub use scatter::{Branch, Carried, branches, fresnel_weight, scatter, shading_correction};
