//! Writing a scene as a Mitsuba 3 scene: XML plus one PLY per mesh.
//!
//! - Meshes: `<shape type="ply">`, one PLY per pathcuts mesh in the folder
//!   `STEM-meshes/` beside `STEM.xml`, named after the mesh; positions and
//!   normals as `double` (so that a reload is exact), the triangles in
//!   scene order with their winding.
//! - Materials (every one, in order, `id` = the pathcuts name): `Diffuse`
//!   as `diffuse` and `Conductor` as `conductor` with `eta`/`k`, `Mirror`
//!   as `conductor` with `material` `none`, each wrapped in `twosided`
//!   where it is two-sided (Mitsuba's bare opaque BSDFs are black from
//!   behind, as pathcuts' one-sided ones); `Dielectric` as `dielectric` with `int_ior`/
//!   `ext_ior`, and with `specular_reflectance` 0 when
//!   [`ExportOptions::transmission_only`] (so that Mitsuba renders only the
//!   paths of a chain of refractions, with their `1 - F` weights).
//! - Lights: `point` with `position` and `intensity` as rgb (W/sr); an
//!   area light as a PLY `shape` of its triangles (a `sphere` shape for a
//!   sphere) holding an `area` `emitter` with its `radiance`.
//! - Camera: `perspective` with `fov`, `fov_axis`, `to_world` as
//!   `<lookat origin target=origin+forward up>`; Mitsuba's image right is
//!   `forward x up`, as in [`crate::scene::Camera`], so the image is not
//!   mirrored. Film `hdrfilm` width/height with a `box` filter; the
//!   `independent` sampler with the scene's spp.
//! - Integrator: `ptracer` (light tracing, the one Mitsuba integrator that
//!   renders point light -> specular -> diffuse -> camera paths) with
//!   [`ExportOptions::max_depth`].

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::error::Error;
use crate::math::{Float, Rgb, Vec3};
use crate::scene::environment::Sky;
use crate::scene::texture::{Filter, Texture, UvMap, Wrap};
use crate::scene::{FovAxis, Light, Material, Scene};

/// How meshes are written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlyFormat {
    /// Binary little-endian.
    #[default]
    Binary,
    /// ASCII (numbers in shortest round-trip form).
    Ascii,
}

/// Options of [`export_mitsuba`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportOptions {
    /// `max_depth` of the `ptracer` integrator (Mitsuba's path length:
    /// 2 is direct light only); `None`: Mitsuba's default (unlimited).
    pub max_depth: Option<u32>,
    /// Write dielectrics with `specular_reflectance` 0.
    pub transmission_only: bool,
    /// The PLY encoding.
    pub ply: PlyFormat,
    /// Override the sampler's sample count (default: the scene's spp).
    pub spp: Option<u32>,
}

/// Writes `scene` as the Mitsuba 3 scene `out` (`.xml`) and its meshes;
/// returns every file written (the XML first).
pub fn export_mitsuba(
    scene: &Scene,
    out: &Path,
    options: &ExportOptions,
) -> Result<Vec<PathBuf>, Error> {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .ok_or_else(|| Error::Invalid(format!("{}: no file name", out.display())))?;
    let dir = out.parent().unwrap_or(Path::new(""));
    let mesh_dir_name = format!("{stem}-meshes");
    let mesh_dir = dir.join(&mesh_dir_name);
    std::fs::create_dir_all(&mesh_dir).map_err(|e| Error::io(&mesh_dir, e))?;

    let mut x = String::new();
    let w = &mut x;
    let _ = writeln!(w, "<?xml version=\"1.0\" encoding=\"utf-8\"?>");
    let _ = writeln!(w, "<!-- Written by pathcuts export. -->");
    let _ = writeln!(w, "<scene version=\"3.0.0\">");
    integrator(w, scene, options);
    sensor(w, scene, options);
    let mut textures = Vec::new();
    for (m, name) in scene.materials.iter().zip(&scene.material_names) {
        let dest = Assets {
            dir: &mesh_dir,
            name: &mesh_dir_name,
            written: &mut textures,
        };
        material(w, m, &xml_escape(name), options, dest)?;
    }
    for l in &scene.lights {
        emitter(w, l, &mesh_dir, &mesh_dir_name, &mut textures)?;
    }
    let mut written = vec![out.to_path_buf()];
    written.extend(textures);
    written.extend(shapes(w, scene, &mesh_dir, &mesh_dir_name, options)?);
    let _ = writeln!(w, "</scene>");
    let mut f = std::fs::File::create(out).map_err(|e| Error::io(out, e))?;
    f.write_all(x.as_bytes()).map_err(|e| Error::io(out, e))?;
    Ok(written)
}

