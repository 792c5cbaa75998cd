//! The C ABI's contract as seen from a caller: statuses, messages, NULLs,
//! untouched outputs, and the panic boundary (through the exported functions).

use std::ffi::CStr;
use std::ptr;

use crate::sequence::*;
use crate::status::*;
use crate::*;

fn last_message() -> String {
    // SAFETY: meshseq_last_error_message never returns NULL and the string is
    // valid until the next failing call on this thread.
    unsafe { CStr::from_ptr(meshseq_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

/// A tetrahedron over two frames (the second scaled by 2).
fn tetra() -> (Vec<u32>, Vec<f64>) {
    let tris = vec![0, 1, 2, 0, 3, 1, 1, 3, 2, 0, 2, 3];
    let p0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let pos: Vec<f64> = p0
        .iter()
        .copied()
        .chain(p0.iter().map(|x| 2.0 * x))
        .collect();
    (tris, pos)
}

fn new_tetra(pos: &[f64]) -> (meshseq_status, *mut meshseq_sequence) {
    let (tris, _) = tetra();
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    (s, out)
}

#[test]
fn valid_sequence_round_trips() {
    let (_, pos) = tetra();
    let (s, seq) = new_tetra(&pos);
    assert_eq!(s, MESHSEQ_OK);
    let (mut v, mut f, mut k, mut e) = (0, 0, 0, 0);
    assert_eq!(
        meshseq_sequence_counts(seq, &mut v, &mut f, &mut k, &mut e),
        MESHSEQ_OK
    );
    assert_eq!((v, f, k, e), (4, 4, 2, 6));
    let mut frame = [0.0; 12];
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, 1, frame.as_mut_ptr(), 12),
        MESHSEQ_OK
    );
    assert_eq!(&frame[..], &pos[12..]);
    let mut edges = [0u32; 12];
    assert_eq!(
        meshseq_sequence_edges(seq, edges.as_mut_ptr(), 12),
        MESHSEQ_OK
    );
    assert_eq!(edges, [0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3]);
    let (mut lo, mut hi) = ([9.0; 3], [9.0; 3]);
    assert_eq!(
        meshseq_sequence_bounding_box(seq, lo.as_mut_ptr(), hi.as_mut_ptr()),
        MESHSEQ_OK
    );
    assert_eq!((lo, hi), ([0.0; 3], [2.0; 3]));
    let mut times = [7.0; 2];
    assert_eq!(
        meshseq_sequence_times(seq, times.as_mut_ptr(), 2),
        MESHSEQ_OK
    );
    assert_eq!(times, [0.0, 1.0]);
    meshseq_sequence_free(seq);
}

#[test]
fn errors_leave_outputs_untouched_and_name_the_culprit() {
    let (_, mut pos) = tetra();
    pos[3 * 6 + 1] = f64::NAN; // frame 1, vertex 2, y
    let sentinel = std::ptr::dangling_mut::<meshseq_sequence>();
    let (tris, _) = tetra();
    let mut out = sentinel;
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_NON_FINITE_POSITION);
    assert_eq!(out, sentinel);
    assert_eq!(last_message(), "frame 1 vertex 2 has a NaN coordinate (y)");

    let (_, pos) = tetra();
    let (s, seq) = new_tetra(&pos);
    assert_eq!(s, MESHSEQ_OK);
    let mut small = [-1.0; 11];
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, 0, small.as_mut_ptr(), 11),
        MESHSEQ_ERR_BUFFER_TOO_SMALL
    );
    assert!(small.iter().all(|&x| x == -1.0));
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, 2, small.as_mut_ptr(), 11),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert_eq!(last_message(), "frame 2 is out of range (K=2)");
    meshseq_sequence_free(seq);
}

