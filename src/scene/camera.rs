//! A pinhole perspective camera.

use crate::math::{Float, Ray, Vec3};

/// Which image axis the field of view spans.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// The longer image side.
    Larger,
    /// The shorter image side.
    Smaller,
    /// The image diagonal.
    Diagonal,
}

impl FovAxis {
    /// Parses `x`, `y`, `larger`, `smaller`, `diagonal` (Mitsuba's names).
    pub fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "x" => FovAxis::X,
            "y" => FovAxis::Y,
            "larger" => FovAxis::Larger,
            "smaller" => FovAxis::Smaller,
            "diagonal" => FovAxis::Diagonal,
            _ => return None,
        })
    }
}

/// A pinhole camera looking from `origin` towards `target`.
///
/// Raster coordinates `(x, y)` run over `[0, width] x [0, height]`, `y` down;
/// pixel `(i, j)` covers `[i, i+1] x [j, j+1]`. The image plane at distance 1
/// spans `[-tan_x, tan_x] x [-tan_y, tan_y]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub origin: Vec3,
    /// Unit viewing direction.
    pub forward: Vec3,
    /// Unit right vector in the image.
    pub right: Vec3,
    /// Unit up vector in the image.
    pub up: Vec3,
    /// Field of view in degrees along `fov_axis`.
    pub fov: Float,
    /// The axis `fov` spans.
    pub fov_axis: FovAxis,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    tan_x: Float,
    tan_y: Float,
}

/// Errors in camera parameters.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum CameraError {
    /// fov outside (0, 180).
    #[error("field of view {0} is outside (0, 180) degrees")]
    Fov(Float),
    /// Resolution zero or too large.
    #[error("resolution {0}x{1} is outside 1..={MAX_RESOLUTION} per side")]
    Resolution(u32, u32),
    /// origin == target, up parallel to the view, or non-finite values.
    #[error("camera frame is degenerate: {0}")]
    Frame(&'static str),
}

/// The largest image side accepted.
pub const MAX_RESOLUTION: u32 = 16384;

impl Camera {
    /// A camera at `origin` looking at `target` with the given `up` hint.
    pub fn look_at(
        origin: Vec3,
        target: Vec3,
        up: Vec3,
        fov: Float,
        fov_axis: FovAxis,
        width: u32,
        height: u32,
    ) -> Result<Self, CameraError> {
        if !(fov > 0.0 && fov < 180.0) {
            return Err(CameraError::Fov(fov));
        }
        if width == 0 || height == 0 || width > MAX_RESOLUTION || height > MAX_RESOLUTION {
            return Err(CameraError::Resolution(width, height));
        }
        if !(crate::math::is_finite(&origin)
            && crate::math::is_finite(&target)
            && crate::math::is_finite(&up))
        {
            return Err(CameraError::Frame("non-finite origin, target or up"));
        }
        let d = target - origin;
        if d.norm() == 0.0 {
            return Err(CameraError::Frame("origin equals target"));
        }
        let forward = d.normalize();
        let r = forward.cross(&up);
        if r.norm() < 1e-9 * up.norm().max(1e-300) {
            return Err(CameraError::Frame(
                "up is parallel to the viewing direction",
            ));
        }
        let right = r.normalize();
        let true_up = right.cross(&forward);
        let mut cam = Camera {
            origin,
            forward,
            right,
            up: true_up,
            fov,
            fov_axis,
            width,
            height,
            tan_x: 0.0,
            tan_y: 0.0,
        };
        cam.set_resolution(width, height)?;
        Ok(cam)
    }

    /// Changes the resolution, keeping the field of view along its axis.
    pub fn set_resolution(&mut self, width: u32, height: u32) -> Result<(), CameraError> {
        if width == 0 || height == 0 || width > MAX_RESOLUTION || height > MAX_RESOLUTION {
            return Err(CameraError::Resolution(width, height));
        }
        self.width = width;
        self.height = height;
        let (w, h) = (width as Float, height as Float);
        let t = (self.fov.to_radians() * 0.5).tan();
        let (tx, ty) = match self.fov_axis {
            FovAxis::X => (t, t * h / w),
            FovAxis::Y => (t * w / h, t),
            FovAxis::Larger if w >= h => (t, t * h / w),
            FovAxis::Larger => (t * w / h, t),
            FovAxis::Smaller if w <= h => (t, t * h / w),
            FovAxis::Smaller => (t * w / h, t),
            FovAxis::Diagonal => {
                let d = (w * w + h * h).sqrt();
                (t * w / d, t * h / d)
            }
        };
        self.tan_x = tx;
        self.tan_y = ty;
        Ok(())
    }

