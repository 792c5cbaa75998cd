//! The weighting options through the C ABI: defaults, the operator and ARAP
//! round trip against the Rust side, shorter (older) structs keep the
//! defaults, bad values are errors naming the field, the band accessors.

use std::mem::{MaybeUninit, offset_of, size_of};
use std::ptr;
use std::sync::Arc;

use crate::arap::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;
use meshseq::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, Weighting};

use super::support::{last_message, sequence_handle};

fn bar() -> (*mut meshseq_sequence, Arc<MeshSequence>) {
    let shape = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let seq = shape.bending_sequence(5, 1.0).unwrap();
    (sequence_handle(&seq), Arc::new(seq))
}

fn laplacian_defaults() -> meshseq_laplacian_options {
    let mut o = MaybeUninit::<meshseq_laplacian_options>::uninit();
    assert_eq!(
        meshseq_laplacian_options_default(o.as_mut_ptr()),
        MESHSEQ_OK
    );
    // SAFETY: initialised by meshseq_laplacian_options_default.
    unsafe { o.assume_init() }
}

fn arap_defaults() -> meshseq_arap_options {
    let mut o = MaybeUninit::<meshseq_arap_options>::uninit();
    assert_eq!(meshseq_arap_options_default(o.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised by meshseq_arap_options_default.
    unsafe { o.assume_init() }
}

fn new_laplacian(
    seq: *const meshseq_sequence,
    opts: &meshseq_laplacian_options,
) -> Result<*mut meshseq_laplacian, (meshseq_status, String)> {
    let mut out = ptr::null_mut();
    match meshseq_laplacian_new(seq, opts, &mut out) {
        MESHSEQ_OK => Ok(out),
        s => {
            assert!(out.is_null(), "output written on failure");
            Err((s, last_message()))
        }
    }
}

/// W as (indptr, indices, values) copied through the C API.
fn stiffness(lap: *const meshseq_laplacian) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
    let (mut n, mut nnz) = (0, 0);
    let s = meshseq_laplacian_dims(
        lap,
        ptr::null_mut(),
        ptr::null_mut(),
        &mut n,
        &mut nnz,
        ptr::null_mut(),
    );
    assert_eq!(s, MESHSEQ_OK);
    let (mut p, mut i, mut x) = (vec![0; n + 1], vec![0; nnz], vec![0.0; nnz]);
    let s = meshseq_laplacian_export(
        lap,
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_FORMAT_CSR,
        p.as_mut_ptr(),
        p.len(),
        i.as_mut_ptr(),
        i.len(),
        x.as_mut_ptr(),
        x.len(),
    );
    assert_eq!(s, MESHSEQ_OK);
    (p, i, x)
}

#[test]
fn defaults_are_dec_with_sigma_one_and_radius_two() {
    let l = laplacian_defaults();
    assert_eq!(
        (l.weighting, l.gaussian_sigma, l.gaussian_radius),
        (MESHSEQ_WEIGHTING_DEC, 1.0, 2)
    );
    let a = arap_defaults();
    assert_eq!(
        (a.weighting, a.gaussian_sigma, a.gaussian_radius),
        (MESHSEQ_WEIGHTING_DEC, 1.0, 2)
    );
    assert_eq!(l.struct_size, size_of::<meshseq_laplacian_options>());
    assert_eq!(a.struct_size, size_of::<meshseq_arap_options>());
}

#[test]
fn the_operator_round_trips_with_each_weighting() {
    let (cseq, seq) = bar();
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let cases = [
        (MESHSEQ_WEIGHTING_DEC, Weighting::Dec),
        (MESHSEQ_WEIGHTING_UNIFORM, Weighting::Uniform),
        (
            MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME,
            Weighting::UniformGaussianTime {
                sigma: 0.6,
                radius: 3,
            },
        ),
    ];
    for (code, weighting) in cases {
        let mut o = laplacian_defaults();
        o.weighting = code;
        o.gaussian_sigma = 0.6;
        o.gaussian_radius = 3;
        let lap = new_laplacian(cseq, &o).unwrap();
        let rust = Laplacian::new(
            seq.clone(),
            &LaplacianOptions {
                weighting,
                ..LaplacianOptions::default()
            },
        )
        .unwrap();
        let (p, i, x) = stiffness(lap);
        assert_eq!(p, rust.pattern().indptr());
        assert_eq!(i, rust.pattern().indices());
        assert_eq!(x, rust.stiffness().values());
        let (mut radius, mut n_temporal) = (0, 0);
        assert_eq!(
            meshseq_laplacian_band(lap, &mut radius, &mut n_temporal),
            MESHSEQ_OK
        );
        let want_radius = weighting.radius();
        assert_eq!(radius, want_radius);
        assert_eq!(
            n_temporal,
            v * (1..=want_radius).map(|d| k - d).sum::<usize>()
        );
        let mut wt = vec![0.0; n_temporal];
        assert_eq!(
            meshseq_laplacian_temporal_weights(lap, wt.as_mut_ptr(), wt.len()),
            MESHSEQ_OK
        );
        assert_eq!(wt, rust.temporal_weights());
        let mut block = vec![0.0; v];
        for d in 1..=radius {
            for first in 0..k - d {
                let s = meshseq_laplacian_temporal_band_block(
                    lap,
                    first,
                    d,
                    block.as_mut_ptr(),
                    block.len(),
                );
                assert_eq!(s, MESHSEQ_OK);
                assert_eq!(block, rust.temporal_block_at(first, d));
            }
        }
        assert_eq!(
            meshseq_laplacian_temporal_block(lap, 1, block.as_mut_ptr(), v),
            MESHSEQ_OK
        );
        assert_eq!(block, rust.temporal_block(1));
        // Offsets outside the band and blocks past the last frame are named errors.
        for (first, d) in [(0, 0), (0, radius + 1), (k - radius, radius)] {
            let before = block.clone();
            let s = meshseq_laplacian_temporal_band_block(lap, first, d, block.as_mut_ptr(), v);
            assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT, "({first}, {d})");
            assert!(
                last_message().contains("offset") || last_message().contains("interval"),
                "{}",
                last_message()
            );
            assert_eq!(block, before);
        }
        // A buffer sized for one offset is too small for a wider band.
        if radius > 1 {
            let mut short = vec![7.0; (k - 1) * v];
            let s = meshseq_laplacian_temporal_weights(lap, short.as_mut_ptr(), short.len());
            assert_eq!(s, MESHSEQ_ERR_BUFFER_TOO_SMALL);
            assert!(short.iter().all(|&x| x == 7.0));
        }
        meshseq_laplacian_free(lap);
    }
    meshseq_sequence_free(cseq);
}

