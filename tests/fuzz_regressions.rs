//! Inputs found by the fuzz targets (`fuzz/`), replayed as plain tests. Each
//! is also kept in the target's seed corpus.

use meshseq::ErrorKind;
use meshseq::io::{obj_text, parse_obj};

/// obj_parse, crash-5e03059cf631bcab15c6ce0e3a263f52518aeacf: an object with
/// only a texture coordinate parsed to an empty mesh whose written form
/// ("no vertices") did not parse back.
#[test]
fn obj_with_only_texture_coordinates_is_no_vertices() {
    for text in [" vt \t\t1\n", "vt 0 0\nvn 0 0 1\n", "o empty\nvt 1 1\n"] {
        let err = parse_obj(text, "x.obj").unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Parse, "{text:?}");
        assert_eq!(err.message(), "x.obj: no vertices", "{text:?}");
    }
    // The same error as a file without any object.
    assert_eq!(
        parse_obj("", "x.obj").unwrap_err().message(),
        "x.obj: no vertices"
    );
    // What parses still round-trips.
    let mesh = parse_obj("vt 0 0\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "y.obj").unwrap();
    let again = parse_obj(&obj_text(&mesh.positions, &mesh.triangles), "z.obj").unwrap();
    assert_eq!(again, mesh);
}
