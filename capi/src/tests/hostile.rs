//! What a hostile caller found (finite input that hung, OK for what the
//! header calls invalid, non-finite results reported as OK): each case gives
//! a named status or a finite result, promptly, and changes nothing on
//! failure.

use std::ptr;
use std::time::{Duration, Instant};

use crate::arap::*;
use crate::sequence::*;
use crate::status::*;

use super::busy::{grid_3x3, grid_3x3_scaled, grid_session};
use super::support::last_message;

fn new_stats() -> meshseq_arap_stats {
    meshseq_arap_stats {
        struct_size: std::mem::size_of::<meshseq_arap_stats>(),
        ..Default::default()
    }
}

/// Static ARAP of frame 1 of the grid (ROI: all vertices, or `roi`).
fn static_edit(
    seq: *const meshseq_sequence,
    roi: Option<&[u32]>,
    handles: &[u32],
    target: &[f64],
    out: &mut [f64],
    stats: &mut meshseq_arap_stats,
) -> meshseq_status {
    meshseq_arap_static_deform_f64(
        seq,
        1,
        roi.map_or(ptr::null(), <[u32]>::as_ptr),
        roi.map_or(0, <[u32]>::len),
        handles.as_ptr(),
        target.as_ptr(),
        handles.len(),
        ptr::null(),
        out.as_mut_ptr(),
        out.len(),
        stats,
    )
}

#[test]
fn huge_targets_give_a_finite_result_or_a_named_error_promptly() {
    let seq = grid_3x3();
    // ROI {1, 4, 7}: its other vertices stay, so the edges to vertex 4
    // stretch to the target's size and the energy grows as its square. (With
    // all vertices free the grid would just translate: a finite result.)
    let roi: &[u32] = &[1, 4, 7];
    for z in [1e80, 1e100, 1e120, 1e160, 1e170, 1e200, 1e300] {
        let mut out = vec![7.0; 27];
        let mut stats = new_stats();
        let start = Instant::now();
        let s = static_edit(seq, Some(roi), &[4], &[1.0, 1.0, z], &mut out, &mut stats);
        let took = start.elapsed();
        assert!(took < Duration::from_secs(5), "target {z}: {took:?}");
        match s {
            MESHSEQ_OK => {
                assert!(out.iter().all(|x| x.is_finite()), "target {z}");
                assert!(stats.energy.is_finite() && stats.constraint_residual.is_finite());
                // The handle went (nearly) where it was asked.
                assert!(
                    (out[4 * 3 + 2] / z - 1.0).abs() < 1e-3,
                    "target {z}: {}",
                    out[14]
                );
            }
            MESHSEQ_ERR_NON_FINITE_RESULT => {
                let m = last_message();
                assert!(m.contains("not finite") && m.contains("static ARAP"), "{m}");
                assert!(out.iter().all(|&x| x == 7.0), "target {z}: output written");
            }
            other => panic!("target {z}: status {other}: {}", last_message()),
        }
        // Squared lengths of 1e170 overflow: that must not come back as OK.
        if z >= 1e170 {
            assert_eq!(s, MESHSEQ_ERR_NON_FINITE_RESULT, "target {z}");
        }
        // All vertices free: a rigid translation, finite at any size.
        let mut stats = new_stats();
        let s = static_edit(seq, None, &[4], &[1.0, 1.0, z], &mut out, &mut stats);
        assert_eq!(s, MESHSEQ_OK, "target {z}: {}", last_message());
        assert!(
            (out[4 * 3 + 2] / z - 1.0).abs() < 1e-3,
            "target {z}: {}",
            out[14]
        );
    }
    // The same through a session: the key frame's static edit overflows, the
    // result stays the rest sequence.
    let session = grid_session(seq);
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, roi.as_ptr(), 3),
        MESHSEQ_OK
    );
    let target = [1.0, 1.0, 1e200];
    assert_eq!(
        meshseq_arap_add_key_frame_handles(session, 1, [4u32].as_ptr(), target.as_ptr(), 1),
        MESHSEQ_OK
    );
    let mut stats = new_stats();
    stats.iterations = 99;
    let s = meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats);
    assert_eq!(s, MESHSEQ_ERR_NON_FINITE_RESULT, "{}", last_message());
    assert_eq!(stats.iterations, 99, "stats written on failure");
    let mut rest = vec![0.0; 54];
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, 0, rest.as_mut_ptr(), 27),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, 1, rest[27..].as_mut_ptr(), 27),
        MESHSEQ_OK
    );
    let mut now = vec![0.0; 54];
    assert_eq!(
        meshseq_arap_positions_f64(session, now.as_mut_ptr(), 54),
        MESHSEQ_OK
    );
    assert_eq!(now, rest);
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}

