//! The edit file (JSON): what `meshseq edit` does to a sequence.
//!
//! ```json
//! { "beta": 1.0, "window": [6, 18], "roi": null,
//!   "key_frames": [
//!     { "frame": 12,
//!       "handles": [ { "vertex": 4711, "target": [0.1, 1.2, 0.3] } ],
//!       "moves":   [ { "vertices": [10, 11, 12], "translate": [0.0, 0.2, 0.0],
//!                      "rotate": { "axis": [0, 0, 1], "degrees": 30, "pivot": [0, 1, 0] } } ],
//!       "fixed":   [ 1, 2, 3 ],
//!       "method":  "sr_arap", "sr_alpha": 0.02 } ] }
//! ```
//!
//! Vertex ids are 0-based. `handles` give explicit targets; `moves` apply a
//! rigid motion (rotation about the pivot, then translation) to the rest
//! positions of their vertices at that frame; `fixed` vertices keep their
//! rest positions; all of them become handles of the key frame, edited by
//! `"method"` `"arap"` (default) or `"sr_arap"` (weight `"sr_alpha"`,
//! default 0.02). A key frame
//! may instead be a whole edited frame, `{ "frame": 12, "obj": "edited.obj" }`
//! (a path relative to the edit file). Unknown fields are errors, so typos
//! do not pass silently.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use meshseq::MeshSequence;
use meshseq::geometry::Vec3;
use meshseq::{DEFAULT_SR_ALPHA, KeyFrame, KeyFrameMethod, TimeMode};
use serde::{Deserialize, Serialize};

use crate::error::{CliError, CliResult, io_error};

/// The whole file. Absent fields take the command's defaults; command-line
/// flags override fields.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EditFile {
    /// Time scale of the metric (default 1).
    #[serde(default)]
    pub beta: Option<f64>,
    /// Inclusive frame window `[k0, k1]` (default: all frames).
    #[serde(default)]
    pub window: Option<[usize; 2]>,
    /// Region of interest: vertex ids, or null for all vertices.
    #[serde(default)]
    pub roi: Option<Vec<u32>>,
    /// `"free"` (default) or `"fixed"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time: Option<TimeName>,
    /// Anchor the window's first and last frames at rest (default true).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub temporal_anchors: Option<bool>,
    /// Solver iteration limit (default: the library's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<usize>,
    /// The edited frames.
    pub key_frames: Vec<KeyFrameSpec>,
}

/// `"free"` or `"fixed"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TimeName {
    Free,
    Fixed,
}

impl From<TimeName> for TimeMode {
    fn from(t: TimeName) -> TimeMode {
        match t {
            TimeName::Free => TimeMode::Free,
            TimeName::Fixed => TimeMode::Fixed,
        }
    }
}

/// One key frame: handles, moves and fixed vertices, or a whole frame.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct KeyFrameSpec {
    /// Frame index (0-based).
    pub frame: usize,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub handles: Vec<HandleSpec>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub moves: Vec<MoveSpec>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fixed: Vec<u32>,
    /// A whole edited frame (OBJ with the sequence's vertices), instead of handles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obj: Option<PathBuf>,
    /// How the handles are applied: `"arap"` (default) or `"sr_arap"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<MethodName>,
    /// SR-ARAP's rotation-smoothness weight (default 0.02); only with `"sr_arap"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sr_alpha: Option<f64>,
}

/// `"arap"` or `"sr_arap"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodName {
    Arap,
    SrArap,
}

/// The library's method for a key frame's `method` and `sr_alpha` (at `at`).
fn key_frame_method(spec: &KeyFrameSpec, at: &str) -> CliResult<KeyFrameMethod> {
    let method = match (spec.method, spec.sr_alpha) {
        (None | Some(MethodName::Arap), None) => KeyFrameMethod::Arap,
        (None | Some(MethodName::Arap), Some(_)) => {
            return Err(CliError::runtime(format!(
                "{at}.sr_alpha: only applies with \"method\": \"sr_arap\""
            )));
        }
        (Some(MethodName::SrArap), alpha) => KeyFrameMethod::SrArap {
            alpha: alpha.unwrap_or(DEFAULT_SR_ALPHA),
        },
    };
    method
        .check()
        .map_err(|e| CliError::runtime(format!("{at}.sr_alpha: {}", e.message())))?;
    Ok(method)
}

