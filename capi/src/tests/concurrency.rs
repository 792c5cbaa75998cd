//! Concurrency through the C ABI: eight threads share one sequence, one
//! Laplacian and one factor (the `const` calls the header documents as
//! thread-safe: exports, views, apply, solves, held right-hand sides) while
//! other threads run independent ARAP sessions on the same sequence. Every
//! result must be bit-identical to the single-threaded run.
//!
//! Handles cross threads as addresses (`usize`): the C contract, not Rust's
//! `Send`, is what is under test.

use std::ptr;

use crate::arap::*;
use crate::factor::*;
use crate::laplacian::*;
use crate::sequence::*;
use crate::status::*;
use meshseq::BarShape;

const THREADS: usize = 8;
const ROUNDS: usize = 4;

fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
        .collect()
}

/// The three shared handles, as addresses, and their sizes.
#[derive(Clone, Copy)]
struct Handles {
    seq: usize,
    lap: usize,
    factor: usize,
    v: usize,
    k: usize,
    n: usize,
    n_free: usize,
}

impl Handles {
    fn seq(&self) -> *mut meshseq_sequence {
        self.seq as *mut meshseq_sequence
    }
    fn lap(&self) -> *mut meshseq_laplacian {
        self.lap as *mut meshseq_laplacian
    }
    fn factor(&self) -> *mut meshseq_factor {
        self.factor as *mut meshseq_factor
    }
    fn free(self) {
        meshseq_factor_free(self.factor());
        meshseq_laplacian_free(self.lap());
        meshseq_sequence_free(self.seq());
    }
}

fn bending_bar() -> (Handles, Vec<f64>) {
    let bar = BarShape {
        n_around: 8,
        n_along: 12,
        ..BarShape::default()
    };
    let s = bar.bending_sequence(6, 1.0).unwrap();
    let tris: Vec<u32> = s.connectivity().triangles().as_flattened().to_vec();
    let rest: Vec<f64> = s.positions().as_flattened().to_vec();
    let (v, k) = (s.n_vertices(), s.n_frames());
    let mut seq = ptr::null_mut();
    let st = meshseq_sequence_new_f64(
        v,
        s.n_triangles(),
        k,
        tris.as_ptr(),
        rest.as_ptr(),
        ptr::null(),
        ptr::null(),
        &mut seq,
    );
    assert_eq!(st, MESHSEQ_OK);
    let mut lap = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(seq, ptr::null(), &mut lap),
        MESHSEQ_OK
    );
    // A restricted system (every vertex but the first ring held), so the
    // held-coupling path is exercised too.
    let n = v * k;
    let free: Vec<u32> = (0..n as u32).filter(|u| (*u as usize) % v >= 8).collect();
    let mut sys = meshseq_system::default();
    assert_eq!(meshseq_system_default(&mut sys), MESHSEQ_OK);
    sys.alpha = 0.5;
    sys.free = free.as_ptr();
    sys.n_free = free.len();
    let mut factor = ptr::null_mut();
    assert_eq!(
        meshseq_factor_new(lap, &sys, ptr::null(), &mut factor),
        MESHSEQ_OK
    );
    let h = Handles {
        seq: seq as usize,
        lap: lap as usize,
        factor: factor as usize,
        v,
        k,
        n,
        n_free: free.len(),
    };
    (h, rest)
}

/// Everything the shared-handle threads compute, for comparison by bits.
#[derive(PartialEq, Debug)]
struct Outputs {
    exports: Vec<(Vec<usize>, Vec<u32>, Vec<f64>)>,
    view_sums: Vec<(usize, usize, u64)>,
    applied: Vec<Vec<f64>>,
    solved: Vec<f64>,
    held: Vec<f64>,
    counts: (usize, usize, usize, usize),
}