/// The `ptracer` integrator, with the depth asked and the scene's
/// `hide_emitters`.
fn integrator(w: &mut String, scene: &Scene, options: &ExportOptions) {
    let _ = writeln!(w, "    <integrator type=\"ptracer\">");
    if let Some(d) = options.max_depth {
        let _ = writeln!(w, "        <integer name=\"max_depth\" value=\"{d}\"/>");
    }
    if scene.render.hide_emitters {
        let _ = writeln!(
            w,
            "        <boolean name=\"hide_emitters\" value=\"true\"/>"
        );
    }
    let _ = writeln!(w, "    </integrator>");
}

/// A light: a sphere emitter as an emitting sphere, the environment, a
/// spot or a point light (a flat area emitter is a shape of [`shapes`]).
fn emitter(
    w: &mut String,
    l: &Light,
    mesh_dir: &Path,
    mesh_dir_name: &str,
    textures: &mut Vec<PathBuf>,
) -> Result<(), Error> {
    if let Light::Area(a) = l
        && let Some((c, r)) = a.sphere
    {
        let _ = writeln!(w, "    <shape type=\"sphere\">");
        let _ = writeln!(w, "        <point name=\"center\" value=\"{}\"/>", v3(&c));
        let _ = writeln!(w, "        <float name=\"radius\" value=\"{r:?}\"/>");
        let _ = writeln!(
            w,
            "        <emitter type=\"area\">\n            <rgb name=\"radiance\" value=\"{}\"/>\n        </emitter>",
            rgb(&a.radiance)
        );
        let _ = writeln!(w, "    </shape>");
    }
    if let Light::Environment(e) = l {
        return environment(w, e, mesh_dir, mesh_dir_name, textures);
    }
    let Light::Point(l) = l else {
        return Ok(());
    };
    if let Some(spot) = &l.spot {
        let a = spot.axis;
        let up = if a.x.abs() < 0.9 {
            Vec3::x()
        } else {
            Vec3::y()
        };
        let _ = writeln!(w, "    <emitter type=\"spot\">");
        let _ = writeln!(
            w,
            "        <transform name=\"to_world\"><lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>",
            v3(&l.position),
            v3(&(l.position + a)),
            v3(&up)
        );
        let _ = writeln!(
            w,
            "        <rgb name=\"intensity\" value=\"{}\"/>",
            rgb(&l.intensity)
        );
        let _ = writeln!(
            w,
            "        <float name=\"cutoff_angle\" value=\"{:?}\"/>",
            spot.cutoff.to_degrees()
        );
        let _ = writeln!(
            w,
            "        <float name=\"beam_width\" value=\"{:?}\"/>",
            spot.beam.to_degrees()
        );
        let _ = writeln!(w, "    </emitter>");
        return Ok(());
    }
    let _ = writeln!(w, "    <emitter type=\"point\">");
    let _ = writeln!(
        w,
        "        <point name=\"position\" value=\"{}\"/>",
        v3(&l.position)
    );
    let _ = writeln!(
        w,
        "        <rgb name=\"intensity\" value=\"{}\"/>",
        rgb(&l.intensity)
    );
    let _ = writeln!(w, "    </emitter>");
    Ok(())
}

