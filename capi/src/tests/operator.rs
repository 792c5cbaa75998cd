//! The Laplacian and factor handles through the C ABI: exports, views and
//! products agree with the Rust-side matrices; errors are named; handles
//! outlive their parents.

use std::ptr;
use std::sync::Arc;

use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;
use meshseq::{Laplacian, LaplacianOptions};

use super::support::{last_message, sequence_handle};

fn bar_sequence() -> (*mut meshseq_sequence, Arc<meshseq::MeshSequence>) {
    let bar = BarShape {
        n_around: 8,
        n_along: 6,
        ..BarShape::default()
    };
    let seq = bar.bending_sequence(4, 0.8).unwrap();
    (sequence_handle(&seq), Arc::new(seq))
}

fn new_laplacian(
    seq: *const meshseq_sequence,
    beta: f64,
) -> (meshseq_status, *mut meshseq_laplacian) {
    let mut opts = meshseq_laplacian_options_zeroed();
    assert_eq!(meshseq_laplacian_options_default(&mut opts), MESHSEQ_OK);
    opts.beta = beta;
    let mut out = ptr::null_mut();
    (meshseq_laplacian_new(seq, &opts, &mut out), out)
}

fn meshseq_laplacian_options_zeroed() -> meshseq_laplacian_options {
    meshseq_laplacian_options {
        struct_size: 0,
        beta: 0.0,
        spatial_dual: 0,
        quadrature: 0,
        quadrature_tolerance: 0.0,
        quadrature_nodes: 0,
        degenerate_policy: 0,
        weighting: 0,
        gaussian_sigma: 0.0,
        gaussian_radius: 0,
        beta_relative: 0.0,
    }
}

