//! Colour textures of diffuse reflectance, looked up by surface UV as
//! Mitsuba 3 looks them up (`src/textures/bitmap.cpp`,
//! `src/textures/checkerboard.cpp`).
//!
//! A lookup first maps the surface's `(u, v)` by the texture's affine
//! `to_uv` transform. Then:
//!
//! - `checkerboard`: `color0` where the fractional parts of `u` and `v` are
//!   both above 1/2 or both at most 1/2, `color1` elsewhere;
//! - `bitmap`, `nearest`: the texel `(floor(u W), floor(v H))`; `bilinear`
//!   (the default): the four texels around `(u W - 1/2, v H - 1/2)`,
//!   weighted by their distances. Row 0 is the image's top row, so `v = 0`
//!   is the top (an OBJ's `vt` flips `v` as it is read, as Mitsuba does).
//!   Texel indices outside the image wrap by `repeat` (the default),
//!   `mirror` or `clamp`.
//!
//! Texels are linear RGB: an 8- or 16-bit image (PNG, JPEG) is sRGB-decoded
//! once as it is read unless `raw`; an EXR is linear already.

use std::path::Path;
use std::sync::Arc;

use crate::math::{Float, Rgb};

/// How a bitmap is filtered between texels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Filter {
    /// The texel the point falls in.
    Nearest,
    /// Bilinear interpolation of the four nearest texel centres.
    Bilinear,
}

/// What a texel index outside the image reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles the plane.
    Repeat,
    /// The image tiles the plane, every other copy mirrored.
    Mirror,
    /// The nearest edge texel.
    Clamp,
}

impl Wrap {
    /// The texel index in `0..n` that index `i` reads.
    fn index(self, i: i64, n: i64) -> usize {
        let j = match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let k = i.rem_euclid(2 * n);
                if k < n { k } else { 2 * n - 1 - k }
            }
        };
        j as usize
    }
}

/// An affine map of the plane, `x -> A x + b`, as rows `[a00, a01, b0]`,
/// `[a10, a11, b1]` (Mitsuba's `to_uv`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvMap(pub [[Float; 3]; 2]);

impl UvMap {
    /// The identity.
    pub const IDENTITY: UvMap = UvMap([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);

    /// `uv` mapped.
    pub fn apply(&self, uv: [Float; 2]) -> [Float; 2] {
        let m = &self.0;
        [
            m[0][0] * uv[0] + m[0][1] * uv[1] + m[0][2],
            m[1][0] * uv[0] + m[1][1] * uv[1] + m[1][2],
        ]
    }
}

/// An image of linear RGB texels, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Bitmap {
    /// Where it was read from (for messages and the export).
    pub path: std::path::PathBuf,
    /// Texels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// Linear texels, row by row (an image buffer, so `f32`).
    pub texels: Vec<[f32; 3]>,
    /// Whether the file's values were taken as they are (Mitsuba's `raw`).
    pub raw: bool,
    /// The texels' mean, computed once (the splat reads it per landing).
    mean: Rgb,
}

impl Bitmap {
    /// Reads a PNG, JPEG (with the `image` crate) or OpenEXR (with `exr`)
    /// file; 8- and 16-bit values are sRGB-decoded unless `raw`.
    pub fn read(path: &Path, raw: bool) -> Result<Bitmap, String> {
        let is_exr = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        let (width, height, texels) = if is_exr {
            read_exr(path)?
        } else {
            let img = image::open(path).map_err(|e| e.to_string())?.to_rgb32f();
            let decode = |v: f32| {
                if raw {
                    v
                } else {
                    crate::scene::mitsuba::props::srgb_to_linear(Float::from(v)) as f32
                }
            };
            let texels = img.pixels().map(|p| p.0.map(decode)).collect();
            (img.width(), img.height(), texels)
        };
        if width == 0 || height == 0 {
            return Err("the image is empty".into());
        }
        if let Some(i) = texels
            .iter()
            .position(|t: &[f32; 3]| t.iter().any(|v| !v.is_finite()))
        {
            return Err(format!(
                "texel ({}, {}) is not finite",
                i as u32 % width,
                i as u32 / width
            ));
        }
        Ok(Bitmap::new(
            path.to_path_buf(),
            (width, height),
            texels,
            raw,
        ))
    }