/// The meshes with their material, then the flat area emitters as emitting
/// shapes, each a PLY file in `mesh_dir` (named once each); the files.
fn shapes(
    w: &mut String,
    scene: &Scene,
    mesh_dir: &Path,
    mesh_dir_name: &str,
    options: &ExportOptions,
) -> Result<Vec<PathBuf>, Error> {
    let mut written = Vec::new();
    let mut used: Vec<String> = Vec::new();
    // Meshes with their material, then area emitters as emitting shapes.
    let meshes = scene.meshes.iter().map(|mesh| {
        let a = mesh.first_triangle as usize;
        let range = a..a + mesh.triangle_count as usize;
        let uv = (mesh.texcoords && !scene.texcoords.is_empty())
            .then(|| &scene.texcoords[range.clone()]);
        let tris = &scene.triangles[range];
        let mat = &scene.material_names[mesh.material as usize];
        let inner = format!("        <ref id=\"{}\"/>", xml_escape(mat));
        (&mesh.name, tris, uv, inner)
    });
    let emitters = scene.lights.iter().filter_map(|l| match l {
        Light::Area(a) if a.sphere.is_none() => Some((
            &a.name,
            &a.triangles[..],
            None,
            format!(
                "        <emitter type=\"area\">\n            <rgb name=\"radiance\" value=\"{}\"/>\n        </emitter>",
                rgb(&a.radiance)
            ),
        )),
        _ => None,
    });
    for (mesh_name, tris, uv, inner) in meshes.chain(emitters) {
        let base = sanitize(mesh_name);
        let mut name = base.clone();
        let mut k = 2;
        while used.contains(&name) {
            name = format!("{base}-{k}");
            k += 1;
        }
        used.push(name.clone());
        let file = mesh_dir.join(format!("{name}.ply"));
        let bytes = ply_bytes(tris, uv, options.ply, mesh_name);
        std::fs::write(&file, bytes).map_err(|e| Error::io(&file, e))?;
        written.push(file);
        let _ = writeln!(w, "    <shape type=\"ply\">");
        let _ = writeln!(
            w,
            "        <string name=\"filename\" value=\"{}/{}.ply\"/>",
            xml_escape(mesh_dir_name),
            name
        );
        let _ = writeln!(w, "{inner}");
        let _ = writeln!(w, "    </shape>");
    }
    Ok(written)
}

fn sensor(w: &mut String, scene: &Scene, options: &ExportOptions) {
    let c = &scene.camera;
    let axis = match c.fov_axis {
        FovAxis::X => "x",
        FovAxis::Y => "y",
        FovAxis::Larger => "larger",
        FovAxis::Smaller => "smaller",
        FovAxis::Diagonal => "diagonal",
    };
    let spp = options.spp.unwrap_or(scene.render.spp);
    let _ = writeln!(w, "    <sensor type=\"perspective\">");
    let _ = writeln!(w, "        <float name=\"fov\" value=\"{}\"/>", c.fov);
    let _ = writeln!(w, "        <string name=\"fov_axis\" value=\"{axis}\"/>");
    let _ = writeln!(w, "        <transform name=\"to_world\">");
    let _ = writeln!(
        w,
        "            <lookat origin=\"{}\" target=\"{}\" up=\"{}\"/>",
        v3(&c.origin),
        v3(&(c.origin + c.forward)),
        v3(&c.up)
    );
    let _ = writeln!(w, "        </transform>");
    let _ = writeln!(w, "        <sampler type=\"independent\">");
    let _ = writeln!(
        w,
        "            <integer name=\"sample_count\" value=\"{spp}\"/>"
    );
    let _ = writeln!(w, "        </sampler>");
    let _ = writeln!(w, "        <film type=\"hdrfilm\">");
    let _ = writeln!(
        w,
        "            <integer name=\"width\" value=\"{}\"/>",
        c.width
    );
    let _ = writeln!(
        w,
        "            <integer name=\"height\" value=\"{}\"/>",
        c.height
    );
    let _ = writeln!(
        w,
        "            <string name=\"pixel_format\" value=\"rgb\"/>"
    );
    let _ = writeln!(w, "            <rfilter type=\"box\"/>");
    let _ = writeln!(w, "        </film>");
    let _ = writeln!(w, "    </sensor>");
}

