//! Point lights.

use crate::math::{Rgb, Vec3};

/// An isotropic point light: position (scene units) and radiant intensity
/// `I` in W/sr per RGB channel. The irradiance at distance `d` facing the
/// light is `I / d^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Intensity, W/sr.
    pub intensity: Rgb,
}
