//! False-colour images of the caustic work per pixel (`render
//! --false-color`): Newton iterations or accepted solutions per camera
//! sample, the talk's comparison images of where a cost function loses
//! solutions.

use crate::math::{Float, Rgb};

use super::film::Film;

/// What a false-colour image shows per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FalseColor {
    /// Newton trial steps per camera sample, over all tuples and lights.
    Iterations,
    /// Accepted (visible, contributing) solutions per camera sample.
    Solutions,
}

/// Per-pixel counts, averaged over the pixel's samples.
#[derive(Clone, Debug)]
pub struct CountImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// One count per pixel, row-major.
    pub counts: Vec<Float>,
}

/// A perceptually ordered map of `t` in [0, 1] to colour (dark blue, through
/// magenta and orange, to pale yellow: a piecewise-linear approximation of
/// matplotlib's "inferno"); 0 is black.
pub fn inferno(t: Float) -> Rgb {
    const STOPS: [[Float; 3]; 6] = [
        [0.0, 0.0, 0.016],
        [0.258, 0.039, 0.406],
        [0.576, 0.149, 0.404],
        [0.865, 0.317, 0.227],
        [0.988, 0.647, 0.039],
        [0.988, 1.0, 0.643],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * (STOPS.len() - 1) as Float;
    let i = (s.floor() as usize).min(STOPS.len() - 2);
    let f = s - i as Float;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    Rgb([0, 1, 2].map(|c| a[c] + f * (b[c] - a[c])))
}

impl CountImage {
    /// The largest count (0 for an empty image).
    pub fn max(&self) -> Float {
        self.counts.iter().copied().fold(0.0, Float::max)
    }

    /// The 99th percentile of the non-zero counts (0 when all are zero):
    /// the default top of the colour scale, so that a few outlying pixels
    /// do not darken the rest.
    pub fn robust_max(&self) -> Float {
        let mut v: Vec<Float> = self.counts.iter().copied().filter(|&c| c > 0.0).collect();
        if v.is_empty() {
            return 0.0;
        }
        v.sort_by(Float::total_cmp);
        v[((v.len() - 1) as Float * 0.99).round() as usize]
    }

    /// The counts mapped through [`inferno`], scaled so that `scale`
    /// ([`CountImage::robust_max`] when `None`) and above is the brightest
    /// colour. The film's values are display colours in [0, 1], not radiance.
    pub fn to_film(&self, scale: Option<Float>) -> Film {
        let s = scale.unwrap_or_else(|| self.robust_max()).max(1e-300);
        let mut film = Film::new(self.width, self.height);
        for (p, &c) in film.pixels.iter_mut().zip(&self.counts) {
            *p = inferno(c / s);
        }
        film
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_map_is_monotone_in_luminance_and_clamped() {
        let mut last = -1.0;
        for i in 0..=100 {
            let l = inferno(i as Float / 100.0).luminance();
            assert!(l > last, "not increasing at {i}");
            last = l;
        }
        assert_eq!(inferno(-1.0), inferno(0.0));
        assert_eq!(inferno(2.0), inferno(1.0));
        assert_eq!(inferno(Float::NAN), inferno(0.0));
    }

    #[test]
    fn an_outlier_does_not_set_the_scale() {
        let mut counts = vec![1.0; 200];
        counts[0] = 1000.0;
        let img = CountImage {
            width: 200,
            height: 1,
            counts,
        };
        assert_eq!(img.robust_max(), 1.0);
        assert_eq!(img.to_film(None).pixels[5], inferno(1.0));
    }

    #[test]
    fn the_largest_count_is_the_brightest_pixel() {
        let img = CountImage {
            width: 3,
            height: 1,
            counts: vec![0.0, 2.0, 4.0],
        };
        let f = img.to_film(None);
        assert_eq!(f.pixels[2], inferno(1.0));
        assert_eq!(f.pixels[1], inferno(0.5));
        assert_eq!(f.pixels[0], inferno(0.0));
    }
}
