//! The scene file format, version 1 (TOML).
//!
//! A scene file is a TOML document with the extension `.toml`. Loading is
//! strict: an unknown key anywhere, a value of the wrong type, or a value
//! outside its range is an error naming the file and the 1-based line.
//! Everything that can be repaired (degenerate triangles, missing or
//! zero-length normals, an empty mesh, a scene without lights) is repaired
//! and reported as a warning instead.
//!
//! ```toml
//! version = 1                      # required; any other value is an error
//!
//! [camera]                         # required
//! origin = [0.0, 2.0, 5.0]         # required: eye position
//! target = [0.0, 0.0, 0.0]         # required: a point the camera looks at
//! up = [0.0, 1.0, 0.0]             # default [0, 1, 0]; not parallel to target - origin
//! fov = 40.0                       # required, degrees, in (0, 180)
//! fov_axis = "x"                   # x | y | larger | smaller | diagonal; default "x"
//! resolution = [256, 256]          # required, [width, height], each in 1..=16384
//!
//! [render]                         # optional; the command line overrides it
//! chains = ["TT"]                  # chain types, light side first: R, T, TT, RT, T^30; default []
//! spp = 1                          # samples per pixel, 1..=4096; default 1
//! max_depth = 8                    # camera specular depth, 0..=64; default 8
//!
//! [integrator]                     # optional; each key is the `render` flag of its name,
//! splat = true                     # parsed as the flag is, which overrides it; a key that
//! adaptive = 4                     # does not apply to the render the others ask for is
//! tuples = "photons"               # refused as the flag is (`crate::settings`); splat =
//! photons = 2097152                # true | false is --splat | --gather; also every other
//!                                  # setting under "Integrator settings" in
//!                                  # `render --help-all` (`IntegratorSettings::KEYS`)
//!
//! [materials.floor]                # any number of named materials
//! type = "diffuse"
//! albedo = [0.8, 0.8, 0.8]         # or a single number; each in [0, 1]; default 0.5
//! [materials.tiles]                # a textured diffuse: instead of albedo, either
//! type = "diffuse"                 #   texture = "tiles.png" (PNG, JPEG or EXR, relative to
//! texture = "tiles.png"            #   this file; raw = false, filter = "bilinear" | "nearest",
//! uv_scale = [4.0, 4.0]            #   wrap = "repeat" | "mirror" | "clamp" as Mitsuba's bitmap)
//!                                  # or checkerboard = [[r, g, b], [r, g, b]] (color0, color1);
//!                                  # uv_scale, uv_offset: u' = u s + o (Mitsuba's to_uv)
//! [materials.glass]
//! type = "dielectric"              # the side the geometric normal points to is outside
//! int_ior = 1.5                    # inside; default 1.5046 (BK7, Mitsuba's default)
//! ext_ior = 1.0                    # outside; default 1.000277 (air, Mitsuba's default)
//! [materials.gold]
//! type = "conductor"
//! metal = "Au"                     # Au | Ag | Cu | Al; or give both eta = [..] and k = [..]
//! [materials.frosted]              # a dielectric or conductor with `alpha` is rough
//! type = "dielectric"              #   (Mitsuba 3's roughdielectric, roughconductor):
//! alpha = 0.1                      #   alpha, or alpha_u (along dp/du) and alpha_v; each > 0
//! distribution = "ggx"             #   beckmann (default) | ggx; sample_visible = true
//! [materials.red_plastic]          # a diffuse base under a dielectric coating (Mitsuba's
//! type = "plastic"                 #   plastic; with alpha, roughplastic, isotropic only):
//! albedo = [0.6, 0.1, 0.1]         #   the base as a diffuse's albedo, texture or checkerboard;
//! int_ior = 1.49                   #   int_ior (default 1.49), ext_ior, nonlinear = false
//! [materials.silver_mirror]
//! type = "mirror"                  # reflectance 1; no other keys
//!
//! [[light]]                        # any number of isotropic point lights
//! position = [0.0, 5.0, 0.0]       # required
//! intensity = [100.0, 100.0, 100.0]  # required, W/sr, or a single number; finite, >= 0
//!
//! [[mesh]]                         # any number of meshes
//! file = "meshes/slab.obj"         # required; relative to the scene file's directory; .obj or .ply
//! material = "glass"               # a key of [materials]; required unless emitter is given
//! emitter = { radiance = 10.0 }    # instead of a material: the mesh is an area light (one-
//!                                  # sided on its normals' side, Lambertian, flux pi L A;
//!                                  # not geometry); radiance W/(m^2 sr), or [r, g, b]
//! name = "slab"                    # default: the file stem
//! flip_normals = false             # reverse orientation (winding and normals); default false
//! face_normals = false             # ignore file normals, use the geometric normal; default false
//! transform = [                    # optional; applied to points in the order listed
//!   { scale = 2.0 },               # or [sx, sy, sz]; no factor may be 0
//!   { rotate = { axis = [0.0, 1.0, 0.0], angle = 30.0 } },   # degrees, right-handed
//!   { translate = [0.0, 1.0, 0.0] },
//!   { matrix = [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]] },  # row-major 4x4 on column vectors; affine
//! ]
//! ```
//!
//! Numbers may be written as integers or floats; every number must be finite
//! (TOML's `nan` and `inf` are errors). Materials get ids in the order of
//! their names (sorted); meshes and lights keep file order. A transform
//! list `[T1, T2, ..]` maps a point `x` to `.. T2 (T1 x)`; it must be
//! invertible (see [`super::transform`]). Mesh files: see [`super::obj`],
//! [`super::ply`] and, for how triangles and normals are cleaned,
//! [`super::mesh`].

