//! Procedural triangle meshes with exact vertex normals, and OBJ output.

use std::fmt::Write;

use crate::math::{Float, Vec3};

/// A mesh as positions, unit vertex normals and triangles (indices into both).
#[derive(Clone, Debug, Default)]
pub struct MeshData {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, parallel to `positions`.
    pub normals: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from the side the normals point to.
    pub indices: Vec<[u32; 3]>,
    /// Texture coordinates (OBJ `vt`: `v` up), parallel to `positions`;
    /// empty for none.
    pub uv: Vec<[Float; 2]>,
}

impl MeshData {
    /// Appends another mesh.
    pub fn append(&mut self, o: &MeshData) {
        let base = self.positions.len() as u32;
        assert_eq!(
            self.uv.is_empty(),
            o.uv.is_empty(),
            "appending meshes with and without texture coordinates"
        );
        self.uv.extend_from_slice(&o.uv);
        self.positions.extend_from_slice(&o.positions);
        self.normals.extend_from_slice(&o.normals);
        self.indices
            .extend(o.indices.iter().map(|t| t.map(|i| i + base)));
    }

    /// Applies `f` to positions and `g` to normals (then renormalized).
    pub fn map(mut self, f: impl Fn(Vec3) -> Vec3, g: impl Fn(Vec3) -> Vec3) -> Self {
        for p in &mut self.positions {
            *p = f(*p);
        }
        for n in &mut self.normals {
            *n = g(*n).normalize();
        }
        self
    }

    /// A grid of `nu x nv` quads over `(s, t)` in `[0,1]^2`, each split into
    /// two triangles; `surface(s, t)` gives the point and its unit normal.
    /// The winding follows `d/ds x d/dt`; pass `flip` to reverse it.
    pub fn grid(
        nu: u32,
        nv: u32,
        flip: bool,
        surface: impl Fn(Float, Float) -> (Vec3, Vec3),
    ) -> Self {
        let mut m = MeshData::default();
        for j in 0..=nv {
            for i in 0..=nu {
                let (p, n) = surface(i as Float / nu as Float, j as Float / nv as Float);
                m.positions.push(p);
                m.normals.push(n.normalize());
            }
        }
        let idx = |i: u32, j: u32| j * (nu + 1) + i;
        for j in 0..nv {
            for i in 0..nu {
                let (a, b, c, d) = (idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1));
                if flip {
                    m.indices.push([a, c, b]);
                    m.indices.push([a, d, c]);
                } else {
                    m.indices.push([a, b, c]);
                    m.indices.push([a, c, d]);
                }
            }
        }
        m
    }

    /// A flat quad with corners `o`, `o + a`, `o + a + b`, `o + b`, facing `a x b`.
    pub fn quad(o: Vec3, a: Vec3, b: Vec3) -> Self {
        let n = a.cross(&b).normalize();
        Self::grid(1, 1, false, |s, t| (o + a * s + b * t, n))
    }

    /// The mesh with texture coordinates `uv(s, t)` at its vertices, for a
    /// mesh made by [`grid`](Self::grid) (whose vertices run over `(s, t)`
    /// row by row, `nu + 1` per row).
    pub fn with_grid_uv(mut self, nu: u32, uv: impl Fn(Float, Float) -> [Float; 2]) -> Self {
        let row = nu as usize + 1;
        let nv = self.positions.len() / row - 1;
        self.uv = (0..self.positions.len())
            .map(|k| {
                uv(
                    (k % row) as Float / nu as Float,
                    (k / row) as Float / nv as Float,
                )
            })
            .collect();
        self
    }

    /// The number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// The mesh as Wavefront OBJ text with `v`, `vn` and `f v//vn` lines
    /// (`vt` and `f v/vt/vn` with texture coordinates).
    pub fn to_obj(&self, comment: &str) -> String {
        let mut s = String::new();
        for line in comment.lines() {
            let _ = writeln!(s, "# {line}");
        }
        for p in &self.positions {
            let _ = writeln!(s, "v {:.9} {:.9} {:.9}", p.x, p.y, p.z);
        }
        for n in &self.normals {
            let _ = writeln!(s, "vn {:.9} {:.9} {:.9}", n.x, n.y, n.z);
        }
        for t in &self.uv {
            let _ = writeln!(s, "vt {:.9} {:.9}", t[0], t[1]);
        }
        for t in &self.indices {
            let [a, b, c] = t.map(|i| i + 1);
            if self.uv.is_empty() {
                let _ = writeln!(s, "f {a}//{a} {b}//{b} {c}//{c}");
            } else {
                let _ = writeln!(s, "f {a}/{a}/{a} {b}/{b}/{b} {c}/{c}/{c}");
            }
        }
        s
    }
}

