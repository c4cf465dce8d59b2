//! Seeded generators of solvable problems, shared by the tests, the
//! benchmark and (for the `plates` scene) the scene generator.
//!
//! Every problem is built by tracing a ray *forward* from the light through
//! the specular triangles with Snell's law or the law of reflection at the
//! interpolated normal, and taking a point on the final ray as the receiver:
//! so a solution exists and its barycentrics are known.

use super::chain::{Problem, SpecularVertex};
use super::cost::scattered_direction;
use crate::math::{Float, Frame, Vec3};
use crate::scene::Interaction;

/// A small seeded generator (SplitMix64; Steele et al. 2014).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> Float {
        (self.next_u64() >> 11) as Float * (1.0 / (1u64 << 53) as Float)
    }

    /// Uniform in `[a, b)`.
    pub fn range(&mut self, a: Float, b: Float) -> Float {
        a + (b - a) * self.uniform()
    }

    /// A uniform direction within `angle` radians of `axis` (unit).
    pub fn cone(&mut self, axis: &Vec3, angle: Float) -> Vec3 {
        let cos = 1.0 - self.uniform() * (1.0 - angle.cos());
        let sin = (1.0 - cos * cos).max(0.0).sqrt();
        let phi = self.range(0.0, std::f64::consts::TAU);
        Frame::from_normal(*axis).to_world(Vec3::new(sin * phi.cos(), sin * phi.sin(), cos))
    }
}

/// The intersection of the ray `o + t d` (t > 0) with a triangle:
/// `(t, u, v)` with barycentrics at least `margin` inside, if any.
pub fn intersect(
    o: &Vec3,
    d: &Vec3,
    p: &[Vec3; 3],
    margin: Float,
) -> Option<(Float, Float, Float)> {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let pv = d.cross(&e2);
    let det = e1.dot(&pv);
    if det.abs() < 1e-300 {
        return None;
    }
    let s = o - p[0];
    let u = s.dot(&pv) / det;
    let qv = s.cross(&e1);
    let v = d.dot(&qv) / det;
    let t = e2.dot(&qv) / det;
    (t > 1e-9 && u >= margin && v >= margin && u + v <= 1.0 - margin).then_some((t, u, v))
}

/// Scatters the ray arriving along `d` at `(u, v)` of `vx`: the new unit
/// direction, if the sides (geometric and shading) are right and there is
/// no total internal reflection.
pub fn scatter(vx: &SpecularVertex, u: Float, v: Float, d: &Vec3) -> Option<Vec3> {
    let wi = -d;
    let n = vx.shading_normal(u, v);
    let ng = vx.geometric_normal();
    let out = scattered_direction(vx.kind, vx.eta, &wi, &n, &ng)?.normalize();
    let want_same = vx.kind == Interaction::Reflect;
    for m in [&n, &ng] {
        if ((wi.dot(m) > 0.0) == (out.dot(m) > 0.0)) != want_same {
            return None;
        }
    }
    Some(out)
}

/// The talk's 30-refraction experiment: 15 glass plates (eta 1.5, 1 unit
/// thick, 1 unit apart, plate m centred at z = -2m) stacked along -z, each
/// face tilted by 0.5 to 2 degrees in its own direction (so that no two faces
/// meet within 14 units of the axis), made of one or two triangles with
/// vertex normals perturbed by up to 0.015 (smooth: shared corners share
/// normals). `faces[f]` holds face f's triangles, in the order a ray
/// from above meets them (plate m: faces 2m (top) and 2m+1 (bottom)).
#[derive(Clone, Debug)]
pub struct Plates {
    /// The triangles of each face, light side first.
    pub faces: Vec<Vec<SpecularVertex>>,
}

