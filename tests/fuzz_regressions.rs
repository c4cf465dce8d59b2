//! Inputs that crashed (or stalled) a loader under fuzzing (`fuzz/run.sh`,
//! `fuzz/README.md`), each now a clear error naming the file and line, or
//! a correct load. One test per bad input, named after what it was; the
//! input is inline (built from bytes where it is long).

use std::path::Path;

use pathcuts::scene::mitsuba::parse::MAX_DEPTH;
use pathcuts::scene::mitsuba::{MitsubaOptions, load_mitsuba_str};

fn mitsuba(bytes: &[u8]) -> Result<pathcuts::scene::load::Loaded, String> {
    let text = std::str::from_utf8(bytes).expect("test input is UTF-8");
    load_mitsuba_str(text, Path::new("fuzz.xml"), &MitsubaOptions::default())
        .map_err(|e| e.to_string())
}

/// `<scene>` holding 100 000 nested `<shape>`s: the recursive element
/// reader overflowed the stack (SIGSEGV). Now an error at the first
/// element past `MAX_DEPTH`.
#[test]
fn mitsuba_deeply_nested_elements_overflowed_the_stack() {
    let n = 100_000;
    let mut input = b"<scene version=\"3.0.0\">\n".to_vec();
    input.extend(b"<shape>".repeat(n));
    input.extend(b"</shape>".repeat(n));
    input.extend(b"</scene>\n");
    let e = mitsuba(&input).unwrap_err();
    assert!(
        e.contains(&format!("nested deeper than {MAX_DEPTH}")),
        "{e}"
    );
    assert!(e.contains("fuzz.xml:2"), "{e}");
}

/// Nesting up to `MAX_DEPTH` is still read: the error is about the
/// innermost element (an unknown `<shape>` inside a `<shape>`), not the depth.
#[test]
fn mitsuba_nesting_at_the_limit_is_read() {
    let n = MAX_DEPTH;
    let mut input = b"<scene version=\"3.0.0\">".to_vec();
    input.extend(b"<shape type=\"obj\">".repeat(n));
    input.extend(b"</shape>".repeat(n));
    input.extend(b"</scene>");
    let e = mitsuba(&input).unwrap_err();
    assert!(!e.contains("nested deeper"), "{e}");
}

/// 20 000 one-line `<default>`s before a bad element: finding each
/// element's line scanned the text from its start (quadratic, tens of
/// seconds: libFuzzer's timeout). The line must still be exact.
#[test]
fn mitsuba_many_elements_took_quadratic_time_for_line_numbers() {
    let n = 20_000;
    let mut input = b"<scene version=\"3.0.0\">\n".to_vec();
    for i in 0..n {
        input.extend(format!("<default name=\"p{i}\" value=\"{i}\"/>\n").bytes());
    }
    input.extend(b"<bogus/>\n</scene>\n");
    let e = mitsuba(&input).unwrap_err();
    assert!(e.contains(&format!("fuzz.xml:{}", n + 2)), "{e}");
    assert!(e.contains("bogus"), "{e}");
}

/// Found by `fuzz/run.sh` (target `ply`, an out-of-memory): a binary PLY of
/// a few hundred bytes whose header declares 33,333,120 vertices made the
/// reader reserve memory for all of them. Now a clear error naming the
/// element, before anything is reserved.
#[test]
fn ply_header_declaring_millions_of_vertices_ran_out_of_memory() {
    let mut bytes = b"ply\nformat binary_little_endian 1.0\nelement vertex 33333120\n\
property double x\nproperty double y\nproperty double z\nelement face 1\n\
property list uchar uint vertex_indices\nend_header\n"
        .to_vec();
    bytes.extend_from_slice(&[0u8; 64]);
    let path = std::path::Path::new("huge.ply");
    let e = pathcuts::scene::load::ply::parse_ply(&bytes, path).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("huge.ply"), "{msg}");
    assert!(msg.contains("'vertex' declares 33333120"), "{msg}");
    // A well-formed small file still loads.
    let mut ok = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
property float y\nproperty float z\nelement face 1\n\
property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"
        .to_vec();
    let m = pathcuts::scene::load::ply::parse_ply(&ok, path).unwrap();
    assert_eq!(m.positions.len(), 3);
    ok.truncate(ok.len() - 9);
    assert!(pathcuts::scene::load::ply::parse_ply(&ok, path).is_err());
}
