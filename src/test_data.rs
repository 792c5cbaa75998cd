//! The shared real sequences for the library's unit tests: `$MESHSEQ_DATA_DIR`,
//! else `../shared/data` beside the repository. Missing data skips a test
//! with a message, except under `CI=true`, where it fails (CI never passes by
//! skipping). The integration tests have the same helper in `tests/common`.

use std::path::PathBuf;
use std::sync::Arc;

use crate::sequence::{MeshSequence, SequenceOptions};

/// The shared sequences, by folder name.
pub(crate) const SEQUENCES: [&str; 3] = ["elastic-cow", "samba", "horse-gallop"];

/// The data folder, or `None` (with a message) when it is missing outside CI.
pub(crate) fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    if dir.join("elastic-cow").is_dir() {
        return Some(dir);
    }
    assert!(
        !std::env::var("CI").is_ok_and(|v| v == "true"),
        "CI=true but the shared data is missing at {}",
        dir.display()
    );
    eprintln!("skipping: shared data not found at {}", dir.display());
    None
}

/// The first `k` frames of the shared sequence `name`.
pub(crate) fn load_frames(name: &str, k: usize) -> Option<Arc<MeshSequence>> {
    let dir = data_dir()?.join(name);
    let full = crate::io::read_obj_sequence(&dir, None, SequenceOptions::default())
        .unwrap_or_else(|e| panic!("loading {}: {e}", dir.display()));
    let v = full.n_vertices();
    let seq = MeshSequence::with_connectivity(
        full.connectivity().clone(),
        k,
        full.positions()[..k * v].to_vec(),
        Some(full.times()[..k].to_vec()),
        SequenceOptions::default(),
    )
    .expect("prefix of a valid sequence");
    Some(Arc::new(seq))
}
