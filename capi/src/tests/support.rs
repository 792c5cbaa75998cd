//! Shared helpers of the C ABI tests: the thread's last error message and a
//! sequence handle made from a Rust-side sequence.
#![allow(dead_code)]

use std::ffi::CStr;
use std::ptr;

use crate::sequence::{meshseq_sequence, meshseq_sequence_new_f64};
use crate::status::MESHSEQ_OK;
use meshseq::MeshSequence;

/// The message of this thread's last failing call.
pub fn last_message() -> String {
    // SAFETY: never NULL, valid until the next failing call on this thread.
    unsafe { CStr::from_ptr(crate::meshseq_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// A `meshseq_sequence` holding a copy of `seq` (the caller frees it).
pub fn sequence_handle(seq: &MeshSequence) -> *mut meshseq_sequence {
    let tris: Vec<u32> = seq.connectivity().triangles().as_flattened().to_vec();
    let pos: Vec<f64> = seq.positions().as_flattened().to_vec();
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        seq.n_vertices(),
        seq.n_triangles(),
        seq.n_frames(),
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_OK);
    out
}
