//! Forced internal panics (`inject_panic`) in the main entry point of every
//! handle kind: the call returns `MESHSEQ_ERR_INTERNAL` with a message, writes
//! no output, poisons exactly the handle the call was made on (constructors:
//! the parent they were called on) and nothing else: sibling handles, and
//! handles built from the poisoned one earlier, keep working; freeing a
//! poisoned handle is fine.

use std::ffi::CStr;
use std::ptr;

use crate::arap::*;
use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use crate::*;
use meshseq::BarShape;

fn last_message() -> String {
    // SAFETY: never NULL, valid until the next failing call on this thread.
    unsafe { CStr::from_ptr(meshseq_last_error_message()) }
        .to_string_lossy()
        .into_owned()
}

fn assert_internal(status: meshseq_status, entry: &str) {
    assert_eq!(status, MESHSEQ_ERR_INTERNAL, "{entry}: {}", last_message());
    let msg = last_message();
    assert!(
        msg.contains(&format!("internal error in {entry}")) && msg.contains("injected panic"),
        "{msg}"
    );
}

struct Bar {
    v: usize,
    k: usize,
    tris: Vec<u32>,
    rest: Vec<f64>,
}

fn bar() -> Bar {
    let shape = BarShape {
        n_around: 6,
        n_along: 6,
        ..BarShape::default()
    };
    let s = shape.bending_sequence(3, 0.5).unwrap();
    Bar {
        v: s.n_vertices(),
        k: s.n_frames(),
        tris: s.connectivity().triangles().as_flattened().to_vec(),
        rest: s.positions().as_flattened().to_vec(),
    }
}

fn new_sequence(b: &Bar) -> (meshseq_status, *mut meshseq_sequence) {
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        b.v,
        b.tris.len() / 3,
        b.k,
        b.tris.as_ptr(),
        b.rest.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    (s, out)
}

fn sequence(b: &Bar) -> *mut meshseq_sequence {
    let (s, seq) = new_sequence(b);
    assert_eq!(s, MESHSEQ_OK);
    seq
}

fn new_laplacian(seq: *const meshseq_sequence) -> (meshseq_status, *mut meshseq_laplacian) {
    let mut out = ptr::null_mut();
    (meshseq_laplacian_new(seq, ptr::null(), &mut out), out)
}

fn laplacian(seq: *const meshseq_sequence) -> *mut meshseq_laplacian {
    let (s, lap) = new_laplacian(seq);
    assert_eq!(s, MESHSEQ_OK);
    lap
}

fn new_factor(lap: *const meshseq_laplacian) -> (meshseq_status, *mut meshseq_factor) {
    let mut sys = meshseq_system::default();
    assert_eq!(meshseq_system_default(&mut sys), MESHSEQ_OK);
    sys.alpha = 1.0;
    let mut out = ptr::null_mut();
    (meshseq_factor_new(lap, &sys, ptr::null(), &mut out), out)
}

fn factor(lap: *const meshseq_laplacian) -> *mut meshseq_factor {
    let (s, f) = new_factor(lap);
    assert_eq!(s, MESHSEQ_OK);
    f
}

fn new_session(seq: *const meshseq_sequence) -> (meshseq_status, *mut meshseq_arap) {
    let mut out = ptr::null_mut();
    (meshseq_arap_new(seq, ptr::null(), &mut out), out)
}

/// A session with the top cap centre moved in the last frame.
fn session(b: &Bar, seq: *const meshseq_sequence) -> *mut meshseq_arap {
    let (s, a) = new_session(seq);
    assert_eq!(s, MESHSEQ_OK);
    let top = (b.v - 1) as u32;
    let p = &b.rest[((b.k - 1) * b.v + b.v - 1) * 3..][..3];
    let target = [p[0] + 0.05, p[1], p[2]];
    assert_eq!(
        meshseq_arap_add_key_frame_handles(a, b.k - 1, &top, target.as_ptr(), 1),
        MESHSEQ_OK
    );
    a
}

fn sequence_works(seq: *const meshseq_sequence) -> meshseq_status {
    let mut v = 0;
    let null = ptr::null_mut();
    meshseq_sequence_counts(seq, &mut v, null, null, null)
}

fn laplacian_works(lap: *const meshseq_laplacian) -> meshseq_status {
    let mut n = 0;
    let null = ptr::null_mut();
    meshseq_laplacian_dims(lap, null, null, &mut n, null, null)
}