/// The plates of seed `seed` (see [`Plates`]).
pub fn plates(seed: u64) -> Plates {
    let mut rng = Rng::new(seed);
    let (spacing, thickness) = (2.0, 1.0);
    let mut faces = Vec::with_capacity(30);
    for m in 0..15 {
        for top in [true, false] {
            let zc = -(m as Float) * spacing + if top { 0.5 } else { -0.5 } * thickness;
            let up = if top { 1.0 } else { -1.0 };
            let tilt = rng.range(0.5, 2.0).to_radians();
            let phi = rng.range(0.0, std::f64::consts::TAU);
            let g = Vec3::new(
                tilt.sin() * phi.cos(),
                tilt.sin() * phi.sin(),
                up * tilt.cos(),
            );
            let on_plane = |x: Float, y: Float| Vec3::new(x, y, zc - (g.x * x + g.y * y) / g.z);
            let normal = |rng: &mut Rng| {
                (g + Vec3::new(rng.range(-0.015, 0.015), rng.range(-0.015, 0.015), 0.0)).normalize()
            };
            // Corners counter-clockwise seen from above; reversed for a face looking down.
            // One triangle, or a quad of two split along x + y = 5, at the
            // edge of the rays' footprint: the triangle most rays meet has its
            // centroid on the axis; the few that cross into the other one
            // start 7 units off the path.
            let mut tris: Vec<[(Float, Float); 3]> = if rng.uniform() < 0.5 {
                vec![[(-7.0, -4.5), (7.0, -4.5), (0.0, 9.0)]]
            } else {
                vec![
                    [(-5.0, -5.0), (10.0, -5.0), (-5.0, 10.0)],
                    [(10.0, -5.0), (10.0, 10.0), (-5.0, 10.0)],
                ]
            };
            if !top {
                for t in &mut tris {
                    t.swap(1, 2);
                }
            }
            // One normal per distinct corner, shared between triangles (smooth).
            let mut corners: Vec<((Float, Float), Vec3)> = Vec::new();
            let mut face = Vec::new();
            for t in &tris {
                let mut p = [Vec3::zeros(); 3];
                let mut n = [Vec3::zeros(); 3];
                for (j, c) in t.iter().enumerate() {
                    p[j] = on_plane(c.0, c.1);
                    n[j] = match corners.iter().find(|(k, _)| k == c) {
                        Some((_, nn)) => *nn,
                        None => {
                            let nn = normal(&mut rng);
                            corners.push((*c, nn));
                            nn
                        }
                    };
                }
                face.push(SpecularVertex::new(Interaction::Refract, 1.5, p, n));
            }
            faces.push(face);
        }
    }
    Plates { faces }
}

impl Plates {
    /// Traces the ray from `start` along `dir` through every face; on
    /// success the problem (receiver at distance `t_end` past the last face)
    /// and the traced barycentrics.
    pub fn trace(
        &self,
        start: Vec3,
        dir: Vec3,
        t_end: Float,
    ) -> Option<(Problem, Vec<[Float; 2]>)> {
        let mut o = start;
        let mut d = dir.normalize();
        let mut vertices = Vec::with_capacity(self.faces.len());
        let mut uv = Vec::with_capacity(self.faces.len());
        for face in &self.faces {
            let (t, u, v, vx) = face
                .iter()
                .find_map(|vx| intersect(&o, &d, &vx.p, 1e-6).map(|(t, u, v)| (t, u, v, *vx)))?;
            o += d * t;
            d = scatter(&vx, u, v, &d)?;
            vertices.push(vx);
            uv.push([u, v]);
        }
        Some((Problem::new(start, o + d * t_end, vertices), uv))
    }

    /// `count` solvable problems from seeded random rays (rays that miss a
    /// face or meet total internal reflection are skipped).
    pub fn random_problems(&self, seed: u64, count: usize) -> Vec<(Problem, Vec<[Float; 2]>)> {
        let mut rng = Rng::new(seed);
        let mut out = Vec::with_capacity(count);
        let down = Vec3::new(0.0, 0.0, -1.0);
        while out.len() < count {
            let start = Vec3::new(rng.range(-0.5, 0.5), rng.range(-0.5, 0.5), 1.0);
            let dir = rng.cone(&down, 4f64.to_radians());
            let t_end = rng.range(0.5, 1.5);
            if let Some(p) = self.trace(start, dir, t_end) {
                out.push(p);
            }
        }
        out
    }