    /// An image of `width x height` linear `texels`, row by row.
    pub fn new(
        path: std::path::PathBuf,
        (width, height): (u32, u32),
        texels: Vec<[f32; 3]>,
        raw: bool,
    ) -> Bitmap {
        let mut s = [0.0; 3];
        for t in &texels {
            for (a, &v) in s.iter_mut().zip(t) {
                *a += Float::from(v);
            }
        }
        let n = texels.len().max(1) as Float;
        Bitmap {
            path,
            width,
            height,
            texels,
            raw,
            mean: Rgb::new(s[0] / n, s[1] / n, s[2] / n),
        }
    }

    /// The texel at column `x`, row `y`.
    fn texel(&self, x: usize, y: usize) -> Rgb {
        let t = self.texels[y * self.width as usize + x];
        Rgb::new(t[0].into(), t[1].into(), t[2].into())
    }

    /// The mean of the texels.
    pub fn mean(&self) -> Rgb {
        self.mean
    }

    /// The filtered value at `uv` (already mapped).
    fn lookup(&self, uv: [Float; 2], filter: Filter, wrap: Wrap) -> Rgb {
        let (w, h) = (i64::from(self.width), i64::from(self.height));
        let (x, y) = (uv[0] * w as Float, uv[1] * h as Float);
        // Far outside the image, `floor` saturates; any texel will do.
        let fl = |v: Float| if v.is_finite() { v.floor() } else { 0.0 };
        match filter {
            Filter::Nearest => {
                let (i, j) = (fl(x) as i64, fl(y) as i64);
                self.texel(wrap.index(i, w), wrap.index(j, h))
            }
            Filter::Bilinear => {
                let (x, y) = (x - 0.5, y - 0.5);
                let (x0, y0) = (fl(x), fl(y));
                let (fx, fy) = (x - x0, y - y0);
                let (i, j) = (x0 as i64, y0 as i64);
                let (i0, i1) = (wrap.index(i, w), wrap.index(i + 1, w));
                let (j0, j1) = (wrap.index(j, h), wrap.index(j + 1, h));
                let top = self.texel(i0, j0) * (1.0 - fx) + self.texel(i1, j0) * fx;
                let bottom = self.texel(i0, j1) * (1.0 - fx) + self.texel(i1, j1) * fx;
                top * (1.0 - fy) + bottom * fy
            }
        }
    }
}

/// Reads the first RGB(A) layer of an OpenEXR file as linear texels.
fn read_exr(path: &Path) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    use exr::prelude::read_first_rgba_layer_from_file;
    let img = read_first_rgba_layer_from_file(
        path,
        |res, _| (res.width(), vec![[0.0f32; 3]; res.width() * res.height()]),
        |(w, px): &mut (usize, Vec<[f32; 3]>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            px[pos.y() * *w + pos.x()] = [r, g, b];
        },
    )
    .map_err(|e| e.to_string())?;
    let size = img.layer_data.size;
    let (_, texels) = img.layer_data.channel_data.pixels;
    let dim = |v: usize| u32::try_from(v).map_err(|_| "the image is too large".to_string());
    Ok((dim(size.width())?, dim(size.height())?, texels))
}

/// A diffuse reflectance over a surface.
#[derive(Clone, Debug, PartialEq)]
pub enum Texture {
    /// The same everywhere.
    Constant(Rgb),
    /// Mitsuba's `checkerboard`.
    Checkerboard {
        /// Where the fractional parts of `u` and `v` fall in the same half.
        color0: Rgb,
        /// Elsewhere.
        color1: Rgb,
        /// The UV map.
        to_uv: UvMap,
    },
    /// Mitsuba's `bitmap` (and a `scale` around it).
    Bitmap {
        /// The texels, shared by every material that reads the file.
        image: Arc<Bitmap>,
        /// Filter between texels.
        filter: Filter,
        /// Wrap outside the image.
        wrap: Wrap,
        /// The UV map.
        to_uv: UvMap,
        /// A factor of every lookup (Mitsuba's `scale` texture).
        scale: Float,
    },
}

