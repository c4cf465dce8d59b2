//! Linear RGB triples: radiance, irradiance, intensity, reflectance.

use std::ops::{Add, AddAssign, Div, Mul, MulAssign};

use super::Float;

/// A linear-RGB triple. Its unit is that of the quantity it holds
/// (W/sr for a light's intensity, W/m^2 for irradiance, W/(m^2 sr) for
/// radiance, none for a reflectance).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rgb(pub [Float; 3]);

impl Rgb {
    /// Black.
    pub const ZERO: Rgb = Rgb([0.0; 3]);
    /// White (1, 1, 1).
    pub const ONE: Rgb = Rgb([1.0; 3]);

    /// `(r, g, b)`.
    pub const fn new(r: Float, g: Float, b: Float) -> Self {
        Rgb([r, g, b])
    }

    /// `(v, v, v)`.
    pub const fn splat(v: Float) -> Self {
        Rgb([v; 3])
    }

    /// True when every channel is 0.
    pub fn is_black(&self) -> bool {
        self.0.iter().all(|&c| c == 0.0)
    }

    /// True when every channel is finite.
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|c| c.is_finite())
    }

    /// The largest channel.
    pub fn max_channel(&self) -> Float {
        self.0[0].max(self.0[1]).max(self.0[2])
    }

    /// The channel mean.
    pub fn mean(&self) -> Float {
        (self.0[0] + self.0[1] + self.0[2]) / 3.0
    }

    /// Rec. 709 luminance.
    pub fn luminance(&self) -> Float {
        0.2126 * self.0[0] + 0.7152 * self.0[1] + 0.0722 * self.0[2]
    }

    /// Channel-wise map.
    pub fn map(&self, f: impl Fn(Float) -> Float) -> Rgb {
        Rgb([f(self.0[0]), f(self.0[1]), f(self.0[2])])
    }
}

impl Add for Rgb {
    type Output = Rgb;
    fn add(self, o: Rgb) -> Rgb {
        Rgb([self.0[0] + o.0[0], self.0[1] + o.0[1], self.0[2] + o.0[2]])
    }
}

impl AddAssign for Rgb {
    fn add_assign(&mut self, o: Rgb) {
        *self = *self + o;
    }
}

impl Mul for Rgb {
    type Output = Rgb;
    fn mul(self, o: Rgb) -> Rgb {
        Rgb([self.0[0] * o.0[0], self.0[1] * o.0[1], self.0[2] * o.0[2]])
    }
}

impl MulAssign for Rgb {
    fn mul_assign(&mut self, o: Rgb) {
        *self = *self * o;
    }
}

impl Mul<Float> for Rgb {
    type Output = Rgb;
    fn mul(self, s: Float) -> Rgb {
        self.map(|c| c * s)
    }
}

impl MulAssign<Float> for Rgb {
    fn mul_assign(&mut self, s: Float) {
        *self = *self * s;
    }
}

impl Div<Float> for Rgb {
    type Output = Rgb;
    fn div(self, s: Float) -> Rgb {
        self.map(|c| c / s)
    }
}
