//! Adaptive pixel refinement: deterministic quadtree supersampling where a
//! pass's pixels disagree with their neighbours.
//!
//! A caustic is smooth almost everywhere, but it has edges (where a tuple's
//! triangles end, where a shadow begins) and folds (where two solutions
//! merge and the irradiance grows as `1/sqrt(d)` towards the fold, d the
//! distance to it). A fixed pattern of n samples per pixel integrates a
//! pixel crossed by an edge with an RMS error of order `n^(-3/4)`
//! (stratified), and pays for the worst pixel everywhere. Here, after a
//! pass, the pixels that are off the line through their two neighbours
//! along a row, column or diagonal ([`off_line`], a second difference: a
//! smooth gradient passes, an edge or a fold does not) are integrated again
//! over a quadtree of cells: a cell is split into four when its sample is
//! off the line through its neighbours' (across the pixel's border, the
//! pass's values), down to cells of `2^-levels` of the pixel side, and the
//! pixel is the area-weighted sum of the leaves (the midpoint rule, second
//! order where the image is smooth). The samples then go along the edges
//! and folds (adaptive supersampling after Whitted 1980 and Mitchell 1987,
//! with a second-difference test instead of a contrast test), so an edge
//! pixel's error falls as the finest cell's side at a cost that grows as
//! its inverse.
//!
//! Everything is a function of the pass's own image and fixed sample
//! positions (cell centres shifted by the pass offset), so the image does not
//! depend on the thread count.

use crate::math::{Float, Rgb};

use super::caustics::{CausticStats, Caustics};
use super::film::Film;

use super::{RenderOptions, TileDone, World};

/// Settings of adaptive refinement (`pathcuts render --adaptive L`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Adaptive {
    /// The finest cells are `2^-levels` of a pixel side (1..=8).
    pub levels: u32,
    /// A value is off the line through its neighbours when a channel's
    /// distance from that line exceeds `threshold` times the largest of the
    /// three plus the image's mean luminance (relative, with a floor, so
    /// that dark pixels are not refined for differences far below what a
    /// relative error sees).
    pub threshold: Float,
}

impl Default for Adaptive {
    fn default() -> Self {
        Adaptive {
            levels: 4,
            threshold: 0.05,
        }
    }
}

/// Work of refinement, summed over tiles and passes.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct AdaptiveStats {
    /// Pixels re-integrated over a quadtree.
    pub pixels: u64,
    /// Camera samples the quadtrees took.
    pub samples: u64,
    /// Cells split.
    pub splits: u64,
    /// Rounds of flagging done ([`ROUNDS`] at most per pass).
    pub rounds: u64,
}

impl AdaptiveStats {
    /// Adds `o`'s counts.
    pub fn merge(&mut self, o: &AdaptiveStats) {
        self.pixels += o.pixels;
        self.samples += o.samples;
        self.splits += o.splits;
        self.rounds += o.rounds;
    }
}

/// True when `a` and `b` differ by more than `threshold` in some channel,
/// relative to the larger of the two plus `floor`:
/// `|a_c - b_c| > threshold (max(a_c, b_c) + floor)`.
pub fn differs(a: Rgb, b: Rgb, threshold: Float, floor: Float) -> bool {
    (0..3).any(|c| (a.0[c] - b.0[c]).abs() > threshold * (a.0[c].max(b.0[c]) + floor))
}

/// The floor of [`differs`] and [`off_line`] for an image: a tenth of its
/// mean luminance (as relMSE's `b^2 + 0.01` is for an image of mean about
/// 1), at least a tiny positive value, so that a black image refines
/// nothing.
pub fn floor_of(film: &Film) -> Float {
    let n = film.pixels.len().max(1) as Float;
    (0.1 * film.pixels.iter().map(|p| p.luminance()).sum::<Float>() / n).max(1e-12)
}

