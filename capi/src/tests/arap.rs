//! The ARAP session through the C ABI: edits, callbacks and cancellation,
//! stats, untouched outputs on errors.

use std::ffi::c_void;
use std::ptr;

use crate::arap::*;
use crate::key_frame::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;

use super::support::last_message;

struct Bar {
    seq: *mut meshseq_sequence,
    rest: Vec<f64>,
    v: usize,
    k: usize,
}

fn static_bar() -> Bar {
    let bar = BarShape {
        n_around: 8,
        n_along: 10,
        ..BarShape::default()
    };
    let seq = bar.static_sequence(5).unwrap();
    let tris: Vec<u32> = seq.connectivity().triangles().as_flattened().to_vec();
    let rest: Vec<f64> = seq.positions().as_flattened().to_vec();
    let mut out = ptr::null_mut();
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let s = meshseq_sequence_new_f64(
        v,
        seq.n_triangles(),
        k,
        tris.as_ptr(),
        rest.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_OK);
    Bar {
        seq: out,
        rest,
        v,
        k,
    }
}

fn options(beta: f64) -> meshseq_arap_options {
    let mut o = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
    assert_eq!(meshseq_arap_options_default(o.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised by meshseq_arap_options_default.
    let mut o = unsafe { o.assume_init() };
    o.beta = beta;
    o
}

fn new_stats() -> meshseq_arap_stats {
    meshseq_arap_stats {
        struct_size: std::mem::size_of::<meshseq_arap_stats>(),
        ..Default::default()
    }
}

/// ROI: everything but the bottom ring; handles: the top ring moved sideways in the last frame.
fn set_up_edit(bar: &Bar, session: *mut meshseq_arap, shift: f64) -> Vec<u32> {
    let y = |i: usize| bar.rest[3 * i + 1];
    let roi: Vec<u32> = (0..bar.v as u32)
        .filter(|&i| y(i as usize) > 0.05)
        .collect();
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, roi.as_ptr(), roi.len()),
        MESHSEQ_OK
    );
    let top: Vec<u32> = (0..bar.v as u32)
        .filter(|&i| y(i as usize) > 0.95)
        .collect();
    let targets: Vec<f64> = top
        .iter()
        .flat_map(|&i| {
            let p = &bar.rest[3 * i as usize..3 * i as usize + 3];
            [p[0] + shift, p[1], p[2]]
        })
        .collect();
    let s = meshseq_arap_add_key_frame_handles(
        session,
        bar.k - 1,
        top.as_ptr(),
        targets.as_ptr(),
        top.len(),
    );
    assert_eq!(s, MESHSEQ_OK);
    roi
}

