//! The pinhole camera's importance: what one unit of flux landing on a
//! diffuse point adds to the pixel that sees it.

use crate::math::{Float, Vec3};
use crate::render::world::World;

/// The pixel value per unit of flux times albedo landing at `x` (normals
/// on the arrival side, `wi` towards where the light came from):
///
/// `W = (1 / pi) (|w_i.n_s| / |w_i.n_g|) |w_o.n_g| / (d^2 A_p cos^3 theta_c)`,
///
/// the Lambertian BRDF, the shading-normal correction of Veach (1997, eq.
/// 5.17) for light arriving from the light side, and the pinhole's
/// importance per unit area at distance `d` off the axis by `theta_c`
/// (`A_p` the area of a pixel on the image plane at unit distance). `None`
/// where the camera does not see `x` (behind it, from the back side, or
/// occluded). The image bounds are not checked.
pub fn camera_weight(world: &World, x: &Vec3, ng: Vec3, ns: Vec3, wi: Vec3) -> Option<Float> {
    let w = camera_importance(world, x, ng, ns, wi)?;
    let cam = &world.scene.camera;
    world.visible(*x + ng * world.eps, cam.origin).then_some(w)
}

/// [`camera_weight`] without the occlusion test: `None` only behind the
/// camera or from the back side. For estimators that resolve visibility
/// themselves (the splat's per-pixel visibility).
pub fn camera_importance(world: &World, x: &Vec3, ng: Vec3, ns: Vec3, wi: Vec3) -> Option<Float> {
    let cam = &world.scene.camera;
    let to_eye = cam.origin - x;
    let d2 = to_eye.norm_squared();
    let wo = to_eye / d2.sqrt();
    let cos_go = wo.dot(&ng);
    if cos_go <= 0.0 || wo.dot(&ns) <= 0.0 {
        return None;
    }
    let cos_c = (-wo).dot(&cam.forward);
    if cos_c <= 0.0 {
        return None;
    }
    let correction = ns.dot(&wi).abs() / ng.dot(&wi).abs().max(1e-300);
    Some(
        std::f64::consts::FRAC_1_PI * correction * cos_go
            / (d2 * cam.pixel_area() * cos_c * cos_c * cos_c),
    )
}