    /// The first `k` faces only (k = 1..=30), for shorter chains.
    pub fn truncated(&self, k: usize) -> Plates {
        Plates {
            faces: self.faces[..k.min(self.faces.len())].to_vec(),
        }
    }
}

/// The corners of a random triangle about `size` across in the plane
/// normal to `g` (unit), around the origin, ordered so that
/// `(P1 - P0) x (P2 - P0)` points along `g`.
fn corners(rng: &mut Rng, g: &Vec3, size: Float) -> [Vec3; 3] {
    let f = Frame::from_normal(*g);
    let rot = rng.range(0.0, std::f64::consts::TAU);
    let mut local = [Vec3::zeros(); 3];
    for (j, l) in local.iter_mut().enumerate() {
        let a = rot + j as Float * std::f64::consts::TAU / 3.0 + rng.range(-0.3, 0.3);
        let r = size * rng.range(0.45, 0.6);
        *l = f.s * (r * a.cos()) + f.t * (r * a.sin());
    }
    if (local[1] - local[0]).cross(&(local[2] - local[0])).dot(g) < 0.0 {
        local.swap(1, 2);
    }
    local
}

/// The triangle `local` moved so that its barycentrics `(u, v)` fall on `x`.
fn place(local: &[Vec3; 3], x: Vec3, u: Float, v: Float) -> [Vec3; 3] {
    let at = local[0] + (local[1] - local[0]) * u + (local[2] - local[0]) * v;
    local.map(|l| x + l - at)
}

/// A random solvable chain of the given kinds on small curved triangles
/// (flat triangles of size 0.3 to 0.8 whose vertex normals fan out like a
/// sphere's, convex or concave, tilted up to 35 degrees from the ray), with
/// the traced barycentrics. `None` when the trace met total internal
/// reflection or a side condition failed (draw again).
pub fn curved_chain(rng: &mut Rng, kinds: &[Interaction]) -> Option<(Problem, Vec<[Float; 2]>)> {
    let start = Vec3::new(
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
        rng.range(-1.0, 1.0),
    );
    let mut o = start;
    let mut d = rng.cone(&Vec3::new(0.0, 0.0, 1.0), std::f64::consts::PI);
    let mut vertices = Vec::with_capacity(kinds.len());
    let mut uv = Vec::with_capacity(kinds.len());
    for &kind in kinds {
        let x = o + d * rng.range(1.0, 2.0);
        // The geometric normal faces the ray (R, or T entering) or not (T leaving).
        let facing = kind == Interaction::Reflect || rng.uniform() < 0.5;
        let axis = if facing { -d } else { d };
        let g = rng.cone(&axis, 35f64.to_radians());
        let size = rng.range(0.3, 0.8);
        let local = corners(rng, &g, size);
        let (u, v) = (rng.range(0.1, 0.6), rng.range(0.1, 0.35));
        let p = place(&local, x, u, v);
        let curvature = rng.range(-0.6, 0.6) / size;
        let centre = (p[0] + p[1] + p[2]) / 3.0;
        let n = p.map(|pj| (g + (pj - centre) * curvature).normalize());
        let eta = if kind == Interaction::Refract {
            rng.range(1.2, 1.8)
        } else {
            1.0
        };
        let vx = SpecularVertex::new(kind, eta, p, n);
        d = scatter(&vx, u, v, &d)?;
        o = x;
        vertices.push(vx);
        uv.push([u, v]);
    }
    Some((
        Problem::new(start, o + d * rng.range(1.0, 2.0), vertices),
        uv,
    ))
}

/// A flat triangle (size ~20, centroid at the origin, normal `+z` at every
/// vertex) in the plane `z = 0`.
pub fn flat_triangle(kind: Interaction, eta: Float) -> SpecularVertex {
    let up = Vec3::new(0.0, 0.0, 1.0);
    SpecularVertex::new(
        kind,
        eta,
        [
            Vec3::new(-10.0, -5.0, 0.0),
            Vec3::new(10.0, -5.0, 0.0),
            Vec3::new(0.0, 10.0, 0.0),
        ],
        [up; 3],
    )
}

