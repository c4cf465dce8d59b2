//! Lights: point lights and area emitters.
//!
//! Every estimator that needs a path's light end to be a point (path cuts,
//! the photon tuples, the solver, the gather, the splat) sees a light as its
//! [`Light::points`]: a point light is one; an area emitter (a sphere too)
//! is a deterministic stratified set of points on it, each a *cosine-lobe*
//! point light carrying its share of the emitter's flux. The direct light
//! ([`crate::render::emitters`]) and the light tracer sample an area
//! emitter exactly instead ([`AreaLight::point_at`], [`AreaLight::sample`]).

use crate::math::{Float, Rgb, Vec3};
use crate::scene::Triangle;

use super::light_points::{ball_lights, lobe_points};
pub use super::light_points::{ball_points, point_rotation, stratified_points};

/// A point light: position (scene units) and radiant intensity `I` in W/sr
/// per RGB channel, either isotropic or a cosine lobe about `normal`:
/// `I(w) = I max(0, n . w)`, the intensity of a small Lambertian patch of
/// radiance `L` and area `A` (`I = L A`), which emits on one side only.
/// The irradiance at distance `d` facing the light is `I(w) / d^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    /// Position.
    pub position: Vec3,
    /// Intensity, W/sr (along `normal` for a lobe).
    pub intensity: Rgb,
    /// The unit axis of a cosine lobe; `None`: isotropic.
    pub normal: Option<Vec3>,
    /// A spot's falloff about its axis (Mitsuba's `spot`); `None`: none.
    pub spot: Option<Spot>,
}

impl PointLight {
    /// An isotropic point light.
    pub fn isotropic(position: Vec3, intensity: Rgb) -> Self {
        PointLight {
            position,
            intensity,
            normal: None,
            spot: None,
        }
    }

    /// The intensity towards the direction `w` (any length; W/sr): `I` for
    /// an isotropic light, `I max(0, n . w / |w|)` for a lobe (so that an
    /// isotropic light costs no normalization).
    pub fn intensity_towards(&self, w: Vec3) -> Rgb {
        let i = match self.normal {
            None => self.intensity,
            Some(n) => self.intensity * (n.dot(&w) / w.norm()).max(0.0),
        };
        match &self.spot {
            Some(s) => i * s.falloff(w),
            None => i,
        }
    }

    /// A spot light at `position` of intensity `intensity` along its axis
    /// ([`Spot`]).
    pub fn spot(position: Vec3, intensity: Rgb, spot: Spot) -> Self {
        PointLight {
            position,
            intensity,
            normal: None,
            spot: Some(spot),
        }
    }

    /// The flux (W): `4 pi I` isotropic, `pi I` for a cosine lobe, `I`
    /// times [`Spot::solid_angle`] for a spot.
    pub fn flux(&self) -> Rgb {
        if let Some(s) = &self.spot {
            return self.intensity * s.solid_angle();
        }
        match self.normal {
            None => self.intensity * (4.0 * std::f64::consts::PI),
            Some(_) => self.intensity * std::f64::consts::PI,
        }
    }

    /// The flux (W) the light sends through the triangle `p` (a beam of
    /// directions): `I Omega` isotropic, with `Omega` the triangle's solid
    /// angle; for a lobe `I` times its projected solid angle on the front
    /// side, `int max(0, n . w) dw`, exactly by Lambert's formula for a
    /// polygon after clipping it to the front half-space
    /// ([`projected_solid_angle`]); for a spot, `I` times its falloff
    /// integrated over the triangle ([`Spot::over_triangle`]).
    pub fn beam_flux(&self, p: &[Vec3; 3]) -> Rgb {
        if let Some(s) = &self.spot {
            return self.intensity * s.over_triangle(self.position, p);
        }
        match self.normal {
            None => self.intensity * solid_angle(self.position, p),
            Some(n) => self.intensity * projected_solid_angle(self.position, n, p),
        }
    }
}

/// Mitsuba 3's spot falloff about a unit `axis`: 1 within `beam` radians
/// of it, falling linearly in the angle to 0 at `cutoff`, 0 beyond
/// (`spot.cpp`'s `falloff_curve`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spot {
    /// The unit axis.
    pub axis: Vec3,
    /// The cutoff angle (radians).
    pub cutoff: Float,
    /// The angle of the full beam (radians), `<= cutoff`.
    pub beam: Float,
}

/// The most levels [`Spot::over_triangle`] splits a triangle that crosses
/// the falloff's transition.
const SPOT_LEVELS: u32 = 6;

