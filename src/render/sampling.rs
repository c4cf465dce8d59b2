//! The fixed, stratified pattern of sub-pixel sample positions.

use crate::math::Float;

/// The van der Corput radical inverse of `i` in base 2.
pub fn radical_inverse_2(i: u32) -> Float {
    i.reverse_bits() as Float * (1.0 / 4_294_967_296.0)
}

/// Sample `i` of `n` inside the unit pixel: the Hammersley point
/// `((i + 1/2) / n, radical_inverse_2(i))`, stratified in both axes; for
/// `n = 1` it is the pixel centre `(1/2, 1/2)`.
pub fn pixel_sample(i: u32, n: u32) -> (Float, Float) {
    if n <= 1 {
        return (0.5, 0.5);
    }
    let x = (i as Float + 0.5) / n as Float;
    let y = radical_inverse_2(i) + 0.5 / n as Float;
    (x, y.fract())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hammersley_is_stratified() {
        for n in [2u32, 4, 8, 16] {
            let mut xs: Vec<usize> = Vec::new();
            let mut ys: Vec<usize> = Vec::new();
            for i in 0..n {
                let (x, y) = pixel_sample(i, n);
                assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
                xs.push((x * n as Float) as usize);
                ys.push((y * n as Float) as usize);
            }
            xs.sort();
            ys.sort();
            let want: Vec<usize> = (0..n as usize).collect();
            assert_eq!(xs, want);
            assert_eq!(ys, want, "n = {n}");
        }
        assert_eq!(pixel_sample(0, 1), (0.5, 0.5));
    }
}
