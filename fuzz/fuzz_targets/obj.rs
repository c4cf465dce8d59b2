//! The Wavefront OBJ reader (`pathcuts::scene::load::obj::parse_obj`), then
//! the triangles of the mesh it returns (`build_triangles`).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use pathcuts::scene::load::obj::parse_obj;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.obj");
    if let Ok(raw) = parse_obj(text, path) {
        pathcuts_fuzz::check_mesh(&raw, path);
    }
});