#[test]
fn an_edit_moves_the_key_frame_and_leaves_the_rest_outside_the_roi() {
    let bar = static_bar();
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    meshseq_sequence_free(bar.seq);
    let roi = set_up_edit(&bar, session, 0.2);
    let mut stats = new_stats();
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    assert!(stats.iterations >= 1 && stats.energy.is_finite());
    let mut out = vec![0.0; bar.k * bar.v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    let last = (bar.k - 1) * bar.v;
    for i in 0..bar.v {
        let moved = (0..3).any(|c| out[3 * (last + i) + c] != bar.rest[3 * (last + i) + c]);
        if !roi.contains(&(i as u32)) {
            for k in 0..bar.k {
                let a = 3 * (k * bar.v + i);
                assert_eq!(
                    &out[a..a + 3],
                    &bar.rest[a..a + 3],
                    "vertex {i} outside the ROI moved"
                );
            }
        } else if bar.rest[3 * i + 1] > 0.95 {
            assert!(moved);
            let dx = out[3 * (last + i)] - bar.rest[3 * (last + i)];
            assert!((dx - 0.2).abs() < 1e-3, "handle {i} moved by {dx}");
        }
    }
    let mut count = 0;
    assert_eq!(
        meshseq_arap_history(session, ptr::null_mut(), ptr::null_mut(), 0, &mut count),
        MESHSEQ_OK
    );
    assert_eq!(count, stats.iterations + 1);
    let mut objective = vec![0.0; count];
    assert_eq!(
        meshseq_arap_history(
            session,
            ptr::null_mut(),
            objective.as_mut_ptr(),
            count,
            &mut count
        ),
        MESHSEQ_OK
    );
    assert!(
        objective.windows(2).all(|w| w[1] <= w[0] * (1.0 + 1e-12)),
        "{objective:?}"
    );
    let mut f32_out = vec![0f32; out.len()];
    assert_eq!(
        meshseq_arap_positions_f32(session, f32_out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    assert!(f32_out.iter().zip(&out).all(|(&a, &b)| a == b as f32));
    // reset restores the rest sequence.
    assert_eq!(meshseq_arap_reset(session), MESHSEQ_OK);
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    assert_eq!(out, bar.rest);
    meshseq_arap_free(session);
    meshseq_arap_free(ptr::null_mut());
}

unsafe extern "C" fn cancel_after_two(user: *mut c_void, p: *const meshseq_arap_progress) -> i32 {
    // SAFETY: `user` is the &mut Vec<usize> passed below, `p` a live struct.
    let (seen, p) = unsafe { (&mut *(user as *mut Vec<usize>), &*p) };
    seen.push(p.iteration);
    i32::from(seen.len() >= 2)
}

#[test]
fn the_callback_can_cancel_and_the_session_stays_usable() {
    let bar = static_bar();
    let mut session = ptr::null_mut();
    let mut o = options(0.1);
    o.tolerance = 1e-12; // would run to the iteration limit
    assert_eq!(meshseq_arap_new(bar.seq, &o, &mut session), MESHSEQ_OK);
    set_up_edit(&bar, session, 0.3);
    let mut seen: Vec<usize> = Vec::new();
    let user = (&mut seen as *mut Vec<usize>).cast::<c_void>();
    let mut stats = new_stats();
    stats.iterations = 777;
    let s = meshseq_arap_deform(session, Some(cancel_after_two), user, &mut stats);
    assert_eq!(s, MESHSEQ_ERR_CANCELLED);
    assert_eq!(seen.len(), 2);
    assert_eq!(stats.iterations, 777, "stats must be untouched on failure");
    let mut out = vec![0.0; bar.k * bar.v * 3];
    meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len());
    assert_eq!(out, bar.rest, "a cancelled run keeps the previous result");
    o.max_iterations = 3;
    assert_eq!(meshseq_arap_set_options(session, &o), MESHSEQ_OK);
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    assert_eq!(stats.iterations, 3);
    meshseq_arap_free(session);
    meshseq_sequence_free(bar.seq);
}

/// Records `(stage, key_frame, done, total)` and cancels at the first
/// numeric report of the space-time factorisation.
unsafe extern "C" fn cancel_at_numeric(
    user: *mut c_void,
    p: *const meshseq_arap_setup_progress,
) -> i32 {
    // SAFETY: `user` is the &mut Vec passed below, `p` a live struct.
    let (seen, p) = unsafe { (&mut *(user as *mut Vec<[usize; 4]>), &*p) };
    seen.push([p.stage as usize, p.key_frame, p.done, p.total]);
    i32::from(p.stage == MESHSEQ_SETUP_NUMERIC)
}

#[test]
fn the_set_up_reports_its_stages_and_can_cancel() {
    let bar = static_bar();
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    set_up_edit(&bar, session, 0.2);
    let mut seen: Vec<[usize; 4]> = Vec::new();
    let user = (&mut seen as *mut Vec<[usize; 4]>).cast::<c_void>();
    let mut stats = new_stats();
    stats.iterations = 777;
    let s =
        meshseq_arap_deform_with_setup(session, None, Some(cancel_at_numeric), user, &mut stats);
    assert_eq!(s, MESHSEQ_ERR_CANCELLED, "{}", last_message());
    assert_eq!(stats.iterations, 777, "stats must be untouched on failure");
    // The measures of every interval, the matrices, the analysis, then the
    // first numeric report (where it cancelled), all of the space-time system.
    let intervals = bar.k - 1;
    assert_eq!(
        seen.first(),
        Some(&[
            MESHSEQ_SETUP_MEASURES as usize,
            MESHSEQ_NO_KEY_FRAME,
            0,
            intervals
        ])
    );
    assert!(
        seen.iter().all(|r| r[1] == MESHSEQ_NO_KEY_FRAME),
        "{seen:?}"
    );
    assert_eq!(
        seen.last().map(|r| (r[0], r[2])),
        Some((MESHSEQ_SETUP_NUMERIC as usize, 0))
    );
    assert!(seen.contains(&[MESHSEQ_SETUP_ANALYSIS as usize, MESHSEQ_NO_KEY_FRAME, 2, 2]));
    let mut out = vec![0.0; bar.k * bar.v * 3];
    meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len());
    assert_eq!(out, bar.rest, "a cancelled run keeps the previous result");
    // Without cancelling: the same edit as meshseq_arap_deform's.
    assert_eq!(
        meshseq_arap_deform_with_setup(session, None, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    let mut twin = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut twin),
        MESHSEQ_OK
    );
    set_up_edit(&bar, twin, 0.2);
    assert_eq!(
        meshseq_arap_deform(twin, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    let mut twin_out = vec![0.0; bar.k * bar.v * 3];
    meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len());
    meshseq_arap_positions_f64(twin, twin_out.as_mut_ptr(), twin_out.len());
    assert_eq!(out, twin_out);
    meshseq_arap_free(twin);
    meshseq_arap_free(session);
    meshseq_sequence_free(bar.seq);
}

#[test]
fn errors_are_named_and_change_nothing() {
    let bar = static_bar();
    let mut session = ptr::null_mut();
    let mut o = options(1.0);
    o.time_mode = 7;
    assert_eq!(
        meshseq_arap_new(bar.seq, &o, &mut session),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("time_mode is 7"));
    assert!(session.is_null());
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_arap_set_window(session, 3, 9),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(
        last_message().contains("window [3, 9]"),
        "{}",
        last_message()
    );
    let bad_roi = [1u32, 1];
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, bad_roi.as_ptr(), 2),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    let mut beta2 = options(2.0);
    assert_eq!(
        meshseq_arap_set_options(session, &beta2),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    beta2.beta = 1.0;
    beta2.kappa = -1.0;
    assert_eq!(
        meshseq_arap_set_options(session, &beta2),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    // No key frame: nothing to deform, a named error (the header's rule).
    o = options(1.0);
    o.anchor_window_ends = 0;
    assert_eq!(meshseq_arap_set_options(session, &o), MESHSEQ_OK);
    let mut stats = new_stats();
    let s = meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats);
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT, "{}", last_message());
    assert!(
        last_message().contains("no key frame"),
        "{}",
        last_message()
    );
    stats.struct_size = 3;
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    let mut small = vec![9.0; 5];
    assert_eq!(
        meshseq_arap_positions_f64(session, small.as_mut_ptr(), 5),
        MESHSEQ_ERR_BUFFER_TOO_SMALL
    );
    assert!(small.iter().all(|&x| x == 9.0));
    assert_eq!(
        meshseq_arap_deform(ptr::null_mut(), None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    meshseq_arap_free(session);
    meshseq_sequence_free(bar.seq);
}

#[test]
fn a_panic_in_deform_poisons_only_that_session() {
    let bar = static_bar();
    let (mut a, mut b) = (ptr::null_mut(), ptr::null_mut());
    assert_eq!(meshseq_arap_new(bar.seq, &options(1.0), &mut a), MESHSEQ_OK);
    assert_eq!(meshseq_arap_new(bar.seq, &options(1.0), &mut b), MESHSEQ_OK);
    set_up_edit(&bar, a, 0.1);
    set_up_edit(&bar, b, 0.1);
    crate::boundary::inject_panic(Some("meshseq_arap_deform"));
    assert_eq!(
        meshseq_arap_deform(a, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_ERR_INTERNAL
    );
    assert_eq!(
        meshseq_arap_deform(a, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_ERR_POISONED
    );
    assert_eq!(
        meshseq_arap_deform(b, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK
    );
    meshseq_arap_free(a);
    meshseq_arap_free(b);
    meshseq_sequence_free(bar.seq);
}

#[test]
fn static_frame_edit_meets_handles_and_refuses_bad_input() {
    let bar = static_bar();
    let y = |i: usize| bar.rest[3 * i + 1];
    let handles: Vec<u32> = (0..bar.v as u32)
        .filter(|&i| y(i as usize) > 0.95 || y(i as usize) < 0.05)
        .collect();
    let targets: Vec<f64> = handles
        .iter()
        .flat_map(|&i| {
            let p = &bar.rest[3 * i as usize..3 * i as usize + 3];
            let dx = if p[1] > 0.5 { 0.25 } else { 0.0 };
            [p[0] + dx, p[1], p[2]]
        })
        .collect();
    let mut out = vec![0.0; bar.v * 3];
    let mut stats = new_stats();
    let s = meshseq_arap_static_deform_f64(
        bar.seq,
        2,
        ptr::null(),
        0,
        handles.as_ptr(),
        targets.as_ptr(),
        handles.len(),
        ptr::null(),
        out.as_mut_ptr(),
        out.len(),
        &mut stats,
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    for (h, &i) in handles.iter().enumerate() {
        for c in 0..3 {
            assert!((out[3 * i as usize + c] - targets[3 * h + c]).abs() < 1e-4);
        }
    }
    assert!(stats.energy > 0.0 && stats.iterations >= 1);
    let mut untouched = vec![5.0; bar.v * 3];
    let s = meshseq_arap_static_deform_f64(
        bar.seq,
        9,
        ptr::null(),
        0,
        handles.as_ptr(),
        targets.as_ptr(),
        handles.len(),
        ptr::null(),
        untouched.as_mut_ptr(),
        untouched.len(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(last_message().contains("frame 9"));
    let s = meshseq_arap_static_deform_f64(
        bar.seq,
        0,
        ptr::null(),
        0,
        handles.as_ptr(),
        targets.as_ptr(),
        handles.len(),
        ptr::null(),
        untouched.as_mut_ptr(),
        10,
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_ERR_BUFFER_TOO_SMALL);
    assert!(untouched.iter().all(|&x| x == 5.0));
    meshseq_sequence_free(bar.seq);
}

fn key_frame_options(method: u32, sr_alpha: f64) -> meshseq_key_frame_options {
    let mut o = std::mem::MaybeUninit::<meshseq_key_frame_options>::uninit();
    assert_eq!(
        meshseq_key_frame_options_default(o.as_mut_ptr()),
        MESHSEQ_OK
    );
    // SAFETY: initialised by meshseq_key_frame_options_default.
    let mut o = unsafe { o.assume_init() };
    o.method = method;
    o.sr_alpha = sr_alpha;
    o
}

/// The top ring of the bar (y > 0.95) moved by (0.4, -0.2, 0) and the bottom ring kept.
fn bend(bar: &Bar) -> (Vec<u32>, Vec<f64>) {
    let y = |i: usize| bar.rest[3 * i + 1];
    let handles: Vec<u32> = (0..bar.v as u32)
        .filter(|&i| y(i as usize) > 0.95 || y(i as usize) < 0.05)
        .collect();
    let targets = handles
        .iter()
        .flat_map(|&i| {
            let p = &bar.rest[3 * i as usize..3 * i as usize + 3];
            let (dx, dy) = if p[1] > 0.5 { (0.4, -0.2) } else { (0.0, 0.0) };
            [p[0] + dx, p[1] + dy, p[2]]
        })
        .collect();
    (handles, targets)
}

/// Space-time result of the bend on frame 2 of the bar, window all frames,
/// the key frame added by `add`.
fn session_result(bar: &Bar, add: impl Fn(*mut meshseq_arap) -> meshseq_status) -> Vec<f64> {
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    assert_eq!(add(session), MESHSEQ_OK, "{}", last_message());
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK
    );
    let mut out = vec![0.0; bar.k * bar.v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    meshseq_arap_free(session);
    out
}

fn static_result(bar: &Bar, key_opts: *const meshseq_key_frame_options) -> Vec<f64> {
    let (handles, targets) = bend(bar);
    let mut out = vec![0.0; bar.v * 3];
    let s = meshseq_arap_static_deform_ex_f64(
        bar.seq,
        2,
        ptr::null(),
        0,
        handles.as_ptr(),
        targets.as_ptr(),
        handles.len(),
        ptr::null(),
        key_opts,
        out.as_mut_ptr(),
        out.len(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    out
}

#[test]
fn sr_arap_key_frames_through_the_ex_entries() {
    let bar = static_bar();
    let d = key_frame_options(MESHSEQ_KEY_FRAME_ARAP, 0.02);
    let mut fresh = d;
    fresh.sr_alpha = 1.0;
    assert_eq!(meshseq_key_frame_options_default(&mut fresh), MESHSEQ_OK);
    assert_eq!(
        fresh.struct_size,
        std::mem::size_of::<meshseq_key_frame_options>()
    );
    assert_eq!(
        (fresh.method, fresh.sr_alpha),
        (MESHSEQ_KEY_FRAME_ARAP, 0.02)
    );
    assert_eq!(
        meshseq_key_frame_options_default(ptr::null_mut()),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    let (handles, targets) = bend(&bar);
    let add_ex = |o: *const meshseq_key_frame_options| {
        let (handles, targets) = (handles.clone(), targets.clone());
        move |session| {
            meshseq_arap_add_key_frame_handles_ex(
                session,
                2,
                handles.as_ptr(),
                targets.as_ptr(),
                handles.len(),
                o,
            )
        }
    };
    let plain = session_result(&bar, |session| {
        meshseq_arap_add_key_frame_handles(
            session,
            2,
            handles.as_ptr(),
            targets.as_ptr(),
            handles.len(),
        )
    });
    let sr = key_frame_options(MESHSEQ_KEY_FRAME_SR_ARAP, 0.02);
    assert!(session_result(&bar, add_ex(ptr::null())) == plain);
    assert!(session_result(&bar, add_ex(&d)) == plain);
    let with_sr = session_result(&bar, add_ex(&sr));
    let diff = with_sr
        .iter()
        .zip(&plain)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        diff > 1e-3,
        "SR-ARAP changed the key frame by only {diff:e}"
    );

    // The static edit: NULL and ARAP options give meshseq_arap_static_deform_f64's result.
    let mut plain_static = vec![0.0; bar.v * 3];
    let s = meshseq_arap_static_deform_f64(
        bar.seq,
        2,
        ptr::null(),
        0,
        handles.as_ptr(),
        targets.as_ptr(),
        handles.len(),
        ptr::null(),
        plain_static.as_mut_ptr(),
        plain_static.len(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_OK);
    assert!(static_result(&bar, ptr::null()) == plain_static);
    assert!(static_result(&bar, &d) == plain_static);
    let sr_static = static_result(&bar, &sr);
    assert!(sr_static != plain_static);
    // The session's key frame is that static edit, anchored: frame 2 of the
    // space-time result meets it to the default tolerance.
    let key = &with_sr[2 * bar.v * 3..3 * bar.v * 3];
    let miss = key
        .iter()
        .zip(&sr_static)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(miss < 1e-3, "key frame misses its SR-ARAP edit by {miss:e}");
    meshseq_sequence_free(bar.seq);
}

#[test]
fn bad_key_frame_options_are_named_and_change_nothing() {
    let bar = static_bar();
    let (handles, targets) = bend(&bar);
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    let add = |session: *mut meshseq_arap, o: &meshseq_key_frame_options| {
        meshseq_arap_add_key_frame_handles_ex(
            session,
            2,
            handles.as_ptr(),
            targets.as_ptr(),
            handles.len(),
            o,
        )
    };
    let sr = key_frame_options(MESHSEQ_KEY_FRAME_SR_ARAP, 0.02);
    let mut bad = Vec::new();
    for size in [0, 4, std::mem::size_of::<meshseq_key_frame_options>() + 8] {
        bad.push((
            meshseq_key_frame_options {
                struct_size: size,
                ..sr
            },
            "`opts`.struct_size",
        ));
    }
    bad.push((key_frame_options(7, 0.02), "`opts`.method is 7"));
    for alpha in [-0.5, f64::NAN, f64::INFINITY] {
        bad.push((
            key_frame_options(MESHSEQ_KEY_FRAME_SR_ARAP, alpha),
            "`opts`.sr_alpha",
        ));
    }
    for (o, named) in &bad {
        assert_eq!(add(session, o), MESHSEQ_ERR_INVALID_ARGUMENT);
        assert!(last_message().contains(named), "{}", last_message());
    }
    // An older (smaller) struct keeps the defaults of the fields it lacks: ARAP.
    let old = meshseq_key_frame_options {
        struct_size: std::mem::size_of::<usize>(),
        ..sr
    };
    assert_eq!(add(session, &old), MESHSEQ_OK, "{}", last_message());
    assert_eq!(meshseq_arap_clear_key_frames(session), MESHSEQ_OK);
    assert_eq!(add(ptr::null_mut(), &sr), MESHSEQ_ERR_NULL_ARGUMENT);
    let s = meshseq_arap_add_key_frame_handles_ex(
        session,
        2,
        ptr::null(),
        targets.as_ptr(),
        handles.len(),
        &sr,
    );
    assert_eq!(s, MESHSEQ_ERR_NULL_ARGUMENT);
    assert!(last_message().contains("vertices"), "{}", last_message());
    // Nothing was added: with no key frame there is nothing to deform.
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(
        last_message().contains("no key frame"),
        "{}",
        last_message()
    );
    let mut out = vec![0.0; bar.k * bar.v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    assert!(out == bar.rest);

    // The static edit refuses the same options, naming `key_opts`, and writes nothing.
    let mut untouched = vec![5.0; bar.v * 3];
    for (o, _) in &bad {
        let s = meshseq_arap_static_deform_ex_f64(
            bar.seq,
            2,
            ptr::null(),
            0,
            handles.as_ptr(),
            targets.as_ptr(),
            handles.len(),
            ptr::null(),
            o,
            untouched.as_mut_ptr(),
            untouched.len(),
            ptr::null_mut(),
        );
        assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
        assert!(last_message().contains("`key_opts`."), "{}", last_message());
    }
    assert!(untouched.iter().all(|&x| x == 5.0));
    meshseq_arap_free(session);
    meshseq_sequence_free(bar.seq);
}

#[test]
fn targets_move_without_rebuilding_and_bad_ones_change_nothing() {
    let bar = static_bar();
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(bar.seq, &options(1.0), &mut session),
        MESHSEQ_OK
    );
    set_up_edit(&bar, session, 0.2);
    let mut stats = new_stats();
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    assert!(stats.factor_seconds > 0.0);
    let top: Vec<usize> = (0..bar.v).filter(|&i| bar.rest[3 * i + 1] > 0.95).collect();
    let moved: Vec<f64> = top
        .iter()
        .flat_map(|&i| {
            [
                bar.rest[3 * i] + 0.3,
                bar.rest[3 * i + 1],
                bar.rest[3 * i + 2],
            ]
        })
        .collect();
    let n = top.len();
    // Errors: no key frame at that frame, a wrong count, NULL, a NaN target.
    let mut nan = moved.clone();
    nan[4] = f64::NAN;
    for (frame, targets, count, status, what) in [
        (
            0,
            moved.as_ptr(),
            n,
            MESHSEQ_ERR_INVALID_ARGUMENT,
            "frame 0",
        ),
        (
            bar.k - 1,
            moved.as_ptr(),
            n - 1,
            MESHSEQ_ERR_INVALID_ARGUMENT,
            "targets for its",
        ),
        (
            bar.k - 1,
            ptr::null(),
            n,
            MESHSEQ_ERR_NULL_ARGUMENT,
            "targets",
        ),
        (
            bar.k - 1,
            nan.as_ptr(),
            n,
            MESHSEQ_ERR_INVALID_ARGUMENT,
            "target 1",
        ),
    ] {
        let s = meshseq_arap_set_key_frame_targets(session, frame, targets, count);
        assert_eq!(s, status, "{what}");
        assert!(last_message().contains(what), "{}", last_message());
    }
    // Nothing changed: deforming again gives the same targets' result.
    let mut before = vec![0.0; bar.k * bar.v * 3];
    meshseq_arap_positions_f64(session, before.as_mut_ptr(), before.len());
    assert_eq!(
        meshseq_arap_set_key_frame_targets(session, bar.k - 1, moved.as_ptr(), n),
        MESHSEQ_OK
    );
    let mut warm = new_stats();
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut warm),
        MESHSEQ_OK
    );
    assert_eq!(warm.factor_seconds, 0.0, "the space-time system is reused");
    assert!(
        warm.stopped_by == MESHSEQ_STOP_COORDINATES || warm.stopped_by == MESHSEQ_STOP_OBJECTIVE
    );
    assert_eq!(warm.converged, 1);
    let mut after = vec![0.0; before.len()];
    meshseq_arap_positions_f64(session, after.as_mut_ptr(), after.len());
    let last = (bar.k - 1) * bar.v * 3;
    let moved_by = top
        .iter()
        .map(|&i| after[last + 3 * i] - before[last + 3 * i])
        .fold(f64::INFINITY, f64::min);
    assert!(
        moved_by > 0.05,
        "the handles followed the new targets: {moved_by}"
    );
    meshseq_arap_free(session);
    meshseq_sequence_free(bar.seq);
}

#[test]
fn a_relative_beta_is_resolved_and_reported() {
    let bar = static_bar();
    let rust = BarShape {
        n_around: 8,
        n_along: 10,
        ..BarShape::default()
    }
    .static_sequence(5)
    .unwrap();
    let scale = rust.mean_edge_length() / rust.mean_frame_interval();
    let mut o = options(123.0);
    o.beta_relative = 0.5;
    let mut session = ptr::null_mut();
    assert_eq!(meshseq_arap_new(bar.seq, &o, &mut session), MESHSEQ_OK);
    set_up_edit(&bar, session, 0.2);
    let mut stats = new_stats();
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), &mut stats),
        MESHSEQ_OK
    );
    assert_eq!(stats.beta, 0.5 * scale * scale);
    meshseq_arap_free(session);
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        o.beta_relative = bad;
        let mut s2 = ptr::null_mut();
        assert_eq!(
            meshseq_arap_new(bar.seq, &o, &mut s2),
            MESHSEQ_ERR_INVALID_ARGUMENT
        );
        assert!(
            last_message().contains("beta_relative"),
            "{}",
            last_message()
        );
        assert!(s2.is_null());
    }
    meshseq_sequence_free(bar.seq);
}
