//! The scene with its ray-tracing hierarchy: closest hits with surface
//! data, and segment visibility with robust offsets.

use crate::bvh::Bvh;
use crate::math::{Float, Ray, Vec3};
use crate::scene::{Material, Scene};

/// What a ray hit: the point, its normals and material.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    /// Ray parameter of the hit.
    pub t: Float,
    /// The hit point.
    pub p: Vec3,
    /// Unit geometric normal `(p1-p0) x (p2-p0)` (not flipped towards the ray).
    pub ng: Vec3,
    /// Unit interpolated shading normal (not flipped towards the ray).
    pub ns: Vec3,
    /// Global triangle id.
    pub tri: u32,
    /// Barycentric weight of `p1`.
    pub u: Float,
    /// Barycentric weight of `p2`.
    pub v: Float,
}

/// A scene ready for ray queries.
pub struct World<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The hierarchy over all of its triangles.
    pub bvh: Bvh,
    /// Offset, in scene units, that keeps secondary rays off their own surface:
    /// `1e-7` of the scene's bounding diagonal (f64 hit points are accurate
    /// to about `1e-15` of it).
    pub eps: Float,
}

impl<'a> World<'a> {
    /// Builds the hierarchy over `scene`'s triangles.
    pub fn new(scene: &'a Scene) -> Self {
        let bvh = Bvh::build(&scene.triangles);
        let diag = scene.bounds().diagonal().max(1e-300);
        World {
            scene,
            bvh,
            eps: 1e-7 * diag.max(1.0),
        }
    }

    /// The closest hit along `ray`, with its surface data.
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let tris = &self.scene.triangles;
        let h = self.bvh.intersect(tris, ray)?;
        let tri = &tris[h.tri as usize];
        let ns = tri.shading_normal(h.u, h.v);
        let ng = tri.geometric_normal();
        let ns = if ns.norm_squared() > 0.0 {
            ns.normalize()
        } else {
            ng
        };
        Some(SurfaceHit {
            t: h.t,
            p: tri.point(h.u, h.v),
            ng,
            ns,
            tri: h.tri,
            u: h.u,
            v: h.v,
        })
    }

    /// The material at a hit.
    pub fn material(&self, hit: &SurfaceHit) -> &Material {
        self.scene.material_of(hit.tri)
    }

    /// A ray leaving surface point `p` (geometric normal `ng`) along `dir`,
    /// its origin pushed off the surface to the side `dir` points to.
    pub fn spawn(&self, p: Vec3, ng: Vec3, dir: Vec3) -> Ray {
        let side = if ng.dot(&dir) >= 0.0 { 1.0 } else { -1.0 };
        Ray::new(p + ng * (side * self.eps), dir)
    }

    /// True when nothing blocks the open segment between `a` and `b`.
    /// Both ends may lie on surfaces: the first and last `eps` are skipped.
    pub fn visible(&self, a: Vec3, b: Vec3) -> bool {
        let d = b - a;
        let len = d.norm();
        if len <= 2.0 * self.eps {
            return true;
        }
        let f = self.eps / len;
        let ray = Ray::segment(a, d, f, 1.0 - f);
        !self.bvh.occluded(&self.scene.triangles, &ray)
    }
}
