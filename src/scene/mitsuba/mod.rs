//! Mitsuba scene files: import of Mitsuba 0.6 and 3 XML (the subset that
//! caustic scenes use) and export of any scene as Mitsuba 3 XML.
//!
//! Import, phase by phase: [`parse`] (XML, `<default>`, `$name`,
//! `<include>`), [`transform`], [`shapes`], [`bsdfs`], [`emitters`], and
//! the `perspective` sensor here. Top-level elements:
//!
//! - `sensor type="perspective"`: `fov`, `fov_axis` (x, y, larger, smaller,
//!   diagonal; default x) or `focal_length` (default `50mm`: a 35 mm
//!   camera's diagonal field of view), `to_world`; its film's `width`/`height`
//!   (Mitsuba's defaults 768 x 576); its sampler's `sample_count` (default
//!   4) becomes [`crate::scene::RenderSettings::spp`], pixel supersampling;
//! - `bsdf` and `texture` with an `id`, for `<ref id>` (every top-level
//!   bsdf becomes a material, in file order, named by its id);
//! - `shape` (with a nested or referenced bsdf, default diffuse 0.5, and
//!   optionally an area emitter), `emitter type="point"`;
//! - `integrator`, `medium`, `phase`: reported once as ignored.
//!
//! An unknown element, parameter or attribute, or an unsupported plugin
//! type, is an error with its file and line; with
//! [`MitsubaOptions::lenient`] it is a warning and the object is skipped.
//! A mesh file that cannot be found is an error listing every missing
//! file with the line that names it (lenient: a warning each, the shape
//! skipped); a texture that cannot be found is a warning and a constant.
//! Relative file names are searched next to the file that names them,
//! then next to the main scene file (Mitsuba's file resolver).

pub mod bsdfs;
pub mod emitters;
pub mod export;
pub mod parse;
pub mod props;
pub mod shapes;
pub mod transform;

use std::collections::HashMap;
use std::path::Path;

use self::bsdfs::Ids;
use self::parse::Element;
use self::props::{Ctx, Props};
use crate::error::Error;
use crate::math::{Float, Vec3};
use crate::scene::camera::CameraError;
use crate::scene::load::{Loaded, MeshSpec, build_triangles};
use crate::scene::{Camera, FovAxis, Material, MaterialId, RenderSettings, Scene};

pub use self::export::{ExportOptions, PlyFormat, export_mitsuba};
pub use self::parse::parse_define;

/// Mitsuba's default sample count of its samplers.
pub const DEFAULT_SAMPLE_COUNT: i64 = 4;
/// Default number of cosine-lobe points standing for an area light.
pub const DEFAULT_AREA_LIGHT_POINTS: u32 = 64;

/// Options of the Mitsuba loader (the command line's `-D`, `--lenient`,
/// and the area-light conversion).
#[derive(Clone, Debug, PartialEq)]
pub struct MitsubaOptions {
    /// `-D name=value` parameters; they override `<default>`s.
    pub defines: Vec<(String, String)>,
    /// Turn unknown elements, parameters, attributes, unsupported plugins
    /// and missing mesh files into warnings (the object is skipped).
    pub lenient: bool,
    /// Cosine-lobe points standing for an area light (at least 1).
    pub area_light_points: u32,
}

impl Default for MitsubaOptions {
    fn default() -> Self {
        MitsubaOptions {
            defines: Vec::new(),
            lenient: false,
            area_light_points: DEFAULT_AREA_LIGHT_POINTS,
        }
    }
}

/// Loads any scene file: `.xml` with [`load_mitsuba`] and `options`,
/// anything else with [`crate::scene::load()`], its area lights then stood
/// for by `options.area_light_points` points.
pub fn load_scene(path: &Path, options: &MitsubaOptions) -> Result<Loaded, Error> {
    let is_xml = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xml"));
    if is_xml {
        return load_mitsuba(path, options);
    }
    let mut loaded = crate::scene::load(path)?;
    let m = options.area_light_points.max(1);
    for light in &mut loaded.scene.lights {
        if let crate::scene::Light::Area(a) = light
            && a.points.len() != m as usize
        {
            *a = match a.sphere {
                Some((c, r)) => crate::scene::AreaLight::sphere(
                    a.name.clone(),
                    a.triangles.clone(),
                    a.radiance,
                    c,
                    r,
                    m,
                ),
                None => {
                    crate::scene::AreaLight::new(a.name.clone(), a.triangles.clone(), a.radiance, m)
                }
            };
        }
    }
    Ok(loaded)
}

