//! Factorisation through the C entry points with arbitrary alpha, d (full or
//! as index/weight pairs), free sets and options, then solves, held
//! right-hand sides and a refactor: every call returns a named status (never
//! an internal error), and every solve of a successful factor is finite.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use meshseq_capi::factor::*;
use meshseq_capi::laplacian::*;
use meshseq_capi::sequence::*;
use meshseq_capi::status::*;
use meshseq::BarShape;

#[derive(Arbitrary, Debug)]
enum Number {
    Exponent(i8),
    Raw(f64),
    Zero,
}

impl Number {
    fn value(&self) -> f64 {
        match *self {
            Number::Exponent(e) => 10f64.powi(i32::from(e % 40)),
            Number::Raw(x) => x,
            Number::Zero => 0.0,
        }
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    mesh: u8,
    beta_exponent: i8,
    alpha: Number,
    full_d: Option<Vec<Number>>,
    pairs: Vec<(u16, Number)>,
    free: Option<Vec<u16>>,
    sort_free: bool,
    ordering: u8,
    supernodal: u8,
    parallel: u8,
    nrhs: u8,
    rhs: Vec<i8>,
    refactor_alpha: Number,
}

/// A tetrahedron over two frames, or a small bending bar.
fn mesh(which: u8) -> (usize, usize, Vec<u32>, Vec<f64>) {
    if which % 2 == 0 {
        let tris = vec![0, 1, 2, 0, 3, 1, 1, 3, 2, 0, 2, 3];
        let p0 = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
        let pos = p0
            .iter()
            .copied()
            .chain(p0.iter().map(|x| 1.5 * x))
            .collect();
        (4, 2, tris, pos)
    } else {
        let bar = BarShape {
            n_around: 3 + (which as usize / 2) % 3,
            n_along: 2 + (which as usize / 6) % 3,
            ..BarShape::default()
        };
        let k = 2 + (which as usize / 18) % 3;
        let s = bar.bending_sequence(k, 1.0).unwrap();
        let tris = s.connectivity().triangles().as_flattened().to_vec();
        (
            s.n_vertices(),
            k,
            tris,
            s.positions().as_flattened().to_vec(),
        )
    }
}

fuzz_target!(|input: Input| {
    let (v, k, tris, pos) = mesh(input.mesh);
    let mut seq = std::ptr::null_mut();
    let s = meshseq_sequence_new_f64(
        v,
        tris.len() / 3,
        k,
        tris.as_ptr(),
        pos.as_ptr(),
        std::ptr::null(),
        std::ptr::null(),
        &mut seq,
    );
    assert_eq!(s, MESHSEQ_OK);
    let mut lopts = std::mem::MaybeUninit::<meshseq_laplacian_options>::uninit();
    meshseq_laplacian_options_default(lopts.as_mut_ptr());
    // SAFETY: initialised by meshseq_laplacian_options_default.
    let mut lopts = unsafe { lopts.assume_init() };
    lopts.beta = 10f64.powi(i32::from(input.beta_exponent % 13));
    let mut lap = std::ptr::null_mut();
    let s = meshseq_laplacian_new(seq, &lopts, &mut lap);
    meshseq_sequence_free(seq);
    assert_eq!(s, MESHSEQ_OK);
    let n = v * k;

    let full: Option<Vec<f64>> = input.full_d.as_ref().map(|d| {
        (0..n)
            .map(|i| d.get(i).map_or(0.0, Number::value))
            .collect()
    });
    let indices: Vec<u32> = input
        .pairs
        .iter()
        .take(64)
        .map(|(i, _)| u32::from(*i) % (n as u32 + 2))
        .collect();
    let weights: Vec<f64> = input
        .pairs
        .iter()
        .take(64)
        .map(|(_, w)| w.value())
        .collect();
    let free: Option<Vec<u32>> = input.free.as_ref().map(|f| {
        let mut f: Vec<u32> = f
            .iter()
            .take(256)
            .map(|&u| u32::from(u) % (n as u32 + 1))
            .collect();
        if input.sort_free {
            f.sort_unstable();
            f.dedup();
        }
        f
    });
    let mut sys = meshseq_system::default();
    meshseq_system_default(&mut sys);
    sys.alpha = input.alpha.value();
    if let Some(d) = &full {
        sys.diagonal = d.as_ptr();
    }
    if !indices.is_empty() {
        sys.diagonal_indices = indices.as_ptr();
        sys.diagonal_weights = weights.as_ptr();
        sys.n_diagonal_entries = indices.len();
    }
    if let Some(f) = &free {
        sys.free = f.as_ptr();
        sys.n_free = f.len();
    }
    let mut fopts = meshseq_factor_options {
        struct_size: 0,
        ordering: 0,
        supernodal: 0,
        parallel: 0,
    };
    meshseq_factor_options_default(&mut fopts);
    fopts.ordering = u32::from(input.ordering % 4);
    fopts.supernodal = u32::from(input.supernodal % 3);
    fopts.parallel = u32::from(input.parallel % 3);
    let mut factor = std::ptr::null_mut();
    let s = meshseq_factor_new(lap, &sys, &fopts, &mut factor);
    assert_ne!(s, MESHSEQ_ERR_INTERNAL);
    if s != MESHSEQ_OK {
        assert!(factor.is_null());
        meshseq_laplacian_free(lap);
        return;
    }
    let (mut n_free, mut n_total) = (0, 0);
    assert_eq!(
        meshseq_factor_dims(factor, &mut n_free, &mut n_total, std::ptr::null_mut()),
        MESHSEQ_OK
    );
    assert_eq!(n_total, n);
    let nrhs = 1 + input.nrhs as usize % 3;
    let b: Vec<f64> = (0..n_free * nrhs)
        .map(|i| f64::from(*input.rhs.get(i % input.rhs.len().max(1)).unwrap_or(&1)))
        .collect();
    let mut held = b.clone();
    let x_full: Vec<f64> = (0..n * nrhs).map(|i| (i % 7) as f64 - 3.0).collect();
    assert_eq!(
        meshseq_factor_held_rhs(factor, x_full.as_ptr(), held.as_mut_ptr(), nrhs),
        MESHSEQ_OK
    );
    assert!(held.iter().all(|x| x.is_finite()));
    let mut x = vec![0.0; n_free * nrhs];
    let s = meshseq_factor_solve_into(factor, held.as_ptr(), x.as_mut_ptr(), nrhs);
    assert_eq!(s, MESHSEQ_OK);
    assert!(
        x.iter().all(|v| v.is_finite()),
        "non-finite solve: {input:?}"
    );
    let mut re = std::ptr::null_mut();
    let s = meshseq_factor_refactor(
        factor,
        input.refactor_alpha.value(),
        full.as_ref().map_or(std::ptr::null(), |d| d.as_ptr()),
        &mut re,
    );
    assert_ne!(s, MESHSEQ_ERR_INTERNAL);
    if s == MESHSEQ_OK {
        let s = meshseq_factor_solve_into(re, b.as_ptr(), x.as_mut_ptr(), nrhs);
        assert_eq!(s, MESHSEQ_OK);
        assert!(x.iter().all(|v| v.is_finite()), "non-finite refactor solve");
        meshseq_factor_free(re);
    }
    meshseq_factor_free(factor);
    meshseq_laplacian_free(lap);
});
