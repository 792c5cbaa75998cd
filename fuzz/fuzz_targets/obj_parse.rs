//! OBJ parsing: arbitrary text never panics, and what parses survives a
//! write/parse round trip unchanged.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(mesh) = meshseq::io::parse_obj(text, "fuzz.obj") {
        let in_range = mesh
            .triangles
            .iter()
            .flatten()
            .all(|&i| (i as usize) < mesh.positions.len());
        if in_range && mesh.positions.iter().flatten().all(|c| c.is_finite()) {
            let again = meshseq::io::parse_obj(
                &meshseq::io::obj_text(&mesh.positions, &mesh.triangles),
                "again.obj",
            )
            .expect("written OBJ parses");
            assert_eq!(again, mesh);
        }
    }
});
