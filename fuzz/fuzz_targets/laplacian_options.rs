//! The operator on small arbitrary sequences with arbitrary options, through
//! the C entry points: a valid sequence either gives a Laplacian whose every
//! stored value is finite, or a named error — never a crash or an internal error.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq_capi::laplacian::*;
use meshseq_capi::sequence::*;
use meshseq_capi::status::*;

#[derive(Arbitrary, Debug)]
struct Input {
    n_vertices: u8,
    n_frames: u8,
    triangles: Vec<[u8; 3]>,
    coords: Vec<i16>,
    beta_exponent: i8,
    beta_raw: Option<f64>,
    spatial_dual: u8,
    quadrature: u8,
    nodes: u8,
    tolerance_exponent: i8,
    skip: bool,
}

fuzz_target!(|input: Input| {
    let v = 3 + input.n_vertices as usize % 8;
    let k = 2 + input.n_frames as usize % 3;
    let tris: Vec<u32> = input
        .triangles
        .iter()
        .take(16)
        .flatten()
        .map(|&i| (i as usize % v) as u32)
        .collect();
    let f = tris.len() / 3;
    let coords: Vec<f64> = (0..v * k * 3)
        .map(|i| {
            f64::from(
                *input
                    .coords
                    .get(i % input.coords.len().max(1))
                    .unwrap_or(&1),
            ) / 64.0
        })
        .collect();
    let mut sopts = meshseq_sequence_options {
        struct_size: 0,
        degenerate_policy: 0,
    };
    meshseq_sequence_options_default(&mut sopts);
    sopts.degenerate_policy = u32::from(input.skip);
    let mut seq = std::ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        v,
        f,
        k,
        tris.as_ptr(),
        coords.as_ptr(),
        std::ptr::null(),
        &sopts,
        &mut seq,
    );
    assert_ne!(s, MESHSEQ_ERR_INTERNAL);
    if s != MESHSEQ_OK {
        return;
    }
    let mut opts = std::mem::MaybeUninit::<meshseq_laplacian_options>::uninit();
    meshseq_laplacian_options_default(opts.as_mut_ptr());
    // SAFETY: initialised by meshseq_laplacian_options_default.
    let mut opts = unsafe { opts.assume_init() };
    opts.beta = input
        .beta_raw
        .unwrap_or(10f64.powi(i32::from(input.beta_exponent % 13)));
    opts.spatial_dual = u32::from(input.spatial_dual % 3);
    opts.quadrature = u32::from(input.quadrature % 3);
    opts.quadrature_nodes = u32::from(input.nodes % 18);
    opts.quadrature_tolerance =
        10f64.powi(-i32::from(input.tolerance_exponent.unsigned_abs() % 16));
    opts.degenerate_policy = u32::from(input.skip);
    let mut lap = std::ptr::null_mut();
    let s = meshseq_laplacian_new(seq, &opts, &mut lap);
    meshseq_sequence_free(seq);
    assert_ne!(s, MESHSEQ_ERR_INTERNAL);
    if s != MESHSEQ_OK {
        assert!(lap.is_null());
        return;
    }
    for matrix in [
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_MATRIX_SYMMETRIC,
        MESHSEQ_MATRIX_UNSYMMETRIC,
    ] {
        let mut view = meshseq_sparse_view {
            n: 0,
            nnz: 0,
            indptr: std::ptr::null(),
            indices: std::ptr::null(),
            values: std::ptr::null(),
        };
        assert_eq!(
            meshseq_laplacian_view(lap, matrix, MESHSEQ_FORMAT_CSR, &mut view),
            MESHSEQ_OK
        );
        // SAFETY: the view is valid while `lap` lives and has `nnz` values.
        let values = unsafe { std::slice::from_raw_parts(view.values, view.nnz) };
        assert!(
            values.iter().all(|x| x.is_finite()),
            "non-finite entry in matrix {matrix}: {opts:?}"
        );
    }
    meshseq_laplacian_free(lap);
});
