//! The shipped scenes, and the closed box that tests the transport
//! around them.

use std::fmt::Write;

use crate::error::{Error, Result};
use crate::math::{Float, Pcg32, Vec3};

use super::mesh::{MeshData, Waves, annulus, cylinder, heightfield, sphere};

/// A generated scene: its scene-file text and its meshes.
#[derive(Clone, Debug)]
pub struct GeneratedScene {
    /// The scene's name (its file stem).
    pub name: String,
    /// The tessellation resolution it was made with.
    pub resolution: u32,
    /// The scene file (TOML, version 1); meshes are referenced as `NAME/FILE`.
    pub toml: String,
    /// Mesh files: name and content.
    pub meshes: Vec<(String, MeshData)>,
    /// Texture images beside the meshes: name and texels (8-bit sRGB).
    pub images: Vec<(String, image::RgbImage)>,
}

/// Names accepted by [`generate`].
pub const SCENE_NAMES: &[&str] = &["glass", "slab", "pool", "ring", "sphere", "plates", "box"];

/// Makes scene `name` with tessellation `resolution` (quads per side of a
/// heightfield, segments around a ring or sphere; `None`: the shipped default).
pub fn generate(name: &str, resolution: Option<u32>) -> Result<GeneratedScene> {
    if let Some(r) = resolution
        && !(1..=2048).contains(&r)
    {
        return Err(Error::Invalid(format!(
            "resolution {r} is outside 1..=2048"
        )));
    }
    match name {
        "slab" => Ok(slab(resolution.unwrap_or(24))),
        "pool" => Ok(pool(resolution.unwrap_or(32))),
        "ring" => Ok(ring(resolution.unwrap_or(128))),
        "sphere" => Ok(ball(resolution.unwrap_or(48))),
        "glass" => Ok(glass(resolution.unwrap_or(64))),
        "plates" => Ok(plates(resolution.unwrap_or(1))),
        "box" => Ok(closed_box(resolution.unwrap_or(32))),
        _ => Err(Error::Invalid(format!(
            "unknown scene '{name}': expected one of {}",
            SCENE_NAMES.join(", ")
        ))),
    }
}

fn v3(v: Vec3) -> String {
    format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z)
}

/// The common head of a scene file: camera, render settings, one light.
#[allow(clippy::too_many_arguments)]
pub(super) fn head(
    name: &str,
    what: &str,
    origin: Vec3,
    target: Vec3,
    fov: Float,
    chains: Option<&str>,
    light: Vec3,
    intensity: Float,
) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# {name}: {what}");
    let _ = writeln!(s, "# Made by `pathcuts generate {name}`.");
    let _ = writeln!(s, "version = 1\n");
    let _ = writeln!(s, "[camera]");
    let _ = writeln!(s, "origin = {}", v3(origin));
    let _ = writeln!(s, "target = {}", v3(target));
    let _ = writeln!(s, "up = [0.0, 1.0, 0.0]");
    let _ = writeln!(s, "fov = {fov:?}");
    let _ = writeln!(s, "fov_axis = \"x\"");
    let _ = writeln!(s, "resolution = [256, 256]\n");
    let _ = writeln!(s, "[render]");
    match chains {
        Some(c) => {
            let _ = writeln!(s, "chains = [\"{c}\"]");
            let _ = writeln!(s, "spp = 1");
            let _ = writeln!(s, "max_depth = 8\n");
        }
        // Every chain up to the depth (Mitsuba's max_depth 8: six specular
        // vertices between the light and the diffuse point).
        None => {
            let _ = writeln!(s, "spp = 1");
            let _ = writeln!(s, "max_depth = 6\n");
        }
    }
    let _ = writeln!(s, "[[light]]");
    let _ = writeln!(s, "position = {}", v3(light));
    let _ = writeln!(s, "intensity = {intensity:?}\n");
    s
}

/// The grey diffuse floor's material section.
pub(super) const FLOOR: &str =
    "[materials.floor]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]\n\n";
/// The glass's material section: index 1.5 in air.
pub(super) const GLASS: &str =
    "[materials.glass]\ntype = \"dielectric\"\nint_ior = 1.5\next_ior = 1.0\n\n";