/// Where a material's image files go: the meshes' folder.
/// The environment: `constant` with its radiance, or `envmap` with its
/// image copied beside the meshes, its `scale` and rotation.
fn environment(
    w: &mut String,
    e: &crate::scene::Environment,
    dir: &Path,
    dir_name: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), Error> {
    match &e.sky {
        Sky::Map { image, scale, .. } => {
            let file = image
                .path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_else(|| "envmap.exr".into());
            let target = dir.join(&file);
            if !written.contains(&target) {
                std::fs::copy(&image.path, &target).map_err(|e| Error::io(&target, e))?;
                written.push(target);
            }
            let [c0, c1, c2] = e.to_world;
            let _ = writeln!(w, "    <emitter type=\"envmap\">");
            let _ = writeln!(
                w,
                "        <string name=\"filename\" value=\"{}/{}\"/>",
                xml_escape(dir_name),
                xml_escape(&file)
            );
            let _ = writeln!(w, "        <float name=\"scale\" value=\"{scale:?}\"/>");
            let _ = writeln!(
                w,
                "        <transform name=\"to_world\"><matrix value=\"{:?} {:?} {:?} 0 {:?} {:?} {:?} 0 {:?} {:?} {:?} 0 0 0 0 1\"/></transform>",
                c0.x, c1.x, c2.x, c0.y, c1.y, c2.y, c0.z, c1.z, c2.z
            );
        }
        Sky::Constant(c) => {
            let _ = writeln!(w, "    <emitter type=\"constant\">");
            let _ = writeln!(w, "        <rgb name=\"radiance\" value=\"{}\"/>", rgb(c));
        }
    }
    let _ = writeln!(w, "    </emitter>");
    Ok(())
}

struct Assets<'a> {
    dir: &'a Path,
    name: &'a str,
    written: &'a mut Vec<PathBuf>,
}

/// A diffuse reflectance at indent `pad`: `<rgb>`, or a `bitmap` (its file
/// copied beside the meshes) or `checkerboard` texture with its `to_uv`.
fn reflectance(w: &mut String, t: &Texture, pad: &str, dest: Assets<'_>) -> Result<(), Error> {
    reflectance_named(w, "reflectance", t, pad, dest)
}

