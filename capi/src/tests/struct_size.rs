//! One `struct_size` rule for every growing struct (`C_API.md`): a size is
//! valid when it ends on a field boundary of a released layout, up to the
//! library's own; option fields beyond it keep their defaults, output fields
//! beyond it are not written; any other size is INVALID_ARGUMENT naming the
//! struct, and nothing changes.

use std::mem::{offset_of, size_of};
use std::ptr;

use crate::arap::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;

use super::support::{last_message, sequence_handle};

/// A bending bar (V = 32, K = 4) as a handle, and its positions.
fn small_bar() -> (*mut meshseq_sequence, Vec<f64>) {
    let bar = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let seq = bar.bending_sequence(4, 0.4).unwrap();
    (
        sequence_handle(&seq),
        seq.positions().as_flattened().to_vec(),
    )
}

fn laplacian_defaults() -> meshseq_laplacian_options {
    let mut o = std::mem::MaybeUninit::<meshseq_laplacian_options>::uninit();
    assert_eq!(
        meshseq_laplacian_options_default(o.as_mut_ptr()),
        MESHSEQ_OK
    );
    // SAFETY: initialised by meshseq_laplacian_options_default.
    unsafe { o.assume_init() }
}

#[test]
fn an_options_size_inside_a_field_is_refused_naming_the_struct() {
    let (seq, _) = small_bar();
    let mut o = laplacian_defaults();
    o.beta = -5.0;
    // 12 ends in the middle of `beta` (bytes 8..16): refused, not "beta dropped".
    for size in [12, 9, 15, 1] {
        o.struct_size = size;
        let mut lap = ptr::null_mut();
        let s = meshseq_laplacian_new(seq, &o, &mut lap);
        assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT, "size {size}");
        assert!(lap.is_null());
        let m = last_message();
        assert!(
            m.contains("meshseq_laplacian_options") && m.contains(&format!("is {size}")),
            "{m}"
        );
    }
    // 16 ends after `beta`: the caller's beta is read, and validated.
    o.struct_size = offset_of!(meshseq_laplacian_options, beta) + size_of::<f64>();
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, &o, &mut lap),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("beta"), "{}", last_message());
    // 8 (struct_size alone): every field takes its default, beta = 1 included.
    o.struct_size = size_of::<usize>();
    assert_eq!(meshseq_laplacian_new(seq, &o, &mut lap), MESHSEQ_OK);
    meshseq_laplacian_free(lap);
    // Larger than the library's struct: refused.
    o.struct_size = size_of::<meshseq_laplacian_options>() + 8;
    assert_eq!(
        meshseq_laplacian_new(seq, &o, &mut lap),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    meshseq_sequence_free(seq);
}

#[test]
fn every_field_boundary_of_the_options_is_accepted() {
    let (seq, _) = small_bar();
    let o = laplacian_defaults();
    let boundaries = [
        offset_of!(meshseq_laplacian_options, beta),
        offset_of!(meshseq_laplacian_options, spatial_dual),
        offset_of!(meshseq_laplacian_options, quadrature),
        offset_of!(meshseq_laplacian_options, quadrature_tolerance),
        offset_of!(meshseq_laplacian_options, quadrature_nodes),
        offset_of!(meshseq_laplacian_options, degenerate_policy),
        offset_of!(meshseq_laplacian_options, weighting),
        // The end of `weighting`, before the padding that precedes `gaussian_sigma`.
        offset_of!(meshseq_laplacian_options, weighting) + size_of::<u32>(),
        offset_of!(meshseq_laplacian_options, gaussian_sigma),
        offset_of!(meshseq_laplacian_options, gaussian_radius),
        offset_of!(meshseq_laplacian_options, gaussian_radius) + size_of::<u32>(),
        size_of::<meshseq_laplacian_options>(),
    ];
    for size in boundaries {
        let mut lap = ptr::null_mut();
        let opts = meshseq_laplacian_options {
            struct_size: size,
            ..o
        };
        let s = meshseq_laplacian_new(seq, &opts, &mut lap);
        assert_eq!(s, MESHSEQ_OK, "size {size}: {}", last_message());
        meshseq_laplacian_free(lap);
    }
    meshseq_sequence_free(seq);
}

/// A stats struct whose every byte after `struct_size` is a sentinel.
fn sentinel_stats(size: usize) -> meshseq_arap_stats {
    let mut s = meshseq_arap_stats::default();
    // SAFETY: meshseq_arap_stats is plain old data (integers and doubles).
    let bytes = unsafe {
        std::slice::from_raw_parts_mut((&raw mut s).cast::<u8>(), size_of::<meshseq_arap_stats>())
    };
    bytes.fill(0xAB);
    s.struct_size = size;
    s
}

fn raw_bytes(s: &meshseq_arap_stats) -> Vec<u8> {
    // SAFETY: reading the bytes of a live, initialised struct.
    unsafe {
        std::slice::from_raw_parts(
            (s as *const meshseq_arap_stats).cast::<u8>(),
            size_of::<meshseq_arap_stats>(),
        )
    }
    .to_vec()
}

fn edit_session(seq: *mut meshseq_sequence) -> *mut meshseq_arap {
    let mut session = ptr::null_mut();
    assert_eq!(meshseq_arap_new(seq, ptr::null(), &mut session), MESHSEQ_OK);
    let top = [31u32]; // the top cap's centre (V = 6*5 + 2)
    let target = [0.05, 1.0, 0.0];
    assert_eq!(
        meshseq_arap_add_key_frame_handles(session, 2, top.as_ptr(), target.as_ptr(), 1),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    session
}

#[test]
fn a_shorter_stats_struct_gets_only_its_own_fields() {
    let (seq, _) = small_bar();
    let session = edit_session(seq);
    let mut full = sentinel_stats(size_of::<meshseq_arap_stats>());
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut full),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    assert!(full.iterations >= 1 && full.energy.is_finite());
    // An older layout that ends after `converged` (then padding): only
    // iterations and converged are written.
    let short_size = offset_of!(meshseq_arap_stats, converged) + size_of::<u32>();
    let mut short = sentinel_stats(short_size);
    assert_eq!(meshseq_arap_reset(session), MESHSEQ_OK);
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut short),
        MESHSEQ_OK
    );
    assert_eq!(short.struct_size, short_size, "the caller's size is kept");
    assert_eq!(
        (short.iterations, short.converged),
        (full.iterations, full.converged)
    );
    let bytes = raw_bytes(&short);
    assert!(
        bytes[short_size..].iter().all(|&b| b == 0xAB),
        "bytes past the caller's struct_size were written"
    );
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}

#[test]
fn a_stats_size_inside_a_field_is_refused_and_nothing_runs() {
    let (seq, rest) = small_bar();
    let session = edit_session(seq);
    for size in [3, 12, offset_of!(meshseq_arap_stats, energy) + 4] {
        let mut stats = sentinel_stats(size);
        let before = raw_bytes(&stats);
        let s = meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats);
        assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT, "size {size}");
        assert!(
            last_message().contains("meshseq_arap_stats"),
            "{}",
            last_message()
        );
        assert_eq!(raw_bytes(&stats), before, "stats changed on failure");
    }
    // Nothing ran: the session still holds the rest sequence.
    let mut out = vec![0.0; rest.len()];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    assert_eq!(out, rest);
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}