impl Spot {
    /// The falloff towards `w` (any length).
    pub fn falloff(&self, w: Vec3) -> Float {
        let c = self.axis.dot(&w) / w.norm();
        if c >= self.beam.cos() {
            return 1.0;
        }
        if c <= self.cutoff.cos() {
            return 0.0;
        }
        ((self.cutoff - c.clamp(-1.0, 1.0).acos()) / (self.cutoff - self.beam)).clamp(0.0, 1.0)
    }

    /// `int falloff dw` over the sphere: `2 pi (1 - cos(beam))` plus the
    /// transition's `2 pi / (g - b) int_b^g (g - t) sin(t) dt`, together
    /// `2 pi (1 + (sin(b) - sin(g)) / (g - b))` (`2 pi (1 - cos(g))` as `b
    /// -> g`).
    pub fn solid_angle(&self) -> Float {
        let (b, g) = (self.beam, self.cutoff);
        let tau = std::f64::consts::TAU;
        if g - b <= 1e-9 {
            return tau * (1.0 - g.cos());
        }
        tau * (1.0 + (b.sin() - g.sin()) / (g - b))
    }

    /// `int falloff dw` over the triangle `p` seen from `o`: its solid angle
    /// where it lies within the beam (a spherical triangle lies within a
    /// cap holding its corners), nothing where its directions' cone lies
    /// beyond the cutoff, else the sum over its midpoint split, to
    /// [`SPOT_LEVELS`] levels and then the falloff at the centroid times
    /// the solid angle (the transition's one approximation).
    pub fn over_triangle(&self, o: Vec3, p: &[Vec3; 3]) -> Float {
        self.split(o, p, 0)
    }

    fn split(&self, o: Vec3, p: &[Vec3; 3], level: u32) -> Float {
        let d = p.map(|x| (x - o).normalize());
        let cb = self.beam.cos();
        if d.iter().all(|v| self.axis.dot(v) >= cb) {
            return solid_angle(o, p);
        }
        let centre = (d[0] + d[1] + d[2]).normalize();
        let angle = |u: &Vec3, v: &Vec3| u.dot(v).clamp(-1.0, 1.0).acos();
        let radius = d.iter().map(|v| angle(&centre, v)).fold(0.0, Float::max);
        if angle(&centre, &self.axis) - radius > self.cutoff {
            return 0.0;
        }
        if level >= SPOT_LEVELS {
            return self.falloff(centre) * solid_angle(o, p);
        }
        let m = [
            0.5 * (p[0] + p[1]),
            0.5 * (p[1] + p[2]),
            0.5 * (p[2] + p[0]),
        ];
        self.split(o, &[p[0], m[0], m[2]], level + 1)
            + self.split(o, &[m[0], p[1], m[1]], level + 1)
            + self.split(o, &[m[2], m[1], p[2]], level + 1)
            + self.split(o, &m, level + 1)
    }
}

/// An emitter with area: a Lambertian surface of radiance `L` (W/(m^2 sr))
/// emitting on the side its normals point to, with the flux `pi L A`.
#[derive(Clone, Debug, PartialEq)]
pub struct AreaLight {
    /// The name (shape id or file) it was loaded from.
    pub name: String,
    /// The emitting triangles (world space; the geometric normal is the
    /// emitting side). The emitter is not part of the scene's geometry.
    pub triangles: Vec<Triangle>,
    /// Radiance, W/(m^2 sr).
    pub radiance: Rgb,
    /// The points standing for it: stratified cosine lobes
    /// ([`AreaLight::new`]), or isotropic points inside a sphere
    /// ([`AreaLight::sphere`]).
    pub points: Vec<PointLight>,
    /// For a sphere: its centre and radius (`triangles` tessellate it).
    pub sphere: Option<(Vec3, Float)>,
    /// The triangles' cumulative areas, for picking one by area.
    cumulative: Vec<Float>,
    /// The toroidal shift the points were drawn under ([`point_rotation`];
    /// zero: the unrotated set).
    rotation: [Float; 3],
}

impl AreaLight {
    /// The emitter `name` over `triangles` with `radiance`, stood for by
    /// `points` (`sphere`: the centre and radius of a spherical one), with
    /// the running sums of the triangles' areas.
    fn with_points(
        name: String,
        triangles: Vec<Triangle>,
        radiance: Rgb,
        points: Vec<PointLight>,
        sphere: Option<(Vec3, Float)>,
    ) -> Self {
        let cumulative = triangles
            .iter()
            .scan(0.0, |sum, t| {
                *sum += t.area();
                Some(*sum)
            })
            .collect();
        AreaLight {
            name,
            triangles,
            radiance,
            points,
            sphere,
            cumulative,
            rotation: [0.0; 3],
        }
    }

