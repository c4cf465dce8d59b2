//! The Mitsuba 0.6 / 3 XML loader (`pathcuts::scene::mitsuba::load_mitsuba_str`),
//! parsed as the file `scene.xml` of the fixture directory (see the crate
//! docs): strictly, then, when that fails, leniently (which skips what
//! the strict loader refuses and so reaches further).
#![no_main]

use libfuzzer_sys::fuzz_target;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba_str};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = pathcuts_fuzz::fixture().join("scene.xml");
    let strict = MitsubaOptions {
        area_light_points: 4,
        ..MitsubaOptions::default()
    };
    let loaded = load_mitsuba_str(text, &path, &strict).or_else(|_| {
        let lenient = MitsubaOptions {
            lenient: true,
            ..strict.clone()
        };
        load_mitsuba_str(text, &path, &lenient)
    });
    if let Ok(loaded) = loaded {
        pathcuts_fuzz::check_scene(&loaded.scene);
    }
});