/// Loads the Mitsuba 0.6 or 3 scene file at `path`.
pub fn load_mitsuba(path: &Path, options: &MitsubaOptions) -> Result<Loaded, Error> {
    let doc = parse::parse_document(path, &options.defines)?;
    load_document(&doc, path, options)
}

/// Loads the Mitsuba 0.6 or 3 scene file content `text`; `path` names the
/// file in messages, and included and mesh files are relative to its
/// directory (as for [`load_mitsuba`] of a file at `path`).
pub fn load_mitsuba_str(
    text: &str,
    path: &Path,
    options: &MitsubaOptions,
) -> Result<Loaded, Error> {
    let doc = parse::parse_document_str(text, path, &options.defines)?;
    load_document(&doc, path, options)
}

/// The scene of the parsed document `doc` of the file at `path`.
fn load_document(
    doc: &parse::Document,
    path: &Path,
    options: &MitsubaOptions,
) -> Result<Loaded, Error> {
    let scene_dir = path.parent().unwrap_or(Path::new(""));
    let mut cx = Ctx::new(options, doc.version, scene_dir);
    let mut ids: Ids<'_> = HashMap::new();
    for el in &doc.elements {
        collect_ids(el, &mut ids)?;
    }
    let mut b = Builder::default();
    let mut integrator = None;
    for el in &doc.elements {
        match el.tag.as_str() {
            "sensor" => {
                if b.camera.is_some() {
                    cx.warn(el, "a second sensor is ignored: pathcuts uses the first");
                } else {
                    b.camera = sensor(&mut cx, el, &mut b.render)?;
                }
            }
            "bsdf" => {
                b.bsdf(&mut cx, el, &ids)?;
            }
            "texture" => {}
            "shape" => b.shape(&mut cx, el, &ids)?,
            "emitter" => b.emitter(&mut cx, el)?,
            "integrator" => integrator = Some(el),
            "medium" | "phase" => cx.ignored(el, &format!("<{}>", el.tag)),
            other => cx.unsupported(el, format!("unknown element <{other}> in <scene>"))?,
        }
    }
    missing_files(&cx, options)?;
    let Some(camera) = b.camera.take() else {
        return Err(Error::parse(
            path,
            None,
            "the scene has no perspective <sensor>",
        ));
    };
    if b.scene_lights.is_empty() {
        cx.warnings
            .push(format!("{}: the scene has no lights", path.display()));
    }
    if let Some(el) = integrator {
        read_integrator(&mut cx, el, &b.materials, &mut b.render)?;
    } else {
        // Mitsuba's default integrator is unlimited in depth.
        b.render.max_depth = (DEFAULT_MAX_DEPTH - 2) as u32;
    }
    if !b.meshes.iter().any(|m| m.texcoords) {
        b.texcoords = Vec::new();
    }
    b.bound_lights();
    let scene = Scene {
        triangles: b.triangles,
        texcoords: b.texcoords,
        meshes: b.meshes,
        materials: b.materials,
        material_names: b.material_names,
        lights: b.scene_lights,
        camera,
        render: b.render,
    };
    Ok(Loaded {
        scene,
        warnings: cx.warnings,
    })
}

/// Files the scene names that cannot be found: an error listing them all,
/// unless `--lenient` (then each was a warning).
fn missing_files(cx: &Ctx<'_>, options: &MitsubaOptions) -> Result<(), Error> {
    if !cx.missing.is_empty() && !options.lenient {
        let (first, _) = &cx.missing[0];
        let list: Vec<String> = cx
            .missing
            .iter()
            .map(|(el, msg)| format!("{}: {msg}", el.at()))
            .collect();
        return Err(first.err(format!(
            "{} file(s) named by the scene cannot be found:\n  {}",
            list.len(),
            list.join("\n  ")
        )));
    }
    Ok(())
}

