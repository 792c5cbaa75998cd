//! Reading and writing mesh sequences as folders of per-frame Wavefront OBJ
//! files (one file per frame, sorted by file name, all with the same faces).
//!
//! Vertices keep their order in the file and are never merged by position
//! (two distinct vertices may share a position, e.g. where a surface touches
//! itself). Polygons with more than three corners are fan-triangulated by the
//! parser; points and lines are rejected.
//!
//! A sequence can also be a rest mesh plus a point cache (MDD or PC2) of its
//! vertex positions: [`read_cache_sequence`], [`PointCache`].

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{Error, ErrorKind, Result};
use crate::geometry::Vec3;
use crate::sequence::{MeshSequence, SequenceOptions};

mod point_cache;

pub use point_cache::{
    CacheFormat, CacheTiming, PointCache, parse_mdd, parse_pc2, read_cache_sequence,
    read_point_cache,
};

/// One OBJ file's mesh: `V` positions and `F` triangles (0-based indices).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjMesh {
    /// `V` vertex positions in file order.
    pub positions: Vec<Vec3>,
    /// `F` triangles, 0-based vertex indices.
    pub triangles: Vec<[u32; 3]>,
}

/// Parses OBJ text; `name` (a file name) is used in error messages.
pub fn parse_obj(text: &str, name: &str) -> Result<ObjMesh> {
    let set = wavefront_obj::obj::parse(text).map_err(|e| {
        Error::new(
            ErrorKind::Parse,
            format!("{name}:{}: {}", e.line_number, e.message),
        )
    })?;
    let object = match set.objects.as_slice() {
        [one] => one,
        [] => return Err(Error::new(ErrorKind::Parse, format!("{name}: no vertices"))),
        many => {
            return Err(Error::new(
                ErrorKind::Parse,
                format!(
                    "{name}: {} objects ('o' lines); one mesh per file is expected",
                    many.len()
                ),
            ));
        }
    };
    let positions: Vec<Vec3> = object.vertices.iter().map(|v| [v.x, v.y, v.z]).collect();
    // An object without `v` lines (e.g. only `vt` or `vn`) is as empty as a
    // file without objects: refuse both alike, so that whatever parses can
    // be written and parsed back.
    if positions.is_empty() {
        return Err(Error::new(ErrorKind::Parse, format!("{name}: no vertices")));
    }
    let mut triangles = Vec::new();
    for shape in object.geometry.iter().flat_map(|g| &g.shapes) {
        match shape.primitive {
            // The parser fans polygons from their last corner, so a face
            // `f a b c` arrives as (c, a, b): rotate back to the file's order.
            wavefront_obj::obj::Primitive::Triangle(c, a, b) => {
                triangles.push([a.0, b.0, c.0].map(|i| i as u32));
            }
            other => {
                return Err(Error::new(
                    ErrorKind::Parse,
                    format!("{name}: only faces are supported, found {other:?}"),
                ));
            }
        }
    }
    Ok(ObjMesh {
        positions,
        triangles,
    })
}

/// Reads one OBJ file.
pub fn read_obj(path: &Path) -> Result<ObjMesh> {
    let bytes = fs::read(path).map_err(|e| Error::io(path, e))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        let valid = &bytes[..e.valid_up_to()];
        let line = valid.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = valid.len() - valid.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1) + 1;
        Error::new(
            ErrorKind::Parse,
            format!(
                "{}:{line}: not valid UTF-8 (byte {column} of the line)",
                path.display()
            ),
        )
    })?;
    parse_obj(text, &path.display().to_string())
}

/// The `.obj` files of `dir`, sorted by file name.
pub fn frame_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let entries = fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(|e| Error::io(dir, e))?.path();
        let is_obj = path
            .extension()
            .is_some_and(|x| x.eq_ignore_ascii_case("obj"));
        if is_obj && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    if files.is_empty() {
        return Err(Error::new(
            ErrorKind::Io,
            format!("{}: no .obj files", dir.display()),
        ));
    }
    Ok(files)
}

/// Loads the folder `dir` as a sequence: one frame per `.obj` file in name
/// order, times `0, 1, ..., K-1` unless `times` is given. Every file must have
/// the vertex count and face list of the first one.
pub fn read_obj_sequence(
    dir: &Path,
    times: Option<Vec<f64>>,
    options: SequenceOptions,
) -> Result<MeshSequence> {
    let files = frame_files(dir)?;
    let meshes: Vec<ObjMesh> = files
        .par_iter()
        .map(|p| read_obj(p))
        .collect::<Result<_>>()?;
    let first = &meshes[0];
    let n_vertices = first.positions.len();
    for (mesh, path) in meshes.iter().zip(&files).skip(1) {
        if mesh.positions.len() != n_vertices {
            return Err(Error::new(
                ErrorKind::FrameMismatch,
                format!(
                    "{}: {} vertices, but {} has {n_vertices}",
                    path.display(),
                    mesh.positions.len(),
                    files[0].display()
                ),
            ));
        }
        if mesh.triangles != first.triangles {
            let f = mesh
                .triangles
                .iter()
                .zip(&first.triangles)
                .position(|(a, b)| a != b)
                .unwrap_or(mesh.triangles.len().min(first.triangles.len()));
            return Err(Error::new(
                ErrorKind::FrameMismatch,
                format!(
                    "{}: its face list differs from {} (first at face {f})",
                    path.display(),
                    files[0].display()
                ),
            ));
        }
    }
    let triangles = first.triangles.clone();
    let positions = meshes.into_iter().flat_map(|m| m.positions).collect();
    MeshSequence::new(n_vertices, triangles, positions, times, options)
}

/// OBJ text of one mesh; coordinates are printed in the shortest form that
/// parses back to the same `f64`.
pub fn obj_text(positions: &[Vec3], triangles: &[[u32; 3]]) -> String {
    let mut s = String::with_capacity(40 * positions.len() + 24 * triangles.len());
    for p in positions {
        let _ = writeln!(s, "v {:?} {:?} {:?}", p[0], p[1], p[2]);
    }
    for t in triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_keeps_order_and_bits() {
        let positions = vec![
            [0.1, 1.0 / 3.0, -2.5e-17],
            [1.0, 0.0, 0.0],
            [0.1, 1.0 / 3.0, -2.5e-17],
        ];
        let triangles = vec![[2, 1, 0]];
        let text = obj_text(&positions, &triangles);
        let mesh = parse_obj(&text, "t.obj").unwrap();
        assert_eq!(mesh.positions, positions);
        assert_eq!(mesh.triangles, triangles);
    }

    #[test]
    fn an_object_without_vertices_is_an_error() {
        // Found by fuzzing: an `o` line alone parsed as an empty mesh.
        let e = parse_obj("o  0 \n", "empty.obj").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parse);
        assert_eq!(e.message(), "empty.obj: no vertices");
    }

    #[test]
    fn parse_errors_name_file_and_line() {
        let e = parse_obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "bad.obj").unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Parse);
        assert!(e.message().starts_with("bad.obj:4"), "{e}");
    }
}
