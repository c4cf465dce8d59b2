//! Exact image sums: each pixel channel an integer count of a fixed unit,
//! so that adding contributions is associative. An image is then the same
//! bit for bit however its work was split (threads, rounds, the parts of
//! a render farm) and in whatever order the pieces are added; a float sum
//! is not (`(a + b) + c != a + (b + c)`).
//!
//! A contribution `v` (radiance, in the film's units) adds `round(v / u)`
//! to its pixel's `i128`, where the unit `u = 2^(e - 80)` follows the
//! scene's brightest light (`2^e <= Phi < 2^(e+1)`, `Phi` its flux in
//! the film's units times a steradian): 80 bits below the light's scale
//! and 46 above it, so that a caustic's focus or a millimetre scene fit.
//! The rounding error of one contribution is at most `u / 2`, about
//! `Phi * 4e-25`, far below what an `f32` image holds.
//!
//! Written by hand: no crate offers an exact, order-free sum of floats
//! into an image.

use crate::math::{Float, Rgb};

use super::film::Film;

/// Bits of the unit below the brightest light's scale.
const BELOW: i32 = 80;

/// A width x height image of exact sums, row-major, row 0 at the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExactFilm {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The binary exponent of the unit: a count `c` is `c * 2^exponent`.
    pub exponent: i32,
    /// Per pixel and channel, the sum in units.
    pub sums: Vec<[i128; 3]>,
    /// The first pixel whose sum left the `i128` range or took a value
    /// that is not finite (the image is then not valid).
    pub overflow: Option<usize>,
}

impl ExactFilm {
    /// A black exact film whose unit is `2^exponent`.
    pub fn new(width: u32, height: u32, exponent: i32) -> Self {
        ExactFilm {
            width,
            height,
            exponent,
            sums: vec![[0; 3]; width as usize * height as usize],
            overflow: None,
        }
    }

    /// The exponent of the unit for lights of largest flux `flux` (any
    /// unit; only its binary exponent counts): 80 bits below it.
    pub fn exponent_for(flux: Float) -> i32 {
        let e = if flux.is_finite() && flux > 0.0 {
            flux.log2().floor() as i32
        } else {
            0
        };
        e.clamp(-900, 900) - BELOW
    }

    /// Adds `v` to pixel `i` (each channel rounded to the nearest unit).
    pub fn add(&mut self, i: usize, v: Rgb) {
        let scale = pow2(-self.exponent);
        let mut bad = false;
        for (s, c) in self.sums[i].iter_mut().zip(v.0) {
            let x = (c * scale).round();
            // 2^126: any larger count could overflow the next addition.
            if x.is_nan() || x.abs() >= 8.507_059_173_023_462e37 {
                bad = true;
                continue;
            }
            match s.checked_add(x as i128) {
                Some(t) => *s = t,
                None => bad = true,
            }
        }
        if bad && self.overflow.is_none() {
            self.overflow = Some(i);
        }
    }

    /// Adds every pixel of `film` (of the same size).
    pub fn add_film(&mut self, film: &Film) {
        for (i, p) in film.pixels.iter().enumerate() {
            if !p.is_black() {
                self.add(i, *p);
            }
        }
    }

    /// Adds the sums of `other` (same size and unit): exact, in any order.
    pub fn merge(&mut self, other: &ExactFilm) {
        debug_assert_eq!((self.width, self.height), (other.width, other.height));
        debug_assert_eq!(self.exponent, other.exponent);
        for (i, (s, o)) in self.sums.iter_mut().zip(&other.sums).enumerate() {
            for (a, b) in s.iter_mut().zip(o) {
                match a.checked_add(*b) {
                    Some(t) => *a = t,
                    None => {
                        self.overflow.get_or_insert(i);
                    }
                }
            }
        }
        if let Some(i) = other.overflow {
            self.overflow.get_or_insert(i);
        }
    }

    /// Multiplies every sum by `s` (rounded back to units): a time budget's
    /// rescaling, where exactness across splits is not asked for.
    pub fn scale(&mut self, s: Float) {
        for p in &mut self.sums {
            for c in p.iter_mut() {
                *c = (*c as Float * s).round() as i128;
            }
        }
    }

    /// The image in floats: each sum times the unit.
    pub fn to_film(&self) -> Film {
        let unit = pow2(self.exponent);
        Film {
            width: self.width,
            height: self.height,
            pixels: self
                .sums
                .iter()
                .map(|s| Rgb(s.map(|c| c as Float * unit)))
                .collect(),
        }
    }
}

/// `2^e` for the exponents of a unit (`|e| <= 980`, well inside the
/// normal range), built from its bits: exact, and cheap enough for every
/// contribution.
#[inline]
fn pow2(e: i32) -> Float {
    debug_assert!(e.abs() <= 1000);
    Float::from_bits(((1023 + e) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::rng::Pcg32;

    /// Random contributions added in two orders and split into three
    /// merged parts give the same sums bit for bit, within half a unit
    /// per contribution of the float sum (itself off by up to `n eps` of
    /// the sum).
    #[test]
    fn sums_do_not_depend_on_order_or_split() {
        let mut rng = Pcg32::new(7, 1);
        let e = ExactFilm::exponent_for(100.0);
        let items: Vec<(usize, Rgb)> = (0..5000)
            .map(|_| {
                let i = (rng.uniform() * 16.0) as usize;
                let v = Rgb::new(
                    rng.uniform() * 1e3,
                    rng.uniform() * 1e-9,
                    (rng.uniform() * 40.0).exp2() * 1e-6,
                );
                (i, v)
            })
            .collect();
        let mut forward = ExactFilm::new(4, 4, e);
        let mut reverse = ExactFilm::new(4, 4, e);
        let mut parts = vec![ExactFilm::new(4, 4, e); 3];
        let mut float = Film::new(4, 4);
        for (n, &(i, v)) in items.iter().enumerate() {
            forward.add(i, v);
            parts[n % 3].add(i, v);
            float.pixels[i] += v;
        }
        for &(i, v) in items.iter().rev() {
            reverse.add(i, v);
        }
        let mut merged = ExactFilm::new(4, 4, e);
        for p in parts.iter().rev() {
            merged.merge(p);
        }
        assert_eq!(forward, reverse);
        assert_eq!(forward, merged);
        assert!(forward.overflow.is_none());
        let unit = (e as Float).exp2();
        for (a, b) in forward.to_film().pixels.iter().zip(&float.pixels) {
            for c in 0..3 {
                let err = (a.0[c] - b.0[c]).abs();
                assert!(
                    err <= 5000.0 * unit + 5000.0 * Float::EPSILON * b.0[c],
                    "{} vs {}",
                    a.0[c],
                    b.0[c]
                );
            }
        }
    }

    #[test]
    fn units_are_powers_of_two() {
        for e in [-980, -80, -1, 0, 1, 820] {
            assert_eq!(pow2(e), (e as Float).exp2());
        }
    }

    #[test]
    fn values_past_the_range_are_flagged() {
        let mut f = ExactFilm::new(2, 1, ExactFilm::exponent_for(1.0));
        f.add(0, Rgb::new(1.0, 2.0, 3.0));
        assert!(f.overflow.is_none());
        f.add(1, Rgb::new(Float::NAN, 0.0, 0.0));
        assert_eq!(f.overflow, Some(1));
        let mut g = ExactFilm::new(2, 1, ExactFilm::exponent_for(1.0));
        g.add(0, Rgb::new(1e40, 0.0, 0.0));
        assert_eq!(g.overflow, Some(0));
    }
}