#[test]
fn null_arguments_are_refused() {
    let (tris, pos) = tetra();
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        ptr::null(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_NULL_ARGUMENT);
    assert!(last_message().contains("`triangles`"));
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_ERR_NULL_ARGUMENT);
    assert_eq!(
        meshseq_sequence_counts(
            ptr::null(),
            ptr::null_mut(),
            ptr::null_mut(),
            ptr::null_mut(),
            ptr::null_mut()
        ),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    assert_eq!(
        meshseq_sequence_options_default(ptr::null_mut()),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    meshseq_sequence_free(ptr::null_mut());
}

#[test]
fn options_struct_size_is_checked() {
    let (tris, pos) = tetra();
    let mut opts = meshseq_sequence_options {
        struct_size: 0,
        degenerate_policy: 0,
    };
    assert_eq!(meshseq_sequence_options_default(&mut opts), MESHSEQ_OK);
    assert_eq!(
        opts.struct_size,
        std::mem::size_of::<meshseq_sequence_options>()
    );
    let mut out = ptr::null_mut();
    opts.struct_size = 1000;
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        &opts,
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(
        last_message().contains("struct_size is 1000"),
        "{}",
        last_message()
    );
    // An older, shorter struct keeps the defaults of the missing fields.
    opts.struct_size = std::mem::size_of::<usize>();
    opts.degenerate_policy = 77;
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        &opts,
        &mut out,
    );
    assert_eq!(s, MESHSEQ_OK);
    meshseq_sequence_free(out);
    opts.struct_size = std::mem::size_of::<meshseq_sequence_options>();
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        &opts,
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(last_message().contains("degenerate_policy is 77"));
}

#[test]
fn a_panic_comes_back_as_a_status_and_poisons_the_handle() {
    let (tris, pos) = tetra();
    let mut out = ptr::null_mut();
    inject_panic(Some("meshseq_sequence_new_f64"));
    let s = meshseq_sequence_new_f64(
        4,
        4,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_INTERNAL);
    assert!(out.is_null());
    assert!(last_message().contains("internal error in meshseq_sequence_new_f64"));

    let (s, seq) = new_tetra(&pos);
    assert_eq!(s, MESHSEQ_OK);
    let mut v = 0;
    inject_panic(Some("meshseq_sequence_counts"));
    let null = ptr::null_mut();
    assert_eq!(
        meshseq_sequence_counts(seq, &mut v, null, null, null),
        MESHSEQ_ERR_INTERNAL
    );
    assert_eq!(v, 0);
    assert_eq!(
        meshseq_sequence_counts(seq, &mut v, null, null, null),
        MESHSEQ_ERR_POISONED
    );
    assert!(last_message().contains("poisoned"));
    // Other handles are unaffected.
    let (s, other) = new_tetra(&pos);
    assert_eq!(s, MESHSEQ_OK);
    assert_eq!(
        meshseq_sequence_counts(other, &mut v, null, null, null),
        MESHSEQ_OK
    );
    assert_eq!(v, 4);
    meshseq_sequence_free(seq);
    meshseq_sequence_free(other);
}

#[test]
fn last_error_copy_queries_then_copies() {
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        4,
        4,
        1,
        [0u32; 12].as_ptr(),
        [0.0; 12].as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_TOO_FEW_FRAMES);
    let mut needed = 0;
    assert_eq!(
        meshseq_last_error_copy(ptr::null_mut(), 0, &mut needed),
        MESHSEQ_ERR_BUFFER_TOO_SMALL
    );
    let expected = "K=1: at least 2 frames are needed";
    assert_eq!(needed, expected.len() + 1);
    let mut buf = vec![0 as std::ffi::c_char; needed];
    assert_eq!(
        meshseq_last_error_copy(buf.as_mut_ptr(), needed, &mut needed),
        MESHSEQ_OK
    );
    // SAFETY: the buffer was filled with a NUL-terminated string.
    assert_eq!(
        unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap(),
        expected
    );
}

#[test]
fn versions_and_status_strings() {
    // SAFETY: static NUL-terminated strings.
    let v = unsafe { CStr::from_ptr(meshseq_version()) }
        .to_str()
        .unwrap();
    assert_eq!(v, env!("CARGO_PKG_VERSION"));
    assert_eq!(meshseq_abi_version(), MESHSEQ_ABI_VERSION);
    let s = unsafe { CStr::from_ptr(meshseq_status_str(MESHSEQ_ERR_NON_MANIFOLD_EDGE)) };
    assert_eq!(s.to_str().unwrap(), "non-manifold edge");
    let s = unsafe { CStr::from_ptr(meshseq_status_str(-42)) };
    assert_eq!(s.to_str().unwrap(), "unknown status code");
}

#[test]
fn thread_count_can_be_set() {
    assert_eq!(meshseq_set_num_threads(1), MESHSEQ_OK);
    let mut n = 0;
    assert_eq!(meshseq_get_num_threads(&mut n), MESHSEQ_OK);
    assert_eq!(n, 1);
    assert_eq!(meshseq_set_num_threads(0), MESHSEQ_OK);
}
