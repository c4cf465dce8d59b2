//! The project's own scenes, made procedurally: `pathcuts generate NAME`
//! writes a scene file and its OBJ meshes. The shipped `scenes/` folder is
//! this module's output at the default resolution.
//!
//! | scene    | specular object                                   | chain |
//! |----------|---------------------------------------------------|-------|
//! | `slab`   | glass slab, wavy top, flat bottom, over a floor   | TT    |
//! | `pool`   | water surface (sum of sines) over a pool floor    | T     |
//! | `ring`   | the inside of a gold ring on a floor (cardioid)   | R     |
//! | `sphere` | glass ball over a floor                           | TT    |
//! | `plates` | 15 thin tilted glass plates (30 interfaces)       | T^30  |
//! | `glass`  | glass ball above a tiled floor (512 x 512; README) | TT    |
//! | `box`    | closed box, coloured walls, tiled floor, 2 balls  | all   |
//!
//! Every scene is y-up, in metres, lit by one point light (W/sr).
//!
//! The field-like scenes ([`field`]: `wavy-slab`, `glass-ball`, `water`,
//! `metal-ring`) take a triangle count and a seed and name no chains:
//! they are for racing renderers on scenes that no constant was tuned on.

mod field;
pub mod mesh;
mod scenes;

pub use field::{FIELD_NAMES, field};
pub use mesh::{MeshData, Waves};
pub use scenes::{GeneratedScene, SCENE_NAMES, generate};

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `scene` into `dir`: `NAME.toml` and its meshes under `NAME/`.
/// Each file is written to a temporary name and renamed.
pub fn write(scene: &GeneratedScene, dir: &Path) -> Result<()> {
    let mesh_dir = dir.join(&scene.name);
    std::fs::create_dir_all(&mesh_dir).map_err(|e| Error::io(&mesh_dir, e))?;
    for (file, mesh) in &scene.meshes {
        let path = mesh_dir.join(file);
        let text = mesh.to_obj(&format!(
            "pathcuts generate {} --resolution {}: {} triangles",
            scene.name,
            scene.resolution,
            mesh.triangle_count()
        ));
        crate::render::output::write_atomically(&path, |w| {
            std::io::Write::write_all(w, text.as_bytes()).map_err(|e| e.to_string())
        })?;
    }
    for (file, img) in &scene.images {
        let path = mesh_dir.join(file);
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png)
            .map_err(|e| Error::Invalid(format!("{}: {e}", path.display())))?;
        crate::render::output::write_atomically(&path, |w| {
            std::io::Write::write_all(w, bytes.get_ref()).map_err(|e| e.to_string())
        })?;
    }
    let path = dir.join(format!("{}.toml", scene.name));
    crate::render::output::write_atomically(&path, |w| {
        std::io::Write::write_all(w, scene.toml.as_bytes()).map_err(|e| e.to_string())
    })
}
