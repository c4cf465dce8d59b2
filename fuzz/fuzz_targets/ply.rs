//! The PLY reader, ASCII and binary (`pathcuts::scene::load::ply::parse_ply`),
//! then the triangles of the mesh it returns (`build_triangles`).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use pathcuts::scene::load::ply::parse_ply;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.ply");
    if let Ok(raw) = parse_ply(data, path) {
        pathcuts_fuzz::check_mesh(&raw, path);
    }
});