    /// The emitter over `triangles` with `radiance`, stood for by `m`
    /// stratified points ([`stratified_points`], unrotated), each a cosine
    /// lobe along its triangle's geometric normal with intensity `L A / m`:
    /// together the flux `pi L A`.
    pub fn new(name: String, triangles: Vec<Triangle>, radiance: Rgb, m: u32) -> Self {
        let points = lobe_points(&triangles, radiance, m.max(1), [0.0; 3]);
        Self::with_points(name, triangles, radiance, points, None)
    }

    /// A sphere of `radius` at `center` emitting `radiance` outwards
    /// (`triangles` tessellate it, for export), stood for by `m` isotropic
    /// points of intensity `L pi r^2 / m` inside it ([`ball_points`]): from
    /// every direction a Lambertian sphere is a disc of radiance `L`,
    /// intensity `L pi r^2`, and these points project onto that disc
    /// uniformly, so that together they carry the sphere's intensity
    /// towards every direction exactly (cosine lobes on its surface do so
    /// only as `m` grows) and its shadows and caustics are soft.
    pub fn sphere(
        name: String,
        triangles: Vec<Triangle>,
        radiance: Rgb,
        center: Vec3,
        radius: Float,
        m: u32,
    ) -> Self {
        let points = ball_lights(center, radius, radiance, m.max(1), [0.0; 3]);
        Self::with_points(name, triangles, radiance, points, Some((center, radius)))
    }

    /// Redraws the points standing for the emitter under the
    /// Cranley-Patterson rotation of `seed` ([`point_rotation`]; seed 0
    /// keeps the unrotated set): each point is then uniform over the
    /// emitter (by area on triangles, by the ball's projected density on a
    /// sphere) while the set stays stratified, so the sum over the points
    /// is an unbiased estimate of the emitter's integral whose mean over
    /// seeds converges to that integral, where a fixed set converges to a
    /// fixed `M`-point quadrature (Cranley and Patterson 1976, "Randomization
    /// of number theoretic methods for multiple integration").
    pub fn rotate_points(&mut self, seed: u64) {
        self.redraw_points((self.points.len() as u32).max(1), seed);
    }

    /// [`AreaLight::rotate_points`] with `m` points (at least one) instead
    /// of the count it has.
    pub fn redraw_points(&mut self, m: u32, seed: u64) {
        let m = m.max(1);
        let shift = point_rotation(seed);
        self.rotation = shift;
        self.points = match self.sphere {
            Some((c, r)) => ball_lights(c, r, self.radiance, m, shift),
            None => lobe_points(&self.triangles, self.radiance, m, shift),
        };
    }

    /// The toroidal shift its points were drawn under
    /// ([`AreaLight::redraw_points`]; zero: the unrotated set), which the
    /// splat's cells take too.
    pub fn rotation(&self) -> [Float; 3] {
        self.rotation
    }

    /// The emitting area.
    pub fn area(&self) -> Float {
        match self.sphere {
            Some((_, r)) => 4.0 * std::f64::consts::PI * r * r,
            None => self.cumulative.last().copied().unwrap_or(0.0),
        }
    }

