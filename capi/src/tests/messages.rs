//! Errors that name the real cause and the culprit (what a hostile caller
//! found misleading): unrepresentable coordinates, V*K beyond 32-bit indices
//! checked before allocating, a byte count that wraps the address space, a
//! non-UTF-8 OBJ line, a penalty weight too small, non-finite solves and
//! products.

use std::ptr;

use crate::arap::*;
use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;

use super::busy::{grid_3x3, grid_session};
use super::support::last_message;

fn grid_positions(scale: f64) -> (Vec<u32>, Vec<f64>) {
    let mut tris = Vec::new();
    for j in 0..2u32 {
        for i in 0..2u32 {
            let a = 3 * j + i;
            tris.extend([a, a + 1, a + 4, a, a + 4, a + 3]);
        }
    }
    let pos = (0..2)
        .flat_map(|k| (0..9).flat_map(move |v| [(v % 3) as f64, (v / 3) as f64, 0.1 * k as f64]))
        .map(|x| x * scale)
        .collect();
    (tris, pos)
}

#[test]
fn huge_coordinates_are_not_representable_rather_than_zero_area() {
    let (tris, pos) = grid_positions(1e300);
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
    assert_eq!(s, MESHSEQ_ERR_NON_FINITE_POSITION, "{}", last_message());
    let m = last_message();
    assert!(
        m.contains("not representable") && m.contains("squared lengths"),
        "{m}"
    );
    assert!(m.contains("triangle 0 in frame 0"), "{m}");
    assert!(out.is_null());
}

#[test]
fn v_times_k_beyond_32_bits_is_refused_before_allocating() {
    let (tris, _) = grid_positions(1.0);
    // Never read: the sizes are refused first.
    let dummy = [0.0f64; 3];
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        1 << 20,
        8,
        1 << 13,
        tris.as_ptr(),
        dummy.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut out,
    );
    assert_eq!(s, MESHSEQ_ERR_SIZE_OVERFLOW);
    let m = last_message();
    assert!(
        m.contains("V*K = 1048576*8192") && m.contains("32-bit"),
        "{m}"
    );
    assert!(out.is_null());
}

#[test]
fn a_count_that_wraps_the_address_space_is_a_size_overflow() {
    let seq = grid_3x3();
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    let x = [0.0f64; 18];
    let mut y = [5.0f64; 18];
    // n*nrhs fits size_t, its byte count does not.
    let nrhs = usize::MAX / 18 / 4;
    let s = meshseq_laplacian_apply(
        lap,
        MESHSEQ_MATRIX_SYMMETRIC,
        x.as_ptr(),
        y.as_mut_ptr(),
        nrhs,
    );
    assert_eq!(s, MESHSEQ_ERR_SIZE_OVERFLOW, "{}", last_message());
    assert!(!last_message().contains("overlap"), "{}", last_message());
    assert!(y.iter().all(|&v| v == 5.0));
    // Non-finite input is named; an overflowing product is an error, not OK.
    let mut bad = x;
    bad[7] = f64::NAN;
    let s = meshseq_laplacian_apply(
        lap,
        MESHSEQ_MATRIX_SYMMETRIC,
        bad.as_ptr(),
        y.as_mut_ptr(),
        1,
    );
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(last_message().contains("`x`[7]"), "{}", last_message());
    let mut huge = [0.0f64; 18];
    huge[4] = f64::MAX;
    let s = meshseq_laplacian_apply(
        lap,
        MESHSEQ_MATRIX_STIFFNESS,
        huge.as_ptr(),
        y.as_mut_ptr(),
        1,
    );
    assert_eq!(s, MESHSEQ_ERR_NON_FINITE_RESULT, "{}", last_message());
    assert!(y.iter().all(|&v| v == 5.0), "y written on failure");
    // The same rule for solves.
    let mut f = ptr::null_mut();
    let sys = meshseq_system {
        alpha: 1.0,
        ..meshseq_system::default()
    };
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut f),
        MESHSEQ_OK,
        "{}",
        last_message()
    );
    let s = meshseq_factor_solve_into(f, bad.as_ptr(), y.as_mut_ptr(), 1);
    assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
    assert!(last_message().contains("`rhs`[7]"), "{}", last_message());
    let s = meshseq_factor_solve_into(f, huge.as_ptr(), y.as_mut_ptr(), 1);
    assert!(s == MESHSEQ_OK || s == MESHSEQ_ERR_NON_FINITE_RESULT, "{s}");
    if s == MESHSEQ_OK {
        assert!(y.iter().all(|v| v.is_finite()));
    } else {
        assert!(y.iter().all(|&v| v == 5.0));
    }
    meshseq_factor_free(f);
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(seq);
}

#[test]
fn a_non_utf8_obj_names_its_line() {
    let dir = std::env::temp_dir().join(format!("meshseq-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let frame = b"v 0 0 0\nv 1 0 0\n# caf\xe9\nv 0 1 0\nf 1 2 3\n";
    for k in 0..2 {
        std::fs::write(dir.join(format!("f{k}.obj")), frame).unwrap();
    }
    let path = std::ffi::CString::new(dir.to_str().unwrap()).unwrap();
    let mut out = ptr::null_mut();
    let s = meshseq_sequence_read_obj_dir(path.as_ptr(), ptr::null(), ptr::null(), &mut out);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(s, MESHSEQ_ERR_PARSE, "{}", last_message());
    let m = last_message();
    assert!(m.contains("f0.obj:3:") && m.contains("UTF-8"), "{m}");
}

#[test]
fn a_tiny_kappa_is_named_in_the_factorisation_error() {
    let seq = grid_3x3();
    let session = grid_session(seq);
    let roi = [1u32, 4, 7];
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, roi.as_ptr(), 3),
        MESHSEQ_OK
    );
    let mut o = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
    assert_eq!(meshseq_arap_options_default(o.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised just above.
    let mut o = unsafe { o.assume_init() };
    o.kappa = 1e-300;
    assert_eq!(meshseq_arap_set_options(session, &o), MESHSEQ_OK);
    let s = meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut());
    assert_eq!(s, MESHSEQ_ERR_NOT_POSITIVE_DEFINITE, "{}", last_message());
    let m = last_message();
    assert!(
        m.contains("kappa = 1e-300") && m.contains("too small"),
        "{m}"
    );
    meshseq_arap_free(session);
    meshseq_sequence_free(seq);
}