/// The families of [`hard_chain`]: chains that defeat a plain Newton start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Hard {
    /// Glass plates in air (0.5 to 1.5 apart, 0.5 to 1 thick), faces tilted
    /// up to 4 degrees from the ray, vertex normals perturbed by up to 0.02.
    Plates,
    /// Thin curved shells: glass 0.002 to 0.02 thick between two parallel
    /// faces whose normals fan out like a sphere's (the two vertices of a
    /// shell nearly meet: the normalization-free cost's degenerate roots
    /// lie close by).
    Shells,
    /// Plates, one of whose faces the path leaves within 0.5 to 3 degrees
    /// of the critical angle, its point within 0.03 of the centroid (a
    /// small step turns the refraction into total internal reflection).
    NearTir,
    /// Plates with mirrors: in air, one vertex in four reflects (tilted up
    /// to 30 degrees).
    Mixed,
    /// Plates as a real mesh's triangles: faces tilted up to 20 degrees,
    /// vertex normals (interpolated) off the face's by up to about 8
    /// degrees each, as a coarse mesh's smoothed normals are.
    Meshes,
    /// Curved interfaces: every face's vertex normals fan out like a
    /// sphere's or a wave's, convex or concave, up to 0.6 radians across
    /// the triangle; faces tilted up to 10 degrees.
    Wavy,
    /// Near-grazing entry: one face the path enters is met 70 to 82
    /// degrees from its normal (a silhouette: where refraction bends most
    /// and Fresnel reflects most), the others tilted up to 4 degrees, every
    /// vertex normal perturbed as [`Hard::Meshes`]'.
    Grazing,
    /// Mixed reflections and refractions on curved, perturbed faces: one
    /// vertex in three a mirror tilted up to 30 degrees, every normal fanned
    /// as [`Hard::Wavy`]'s and perturbed as [`Hard::Meshes`]'.
    CurvedMixed,
}

impl Hard {
    /// Every family.
    pub const ALL: [Hard; 8] = [
        Hard::Plates,
        Hard::Shells,
        Hard::NearTir,
        Hard::Mixed,
        Hard::Meshes,
        Hard::Wavy,
        Hard::Grazing,
        Hard::CurvedMixed,
    ];

    /// The families that stand for real meshes' chains (interpolated and
    /// perturbed normals, curved faces, grazing entry, R and T mixed).
    pub const MESHES: [Hard; 4] = [Hard::Meshes, Hard::Wavy, Hard::Grazing, Hard::CurvedMixed];

    /// The family's name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Hard::Plates => "plates",
            Hard::Shells => "shells",
            Hard::NearTir => "near-tir",
            Hard::Mixed => "mixed",
            Hard::Meshes => "meshes",
            Hard::Wavy => "wavy",
            Hard::Grazing => "grazing",
            Hard::CurvedMixed => "curved-mixed",
        }
    }
}

