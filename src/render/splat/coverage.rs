//! The share of a raster triangle in each pixel it covers: how a beam's
//! flux is spread over the image.

use crate::math::Float;

/// Calls `f(pixel, fraction)` for each pixel of a `w x h` raster that the
/// triangle `t` (raster coordinates) covers, with the fraction of the
/// triangle's area inside it. A triangle of no area goes a third to the
/// pixel of each corner.
pub fn coverage(t: [(Float, Float); 3], w: u32, h: u32, f: &mut dyn FnMut(u32, Float)) {
    let (wf, hf) = (w as Float, h as Float);
    let inside = |(x, y): (Float, Float)| x >= 0.0 && y >= 0.0 && x < wf && y < hf;
    let index = |(x, y): (Float, Float)| y as u32 * w + x as u32;
    let (x0, x1) = (
        t[0].0.min(t[1].0).min(t[2].0),
        t[0].0.max(t[1].0).max(t[2].0),
    );
    let (y0, y1) = (
        t[0].1.min(t[1].1).min(t[2].1),
        t[0].1.max(t[1].1).max(t[2].1),
    );
    if x1 < 0.0 || y1 < 0.0 || x0 >= wf || y0 >= hf {
        return;
    }
    let (i0, i1) = (x0.floor().max(0.0), x1.floor().min(wf - 1.0));
    let (j0, j1) = (y0.floor().max(0.0), y1.floor().min(hf - 1.0));
    if x0.floor() == x1.floor() && y0.floor() == y1.floor() {
        if inside(t[0]) {
            f(index(t[0]), 1.0);
        }
        return;
    }
    let area = area(&t);
    // Below this the clipped areas are rounding noise (in pixels squared).
    if area <= 1e-12 * (1.0 + (x1 - x0) * (y1 - y0)) {
        for c in t.into_iter().filter(|&c| inside(c)) {
            f(index(c), 1.0 / 3.0);
        }
        return;
    }
    let mut j = j0;
    while j <= j1 {
        let mut i = i0;
        while i <= i1 {
            let a = clipped_area(&t, (i, j), 1.0);
            if a > 0.0 {
                f(j as u32 * w + i as u32, a / area);
            }
            i += 1.0;
        }
        j += 1.0;
    }
}

/// The area of the raster triangle `t`.
pub(super) fn area(t: &[(Float, Float); 3]) -> Float {
    0.5 * ((t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1)).abs()
}

/// The area of triangle `t` inside the square of side `size` with lower
/// corner `(i, j)` (Sutherland-Hodgman clipping against its four sides,
/// then the shoelace formula).
pub(super) fn clipped_area(t: &[(Float, Float); 3], (i, j): (Float, Float), size: Float) -> Float {
    // A triangle clipped by four half-planes keeps at most seven corners
    // (room is left for rounding's slivers).
    let mut poly = [(0.0, 0.0); 16];
    poly[..3].copy_from_slice(t);
    let mut len = 3;
    // Each side as (axis, bound, keep the side above the bound).
    for (axis, bound, above) in [
        (0, i, true),
        (0, i + size, false),
        (1, j, true),
        (1, j + size, false),
    ] {
        let coord = |p: &(Float, Float)| if axis == 0 { p.0 } else { p.1 };
        let keep = |p: &(Float, Float)| (coord(p) >= bound) == above || coord(p) == bound;
        let mut next = [(0.0, 0.0); 16];
        let mut n = 0;
        for k in 0..len.min(14) {
            let (a, b) = (poly[k], poly[(k + 1) % len]);
            if keep(&a) {
                next[n] = a;
                n += 1;
            }
            if keep(&a) != keep(&b) {
                let s = (bound - coord(&a)) / (coord(&b) - coord(&a));
                next[n] = (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1));
                n += 1;
            }
        }
        (poly, len) = (next, n);
        if len < 3 {
            return 0.0;
        }
    }
    0.5 * (0..len)
        .map(|k| {
            let (a, b) = (poly[k], poly[(k + 1) % len]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<Float>()
        .abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Coverage fractions sum to the share of the triangle inside the image
    /// and match each pixel's area computed by brute-force point counting.
    #[test]
    fn coverage_matches_point_counting() {
        let mut rng = crate::math::Pcg32::new(7, 3);
        for _ in 0..50 {
            let t: [(Float, Float); 3] =
                std::array::from_fn(|_| (rng.uniform() * 6.0 - 1.0, rng.uniform() * 6.0 - 1.0));
            let (w, h) = (4u32, 4u32);
            let mut got = [0.0; 16];
            coverage(t, w, h, &mut |i, f| got[i as usize] += f);
            let area = 0.5
                * ((t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1))
                    .abs();
            if area < 1e-3 {
                continue;
            }
            // Point counting on a fine grid.
            let n = 400;
            let mut want = [0.0; 16];
            let cross = |p: (Float, Float), q: (Float, Float), r: (Float, Float)| {
                (q.0 - p.0) * (r.1 - p.1) - (r.0 - p.0) * (q.1 - p.1)
            };
            for a in 0..n {
                for b in 0..n {
                    let x = (a as Float + 0.5) / n as Float * 4.0;
                    let y = (b as Float + 0.5) / n as Float * 4.0;
                    let s = [
                        cross(t[0], t[1], (x, y)),
                        cross(t[1], t[2], (x, y)),
                        cross(t[2], t[0], (x, y)),
                    ];
                    if s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0) {
                        want[(y as usize) * 4 + x as usize] += (4.0 / n as Float).powi(2) / area;
                    }
                }
            }
            for k in 0..16 {
                assert!(
                    (got[k] - want[k]).abs() < 0.02 + 0.02 * want[k],
                    "pixel {k}: {} vs {} for {t:?}",
                    got[k],
                    want[k]
                );
            }
        }
    }

    /// A triangle inside one pixel puts all of itself there; a degenerate one
    /// a third at each corner's pixel.
    #[test]
    fn coverage_of_small_and_flat_triangles() {
        let mut got = [0.0; 9];
        coverage([(1.1, 1.1), (1.5, 1.2), (1.3, 1.8)], 3, 3, &mut |i, f| {
            got[i as usize] += f
        });
        assert_eq!(got[4], 1.0);
        let mut got = [0.0; 9];
        coverage([(0.5, 0.5), (1.5, 1.5), (2.5, 2.5)], 3, 3, &mut |i, f| {
            got[i as usize] += f
        });
        for k in [0, 4, 8] {
            assert!((got[k] - 1.0 / 3.0).abs() < 1e-12);
        }
    }
}
