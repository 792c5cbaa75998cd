//! A handle inside a call refuses every other call with MESHSEQ_ERR_BUSY and
//! stays intact: re-entry from a session's own progress callback, and a
//! second thread using the session while a deformation runs. The library's
//! panics never reach the host's stderr.

use std::ffi::c_void;
use std::process::Command;
use std::ptr;
use std::sync::mpsc;

use crate::arap::*;
use crate::sequence::*;
use crate::status::*;

use super::support::last_message;

/// A 3x3 grid (9 vertices, 8 triangles) over two frames, frame 1 lifted.
pub(super) fn grid_3x3() -> *mut meshseq_sequence {
    grid_3x3_scaled(1.0)
}

/// [`grid_3x3`] with every coordinate times `s`.
pub(super) fn grid_3x3_scaled(s: f64) -> *mut meshseq_sequence {
    let mut tris = Vec::new();
    for j in 0..2u32 {
        for i in 0..2u32 {
            let a = 3 * j + i;
            tris.extend([a, a + 1, a + 4, a, a + 4, a + 3]);
        }
    }
    let mut pos = Vec::new();
    for k in 0..2 {
        for j in 0..3 {
            for i in 0..3 {
                pos.extend([i as f64, j as f64, 0.1 * k as f64].map(|x| x * s));
            }
        }
    }
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        9,
        8,
        2,
        tris.as_ptr(),
        pos.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    out
}