/// A seeded hard chain of `k` vertices of `family`, built by tracing a ray
/// forward (so its solution is known: the returned barycentrics). Each
/// triangle is 3 to 6 units across with the path's point within 0.15 of
/// the centroid in each barycentric (up to about a unit away), so that
/// `(1/3, 1/3)` starts off the solution at every vertex. `None` when
/// the trace failed a side condition or met total internal reflection
/// (draw again).
pub fn hard_chain(rng: &mut Rng, k: usize, family: Hard) -> Option<(Problem, Vec<[Float; 2]>)> {
    let start = Vec3::new(rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), 2.0);
    let mut o = start;
    let mut d = rng.cone(&Vec3::new(0.0, 0.0, -1.0), 10f64.to_radians());
    let mut inside = false;
    let mut vertices = Vec::with_capacity(k);
    let mut uv = Vec::with_capacity(k);
    let eta = rng.range(1.3, 1.8);
    // The vertex that passes near the critical angle (a leaving one).
    let near = 2 * (rng.uniform() * (k / 2) as Float) as usize + 1;
    let mut entered = Vec3::zeros();
    // The entering vertex met near grazing (drawn only for that family).
    let grazing = if family == Hard::Grazing {
        2 * (rng.uniform() * k.div_ceil(2) as Float) as usize
    } else {
        usize::MAX
    };
    for i in 0..k {
        let mirror = match family {
            Hard::Mixed => !inside && rng.uniform() < 0.25,
            Hard::CurvedMixed => !inside && rng.uniform() < 1.0 / 3.0,
            _ => false,
        };
        let kind = if mirror {
            Interaction::Reflect
        } else {
            Interaction::Refract
        };
        let gap = match (family, inside) {
            (Hard::Shells, true) => rng.range(0.002, 0.02),
            (_, true) => rng.range(0.5, 1.0),
            (_, false) => rng.range(0.5, 1.5),
        };
        let x = o + d * gap;
        // The geometric normal: towards the ray for a mirror or a face the
        // path enters, along it for a face it leaves; tilted off the ray.
        let axis = if inside { d } else { -d };
        let near_tir = family == Hard::NearTir && inside && i == near;
        let g = if family == Hard::Shells && inside {
            // The shell's far face is parallel to its near one.
            -entered
        } else if near_tir {
            let critical = (1.0 / eta).asin();
            let theta = critical - rng.range(0.5, 3.0).to_radians();
            tilted(rng, &axis, theta)
        } else if i == grazing {
            let theta = rng.range(70.0, 82.0).to_radians();
            tilted(rng, &axis, theta)
        } else {
            let tilt = match family {
                _ if mirror => 30.0,
                Hard::Shells | Hard::Wavy | Hard::CurvedMixed => 10.0,
                Hard::Meshes => 20.0,
                _ => 4.0,
            };
            rng.cone(&axis, f64::to_radians(tilt))
        };
        let size = rng.range(3.0, 6.0);
        let local = corners(rng, &g, size);
        let off = if near_tir { 0.03 } else { 0.15 };
        let (u, v) = (
            1.0 / 3.0 + rng.range(-off, off),
            1.0 / 3.0 + rng.range(-off, off),
        );
        let p = place(&local, x, u, v);
        let centre = (p[0] + p[1] + p[2]) / 3.0;
        // Curvature (normals fanned across the triangle) and perturbation
        // (each vertex normal off on its own) per family.
        let (curvature, perturbation) = match family {
            Hard::Shells => (0.3, 0.0),
            Hard::Wavy => (0.6, 0.0),
            Hard::CurvedMixed => (0.6, 0.08),
            Hard::Meshes | Hard::Grazing => (0.0, 0.08),
            _ => (0.0, 0.02),
        };
        // (Numbers are drawn only where used, so that each family's chains
        // stay those it had before the others were added.)
        let curvature = if curvature > 0.0 {
            rng.range(-curvature, curvature) / size
        } else {
            0.0
        };
        let n = p.map(|pj| {
            let e = if perturbation > 0.0 {
                Vec3::new(
                    rng.range(-perturbation, perturbation),
                    rng.range(-perturbation, perturbation),
                    rng.range(-perturbation, perturbation),
                )
            } else {
                Vec3::zeros()
            };
            (g + (pj - centre) * curvature + e).normalize()
        });
        let vx = SpecularVertex::new(kind, if mirror { 1.0 } else { eta }, p, n);
        d = scatter(&vx, u, v, &d)?;
        o = x;
        if !mirror {
            inside = !inside;
        }
        entered = g;
        vertices.push(vx);
        uv.push([u, v]);
    }
    Some((
        Problem::new(start, o + d * rng.range(0.5, 1.5), vertices),
        uv,
    ))
}

/// A unit vector `theta` off `axis`, at a uniform azimuth.
fn tilted(rng: &mut Rng, axis: &Vec3, theta: Float) -> Vec3 {
    let f = Frame::from_normal(*axis);
    let phi = rng.range(0.0, std::f64::consts::TAU);
    f.to_world(Vec3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    ))
}

/// `count` hard chains of `k` vertices of `family` from `seed` (failed
/// draws are drawn again).
pub fn hard_chains(
    seed: u64,
    k: usize,
    family: Hard,
    count: usize,
) -> Vec<(Problem, Vec<[Float; 2]>)> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        if let Some(c) = hard_chain(&mut rng, k, family) {
            out.push(c);
        }
    }
    out
}