    /// A point and direction of emission for the uniform numbers `u`
    /// (position) and `w` (direction), with its unit normal: the point
    /// uniform by area ([`Self::point_at`]), the direction
    /// cosine-distributed about the normal (Malley's method), so that every
    /// sample carries the same flux `pi L A / N` of `N`. `None` without
    /// area.
    pub fn sample(&self, u: [Float; 2], w: [Float; 2]) -> Option<(Vec3, Vec3, Vec3)> {
        let r = w[0].sqrt();
        let phi = std::f64::consts::TAU * w[1];
        let local = Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - w[0]).max(0.0).sqrt());
        let (p, n) = self.point_at(u)?;
        let dir = crate::math::Frame::from_normal(n).to_world(local);
        Some((p, dir, n))
    }

    /// The point of the emitter and its unit (emitting) normal for the
    /// uniform numbers `u`, uniform by area (density `1 / A`): on a sphere
    /// by Archimedes' map (`z` uniform in `[-1, 1]`); on triangles the one
    /// `u[0]` picks along the cumulative areas, `u[0]` rescaled within it,
    /// by the warp `b1 = 1 - sqrt(u0)`, `b2 = u1 sqrt(u0)`. `None` without
    /// area.
    pub fn point_at(&self, u: [Float; 2]) -> Option<(Vec3, Vec3)> {
        if let Some((c, radius)) = self.sphere {
            let z = 1.0 - 2.0 * u[0];
            let s = (1.0 - z * z).max(0.0).sqrt();
            let a = std::f64::consts::TAU * u[1];
            let n = Vec3::new(s * a.cos(), s * a.sin(), z);
            return Some((c + n * radius, n));
        }
        let total = self.area();
        if total.is_nan() || total <= 0.0 {
            return None;
        }
        // Pick the triangle by area with u[0] (a binary search of the
        // cumulative areas), rescaled within it.
        let target = u[0] * total;
        let t = self
            .cumulative
            .partition_point(|&c| c <= target)
            .min(self.triangles.len() - 1);
        let before = if t > 0 { self.cumulative[t - 1] } else { 0.0 };
        let tri = &self.triangles[t];
        let a = self.cumulative[t] - before;
        let u0 = if a > 0.0 {
            ((target - before) / a).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let su = u0.sqrt();
        Some((tri.point(1.0 - su, u[1] * su), tri.geometric_normal()))
    }

    /// The point of a triangle emitter and its unit normal for three
    /// uniform numbers: `pick` chooses the triangle by area, `uv` the point
    /// in it (the warp of [`Self::point_at`]), so that a stratified `uv`
    /// stays stratified on each triangle however thin (a disk's fan).
    /// Density `1 / A`; `None` without area or on a sphere.
    pub fn point_in(&self, pick: Float, uv: [Float; 2]) -> Option<(Vec3, Vec3)> {
        let total = self.area();
        if self.sphere.is_some() || total.is_nan() || total <= 0.0 {
            return None;
        }
        let t = self
            .cumulative
            .partition_point(|&c| c <= pick * total)
            .min(self.triangles.len() - 1);
        let tri = &self.triangles[t];
        let su = uv[0].sqrt();
        Some((tri.point(1.0 - su, uv[1] * su), tri.geometric_normal()))
    }
}

/// A light of the scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Light {
    /// A point light.
    Point(PointLight),
    /// An area emitter.
    Area(AreaLight),
    /// Radiance from infinitely far away (no points: it lights the
    /// direct light and the indirect light's next events, not caustics).
    Environment(crate::scene::Environment),
}

impl Light {
    /// The points that stand for the light where a path's end must be a
    /// point (the module docs).
    pub fn points(&self) -> &[PointLight] {
        match self {
            Light::Point(p) => std::slice::from_ref(p),
            Light::Area(a) => &a.points,
            Light::Environment(_) => &[],
        }
    }

    /// The point light, if it is one, to change it.
    pub fn as_point_mut(&mut self) -> Option<&mut PointLight> {
        match self {
            Light::Point(p) => Some(p),
            _ => None,
        }
    }

    /// The total flux (W).
    pub fn flux(&self) -> Rgb {
        match self {
            Light::Point(p) => p.flux(),
            Light::Area(a) => a.radiance * (std::f64::consts::PI * a.area()),
            Light::Environment(e) => e.flux(),
        }
    }
}

/// The solid angle of the triangle `p` seen from `o` (Van Oosterom and
/// Strackee 1983): `tan(Omega / 2) = |a . (b x c)| / (abc + (a.b)c +
/// (a.c)b + (b.c)a)` for the corner vectors from `o` and their lengths.
///
/// The triple product is taken as `a . ((b - a) x (c - a))`, equal to `a .
/// (b x c)`, so that a light far from a small triangle (a directional
/// light's far point) loses no digits to cancellation.
pub fn solid_angle(o: Vec3, p: &[Vec3; 3]) -> Float {
    let (a, b, c) = (p[0] - o, p[1] - o, p[2] - o);
    let (la, lb, lc) = (a.norm(), b.norm(), c.norm());
    let num = a.dot(&(p[1] - p[0]).cross(&(p[2] - p[0]))).abs();
    let den = la * lb * lc + a.dot(&b) * lc + a.dot(&c) * lb + b.dot(&c) * la;
    2.0 * num.atan2(den)
}

