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
}

/// The running sums of the triangles' areas.
fn cumulative_areas(triangles: &[Triangle]) -> Vec<Float> {
    triangles
        .iter()
        .scan(0.0, |sum, t| {
            *sum += t.area();
            Some(*sum)
        })
        .collect()
}

impl AreaLight {
    /// The emitter over `triangles` with `radiance`, stood for by `m`
    /// stratified points ([`stratified_points`], unrotated), each a cosine
    /// lobe along its triangle's geometric normal with intensity `L A / m`:
    /// together the flux `pi L A`.
    pub fn new(name: String, triangles: Vec<Triangle>, radiance: Rgb, m: u32) -> Self {
        let points = lobe_points(&triangles, radiance, m.max(1), [0.0; 3]);
        AreaLight {
            name,
            cumulative: cumulative_areas(&triangles),
            triangles,
            radiance,
            points,
            sphere: None,
        }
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
        AreaLight {
            name,
            cumulative: cumulative_areas(&triangles),
            triangles,
            radiance,
            points,
            sphere: Some((center, radius)),
        }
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
        let m = (self.points.len() as u32).max(1);
        let shift = point_rotation(seed);
        self.points = match self.sphere {
            Some((c, r)) => ball_lights(c, r, self.radiance, m, shift),
            None => lobe_points(&self.triangles, self.radiance, m, shift),
        };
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

/// The toroidal shift of `seed` for the points standing for area lights:
/// three uniform numbers of a stream of their own, zero for seed 0 (the
/// default render keeps the unrotated sets).
pub fn point_rotation(seed: u64) -> [Float; 3] {
    if seed == 0 {
        return [0.0; 3];
    }
    let mut rng = crate::math::Pcg32::new(
        crate::render::sampling::derive_seed(0x6172_6561_2d70_7473, seed),
        7,
    );
    [rng.uniform(), rng.uniform(), rng.uniform()]
}

/// The `m` cosine lobes standing for a Lambertian emitter of `radiance`
/// over `tris`, at the [`stratified_points`] rotated by `shift`, each of
/// intensity `L A / m` along its triangle's geometric normal.
fn lobe_points(tris: &[Triangle], radiance: Rgb, m: u32, shift: [Float; 3]) -> Vec<PointLight> {
    let area: Float = tris.iter().map(Triangle::area).sum();
    let intensity = radiance * (area / m as Float);
    stratified_points(tris, m, [shift[0], shift[1]])
        .into_iter()
        .map(|(position, t)| PointLight {
            position,
            intensity,
            normal: Some(tris[t].geometric_normal()),
            spot: None,
        })
        .collect()
}

/// The `m` isotropic points of intensity `L pi r^2 / m` inside a sphere
/// emitter ([`ball_points`] rotated by `shift`).
fn ball_lights(
    center: Vec3,
    radius: Float,
    radiance: Rgb,
    m: u32,
    shift: [Float; 3],
) -> Vec<PointLight> {
    let intensity = radiance * (std::f64::consts::PI * radius * radius / m as Float);
    ball_points(m, shift)
        .into_iter()
        .map(|q| PointLight {
            position: center + q * radius,
            intensity,
            normal: None,
            spot: None,
        })
        .collect()
}

/// `m` points spread uniformly by area over `tris`, each with the index of
/// its triangle: point `i` takes `u = (i + 1/2) / m + s_0` along the
/// cumulative area (which picks the triangle, then is rescaled to `[0, 1)`
/// within it) and `v = radical_inverse_2(i) + s_1`, both modulo 1, mapped
/// into the triangle by the uniform warp `b1 = 1 - sqrt(u)`, `b2 = v
/// sqrt(u)` (Shirley, "Graphics Gems" triangle sampling). Stratified along
/// `u`, a Hammersley set in `(u, v)` under the toroidal shift `s`
/// ([`AreaLight::rotate_points`]). Where a triangle gets only a few points
/// (a disk's fan of slivers) they are not stratified within it: the error
/// then falls more slowly with `m` (BENCHMARKS.md, "Area lights").
pub fn stratified_points(tris: &[Triangle], m: u32, shift: [Float; 2]) -> Vec<(Vec3, usize)> {
    let areas: Vec<Float> = tris.iter().map(Triangle::area).collect();
    let total: Float = areas.iter().sum();
    let mut out = Vec::with_capacity(m as usize);
    if tris.is_empty() || total <= 0.0 {
        return out;
    }
    // The running sums of the areas before each triangle.
    let before: Vec<Float> = areas
        .iter()
        .scan(0.0, |sum, a| {
            let b = *sum;
            *sum += a;
            Some(b)
        })
        .collect();
    for i in 0..m {
        let target = ((i as Float + 0.5) / m as Float + shift[0]).fract() * total;
        // The last triangle whose running sum is not above the target.
        let t = (before[1..].partition_point(|&b| b <= target)).min(tris.len() - 1);
        let u = ((target - before[t]) / areas[t]).clamp(0.0, 1.0);
        let v = (crate::render::sampling::radical_inverse_2(i) + shift[1]).fract();
        let su = u.sqrt();
        let (b1, b2) = (1.0 - su, v * su);
        out.push((tris[t].point(b1, b2), t));
    }
    out
}

/// `m` points of the unit ball whose projection onto any plane through
/// its centre is uniform over the unit disc: volume density proportional
/// to `1 / sqrt(1 - s^2)` at radius `s` (the chord through a point of the
/// disc at distance `rho` then has weight `pi` whatever `rho`). With `s =
/// sin t` the radial density is `sin^2 t` on `[0, pi/2]`, of distribution
/// `(t - sin t cos t) / (pi / 2)`, inverted by bisection. Directions are a
/// spherical Fibonacci set (Swinbank and Purser 2006), radii stratified by
/// the base-2 radical inverse of the index, so that the two do not align;
/// the three (`z`, `phi` and the radius) are shifted modulo 1 by `shift`
/// ([`AreaLight::rotate_points`]), which keeps each point's density.
pub fn ball_points(m: u32, shift: [Float; 3]) -> Vec<Vec3> {
    let golden = (5.0_f64.sqrt() - 1.0) / 2.0;
    (0..m)
        .map(|i| {
            let z = 1.0 - 2.0 * ((i as Float + 0.5) / m as Float + shift[0]).fract();
            let rho = (1.0 - z * z).max(0.0).sqrt();
            let phi = std::f64::consts::TAU * (i as Float * golden + shift[1]).fract();
            let dir = Vec3::new(rho * phi.cos(), rho * phi.sin(), z);
            let u = (crate::render::sampling::radical_inverse_2(i) + 0.5 / m as Float + shift[2])
                .fract();
            let cdf = |t: Float| (t - t.sin() * t.cos()) / std::f64::consts::FRAC_PI_2;
            let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if cdf(mid) < u {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            dir * (0.5 * (lo + hi)).sin()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(p: [Vec3; 3]) -> Triangle {
        Triangle {
            p,
            n: [Vec3::z(); 3],
            material: 0,
            mesh: 0,
        }
    }

    #[test]
    fn ball_points_project_uniformly_onto_every_disc() {
        // Projected along any axis, a uniform disc: the share within radius
        // rho is rho^2, so the mean of rho^2 is 1/2 and of rho^4 is 1/3.
        for shift in [[0.0; 3], point_rotation(5)] {
            ball_points_project_uniformly(&ball_points(4096, shift));
        }
        // A sphere's points carry its intensity L pi r^2 in all.
        let s = AreaLight::sphere(
            "s".into(),
            Vec::new(),
            Rgb::splat(2.0),
            Vec3::zeros(),
            0.5,
            16,
        );
        let total: Float = s.points.iter().map(|p| p.intensity.0[0]).sum();
        assert!((total - 2.0 * std::f64::consts::PI * 0.25).abs() < 1e-12);
    }

    fn ball_points_project_uniformly(pts: &[Vec3]) {
        assert!(pts.iter().all(|p| p.norm() <= 1.0));
        for axis in [
            Vec3::z(),
            Vec3::x(),
            Vec3::new(1.0, 2.0, -0.5).normalize(),
            Vec3::new(-0.3, 0.1, 0.9).normalize(),
        ] {
            let rho2: Vec<Float> = pts
                .iter()
                .map(|p| (p - axis * p.dot(&axis)).norm_squared())
                .collect();
            let m2 = rho2.iter().sum::<Float>() / rho2.len() as Float;
            let m4 = rho2.iter().map(|r| r * r).sum::<Float>() / rho2.len() as Float;
            assert!((m2 - 0.5).abs() < 0.01, "{axis:?}: {m2}");
            assert!((m4 - 1.0 / 3.0).abs() < 0.01, "{axis:?}: {m4}");
            // Centred, too.
            let c = pts.iter().fold(Vec3::zeros(), |s, p| s + p) / pts.len() as Float;
            assert!(c.norm() < 0.01, "{c:?}");
        }
    }

    #[test]
    fn stratified_points_cover_a_square_evenly() {
        // The unit square as two triangles: points spread evenly over both.
        let (a, b, c, d) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let tris = [tri([a, b, c]), tri([a, c, d])];
        let pts = stratified_points(&tris, 64, [0.0; 2]);
        assert_eq!(pts.len(), 64);
        // Each triangle gets half; every point inside the square.
        let below = pts.iter().filter(|(p, _)| p.y <= p.x).count();
        assert_eq!(below, 32);
        assert!(pts.iter().all(|(p, t)| (0.0..=1.0).contains(&p.x)
            && (0.0..=1.0).contains(&p.y)
            && (*t == 0) == (p.y <= p.x)));
        // The centroid of the set is near the square's centre.
        let mean = pts.iter().fold(Vec3::zeros(), |s, (p, _)| s + p) / 64.0;
        assert!((mean - Vec3::new(0.5, 0.5, 0.0)).norm() < 0.05, "{mean:?}");
    }

    #[test]
    fn rotated_points_are_uniform_one_by_one_and_stratified_together() {
        // A 2 x 1 rectangle as two triangles of unequal shape. Over 4,000
        // rotations, each point of a 4-point set is uniform by area: its
        // mean is the centroid and its x uniform on [0, 2] (the share of
        // x < 1/2 is 1/4), to 4 standard errors; within one rotation the
        // set stays one point per quarter of the area (stratified along u).
        let (a, b, c, d) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let tris = [tri([a, b, c]), tri([a, c, d])];
        let n = 4000;
        let mut mean = [Vec3::zeros(); 4];
        let mut left = [0usize; 4];
        for seed in 1..=n {
            let pts = stratified_points(&tris, 4, {
                let r = point_rotation(seed);
                [r[0], r[1]]
            });
            let per_triangle = pts.iter().filter(|(_, t)| *t == 0).count();
            assert_eq!(per_triangle, 2, "seed {seed}: {pts:?}");
            for (i, (p, _)) in pts.iter().enumerate() {
                mean[i] += p / n as Float;
                left[i] += usize::from(p.x < 0.5);
            }
        }
        let se_x = (1.0 / 3.0 / n as Float).sqrt(); // var of U(0, 2)
        let se_share = (0.25 * 0.75 / n as Float).sqrt();
        for i in 0..4 {
            assert!((mean[i].x - 1.0).abs() < 4.0 * se_x, "{i}: {:?}", mean[i]);
            assert!((mean[i].y - 0.5).abs() < 4.0 * se_x, "{i}: {:?}", mean[i]);
            let share = left[i] as Float / n as Float;
            assert!((share - 0.25).abs() < 4.0 * se_share, "{i}: {share}");
        }
        // Seed 0 keeps the unrotated set; other seeds move it.
        assert_eq!(point_rotation(0), [0.0; 3]);
        assert_ne!(point_rotation(1), point_rotation(2));
        let mut l = AreaLight::new("r".into(), tris.to_vec(), Rgb::splat(1.0), 16);
        let before = l.points.clone();
        l.rotate_points(0);
        assert_eq!(l.points, before);
        l.rotate_points(3);
        assert_eq!(l.points.len(), 16);
        assert!(
            l.points
                .iter()
                .zip(&before)
                .all(|(p, q)| p.position != q.position)
        );
        let flux = |ps: &[PointLight]| ps.iter().map(|p| p.intensity.0[0]).sum::<Float>();
        assert!((flux(&l.points) - flux(&before)).abs() < 1e-12);
    }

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
        let (a, b, c, d) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        );
        let l = AreaLight::new(
            "r".into(),
            vec![tri([a, b, c]), tri([a, c, d])],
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
