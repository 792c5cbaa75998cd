//! The spectrum handle through the C ABI: the same pairs as the Rust API,
//! copies, filtering, heat-kernel signature, progress and cancel, errors
//! named and outputs untouched.

use std::ffi::c_void;
use std::ptr;
use std::sync::Arc;

use crate::laplacian::*;
use crate::sequence::*;
use crate::spectrum::*;
use crate::status::*;
use meshseq::BarShape;
use meshseq::{Laplacian, LaplacianOptions, Spectrum, SpectrumOptions};

use super::support::{last_message, sequence_handle};

fn bar() -> meshseq::MeshSequence {
    BarShape {
        n_around: 7,
        n_along: 8,
        ..BarShape::default()
    }
    .bending_sequence(5, 0.9)
    .unwrap()
}

fn laplacian_handle(seq: &meshseq::MeshSequence) -> *mut meshseq_laplacian {
    let cseq = sequence_handle(seq);
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(cseq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    meshseq_sequence_free(cseq);
    lap
}

fn options(k: usize) -> meshseq_spectrum_options {
    let mut o = std::mem::MaybeUninit::<meshseq_spectrum_options>::uninit();
    assert_eq!(meshseq_spectrum_options_default(o.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised by meshseq_spectrum_options_default.
    let mut o = unsafe { o.assume_init() };
    o.k = k;
    o
}

/// Counts the block steps (reports after one); the factorisation's reports
/// come before them, with every count 0.
unsafe extern "C" fn count_steps(user: *mut c_void, p: *const meshseq_spectrum_progress) -> i32 {
    // SAFETY: the test passes a live usize and the library a live struct.
    unsafe {
        let steps = &mut *user.cast::<usize>();
        let p = &*p;
        assert_eq!(p.wanted, 8);
        if p.stage == MESHSEQ_SPECTRUM_STAGE_ITERATION {
            *steps += 1;
            assert_eq!(p.steps, *steps);
            assert_eq!((p.done, p.total), (0, 0));
        } else {
            assert_eq!(*steps, 0, "a factorisation report after a block step");
            assert!(p.done <= p.total && p.total > 0);
            assert_eq!((p.steps, p.solves), (0, 0));
        }
    }
    0
}

/// What a callback that cancels at its `cancel_at`-th call saw.
struct CancelAt {
    calls: usize,
    cancel_at: usize,
    stages: Vec<u32>,
}

unsafe extern "C" fn cancel_at(user: *mut c_void, p: *const meshseq_spectrum_progress) -> i32 {
    // SAFETY: the test passes a live CancelAt and the library a live struct.
    let (c, p) = unsafe { (&mut *user.cast::<CancelAt>(), &*p) };
    c.stages.push(p.stage);
    c.calls += 1;
    i32::from(c.calls > c.cancel_at)
}

unsafe extern "C" fn cancel(_user: *mut c_void, _p: *const meshseq_spectrum_progress) -> i32 {
    1
}

#[test]
fn pairs_match_the_rust_api_and_the_uses_work() {
    let seq = bar();
    let lap = laplacian_handle(&seq);
    let opts = options(8);
    let mut stats = meshseq_spectrum_stats {
        struct_size: std::mem::size_of::<meshseq_spectrum_stats>(),
        ..Default::default()
    };
    let mut steps = 0usize;
    let mut sp = ptr::null_mut();
    let s = meshseq_spectrum_new(
        lap,
        &opts,
        Some(count_steps),
        (&mut steps as *mut usize).cast(),
        &mut stats,
        &mut sp,
    );
    assert_eq!(s, MESHSEQ_OK, "{}", last_message());
    // The spectrum outlives its Laplacian.
    meshseq_laplacian_free(lap);
    assert_eq!(steps, stats.steps);
    assert!(stats.max_residual <= 1e-10 && stats.orthonormality_error <= 1e-10);
    assert_eq!(stats.kernel_dimension, 1);

    let rust_lap = Laplacian::new(Arc::new(seq), &LaplacianOptions::default()).unwrap();
    let rust = Spectrum::new(
        &rust_lap,
        &SpectrumOptions {
            k: 8,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let (mut n, mut k) = (0usize, 0usize);
    assert_eq!(meshseq_spectrum_dims(sp, &mut n, &mut k), MESHSEQ_OK);
    assert_eq!((n, k), (rust.n(), 8));
    let mut values = vec![0.0; k];
    assert_eq!(
        meshseq_spectrum_eigenvalues(sp, values.as_mut_ptr(), k),
        MESHSEQ_OK
    );
    assert_eq!(values, rust.eigenvalues());
    let mut vectors = vec![0.0; n * k];
    // Too small a buffer: an error, nothing written.
    assert_eq!(
        meshseq_spectrum_eigenvectors(sp, vectors.as_mut_ptr(), n * k - 1),
        MESHSEQ_ERR_BUFFER_TOO_SMALL
    );
    assert!(vectors.iter().all(|&x| x == 0.0));
    assert_eq!(
        meshseq_spectrum_eigenvectors(sp, vectors.as_mut_ptr(), n * k),
        MESHSEQ_OK
    );
    assert_eq!(vectors, rust.eigenvectors());
    let mut one = vec![0.0; n];
    assert_eq!(
        meshseq_spectrum_eigenvector(sp, 3, one.as_mut_ptr(), n),
        MESHSEQ_OK
    );
    assert_eq!(one, rust.eigenvector(3));
    assert_eq!(
        meshseq_spectrum_eigenvector(sp, 8, one.as_mut_ptr(), n),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("index 8"), "{}", last_message());

    // Filter, coefficients, reconstruction, heat-kernel signature.
    let x: Vec<f64> = (0..2 * n)
        .map(|i| ((i * 7919) % 113) as f64 / 113.0)
        .collect();
    let gain: Vec<f64> = (0..k).map(|i| if i < 4 { 1.0 } else { 0.5 }).collect();
    let mut y = vec![0.0; 2 * n];
    assert_eq!(
        meshseq_spectrum_filter(sp, x.as_ptr(), 2, gain.as_ptr(), y.as_mut_ptr()),
        MESHSEQ_OK
    );
    assert_eq!(y, rust.filter(&x, 2, &gain).unwrap());
    let mut c = vec![0.0; 2 * k];
    assert_eq!(
        meshseq_spectrum_coefficients(sp, x.as_ptr(), 2, c.as_mut_ptr()),
        MESHSEQ_OK
    );
    assert_eq!(c, rust.coefficients(&x, 2).unwrap());
    let mut back = vec![0.0; 2 * n];
    assert_eq!(
        meshseq_spectrum_reconstruct(sp, c.as_ptr(), 2, back.as_mut_ptr()),
        MESHSEQ_OK
    );
    assert_eq!(back, rust.reconstruct(&c, 2).unwrap());
    let times = [0.0, 0.01, 1.0];
    let mut h = vec![0.0; 3 * n];
    assert_eq!(
        meshseq_spectrum_heat_kernel_signature(sp, times.as_ptr(), 3, h.as_mut_ptr()),
        MESHSEQ_OK
    );
    assert_eq!(h, rust.heat_kernel_signature(&times).unwrap());

    // Errors: named, outputs untouched.
    let before = y.clone();
    let bad_gain = [f64::NAN; 8];
    assert_eq!(
        meshseq_spectrum_filter(sp, x.as_ptr(), 2, bad_gain.as_ptr(), y.as_mut_ptr()),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("gain[0]"), "{}", last_message());
    assert_eq!(y, before);
    assert_eq!(
        meshseq_spectrum_filter(sp, x.as_ptr(), 0, gain.as_ptr(), y.as_mut_ptr()),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert_eq!(
        meshseq_spectrum_filter(sp, ptr::null(), 2, gain.as_ptr(), y.as_mut_ptr()),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    let neg = [-1.0];
    assert_eq!(
        meshseq_spectrum_heat_kernel_signature(sp, neg.as_ptr(), 1, h.as_mut_ptr()),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("times[0]"), "{}", last_message());
    assert_eq!(
        meshseq_spectrum_dims(ptr::null(), &mut n, &mut k),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    meshseq_spectrum_free(sp);
    meshseq_spectrum_free(ptr::null_mut());
}

#[test]
fn bad_options_cancel_and_restart_limit_are_errors() {
    let seq = bar();
    let lap = laplacian_handle(&seq);
    let mut sp = ptr::null_mut();
    let mut opts = options(8);
    opts.sigma = 1.0;
    assert_eq!(
        meshseq_spectrum_new(lap, &opts, None, ptr::null_mut(), ptr::null_mut(), &mut sp),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("sigma"), "{}", last_message());
    assert!(sp.is_null());
    let mut opts = options(0);
    assert_eq!(
        meshseq_spectrum_new(lap, &opts, None, ptr::null_mut(), ptr::null_mut(), &mut sp),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("k must be"), "{}", last_message());
    opts.k = 8;
    assert_eq!(
        meshseq_spectrum_new(
            lap,
            &opts,
            Some(cancel),
            ptr::null_mut(),
            ptr::null_mut(),
            &mut sp
        ),
        MESHSEQ_ERR_CANCELLED
    );
    opts.k = 20;
    opts.max_restarts = 0;
    assert_eq!(
        meshseq_spectrum_new(lap, &opts, None, ptr::null_mut(), ptr::null_mut(), &mut sp),
        MESHSEQ_ERR_NOT_CONVERGED
    );
    assert!(
        last_message().contains("max_restarts"),
        "{}",
        last_message()
    );
    assert!(sp.is_null());
    assert_eq!(
        meshseq_spectrum_new(
            lap,
            ptr::null(),
            None,
            ptr::null_mut(),
            ptr::null_mut(),
            ptr::null_mut()
        ),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    let mut stats = meshseq_spectrum_stats {
        struct_size: 3,
        ..Default::default()
    };
    assert_eq!(
        meshseq_spectrum_new(lap, ptr::null(), None, ptr::null_mut(), &mut stats, &mut sp),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(sp.is_null());
    meshseq_laplacian_free(lap);
}

#[test]
fn the_factorisation_reports_its_stages_and_cancels_in_each() {
    let seq = bar();
    let lap = laplacian_handle(&seq);
    let opts = options(8);
    let mut all = CancelAt {
        calls: 0,
        cancel_at: usize::MAX,
        stages: Vec::new(),
    };
    let mut sp = ptr::null_mut();
    assert_eq!(
        meshseq_spectrum_new(
            lap,
            &opts,
            Some(cancel_at),
            (&mut all as *mut CancelAt).cast(),
            ptr::null_mut(),
            &mut sp
        ),
        MESHSEQ_OK
    );
    meshseq_spectrum_free(sp);
    let n_factor = all
        .stages
        .iter()
        .take_while(|&&s| s != MESHSEQ_SPECTRUM_STAGE_ITERATION)
        .count();
    assert!(all.stages[..n_factor].contains(&MESHSEQ_SPECTRUM_STAGE_ANALYSIS));
    assert!(all.stages[..n_factor].contains(&MESHSEQ_SPECTRUM_STAGE_NUMERIC));
    assert!(
        all.stages[n_factor..]
            .iter()
            .all(|&s| s == MESHSEQ_SPECTRUM_STAGE_ITERATION)
    );
    for at in 0..n_factor {
        let mut c = CancelAt {
            calls: 0,
            cancel_at: at,
            stages: Vec::new(),
        };
        let mut sp = ptr::null_mut();
        assert_eq!(
            meshseq_spectrum_new(
                lap,
                &opts,
                Some(cancel_at),
                (&mut c as *mut CancelAt).cast(),
                ptr::null_mut(),
                &mut sp
            ),
            MESHSEQ_ERR_CANCELLED
        );
        assert!(sp.is_null());
        assert_eq!(c.calls, at + 1);
        let stage = if all.stages[at] == MESHSEQ_SPECTRUM_STAGE_ANALYSIS {
            "analysis stage"
        } else {
            "numeric stage"
        };
        let m = last_message();
        assert!(
            m.contains("spectrum: factorisation cancelled") && m.contains(stage),
            "{m}"
        );
    }
    meshseq_laplacian_free(lap);
}

/// What the callback below saw when it tried to free the Laplacian the
/// spectrum is being computed from.
struct FreeAttempt {
    laplacian: *mut meshseq_laplacian,
    messages: Vec<String>,
}

unsafe extern "C" fn free_the_laplacian(
    user: *mut c_void,
    _p: *const meshseq_spectrum_progress,
) -> i32 {
    // SAFETY: the test passes a live FreeAttempt.
    let attempt = unsafe { &mut *user.cast::<FreeAttempt>() };
    meshseq_laplacian_free(attempt.laplacian);
    attempt.messages.push(last_message());
    0
}

#[test]
fn freeing_the_laplacian_from_the_progress_callback_is_refused() {
    let seq = bar();
    let lap = laplacian_handle(&seq);
    let mut attempt = FreeAttempt {
        laplacian: lap,
        messages: Vec::new(),
    };
    let mut sp = ptr::null_mut();
    let opts = options(8);
    assert_eq!(
        meshseq_spectrum_new(
            lap,
            &opts,
            Some(free_the_laplacian),
            (&mut attempt as *mut FreeAttempt).cast(),
            ptr::null_mut(),
            &mut sp
        ),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    assert!(!attempt.messages.is_empty());
    assert!(
        attempt
            .messages
            .iter()
            .all(|m| m.contains("meshseq_laplacian_free") && m.contains("busy")),
        "{:?}",
        attempt.messages
    );
    // The Laplacian outlived the refused frees and still works.
    let mut n = 0usize;
    assert_eq!(
        meshseq_laplacian_dims(
            lap,
            ptr::null_mut(),
            ptr::null_mut(),
            &mut n,
            ptr::null_mut(),
            ptr::null_mut()
        ),
        MESHSEQ_OK
    );
    assert_eq!(n, seq.n_vertices() * seq.n_frames());
    meshseq_spectrum_free(sp);
    meshseq_laplacian_free(lap);
}
