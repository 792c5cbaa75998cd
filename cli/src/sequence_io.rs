//! Reading and writing OBJ sequences through the library, with messages a
//! user can act on.

use std::path::Path;
use std::sync::Arc;

use meshseq::geometry::Vec3;
use meshseq::{DegeneratePolicy, MeshSequence, SequenceOptions};

use crate::error::{CliError, CliResult};
use crate::output::StagedOutput;

/// Loads the OBJ frames of `dir` (validated with `policy`).
pub fn load(dir: &Path, policy: DegeneratePolicy) -> CliResult<Arc<MeshSequence>> {
    if !dir.exists() {
        return Err(CliError::runtime(format!(
            "{}: no such folder",
            dir.display()
        )));
    }
    if !dir.is_dir() {
        return Err(CliError::runtime(format!(
            "{}: not a folder (give the folder of OBJ frames)",
            dir.display()
        )));
    }
    let options = SequenceOptions { degenerate: policy };
    let seq = meshseq::io::read_obj_sequence(dir, None, options)?;
    Ok(Arc::new(seq))
}

/// File name of frame `k` of `n_frames`: `frame-NNN.obj` (wider when K > 1000).
pub fn frame_file_name(k: usize, n_frames: usize) -> String {
    let width = n_frames.saturating_sub(1).to_string().len().max(3);
    format!("frame-{k:0width$}.obj")
}

/// Stages `dir/frame-NNN.obj` for every frame of `positions` (`K x V`,
/// frame-major), with the faces of `seq`.
pub fn stage_frames(
    out: &mut StagedOutput,
    dir: &Path,
    seq: &MeshSequence,
    positions: &[Vec3],
) -> CliResult<()> {
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let triangles = seq.connectivity().triangles();
    for f in 0..k {
        let text = meshseq::io::obj_text(&positions[f * v..(f + 1) * v], triangles);
        out.write(&dir.join(frame_file_name(f, k)), text.as_bytes())?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_sort_in_frame_order() {
        assert_eq!(frame_file_name(7, 25), "frame-007.obj");
        assert_eq!(frame_file_name(1234, 2000), "frame-1234.obj");
        assert_eq!(frame_file_name(7, 2000), "frame-0007.obj");
    }
}