fn compute(h: &Handles, seed: u64) -> Outputs {
    let (seq, lap, factor) = (
        h.seq().cast_const(),
        h.lap().cast_const(),
        h.factor().cast_const(),
    );
    let mut nnz = 0;
    let null = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_dims(lap, null, null, null, &mut nnz, null),
        MESHSEQ_OK
    );
    let mut exports = Vec::new();
    let mut view_sums = Vec::new();
    for matrix in [
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_MATRIX_SYMMETRIC,
        MESHSEQ_MATRIX_UNSYMMETRIC,
    ] {
        for format in [MESHSEQ_FORMAT_CSR, MESHSEQ_FORMAT_CSC] {
            let (mut ip, mut ix, mut vals) = (vec![0; h.n + 1], vec![0; nnz], vec![0.0; nnz]);
            assert_eq!(
                meshseq_laplacian_export(
                    lap,
                    matrix,
                    format,
                    ip.as_mut_ptr(),
                    ip.len(),
                    ix.as_mut_ptr(),
                    ix.len(),
                    vals.as_mut_ptr(),
                    vals.len()
                ),
                MESHSEQ_OK
            );
            exports.push((ip, ix, vals));
            let mut view = meshseq_sparse_view {
                n: 0,
                nnz: 0,
                indptr: ptr::null(),
                indices: ptr::null(),
                values: ptr::null(),
            };
            // The CSC view of Delta_u is built lazily on first use: the first
            // calls race to build it, and all must see the same matrix.
            assert_eq!(
                meshseq_laplacian_view(lap, matrix, format, &mut view),
                MESHSEQ_OK
            );
            // SAFETY: the view stays valid while `lap` lives and has `nnz` values.
            let values = unsafe { std::slice::from_raw_parts(view.values, view.nnz) };
            let bits = values
                .iter()
                .fold(0u64, |acc, x| acc.rotate_left(5) ^ x.to_bits());
            view_sums.push((view.n, view.nnz, bits));
        }
    }
    let x = noise(h.n * 3, seed);
    let mut applied = Vec::new();
    for matrix in [
        MESHSEQ_MATRIX_STIFFNESS,
        MESHSEQ_MATRIX_SYMMETRIC,
        MESHSEQ_MATRIX_UNSYMMETRIC,
    ] {
        let mut y = vec![0.0; h.n * 3];
        assert_eq!(
            meshseq_laplacian_apply(lap, matrix, x.as_ptr(), y.as_mut_ptr(), 3),
            MESHSEQ_OK
        );
        applied.push(y);
    }
    let b = noise(h.n_free * 2, seed + 1);
    let mut held = b.clone();
    let x_full = noise(h.n * 2, seed + 2);
    assert_eq!(
        meshseq_factor_held_rhs(factor, x_full.as_ptr(), held.as_mut_ptr(), 2),
        MESHSEQ_OK
    );
    let mut solved = vec![0.0; h.n_free * 2];
    assert_eq!(
        meshseq_factor_solve_into(factor, held.as_ptr(), solved.as_mut_ptr(), 2),
        MESHSEQ_OK
    );
    let (mut v, mut f, mut k, mut e) = (0, 0, 0, 0);
    assert_eq!(
        meshseq_sequence_counts(seq, &mut v, &mut f, &mut k, &mut e),
        MESHSEQ_OK
    );
    Outputs {
        exports,
        view_sums,
        applied,
        solved,
        held,
        counts: (v, f, k, e),
    }
}

/// A whole ARAP session on `seq`: the top ring pushed sideways in the last frame.
fn arap_run(
    seq: *const meshseq_sequence,
    rest: &[f64],
    v: usize,
    k: usize,
    shift: f64,
) -> Vec<f64> {
    let mut opts = std::mem::MaybeUninit::<meshseq_arap_options>::uninit();
    assert_eq!(meshseq_arap_options_default(opts.as_mut_ptr()), MESHSEQ_OK);
    // SAFETY: initialised by meshseq_arap_options_default.
    let mut opts = unsafe { opts.assume_init() };
    opts.max_iterations = 8;
    let mut session = ptr::null_mut();
    assert_eq!(meshseq_arap_new(seq, &opts, &mut session), MESHSEQ_OK);
    let y = |i: usize| rest[3 * i + 1];
    let roi: Vec<u32> = (0..v as u32).filter(|&i| y(i as usize) > 0.05).collect();
    assert_eq!(
        meshseq_arap_set_region_of_interest(session, roi.as_ptr(), roi.len()),
        MESHSEQ_OK
    );
    let last = &rest[(k - 1) * v * 3..];
    let top: Vec<u32> = (0..v as u32).filter(|&i| y(i as usize) > 0.95).collect();
    let targets: Vec<f64> = top
        .iter()
        .flat_map(|&i| {
            let p = &last[3 * i as usize..3 * i as usize + 3];
            [p[0] + shift, p[1], p[2]]
        })
        .collect();
    assert_eq!(
        meshseq_arap_add_key_frame_handles(
            session,
            k - 1,
            top.as_ptr(),
            targets.as_ptr(),
            top.len()
        ),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_arap_deform(session, None, ptr::null_mut(), ptr::null_mut()),
        MESHSEQ_OK
    );
    let mut out = vec![0.0; k * v * 3];
    assert_eq!(
        meshseq_arap_positions_f64(session, out.as_mut_ptr(), out.len()),
        MESHSEQ_OK
    );
    meshseq_arap_free(session);
    out
}