/// The projected solid angle `int max(0, n . w) dw` of the triangle `p`
/// seen from `o`, for the unit normal `n`: the triangle is clipped to the
/// half-space `n . (x - o) >= 0` and Lambert's formula for a polygon,
/// `1/2 sum_i theta_i (n . g_i)` over its edges (`theta_i` the angle an
/// edge subtends, `g_i` the unit normal of the plane through it and `o`,
/// oriented by the polygon's winding as seen from `o`), gives the exact
/// integral (Arvo 1995, "Applications of irradiance tensors", eq. 8).
pub fn projected_solid_angle(o: Vec3, n: Vec3, p: &[Vec3; 3]) -> Float {
    let v: Vec<Vec3> = p.iter().map(|q| q - o).collect();
    let mut poly: Vec<Vec3> = Vec::with_capacity(4);
    for i in 0..3 {
        let (a, b) = (v[i], v[(i + 1) % 3]);
        let (da, db) = (n.dot(&a), n.dot(&b));
        if da >= 0.0 {
            poly.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            poly.push(a + (b - a) * t);
        }
    }
    if poly.len() < 3 {
        return 0.0;
    }
    // Orientation: the polygon's normal seen from `o` decides the sign.
    let mut sum = 0.0;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let g = a.cross(&b);
        let len = g.norm();
        if len == 0.0 {
            continue;
        }
        let theta = len.atan2(a.dot(&b));
        sum += theta * n.dot(&(g / len));
    }
    // Lambert's sum is signed by the winding; the integral is not.
    0.5 * sum.abs()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projected_solid_angle_against_brute_force() {
        // A triangle in front of, across and behind the lobe's plane:
        // Lambert's formula against a fine midpoint sum over directions.
        let o = Vec3::zeros();
        let n = Vec3::new(0.3, 0.2, 1.0).normalize();
        for shift in [1.5, 0.2, -0.3, -2.0] {
            let p = [
                Vec3::new(-1.0, -0.5, shift),
                Vec3::new(1.2, -0.2, shift + 0.4),
                Vec3::new(0.1, 1.1, shift - 0.6),
            ];
            let exact = projected_solid_angle(o, n, &p);
            // Brute force: subdivide the triangle, sum cos * dOmega.
            let k = 400;
            let mut sum = 0.0;
            for i in 0..k {
                for j in 0..k - i {
                    for up in [true, false] {
                        if !up && i + j + 1 >= k {
                            continue;
                        }
                        let (fi, fj) = (i as Float, j as Float);
                        let (b1, b2) = if up {
                            ((fi + 1.0 / 3.0) / k as Float, (fj + 1.0 / 3.0) / k as Float)
                        } else {
                            ((fi + 2.0 / 3.0) / k as Float, (fj + 2.0 / 3.0) / k as Float)
                        };
                        let x = p[0] + (p[1] - p[0]) * b1 + (p[2] - p[0]) * b2;
                        let cell =
                            (p[1] - p[0]).cross(&(p[2] - p[0])).norm() / (2.0 * (k * k) as Float);
                        let d2 = x.norm_squared();
                        let w = x / d2.sqrt();
                        let tn = (p[1] - p[0]).cross(&(p[2] - p[0])).normalize();
                        let d_omega = cell * w.dot(&tn).abs() / d2;
                        sum += n.dot(&w).max(0.0) * d_omega;
                    }
                }
            }
            assert!(
                (exact - sum).abs() <= 2e-3 * sum.max(1e-3),
                "shift {shift}: Lambert {exact}, brute force {sum}"
            );
        }
        // A lobe facing the triangle head-on, tiny: cos * Omega.
        let p = [
            Vec3::new(0.0, 0.0, 10.0),
            Vec3::new(0.01, 0.0, 10.0),
            Vec3::new(0.0, 0.01, 10.0),
        ];
        let ps = projected_solid_angle(o, Vec3::z(), &p);
        assert!((ps / solid_angle(o, &p) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn a_spots_falloff_integrates_as_its_closed_form() {
        // Over the sphere, by a fine midpoint sum in the polar angle; over
        // triangles across the transition, by brute force over their
        // directions.
        let s = Spot {
            axis: Vec3::new(0.2, -1.0, 0.1).normalize(),
            cutoff: 25f64.to_radians(),
            beam: 15f64.to_radians(),
        };
        let n = 200_000;
        let dt = std::f64::consts::PI / n as Float;
        let frame = crate::math::Frame::from_normal(s.axis);
        let sum: Float = (0..n)
            .map(|i| {
                let t = (i as Float + 0.5) * dt;
                let w = frame.to_world(Vec3::new(t.sin(), 0.0, t.cos()));
                s.falloff(w) * std::f64::consts::TAU * t.sin() * dt
            })
            .sum();
        assert!(
            (sum / s.solid_angle() - 1.0).abs() < 1e-6,
            "{sum} vs {}",
            s.solid_angle()
        );
        let o = Vec3::new(0.0, 2.0, 0.0);
        for p in [
            // Wholly in the beam, across the transition, past the cutoff,
            // and one holding the whole cone with its corners outside.
            [
                Vec3::new(0.3, 0.0, 0.3),
                Vec3::new(0.5, 0.0, 0.3),
                Vec3::new(0.4, 0.0, 0.5),
            ],
            [
                Vec3::new(0.3, 0.0, 0.0),
                Vec3::new(1.4, 0.0, 0.4),
                Vec3::new(0.6, 0.0, 1.2),
            ],
            [
                Vec3::new(2.0, 0.0, 2.0),
                Vec3::new(3.0, 0.0, 2.0),
                Vec3::new(2.0, 0.0, 3.0),
            ],
            [
                Vec3::new(-9.0, 0.0, -9.0),
                Vec3::new(9.0, 0.0, -9.0),
                Vec3::new(0.0, 0.0, 9.0),
            ],
        ] {
            let k = 600;
            let mut brute = 0.0;
            let e = (p[1] - p[0]).cross(&(p[2] - p[0]));
            let cell = 0.5 * e.norm() / (k * k) as Float;
            let normal = e.normalize();
            for i in 0..k {
                for j in 0..k - i {
                    for up in [true, false] {
                        if !up && i + j + 1 >= k {
                            continue;
                        }
                        let f = if up { 1.0 / 3.0 } else { 2.0 / 3.0 };
                        let (a, b) = ((i as Float + f) / k as Float, (j as Float + f) / k as Float);
                        let x = p[0] + (p[1] - p[0]) * a + (p[2] - p[0]) * b;
                        let d = x - o;
                        let d2 = d.norm_squared();
                        let w = d / d2.sqrt();
                        brute += s.falloff(w) * cell * w.dot(&normal).abs() / d2;
                    }
                }
            }
            let got = s.over_triangle(o, &p);
            assert!(
                (got - brute).abs() <= 2e-3 * brute.max(1e-4),
                "{p:?}: {got} vs brute force {brute}"
            );
        }
    }

    #[test]
    fn the_solid_angle_of_a_far_small_triangle_keeps_its_digits() {
        // A triangle of area 1e-4 facing a point 1e5 away: Omega = A / d^2
        // to 1e-9 (the plain triple product loses about (d / size)^2 eps).
        let d = 1e5;
        let p = [
            Vec3::new(0.0, 0.0, d),
            Vec3::new(0.01, 0.0, d),
            Vec3::new(0.0, 0.02, d),
        ];
        let want = 1e-4 / (d * d);
        let got = solid_angle(Vec3::new(1e-3, 2e-3, 0.0), &p);
        assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    }

    #[test]
    fn area_light_flux_and_samples() {
        let l = AreaLight::new(
            "r".into(),
            crate::scene::light_points::rectangle(2.0).to_vec(),
            Rgb::splat(3.0),
            16,
        );
        // pi L A, and the points' fluxes sum to it.
        let want = std::f64::consts::PI * 3.0 * 2.0;
        assert!((Light::Area(l.clone()).flux().0[0] - want).abs() < 1e-12);
        let pts: Float = l.points.iter().map(|p| p.flux().0[0]).sum();
        assert!((pts - want).abs() < 1e-12);
        // Samples lie on the rectangle, leave on the front side, and their
        // mean cosine is 2/3 (cosine-distributed).
        let mut rng = crate::math::Pcg32::new(7, 0);
        let mut cos = 0.0;
        for _ in 0..20000 {
            let (p, w, n) = l
                .sample(
                    [rng.uniform(), rng.uniform()],
                    [rng.uniform(), rng.uniform()],
                )
                .unwrap();
            assert!(p.z == 0.0 && (0.0..=2.0).contains(&p.x) && (0.0..=1.0).contains(&p.y));
            assert!(w.dot(&n) >= 0.0 && n == Vec3::z());
            cos += w.z;
        }
        assert!(
            (cos / 20000.0 - 2.0 / 3.0).abs() < 0.01,
            "{}",
            cos / 20000.0
        );
    }
}