/// Mitsuba's `<integrator>`: its `max_depth` `D` (the most path segments,
/// Mitsuba's "path depth": 2 is direct light, `-1` unlimited) sets the
/// chains to every chain of up to `D - 2` specular vertices that the
/// scene's materials allow (a light -> `S^k` -> diffuse -> camera path has
/// `k + 2` segments; at most [`MAX_CHAIN_VERTICES`]), and the camera's own
/// specular bounces to at most `D - 2`. The light-tracing and path-tracing
/// integrators map to pathcuts' renderer; the rest of their parameters are
/// reported as ignored.
fn read_integrator(
    cx: &mut Ctx<'_>,
    el: &Element,
    materials: &[Material],
    render: &mut crate::scene::RenderSettings,
) -> Result<(), Error> {
    let p = Props::new(cx, el)?;
    const KNOWN: &[&str] = &[
        "ptracer",
        "path",
        "volpath",
        "volpathmis",
        "bdpt",
        "pssmlt",
        "mlt",
        "sppm",
        "photonmapper",
        "direct",
    ];
    let depth = match p.int(cx, "max_depth")? {
        None | Some(-1) => None,
        Some(d) if d >= 1 => Some(d),
        Some(d) => {
            return Err(el.err(format!(
                "max_depth {d} must be -1 (unlimited) or at least 1"
            )));
        }
    };
    if let Some(h) = p.bool(cx, "hide_emitters")? {
        render.hide_emitters = h;
    }
    if KNOWN.contains(&p.kind()) {
        p.finish(
            cx,
            &[
                "rr_depth",
                "samples_per_pass",
                "timeout",
                "shading_samples",
                "emitter_samples",
                "bsdf_samples",
                "photon_count",
                "initial_radius",
                "alpha",
                "granularity",
                "lookup_size",
                "max_pass",
            ],
        )?;
    } else {
        // Another renderer's own integrator (the published path cuts' and
        // manifold samplers' forks): its max_depth is the path length too.
        cx.warn(
            el,
            format!(
                "integrator '{}' is mapped to pathcuts' renderer: only its max_depth is used",
                p.kind()
            ),
        );
    }
    let d = match depth {
        Some(d) => d,
        None => {
            cx.warn(
                el,
                format!(
                    "integrator without a finite max_depth: paths of up to {} specular vertices (max_depth {DEFAULT_MAX_DEPTH}; give --max-depth for others)",
                    DEFAULT_MAX_DEPTH - 2
                ),
            );
            DEFAULT_MAX_DEPTH
        }
    };
    let k = (d - 2).clamp(0, MAX_CHAIN_VERTICES as i64) as usize;
    if d - 2 > MAX_CHAIN_VERTICES as i64 {
        cx.warn(
            el,
            format!("max_depth {d}: chains are limited to {MAX_CHAIN_VERTICES} specular vertices"),
        );
    }
    render.chains = crate::scene::chain::chains_up_to(k, materials);
    render.max_depth = k as u32;
    Ok(())
}

/// The `max_depth` taken for a Mitsuba integrator whose own is unlimited
/// (`-1`, Mitsuba's default).
pub const DEFAULT_MAX_DEPTH: i64 = 8;

/// The most specular vertices of the chains a Mitsuba `max_depth` asks for.
pub const MAX_CHAIN_VERTICES: u32 = 12;

fn collect_ids<'a>(el: &'a Element, ids: &mut Ids<'a>) -> Result<(), Error> {
    if el.tag != "ref"
        && let Some(id) = el.attr("id")
        && ids.insert(id.to_string(), el).is_some()
    {
        return Err(el.err(format!("id '{id}' is used twice")));
    }
    el.children.iter().try_for_each(|c| collect_ids(c, ids))
}