/// One vertex with an explicit target.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct HandleSpec {
    pub vertex: u32,
    pub target: [f64; 3],
}

/// A rigid motion of some vertices' rest positions.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MoveSpec {
    pub vertices: Vec<u32>,
    #[serde(default)]
    pub translate: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rotate: Option<RotateSpec>,
}

/// A rotation by `degrees` about `axis` through `pivot` (right-handed).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RotateSpec {
    pub axis: [f64; 3],
    pub degrees: f64,
    #[serde(default)]
    pub pivot: [f64; 3],
}

/// Reads and parses an edit file.
pub fn read(path: &Path) -> CliResult<EditFile> {
    if !path.is_file() {
        return Err(CliError::runtime(format!(
            "{}: no such edit file",
            path.display()
        )));
    }
    let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
    parse(&text, &path.display().to_string())
}

/// Parses edit-file text; errors name the field path and line
/// (`edit.json: key_frames[0].handles[1].target: invalid length 2, ... at line 4 column 40`).
pub fn parse(text: &str, name: &str) -> CliResult<EditFile> {
    let mut de = serde_json::Deserializer::from_str(text);
    let file: EditFile = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." || path.is_empty() {
            CliError::runtime(format!("{name}: {inner}"))
        } else {
            CliError::runtime(format!("{name}: {path}: {inner}"))
        }
    })?;
    de.end()
        .map_err(|e| CliError::runtime(format!("{name}: {e}")))?;
    Ok(file)
}

/// The key frames for the library, and per key frame its handle vertices
/// (for marking them in pictures).
pub struct ResolvedKeyFrames {
    pub key_frames: Vec<KeyFrame>,
    pub handles: Vec<(usize, Vec<u32>)>,
}

/// Turns the file's key frames into the library's, checking vertex and frame
/// ids against `seq`; `base_dir` resolves `obj` paths.
pub fn resolve_key_frames(
    specs: &[KeyFrameSpec],
    seq: &MeshSequence,
    base_dir: &Path,
) -> CliResult<ResolvedKeyFrames> {
    let mut key_frames = Vec::new();
    let mut handles = Vec::new();
    for (n, spec) in specs.iter().enumerate() {
        let at = format!("key_frames[{n}]");
        if spec.frame >= seq.n_frames() {
            return Err(CliError::runtime(format!(
                "{at}.frame: frame {} is out of range (the sequence has frames 0..={})",
                spec.frame,
                seq.n_frames() - 1
            )));
        }
        if let Some(obj) = &spec.obj {
            if !(spec.handles.is_empty() && spec.moves.is_empty() && spec.fixed.is_empty()) {
                return Err(CliError::runtime(format!(
                    "{at}: give either \"obj\" (a whole edited frame) or handles/moves/fixed, not both"
                )));
            }
            if spec.method.is_some() || spec.sr_alpha.is_some() {
                return Err(CliError::runtime(format!(
                    "{at}: \"method\" and \"sr_alpha\" apply to handles, not to \"obj\""
                )));
            }
            key_frames.push(whole_frame(spec.frame, &base_dir.join(obj), seq, &at)?);
            handles.push((spec.frame, Vec::new()));
            continue;
        }
        let method = key_frame_method(spec, &at)?;
        let targets = handle_targets(spec, seq, &at)?;
        handles.push((spec.frame, targets.keys().copied().collect()));
        key_frames.push(KeyFrame::Handles {
            frame: spec.frame,
            handles: targets.into_iter().collect(),
            method,
        });
    }
    Ok(ResolvedKeyFrames {
        key_frames,
        handles,
    })
}