/// The gold's material section.
pub(super) const GOLD: &str = "[materials.gold]\ntype = \"conductor\"\nmetal = \"Au\"\n\n";
/// The pool floor's material section: blue-green diffuse tiles.
pub(super) const TILES: &str =
    "[materials.tiles]\ntype = \"diffuse\"\nalbedo = [0.55, 0.75, 0.8]\n\n";
/// The water's material section: index 1.333 in air.
pub(super) const WATER: &str =
    "[materials.water]\ntype = \"dielectric\"\nint_ior = 1.333\next_ior = 1.0\n\n";

/// The scene `name` from its scene-file `head`: the `materials` sections
/// appended in order, then one `[[mesh]]` entry for each of `meshes`
/// (file, material, mesh) in order, the meshes and `images` kept beside it.
pub(super) fn assemble(
    name: &str,
    resolution: u32,
    head: String,
    materials: &[&str],
    meshes: Vec<(&str, &str, MeshData)>,
    images: Vec<(String, image::RgbImage)>,
) -> GeneratedScene {
    let mut toml = head;
    for m in materials {
        toml.push_str(m);
    }
    let mut files = Vec::with_capacity(meshes.len());
    for (file, material, mesh) in meshes {
        mesh_entry(&mut toml, name, file, material);
        files.push((file.to_string(), mesh));
    }
    GeneratedScene {
        name: name.to_string(),
        resolution,
        toml,
        meshes: files,
        images,
    }
}

fn mesh_entry(s: &mut String, scene: &str, file: &str, material: &str) {
    let _ = writeln!(s, "[[mesh]]");
    let _ = writeln!(s, "file = \"{scene}/{file}\"");
    let _ = writeln!(s, "material = \"{material}\"\n");
}

pub(super) fn floor(half: Float) -> MeshData {
    MeshData::quad(
        Vec3::new(-half, 0.0, -half),
        Vec3::new(0.0, 0.0, 2.0 * half),
        Vec3::new(2.0 * half, 0.0, 0.0),
    )
}

/// A glass slab `[-1,1] x [1.0, 1.2 + h] x [-1,1]`: wavy top (`n x n` quads),
/// flat bottom, four side walls; closed, normals outward.
pub fn slab_mesh(n: u32) -> MeshData {
    let waves = Waves(vec![
        [0.025, 7.0, 2.0, 0.3],
        [0.018, -3.0, 8.5, 1.1],
        [0.010, 11.0, 13.0, 2.0],
    ]);
    wavy_slab(n, &waves)
}

/// The slab `[-1,1] x [1.0, 1.2 + h] x [-1,1]` of [`slab_mesh`] with the
/// top `waves`.
pub(super) fn wavy_slab(n: u32, waves: &Waves) -> MeshData {
    let (y0, y1) = (1.0, 1.2);
    let mut m = heightfield(n, (-1.0, 1.0), (-1.0, 1.0), y1, waves);
    let nb = (n / 4).max(1);
    m.append(&MeshData::grid(nb, nb, false, |s, t| {
        (Vec3::new(-1.0 + 2.0 * s, y0, -1.0 + 2.0 * t), -Vec3::y())
    }));
    let top = |x: Float, z: Float| y1 + waves.height(x, z);
    // Walls at z = -1, z = +1 (s along x) and x = -1, x = +1 (s along z).
    for (flip, z) in [(true, -1.0), (false, 1.0)] {
        m.append(&MeshData::grid(n, 1, flip, |s, t| {
            let x = -1.0 + 2.0 * s;
            (
                Vec3::new(x, y0 + (top(x, z) - y0) * t, z),
                Vec3::new(0.0, 0.0, z),
            )
        }));
    }
    for (flip, x) in [(false, -1.0), (true, 1.0)] {
        m.append(&MeshData::grid(n, 1, flip, |s, t| {
            let z = -1.0 + 2.0 * s;
            (
                Vec3::new(x, y0 + (top(x, z) - y0) * t, z),
                Vec3::new(x, 0.0, 0.0),
            )
        }));
    }
    m
}

