//! The film: one linear-RGB value per pixel, in the radiance units of the
//! scene (W/(m^2 sr) for lights given in W/sr and lengths in metres).

use crate::math::Rgb;

/// A width x height image of [`Rgb`], row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Film {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row-major.
    pub pixels: Vec<Rgb>,
}

impl Film {
    /// A black film.
    pub fn new(width: u32, height: u32) -> Self {
        Film {
            width,
            height,
            pixels: vec![Rgb::ZERO; width as usize * height as usize],
        }
    }

    /// The pixel at column `x`, row `y`.
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// Mutable pixel at column `x`, row `y`.
    pub fn get_mut(&mut self, x: u32, y: u32) -> &mut Rgb {
        &mut self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// True when every channel of every pixel is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        self.pixels
            .iter()
            .all(|p| p.is_finite() && p.0.iter().all(|&c| c >= 0.0))
    }

    /// Interleaved `f32` RGB, row-major.
    pub fn to_f32(&self) -> Vec<f32> {
        self.pixels
            .iter()
            .flat_map(|p| p.0.map(|c| c as f32))
            .collect()
    }
}
