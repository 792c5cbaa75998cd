//! Shared helpers for integration tests: locating `../shared/data`.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use meshseq::{MeshSequence, SequenceOptions};

/// The shared sequences, by folder name.
pub const SEQUENCES: [&str; 3] = ["elastic-cow", "samba", "horse-gallop"];

/// The folder with the shared mesh sequences: `$MESHSEQ_DATA_DIR`, else
/// `../shared/data` beside the repository. `None` (with a message on stderr)
/// when it is missing outside CI; a panic when it is missing under `CI=true`,
/// so CI can never pass by skipping.
pub fn data_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    if dir.join("elastic-cow").is_dir() {
        return Some(dir);
    }
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("CI=true but the shared data is missing at {}", dir.display());
    }
    eprintln!("skipping: shared data not found at {} (set MESHSEQ_DATA_DIR)", dir.display());
    None
}

/// Loads one shared sequence by folder name, or `None` when the data is absent.
pub fn load(name: &str) -> Option<Arc<MeshSequence>> {
    let dir = data_dir()?.join(name);
    let seq = meshseq::io::read_obj_sequence(&dir, None, SequenceOptions::default())
        .unwrap_or_else(|e| panic!("loading {}: {e}", dir.display()));
    Some(Arc::new(seq))
}

/// The first `k` frames of a shared sequence (for tests that need small inputs).
pub fn load_frames(name: &str, k: usize) -> Option<Arc<MeshSequence>> {
    let full = load(name)?;
    let v = full.n_vertices();
    let positions = full.positions()[..k * v].to_vec();
    let times = full.times()[..k].to_vec();
    let seq = MeshSequence::with_connectivity(
        full.connectivity().clone(),
        k,
        positions,
        Some(times),
        SequenceOptions::default(),
    )
    .expect("prefix of a valid sequence");
    Some(Arc::new(seq))
}