fn slab(n: u32) -> GeneratedScene {
    let toml = head(
        "slab",
        "a glass slab with a wavy top and a flat bottom over a diffuse floor",
        Vec3::new(0.0, 3.6, 4.2),
        Vec3::new(0.0, 0.45, 0.0),
        40.0,
        Some("TT"),
        Vec3::new(0.4, 4.0, -0.3),
        40.0,
    );
    let meshes = vec![
        ("floor.obj", "floor", floor(4.0)),
        ("slab.obj", "glass", slab_mesh(n)),
    ];
    assemble("slab", n, toml, &[FLOOR, GLASS], meshes, Vec::new())
}

fn pool(n: u32) -> GeneratedScene {
    let waves = Waves(vec![
        [0.030, 3.1, 1.3, 0.0],
        [0.020, -1.7, 4.2, 0.9],
        [0.012, 6.3, -5.1, 2.3],
    ]);
    let water = heightfield(n, (-2.0, 2.0), (-2.0, 2.0), 1.0, &waves);
    // Four inward-facing walls from the floor to above the water.
    let mut walls = MeshData::default();
    let h = 1.4;
    let (a, up) = (2.0, Vec3::new(0.0, h, 0.0));
    walls.append(&MeshData::quad(
        Vec3::new(-a, 0.0, -a),
        Vec3::new(2.0 * a, 0.0, 0.0),
        up,
    ));
    walls.append(&MeshData::quad(
        Vec3::new(a, 0.0, a),
        Vec3::new(-2.0 * a, 0.0, 0.0),
        up,
    ));
    walls.append(&MeshData::quad(
        Vec3::new(-a, 0.0, a),
        Vec3::new(0.0, 0.0, -2.0 * a),
        up,
    ));
    walls.append(&MeshData::quad(
        Vec3::new(a, 0.0, -a),
        Vec3::new(0.0, 0.0, 2.0 * a),
        up,
    ));
    let toml = head(
        "pool",
        "a water surface with sum-of-sines waves over a pool floor, seen from above",
        Vec3::new(0.0, 4.8, 2.6),
        Vec3::new(0.0, 0.0, 0.0),
        45.0,
        Some("T"),
        Vec3::new(0.6, 5.0, -0.8),
        60.0,
    );
    let walls_material = "[materials.walls]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.75]\n\n";
    let meshes = vec![
        ("floor.obj", "tiles", floor(2.0)),
        ("walls.obj", "walls", walls),
        ("water.obj", "water", water),
    ];
    assemble(
        "pool",
        n,
        toml,
        &[TILES, walls_material, WATER],
        meshes,
        Vec::new(),
    )
}

fn ring(n: u32) -> GeneratedScene {
    let n = n.max(3);
    let (r0, r1, h) = (1.0, 1.06, 0.5);
    let mut m = cylinder(r0, 0.0, h, n, true);
    m.append(&cylinder(r1, 0.0, h, n, false));
    m.append(&annulus(r0, r1, h, n));
    let toml = head(
        "ring",
        "the inside of a gold ring on a diffuse floor: the cardioid caustic",
        Vec3::new(0.0, 4.2, 2.2),
        Vec3::new(0.0, 0.0, 0.0),
        40.0,
        Some("R"),
        Vec3::new(4.0, 1.6, 0.0),
        80.0,
    );
    let meshes = vec![("floor.obj", "floor", floor(3.0)), ("ring.obj", "gold", m)];
    assemble("ring", n, toml, &[FLOOR, GOLD], meshes, Vec::new())
}