/// [`reflectance`] under the parameter `name`.
fn reflectance_named(
    w: &mut String,
    name: &str,
    t: &Texture,
    pad: &str,
    dest: Assets<'_>,
) -> Result<(), Error> {
    let to_uv = |w: &mut String, m: &UvMap| {
        if *m != UvMap::IDENTITY {
            let [a, b] = m.0;
            let _ = writeln!(
                w,
                "{pad}    <transform name=\"to_uv\"><matrix value=\"{:?} {:?} 0 {:?} {:?} {:?} 0 {:?} 0 0 1 0 0 0 0 1\"/></transform>",
                a[0], a[1], a[2], b[0], b[1], b[2]
            );
        }
    };
    match t {
        Texture::Constant(c) => {
            let _ = writeln!(w, "{pad}<rgb name=\"{name}\" value=\"{}\"/>", rgb(c));
        }
        Texture::Checkerboard {
            color0,
            color1,
            to_uv: m,
        } => {
            let _ = writeln!(w, "{pad}<texture type=\"checkerboard\" name=\"{name}\">");
            let _ = writeln!(
                w,
                "{pad}    <rgb name=\"color0\" value=\"{}\"/>",
                rgb(color0)
            );
            let _ = writeln!(
                w,
                "{pad}    <rgb name=\"color1\" value=\"{}\"/>",
                rgb(color1)
            );
            to_uv(w, m);
            let _ = writeln!(w, "{pad}</texture>");
        }
        Texture::Bitmap {
            image,
            filter,
            wrap,
            to_uv: m,
            scale,
        } => {
            let stem = image
                .path
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_else(|| "texture.png".into());
            // Mitsuba 3 has no `scale` texture: a scaled bitmap is written
            // as a linear EXR of its scaled texels.
            let file = if *scale == 1.0 {
                stem
            } else {
                format!("{stem}-x{scale}.exr")
            };
            let target = dest.dir.join(&file);
            if !dest.written.contains(&target) {
                if *scale == 1.0 {
                    std::fs::copy(&image.path, &target).map_err(|e| Error::io(&target, e))?;
                } else {
                    let (w, h) = (image.width as usize, image.height as usize);
                    let s = *scale as f32;
                    exr::prelude::write_rgb_file(&target, w, h, |x, y| {
                        let t = image.texels[y * w + x];
                        (t[0] * s, t[1] * s, t[2] * s)
                    })
                    .map_err(|e| Error::Invalid(format!("{}: {e}", target.display())))?;
                }
                dest.written.push(target);
            }
            let _ = writeln!(w, "{pad}<texture type=\"bitmap\" name=\"{name}\">");
            let _ = writeln!(
                w,
                "{pad}    <string name=\"filename\" value=\"{}/{}\"/>",
                xml_escape(dest.name),
                xml_escape(&file)
            );
            let filter = match filter {
                Filter::Bilinear => "bilinear",
                Filter::Nearest => "nearest",
            };
            let wrap = match wrap {
                Wrap::Repeat => "repeat",
                Wrap::Mirror => "mirror",
                Wrap::Clamp => "clamp",
            };
            let _ = writeln!(
                w,
                "{pad}    <string name=\"filter_type\" value=\"{filter}\"/>"
            );
            let _ = writeln!(w, "{pad}    <string name=\"wrap_mode\" value=\"{wrap}\"/>");
            // (The scaled EXR is linear whatever the source was.)
            let raw = image.raw || *scale != 1.0;
            let _ = writeln!(w, "{pad}    <boolean name=\"raw\" value=\"{raw}\"/>");
            to_uv(w, m);
            let _ = writeln!(w, "{pad}</texture>");
        }
    }
    Ok(())
}

/// Opens `<bsdf type=kind id>`, inside a `twosided` where `two_sided`;
/// returns the indent of its parameters.
fn open_sided(w: &mut String, id: &str, two_sided: bool, kind: &str) -> &'static str {
    if two_sided {
        let _ = writeln!(w, "    <bsdf type=\"twosided\" id=\"{id}\">");
        let _ = writeln!(w, "        <bsdf type=\"{kind}\">");
        "            "
    } else {
        let _ = writeln!(w, "    <bsdf type=\"{kind}\" id=\"{id}\">");
        "        "
    }
}

/// Closes what [`open_sided`] opened.
fn close_sided(w: &mut String, two_sided: bool) {
    if two_sided {
        let _ = writeln!(w, "        </bsdf>");
    }
    let _ = writeln!(w, "    </bsdf>");
}