#[test]
fn exports_and_views_match_the_rust_matrices() {
    let (cseq, seq) = bar_sequence();
    let (s, lap) = new_laplacian(cseq, 2.0);
    assert_eq!(s, MESHSEQ_OK);
    // Freeing the sequence first is safe: the Laplacian keeps what it needs.
    meshseq_sequence_free(cseq);
    let opts = LaplacianOptions {
        beta: 2.0,
        ..LaplacianOptions::default()
    };
    let rust = Laplacian::new(seq.clone(), &opts).unwrap();
    let (mut n, mut nnz, mut bnnz) = (0, 0, 0);
    assert_eq!(
        meshseq_laplacian_dims(
            lap,
            ptr::null_mut(),
            ptr::null_mut(),
            &mut n,
            &mut nnz,
            &mut bnnz
        ),
        MESHSEQ_OK
    );
    assert_eq!((n, nnz), (rust.n(), rust.stiffness().nnz()));
    let (v, e) = (seq.n_vertices(), seq.connectivity().n_edges());
    assert_eq!(bnnz, v + 2 * e);

    for (matrix, m) in [
        (MESHSEQ_MATRIX_STIFFNESS, rust.stiffness()),
        (MESHSEQ_MATRIX_SYMMETRIC, rust.symmetric()),
        (MESHSEQ_MATRIX_UNSYMMETRIC, rust.unsymmetric()),
    ] {
        let dense = m.to_dense();
        for format in [MESHSEQ_FORMAT_CSR, MESHSEQ_FORMAT_CSC] {
            let mut indptr = vec![0usize; n + 1];
            let mut indices = vec![0u32; nnz];
            let mut values = vec![0.0; nnz];
            let s = meshseq_laplacian_export(
                lap,
                matrix,
                format,
                indptr.as_mut_ptr(),
                n + 1,
                indices.as_mut_ptr(),
                nnz,
                values.as_mut_ptr(),
                nnz,
            );
            assert_eq!(s, MESHSEQ_OK);
            // Rebuild densely from the exported arrays and compare entry by entry.
            let mut rebuilt = vec![0.0; n * n];
            for a in 0..n {
                for p in indptr[a]..indptr[a + 1] {
                    let b = indices[p] as usize;
                    let (i, j) = if format == MESHSEQ_FORMAT_CSR {
                        (a, b)
                    } else {
                        (b, a)
                    };
                    rebuilt[i * n + j] = values[p];
                }
            }
            assert_eq!(rebuilt, dense, "matrix {matrix} format {format}");
            let mut view = meshseq_sparse_view {
                n: 0,
                nnz: 0,
                indptr: ptr::null(),
                indices: ptr::null(),
                values: ptr::null(),
            };
            assert_eq!(
                meshseq_laplacian_view(lap, matrix, format, &mut view),
                MESHSEQ_OK
            );
            assert_eq!((view.n, view.nnz), (n, nnz));
            // SAFETY: the view is valid while `lap` lives, with the sizes it states.
            let (vp, vi, vv) = unsafe {
                (
                    std::slice::from_raw_parts(view.indptr, n + 1),
                    std::slice::from_raw_parts(view.indices, nnz),
                    std::slice::from_raw_parts(view.values, nnz),
                )
            };
            assert_eq!((vp, vi, vv), (&indptr[..], &indices[..], &values[..]));
        }
        // apply agrees with an explicit dense product.
        let x: Vec<f64> = (0..2 * n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let mut y = vec![0.0; 2 * n];
        assert_eq!(
            meshseq_laplacian_apply(lap, matrix, x.as_ptr(), y.as_mut_ptr(), 2),
            MESHSEQ_OK
        );
        for c in 0..2 {
            for i in 0..n {
                let want: f64 = (0..n).map(|j| dense[i * n + j] * x[c * n + j]).sum();
                assert!(
                    (y[c * n + i] - want).abs() <= 1e-12 * (1.0 + want.abs()),
                    "matrix {matrix}"
                );
            }
        }
    }
    let mut mass = vec![0.0; n];
    assert_eq!(
        meshseq_laplacian_mass(lap, mass.as_mut_ptr(), n),
        MESHSEQ_OK
    );
    assert_eq!(mass, rust.mass());
    let k = seq.n_frames();
    let mut w = vec![0.0; k * e];
    assert_eq!(
        meshseq_laplacian_spatial_weights(lap, w.as_mut_ptr(), w.len()),
        MESHSEQ_OK
    );
    assert_eq!(w, rust.spatial_weights());
    let mut wt = vec![0.0; (k - 1) * v];
    assert_eq!(
        meshseq_laplacian_temporal_weights(lap, wt.as_mut_ptr(), wt.len()),
        MESHSEQ_OK
    );
    assert_eq!(wt, rust.temporal_weights());
    let mut d = vec![0.0; v];
    assert_eq!(
        meshseq_laplacian_temporal_block(lap, 1, d.as_mut_ptr(), v),
        MESHSEQ_OK
    );
    assert_eq!(d, rust.temporal_block(1));
    assert_eq!(
        meshseq_laplacian_temporal_block(lap, k - 1, d.as_mut_ptr(), v),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    let block = rust.spatial_block(2);
    let (mut bp, mut bi, mut bv) = (vec![0usize; v + 1], vec![0u32; bnnz], vec![0.0; bnnz]);
    let s = meshseq_laplacian_spatial_block(
        lap,
        2,
        bp.as_mut_ptr(),
        v + 1,
        bi.as_mut_ptr(),
        bnnz,
        bv.as_mut_ptr(),
        bnnz,
    );
    assert_eq!(s, MESHSEQ_OK);
    assert_eq!(
        (&bp[..], &bi[..], &bv[..]),
        (
            block.pattern().indptr(),
            block.pattern().indices(),
            block.values()
        )
    );
    meshseq_laplacian_free(lap);
}

#[test]
fn bad_options_and_buffers_are_named_errors() {
    let (cseq, _) = bar_sequence();
    for beta in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let sentinel = std::ptr::dangling_mut::<meshseq_laplacian>();
        let mut opts = meshseq_laplacian_options_zeroed();
        meshseq_laplacian_options_default(&mut opts);
        opts.beta = beta;
        let mut out = sentinel;
        assert_eq!(
            meshseq_laplacian_new(cseq, &opts, &mut out),
            MESHSEQ_ERR_INVALID_ARGUMENT
        );
        assert_eq!(out, sentinel);
        assert!(last_message().contains("beta"), "{}", last_message());
    }
    let mut opts = meshseq_laplacian_options_zeroed();
    meshseq_laplacian_options_default(&mut opts);
    opts.quadrature = MESHSEQ_QUADRATURE_FIXED;
    opts.quadrature_nodes = 17;
    let mut out = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(cseq, &opts, &mut out),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    opts.quadrature_nodes = 4;
    opts.spatial_dual = 9;
    assert_eq!(
        meshseq_laplacian_new(cseq, &opts, &mut out),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("spatial_dual is 9"));

    let (s, lap) = new_laplacian(cseq, 1.0);
    assert_eq!(s, MESHSEQ_OK);
    let (mut n, mut nnz) = (0, 0);
    meshseq_laplacian_dims(
        lap,
        ptr::null_mut(),
        ptr::null_mut(),
        &mut n,
        &mut nnz,
        ptr::null_mut(),
    );
    let mut indptr = vec![7usize; n + 1];
    let mut indices = vec![7u32; nnz];
    let mut values = vec![7.0; nnz - 1];
    let s = meshseq_laplacian_export(
        lap,
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_FORMAT_CSR,
        indptr.as_mut_ptr(),
        n + 1,
        indices.as_mut_ptr(),
        nnz,
        values.as_mut_ptr(),
        nnz - 1,
    );
    assert_eq!(s, MESHSEQ_ERR_BUFFER_TOO_SMALL);
    assert!(indptr.iter().all(|&x| x == 7) && indices.iter().all(|&x| x == 7));
    let x = vec![1.0; n];
    let mut y = vec![0.0; n];
    assert_eq!(
        meshseq_laplacian_apply(lap, 5, x.as_ptr(), y.as_mut_ptr(), 1),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert_eq!(
        meshseq_laplacian_apply(lap, 0, x.as_ptr(), ptr::null_mut(), 1),
        MESHSEQ_ERR_NULL_ARGUMENT
    );
    assert_eq!(
        meshseq_laplacian_apply(lap, 0, y.as_ptr(), y.as_mut_ptr(), 1),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("overlap"));
    meshseq_laplacian_free(lap);
    meshseq_laplacian_free(ptr::null_mut());
    meshseq_sequence_free(cseq);
}

#[test]
fn factor_solves_and_refactors_through_the_c_api() {
    let (cseq, _) = bar_sequence();
    let (s, lap) = new_laplacian(cseq, 1.0);
    assert_eq!(s, MESHSEQ_OK);
    let mut n = 0;
    meshseq_laplacian_dims(
        lap,
        ptr::null_mut(),
        ptr::null_mut(),
        &mut n,
        ptr::null_mut(),
        ptr::null_mut(),
    );

    // alpha = 0 and no d: singular (constants are in the kernel), a named error.
    let mut sys = meshseq_system_default_value();
    let mut out = ptr::null_mut();
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut out),
        MESHSEQ_ERR_NOT_POSITIVE_DEFINITE
    );
    assert!(last_message().contains("frame"), "{}", last_message());
    assert!(out.is_null());

    sys.alpha = 1.0;
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut out),
        MESHSEQ_OK
    );
    let b: Vec<f64> = (0..4 * n).map(|i| (i % 17) as f64 / 17.0).collect();
    let mut x = vec![0.0; 4 * n];
    assert_eq!(
        meshseq_factor_solve_into(out, b.as_ptr(), x.as_mut_ptr(), 4),
        MESHSEQ_OK
    );
    // Residual of (M - W) x = b, with the product through the Laplacian handle.
    let mut wx = vec![0.0; 4 * n];
    assert_eq!(
        meshseq_laplacian_apply(
            lap,
            MESHSEQ_MATRIX_STIFFNESS,
            x.as_ptr(),
            wx.as_mut_ptr(),
            4
        ),
        MESHSEQ_OK
    );
    let mut mass = vec![0.0; n];
    meshseq_laplacian_mass(lap, mass.as_mut_ptr(), n);
    let (mut r2, mut b2) = (0.0, 0.0);
    for c in 0..4 {
        for i in 0..n {
            let r = mass[i] * x[c * n + i] - wx[c * n + i] - b[c * n + i];
            r2 += r * r;
            b2 += b[c * n + i] * b[c * n + i];
        }
    }
    assert!(
        (r2 / b2).sqrt() < 1e-10,
        "relative residual {}",
        (r2 / b2).sqrt()
    );

    // Refactor with another alpha equals a fresh factorisation.
    let mut re = ptr::null_mut();
    assert_eq!(
        meshseq_factor_refactor(out, 2.0, ptr::null(), &mut re),
        MESHSEQ_OK
    );
    sys.alpha = 2.0;
    let mut fresh = ptr::null_mut();
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut fresh),
        MESHSEQ_OK
    );
    let (mut x1, mut x2) = (vec![0.0; n], vec![0.0; n]);
    meshseq_factor_solve_into(re, b.as_ptr(), x1.as_mut_ptr(), 1);
    meshseq_factor_solve_into(fresh, b.as_ptr(), x2.as_mut_ptr(), 1);
    assert_eq!(x1, x2);
    assert_eq!(
        meshseq_factor_solve_into(re, b.as_ptr(), x1.as_mut_ptr(), 0),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    meshseq_factor_free(re);
    meshseq_factor_free(fresh);
    // The factor outlives the Laplacian and the sequence.
    meshseq_laplacian_free(lap);
    meshseq_sequence_free(cseq);
    assert_eq!(
        meshseq_factor_solve_into(out, b.as_ptr(), x.as_mut_ptr(), 4),
        MESHSEQ_OK
    );
    meshseq_factor_free(out);
    meshseq_factor_free(ptr::null_mut());
}

fn meshseq_system_default_value() -> meshseq_system {
    let mut s = std::mem::MaybeUninit::<meshseq_system>::uninit();
    assert_eq!(meshseq_system_default(s.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: meshseq_system_default initialised every field.
    unsafe { s.assume_init() }
}