/// A closed box `[-1, 1]^3` (walls facing in: a floor of tiles (a bitmap,
/// [`tiles`], three times across), white ceiling and back, red left, green
/// right, a white front wall behind the camera) with
/// a glass ball and a gold ball on the floor and a point light under the
/// ceiling: most of its light reaches the camera after two or more diffuse
/// vertices (Mitsuba's `max_depth` 8).
fn closed_box(n: u32) -> GeneratedScene {
    let n = n.max(4);
    let toml = head(
        "box",
        "a closed box with coloured walls, a tiled floor, a glass and a gold ball",
        Vec3::new(0.0, 0.2, 0.95),
        Vec3::new(0.0, -0.55, -1.0),
        70.0,
        None,
        Vec3::new(0.15, 0.8, 0.1),
        3.0,
    );
    let materials = [
        "[materials.white]\ntype = \"diffuse\"\nalbedo = [0.75, 0.75, 0.72]\n\n",
        "[materials.tiles]\ntype = \"diffuse\"\ntexture = \"box/tiles.png\"\nuv_scale = [3.0, 3.0]\n\n",
        "[materials.red]\ntype = \"diffuse\"\nalbedo = [0.65, 0.12, 0.1]\n\n",
        "[materials.green]\ntype = \"diffuse\"\nalbedo = [0.14, 0.55, 0.16]\n\n",
        GLASS,
        GOLD,
    ];
    let q = |o: [Float; 3], a: [Float; 3], b: [Float; 3]| {
        MeshData::quad(Vec3::from(o), Vec3::from(a), Vec3::from(b))
    };
    // Each wall faces into the box (`a x b` points inside).
    let floor =
        q([-1.0, -1.0, -1.0], [0.0, 0.0, 2.0], [2.0, 0.0, 0.0]).with_grid_uv(1, |s, t| [t, s]);
    let mut white = q([-1.0, 1.0, -1.0], [2.0, 0.0, 0.0], [0.0, 0.0, 2.0]);
    white.append(&q([-1.0, -1.0, -1.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]));
    white.append(&q([-1.0, -1.0, 1.0], [0.0, 2.0, 0.0], [2.0, 0.0, 0.0]));
    let red = q([-1.0, -1.0, -1.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]);
    let green = q([1.0, -1.0, -1.0], [0.0, 0.0, 2.0], [0.0, 2.0, 0.0]);
    let meshes = vec![
        ("floor.obj", "tiles", floor),
        ("white.obj", "white", white),
        ("red.obj", "red", red),
        ("green.obj", "green", green),
        (
            "glass.obj",
            "glass",
            sphere(Vec3::new(0.35, -0.62, -0.1), 0.38, n),
        ),
        (
            "gold.obj",
            "gold",
            sphere(Vec3::new(-0.45, -0.7, -0.5), 0.3, n),
        ),
    ];
    let images = vec![("tiles.png".into(), tiles())];
    assemble("box", n, toml, &materials, meshes, images)
}

/// The box's floor texture: 2 x 2 tiles of 32 x 32 texels, cream and
/// terracotta, with dark grout along their edges (8-bit sRGB).
pub fn tiles() -> image::RgbImage {
    image::RgbImage::from_fn(64, 64, |x, y| {
        let (i, j) = (x % 32, y % 32);
        if i < 2 || j < 2 {
            image::Rgb([70, 64, 58])
        } else if (x / 32 + y / 32) % 2 == 0 {
            image::Rgb([228, 218, 196])
        } else {
            image::Rgb([176, 92, 60])
        }
    })
}

fn ball(n: u32) -> GeneratedScene {
    let n = n.max(4);
    let toml = head(
        "sphere",
        "a glass ball over a diffuse floor",
        Vec3::new(-2.4, 2.4, 2.6),
        Vec3::new(-0.25, 0.4, 0.0),
        40.0,
        Some("TT"),
        Vec3::new(1.2, 3.2, 0.6),
        30.0,
    );
    let meshes = vec![
        ("floor.obj", "floor", floor(4.0)),
        (
            "ball.obj",
            "glass",
            sphere(Vec3::new(0.0, 1.0, 0.0), 0.5, n),
        ),
    ];
    assemble("sphere", n, toml, &[FLOOR, GLASS], meshes, Vec::new())
}

/// The README's first image: a glass ball above a tiled floor ([`tiles`],
/// half-metre tiles), lit from behind so that its caustic, the focused
/// light of the chain `TT`, lies on the tiles in front of it, at 512 x 512.
fn glass(n: u32) -> GeneratedScene {
    let n = n.max(4);
    let toml = head(
        "glass",
        "a glass ball above a tiled floor, its caustic in front of it",
        GLASS_CAMERA,
        Vec3::new(0.0, 0.45, 0.3),
        38.0,
        Some("TT"),
        GLASS_LIGHT,
        40.0,
    )
    .replace("resolution = [256, 256]", "resolution = [512, 512]");
    let tiled = "[materials.tiles]\ntype = \"diffuse\"\ntexture = \"glass/tiles.png\"\nuv_scale = [8.0, 8.0]\n\n";
    let meshes = vec![
        (
            "floor.obj",
            "tiles",
            floor(4.0).with_grid_uv(1, |s, t| [t, s]),
        ),
        ("ball.obj", "glass", sphere(GLASS_BALL, 0.5, n)),
    ];
    let images = vec![("tiles.png".into(), tiles())];
    assemble("glass", n, toml, &[tiled, GLASS], meshes, images)
}