/// Every handle of one key frame with its target; a vertex given twice is an
/// error (its target would be ambiguous).
fn handle_targets(
    spec: &KeyFrameSpec,
    seq: &MeshSequence,
    at: &str,
) -> CliResult<BTreeMap<u32, Vec3>> {
    let rest = seq.frame(spec.frame);
    let n_vertices = seq.n_vertices();
    let mut targets: BTreeMap<u32, (Vec3, String)> = BTreeMap::new();
    let mut add = |vertex: u32, target: Vec3, field: String| -> CliResult<()> {
        if vertex as usize >= n_vertices {
            return Err(CliError::runtime(format!(
                "{field}: vertex {vertex} is out of range (V = {n_vertices})"
            )));
        }
        if let Some((_, first)) = targets.get(&vertex) {
            return Err(CliError::runtime(format!(
                "{field}: vertex {vertex} is already constrained by {first}"
            )));
        }
        targets.insert(vertex, (target, field));
        Ok(())
    };
    for (h, handle) in spec.handles.iter().enumerate() {
        add(
            handle.vertex,
            handle.target,
            format!("{at}.handles[{h}].vertex"),
        )?;
    }
    for (m, mv) in spec.moves.iter().enumerate() {
        let rotation = match &mv.rotate {
            Some(r) => Some(rotation_matrix(r).ok_or_else(|| {
                CliError::runtime(format!(
                    "{at}.moves[{m}].rotate.axis: the axis must be a non-zero vector"
                ))
            })?),
            None => None,
        };
        for (j, &vertex) in mv.vertices.iter().enumerate() {
            let field = format!("{at}.moves[{m}].vertices[{j}]");
            let Some(&p) = rest.get(vertex as usize) else {
                return Err(CliError::runtime(format!(
                    "{field}: vertex {vertex} is out of range (V = {n_vertices})"
                )));
            };
            let rotated = match (&rotation, &mv.rotate) {
                (Some(r), Some(spec)) => rotate_about(r, spec.pivot, p),
                _ => p,
            };
            let target = [0, 1, 2].map(|d| rotated[d] + mv.translate[d]);
            add(vertex, target, field)?;
        }
    }
    for (f, &vertex) in spec.fixed.iter().enumerate() {
        let target = rest.get(vertex as usize).copied().unwrap_or_default();
        add(vertex, target, format!("{at}.fixed[{f}]"))?;
    }
    Ok(targets.into_iter().map(|(v, (t, _))| (v, t)).collect())
}

/// A key frame given as a whole OBJ frame.
fn whole_frame(frame: usize, path: &Path, seq: &MeshSequence, at: &str) -> CliResult<KeyFrame> {
    let mesh =
        meshseq::io::read_obj(path).map_err(|e| CliError::from(e).context(format!("{at}.obj")))?;
    if mesh.positions.len() != seq.n_vertices() {
        return Err(CliError::runtime(format!(
            "{at}.obj: {} has {} vertices, the sequence has {}",
            path.display(),
            mesh.positions.len(),
            seq.n_vertices()
        )));
    }
    if mesh.triangles != seq.connectivity().triangles() {
        return Err(CliError::runtime(format!(
            "{at}.obj: {} has other faces than the sequence",
            path.display()
        )));
    }
    Ok(KeyFrame::Frame {
        frame,
        positions: mesh.positions,
    })
}

/// Rotation matrix (rows) of a right-handed rotation, by Rodrigues' formula;
/// `None` for a zero or non-finite axis.
fn rotation_matrix(r: &RotateSpec) -> Option<[[f64; 3]; 3]> {
    let len = meshseq::geometry::norm(r.axis);
    if !(len.is_finite() && len > 0.0 && r.degrees.is_finite()) {
        return None;
    }
    let [x, y, z] = r.axis.map(|c| c / len);
    let (s, c) = r.degrees.to_radians().sin_cos();
    let t = 1.0 - c;
    Some([
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ])
}

fn rotate_about(r: &[[f64; 3]; 3], pivot: Vec3, p: Vec3) -> Vec3 {
    let d = [0, 1, 2].map(|i| p[i] - pivot[i]);
    [0, 1, 2].map(|i| pivot[i] + r[i][0] * d[0] + r[i][1] * d[1] + r[i][2] * d[2])
}

#[cfg(test)]
mod tests {
    use super::*;

