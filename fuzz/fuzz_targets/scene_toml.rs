//! The scene TOML loader (`pathcuts::scene::load::parse_scene_str`), parsed
//! as the file `scene.toml` of the fixture directory (see the crate docs).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathcuts::scene::load::parse_scene_str;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = pathcuts_fuzz::fixture().join("scene.toml");
    if let Ok(loaded) = parse_scene_str(text, &path) {
        pathcuts_fuzz::check_scene(&loaded.scene);
    }
});