#[derive(Default)]
struct Builder {
    triangles: Vec<crate::scene::Triangle>,
    /// Parallel to `triangles`.
    texcoords: Vec<[[crate::math::Float; 2]; 3]>,
    meshes: Vec<crate::scene::Mesh>,
    materials: Vec<Material>,
    material_names: Vec<String>,
    scene_lights: Vec<crate::scene::Light>,
    camera: Option<Camera>,
    render: RenderSettings,
    /// Material of each bsdf element already converted, by (file, line).
    by_element: HashMap<(String, usize), MaterialId>,
    default_diffuse: Option<MaterialId>,
    /// The directional lights: their index in `scene_lights`, direction
    /// and irradiance, placed once the scene's extent is known.
    directional: Vec<(usize, crate::math::Vec3, crate::math::Rgb)>,
}

impl Builder {
    /// A top-level `<emitter>`: a light (one environment at most), a
    /// directional light placed once the scene's bounds are known.
    fn emitter(&mut self, cx: &mut Ctx<'_>, el: &Element) -> Result<(), Error> {
        if let Some(t) = emitters::top_level(cx, el)? {
            let l = match t {
                emitters::TopLevel::Light(l) => *l,
                emitters::TopLevel::Directional {
                    direction,
                    irradiance,
                } => {
                    self.directional
                        .push((self.scene_lights.len(), direction, irradiance));
                    crate::scene::Light::Point(crate::scene::PointLight::isotropic(
                        crate::math::Vec3::zeros(),
                        irradiance,
                    ))
                }
            };
            if matches!(l, crate::scene::Light::Environment(_))
                && self
                    .scene_lights
                    .iter()
                    .any(|l| matches!(l, crate::scene::Light::Environment(_)))
            {
                return Err(el.err("a second environment emitter"));
            }
            self.scene_lights.push(l);
        }
        Ok(())
    }

    /// The lights that depend on the scene's bounds: the environment's
    /// flux is bounded over the sphere holding the scene, and a directional
    /// light is a far point light sized to it.
    fn bound_lights(&mut self) {
        // The environment's flux is bounded over the sphere holding the scene.
        let bounds = self
            .triangles
            .iter()
            .fold(crate::math::Aabb::EMPTY, |a, t| a.union(&t.bounds()));
        let (center, radius) = if bounds.is_empty() {
            (crate::math::Vec3::zeros(), 1.0)
        } else {
            (bounds.center(), (0.5 * bounds.diagonal()).max(1e-9))
        };
        for l in &mut self.scene_lights {
            if let crate::scene::Light::Environment(e) = l {
                e.radius = radius;
            }
        }
        for &(i, direction, irradiance) in &self.directional {
            self.scene_lights[i] = crate::scene::Light::Point(emitters::directional_light(
                direction, irradiance, center, radius,
            ));
        }
    }

    /// The material of bsdf `el` (converted once); `None` when skipped.
    fn bsdf(
        &mut self,
        cx: &mut Ctx<'_>,
        el: &Element,
        ids: &Ids<'_>,
    ) -> Result<Option<MaterialId>, Error> {
        let key = (el.file.display().to_string(), el.line);
        if let Some(&m) = self.by_element.get(&key) {
            return Ok(Some(m));
        }
        let Some(m) = bsdfs::material(cx, el, ids)? else {
            return Ok(None);
        };
        let base = el
            .attr("id")
            .map(str::to_string)
            .unwrap_or_else(|| format!("{}@{}", el.attr("type").unwrap_or("bsdf"), el.line));
        let mut name = base.clone();
        let mut k = 2;
        while self.material_names.contains(&name) {
            name = format!("{base}-{k}");
            k += 1;
        }
        let id = self.materials.len() as MaterialId;
        self.materials.push(m);
        self.material_names.push(name);
        self.by_element.insert(key, id);
        Ok(Some(id))
    }