#[test]
fn shorter_structs_keep_the_default_weighting() {
    let (cseq, seq) = bar();
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let reference = new_laplacian(cseq, &laplacian_defaults()).unwrap();
    // An older caller's struct ends before `weighting`: whatever follows in
    // memory is not read.
    let mut o = laplacian_defaults();
    o.struct_size = offset_of!(meshseq_laplacian_options, weighting);
    o.weighting = 77;
    o.gaussian_sigma = f64::NAN;
    o.gaussian_radius = 0;
    let old = new_laplacian(cseq, &o).unwrap();
    assert_eq!(stiffness(old), stiffness(reference));
    // A struct ending after `weighting` reads it, and the defaults of sigma and radius.
    let mut o = laplacian_defaults();
    o.struct_size = offset_of!(meshseq_laplacian_options, gaussian_sigma);
    o.weighting = MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME;
    o.gaussian_sigma = f64::NAN;
    o.gaussian_radius = 0;
    let partial = new_laplacian(cseq, &o).unwrap();
    let mut full = laplacian_defaults();
    full.weighting = MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME;
    let defaults = new_laplacian(cseq, &full).unwrap();
    assert_eq!(stiffness(partial), stiffness(defaults));
    for lap in [reference, old, partial, defaults] {
        meshseq_laplacian_free(lap);
    }

    // The same for ARAP: a short struct is a DEC session.
    let mut short = arap_defaults();
    short.struct_size = offset_of!(meshseq_arap_options, weighting);
    short.weighting = 77;
    let mut uniform = arap_defaults();
    uniform.weighting = MESHSEQ_WEIGHTING_UNIFORM;
    let positions = |opts: &meshseq_arap_options| {
        let mut s = ptr::null_mut();
        assert_eq!(meshseq_arap_new(cseq, opts, &mut s), MESHSEQ_OK);
        lift_frame_two(s, v, k)
    };
    let dec = positions(&arap_defaults());
    assert_eq!(positions(&short), dec);
    assert_ne!(positions(&uniform), dec);
    meshseq_sequence_free(cseq);
}