    /// Half-extent of the image plane at distance 1, horizontally and vertically.
    pub fn tan_half_fov(&self) -> (Float, Float) {
        (self.tan_x, self.tan_y)
    }

    /// The primary ray through raster position `(x, y)`; its direction is unit length.
    pub fn ray(&self, x: Float, y: Float) -> Ray {
        let sx = (2.0 * x / self.width as Float - 1.0) * self.tan_x;
        let sy = (1.0 - 2.0 * y / self.height as Float) * self.tan_y;
        let d = (self.forward + self.right * sx + self.up * sy).normalize();
        Ray::new(self.origin, d)
    }

    /// Projects a world point to raster coordinates; `None` behind the camera
    /// or outside the image.
    pub fn project(&self, p: Vec3) -> Option<(Float, Float)> {
        let (x, y) = self.raster(p)?;
        if x < 0.0 || y < 0.0 || x >= self.width as Float || y >= self.height as Float {
            return None;
        }
        Some((x, y))
    }

    /// The raster coordinates of a world point, inside the image or not;
    /// `None` behind the camera.
    pub fn raster(&self, p: Vec3) -> Option<(Float, Float)> {
        let d = p - self.origin;
        let z = d.dot(&self.forward);
        if z <= 0.0 {
            return None;
        }
        let sx = d.dot(&self.right) / z / self.tan_x;
        let sy = d.dot(&self.up) / z / self.tan_y;
        Some((
            (sx + 1.0) * 0.5 * self.width as Float,
            (1.0 - sy) * 0.5 * self.height as Float,
        ))
    }

    /// Area of the image plane at distance 1 covered by one pixel.
    pub fn pixel_area(&self) -> Float {
        4.0 * self.tan_x * self.tan_y / (self.width as Float * self.height as Float)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-computed case: a 4x2 camera at the origin looking down -z with
    /// a 90 degree horizontal fov. Pixel (0, 0)'s centre is raster (0.5, 0.5):
    /// sx = (2*0.5/4 - 1) * 1 = -0.75, sy = (1 - 2*0.5/2) * 0.5 = 0.25,
    /// direction normalize(-0.75, 0.25, -1).
    #[test]
    fn ray_directions_hand_computed() {
        let cam = Camera::look_at(
            Vec3::zeros(),
            Vec3::new(0.0, 0.0, -1.0),
            Vec3::new(0.0, 1.0, 0.0),
            90.0,
            FovAxis::X,
            4,
            2,
        )
        .unwrap();
        let r = cam.ray(0.5, 0.5);
        let want = Vec3::new(-0.75, 0.25, -1.0).normalize();
        assert!((r.dir - want).norm() < 1e-14, "{:?}", r.dir);
        let c = cam.ray(2.0, 1.0);
        assert!((c.dir - Vec3::new(0.0, 0.0, -1.0)).norm() < 1e-14);
        let (x, y) = cam.project(Vec3::new(-0.75, 0.25, -1.0) * 3.0).unwrap();
        assert!((x - 0.5).abs() < 1e-12 && (y - 0.5).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_parameters() {
        let mk = |fov, w, h, t: Vec3| {
            Camera::look_at(Vec3::zeros(), t, Vec3::y(), fov, FovAxis::X, w, h)
        };
        let t = Vec3::new(0.0, 0.0, -1.0);
        assert!(matches!(mk(0.0, 4, 4, t), Err(CameraError::Fov(_))));
        assert!(matches!(mk(180.0, 4, 4, t), Err(CameraError::Fov(_))));
        assert!(matches!(mk(f64::NAN, 4, 4, t), Err(CameraError::Fov(_))));
        assert!(matches!(
            mk(45.0, 0, 4, t),
            Err(CameraError::Resolution(..))
        ));
        assert!(matches!(
            mk(45.0, 4, 16385, t),
            Err(CameraError::Resolution(..))
        ));
        assert!(matches!(
            mk(45.0, 4, 4, Vec3::zeros()),
            Err(CameraError::Frame(_))
        ));
        assert!(matches!(
            mk(45.0, 4, 4, Vec3::y()),
            Err(CameraError::Frame(_))
        ));
    }
}