    fn shape(&mut self, cx: &mut Ctx<'_>, el: &Element, ids: &Ids<'_>) -> Result<(), Error> {
        let p = Props::new(cx, el)?;
        let mut bsdf_els: Vec<&Element> = p.objects("bsdf");
        for r in p.objects("ref") {
            bsdf_els.push(bsdfs::lookup(cx, r, ids, "bsdf")?);
        }
        let emitter_els = p.objects("emitter");
        let Some(geo) = shapes::geometry(cx, &p)? else {
            return Ok(());
        };
        if bsdf_els.len() > 1 {
            return Err(el.err("a shape has more than one bsdf"));
        }
        let material = match bsdf_els.first() {
            Some(b) => self.bsdf(cx, b, ids)?,
            None => None,
        };
        let material = match material {
            Some(m) => m,
            // An emitting shape is dropped: it needs no default material.
            None if !emitter_els.is_empty() => 0,
            None => self.default_material(),
        };
        let mesh_index = self.meshes.len() as u32;
        let spec = MeshSpec {
            name: &geo.name,
            file: &geo.file,
            material,
            mesh_index,
            first_triangle: u32::try_from(self.triangles.len())
                .map_err(|_| el.err("more than 2^32 triangles"))?,
            transform: &geo.transform,
            options: geo.options,
        };
        let built = build_triangles(&geo.raw, &spec, &mut cx.warnings)?;
        let (tris, mesh) = (built.triangles, built.mesh);
        if let Some(e) = emitter_els.first() {
            if emitter_els.len() > 1 {
                return Err(el.err("a shape has more than one emitter"));
            }
            // A sphere under a similarity keeps its centre and radius.
            let sphere = geo.sphere.then(|| {
                let c = geo.transform.point(&Vec3::zeros());
                let r: Vec<_> = [Vec3::x(), Vec3::y(), Vec3::z()]
                    .iter()
                    .map(|a| geo.transform.point(a) - c)
                    .collect();
                let len = r[0].norm();
                let similar = r.iter().all(|v| (v.norm() - len).abs() <= 1e-9 * len)
                    && r[0].dot(&r[1]).abs() <= 1e-9 * len * len
                    && r[1].dot(&r[2]).abs() <= 1e-9 * len * len
                    && r[0].dot(&r[2]).abs() <= 1e-9 * len * len;
                (c, len, similar)
            });
            let sphere = match sphere {
                Some((c, r, true)) => Some((c, r)),
                Some(_) => {
                    cx.warn(
                        el,
                        "an ellipsoid emitter is stood for by lobes on its triangles",
                    );
                    None
                }
                None => None,
            };
            if let Some(l) = emitters::area_light(cx, e, &geo.name, &tris, sphere)? {
                self.scene_lights.push(crate::scene::Light::Area(l));
            }
            return Ok(());
        }
        self.triangles.extend(tris);
        self.texcoords.extend(built.texcoords);
        self.meshes.push(mesh);
        Ok(())
    }

    fn default_material(&mut self) -> MaterialId {
        if let Some(m) = self.default_diffuse {
            return m;
        }
        let id = self.materials.len() as MaterialId;
        self.materials.push(Material::Diffuse {
            albedo: crate::scene::Texture::Constant(crate::math::Rgb::splat(
                bsdfs::DEFAULT_REFLECTANCE,
            )),
            two_sided: false,
        });
        self.material_names.push("default-diffuse".into());
        self.default_diffuse = Some(id);
        id
    }
}

/// The diagonal field of view (degrees) of a Mitsuba `focal_length` (a
/// 35 mm camera's, `50mm` where a sensor names neither it nor a `fov`):
/// `2 atan(d / 2f)` with `d = sqrt(36^2 + 24^2)` mm the full frame's
/// diagonal, as Mitsuba 3's `parse_fov` reads it (checked against its
/// `x_fov` for 64 x 64 and 96 x 48 films at 50 and 35 mm). `None` unless a
/// positive number, optionally followed by `mm`.
fn focal_length_fov(text: &str) -> Option<Float> {
    let t = text.trim();
    let f: Float = t.strip_suffix("mm").unwrap_or(t).trim().parse().ok()?;
    (f.is_finite() && f > 0.0)
        .then(|| (2.0 * (36.0f64.hypot(24.0) / (2.0 * f)).atan()).to_degrees())
}

