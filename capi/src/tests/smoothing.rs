//! meshseq_smooth through the C ABI: the result equals the library's, held
//! frames stay, bad options and indices are named errors with `out` untouched.

use std::ffi::c_void;
use std::ptr;
use std::sync::Arc;

use crate::sequence::*;
use crate::smoothing::*;
use crate::status::*;
use meshseq::{BarShape, Held, SmoothingOptions, smooth};

use super::support::{last_message, sequence_handle};

fn frame(seq: *const meshseq_sequence, k: usize, v: usize) -> Vec<f64> {
    let mut out = vec![0.0; 3 * v];
    assert_eq!(
        meshseq_sequence_frame_positions_f64(seq, k, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    out
}

#[test]
fn smoothing_matches_the_library_and_checks_its_arguments() {
    let bar = BarShape {
        n_around: 8,
        n_along: 6,
        ..Default::default()
    };
    let rust = Arc::new(bar.bending_sequence(4, 1.0).unwrap());
    let seq = sequence_handle(&rust);
    let mut opts = meshseq_smoothing_options {
        struct_size: 0,
        strength: 0.0,
        beta: 0.0,
        iterations: 0,
        reassemble: 0,
        spatial_dual: 0,
        degenerate_policy: 0,
        restore_volume: 0,
    };
    assert_eq!(meshseq_smoothing_options_default(&mut opts), MESHSEQ_OK);
    assert_eq!(
        opts.struct_size,
        std::mem::size_of::<meshseq_smoothing_options>()
    );
    opts.strength = 0.5;
    opts.iterations = 2;
    let held = [1u32];
    let mut out = ptr::null_mut();
    assert_eq!(
        meshseq_smooth(
            seq,
            &opts,
            ptr::null(),
            0,
            held.as_ptr(),
            1,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_OK
    );
    let want = smooth(
        &rust,
        &SmoothingOptions {
            strength: 0.5,
            iterations: 2,
            ..Default::default()
        },
        &Held {
            vertices: &[],
            frames: &[1],
        },
    )
    .unwrap();
    let v = rust.n_vertices();
    for k in 0..rust.n_frames() {
        assert_eq!(frame(out, k, v), want.sequence.frame(k).as_flattened());
    }
    assert_eq!(frame(out, 1, v), rust.frame(1).as_flattened());
    meshseq_sequence_free(out);

    // Errors: nothing written to `out`.
    let sentinel = 0x10 as *mut meshseq_sequence;
    let mut out = sentinel;
    let mut bad = opts;
    bad.strength = -1.0;
    assert_eq!(
        meshseq_smooth(
            seq,
            &bad,
            ptr::null(),
            0,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("strength"), "{}", last_message());
    let mut bad = opts;
    bad.spatial_dual = 7;
    assert_eq!(
        meshseq_smooth(
            seq,
            &bad,
            ptr::null(),
            0,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("spatial_dual"));
    let far = [1000u32];
    assert_eq!(
        meshseq_smooth(
            seq,
            &opts,
            far.as_ptr(),
            1,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_ERR_INDEX_OUT_OF_RANGE
    );
    assert!(last_message().contains("held vertex 0 is 1000"));
    assert_eq!(
        meshseq_smooth(
            seq,
            &opts,
            ptr::null(),
            1,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    assert_eq!(
        meshseq_smooth(
            ptr::null(),
            &opts,
            ptr::null(),
            0,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            &mut out
        ),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    assert_eq!(out, sentinel);
    assert_eq!(
        meshseq_smooth(
            seq,
            ptr::null(),
            ptr::null(),
            0,
            ptr::null(),
            0,
            None,
            ptr::null_mut(),
            ptr::null_mut()
        ),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    meshseq_sequence_free(seq);
}

/// What the callback below saw (steps done, steps total, stage, done,
/// total), and at which call it cancels.
struct Steps {
    seen: Vec<(usize, usize, u32, usize, usize)>,
    cancel_at: usize,
}

unsafe extern "C" fn record_steps(user: *mut c_void, p: *const meshseq_smoothing_progress) -> i32 {
    // SAFETY: the test passes a live Steps and the library a live struct.
    let (steps, p) = unsafe { (&mut *user.cast::<Steps>(), *p) };
    steps
        .seen
        .push((p.steps_done, p.steps_total, p.stage, p.done, p.total));
    i32::from(steps.seen.len() > steps.cancel_at)
}

#[test]
fn progress_reports_each_step_and_its_stages_and_cancel_writes_nothing() {
    let bar = BarShape {
        n_around: 8,
        n_along: 6,
        ..Default::default()
    };
    let seq = sequence_handle(&bar.bending_sequence(4, 1.0).unwrap());
    let mut opts = meshseq_smoothing_options {
        struct_size: 0,
        ..Default::default()
    };
    assert_eq!(meshseq_smoothing_options_default(&mut opts), MESHSEQ_OK);
    opts.strength = 0.1;
    opts.iterations = 2;
    opts.reassemble = 1;
    let run = |cancel_at: usize| {
        let mut steps = Steps {
            seen: Vec::new(),
            cancel_at,
        };
        let mut out = ptr::null_mut();
        let status = meshseq_smooth(
            seq,
            &opts,
            ptr::null(),
            0,
            ptr::null(),
            0,
            Some(record_steps),
            (&raw mut steps).cast(),
            &mut out,
        );
        (status, out, steps.seen)
    };
    let (status, out, seen) = run(usize::MAX);
    assert_eq!(status, MESHSEQ_OK, "{}", last_message());
    assert!(!out.is_null());
    meshseq_sequence_free(out);
    let between: Vec<_> = seen
        .iter()
        .filter(|p| p.2 == MESHSEQ_SMOOTHING_STAGE_STEPS)
        .map(|p| (p.0, p.1, p.3, p.4))
        .collect();
    assert_eq!(between, [(0, 2, 0, 0), (1, 2, 0, 0), (2, 2, 0, 0)]);
    // Each step (reassembling) goes through the four stages in order.
    for step in 0..2 {
        let stages: Vec<u32> = seen
            .iter()
            .filter(|p| p.0 == step && p.2 != MESHSEQ_SMOOTHING_STAGE_STEPS)
            .map(|p| p.2)
            .collect();
        let mut distinct = stages.clone();
        distinct.dedup();
        assert_eq!(
            distinct,
            [
                MESHSEQ_SMOOTHING_STAGE_MEASURES,
                MESHSEQ_SMOOTHING_STAGE_MATRICES,
                MESHSEQ_SMOOTHING_STAGE_ANALYSIS,
                MESHSEQ_SMOOTHING_STAGE_NUMERIC
            ],
            "step {step}"
        );
    }
    assert!(seen.iter().all(|p| p.3 <= p.4));
    // Cancel at every report: nothing written, the message names the step
    // (and, inside one, the stage).
    for (at, p) in seen.iter().enumerate() {
        let (status, out, seen) = run(at);
        assert_eq!(status, MESHSEQ_ERR_CANCELLED, "report {at}");
        assert!(out.is_null());
        assert_eq!(seen.len(), at + 1);
        let m = last_message();
        let expected = match p.2 {
            MESHSEQ_SMOOTHING_STAGE_STEPS => format!("after step {} of 2", p.0),
            MESHSEQ_SMOOTHING_STAGE_MEASURES => "measures stage".to_string(),
            MESHSEQ_SMOOTHING_STAGE_MATRICES => "matrices stage".to_string(),
            MESHSEQ_SMOOTHING_STAGE_ANALYSIS => "analysis stage".to_string(),
            _ => "numeric stage".to_string(),
        };
        assert!(m.contains(&expected), "report {at}: {m}");
        if p.2 != MESHSEQ_SMOOTHING_STAGE_STEPS {
            assert!(
                m.contains(&format!("smoothing step {} of 2", p.0 + 1)),
                "{m}"
            );
        }
    }
    meshseq_sequence_free(seq);
}