/// True when `v` at `x` is off the line through `(xa, a)` and `(xb, b)`
/// by more than `threshold` times the largest of the three plus `floor`
/// in some channel: a second difference, which a smooth gradient passes
/// (the midpoint rule integrates it to second order) and an edge or a fold
/// does not.
pub fn off_line(
    v: Rgb,
    x: Float,
    (a, xa): (Rgb, Float),
    (b, xb): (Rgb, Float),
    threshold: Float,
    floor: Float,
) -> bool {
    let t = (x - xa) / (xb - xa);
    (0..3).any(|c| {
        let p = a.0[c] + (b.0[c] - a.0[c]) * t;
        (v.0[c] - p).abs() > threshold * (v.0[c].max(a.0[c]).max(b.0[c]) + floor)
    })
}

/// A known value with its coordinate along the axis tested (pixel units).
type Known = Option<(Rgb, Float)>;

/// The values of a batch of film positions (pixel units).
type Evaluate<'a> = dyn FnMut(&[(Float, Float)]) -> Vec<Rgb> + 'a;

/// [`off_line`] through the neighbours on both sides (`a`, `b`) where both
/// are known; at a border, through the two on one side (`a` and `a2`, the
/// next one out, or `b` and `b2`); [`differs`] from the one neighbour where
/// only one is; false where none is.
fn bends(
    v: Rgb,
    x: Float,
    (a, a2): (Known, Known),
    (b, b2): (Known, Known),
    (threshold, floor): (Float, Float),
) -> bool {
    match (a, b, a2, b2) {
        (Some(a), Some(b), _, _) => off_line(v, x, a, b, threshold, floor),
        (Some(a), None, Some(a2), _) => off_line(v, x, a, a2, threshold, floor),
        (None, Some(b), _, Some(b2)) => off_line(v, x, b, b2, threshold, floor),
        (Some((n, _)), None, None, _) | (None, Some((n, _)), _, None) => {
            differs(v, n, threshold, floor)
        }
        (None, None, _, _) => false,
    }
}

/// The pixels to refine: those off the line through their two neighbours
/// along a row, a column or a diagonal ([`off_line`]; at the image's
/// border, through the two on the inner side).
pub fn flag(film: &Film, threshold: Float, floor: Float) -> Vec<bool> {
    let (w, h) = (film.width as i64, film.height as i64);
    let at = |x: i64, y: i64, t: Float| {
        ((0..w).contains(&x) && (0..h).contains(&y)).then(|| (film.get(x as u32, y as u32), t))
    };
    let mut out = vec![false; film.pixels.len()];
    for y in 0..h {
        for x in 0..w {
            let v = film.get(x as u32, y as u32);
            out[(y * w + x) as usize] =
                [(1, 0), (0, 1), (1, 1), (1, -1)].iter().any(|&(dx, dy)| {
                    let a = (at(x - dx, y - dy, -1.0), at(x - 2 * dx, y - 2 * dy, -2.0));
                    let b = (at(x + dx, y + dy, 1.0), at(x + 2 * dx, y + 2 * dy, 2.0));
                    // A diagonal with fewer than two neighbours is left to the
                    // row and the column, which see the same border.
                    let two = [a.0, a.1, b.0, b.1].iter().filter(|n| n.is_some()).count() >= 2;
                    (dx == 0 || dy == 0 || two) && bends(v, 0.0, a, b, (threshold, floor))
                });
        }
    }
    out
}

/// The level a pixel's quadtree starts at for `spp` samples per pixel in
/// the base pass: the first with more cells than `spp` (4 cells for 1 spp,
/// 16 for 4), so that refinement never takes fewer samples than the pass.
pub fn start_level(spp: u32, levels: u32) -> u32 {
    let mut l = 1;
    while (1u64 << (2 * l)) <= spp as u64 && l < levels {
        l += 1;
    }
    l.min(levels)
}

/// One pixel's quadtree: per level from the start, the value of each
/// evaluated cell (row-major, `2^l x 2^l`).
struct Tree {
    pixel: (u32, u32),
    /// The pass's values of the pixels left, right, above and below.
    around: [Option<Rgb>; 4],
    /// The pass's value of the pixel itself.
    base: Rgb,
    levels: Vec<Vec<Option<Rgb>>>,
}