#[test]
fn shared_handles_and_parallel_sessions_match_the_single_threaded_run() {
    let (h, rest) = bending_bar();
    // Single-threaded references first.
    let seeds: Vec<u64> = (0..THREADS as u64).map(|t| 1000 + 17 * t).collect();
    let reference: Vec<Outputs> = seeds.iter().map(|&s| compute(&h, s)).collect();
    let shifts = [0.1, 0.25];
    let arap_reference: Vec<Vec<f64>> = shifts
        .iter()
        .map(|&d| arap_run(h.seq(), &rest, h.v, h.k, d))
        .collect();
    assert!(arap_reference[0] != arap_reference[1]);
    assert!(arap_reference.iter().flatten().all(|x| x.is_finite()));

    std::thread::scope(|s| {
        let shared: Vec<_> = seeds
            .iter()
            .map(|&seed| {
                s.spawn(move || (0..ROUNDS).map(|_| compute(&h, seed)).collect::<Vec<_>>())
            })
            .collect();
        let sessions: Vec<_> = shifts
            .iter()
            .map(|&d| {
                let rest = &rest;
                s.spawn(move || {
                    (0..2)
                        .map(|_| arap_run(h.seq(), rest, h.v, h.k, d))
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        for (t, handle) in shared.into_iter().enumerate() {
            for (r, got) in handle.join().unwrap().iter().enumerate() {
                assert!(
                    got == &reference[t],
                    "thread {t}, round {r}: results differ from the single-threaded run"
                );
            }
        }
        for (t, handle) in sessions.into_iter().enumerate() {
            for got in handle.join().unwrap() {
                assert!(got == arap_reference[t], "session {t} differs");
            }
        }
    });
    h.free();
}

#[test]
fn the_lazily_built_csc_view_is_built_once_under_a_race() {
    let (h, _) = bending_bar();
    let mut reference = meshseq_sparse_view {
        n: 0,
        nnz: 0,
        indptr: ptr::null(),
        indices: ptr::null(),
        values: ptr::null(),
    };
    // A second Laplacian of the same sequence gives the reference; the race
    // is on the first one, whose CSC view nobody asked for yet.
    let mut other = ptr::null_mut();
    assert_eq!(
        meshseq_laplacian_new(h.seq(), ptr::null(), &mut other),
        MESHSEQ_OK
    );
    assert_eq!(
        meshseq_laplacian_view(
            other,
            MESHSEQ_MATRIX_UNSYMMETRIC,
            MESHSEQ_FORMAT_CSC,
            &mut reference
        ),
        MESHSEQ_OK
    );
    // SAFETY: views are valid while their Laplacian lives.
    let want = unsafe { std::slice::from_raw_parts(reference.values, reference.nnz) }.to_vec();
    let lap = h.lap;
    let views: Vec<(usize, usize)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..THREADS)
            .map(|_| {
                s.spawn(move || {
                    let mut view = meshseq_sparse_view {
                        n: 0,
                        nnz: 0,
                        indptr: ptr::null(),
                        indices: ptr::null(),
                        values: ptr::null(),
                    };
                    let st = meshseq_laplacian_view(
                        lap as *const meshseq_laplacian,
                        MESHSEQ_MATRIX_UNSYMMETRIC,
                        MESHSEQ_FORMAT_CSC,
                        &mut view,
                    );
                    assert_eq!(st, MESHSEQ_OK);
                    (view.values as usize, view.nnz)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    // Every thread got the same storage (built once), holding the same values.
    assert!(views.iter().all(|&v| v == views[0]));
    // SAFETY: as above; the raced Laplacian is still alive.
    let got = unsafe { std::slice::from_raw_parts(views[0].0 as *const f64, views[0].1) };
    assert!(got == &want[..]);
    meshseq_laplacian_free(other);
    h.free();
}