fn positions(session: *const meshseq_arap) -> Vec<f64> {
    let mut out = vec![0.0; 54];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), 54),
        MESHSEQ_OK
    );
    out
}

#[test]
fn what_the_header_calls_invalid_is_refused_and_changes_nothing() {
    let seq = grid_3x3();
    let session = grid_session(seq);
    // n_handles = 0.
    let t = [0.0; 6];
    let s = meshseq_arap_add_key_frame_handles(session, 0, [4u32].as_ptr(), t.as_ptr(), 0);
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(last_message().contains("no handles"), "{}", last_message());
    // The same vertex twice, with different targets, then with the same.
    for second in [[1.0, 1.0, 0.9], [1.0, 1.0, 0.6]] {
        let targets = [1.0, 1.0, 0.6, second[0], second[1], second[2]];
        let s =
            meshseq_arap_add_key_frame_handles(session, 1, [4u32, 4].as_ptr(), targets.as_ptr(), 2);
        assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
        let m = last_message();
        assert!(
            m.contains("vertex 4 is given twice") && m.contains("handles 0 and 1"),
            "{m}"
        );
    }
    // Out of range and non-finite are told apart.
    let s = meshseq_arap_add_key_frame_handles(session, 1, [9u32].as_ptr(), t.as_ptr(), 1);
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(
        last_message().contains("out of range (V = 9)"),
        "{}",
        last_message()
    );
    let nan = [0.0, f64::NAN, 0.0];
    let s = meshseq_arap_add_key_frame_handles(session, 1, [3u32].as_ptr(), nan.as_ptr(), 1);
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(
        last_message().contains("coordinate 1 is not finite"),
        "{}",
        last_message()
    );
    // Nothing changed: the session still holds the key frame of grid_session
    // and deforms exactly like a fresh one.
    let fresh = grid_session(seq);
    for h in [session, fresh] {
        assert_eq!(
            meshseq_arap_deform(h, None, ptr::null_mut(), ptr::null_mut()),
            MESHSEQ_OK,
            "{}",
            last_message()
        );
    }
    assert_eq!(positions(session), positions(fresh));
    // No key frame at all: refused.
    assert_eq!(meshseq_arap_clear_key_frames(session), MESHSEQ_OK);
    let before = positions(session);
    let s = meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut());
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(
        last_message().contains("no key frame"),
        "{}",
        last_message()
    );
    assert_eq!(positions(session), before);
    // A static edit without handles: refused, with or without a ROI.
    let mut out = vec![7.0; 27];
    let mut stats = new_stats();
    assert_eq!(
        static_edit(seq, None, &[], &[], &mut out, &mut stats),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("no handles"), "{}", last_message());
    let roi = [1u32, 4, 7];
    let s = meshseq_arap_static_deform_f64(
        seq,
        1,
        roi.as_ptr(),
        3,
        ptr::null(),
        ptr::null(),
        0,
        ptr::null(),
        out.as_mut_ptr(),
        out.len(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT, "{}", last_message());
    assert!(out.iter().all(|&x| x == 7.0));
    meshseq_arap_free(fresh);
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}

#[test]
fn models_scaled_by_1e100_or_1e_minus_100_get_an_operator() {
    use crate::laplacian::*;
    let mass = |s: f64, beta: f64| {
        let seq = grid_3x3_scaled(s);
        let opts = meshseq_laplacian_options {
            beta,
            ..Default::default()
        };
        let mut lap = ptr::null_mut();
        let status = meshseq_laplacian_new(seq, &opts, &mut lap);
        assert_eq!(
            status,
            MESHSEQ_OK,
            "scale {s:e}, beta {beta:e}: {}",
            last_message()
        );
        let mut m = vec![f64::NAN; 18];
        assert_eq!(
            meshseq_laplacian_mass(lap, m.as_mut_ptr(), m.len()),
            MESHSEQ_OK
        );
        meshseq_laplacian_free(lap);
        meshseq_sequence_free(seq);
        m
    };
    let unit = mass(1.0, 1.0);
    for s in [1e-100, 1e100] {
        // beta scaled with the lengths: the same space-time shape, the mass a
        // volume (s^3 times the unit grid's).
        for (a, b) in mass(s, s * s).iter().zip(&unit) {
            assert!(
                (a / (s * s * s) - b).abs() <= 1e-12 * b,
                "{s:e}: mass {a:e} vs {b:e}"
            );
        }
        // beta 1: finite and positive.
        assert!(
            mass(s, 1.0).iter().all(|m| m.is_finite() && *m > 0.0),
            "{s:e}, beta 1"
        );
    }
}
