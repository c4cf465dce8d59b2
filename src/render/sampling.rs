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

/// The shift of pass `p`'s sample pattern (modulo the pixel): 0 for the
/// first pass, then the R2 low-discrepancy sequence (Roberts 2018, the
/// generalized golden ratio `phi_2 = 1.32471795724...`), so that the
/// passes' patterns interleave instead of repeating.
pub fn pass_offset(p: u32) -> (Float, Float) {
    const A1: Float = 0.754_877_666_246_692_8; // 1 / phi_2
    const A2: Float = 0.569_840_290_998_053_3; // 1 / phi_2^2
    ((p as Float * A1).fract(), (p as Float * A2).fract())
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

    #[test]
    fn pass_offsets_fill_the_pixel() {
        assert_eq!(pass_offset(0), (0.0, 0.0));
        // 64 passes over an 8 x 8 grid of cells: R2 fills 54, where 64
        // independent uniform shifts fill about 40.6 (sd 2.6).
        let mut cells = [false; 64];
        for p in 0..64 {
            let (x, y) = pass_offset(p);
            assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
            cells[(y * 8.0) as usize * 8 + (x * 8.0) as usize] = true;
        }
        let filled = cells.iter().filter(|&&c| c).count();
        assert!(filled >= 50, "{filled} of 64 cells");
    }
}
