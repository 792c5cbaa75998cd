//! Progress and cancel of the operator assembly and the factorisation through
//! the C ABI: the reports, MESHSEQ_ERR_CANCELLED with `out` untouched, the
//! same bits with and without a callback, and a callback that frees the
//! handle the call is built from (refused: the handle stays valid).

use std::ffi::c_void;
use std::ptr;

use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;

use super::support::{last_message, sequence_handle};

const FRAMES: usize = 6;

fn bar_sequence() -> *mut meshseq_sequence {
    let bar = BarShape {
        n_around: 10,
        n_along: 8,
        ..BarShape::default()
    };
    sequence_handle(&bar.bending_sequence(FRAMES, 1.0).unwrap())
}

/// What a callback saw and what it does: `stop_at` is the index of the
/// report at which it returns nonzero (cancel), `None` never.
#[derive(Default)]
struct Recorder {
    seen: Vec<(u32, usize, usize)>,
    stop_at: Option<usize>,
}

unsafe extern "C" fn record_laplacian(
    user: *mut c_void,
    p: *const meshseq_laplacian_progress,
) -> i32 {
    // SAFETY: `user` is the test's `Recorder`, `p` a live report.
    let (r, p) = unsafe { (&mut *user.cast::<Recorder>(), &*p) };
    r.seen.push((p.stage, p.done, p.total));
    i32::from(r.stop_at == Some(r.seen.len() - 1))
}

unsafe extern "C" fn record_factor(user: *mut c_void, p: *const meshseq_factor_progress) -> i32 {
    // SAFETY: as above.
    let (r, p) = unsafe { (&mut *user.cast::<Recorder>(), &*p) };
    r.seen.push((p.stage, p.done, p.total));
    i32::from(r.stop_at == Some(r.seen.len() - 1))
}

fn laplacian_with(
    seq: *const meshseq_sequence,
    r: &mut Recorder,
) -> (meshseq_status, *mut meshseq_laplacian) {
    let mut out = ptr::null_mut();
    let s = meshseq_laplacian_new_with_progress(
        seq,
        ptr::null(),
        Some(record_laplacian),
        (r as *mut Recorder).cast(),
        &mut out,
    );
    (s, out)
}

/// W, L, Delta_u and the mass of a Laplacian, as bits.
fn laplacian_bits(lap: *const meshseq_laplacian) -> Vec<u64> {
    let mut out = Vec::new();
    for matrix in [
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_MATRIX_SYMMETRIC,
        MESHSEQ_MATRIX_UNSYMMETRIC,
    ] {
        let mut v = std::mem::MaybeUninit::<meshseq_sparse_view>::uninit();
        assert_eq!(
            meshseq_laplacian_view(lap, matrix, MESHSEQ_FORMAT_CSR, v.as_mut_ptr()),
            MESHSEQ_OK
        );
        // SAFETY: written on success; the view's arrays live with `lap`.
        let v = unsafe { v.assume_init() };
        let values = unsafe { std::slice::from_raw_parts(v.values, v.nnz) };
        out.extend(values.iter().map(|x| x.to_bits()));
    }
    let mut n = 0;
    meshseq_laplacian_dims(
        lap,
        ptr::null_mut(),
        ptr::null_mut(),
        &mut n,
        ptr::null_mut(),
        ptr::null_mut(),
    );
    let mut mass = vec![0.0; n];
    assert_eq!(
        meshseq_laplacian_mass(lap, mass.as_mut_ptr(), n),
        MESHSEQ_OK
    );
    out.extend(mass.iter().map(|x| x.to_bits()));
    out
}

#[test]
fn the_assembly_reports_its_stages_and_gives_the_same_bits() {
    let seq = bar_sequence();
    let mut plain = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut plain),
        MESHSEQ_OK
    );
    let mut r = Recorder::default();
    let (s, lap) = laplacian_with(seq, &mut r);
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    let intervals = FRAMES - 1;
    let measures: Vec<_> = r
        .seen
        .iter()
        .filter(|p| p.0 == MESHSEQ_LAPLACIAN_STAGE_MEASURES)
        .map(|p| (p.1, p.2))
        .collect();
    assert_eq!(measures[0], (0, intervals));
    assert_eq!(*measures.last().unwrap(), (intervals, intervals));
    assert!(measures.windows(2).all(|w| w[0].0 < w[1].0), "{measures:?}");
    let n = measures.len();
    assert!(
        r.seen[..n]
            .iter()
            .all(|p| p.0 == MESHSEQ_LAPLACIAN_STAGE_MEASURES)
    );
    assert_eq!(
        r.seen[n..],
        [
            (MESHSEQ_LAPLACIAN_STAGE_MATRICES, 0, 1),
            (MESHSEQ_LAPLACIAN_STAGE_MATRICES, 1, 1)
        ]
    );
    assert_eq!(laplacian_bits(lap), laplacian_bits(plain));
    meshseq_laplacian_free(lap);
    meshseq_laplacian_free(plain);
    meshseq_sequence_free(seq);
}