/// What every quadtree of one refinement shares: the level of each tree's
/// `levels[0]`, where in each cell its sample lies, and where in its pixel
/// the pass's sample lies (all in cell or pixel units).
#[derive(Clone, Copy, Debug)]
struct Layout {
    start: u32,
    sample: (Float, Float),
    base: (Float, Float),
}

impl Tree {
    /// The value next to cell `(i, j)` of `level` (which may lie outside
    /// the pixel) with its coordinate along `axis` (0: x, 1: y) in pixel
    /// units: the deepest evaluated cell covering it, or across the pixel's
    /// border the pass's value of the pixel there, at the pass's sample
    /// position.
    fn neighbour(&self, at: &Layout, level: u32, (i, j): (i64, i64), axis: usize) -> Known {
        let side = 1i64 << level;
        let b = [at.base.0, at.base.1][axis];
        match (i, j) {
            _ if i < 0 => self.around[0].map(|v| (v, b - 1.0)),
            _ if i >= side => self.around[1].map(|v| (v, b + 1.0)),
            _ if j < 0 => self.around[2].map(|v| (v, b - 1.0)),
            _ if j >= side => self.around[3].map(|v| (v, b + 1.0)),
            _ => (at.start..=level).rev().find_map(|k| {
                let (ii, jj) = (i >> (level - k), j >> (level - k));
                let cells = &self.levels[(k - at.start) as usize];
                let sk = 1i64 << k;
                cells[(jj * sk + ii) as usize].map(|v| {
                    let o = [at.sample.0, at.sample.1][axis];
                    (v, ([ii, jj][axis] as Float + o) / sk as Float)
                })
            }),
        }
    }
}

/// Rounds of flagging and refinement per pass: a refined pixel's new value
/// can put its neighbour off the line (a thin feature that the pass's one
/// sample per pixel saw only in part), so flagging repeats on the updated
/// image, for pixels not refined yet, until none is flagged or this many
/// rounds are done.
pub const ROUNDS: u32 = 4;

/// Refines one pass's image `pass` in place: [`ROUNDS`] rounds of
/// [`flag`] and, per tile in parallel, [`refine_tile`] (the pass's tiles of
/// `options.tile` pixels), each tile's caustic work reported to `progress`
/// (with no pixels: the pass counted them). Returns the caustic work, the
/// refinement counts and the thread time in nanoseconds.
pub(crate) fn refine_pass(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&Caustics>,
    adaptive: &Adaptive,
    pass: &mut Film,
    offset: (Float, Float),
    progress: &(dyn Fn(&TileDone) + Sync),
) -> (CausticStats, AdaptiveStats, u64) {
    use rayon::prelude::*;
    let (w, h) = (pass.width, pass.height);
    let ts = options.tile.max(1);
    let tiles = super::schedule::tile_origins(w, h, ts);
    let floor = floor_of(pass);
    let mut done = vec![false; pass.pixels.len()];
    // Pixels next to a refined pixel whose quadtree split cells on their
    // shared side: a feature the quadtree followed runs on into them.
    let mut across = vec![false; pass.pixels.len()];
    let (mut cstats, mut astats, mut ns) = (CausticStats::default(), AdaptiveStats::default(), 0);
    for _ in 0..ROUNDS {
        let flags: Vec<bool> = flag(pass, adaptive.threshold, floor)
            .into_iter()
            .zip(&done)
            .zip(&across)
            .map(|((f, d), a)| (f || *a) && !d)
            .collect();
        if !flags.iter().any(|f| *f) {
            break;
        }
        astats.rounds += 1;
        let now: &Film = pass;
        let refined: Vec<_> = tiles
            .par_iter()
            .map(|&(x0, y0)| {
                let t = std::time::Instant::now();
                let mut cs = CausticStats::default();
                let mut st = AdaptiveStats::default();
                let r = refine_tile(
                    world,
                    options,
                    caustics,
                    adaptive,
                    (now, floor),
                    &flags,
                    ((x0, y0), ((x0 + ts).min(w), (y0 + ts).min(h))),
                    offset,
                    &mut cs,
                    &mut st,
                );
                progress(&TileDone {
                    pixels: 0,
                    tuples: cs.admitted(),
                    solutions: cs.accepted,
                });
                (r, cs, st, t.elapsed().as_nanos() as u64)
            })
            .collect();
        // Applied in tile order after all tiles of the round: no tile sees
        // another's new values within a round.
        for (r, cs, st, t) in refined {
            cstats.merge(&cs);
            astats.merge(&st);
            ns += t;
            for ((x, y), v, sides) in r {
                *pass.get_mut(x, y) = v;
                done[(y * w + x) as usize] = true;
                let (x, y) = (x as i64, y as i64);
                for (k, (dx, dy)) in [(-1, 0), (1, 0), (0, -1), (0, 1)].into_iter().enumerate() {
                    let (u, t) = (x + dx, y + dy);
                    if sides[k] && (0..w as i64).contains(&u) && (0..h as i64).contains(&t) {
                        across[(t * w as i64 + u) as usize] = true;
                    }
                }
            }
        }
    }
    (cstats, astats, ns)
}