/// Frame 2 of the rest sequence (`v` vertices, `k` frames) moved up by 0.2 as
/// the key frame, deformed; the result, `k*v*3` doubles (the session is freed).
fn lift_frame_two(session: *mut meshseq_arap, v: usize, k: usize) -> Vec<f64> {
    let mut out = vec![0.0; k * v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    let frame: Vec<f64> = out[2 * v * 3..3 * v * 3]
        .chunks_exact(3)
        .flat_map(|p| [p[0], p[1] + 0.2, p[2]])
        .collect();
    assert_eq!(
        meshseq_arap_add_key_frame_positions_f64(session, 2, frame.as_ptr()),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    meshseq_arap_free(session);
    out
}

#[test]
fn arap_sessions_round_trip_with_each_weighting() {
    let (cseq, seq) = bar();
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    for (code, weighting) in [
        (MESHSEQ_WEIGHTING_DEC, Weighting::Dec),
        (MESHSEQ_WEIGHTING_UNIFORM, Weighting::Uniform),
        (
            MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME,
            Weighting::UniformGaussianTime {
                sigma: 1.5,
                radius: 3,
            },
        ),
    ] {
        let mut o = arap_defaults();
        o.weighting = code;
        o.gaussian_sigma = 1.5;
        o.gaussian_radius = 3;
        let mut session = ptr::null_mut();
        assert_eq!(meshseq_arap_new(cseq, &o, &mut session), MESHSEQ_OK);
        let from_c = lift_frame_two(session, v, k);
        let mut rust = ArapSession::new(
            seq.clone(),
            ArapOptions {
                weighting,
                ..ArapOptions::default()
            },
        )
        .unwrap();
        let lifted = seq
            .frame(2)
            .iter()
            .map(|p| [p[0], p[1] + 0.2, p[2]])
            .collect();
        rust.add_key_frame(KeyFrame::Frame {
            frame: 2,
            positions: lifted,
        })
        .unwrap();
        rust.deform(None).unwrap();
        assert_eq!(from_c, rust.positions().as_flattened(), "{weighting:?}");

        // A session on a Laplacian needs the same weighting.
        let mut lo = laplacian_defaults();
        lo.weighting = code;
        lo.gaussian_sigma = 1.5;
        lo.gaussian_radius = 3;
        let lap = new_laplacian(cseq, &lo).unwrap();
        let mut s = ptr::null_mut();
        assert_eq!(meshseq_arap_new_with_laplacian(lap, &o, &mut s), MESHSEQ_OK);
        assert_eq!(lift_frame_two(s, v, k), from_c);
        let mut other = o;
        other.weighting = (code + 1) % 3;
        let mut s = ptr::null_mut();
        assert_eq!(
            meshseq_arap_new_with_laplacian(lap, &other, &mut s),
            MESHSEQ_ERR_INVALID_ARGUMENT
        );
        assert!(s.is_null());
        assert!(last_message().contains("weighting"), "{}", last_message());
        // ... and cannot change it later.
        let mut s = ptr::null_mut();
        assert_eq!(meshseq_arap_new(cseq, &o, &mut s), MESHSEQ_OK);
        assert_eq!(
            meshseq_arap_set_options(s, &other),
            MESHSEQ_ERR_INVALID_ARGUMENT
        );
        assert!(last_message().contains("weighting"), "{}", last_message());
        meshseq_arap_free(s);
        meshseq_laplacian_free(lap);
    }
    meshseq_sequence_free(cseq);
}

#[test]
fn bad_weighting_values_name_the_field() {
    let (cseq, _) = bar();
    let gaussian = |sigma: f64, radius: u32| {
        let mut o = laplacian_defaults();
        o.weighting = MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME;
        o.gaussian_sigma = sigma;
        o.gaussian_radius = radius;
        o
    };
    let mut cases = vec![];
    let mut bad_kind = laplacian_defaults();
    bad_kind.weighting = 3;
    cases.push((bad_kind, "options.weighting is 3"));
    for sigma in [0.0, -2.0, f64::NAN, f64::INFINITY] {
        cases.push((gaussian(sigma, 2), "options.gaussian_sigma"));
    }
    cases.push((gaussian(1.0, 0), "options.gaussian_radius is 0"));
    for (o, want) in &cases {
        let (s, message) = new_laplacian(cseq, o).unwrap_err();
        assert_eq!(s, MESHSEQ_ERR_INVALID_ARGUMENT);
        assert!(message.contains(want), "{message} lacks {want}");
    }
    // Sigma and radius are read for the Gaussian weighting only.
    let mut ignored = laplacian_defaults();
    ignored.weighting = MESHSEQ_WEIGHTING_UNIFORM;
    ignored.gaussian_sigma = f64::NAN;
    ignored.gaussian_radius = 0;
    meshseq_laplacian_free(new_laplacian(cseq, &ignored).unwrap());

    let mut a = arap_defaults();
    a.weighting = MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME;
    a.gaussian_sigma = -1.0;
    let mut s = ptr::null_mut();
    assert_eq!(
        meshseq_arap_new(cseq, &a, &mut s),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(s.is_null());
    assert!(last_message().contains("options.gaussian_sigma"));
    a.gaussian_sigma = 1.0;
    a.gaussian_radius = 0;
    assert_eq!(
        meshseq_arap_new(cseq, &a, &mut s),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("options.gaussian_radius"));
    a.weighting = 9;
    assert_eq!(
        meshseq_arap_new(cseq, &a, &mut s),
        MESHSEQ_ERR_INVALID_ARGUMENT
    );
    assert!(last_message().contains("options.weighting is 9"));
    meshseq_sequence_free(cseq);
}
