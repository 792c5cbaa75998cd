//! Sessions driven from inside their own progress callbacks and from two
//! threads at once, through the C entry points: at an arbitrary iteration the
//! callback makes arbitrary calls on the session that is deforming (each must
//! be MESHSEQ_ERR_BUSY) and on a second session (each must be a named status,
//! never BUSY, INTERNAL or POISONED), while a second thread makes arbitrary
//! calls on the same session (BUSY or a named status) and deforms a third
//! one. Afterwards the sessions are usable, their results finite, and the
//! outer result is the one a run without interference gives.
#![no_main]

use std::ffi::c_void;
use std::ptr;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq::BarShape;
use meshseq_capi::arap::*;
use meshseq_capi::sequence::*;
use meshseq_capi::status::*;

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Call {
    Roi(u8),
    AllRoi,
    Window(u8, u8),
    Handles(u8, u8, i8),
    Clear,
    Reset,
    Deform,
    Positions,
    History,
    Options(u8),
    Free,
}

#[derive(Arbitrary, Debug)]
struct Input {
    mesh: u8,
    at_iteration: u8,
    on_self: Vec<Call>,
    on_other: Vec<Call>,
    from_thread: Vec<Call>,
}

/// A session's address, to cross threads as a C caller's pointer would.
#[derive(Clone, Copy)]
struct Session(usize);

impl Session {
    fn get(self) -> *mut meshseq_arap {
        self.0 as *mut meshseq_arap
    }
}

fn sequence(which: u8) -> *mut meshseq_sequence {
    let bar = BarShape {
        n_around: 3 + which as usize % 3,
        n_along: 2 + (which as usize / 3) % 3,
        ..BarShape::default()
    };
    let s = bar.bending_sequence(2 + (which as usize / 9) % 2, 1.0).unwrap();
    let tris = s.connectivity().triangles().as_flattened().to_vec();
    let mut out = ptr::null_mut();
    let status = meshseq_sequence_new_f64(
        s.n_vertices(),
        s.n_triangles(),
        s.n_frames(),
        tris.as_ptr(),
        s.positions().as_flattened().as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(status, MESHSEQ_OK);
    out
}

fn counts(seq: *const meshseq_sequence) -> (usize, usize) {
    let (mut v, mut k) = (0, 0);
    meshseq_sequence_counts(seq, &mut v, ptr::null_mut(), &mut k, ptr::null_mut());
    (v, k)
}

/// A session with one handle key frame (vertex 0 of the last frame moved).
fn session(seq: *const meshseq_sequence) -> *mut meshseq_arap {
    let (_, k) = counts(seq);
    let mut s = ptr::null_mut();
    assert_eq!(meshseq_arap_new(seq, ptr::null(), &mut s), MESHSEQ_OK);
    let t = [0.1, 0.2, 0.3];
    assert_eq!(
        meshseq_arap_add_key_frame_handles(s, k - 1, [0u32].as_ptr(), t.as_ptr(), 1),
        MESHSEQ_OK
    );
    s
}

/// Makes `call` on `s` (V vertices, K frames); `free_allowed` says whether
/// `Free` may be made (never on a session someone else may still use).
fn make(call: Call, s: *mut meshseq_arap, v: usize, k: usize, free_allowed: bool) -> meshseq_status {
    match call {
        Call::Roi(n) => {
            let roi: Vec<u32> = (0..1 + n as usize % v).map(|i| i as u32).collect();
            meshseq_arap_set_region_of_interest(s, roi.as_ptr(), roi.len())
        }
        Call::AllRoi => meshseq_arap_set_region_of_interest(s, ptr::null(), 0),
        Call::Window(a, b) => meshseq_arap_set_window(s, a as usize % k, b as usize % k),
        Call::Handles(frame, vertex, d) => {
            let t = [f64::from(d) / 16.0, 0.0, 1.0];
            let vertex = u32::from(vertex) % v as u32;
            meshseq_arap_add_key_frame_handles(s, frame as usize % k, &vertex, t.as_ptr(), 1)
        }
        Call::Clear => meshseq_arap_clear_key_frames(s),
        Call::Reset => meshseq_arap_reset(s),
        Call::Deform => meshseq_arap_deform(s, None, ptr::null_mut(), ptr::null_mut()),
        Call::Positions => {
            let mut out = vec![0.0; k * v * 3];
            meshseq_arap_positions_f64(s, out.as_mut_ptr(), out.len())
        }
        Call::History => {
            let mut n = 0;
            meshseq_arap_history(s, ptr::null_mut(), ptr::null_mut(), 0, &mut n)
        }
        Call::Options(m) => {
            let mut o = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
            meshseq_arap_options_default(o.as_mut_ptr());
            // SAFETY: initialised just above.
            let mut o = unsafe { o.assume_init() };
            o.max_iterations = u32::from(m % 8);
            meshseq_arap_set_options(s, &o)
        }
        Call::Free if free_allowed => {
            meshseq_arap_free(s);
            MESHSEQ_ERR_BUSY
        }
        Call::Free => MESHSEQ_OK,
    }
}

struct Callback<'a> {
    input: &'a Input,
    this: *mut meshseq_arap,
    other: *mut meshseq_arap,
    v: usize,
    k: usize,
    done: bool,
}