/// Re-integrates the flagged pixels (`flags`, row-major over `pass`) of
/// the tile `(x0, y0)..(x1, y1)` over their quadtrees; returns each refined
/// pixel with its new value and, per side (left, right, top, bottom),
/// whether a cell on that side was split. `offset` is the pass's shift of
/// the sample positions. The cells of one level of every pixel of the tile are
/// evaluated together, so that path cuts traverse once per level and tile.
#[allow(clippy::too_many_arguments)]
pub(crate) fn refine_tile(
    world: &World,
    options: &RenderOptions,
    caustics: Option<&Caustics>,
    adaptive: &Adaptive,
    (pass, floor): (&Film, Float),
    flags: &[bool],
    ((x0, y0), (x1, y1)): ((u32, u32), (u32, u32)),
    offset: (Float, Float),
    cstats: &mut CausticStats,
    astats: &mut AdaptiveStats,
) -> Vec<((u32, u32), Rgb, [bool; 4])> {
    let mut trees = trees(pass, flags, ((x0, y0), (x1, y1)));
    refine(
        &mut trees,
        adaptive,
        floor,
        options.spp.max(1),
        offset,
        astats,
        &mut |p| {
            super::gather::estimate(world, options, caustics, p, 1, cstats, &|_| 0, &|| false)
                .map_or_else(Vec::new, |e| e.0)
        },
    );
    trees
        .iter()
        .map(|t| (t.pixel, estimate(t), split_sides(t)))
        .collect()
}

/// The quadtrees (each only its root so far) of the flagged pixels of the
/// tile `(x0, y0)..(x1, y1)`, with the pass's values of their neighbours.
fn trees(pass: &Film, flags: &[bool], ((x0, y0), (x1, y1)): ((u32, u32), (u32, u32))) -> Vec<Tree> {
    let (w, h) = (pass.width, pass.height);
    (y0..y1)
        .flat_map(|y| (x0..x1).map(move |x| (x, y)))
        .filter(|&(x, y)| flags[(y * w + x) as usize])
        .map(|(x, y)| Tree {
            pixel: (x, y),
            base: pass.get(x, y),
            around: [
                (x > 0).then(|| pass.get(x - 1, y)),
                (x + 1 < w).then(|| pass.get(x + 1, y)),
                (y > 0).then(|| pass.get(x, y - 1)),
                (y + 1 < h).then(|| pass.get(x, y + 1)),
            ],
            levels: Vec::new(),
        })
        .collect()
}