#[test]
fn a_cancelled_assembly_returns_cancelled_and_writes_nothing() {
    let seq = bar_sequence();
    let mut all = Recorder::default();
    let (s, lap) = laplacian_with(seq, &mut all);
    assert_eq!(s, MESHSEQ_OK);
    meshseq_laplacian_free(lap);
    for stop_at in [0, 1, all.seen.len() - 2, all.seen.len() - 1] {
        let mut r = Recorder {
            stop_at: Some(stop_at),
            ..Recorder::default()
        };
        let sentinel = ptr::dangling_mut::<meshseq_laplacian>();
        let mut out = sentinel;
        let s = meshseq_laplacian_new_with_progress(
            seq,
            ptr::null(),
            Some(record_laplacian),
            (&raw mut r).cast(),
            &mut out,
        );
        assert_eq!(s, MESHSEQ_ERR_CANCELLED, "{}", last_message());
        assert_eq!(out, sentinel, "out written on cancel");
        assert_eq!(r.seen.len(), stop_at + 1, "a report after the cancel");
        let stage = if all.seen[stop_at].0 == MESHSEQ_LAPLACIAN_STAGE_MEASURES {
            "measures stage"
        } else {
            "matrices stage"
        };
        let m = last_message();
        assert!(m.contains("cancelled") && m.contains(stage), "{m}");
    }
    // The sequence is not poisoned or busy afterwards.
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

fn system(alpha: f64) -> meshseq_system {
    let mut s = std::mem::MaybeUninit::<meshseq_system>::uninit();
    assert_eq!(meshseq_system_default(s.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: meshseq_system_default initialised every field.
    let mut s = unsafe { s.assume_init() };
    s.alpha = alpha;
    s
}

fn factor_options(parallel: u32) -> meshseq_factor_options {
    let mut o = std::mem::MaybeUninit::<meshseq_factor_options>::uninit();
    assert_eq!(meshseq_factor_options_default(o.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised above.
    let mut o = unsafe { o.assume_init() };
    o.parallel = parallel;
    o
}

fn solve_bits(f: *const meshseq_factor, n: usize) -> Vec<u64> {
    let b: Vec<f64> = (0..n).map(|i| ((i * 7) % 13) as f64 - 6.0).collect();
    let mut x = vec![0.0; n];
    assert_eq!(
        meshseq_factor_solve_into(f, b.as_ptr(), x.as_mut_ptr(), 1),
        MESHSEQ_OK
    );
    x.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn the_factorisation_reports_its_stages_cancels_and_gives_the_same_bits() {
    let seq = bar_sequence();
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    let n = 82 * FRAMES;
    let sys = system(0.5);
    for parallel in [0, 1] {
        let opts = factor_options(parallel);
        let mut plain = ptr::null_mut();
        assert_eq!(meshseq_factor_new(lap, &sys, &opts, &mut plain), MESHSEQ_OK);
        let mut r = Recorder::default();
        let mut f = ptr::null_mut();
        let s = meshseq_factor_new_with_progress(
            lap,
            &sys,
            &opts,
            Some(record_factor),
            (&raw mut r).cast(),
            &mut f,
        );
        assert_eq!(s, MESHSEQ_OK, "{}", last_message());
        let a = MESHSEQ_FACTOR_STAGE_ANALYSIS;
        assert_eq!(r.seen[..3], [(a, 0, 2), (a, 1, 2), (a, 2, 2)]);
        let numeric = &r.seen[3..];
        assert!(numeric.iter().all(|p| p.0 == MESHSEQ_FACTOR_STAGE_NUMERIC));
        let total = numeric[0].2;
        assert_eq!(numeric[0].1, 0);
        assert_eq!(numeric.last().unwrap().1, total);
        assert!(numeric.windows(2).all(|w| w[0].1 < w[1].1), "{numeric:?}");
        if parallel == 0 {
            assert_eq!(total, 1);
        } else {
            assert!(numeric.len() >= 3, "per level: {numeric:?}");
        }
        assert_eq!(solve_bits(f, n), solve_bits(plain, n));
        meshseq_factor_free(f);
        meshseq_factor_free(plain);

        for stop_at in [0, 3, r.seen.len() - 1] {
            let mut c = Recorder {
                stop_at: Some(stop_at),
                ..Recorder::default()
            };
            let sentinel = ptr::dangling_mut::<meshseq_factor>();
            let mut out = sentinel;
            let s = meshseq_factor_new_with_progress(
                lap,
                &sys,
                &opts,
                Some(record_factor),
                (&raw mut c).cast(),
                &mut out,
            );
            assert_eq!(s, MESHSEQ_ERR_CANCELLED, "{}", last_message());
            assert_eq!(out, sentinel, "out written on cancel");
            assert_eq!(c.seen.len(), stop_at + 1);
            let stage = if stop_at < 3 {
                "analysis stage"
            } else {
                "numeric stage"
            };
            let m = last_message();
            assert!(m.contains("cancelled") && m.contains(stage), "{m}");
        }
    }
    // A NULL callback is the plain call.
    let mut f = ptr::null_mut();
    assert_eq!(
        meshseq_factor_new_with_progress(lap, &sys, ptr::null(), None, ptr::null_mut(), &mut f),
        MESHSEQ_OK
    );
    meshseq_factor_free(f);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

/// A callback that, at its first report, frees the handle the call is built
/// from and makes a const call on it.
struct Freer<H> {
    handle: *mut H,
    free: extern "C" fn(*mut H),
    /// Whether the const call on the handle succeeded.
    probe: fn(*mut H) -> meshseq_status,
    seen: Vec<(String, meshseq_status)>,
}

fn at_first_report<H>(f: &mut Freer<H>) {
    if f.seen.is_empty() {
        (f.free)(f.handle);
        let refused = last_message();
        f.seen.push((refused, (f.probe)(f.handle)));
    }
}

unsafe extern "C" fn free_sequence(user: *mut c_void, _: *const meshseq_laplacian_progress) -> i32 {
    // SAFETY: `user` is the test's `Freer`, alive during the call.
    at_first_report(unsafe { &mut *user.cast::<Freer<meshseq_sequence>>() });
    0
}

unsafe extern "C" fn free_laplacian(user: *mut c_void, _: *const meshseq_factor_progress) -> i32 {
    // SAFETY: as above.
    at_first_report(unsafe { &mut *user.cast::<Freer<meshseq_laplacian>>() });
    0
}

fn counts(seq: *mut meshseq_sequence) -> meshseq_status {
    let mut v = 0;
    meshseq_sequence_counts(
        seq,
        &mut v,
        ptr::null_mut(),
        ptr::null_mut(),
        ptr::null_mut(),
    )
}

fn dims(lap: *mut meshseq_laplacian) -> meshseq_status {
    let mut n = 0;
    meshseq_laplacian_dims(
        lap,
        ptr::null_mut(),
        ptr::null_mut(),
        &mut n,
        ptr::null_mut(),
        ptr::null_mut(),
    )
}

#[test]
fn freeing_the_parent_from_the_callback_is_refused() {
    let seq = bar_sequence();
    let mut f = Freer {
        handle: seq,
        free: meshseq_sequence_free,
        probe: counts,
        seen: Vec::new(),
    };
    let mut lap = ptr::null_mut();
    let s = meshseq_laplacian_new_with_progress(
        seq,
        ptr::null(),
        Some(free_sequence),
        (&raw mut f).cast(),
        &mut lap,
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    let (refused, probe) = &f.seen[0];
    assert!(
        refused.contains("meshseq_sequence_free") && refused.contains("busy"),
        "{refused}"
    );
    assert_eq!(*probe, MESHSEQ_OK, "a const call from the callback");
    // The sequence is alive and idle: usable, then freed for real.
    assert_eq!(counts(seq), MESHSEQ_OK);

    let mut g = Freer {
        handle: lap,
        free: meshseq_laplacian_free,
        probe: dims,
        seen: Vec::new(),
    };
    let sys = system(1.0);
    let mut factor = ptr::null_mut();
    let s = meshseq_factor_new_with_progress(
        lap,
        &sys,
        ptr::null(),
        Some(free_laplacian),
        (&raw mut g).cast(),
        &mut factor,
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    let (refused, probe) = &g.seen[0];
    assert!(
        refused.contains("meshseq_laplacian_free") && refused.contains("busy"),
        "{refused}"
    );
    assert_eq!(*probe, MESHSEQ_OK);
    assert_eq!(dims(lap), MESHSEQ_OK);
    let n = 82 * FRAMES;
    assert_eq!(solve_bits(factor, n).len(), n);
    meshseq_factor_free(factor);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}