unsafe extern "C" fn progress(user: *mut c_void, p: *const meshseq_arap_progress) -> i32 {
    // SAFETY: `user` is the target's `Callback`, `p` a live progress struct.
    let (cb, p) = unsafe { (&mut *user.cast::<Callback>(), &*p) };
    if cb.done || p.iteration != cb.input.at_iteration as usize % 4 {
        return 0;
    }
    cb.done = true;
    for &call in cb.input.on_self.iter().take(6) {
        // Free is refused too: the session is inside this deformation.
        let s = make(call, cb.this, cb.v, cb.k, true);
        assert_eq!(s, MESHSEQ_ERR_BUSY, "{call:?} on the deforming session");
    }
    for &call in cb.input.on_other.iter().take(4) {
        let s = make(call, cb.other, cb.v, cb.k, false);
        assert!(
            ![MESHSEQ_ERR_BUSY, MESHSEQ_ERR_INTERNAL, MESHSEQ_ERR_POISONED].contains(&s),
            "{call:?} on an idle session from a callback: {s}"
        );
    }
    0
}

fn positions(s: *const meshseq_arap, n: usize) -> Vec<f64> {
    let mut out = vec![0.0; n];
    assert_eq!(meshseq_arap_positions_f64(s, out.as_mut_ptr(), n), MESHSEQ_OK);
    out
}

fuzz_target!(|input: Input| {
    let seq = sequence(input.mesh);
    let (v, k) = counts(seq);
    let n = k * v * 3;
    // What the deformation gives without interference.
    let reference = session(seq);
    assert_eq!(
        meshseq_arap_deform(reference, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK
    );
    let expected = positions(reference, n);
    let (this, other, third) = (session(seq), session(seq), session(seq));
    let shared = Session(this as usize);
    let lone = Session(third as usize);
    let calls: Vec<Call> = input.from_thread.iter().take(6).copied().collect();
    let thread = std::thread::spawn(move || {
        for call in calls {
            // Racing the deformation: busy, or a named status if it ran
            // before or after it (never a free: the main thread still uses it).
            let s = make(call, shared.get(), v, k, false);
            assert!(![MESHSEQ_ERR_INTERNAL, MESHSEQ_ERR_POISONED].contains(&s), "{call:?}: {s}");
        }
        // A different session runs concurrently with the main thread's.
        meshseq_arap_deform(lone.get(), None, ptr::null_mut(), ptr::null_mut())
    });
    let mut cb = Callback {
        input: &input,
        this,
        other,
        v,
        k,
        done: false,
    };
    let s = meshseq_arap_deform(this, Some(progress), (&raw mut cb).cast(), ptr::null_mut());
    let lone_status = thread.join().unwrap();
    assert_eq!(lone_status, MESHSEQ_OK);
    assert_eq!(positions(third, n), expected, "a concurrent session's result");
    // The deformation itself may see the thread's calls made before it
    // started, or find it deforming (busy): a named status; if the thread
    // made no call, it is the reference run exactly.
    assert!(![MESHSEQ_ERR_INTERNAL, MESHSEQ_ERR_POISONED].contains(&s), "{s}");
    if input.from_thread.is_empty() {
        assert_eq!(s, MESHSEQ_OK);
        assert_eq!(positions(this, n), expected, "the re-entered session's result");
    }
    for h in [this, other] {
        assert!(positions(h, n).iter().all(|x| x.is_finite()));
        // Idle again: usable.
        let s = meshseq_arap_reset(h);
        assert_eq!(s, MESHSEQ_OK);
    }
    for h in [reference, this, other, third] {
        meshseq_arap_free(h);
    }
    meshseq_sequence_free(seq);
});