use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use ::toml::Spanned;
use serde::Deserialize;

use super::Loaded;
use super::materials::{MaterialDef, material};
use super::mesh::{MeshOptions, MeshSpec, build_triangles};
use super::transform::Transform;
use super::value::{Color, line_of};
use crate::error::Error;
use crate::math::{Rgb, Vec3};
use crate::scene::camera::CameraError;
use crate::scene::{
    AreaLight, Camera, ChainType, FovAxis, Light, PointLight, RenderSettings, Scene,
};
use crate::settings::IntegratorSettings;

/// The only version this loader reads.
pub const VERSION: i64 = 1;
/// Largest `spp` accepted.
pub const MAX_SPP: i64 = 4096;
/// Largest `max_depth` accepted.
pub const MAX_DEPTH: i64 = 64;

#[derive(Deserialize)]
struct VersionProbe {
    version: Option<Spanned<::toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneDef {
    #[serde(rename = "version")]
    _version: serde::de::IgnoredAny,
    camera: Option<CameraDef>,
    render: Option<RenderDef>,
    integrator: Option<BTreeMap<Spanned<String>, Spanned<::toml::Value>>>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<MaterialDef>>,
    #[serde(default)]
    light: Vec<LightDef>,
    #[serde(default)]
    mesh: Vec<MeshDef>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraDef {
    origin: Spanned<[f64; 3]>,
    target: Spanned<[f64; 3]>,
    up: Option<Spanned<[f64; 3]>>,
    fov: Spanned<f64>,
    fov_axis: Option<Spanned<String>>,
    resolution: Spanned<[i64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RenderDef {
    chains: Option<Vec<Spanned<String>>>,
    spp: Option<Spanned<i64>>,
    max_depth: Option<Spanned<i64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightDef {
    position: Spanned<[f64; 3]>,
    intensity: Spanned<Color>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshDef {
    file: Spanned<String>,
    material: Option<Spanned<String>>,
    emitter: Option<Spanned<EmitterDef>>,
    name: Option<String>,
    #[serde(default)]
    flip_normals: bool,
    #[serde(default)]
    face_normals: bool,
    transform: Option<Vec<Spanned<TransformOp>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EmitterDef {
    radiance: Spanned<Color>,
}

#[derive(Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
enum TransformOp {
    Scale(Color),
    Rotate(RotateDef),
    Translate([f64; 3]),
    Matrix([[f64; 4]; 4]),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotateDef {
    axis: [f64; 3],
    angle: f64,
}

/// The file being parsed, for error messages.
pub(super) struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Ctx<'_> {
    /// The directory that relative paths of the file are resolved against.
    pub(super) fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new("."))
    }

    pub(super) fn err(&self, span: Range<usize>, msg: impl Into<String>) -> Error {
        Error::parse(self.path, Some(line_of(self.text, span.start)), msg)
    }

    fn finite3(&self, v: &Spanned<[f64; 3]>, what: &str) -> Result<Vec3, Error> {
        let a = *v.get_ref();
        if a.iter().any(|x| !x.is_finite()) {
            return Err(self.err(v.span(), format!("{what} {a:?} is not finite")));
        }
        Ok(Vec3::from(a))
    }
}

/// Parses a version-1 scene file's `text`; `path` names it in messages and
/// its directory anchors relative mesh paths.
pub fn parse_scene_str(text: &str, path: &Path) -> Result<Loaded, Error> {
    let cx = Ctx { text, path };
    let toml_err = |e: ::toml::de::Error| {
        let line = e.span().map(|s| line_of(text, s.start));
        Error::parse(path, line, e.message().trim_end().to_string())
    };
    check_version(&cx, text)?;
    let def: SceneDef = ::toml::from_str(text).map_err(toml_err)?;
    let mut warnings = Vec::new();

    let camera = def
        .camera
        .as_ref()
        .ok_or_else(|| Error::parse(path, None, "missing [camera] table"))
        .and_then(|c| camera(&cx, c))?;
    let mut render = match &def.render {
        Some(r) => render(&cx, r)?,
        None => RenderSettings::default(),
    };
    if let Some(i) = &def.integrator {
        (render.integrator, render.splat) = integrator(&cx, i)?;
    }

    let mut materials = Vec::new();
    let mut material_names = Vec::new();
    for (name, m) in &def.materials {
        materials.push(material(&cx, name, m)?);
        material_names.push(name.clone());
    }

    let mut lights = point_lights(&cx, &def.light)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut triangles = Vec::new();
    let mut texcoords = Vec::new();
    let mut meshes = Vec::new();
    for m in &def.mesh {
        let material = mesh_material(&cx, m, &material_names)?;
        let transform = transform(&cx, m.transform.as_deref().unwrap_or(&[]))?;
        let file = dir.join(m.file.get_ref());
        let bytes = std::fs::read(&file).map_err(|e| {
            cx.err(
                m.file.span(),
                format!("cannot read mesh file '{}': {e}", file.display()),
            )
        })?;
        let scene_line = line_of(text, m.file.span().start);
        let referenced = |e: Error| referenced_from(e, path, scene_line);
        let raw = super::parse_mesh_bytes(&bytes, &file).map_err(referenced)?;
        let name = m.name.clone().unwrap_or_else(|| file_stem(&file));
        let spec = MeshSpec {
            name: &name,
            file: &file,
            material: material as u32,
            mesh_index: meshes.len() as u32,
            first_triangle: u32::try_from(triangles.len())
                .map_err(|_| cx.err(m.file.span(), "more than 2^32 triangles"))?,
            transform: &transform,
            options: MeshOptions {
                flip_normals: m.flip_normals,
                face_normals: m.face_normals,
            },
        };
        let built = build_triangles(&raw, &spec, &mut warnings).map_err(referenced)?;
        let (tris, mesh) = (built.triangles, built.mesh);
        if let Some(e) = &m.emitter {
            let l = e.get_ref().radiance.get_ref().0;
            if l.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
                return Err(cx.err(
                    e.get_ref().radiance.span(),
                    format!("emitter radiance {l:?} must be finite and >= 0"),
                ));
            }
            if tris.is_empty() {
                warnings.push(format!(
                    "{}: emitting mesh '{name}' has no area: no light",
                    path.display()
                ));
                continue;
            }
            lights.push(Light::Area(AreaLight::new(
                name,
                tris,
                Rgb::new(l[0], l[1], l[2]),
                crate::scene::mitsuba::DEFAULT_AREA_LIGHT_POINTS,
            )));
            continue;
        }
        triangles.extend(tris);
        texcoords.extend(built.texcoords);
        meshes.push(mesh);
    }

    if lights.is_empty() {
        warnings.push(format!("{}: the scene has no lights", path.display()));
    }
    if !meshes.iter().any(|m| m.texcoords) {
        texcoords = Vec::new();
    }
    let scene = Scene {
        triangles,
        texcoords,
        meshes,
        materials,
        material_names,
        lights,
        camera,
        render,
    };
    Ok(Loaded { scene, warnings })
}

/// The scene file's `version`, which must be [`VERSION`].
fn check_version(cx: &Ctx<'_>, text: &str) -> Result<(), Error> {
    let path = cx.path;
    let toml_err = |e: ::toml::de::Error| {
        let line = e.span().map(|s| line_of(text, s.start));
        Error::parse(path, line, e.message().trim_end().to_string())
    };
    let probe: VersionProbe = ::toml::from_str(text).map_err(toml_err)?;
    match probe.version {
        None => Err(Error::parse(
            path,
            None,
            format!("missing `version = {VERSION}` (the scene format version)"),
        )),
        Some(v) => match v.get_ref() {
            ::toml::Value::Integer(VERSION) => Ok(()),
            other => Err(cx.err(
                v.span(),
                format!(
                    "unsupported scene format version {other}: this loader reads version {VERSION}"
                ),
            )),
        },
    }
}

/// The `[[light]]` point lights, each position finite and each
/// intensity finite and >= 0.
fn point_lights(cx: &Ctx<'_>, defs: &[LightDef]) -> Result<Vec<Light>, Error> {
    let mut lights = Vec::new();
    for l in defs {
        let position = cx.finite3(&l.position, "light position")?;
        let i = l.intensity.get_ref().0;
        if i.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
            return Err(cx.err(
                l.intensity.span(),
                format!("light intensity {i:?} must be finite and >= 0"),
            ));
        }
        lights.push(Light::Point(PointLight::isotropic(
            position,
            Rgb::new(i[0], i[1], i[2]),
        )));
    }
    Ok(lights)
}

/// The index of a `[[mesh]]`'s material: exactly one of `material` (a key
/// of `[materials]`) and `emitter` (whose index is unused, 0).
fn mesh_material(cx: &Ctx<'_>, m: &MeshDef, material_names: &[String]) -> Result<usize, Error> {
    Ok(match (&m.material, &m.emitter) {
        (Some(_), Some(e)) => {
            return Err(cx.err(
                e.span(),
                "an emitting mesh is a light, not geometry: give it a material or an emitter, not both",
            ));
        }
        (None, None) => {
            return Err(cx.err(m.file.span(), "mesh needs a material (or an emitter)"));
        }
        (None, Some(_)) => 0,
        (Some(name), None) => {
            let Some(material) = material_names.iter().position(|n| n == name.get_ref()) else {
                return Err(cx.err(
                    name.span(),
                    format!(
                        "mesh material '{}' is not defined in [materials] (defined: {})",
                        name.get_ref(),
                        if material_names.is_empty() {
                            "none".to_string()
                        } else {
                            material_names.join(", ")
                        }
                    ),
                ));
            };
            material
        }
    })
}

fn camera(cx: &Ctx<'_>, c: &CameraDef) -> Result<Camera, Error> {
    let origin = cx.finite3(&c.origin, "camera origin")?;
    let target = cx.finite3(&c.target, "camera target")?;
    let up = match &c.up {
        Some(u) => cx.finite3(u, "camera up")?,
        None => Vec3::y(),
    };
    let fov = *c.fov.get_ref();
    let fov_axis = match &c.fov_axis {
        None => FovAxis::X,
        Some(a) => FovAxis::parse(a.get_ref()).ok_or_else(|| {
            cx.err(
                a.span(),
                format!(
                    "unknown fov_axis '{}': expected x, y, larger, smaller or diagonal",
                    a.get_ref()
                ),
            )
        })?,
    };
    let [w, h] = *c.resolution.get_ref();
    let side = |v: i64| u32::try_from(v).unwrap_or(u32::MAX);
    let res_err = || {
        cx.err(
            c.resolution.span(),
            format!(
                "resolution [{w}, {h}] is outside 1..={} per side",
                crate::scene::camera::MAX_RESOLUTION
            ),
        )
    };
    if w < 1 || h < 1 {
        return Err(res_err());
    }
    Camera::look_at(origin, target, up, fov, fov_axis, side(w), side(h)).map_err(|e| match e {
        CameraError::Fov(_) => cx.err(c.fov.span(), format!("camera fov: {e}")),
        CameraError::Resolution(..) => res_err(),
        CameraError::Frame(_) => cx.err(c.target.span(), format!("camera: {e}")),
    })
}

fn render(cx: &Ctx<'_>, r: &RenderDef) -> Result<RenderSettings, Error> {
    let mut out = RenderSettings {
        chains_named: r.chains.is_some(),
        ..RenderSettings::default()
    };
    for c in r.chains.iter().flatten() {
        let chain: ChainType = c
            .get_ref()
            .parse()
            .map_err(|e: String| cx.err(c.span(), e))?;
        out.chains.push(chain);
    }
    if let Some(s) = &r.spp {
        let v = *s.get_ref();
        if !(1..=MAX_SPP).contains(&v) {
            return Err(cx.err(s.span(), format!("spp {v} is outside 1..={MAX_SPP}")));
        }
        out.spp = v as u32;
    }
    if let Some(d) = &r.max_depth {
        let v = *d.get_ref();
        if !(0..=MAX_DEPTH).contains(&v) {
            return Err(cx.err(
                d.span(),
                format!("max_depth {v} is outside 0..={MAX_DEPTH}"),
            ));
        }
        out.max_depth = v as u32;
    }
    Ok(out)
}

/// The `[integrator]` table: each key is parsed by its `render` flag's
/// parser ([`crate::settings`]), `splat` a boolean; an unknown key or a bad
/// value is an error at its line.
fn integrator(
    cx: &Ctx<'_>,
    table: &BTreeMap<Spanned<String>, Spanned<::toml::Value>>,
) -> Result<(IntegratorSettings, Option<bool>), Error> {
    let mut settings = IntegratorSettings::default();
    let mut splat = None;
    for (key, value) in table {
        let at = |msg: String| cx.err(value.span(), format!("[integrator] {msg}"));
        let text = match value.get_ref() {
            ::toml::Value::String(s) => s.clone(),
            ::toml::Value::Integer(i) => i.to_string(),
            ::toml::Value::Float(f) => f.to_string(),
            ::toml::Value::Boolean(b) if key.get_ref() == "splat" => {
                splat = Some(*b);
                continue;
            }
            v => {
                return Err(at(format!(
                    "{} = {v} is not a number or a name",
                    key.get_ref()
                )));
            }
        };
        if key.get_ref() == "splat" {
            return Err(at(format!("splat = {text} must be true or false")));
        }
        let one = IntegratorSettings::parse_key(key.get_ref(), &text).map_err(|e| {
            cx.err(
                key.span().start..value.span().end,
                format!("[integrator] {e}"),
            )
        })?;
        settings = one.or(&settings);
    }
    Ok((settings, splat))
}

fn transform(cx: &Ctx<'_>, ops: &[Spanned<TransformOp>]) -> Result<Transform, Error> {
    let mut t = Transform::identity();
    for op in ops {
        let step = match op.get_ref() {
            TransformOp::Scale(s) => Transform::scale(Vec3::from(s.0)),
            TransformOp::Rotate(r) => Transform::rotate(Vec3::from(r.axis), r.angle),
            TransformOp::Translate(v) => Transform::translate(Vec3::from(*v)),
            TransformOp::Matrix(rows) => Transform::from_rows(*rows),
        };
        t = step
            .and_then(|s| t.then(&s))
            .map_err(|e| cx.err(op.span(), format!("mesh transform: {e}")))?;
    }
    Ok(t)
}

/// Adds "(mesh file of scene:line)" to a mesh file's error.
fn referenced_from(e: Error, scene: &Path, line: usize) -> Error {
    match e {
        Error::Parse {
            path,
            line: l,
            message,
        } => Error::Parse {
            path,
            line: l,
            message: format!("{message} (mesh of {}:{line})", scene.display()),
        },
        other => other,
    }
}

fn file_stem(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| PathBuf::from(p).display().to_string())
}
