//! The fixed, stratified pattern of sub-pixel sample positions.

use crate::math::{Float, Frame, Vec3};

/// The seed of a seeded estimator whose fixed seed is `base`, in a render
/// of seed `seed` (`--seed`): `base` itself for seed 0 (the default, so
/// that renders stay what they were), else a hash of both (SplitMix64's
/// finalizer), so that every seed draws independent streams.
pub fn derive_seed(base: u64, seed: u64) -> u64 {
    if seed == 0 {
        return base;
    }
    mix64(base ^ mix64(seed.wrapping_add(0x9e37_79b9_7f4a_7c15)))
}

/// SplitMix64's finalizer (Steele et al. 2014): a bijective mix of `z`'s
/// bits, for hashing seeds and points into streams.
pub fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The van der Corput radical inverse of `i` in base 2.
pub fn radical_inverse_2(i: u32) -> Float {
    i.reverse_bits() as Float * (1.0 / 4_294_967_296.0)
}

/// Point `i` of the 2-D Sobol' sequence with a digital shift (each
/// coordinate's 32 bits XORed with `shift`): the first coordinate is the van
/// der Corput radical inverse, the second Sobol's dimension 2 (primitive
/// polynomial `x + 1`, direction numbers `v_1 = 2^31`, `v_j = v_{j-1} ^
/// (v_{j-1} >> 1)`). It is a (0, 2)-sequence (Niederreiter 1992, ch. 4): every
/// block of `2^m` consecutive points starting at a multiple of `2^m` puts
/// exactly one point in each dyadic box of area `2^-m`, of *any* aspect ratio
/// (`2^-a x 2^-(m-a)`), and a digital shift keeps that property. Stronger than
/// a square jittered grid, which guarantees nothing for a thin region.
pub fn sobol_02(i: u32, shift: (u32, u32)) -> (Float, Float) {
    let mut y: u32 = 0;
    let mut v: u32 = 1 << 31;
    let mut bits = i;
    while bits != 0 {
        if bits & 1 == 1 {
            y ^= v;
        }
        bits >>= 1;
        v ^= v >> 1;
    }
    const SCALE: Float = 1.0 / 4_294_967_296.0;
    (
        (i.reverse_bits() ^ shift.0) as Float * SCALE,
        (y ^ shift.1) as Float * SCALE,
    )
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

/// A direction uniform over the cone about `frame.n` whose `1 -
/// cos(theta_max)` is `one_minus_cos` (given, so that a narrow cone keeps
/// its digits), for the uniform numbers `u`: `cos(theta) = 1 - u_0 (1 -
/// cos(theta_max))`, `phi = 2 pi u_1`; density `1 / (2 pi (1 -
/// cos(theta_max)))`.
pub fn uniform_cone(frame: &Frame, one_minus_cos: Float, u: [Float; 2]) -> Vec3 {
    let cos_t = 1.0 - u[0] * one_minus_cos;
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let phi = std::f64::consts::TAU * u[1];
    frame.to_world(Vec3::new(sin_t * phi.cos(), sin_t * phi.sin(), cos_t))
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
    fn sobol_is_a_0_2_sequence() {
        // Every block of 2^m points (m = 8), at offsets 0 and 3 * 2^m, with
        // and without a shift, has exactly one point in each dyadic box of
        // area 2^-m, for every aspect ratio 2^-a x 2^-(m - a).
        let m = 8u32;
        let n = 1u32 << m;
        for (start, shift) in [(0u32, (0u32, 0u32)), (3 * n, (0x9e37_79b9, 0x7f4a_7c15))] {
            let points: Vec<(Float, Float)> =
                (start..start + n).map(|i| sobol_02(i, shift)).collect();
            for a in 0..=m {
                let (nx, ny) = (1usize << a, 1usize << (m - a));
                let mut count = vec![0u32; nx * ny];
                for &(x, y) in &points {
                    assert!((0.0..1.0).contains(&x) && (0.0..1.0).contains(&y));
                    count[(y * ny as Float) as usize * nx + (x * nx as Float) as usize] += 1;
                }
                assert!(count.iter().all(|&c| c == 1), "start {start}, a = {a}");
            }
        }
        // The second coordinate is Sobol's dimension 2, not a copy of the first.
        assert_eq!(sobol_02(1, (0, 0)), (0.5, 0.5));
        assert_eq!(sobol_02(2, (0, 0)), (0.25, 0.75));
        assert_eq!(sobol_02(3, (0, 0)), (0.75, 0.25));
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