fn material(
    w: &mut String,
    m: &Material,
    id: &str,
    options: &ExportOptions,
    dest: Assets<'_>,
) -> Result<(), Error> {
    match m {
        Material::Diffuse { albedo, two_sided } => {
            let pad = open_sided(w, id, *two_sided, "diffuse");
            reflectance(w, albedo, pad, dest)?;
            close_sided(w, *two_sided);
        }
        Material::Conductor {
            eta,
            k,
            tint,
            two_sided,
        } => {
            let pad = open_sided(w, id, *two_sided, "conductor");
            conductor_params(w, pad, eta, k, tint);
            close_sided(w, *two_sided);
        }
        Material::Mirror { two_sided } => {
            let pad = open_sided(w, id, *two_sided, "conductor");
            let _ = writeln!(w, "{pad}<string name=\"material\" value=\"none\"/>");
            close_sided(w, *two_sided);
        }
        Material::Dielectric {
            int_ior,
            ext_ior,
            tint,
        } => {
            let _ = writeln!(w, "    <bsdf type=\"dielectric\" id=\"{id}\">");
            dielectric_params(w, (*int_ior, *ext_ior), tint, options.transmission_only);
            let _ = writeln!(w, "    </bsdf>");
        }
        Material::RoughConductor {
            eta,
            k,
            tint,
            two_sided,
            roughness,
        } => {
            let pad = open_sided(w, id, *two_sided, "roughconductor");
            conductor_params(w, pad, eta, k, tint);
            write_roughness(w, pad, roughness);
            close_sided(w, *two_sided);
        }
        Material::RoughDielectric {
            int_ior,
            ext_ior,
            tint,
            roughness,
        } => {
            let _ = writeln!(w, "    <bsdf type=\"roughdielectric\" id=\"{id}\">");
            dielectric_params(w, (*int_ior, *ext_ior), tint, options.transmission_only);
            write_roughness(w, "        ", roughness);
            let _ = writeln!(w, "    </bsdf>");
        }
        // (The fields in the order they are written.)
        Material::Plastic {
            roughness,
            two_sided,
            diffuse,
            int_ior,
            ext_ior,
            tint,
            nonlinear,
            ..
        } => {
            let kind = if roughness.is_some() {
                "roughplastic"
            } else {
                "plastic"
            };
            let pad = open_sided(w, id, *two_sided, kind);
            reflectance_named(w, "diffuse_reflectance", diffuse, pad, dest)?;
            let _ = writeln!(w, "{pad}<float name=\"int_ior\" value=\"{int_ior}\"/>");
            let _ = writeln!(w, "{pad}<float name=\"ext_ior\" value=\"{ext_ior}\"/>");
            if *tint != Rgb::ONE {
                let _ = writeln!(
                    w,
                    "{pad}<rgb name=\"specular_reflectance\" value=\"{}\"/>",
                    rgb(tint)
                );
            }
            if *nonlinear {
                let _ = writeln!(w, "{pad}<boolean name=\"nonlinear\" value=\"true\"/>");
            }
            if let Some(r) = roughness {
                write_roughness(w, pad, r);
            }
            close_sided(w, *two_sided);
        }
    }
    Ok(())
}

/// A smooth or rough dielectric's indices and tints: no reflection at all
/// with `transmission_only` (`--transmission-only`), a tint only where it is
/// not one.
fn dielectric_params(
    w: &mut String,
    (int_ior, ext_ior): (Float, Float),
    tint: &[Rgb; 2],
    transmission_only: bool,
) {
    let pad = "        ";
    let _ = writeln!(w, "{pad}<float name=\"int_ior\" value=\"{int_ior}\"/>");
    let _ = writeln!(w, "{pad}<float name=\"ext_ior\" value=\"{ext_ior}\"/>");
    if transmission_only {
        let _ = writeln!(
            w,
            "{pad}<spectrum name=\"specular_reflectance\" value=\"0\"/>"
        );
    } else if tint[0] != Rgb::ONE {
        let _ = writeln!(
            w,
            "{pad}<rgb name=\"specular_reflectance\" value=\"{}\"/>",
            rgb(&tint[0])
        );
    }
    if tint[1] != Rgb::ONE {
        let _ = writeln!(
            w,
            "{pad}<rgb name=\"specular_transmittance\" value=\"{}\"/>",
            rgb(&tint[1])
        );
    }
}

/// A conductor's `eta` and `k` (`material none` for a perfect reflector,
/// `eta` zero) and its tint where it has one.
fn conductor_params(w: &mut String, pad: &str, eta: &Rgb, k: &Rgb, tint: &Rgb) {
    if eta.is_black() {
        let _ = writeln!(w, "{pad}<string name=\"material\" value=\"none\"/>");
    } else {
        let _ = writeln!(w, "{pad}<rgb name=\"eta\" value=\"{}\"/>", rgb(eta));
        let _ = writeln!(w, "{pad}<rgb name=\"k\" value=\"{}\"/>", rgb(k));
    }
    if *tint != Rgb::ONE {
        let _ = writeln!(
            w,
            "{pad}<rgb name=\"specular_reflectance\" value=\"{}\"/>",
            rgb(tint)
        );
    }
}

