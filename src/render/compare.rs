//! Image comparison: RMSE, relMSE and relative bias, and a false-colour
//! error image.

use crate::math::{Float, Rgb};

use super::film::Film;

/// The offset of relMSE's denominator, `b^2 + RELMSE_OFFSET`, which keeps
/// dark pixels from dominating: the measure `pathcuts compare`, the tests
/// and the bench scripts (`bench/field`, `bench/mitsuba/references.py`)
/// report.
pub const RELMSE_OFFSET: Float = 0.01;

/// One term of relMSE: `(a - b)^2 / (m^2 + RELMSE_OFFSET)`, with `m` the
/// value the error is relative to (the reference `b`, or a mean).
pub fn relmse_term(a: Float, b: Float, m: Float) -> Float {
    (a - b) * (a - b) / (m * m + RELMSE_OFFSET)
}

/// Differences between an image `a` and a reference `b`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// `sqrt(mean (a - b)^2)` over pixels and channels.
    pub rmse: Float,
    /// `mean (a - b)^2 / (b^2 + 0.01)` over pixels and channels.
    pub relmse: Float,
    /// Relative bias over the pixels where `b`'s luminance exceeds the
    /// threshold: `sum (a - b) / sum b` of luminance there, i.e. the mean of
    /// per-pixel relative biases weighted by the reference's energy. 0 when
    /// no pixel passes.
    pub bias: Float,
    /// Pixels above the threshold.
    pub pixels_above: u64,
}

/// Compares `a` with reference `b` (same size required).
pub fn compare(a: &Film, b: &Film, threshold: Float) -> Result<Metrics, String> {
    if a.width != b.width || a.height != b.height {
        return Err(format!(
            "image sizes differ: {}x{} vs {}x{}",
            a.width, a.height, b.width, b.height
        ));
    }
    let n = (a.pixels.len() * 3) as Float;
    let (mut se, mut rel, mut diff, mut sum, mut above) = (0.0, 0.0, 0.0, 0.0, 0u64);
    for (pa, pb) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..3 {
            let d = pa.0[c] - pb.0[c];
            se += d * d;
            rel += relmse_term(pa.0[c], pb.0[c], pb.0[c]);
        }
        let lb = pb.luminance();
        if lb > threshold {
            diff += pa.luminance() - lb;
            sum += lb;
            above += 1;
        }
    }
    Ok(Metrics {
        rmse: (se / n).sqrt(),
        relmse: rel / n,
        bias: if sum > 0.0 { diff / sum } else { 0.0 },
        pixels_above: above,
    })
}

/// A false-colour image of the signed relative error `(a - b) / (b + eps)`
/// of luminance: blue where `a` is darker, red where brighter, black where
/// they agree; saturated at +-`scale`.
pub fn error_image(a: &Film, b: &Film, scale: Float) -> Film {
    let mut out = Film::new(a.width, a.height);
    for (o, (pa, pb)) in out.pixels.iter_mut().zip(a.pixels.iter().zip(&b.pixels)) {
        let e = (pa.luminance() - pb.luminance()) / (pb.luminance() + 1e-2);
        let t = (e / scale).clamp(-1.0, 1.0);
        *o = if t >= 0.0 {
            Rgb::new(t, 0.0, 0.0)
        } else {
            Rgb::new(0.0, 0.0, -t)
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_known_images() {
        let mut b = Film::new(2, 1);
        b.pixels = vec![Rgb::splat(1.0), Rgb::splat(0.0)];
        let mut a = b.clone();
        a.pixels[0] = Rgb::splat(1.1);
        let m = compare(&a, &b, 0.5).unwrap();
        // Squared errors: 3 channels of 0.01 over 6 values.
        assert!((m.rmse - (0.03f64 / 6.0).sqrt()).abs() < 1e-12);
        assert!((m.relmse - 0.03 / 1.01 / 6.0).abs() < 1e-12);
        assert!((m.bias - 0.1).abs() < 1e-12);
        assert_eq!(m.pixels_above, 1);
        assert!(compare(&a, &Film::new(1, 1), 0.0).is_err());
    }
}