/// Where [`glass`] puts its camera, light and ball's centre.
const GLASS_CAMERA: Vec3 = Vec3::new(-1.4, 1.9, 3.4);
const GLASS_LIGHT: Vec3 = Vec3::new(1.2, 3.4, -2.0);
const GLASS_BALL: Vec3 = Vec3::new(0.0, 0.62, 0.0);

/// A uniform number in `[-a, a)` from the project's seeded generator.
pub(super) fn symmetric(rng: &mut Pcg32, a: Float) -> Float {
    a * (2.0 * rng.uniform() - 1.0)
}

/// Rotation of `v` about unit `axis` by `angle` radians (Rodrigues).
fn rotate(v: Vec3, axis: Vec3, angle: Float) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(&v) * s + axis * (axis.dot(&v) * (1.0 - c))
}

/// 15 thin glass plates stacked along y, each tilted by a few degrees, each
/// face `n x n` quads with slightly perturbed smooth vertex normals: a light
/// path straight down crosses 30 interfaces (the talk's experiment).
pub fn plates_mesh(n: u32) -> MeshData {
    let mut rng = Pcg32::new(0x9E37_79B9_7F4A_7C15, 0);
    let mut m = MeshData::default();
    for i in 0..15 {
        let center = Vec3::new(0.0, 1.0 + 0.1 * i as Float, 0.0);
        let axis = Vec3::new(symmetric(&mut rng, 1.0), 0.0, symmetric(&mut rng, 1.0)).normalize();
        let tilt = symmetric(&mut rng, 4.0).to_radians();
        let half = 0.01;
        let bend = [symmetric(&mut rng, 0.02), symmetric(&mut rng, 0.02)];
        let place = |p: Vec3| center + rotate(p, axis, tilt);
        // Perturbed normals vary smoothly: n = normalize(+-y + bend * (x, z)).
        for (side, flip) in [(1.0, true), (-1.0, false)] {
            let face = MeshData::grid(n, n, flip, |s, t| {
                let (x, z) = (-0.6 + 1.2 * s, -0.6 + 1.2 * t);
                let p = Vec3::new(x, side * half, z);
                let nrm = Vec3::new(bend[0] * x, side, bend[1] * z);
                (place(p), rotate(nrm.normalize(), axis, tilt))
            });
            m.append(&face);
        }
    }
    m
}

fn plates(n: u32) -> GeneratedScene {
    let toml = head(
        "plates",
        "15 thin tilted glass plates: 30 refractions between the light and the floor",
        Vec3::new(0.0, 2.2, 5.5),
        Vec3::new(0.0, 0.8, 0.0),
        50.0,
        Some("T^30"),
        Vec3::new(0.05, 3.2, 0.03),
        40.0,
    );
    let meshes = vec![
        ("floor.obj", "floor", floor(5.0)),
        ("plates.obj", "glass", plates_mesh(n)),
    ];
    assemble("plates", n, toml, &[FLOOR, GLASS], meshes, Vec::new())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle's winding agrees with its vertex normals (the side the
    /// geometric normal points to is outside), and no triangle is degenerate.
    #[test]
    fn windings_agree_with_normals() {
        for name in SCENE_NAMES {
            let s = generate(name, Some(8)).unwrap();
            for (file, m) in &s.meshes {
                for t in &m.indices {
                    let p = t.map(|i| m.positions[i as usize]);
                    let ng = (p[1] - p[0]).cross(&(p[2] - p[0]));
                    assert!(ng.norm() > 1e-12, "{name}/{file}: degenerate triangle");
                    for i in t {
                        let n = m.normals[*i as usize];
                        assert!(
                            n.dot(&ng.normalize()) > 0.5,
                            "{name}/{file}: normal {n:?} disagrees with winding {ng:?}"
                        );
                    }
                }
            }
        }
        assert!(generate("nope", None).is_err());
        assert!(generate("slab", Some(0)).is_err());
    }
}
