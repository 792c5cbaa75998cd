//! `meshseq info SEQ_DIR|--rest REST.obj --cache FILE`: counts, validation, bounding box, motion.

use meshseq::{DegeneratePolicy, MeshSequence, SequenceOptions};

use super::fmt_point;
use crate::cli::InfoArgs;
use crate::error::{CliError, CliResult};
use crate::motion::displacement;
use crate::sequence_io;

pub fn run(args: &InfoArgs) -> CliResult<()> {
    // Degenerate triangles are accepted while loading so that the counts and
    // the motion can still be shown; they are reported as the validation result.
    let (seq, source) = sequence_io::load_input(&args.input, DegeneratePolicy::Skip)?;
    let conn = seq.connectivity();
    let (k, v) = (seq.n_frames(), seq.n_vertices());
    say!("sequence      {}", source.path().display());
    match &source {
        sequence_io::Source::Folder(dir) => {
            let files = meshseq::io::frame_files(dir)?;
            let name = |i: usize| {
                files[i]
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default()
            };
            say!("files         {} .. {}", name(0), name(files.len() - 1));
        }
        sequence_io::Source::Cache { rest, format, .. } => {
            say!("cache         {format:?}, faces from {}", rest.display());
        }
    }
    say!("vertices      V = {v}");
    say!("triangles     F = {}", conn.n_triangles());
    say!("edges         E = {}", conn.n_edges());
    say!("boundary      {} edges", conn.n_boundary_edges());
    say!(
        "frames        K = {k} (times {} .. {})",
        seq.times()[0],
        seq.times()[k - 1]
    );
    let validation = strict_validation(&seq);
    match &validation {
        Ok(()) => say!("validation    OK"),
        Err(e) => say!("validation    error: {e}"),
    }
    let (lo, hi) = seq.bounding_box();
    say!("bounding box  {} .. {}", fmt_point(lo), fmt_point(hi));
    say!("diagonal      {:.6}", seq.bounding_box_diagonal());
    say!("motion        vertex displacement to the next frame");
    say!("  frames        mean          max   at vertex");
    for f in 0..k - 1 {
        let d = displacement(seq.frame(f), seq.frame(f + 1));
        say!(
            "  {:>3} -> {:<3} {:>12.6e} {:>12.6e}   {}",
            f,
            f + 1,
            d.mean,
            d.max,
            d.argmax
        );
    }
    validation.map_err(|e| {
        CliError::runtime(format!(
            "{}: not a valid sequence: {e}",
            source.path().display()
        ))
    })
}

/// The sequence validated under the default (failing) policy: the library's
/// message for the first degenerate triangle, if any.
fn strict_validation(seq: &MeshSequence) -> Result<(), String> {
    if seq.degeneracies().is_empty() {
        return Ok(());
    }
    MeshSequence::with_connectivity(
        seq.connectivity().clone(),
        seq.n_frames(),
        seq.positions().to_vec(),
        Some(seq.times().to_vec()),
        SequenceOptions::default(),
    )
    .map(|_| ())
    .map_err(|e| {
        let d = seq.degeneracies();
        format!(
            "{} (zero-area: {} triangle-frame pairs, collapsing: {} triangle-interval pairs)",
            e.message(),
            d.zero_area.len(),
            d.collapsing.len()
        )
    })
}