    const EXAMPLE: &str = r#"{ "beta": 1.0, "window": [6, 18], "roi": null,
       "key_frames": [
         { "frame": 12,
           "handles": [ { "vertex": 4711, "target": [0.1, 1.2, 0.3] } ],
           "moves":   [ { "vertices": [10, 11, 12], "translate": [0.0, 0.2, 0.0],
                          "rotate": { "axis": [0, 0, 1], "degrees": 30, "pivot": [0, 1, 0] } } ],
           "fixed":   [ 1, 2, 3 ] } ] }"#;

    #[test]
    fn the_documented_example_parses() {
        let f = parse(EXAMPLE, "e.json").unwrap();
        assert_eq!(f.window, Some([6, 18]));
        assert_eq!(f.roi, None);
        let kf = &f.key_frames[0];
        assert_eq!(kf.handles[0].vertex, 4711);
        assert_eq!(kf.moves[0].rotate.as_ref().unwrap().degrees, 30.0);
        assert_eq!(kf.fixed, vec![1, 2, 3]);
    }

    #[test]
    fn errors_name_the_field_and_line() {
        let bad = EXAMPLE.replace("[0.1, 1.2, 0.3]", "[0.1, 1.2]");
        let e = parse(&bad, "e.json").unwrap_err().to_string();
        assert!(
            e.starts_with("e.json: key_frames[0].handles[0].target: "),
            "{e}"
        );
        assert!(e.contains("line 4"), "{e}");
        let typo = EXAMPLE.replace("\"fixed\"", "\"fixd\"");
        let e = parse(&typo, "e.json").unwrap_err().to_string();
        assert!(e.contains("key_frames[0]") && e.contains("fixd"), "{e}");
        let e = parse("{ \"key_frames\": [] } x", "e.json")
            .unwrap_err()
            .to_string();
        assert!(e.contains("trailing"), "{e}");
    }

    #[test]
    fn the_method_is_arap_sr_arap_or_an_error_naming_the_field() {
        let method = |extra: &str| {
            let text = EXAMPLE.replace(
                "\"fixed\":   [ 1, 2, 3 ]",
                &format!("\"fixed\": [1]{extra}"),
            );
            let f = parse(&text, "e.json")?;
            key_frame_method(&f.key_frames[0], "key_frames[0]")
        };
        assert_eq!(method("").unwrap(), KeyFrameMethod::Arap);
        assert_eq!(
            method(", \"method\": \"arap\"").unwrap(),
            KeyFrameMethod::Arap
        );
        assert_eq!(
            method(", \"method\": \"sr_arap\"").unwrap(),
            KeyFrameMethod::SrArap {
                alpha: DEFAULT_SR_ALPHA
            }
        );
        assert_eq!(
            method(", \"method\": \"sr_arap\", \"sr_alpha\": 0.5").unwrap(),
            KeyFrameMethod::SrArap { alpha: 0.5 }
        );
        let e = method(", \"method\": \"sr_arap\", \"sr_alpha\": -1")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("key_frames[0].sr_alpha: "), "{e}");
        let e = method(", \"sr_alpha\": 0.5").unwrap_err().to_string();
        assert!(
            e.contains("key_frames[0].sr_alpha") && e.contains("sr_arap"),
            "{e}"
        );
        let e = method(", \"method\": \"srarap\"").unwrap_err().to_string();
        assert!(e.contains("key_frames[0].method"), "{e}");
    }

    #[test]
    fn rotation_turns_x_into_y_about_z() {
        let r = rotation_matrix(&RotateSpec {
            axis: [0.0, 0.0, 2.0],
            degrees: 90.0,
            pivot: [0.0; 3],
        })
        .unwrap();
        let p = rotate_about(&r, [1.0, 1.0, 0.0], [2.0, 1.0, 5.0]);
        assert!(
            (p[0] - 1.0).abs() < 1e-15 && (p[1] - 2.0).abs() < 1e-15 && p[2] == 5.0,
            "{p:?}"
        );
        assert!(
            rotation_matrix(&RotateSpec {
                axis: [0.0; 3],
                degrees: 1.0,
                pivot: [0.0; 3]
            })
            .is_none()
        );
    }
}