fn solve(f: *const meshseq_factor, n: usize) -> (meshseq_status, Vec<f64>) {
    let b: Vec<f64> = (0..n).map(|i| (i % 5) as f64).collect();
    let mut x = vec![0.0; n];
    (
        meshseq_factor_solve_into(f, b.as_ptr(), x.as_mut_ptr(), 1),
        x,
    )
}

fn deform(a: *mut meshseq_arap) -> meshseq_status {
    meshseq_arap_deform(a, None, ptr::null_mut(), ptr::null_mut())
}

#[test]
fn panic_in_sequence_new_returns_internal_and_writes_nothing() {
    let b = bar();
    inject_panic(Some("meshseq_sequence_new_f64"));
    let (s, out) = new_sequence(&b);
    assert_internal(s, "meshseq_sequence_new_f64");
    assert!(out.is_null());
    // The next call is not affected (the fault fires once).
    let seq = sequence(&b);
    assert_eq!(sequence_works(seq), MESHSEQ_OK);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_laplacian_new_poisons_the_sequence_only() {
    let b = bar();
    let seq = sequence(&b);
    let other = sequence(&b);
    let earlier = laplacian(seq);
    inject_panic(Some("meshseq_laplacian_new"));
    let (s, lap) = new_laplacian(seq);
    assert_internal(s, "meshseq_laplacian_new");
    assert!(lap.is_null());
    assert!(last_message().contains("the sequence is now poisoned"));
    assert_eq!(sequence_works(seq), MESHSEQ_ERR_POISONED);
    assert_eq!(new_laplacian(seq).0, MESHSEQ_ERR_POISONED);
    assert_eq!(new_session(seq).0, MESHSEQ_ERR_POISONED);
    // A Laplacian made from it before, and another sequence, still work.
    assert_eq!(laplacian_works(earlier), MESHSEQ_OK);
    let f = factor(earlier);
    assert_eq!(solve(f, b.v * b.k).0, MESHSEQ_OK);
    assert_eq!(sequence_works(other), MESHSEQ_OK);
    let lap2 = laplacian(other);
    meshseq_factor_free(f);
    meshseq_laplacian_free(lap2);
    meshseq_laplacian_free(earlier);
    meshseq_sequence_free(seq);
    meshseq_sequence_free(other);
}

#[test]
fn panic_in_factor_new_poisons_the_laplacian_only() {
    let b = bar();
    let seq = sequence(&b);
    let lap = laplacian(seq);
    let other = laplacian(seq);
    let earlier = factor(lap);
    inject_panic(Some("meshseq_factor_new"));
    let (s, f) = new_factor(lap);
    assert_internal(s, "meshseq_factor_new");
    assert!(f.is_null());
    assert_eq!(laplacian_works(lap), MESHSEQ_ERR_POISONED);
    assert_eq!(new_factor(lap).0, MESHSEQ_ERR_POISONED);
    assert_eq!(solve(earlier, b.v * b.k).0, MESHSEQ_OK);
    assert_eq!(laplacian_works(other), MESHSEQ_OK);
    let f2 = factor(other);
    assert_eq!(sequence_works(seq), MESHSEQ_OK);
    meshseq_factor_free(f2);
    meshseq_factor_free(earlier);
    meshseq_laplacian_free(other);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_a_solve_poisons_that_factor_only() {
    let b = bar();
    let seq = sequence(&b);
    let lap = laplacian(seq);
    let f = factor(lap);
    let g = factor(lap);
    let n = b.v * b.k;
    let (_, want) = solve(f, n);
    inject_panic(Some("meshseq_factor_solve_into"));
    let (s, x) = solve(f, n);
    assert_internal(s, "meshseq_factor_solve_into");
    assert!(x.iter().all(|&v| v == 0.0), "output written");
    assert_eq!(solve(f, n).0, MESHSEQ_ERR_POISONED);
    let mut re = ptr::null_mut();
    assert_eq!(
        meshseq_factor_refactor(f, 2.0, ptr::null(), &mut re),
        MESHSEQ_ERR_POISONED
    );
    assert!(re.is_null());
    // The sibling factor gives the same solution as before the panic.
    let (s, got) = solve(g, n);
    assert_eq!(s, MESHSEQ_OK);
    assert!(got == want);
    assert_eq!(laplacian_works(lap), MESHSEQ_OK);
    meshseq_factor_free(f);
    meshseq_factor_free(g);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_refactor_and_held_rhs_poison_the_factor_only() {
    let b = bar();
    let seq = sequence(&b);
    let lap = laplacian(seq);
    let n = b.v * b.k;
    for entry in ["meshseq_factor_refactor", "meshseq_factor_held_rhs"] {
        let f = factor(lap);
        let g = factor(lap);
        inject_panic(Some(entry));
        let s = if entry == "meshseq_factor_refactor" {
            let mut re = ptr::null_mut();
            let s = meshseq_factor_refactor(f, 2.0, ptr::null(), &mut re);
            assert!(re.is_null());
            s
        } else {
            let x = vec![1.0; n];
            let mut rhs = vec![0.0; n];
            meshseq_factor_held_rhs(f, x.as_ptr(), rhs.as_mut_ptr(), 1)
        };
        assert_internal(s, entry);
        assert_eq!(solve(f, n).0, MESHSEQ_ERR_POISONED);
        assert_eq!(solve(g, n).0, MESHSEQ_OK);
        meshseq_factor_free(f);
        meshseq_factor_free(g);
    }
    assert_eq!(laplacian_works(lap), MESHSEQ_OK);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_apply_view_or_export_poisons_that_laplacian_only() {
    let b = bar();
    let seq = sequence(&b);
    let n = b.v * b.k;
    for entry in [
        "meshseq_laplacian_apply",
        "meshseq_laplacian_view",
        "meshseq_laplacian_export",
        "meshseq_laplacian_mass",
    ] {
        let lap = laplacian(seq);
        let other = laplacian(seq);
        let f = factor(lap);
        let x = vec![1.0; n];
        let mut y = vec![0.0; n];
        inject_panic(Some(entry));
        let s = match entry {
            "meshseq_laplacian_apply" => meshseq_laplacian_apply(
                lap,
                MESHSEQ_MATRIX_STIFFNESS,
                x.as_ptr(),
                y.as_mut_ptr(),
                1,
            ),
            "meshseq_laplacian_view" => {
                let mut view = meshseq_sparse_view {
                    n: 0,
                    nnz: 0,
                    indptr: ptr::null(),
                    indices: ptr::null(),
                    values: ptr::null(),
                };
                let s = meshseq_laplacian_view(
                    lap,
                    MESHSEQ_MATRIX_UNSYMMETRIC,
                    MESHSEQ_FORMAT_CSC,
                    &mut view,
                );
                assert!(view.values.is_null());
                s
            }
            "meshseq_laplacian_export" => {
                let (mut ip, mut ix, mut v) = (vec![0; n + 1], vec![0; 10 * n], vec![0.0; 10 * n]);
                meshseq_laplacian_export(
                    lap,
                    MESHSEQ_MATRIX_SYMMETRIC,
                    MESHSEQ_FORMAT_CSR,
                    ip.as_mut_ptr(),
                    ip.len(),
                    ix.as_mut_ptr(),
                    ix.len(),
                    v.as_mut_ptr(),
                    v.len(),
                )
            }
            _ => meshseq_laplacian_mass(lap, y.as_mut_ptr(), n),
        };
        assert_internal(s, entry);
        assert!(y.iter().all(|&v| v == 0.0), "{entry} wrote its output");
        assert_eq!(laplacian_works(lap), MESHSEQ_ERR_POISONED);
        assert_eq!(
            meshseq_laplacian_apply(lap, MESHSEQ_MATRIX_STIFFNESS, x.as_ptr(), y.as_mut_ptr(), 1),
            MESHSEQ_ERR_POISONED
        );
        // Its factor is a handle of its own and keeps working, as do siblings.
        assert_eq!(solve(f, n).0, MESHSEQ_OK);
        assert_eq!(
            meshseq_laplacian_apply(
                other,
                MESHSEQ_MATRIX_STIFFNESS,
                x.as_ptr(),
                y.as_mut_ptr(),
                1
            ),
            MESHSEQ_OK
        );
        meshseq_factor_free(f);
        meshseq_laplacian_free(other);
        meshseq_laplacian_free(lap);
    }
    assert_eq!(sequence_works(seq), MESHSEQ_OK);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_arap_new_poisons_the_sequence_only() {
    let b = bar();
    let seq = sequence(&b);
    let other = sequence(&b);
    let earlier = session(&b, seq);
    inject_panic(Some("meshseq_arap_new"));
    let (s, a) = new_session(seq);
    assert_internal(s, "meshseq_arap_new");
    assert!(a.is_null());
    assert_eq!(sequence_works(seq), MESHSEQ_ERR_POISONED);
    // The session made before keeps its own copy and works.
    assert_eq!(deform(earlier), MESHSEQ_OK);
    let a2 = session(&b, other);
    assert_eq!(deform(a2), MESHSEQ_OK);
    meshseq_arap_free(a2);
    meshseq_arap_free(earlier);
    meshseq_sequence_free(seq);
    meshseq_sequence_free(other);
}

#[test]
fn panic_in_deform_poisons_that_session_only() {
    let b = bar();
    let seq = sequence(&b);
    let a = session(&b, seq);
    let c = session(&b, seq);
    let mut want = vec![0.0; b.k * b.v * 3];
    assert_eq!(deform(c), MESHSEQ_OK);
    assert_eq!(
        meshseq_arap_positions_f64(c, want.as_mut_ptr(), want.len()),
        MESHSEQ_OK
    );
    let mut stats = meshseq_arap_stats {
        struct_size: std::mem::size_of::<meshseq_arap_stats>(),
        iterations: 12345,
        ..Default::default()
    };
    inject_panic(Some("meshseq_arap_deform"));
    let s = meshseq_arap_deform(a, None, ptr::null_mut(), &mut stats);
    assert_internal(s, "meshseq_arap_deform");
    assert_eq!(stats.iterations, 12345, "stats written");
    assert_eq!(deform(a), MESHSEQ_ERR_POISONED);
    let mut out = vec![0.0; b.k * b.v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(a, out.as_mut_ptr(), out.len()),
        MESHSEQ_ERR_POISONED
    );
    assert_eq!(meshseq_arap_reset(a), MESHSEQ_ERR_POISONED);
    // The other session on the same sequence still deforms to the same result.
    assert_eq!(meshseq_arap_reset(c), MESHSEQ_OK);
    assert_eq!(deform(c), MESHSEQ_OK);
    assert_eq!(
        meshseq_arap_positions_f64(c, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    assert!(out == want);
    assert_eq!(sequence_works(seq), MESHSEQ_OK);
    meshseq_arap_free(a);
    meshseq_arap_free(c);
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_session_setters_poisons_that_session_only() {
    let b = bar();
    let seq = sequence(&b);
    for entry in [
        "meshseq_arap_set_region_of_interest",
        "meshseq_arap_set_window",
        "meshseq_arap_add_key_frame_handles",
        "meshseq_arap_set_options",
    ] {
        let a = session(&b, seq);
        let c = session(&b, seq);
        inject_panic(Some(entry));
        let s = match entry {
            "meshseq_arap_set_region_of_interest" => {
                meshseq_arap_set_region_of_interest(a, ptr::null(), 0)
            }
            "meshseq_arap_set_window" => meshseq_arap_set_window(a, 0, b.k - 1),
            "meshseq_arap_add_key_frame_handles" => {
                let t = [0.0; 3];
                meshseq_arap_add_key_frame_handles(a, 1, &0, t.as_ptr(), 1)
            }
            _ => {
                let mut o = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
                assert_eq!(meshseq_arap_options_default(o.as_mut_ptr()), MESHSEQ_OK);
                // SAFETY: initialised just above.
                let o = unsafe { o.assume_init() };
                meshseq_arap_set_options(a, &o)
            }
        };
        assert_internal(s, entry);
        assert_eq!(deform(a), MESHSEQ_ERR_POISONED);
        assert_eq!(deform(c), MESHSEQ_OK);
        meshseq_arap_free(a);
        meshseq_arap_free(c);
    }
    meshseq_sequence_free(seq);
}

#[test]
fn panic_in_static_deform_poisons_the_sequence_only() {
    let b = bar();
    let seq = sequence(&b);
    let top = (b.v - 1) as u32;
    let target = [0.0, 1.1, 0.0];
    let mut out = vec![-1.0; b.v * 3];
    inject_panic(Some("meshseq_arap_static_deform_f64"));
    let s = meshseq_arap_static_deform_f64(
        seq,
        0,
        ptr::null(),
        0,
        &top,
        target.as_ptr(),
        1,
        ptr::null(),
        out.as_mut_ptr(),
        out.len(),
        ptr::null_mut(),
    );
    assert_internal(s, "meshseq_arap_static_deform_f64");
    assert!(out.iter().all(|&x| x == -1.0));
    assert_eq!(sequence_works(seq), MESHSEQ_ERR_POISONED);
    meshseq_sequence_free(seq);
}