/// Grows the quadtrees `trees` level by level, from the first with more
/// cells than the pass's `spp`, with `eval` giving the values at a batch of
/// film positions.
fn refine(
    trees: &mut [Tree],
    adaptive: &Adaptive,
    floor: Float,
    spp: u32,
    offset: (Float, Float),
    astats: &mut AdaptiveStats,
    eval: &mut Evaluate<'_>,
) {
    if trees.is_empty() {
        return;
    }
    astats.pixels += trees.len() as u64;
    let start = start_level(spp, adaptive.levels);
    // The sample of a cell: its centre, shifted by the pass offset within it
    // (as the pass's one sample is in its pixel at 1 spp).
    let (u, v) = ((0.5 + offset.0).fract(), (0.5 + offset.1).fract());
    let at = Layout {
        start,
        sample: (u, v),
        base: if spp == 1 { (u, v) } else { (0.5, 0.5) },
    };
    // Cells to evaluate at the current level: (tree, cell index).
    let side = 1usize << start;
    let mut todo: Vec<(usize, usize)> = (0..trees.len())
        .flat_map(|t| (0..side * side).map(move |c| (t, c)))
        .collect();
    for level in start..=adaptive.levels {
        let side = 1usize << level;
        let inv = 1.0 / side as Float;
        for t in trees.iter_mut() {
            t.levels.push(vec![None; side * side]);
        }
        let positions: Vec<(Float, Float)> = todo
            .iter()
            .map(|&(t, c)| {
                let (px, py) = trees[t].pixel;
                (
                    px as Float + ((c % side) as Float + u) * inv,
                    py as Float + ((c / side) as Float + v) * inv,
                )
            })
            .collect();
        astats.samples += positions.len() as u64;
        let values = eval(&positions);
        for (&(t, c), val) in todo.iter().zip(values) {
            *trees[t]
                .levels
                .last_mut()
                .expect("level pushed")
                .get_mut(c)
                .expect("cell") = Some(val);
        }
        if level == adaptive.levels {
            break;
        }
        // Split every evaluated cell that is off the line through its
        // neighbours along a row or a column: the deepest evaluated cells
        // there, or across the pixel's border the pass's values.
        let mut next = Vec::new();
        for (ti, t) in trees.iter().enumerate() {
            let cells = t.levels.last().expect("level pushed");
            let mut split = vec![false; side * side];
            // At the first level, the pass's own value of the pixel is one
            // more sample (or mean of samples): where the cells' mean
            // differs from it, the cells missed something between their
            // samples (a fold's bright sliver near the pass's sample), and
            // all of them split.
            let missed = level == start && {
                let mean = cells.iter().flatten().fold(Rgb::ZERO, |a, v| a + *v)
                    * (1.0 / (side * side) as Float);
                differs(mean, t.base, adaptive.threshold, floor)
            };
            let tolerance = (adaptive.threshold, floor);
            for (c, s) in split.iter_mut().enumerate() {
                let Some(val) = cells[c] else { continue };
                let (i, j) = ((c % side) as i64, (c / side) as i64);
                let (x, y) = ((i as Float + u) * inv, (j as Float + v) * inv);
                let n = |di: i64, dj: i64, axis| t.neighbour(&at, level, (i + di, j + dj), axis);
                *s = missed
                    || bends(
                        val,
                        x,
                        (n(-1, 0, 0), n(-2, 0, 0)),
                        (n(1, 0, 0), n(2, 0, 0)),
                        tolerance,
                    )
                    || bends(
                        val,
                        y,
                        (n(0, -1, 1), n(0, -2, 1)),
                        (n(0, 1, 1), n(0, 2, 1)),
                        tolerance,
                    );
            }
            for (c, _) in split.iter().enumerate().filter(|(_, s)| **s) {
                astats.splits += 1;
                let (i, j) = (c % side, c / side);
                for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    next.push((ti, (2 * j + dj) * 2 * side + 2 * i + di));
                }
            }
        }
        if next.is_empty() {
            break;
        }
        todo = next;
    }
}

