//! # pathcuts
//!
//! A renderer of specular caustics that finds light paths deterministically.
//!
//! The pipeline, one module per stage:
//!
//! 1. [`scene`]: meshes with Phong-interpolated normals, materials, point
//!    lights and a camera, from versioned TOML (or Mitsuba XML) files.
//! 2. [`bvh`]: a bounding volume hierarchy over the triangles, for rays
//!    (closest hit, shadow) and, over the specular triangles, for path cuts.
//! 3. Tuples: which triangle tuples can carry a specular path.
//! 4. [`solve`]: Newton's method on the barycentrics of each tuple's vertices.
//! 5. [`contribution`]: Fresnel factors and the generalized geometric term.
//! 6. [`transport`]: the physics every estimator shares (emission,
//!    specular scattering, the camera's importance).
//! 7. [`render`]: camera paths, direct light, caustics, the film, and image output.
//!
//! [`cli`] holds the subcommands that the `pathcuts` binary dispatches to.
#![warn(missing_docs)]

pub mod bvh;
pub mod cli;
pub mod contribution;
pub mod error;
pub mod interval;
pub mod math;
pub mod render;
pub mod scene;
pub mod settings;
pub mod solve;
pub mod transport;
pub mod tuples;

pub use error::Error;
