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
    cells(&t, (0.0, 0.0), 1.0, (i0, i1), (j0, j1), &mut |i, j, a| {
        f(j * w + i, a / area)
    });
}

/// Calls `f(i, j, area)` with the area of the triangle `t` inside each
/// cell `(i, j)` of a grid of square cells of side `size` whose cell
/// `(0, 0)` has its lower corner at `origin`, for the cells of columns
/// `i0..=i1` and rows `j0..=j1` (given as whole numbers) that it meets.
/// The triangle is clipped to each row's strip once, and that polygon to
/// each cell of its span of columns (Sutherland-Hodgman, then the shoelace
/// formula): a pixel the triangle misses costs nothing.
pub(super) fn cells(
    t: &[(Float, Float); 3],
    origin: (Float, Float),
    size: Float,
    (i0, i1): (Float, Float),
    (j0, j1): (Float, Float),
    f: &mut dyn FnMut(u32, u32, Float),
) {
    let mut j = j0;
    while j <= j1 {
        let y = origin.1 + j * size;
        let mut row = Poly::new(t);
        row.clip(1, y, true);
        row.clip(1, y + size, false);
        if row.len >= 3 {
            let (lo, hi) = row.span(0);
            let first = ((lo - origin.0) / size).floor().max(i0);
            let last = ((hi - origin.0) / size).floor().min(i1);
            let mut i = first;
            while i <= last {
                let x = origin.0 + i * size;
                let mut cell = row;
                cell.clip(0, x, true);
                cell.clip(0, x + size, false);
                let a = cell.area();
                if a > 0.0 {
                    f(i as u32, j as u32, a);
                }
                i += 1.0;
            }
        }
        j += 1.0;
    }
}

/// A convex polygon of at most 16 corners, clipped in place.
#[derive(Clone, Copy)]
struct Poly {
    p: [(Float, Float); 16],
    len: usize,
}

impl Poly {
    fn new(t: &[(Float, Float); 3]) -> Self {
        let mut p = [(0.0, 0.0); 16];
        p[..3].copy_from_slice(t);
        Poly { p, len: 3 }
    }

    /// Keeps the part with coordinate `axis` at least `bound` (`above`) or
    /// at most `bound`. A triangle clipped by four half-planes keeps at
    /// most seven corners (room is left for rounding's slivers).
    fn clip(&mut self, axis: usize, bound: Float, above: bool) {
        if self.len < 3 {
            return;
        }
        let coord = |p: &(Float, Float)| if axis == 0 { p.0 } else { p.1 };
        let keep = |p: &(Float, Float)| (coord(p) >= bound) == above || coord(p) == bound;
        let mut next = [(0.0, 0.0); 16];
        let mut n = 0;
        let len = self.len;
        for k in 0..len.min(14) {
            let (a, b) = (self.p[k], self.p[(k + 1) % len]);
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
        self.p = next;
        self.len = n;
    }

    /// The least and greatest coordinate `axis` of the corners.
    fn span(&self, axis: usize) -> (Float, Float) {
        self.p[..self.len]
            .iter()
            .map(|p| if axis == 0 { p.0 } else { p.1 })
            .fold((Float::INFINITY, Float::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c), hi.max(c))
            })
    }

    /// The area (shoelace formula); zero below three corners.
    fn area(&self) -> Float {
        if self.len < 3 {
            return 0.0;
        }
        let len = self.len;
        0.5 * (0..len)
            .map(|k| {
                let (a, b) = (self.p[k], self.p[(k + 1) % len]);
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<Float>()
            .abs()
    }
}

/// The area of the raster triangle `t`.
pub(super) fn area(t: &[(Float, Float); 3]) -> Float {
    0.5 * ((t[1].0 - t[0].0) * (t[2].1 - t[0].1) - (t[2].0 - t[0].0) * (t[1].1 - t[0].1)).abs()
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

    /// On a grid of quarter cells offset from the origin, `cells` gives each
    /// cell the area that point counting finds, and nothing outside the
    /// columns and rows asked for.
    #[test]
    fn cells_match_point_counting_on_an_offset_grid() {
        let mut rng = crate::math::Pcg32::new(11, 5);
        let (origin, size) = ((0.3, -0.2), 0.25);
        for _ in 0..50 {
            let t: [(Float, Float); 3] =
                std::array::from_fn(|_| (rng.uniform() * 1.6 - 0.2, rng.uniform() * 1.6 - 0.6));
            let mut got = [0.0; 16];
            cells(&t, origin, size, (0.0, 3.0), (0.0, 3.0), &mut |i, j, a| {
                assert!(
                    i < 4 && j < 4,
                    "cell ({i}, {j}) outside the range asked for"
                );
                got[(j * 4 + i) as usize] += a;
            });
            let n = 200;
            let mut want = [0.0; 16];
            let cross = |p: (Float, Float), q: (Float, Float), r: (Float, Float)| {
                (q.0 - p.0) * (r.1 - p.1) - (r.0 - p.0) * (q.1 - p.1)
            };
            let step = size / n as Float;
            for j in 0..4 {
                for i in 0..4 {
                    for a in 0..n {
                        for b in 0..n {
                            let x = origin.0 + i as Float * size + (a as Float + 0.5) * step;
                            let y = origin.1 + j as Float * size + (b as Float + 0.5) * step;
                            let s = [
                                cross(t[0], t[1], (x, y)),
                                cross(t[1], t[2], (x, y)),
                                cross(t[2], t[0], (x, y)),
                            ];
                            if s.iter().all(|&v| v >= 0.0) || s.iter().all(|&v| v <= 0.0) {
                                want[j * 4 + i] += step * step;
                            }
                        }
                    }
                }
            }
            for k in 0..16 {
                assert!(
                    (got[k] - want[k]).abs() < 2e-3 * size * size,
                    "cell {k}: {} vs {} for {t:?}",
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