/// A roughness as Mitsuba 3 reads it (`alpha`, or `alpha_u` and `alpha_v`).
fn write_roughness(w: &mut String, pad: &str, r: &crate::scene::Roughness) {
    let d = r.distribution.name();
    let _ = writeln!(w, "{pad}<string name=\"distribution\" value=\"{d}\"/>");
    if r.alpha_u == r.alpha_v {
        let _ = writeln!(w, "{pad}<float name=\"alpha\" value=\"{}\"/>", r.alpha_u);
    } else {
        let _ = writeln!(w, "{pad}<float name=\"alpha_u\" value=\"{}\"/>", r.alpha_u);
        let _ = writeln!(w, "{pad}<float name=\"alpha_v\" value=\"{}\"/>", r.alpha_v);
    }
    if !r.sample_visible {
        let _ = writeln!(w, "{pad}<boolean name=\"sample_visible\" value=\"false\"/>");
    }
}

/// A PLY of `tris` (with their corners' `uv`, as Mitsuba reads a PLY's
/// `u`, `v`: not flipped): vertices shared where position, normal and
/// coordinates agree exactly.
fn ply_bytes(
    tris: &[crate::scene::Triangle],
    uv: Option<&[[[f64; 2]; 3]]>,
    format: PlyFormat,
    name: &str,
) -> Vec<u8> {
    type Vertex = (Vec3, Vec3, [f64; 2]);
    let mut index: std::collections::HashMap<[u64; 8], u32> = std::collections::HashMap::new();
    let mut verts: Vec<Vertex> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::with_capacity(tris.len());
    for (k, t) in tris.iter().enumerate() {
        let f = [0, 1, 2].map(|i| {
            let (p, n) = (t.p[i], t.n[i]);
            let c = uv.map_or([0.0; 2], |u| u[k][i]);
            let key = [p.x, p.y, p.z, n.x, n.y, n.z, c[0], c[1]].map(f64::to_bits);
            *index.entry(key).or_insert_with(|| {
                verts.push((p, n, c));
                (verts.len() - 1) as u32
            })
        });
        faces.push(f);
    }
    let props: &[&str] = if uv.is_some() {
        &["x", "y", "z", "nx", "ny", "nz", "u", "v"]
    } else {
        &["x", "y", "z", "nx", "ny", "nz"]
    };
    let values = |(p, n, c): &Vertex| {
        let all = [p.x, p.y, p.z, n.x, n.y, n.z, c[0], c[1]];
        all.into_iter().take(props.len())
    };
    let enc = match format {
        PlyFormat::Binary => "binary_little_endian",
        PlyFormat::Ascii => "ascii",
    };
    let mut h = String::new();
    let _ = writeln!(
        h,
        "ply\nformat {enc} 1.0\ncomment pathcuts mesh {}",
        sanitize(name)
    );
    let _ = writeln!(h, "element vertex {}", verts.len());
    for p in props {
        let _ = writeln!(h, "property double {p}");
    }
    let _ = writeln!(h, "element face {}", faces.len());
    let _ = writeln!(h, "property list uchar uint vertex_indices\nend_header");
    let mut out = h.into_bytes();
    match format {
        PlyFormat::Binary => {
            for v in &verts {
                for x in values(v) {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
            for f in &faces {
                out.push(3);
                for i in f {
                    out.extend_from_slice(&i.to_le_bytes());
                }
            }
        }
        PlyFormat::Ascii => {
            let mut s = String::new();
            for v in &verts {
                let row: Vec<String> = values(v).map(|x| format!("{x:?}")).collect();
                let _ = writeln!(s, "{}", row.join(" "));
            }
            for f in &faces {
                let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
            }
            out.extend_from_slice(s.as_bytes());
        }
    }
    out
}

fn v3(v: &Vec3) -> String {
    format!("{:?}, {:?}, {:?}", v.x, v.y, v.z)
}

fn rgb(c: &Rgb) -> String {
    format!("{:?}, {:?}, {:?}", c.0[0], c.0[1], c.0[2])
}

/// Letters, digits, `-`, `_` and `.` kept; anything else becomes `_`.
fn sanitize(s: &str) -> String {
    let t: String = s
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect();
    if t.is_empty() { "mesh".into() } else { t }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