/// Per side of the pixel (left, right, top, bottom), whether a cell on it
/// was split: whether some evaluated cell below the first level touches it.
fn split_sides(t: &Tree) -> [bool; 4] {
    let mut out = [false; 4];
    for cells in t.levels.iter().skip(1) {
        let side = (cells.len() as Float).sqrt() as usize;
        for (c, v) in cells.iter().enumerate() {
            if v.is_some() {
                let (i, j) = (c % side, c / side);
                out[0] |= i == 0;
                out[1] |= i + 1 == side;
                out[2] |= j == 0;
                out[3] |= j + 1 == side;
            }
        }
    }
    out
}

/// The pixel's value: the sum over leaf cells (evaluated cells whose
/// children were not) of value times area.
fn estimate(t: &Tree) -> Rgb {
    let mut sum = Rgb::ZERO;
    for (k, cells) in t.levels.iter().enumerate() {
        let side = (cells.len() as Float).sqrt() as usize;
        let area = 1.0 / cells.len() as Float;
        let finer = t.levels.get(k + 1);
        for (c, v) in cells.iter().enumerate() {
            let Some(v) = v else { continue };
            let (i, j) = (c % side, c / side);
            let split = finer.is_some_and(|f| f[2 * j * 2 * side + 2 * i].is_some());
            if !split {
                sum += *v * area;
            }
        }
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contrast_test_has_a_floor() {
        let t = 0.1;
        assert!(differs(Rgb::splat(1.0), Rgb::splat(1.2), t, 0.0));
        assert!(!differs(Rgb::splat(1.0), Rgb::splat(1.05), t, 0.0));
        // A difference far below the floor is not one.
        assert!(!differs(Rgb::splat(0.0), Rgb::splat(0.01), t, 1.0));
        assert!(differs(Rgb::splat(0.0), Rgb::splat(0.2), t, 1.0));
    }

    #[test]
    fn a_gradient_is_on_the_line_and_an_edge_is_not() {
        let (t, f) = (0.05, 0.0);
        let r = |v: Float| Rgb::splat(v);
        assert!(!off_line(r(2.0), 0.0, (r(1.0), -1.0), (r(3.0), 1.0), t, f));
        // Unequal spacing: the line through (-0.5, 0) and (0.75, 1) is at
        // 0.6 at 0.25.
        assert!(!off_line(
            r(0.6),
            0.25,
            (r(0.0), -0.5),
            (r(1.0), 0.75),
            t,
            f
        ));
        assert!(off_line(r(0.0), 0.25, (r(0.0), -0.5), (r(1.0), 0.75), t, f));
        // A ramp over a film flags nothing inside; a step flags its sides.
        let mut ramp = Film::new(8, 3);
        for y in 0..3 {
            for x in 0..8 {
                *ramp.get_mut(x, y) = r(1.0 + x as Float);
            }
        }
        let flags = flag(&ramp, t, floor_of(&ramp));
        assert!(flags.iter().all(|f| !f), "{flags:?}");
    }

    #[test]
    fn start_level_has_more_cells_than_the_pass_has_samples() {
        assert_eq!(start_level(1, 4), 1);
        assert_eq!(start_level(3, 4), 1);
        assert_eq!(start_level(4, 4), 2);
        assert_eq!(start_level(16, 4), 3);
        assert_eq!(start_level(4096, 4), 4);
    }

    #[test]
    fn flags_both_sides_of_an_edge_only() {
        let mut f = Film::new(6, 1);
        for x in 3..6 {
            *f.get_mut(x, 0) = Rgb::splat(1.0);
        }
        let flags = flag(&f, 0.05, floor_of(&f));
        assert_eq!(flags, vec![false, false, true, true, false, false]);
    }

    /// The exact area of pixel `(px, py)` right of the edge `x = a + s y`
    /// (midpoint rule over rows, 20,000 rows: error below 1e-8 here).
    fn coverage(px: u32, py: u32, a: Float, s: Float) -> Float {
        let n = 20_000;
        (0..n)
            .map(|k| {
                let y = py as Float + (k as Float + 0.5) / n as Float;
                ((px as Float + 1.0) - (a + s * y)).clamp(0.0, 1.0)
            })
            .sum::<Float>()
            / n as Float
    }

    /// A pass of one centre sample per pixel of `f` over a `w x h` film,
    /// and the quadtrees (levels 5, threshold 0.05) of its flagged pixels.
    fn quadtrees(
        f: &dyn Fn(Float, Float) -> Rgb,
        (w, h): (u32, u32),
    ) -> (Film, Vec<Tree>, AdaptiveStats) {
        let mut pass = Film::new(w, h);
        for y in 0..h {
            for x in 0..w {
                *pass.get_mut(x, y) = f(x as Float + 0.5, y as Float + 0.5);
            }
        }
        let adaptive = Adaptive {
            levels: 5,
            threshold: 0.05,
        };
        let floor = floor_of(&pass);
        let flags = flag(&pass, adaptive.threshold, floor);
        let mut trees = trees(&pass, &flags, ((0, 0), (w, h)));
        let mut stats = AdaptiveStats::default();
        refine(
            &mut trees,
            &adaptive,
            floor,
            1,
            (0.0, 0.0),
            &mut stats,
            &mut |p| p.iter().map(|&(x, y)| f(x, y)).collect(),
        );
        (pass, trees, stats)
    }

    #[test]
    fn an_edge_is_integrated_to_the_finest_cells() {
        // A slanted edge over an 8x8 film: 1 right of it, 0 left. A pass of
        // one centre sample per pixel is off by up to the whole pixel; the
        // quadtree's error is at most the cells the edge crosses.
        let (a, s) = (2.3, 0.37);
        let f = |x: Float, y: Float| Rgb::splat(if x > a + s * y { 1.0 } else { 0.0 });
        let (pass, trees, stats) = quadtrees(&f, (8, 8));
        let mut refined = pass.clone();
        for t in &trees {
            *refined.get_mut(t.pixel.0, t.pixel.1) = estimate(t);
        }
        let (mut before, mut after) = (0.0, 0.0);
        for y in 0..8 {
            for x in 0..8 {
                let exact = coverage(x, y, a, s);
                let e = (refined.get(x, y).0[0] - exact).abs();
                // The cells of 1/32 the edge crosses: about 1.4 per column.
                assert!(e < 1.0 / 32.0, "pixel ({x}, {y}): {e}");
                after += e * e;
                before += (pass.get(x, y).0[0] - exact).powi(2);
            }
        }
        assert!(after < before * 1e-4, "{after} vs {before}");
        // Far fewer samples than every pixel at the finest level.
        assert!(stats.samples < 64 * 1024 / 8, "{stats:?}");
        assert!(stats.pixels >= 16, "{stats:?}");
    }

    #[test]
    fn a_sliver_seen_only_by_the_pass_is_found() {
        // A bright band of width 0.3 down the middle of pixel (3, 1) only:
        // the pass's centre sample sees it, the first level's samples (at
        // 1/4 and 3/4 of the pixel) do not, nor do the neighbours; the pass's value makes the cells
        // split, and the next level finds the band.
        let f = |x: Float, y: Float| {
            Rgb::splat(if (x - 3.5).abs() < 0.15 && (1.0..2.0).contains(&y) {
                1.0
            } else {
                0.0
            })
        };
        let (_, trees, _) = quadtrees(&f, (7, 3));
        let t = trees.iter().find(|t| t.pixel == (3, 1)).unwrap();
        let e = estimate(t).0[0];
        assert!((e - 0.3).abs() < 0.04, "{e}");
    }

    #[test]
    fn the_estimate_sums_leaves_by_area() {
        // Level 1: four cells of 1; the first split into four of 2 at level 2.
        let mut l2 = vec![None; 16];
        for c in [0, 1, 4, 5] {
            l2[c] = Some(Rgb::splat(2.0));
        }
        let t = Tree {
            pixel: (0, 0),
            base: Rgb::ZERO,
            around: [None; 4],
            levels: vec![vec![Some(Rgb::splat(1.0)); 4], l2],
        };
        // 3/4 of the pixel at 1 and 1/4 at 2.
        assert!((estimate(&t).0[0] - 1.25).abs() < 1e-15);
    }
}
