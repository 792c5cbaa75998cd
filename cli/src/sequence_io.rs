//! Reading and writing sequences (OBJ folders, rest OBJ + point cache)
//! through the library, with messages a user can act on.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use meshseq::geometry::Vec3;
use meshseq::io::{CacheFormat, CacheTiming, PointCache};
use meshseq::{DegeneratePolicy, MeshSequence, SequenceOptions};

use crate::cli::SequenceArgs;
use crate::error::{CliError, CliResult};
use crate::output::StagedOutput;

/// Where a loaded sequence came from.
#[derive(Debug, Clone)]
pub enum Source {
    /// A folder of OBJ frames.
    Folder(PathBuf),
    /// A rest OBJ plus a point cache, with the cache's format and timing.
    Cache {
        rest: PathBuf,
        cache: PathBuf,
        format: CacheFormat,
        timing: CacheTiming,
    },
}

impl Source {
    /// The folder or the cache file, for messages and reports.
    pub fn path(&self) -> &Path {
        match self {
            Source::Folder(dir) => dir,
            Source::Cache { cache, .. } => cache,
        }
    }

    /// A short name: the folder's name or the cache's file stem.
    pub fn name(&self) -> String {
        let name = match self {
            Source::Folder(dir) => dir.file_name(),
            Source::Cache { cache, .. } => cache.file_stem(),
        };
        name.map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "sequence".into())
    }
}

/// Loads the sequence named by `args` (validated with `policy`).
pub fn load_input(
    args: &SequenceArgs,
    policy: DegeneratePolicy,
) -> CliResult<(Arc<MeshSequence>, Source)> {
    match (&args.seq_dir, &args.rest, &args.cache) {
        (Some(dir), None, None) => Ok((load(dir, policy)?, Source::Folder(dir.clone()))),
        (None, Some(rest), Some(cache)) => {
            for p in [rest, cache] {
                if !p.is_file() {
                    return Err(CliError::runtime(format!("{}: no such file", p.display())));
                }
            }
            let options = SequenceOptions { degenerate: policy };
            let (seq, format, timing) = meshseq::io::read_cache_sequence(rest, cache, options)?;
            let source = Source::Cache {
                rest: rest.clone(),
                cache: cache.clone(),
                format,
                timing,
            };
            Ok((Arc::new(seq), source))
        }
        _ => Err(CliError::usage(
            "give a folder of OBJ frames, or --rest REST.obj and --cache FILE.mdd|FILE.pc2",
        )),
    }
}

/// Stages `dir/STEM.mdd` or `dir/STEM.pc2`: `positions` (`K x V`,
/// frame-major) as a cache in `format` with `timing`; returns its file name.
fn stage_cache(
    out: &mut StagedOutput,
    dir: &Path,
    stem: &str,
    seq: &MeshSequence,
    positions: &[Vec3],
    format: CacheFormat,
    timing: &CacheTiming,
) -> CliResult<String> {
    let cache = PointCache::from_positions(seq.n_vertices(), positions, timing.clone())?;
    let name = format!("{stem}.{}", format.extension());
    out.write(&dir.join(&name), &cache.to_bytes(format)?)?;
    Ok(name)
}

/// Stages a result (`positions`, `K x V`) in the input's form: from a point
/// cache, `dir/STEM.mdd|pc2` in its format and timing, plus the OBJ frames
/// when `obj_frames`; from a folder, the OBJ frames. Returns the cache's
/// file name and whether the OBJ frames were staged.
pub fn stage_result(
    out: &mut StagedOutput,
    dir: &Path,
    stem: &str,
    seq: &MeshSequence,
    positions: &[Vec3],
    source: &Source,
    obj_frames: bool,
) -> CliResult<(Option<String>, bool)> {
    let cache_name = match source {
        Source::Cache { format, timing, .. } => Some(stage_cache(
            out, dir, stem, seq, positions, *format, timing,
        )?),
        Source::Folder(_) => None,
    };
    let obj_frames = cache_name.is_none() || obj_frames;
    if obj_frames {
        stage_frames(out, dir, seq, positions)?;
    }
    Ok((cache_name, obj_frames))
}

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