/// The camera of `<sensor type="perspective">`, its film and sampler.
fn sensor(
    cx: &mut Ctx<'_>,
    el: &Element,
    render: &mut RenderSettings,
) -> Result<Option<Camera>, Error> {
    let p = Props::new(cx, el)?;
    if p.kind() != "perspective" {
        cx.unsupported(
            el,
            format!(
                "unsupported sensor type '{}' (supported: perspective)",
                p.kind()
            ),
        )?;
        return Ok(None);
    }
    let fov = p.float(cx, "fov")?;
    let focal = p.string(cx, "focal_length")?;
    let (fov, axis) = match (fov, focal) {
        (Some(_), Some(_)) => {
            return Err(el.err("perspective sensor has both a fov and a focal_length"));
        }
        (Some(fov), None) => {
            let axis = match p.string(cx, "fov_axis")? {
                None => FovAxis::X,
                Some(a) => FovAxis::parse(a).ok_or_else(|| {
                    el.err(format!(
                        "unknown fov_axis '{a}': expected x, y, larger, smaller or diagonal"
                    ))
                })?,
            };
            (fov, axis)
        }
        (None, focal) => (
            focal_length_fov(focal.unwrap_or("50mm")).ok_or_else(|| {
                el.err(format!(
                    "focal_length '{}' is not a length in millimetres (such as 50mm)",
                    focal.unwrap_or_default()
                ))
            })?,
            FovAxis::Diagonal,
        ),
    };
    let xf = transform::transform_param(cx, &p, "to_world")?.unwrap_or_default();
    let (mut width, mut height) = (768i64, 576i64);
    for film in p.objects("film") {
        let f = Props::new(cx, film)?;
        width = f.int(cx, "width")?.unwrap_or(width);
        height = f.int(cx, "height")?.unwrap_or(height);
        let known = [
            "rfilter",
            "banner",
            "pixel_format",
            "component_format",
            "file_format",
            "crop_offset_x",
            "crop_offset_y",
            "crop_width",
            "crop_height",
            "high_quality_edges",
            "attach_log",
            "sample_border",
            "compensate",
        ];
        f.finish(cx, &known)?;
    }
    let mut spp = DEFAULT_SAMPLE_COUNT;
    for s in p.objects("sampler") {
        let sp = Props::new(cx, s)?;
        spp = sp.int(cx, "sample_count")?.unwrap_or(spp);
        sp.finish(cx, &["seed", "jitter", "dimension", "scramble"])?;
    }
    let max_spp = crate::scene::load::toml::MAX_SPP;
    if !(1..=max_spp).contains(&spp) {
        return Err(el.err(format!("sample_count {spp} is outside 1..={max_spp}")));
    }
    render.spp = spp as u32;
    p.finish(
        cx,
        &[
            "near_clip",
            "far_clip",
            "focus_distance",
            "shutter_open",
            "shutter_close",
            "medium",
        ],
    )?;
    // Mitsuba's camera space: +z forward, +y up, +x to the image's left.
    let origin = xf.point(&Vec3::zeros());
    let a = xf.matrix().fixed_view::<3, 3>(0, 0).into_owned();
    let forward = a * Vec3::z();
    let up = a * Vec3::y();
    let left = a * Vec3::x();
    if forward.cross(&up).dot(&left) > 0.0 {
        cx.unsupported(
            el,
            "the sensor's to_world mirrors the image: pathcuts' camera cannot",
        )?;
    }
    let side = |v: i64| u32::try_from(v).unwrap_or(0);
    let cam = Camera::look_at(
        origin,
        origin + forward,
        up,
        fov,
        axis,
        side(width),
        side(height),
    )
    .map_err(|e| match e {
        CameraError::Resolution(..) => el.err(format!("film {width}x{height}: {e}")),
        _ => el.err(format!("perspective sensor: {e}")),
    })?;
    Ok(Some(cam))
}
