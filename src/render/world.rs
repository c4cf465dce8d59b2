//! The scene with its ray-tracing hierarchy: closest hits with surface
//! data, and segment visibility with robust offsets.

use crate::bvh::Bvh;
use crate::math::{Float, Ray, Rgb, Vec3};
use crate::scene::{Material, PointLight, Scene, Texture};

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

/// A hit seen from the direction a ray arrives from: the normals flipped to
/// that side and the incidence cosine.
#[derive(Clone, Copy, Debug)]
pub struct Facing {
    /// Unit direction of travel of the arriving ray.
    pub d: Vec3,
    /// True when the ray arrives on the side the geometric normal points to
    /// (outside, for a dielectric).
    pub front: bool,
    /// Geometric normal on the arrival side.
    pub ng: Vec3,
    /// Shading normal on the arrival side (the geometric one where the
    /// interpolated normal faces away from the ray).
    pub ns: Vec3,
    /// `ns . (-d)`, in (0, 1].
    pub cos_i: Float,
}

impl Facing {
    /// The indices `(n_i, n_t)` of the incident and transmitted sides of a
    /// dielectric (outside is the geometric normal's side).
    pub fn indices(&self, int_ior: Float, ext_ior: Float) -> (Float, Float) {
        if self.front {
            (ext_ior, int_ior)
        } else {
            (int_ior, ext_ior)
        }
    }

    /// The mirror direction of `d` about `ns`.
    pub fn reflected(&self) -> Vec3 {
        self.d + self.ns * (2.0 * self.cos_i)
    }

    /// The refracted direction of `d` for `eta` = transmitted over incident
    /// index (Snell's law with `ns`), or `None` under total internal reflection.
    pub fn refracted(&self, eta: Float) -> Option<Vec3> {
        let cos_t = crate::contribution::fresnel::refracted_cos(self.cos_i, eta)?;
        Some(self.d / eta + self.ns * (self.cos_i / eta - cos_t))
    }
}

impl SurfaceHit {
    /// The hit as seen by a ray travelling along `dir`.
    pub fn facing(&self, dir: Vec3) -> Facing {
        let d = dir.normalize();
        let front = self.ng.dot(&d) <= 0.0;
        let ng = if front { self.ng } else { -self.ng };
        let mut ns = if self.ns.dot(&ng) >= 0.0 {
            self.ns
        } else {
            -self.ns
        };
        if ns.dot(&d) >= 0.0 {
            ns = ng;
        }
        Facing {
            d,
            front,
            ng,
            ns,
            cos_i: -ns.dot(&d),
        }
    }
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
    /// The points standing for every light ([`crate::scene::Light::points`]),
    /// in light order: what a light index means to the gather, the photon
    /// tuples, path cuts and the splat.
    pub lights: Vec<PointLight>,
    /// Per pixel, the textures the camera sees directly over their means
    /// ([`super::albedo`]); `None` in a scene without textures.
    pub albedo_ratios: Option<Vec<Rgb>>,
    /// The area emitters, for camera paths to see ([`super::emitters`]).
    pub emitters: super::emitters::Emitters,
    /// The specular objects' clusters the camera paths' diffuse bounces
    /// are guided towards ([`super::guide`]).
    pub guide: super::guide::Guide,
    /// The render's seed (`--seed`; 0, the default, keeps every seeded
    /// estimator's fixed seed): the census, the splat's photons and the
    /// direct light's samples derive theirs from it
    /// ([`super::sampling::derive_seed`]).
    pub seed: u64,
}

impl<'a> World<'a> {
    /// Builds the hierarchy over `scene`'s triangles.
    pub fn new(scene: &'a Scene) -> Self {
        let bvh = Bvh::build(&scene.triangles);
        let diag = scene.bounds().diagonal().max(1e-300);
        let mut world = World {
            scene,
            bvh,
            eps: 1e-7 * diag.max(1.0),
            lights: scene.point_lights().copied().collect(),
            albedo_ratios: None,
            emitters: super::emitters::Emitters::new(scene),
            guide: super::guide::Guide::new(scene),
            seed: 0,
        };
        world.albedo_ratios = super::albedo::ratios(&world);
        world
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

    /// The diffuse reflectance at a hit seen from the `front` or the back
    /// ([`Material::diffuse_albedo`] at the hit's surface coordinates);
    /// `None` on a specular material.
    pub fn albedo(&self, hit: &SurfaceHit, front: bool) -> Option<Rgb> {
        match self.material(hit).diffuse_texture(front)? {
            Texture::Constant(c) => Some(*c),
            t => Some(t.eval(self.scene.uv(hit.tri, hit.u, hit.v))),
        }
    }

    /// The diffuse reflectance at a hit the camera sees directly: a
    /// texture's mean times its pixel's ratio to it ([`super::albedo`]),
    /// else [`albedo`](Self::albedo).
    pub fn seen_albedo(&self, hit: &SurfaceHit, front: bool) -> Option<Rgb> {
        let material = self.material(hit);
        if let (Some(r), true) = (&self.albedo_ratios, material.is_textured()) {
            let cam = &self.scene.camera;
            if let Some((x, y)) = cam.raster(hit.p) {
                let i = (x.floor().clamp(0.0, (cam.width - 1) as Float) as usize)
                    + (y.floor().clamp(0.0, (cam.height - 1) as Float) as usize)
                        * cam.width as usize;
                return material.mean_albedo(front).map(|m| m * r[i]);
            }
        }
        self.albedo(hit, front)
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