/// A sum of sines `h(x, z) = sum_k a_k sin(kx_k x + kz_k z + phase_k)` and its gradient.
#[derive(Clone, Debug)]
pub struct Waves(pub Vec<[Float; 4]>);

impl Waves {
    /// The height at `(x, z)`.
    pub fn height(&self, x: Float, z: Float) -> Float {
        self.0
            .iter()
            .map(|[a, kx, kz, ph]| a * (kx * x + kz * z + ph).sin())
            .sum()
    }

    /// `(dh/dx, dh/dz)`.
    pub fn gradient(&self, x: Float, z: Float) -> (Float, Float) {
        self.0.iter().fold((0.0, 0.0), |(gx, gz), [a, kx, kz, ph]| {
            let c = a * (kx * x + kz * z + ph).cos();
            (gx + c * kx, gz + c * kz)
        })
    }

    /// The upward unit normal `normalize(-dh/dx, 1, -dh/dz)`.
    pub fn normal(&self, x: Float, z: Float) -> Vec3 {
        let (gx, gz) = self.gradient(x, z);
        Vec3::new(-gx, 1.0, -gz).normalize()
    }
}

/// A heightfield `y = y0 + h(x, z)` over `[x0, x1] x [z0, z1]`, normals up.
pub fn heightfield(
    n: u32,
    (x0, x1): (Float, Float),
    (z0, z1): (Float, Float),
    y0: Float,
    waves: &Waves,
) -> MeshData {
    // Winding: s along +x, t along +z gives d/ds x d/dt = -y; flip for +y.
    MeshData::grid(n, n, true, |s, t| {
        let x = x0 + (x1 - x0) * s;
        let z = z0 + (z1 - z0) * t;
        (Vec3::new(x, y0 + waves.height(x, z), z), waves.normal(x, z))
    })
}

/// An open cylinder around the y axis, radius `r`, from `y0` to `y1`, with
/// `n` segments; normals point outward, or inward when `inward`.
pub fn cylinder(r: Float, y0: Float, y1: Float, n: u32, inward: bool) -> MeshData {
    // s around the axis, t up: d/ds x d/dt points outward for this parametrization.
    MeshData::grid(n, 1, inward, |s, t| {
        let a = std::f64::consts::TAU * s;
        let (sin, cos) = a.sin_cos();
        let radial = Vec3::new(cos, 0.0, -sin);
        let n = if inward { -radial } else { radial };
        (radial * r + Vec3::new(0.0, y0 + (y1 - y0) * t, 0.0), n)
    })
}

/// A flat annulus in the plane `y`, between radii `r0 < r1`, facing up.
pub fn annulus(r0: Float, r1: Float, y: Float, n: u32) -> MeshData {
    MeshData::grid(n, 1, true, |s, t| {
        let a = std::f64::consts::TAU * s;
        let (sin, cos) = a.sin_cos();
        let r = r0 + (r1 - r0) * t;
        (Vec3::new(r * cos, y, -r * sin), Vec3::y())
    })
}

/// A UV sphere of radius `r` at `c` with `n` segments around and `n/2`
/// rings, outward normals (degenerate pole triangles are not emitted).
pub fn sphere(c: Vec3, r: Float, n: u32) -> MeshData {
    let rings = (n / 2).max(2);
    let mut m = MeshData::grid(n, rings, false, |s, t| {
        let phi = std::f64::consts::TAU * s;
        let theta = std::f64::consts::PI * t;
        let d = Vec3::new(
            theta.sin() * phi.cos(),
            -theta.cos(),
            -theta.sin() * phi.sin(),
        );
        (c + d * r, d)
    });
    // Drop the zero-area triangles at the poles.
    let p = m.positions.clone();
    m.indices.retain(|t| {
        let e = (p[t[1] as usize] - p[t[0] as usize]).cross(&(p[t[2] as usize] - p[t[0] as usize]));
        e.norm() > 1e-12 * r * r
    });
    m
}