impl Texture {
    /// The reflectance at surface coordinates `uv`.
    pub fn eval(&self, uv: [Float; 2]) -> Rgb {
        match self {
            Texture::Constant(c) => *c,
            Texture::Checkerboard {
                color0,
                color1,
                to_uv,
            } => {
                let [u, v] = to_uv.apply(uv);
                if (u - u.floor() > 0.5) == (v - v.floor() > 0.5) {
                    *color0
                } else {
                    *color1
                }
            }
            Texture::Bitmap {
                image,
                filter,
                wrap,
                to_uv,
                scale,
            } => image.lookup(to_uv.apply(uv), *filter, *wrap) * *scale,
        }
    }

    /// The texture times `s` everywhere (Mitsuba 0.6's `scale` texture).
    pub fn scaled(mut self, s: Float) -> Texture {
        match &mut self {
            Texture::Constant(c) => *c *= s,
            Texture::Checkerboard { color0, color1, .. } => {
                *color0 *= s;
                *color1 *= s;
            }
            Texture::Bitmap { scale, .. } => *scale *= s,
        }
        self
    }

    /// The mean over one period of the UV square (a checkerboard's two
    /// colours equally, a bitmap's texels): what a constant reflectance
    /// standing for it would be.
    pub fn mean(&self) -> Rgb {
        match self {
            Texture::Constant(c) => *c,
            Texture::Checkerboard { color0, color1, .. } => (*color0 + *color1) * 0.5,
            Texture::Bitmap { image, scale, .. } => image.mean() * *scale,
        }
    }

    /// True when the reflectance varies over the surface.
    pub fn varies(&self) -> bool {
        !matches!(self, Texture::Constant(_))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bitmap(w: u32, h: u32) -> Bitmap {
        Bitmap::new(
            "t.png".into(),
            (w, h),
            (0..w * h).map(|i| [i as f32, 0.0, 1.0]).collect(),
            true,
        )
    }

    #[test]
    fn wraps_repeat_mirror_and_clamp() {
        let n = 3;
        let got = |w: Wrap| (-4..7).map(|i| w.index(i, n)).collect::<Vec<_>>();
        assert_eq!(got(Wrap::Repeat), [2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0]);
        assert_eq!(got(Wrap::Clamp), [0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2]);
        assert_eq!(got(Wrap::Mirror), [2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0]);
    }

    /// Bilinear lookups at texel centres return the texel; halfway between
    /// two centres, their mean; nearest takes the texel the point is in.
    #[test]
    fn bilinear_is_exact_at_centres_and_linear_between() {
        let b = bitmap(4, 2);
        let at = |x: Float, y: Float| [(x + 0.5) / 4.0, (y + 0.5) / 2.0];
        for y in 0..2 {
            for x in 0..4 {
                let v = b.lookup(at(x as Float, y as Float), Filter::Bilinear, Wrap::Clamp);
                assert_eq!(v.0[0], Float::from(y * 4 + x));
            }
        }
        let v = b.lookup(at(1.5, 0.25), Filter::Bilinear, Wrap::Clamp);
        assert!((v.0[0] - (0.75 * 1.5 + 0.25 * 5.5)).abs() < 1e-12);
        let v = b.lookup([0.49, 0.99], Filter::Nearest, Wrap::Repeat);
        assert_eq!(v.0[0], 5.0);
    }

    #[test]
    fn checkerboard_and_means() {
        let t = Texture::Checkerboard {
            color0: Rgb::splat(0.4),
            color1: Rgb::splat(0.2),
            to_uv: UvMap([[2.0, 0.0, 0.0], [0.0, 2.0, 0.0]]),
        };
        // u, v scaled by 2: the first quarter tile is color0.
        assert_eq!(t.eval([0.1, 0.1]).0[0], 0.4);
        assert_eq!(t.eval([0.3, 0.1]).0[0], 0.2);
        assert_eq!(t.eval([0.3, 0.3]).0[0], 0.4);
        assert_eq!(t.eval([-0.1, 0.1]).0[0], 0.2);
        assert!((t.mean().0[0] - 0.3).abs() < 1e-15);
    }
}