/// A session on the grid with the handle of the issue: vertex 4 of frame 1
/// moved up by 0.5.
pub(super) fn grid_session(seq: *mut meshseq_sequence) -> *mut meshseq_arap {
    let mut session = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(seq, ptr::null(), &mut session),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    let target = [1.0, 1.0, 0.6];
    assert_eq!(
        meshseq_arap_add_key_frame_handles(session, 1, [4u32].as_ptr(), target.as_ptr(), 1),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    session
}

fn positions(session: *const meshseq_arap) -> Vec<f64> {
    let mut out = vec![0.0; 2 * 9 * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    out
}

/// What the re-entering callback saw: the status of each call it made on
/// its own session, with the message.
struct Reentry {
    session: *mut meshseq_arap,
    other: *mut meshseq_arap,
    seen: Vec<(&'static str, meshseq_status, String)>,
}

unsafe extern "C" fn reenter(user: *mut c_void, p: *const meshseq_arap_progress) -> i32 {
    // SAFETY: `user` is the test's `Reentry`, alive during the deformation.
    let r = unsafe { &mut *user.cast::<Reentry>() };
    // SAFETY: the library passes a live progress struct. Re-enter once, at
    // the first report (iteration 0 of the key-frame stage).
    if unsafe { (*p).iteration } != 0 || !r.seen.is_empty() {
        return 0;
    }
    let roi = [1u32, 4, 7];
    let mut record = |name, s| r.seen.push((name, s, last_message()));
    record(
        "set_region_of_interest",
        meshseq_arap_set_region_of_interest(r.session, roi.as_ptr(), 3),
    );
    record(
        "deform",
        meshseq_arap_deform(r.session, None, ptr::null_mut(), ptr::null_mut()),
    );
    let mut buf = vec![0.0; 54];
    record(
        "positions_f64",
        meshseq_arap_positions_f64(r.session, buf.as_mut_ptr(), buf.len()),
    );
    let mut count = 0;
    record(
        "history",
        meshseq_arap_history(r.session, ptr::null_mut(), ptr::null_mut(), 0, &mut count),
    );
    record("reset", meshseq_arap_reset(r.session));
    meshseq_arap_free(r.session);
    record("free", MESHSEQ_ERR_BUSY);
    // Another session is a different handle: it works from the callback.
    record(
        "other deform",
        meshseq_arap_deform(r.other, None, ptr::null_mut(), ptr::null_mut()),
    );
    0
}

#[test]
fn a_session_reentered_from_its_callback_is_busy_and_stays_intact() {
    let seq = grid_3x3();
    // The reference: the same edit without re-entry.
    let reference = grid_session(seq);
    let mut ref_stats = meshseq_arap_stats {
        struct_size: std::mem::size_of::<meshseq_arap_stats>(),
        ..Default::default()
    };
    assert_eq!(
        meshseq_arap_deform(reference, None, ptr::null_mut(), &mut ref_stats),
        MESHSEQ_OK
    );
    let session = grid_session(seq);
    let mut r = Reentry {
        session,
        other: grid_session(seq),
        seen: Vec::new(),
    };
    let mut stats = meshseq_arap_stats {
        struct_size: std::mem::size_of::<meshseq_arap_stats>(),
        ..Default::default()
    };
    let s = meshseq_arap_deform(session, Some(reenter), (&raw mut r).cast(), &mut stats);
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    assert_eq!(r.seen.len(), 7);
    for (name, status, message) in &r.seen[..6] {
        assert_eq!(*status, MESHSEQ_ERR_BUSY, "{name}: {message}");
        if *name != "free" {
            assert!(
                message.contains("busy") && message.contains("arap session"),
                "{name}: {message}"
            );
        }
    }
    let (_, other, m) = &r.seen[6];
    assert_eq!(*other, MESHSEQ_OK, "{m}");
    // The outer call finished as if nothing had happened: the ROI stayed all
    // vertices, the result is the reference's, bit for bit.
    assert_eq!(stats.iterations, ref_stats.iterations);
    assert_eq!(stats.energy.to_bits(), ref_stats.energy.to_bits());
    assert_eq!(positions(session), positions(reference));
    assert_eq!(positions(r.other), positions(reference));
    // And the session is usable afterwards, now that it is idle.
    let roi = [1u32, 4, 7];
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, roi.as_ptr(), 3),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    meshseq_arap_free(session);
    meshseq_arap_free(r.other);
    meshseq_arap_free(reference);
    meshseq_sequence_free(seq);
}

/// The callback of the two-thread test: at its first call (iteration 0 of
/// the key-frame stage) it lets the other thread try its calls, and waits for
/// it to finish them.
struct Handshake {
    go: mpsc::Sender<()>,
    done: mpsc::Receiver<()>,
    shaken: std::cell::Cell<bool>,
}

unsafe extern "C" fn wait_for_other(user: *mut c_void, p: *const meshseq_arap_progress) -> i32 {
    // SAFETY: `user` is the test's `Handshake`; `p` is live.
    let (h, it) = unsafe { (&*user.cast::<Handshake>(), (*p).iteration) };
    if it == 0 && !h.shaken.replace(true) {
        h.go.send(()).unwrap();
        h.done.recv().unwrap();
    }
    0
}

#[test]
fn a_second_thread_gets_busy_while_a_deformation_runs() {
    let seq = grid_3x3();
    let session = grid_session(seq);
    let (go_tx, go_rx) = mpsc::channel();
    let (done_tx, done_rx) = mpsc::channel();
    let address = session as usize;
    let other = std::thread::spawn(move || {
        go_rx.recv().unwrap();
        let session = address as *mut meshseq_arap;
        let statuses = [
            meshseq_arap_set_window(session, 0, 0),
            meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
            meshseq_arap_clear_key_frames(session),
        ];
        let message = last_message();
        done_tx.send(()).unwrap();
        (statuses, message)
    });
    let mut h = Handshake {
        go: go_tx,
        done: done_rx,
        shaken: std::cell::Cell::new(false),
    };
    let s = meshseq_arap_deform(
        session,
        Some(wait_for_other),
        (&raw mut h).cast(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    let (statuses, message) = other.join().unwrap();
    assert_eq!(statuses, [MESHSEQ_ERR_BUSY; 3], "{message}");
    assert!(message.contains("busy"), "{message}");
    // Nothing changed: the key frame is still there, so deforming again
    // moves vertex 4 of frame 1 to near its target.
    let p = positions(session);
    assert!(
        (p[(9 + 4) * 3 + 2] - 0.6).abs() < 0.05,
        "{}",
        p[(9 + 4) * 3 + 2]
    );
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}

#[test]
fn busy_has_its_own_code_and_description() {
    assert_eq!(MESHSEQ_ERR_BUSY, 80);
    // SAFETY: static NUL-terminated strings.
    let s = unsafe { std::ffi::CStr::from_ptr(crate::meshseq_status_str(MESHSEQ_ERR_BUSY)) };
    assert!(s.to_str().unwrap().contains("busy"));
}

/// Run in a child process by the test below: an internal panic at an entry
/// point, and one on a library worker thread.
#[test]
fn child_panics_quietly() {
    if std::env::var_os("MESHSEQ_PANIC_CHILD").is_none() {
        return;
    }
    crate::inject_panic(Some("meshseq_sequence_counts"));
    let seq = grid_3x3();
    let mut v = 0;
    let s = meshseq_sequence_counts(
        seq,
        &mut v,
        ptr::null_mut(),
        ptr::null_mut(),
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_ERR_INTERNAL);
    assert!(
        last_message().contains("injected panic"),
        "{}",
        last_message()
    );
    let worker = std::thread::Builder::new()
        .name(format!("{}probe", crate::threads::THREAD_PREFIX))
        .spawn(|| panic!("worker panic"))
        .unwrap();
    assert!(worker.join().is_err());
    meshseq_sequence_free(seq);
}

#[test]
fn the_library_never_writes_panics_to_stderr() {
    let exe = std::env::current_exe().unwrap();
    let out = Command::new(exe)
        .args([
            "--exact",
            "tests::busy::child_panics_quietly",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("MESHSEQ_PANIC_CHILD", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("1 passed"), "{stdout}");
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
}

#[test]
fn thread_counts_above_the_cap_are_refused() {
    let cap = crate::threads::max_threads();
    assert_eq!(
        cap,
        crate::MESHSEQ_MAX_THREADS_PER_CORE
            * std::thread::available_parallelism().map_or(1, usize::from)
    );
    for n in [usize::MAX, 10_000, cap + 1] {
        assert_eq!(
            crate::meshseq_set_num_threads(n),
            MESHSEQ_ERR_INVALID_ARGUMENT,
            "{n}"
        );
        assert!(
            last_message().contains(&format!("n = {n}")),
            "{}",
            last_message()
        );
    }
    let mut n = 0;
    assert_eq!(crate::meshseq_get_num_threads(&mut n), MESHSEQ_OK);
    assert!(n <= cap);
}
