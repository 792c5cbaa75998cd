//! SPEC §4.1 item 4: `-W` is positive semi-definite with a one-dimensional
//! kernel (the constants) on a connected mesh, for both spatial duals and any
//! valid input — obtuse triangles and large motions included.
//!
//! Small cases: all eigenvalues (nalgebra). Real data (6-frame prefixes of the
//! shared sequences): sparse Cholesky (faer) of `-W + delta I` with
//! `delta = 1e-12 max diag(-W)` must succeed, which certifies
//! `lambda_min(-W) >= -delta` up to the factorisation's backward error; and of
//! `-W` with vertex 0 of frame 0 removed (no shift), which by eigenvalue
//! interlacing certifies that the kernel is at most one-dimensional (it
//! contains the constants since `W 1 = 0`). Inverse iteration with that factor
//! then estimates the spectral gap, which is printed.

mod common;
mod operator_support;

use std::sync::Arc;

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};
use meshseq::geometry::{Vec3, add};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, SequenceOptions, SpatialDual};
use operator_support::{Rng, grid_triangles};

const DUALS: [SpatialDual; 2] = [SpatialDual::Cotangent, SpatialDual::Barycentric];

fn opts(beta: f64, dual: SpatialDual) -> LaplacianOptions {
    LaplacianOptions {
        beta,
        spatial_dual: dual,
        ..Default::default()
    }
}

/// Sorted eigenvalues of `-W`.
fn eigenvalues(lap: &Laplacian) -> Vec<f64> {
    let n = lap.n();
    let dense: Vec<f64> = lap.stiffness().to_dense().iter().map(|x| -x).collect();
    let m = nalgebra::DMatrix::from_row_slice(n, n, &dense);
    let mut ev: Vec<f64> = m.symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    ev
}

/// `(lambda_min / lambda_max, lambda_2 / lambda_max)` of `-W`, asserting PSD
/// to rounding (`n eps` relative, the dense solver's backward error) and a
/// resolvable one-dimensional kernel.
fn check_dense(lap: &Laplacian, what: &str) -> (f64, f64) {
    let ev = eigenvalues(lap);
    let n = ev.len();
    let top = ev[n - 1];
    let (r1, r2) = (ev[0] / top, ev[1] / top);
    assert!(
        r1 >= -(n as f64) * f64::EPSILON,
        "{what}: lambda_min/lambda_max = {r1:e}"
    );
    assert!(
        r2 > 1e3 * n as f64 * f64::EPSILON,
        "{what}: second eigenvalue {r2:e} (kernel > 1)"
    );
    (r1, r2)
}

#[test]
fn one_stretching_obtuse_triangle() {
    let f0 = [[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.1, 0.0]];
    let f1 = [[-4.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 0.1, 0.0]];
    let seq = Arc::new(
        MeshSequence::new(
            3,
            vec![[0, 1, 2]],
            [f0, f1].concat(),
            None,
            SequenceOptions::default(),
        )
        .unwrap(),
    );
    let mut worst = 0.0f64;
    for dual in DUALS {
        for beta in [1e-6, 1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6] {
            let lap = Laplacian::new(seq.clone(), &opts(beta, dual)).unwrap();
            if dual == SpatialDual::Cotangent {
                // The obtuse angle gives negative weights: a real test of the H choice.
                assert!(lap.spatial_weights().iter().any(|&w| w < 0.0));
            }
            let (r1, r2) = check_dense(&lap, &format!("triangle {dual:?} beta={beta:e}"));
            eprintln!(
                "one triangle {dual:?} beta={beta:e}: lambda_min/max {r1:.1e}, lambda_2/max {r2:.1e}"
            );
            worst = worst.min(r1);
        }
    }
    eprintln!("one triangle: worst lambda_min/lambda_max {worst:.1e}");
}

/// A grid of `n x n` squares whose vertices jump randomly and far in every frame.
fn random_obtuse_sequence(seed: u64, n: usize, n_frames: usize) -> Option<Arc<MeshSequence>> {
    let mut rng = Rng::new(seed);
    let rest: Vec<Vec3> = (0..(n + 1) * (n + 1))
        .map(|g| [(g % (n + 1)) as f64, (g / (n + 1)) as f64, 0.0])
        .collect();
    let positions: Vec<Vec3> = (0..n_frames)
        .flat_map(|_| {
            rest.iter()
                .map(|&p| {
                    add(
                        p,
                        [0.45 * rng.signed(), 0.45 * rng.signed(), 0.7 * rng.signed()],
                    )
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let times: Vec<f64> = (0..n_frames)
        .map(|k| k as f64 * 0.5 + 0.3 * rng.next())
        .collect();
    MeshSequence::new(
        rest.len(),
        grid_triangles(n),
        positions,
        Some(times),
        SequenceOptions::default(),
    )
    .ok()
    .map(Arc::new)
}

#[test]
fn random_obtuse_meshes_under_large_motion() {
    let mut tested = 0;
    let mut worst = 0.0f64;
    let mut min_gap = f64::INFINITY;
    for seed in 1..=12 {
        let Some(seq) = random_obtuse_sequence(seed, 5, 4) else {
            continue;
        };
        tested += 1;
        for dual in DUALS {
            for beta in [1e-3, 1.0, 1e3] {
                let lap = Laplacian::new(seq.clone(), &opts(beta, dual)).unwrap();
                if dual == SpatialDual::Cotangent {
                    let neg = lap.spatial_weights().iter().filter(|&&w| w < 0.0).count();
                    assert!(
                        neg > 0,
                        "seed {seed}: no negative weight, test would be weak"
                    );
                }
                let (r1, r2) = check_dense(&lap, &format!("seed {seed} {dual:?} beta={beta}"));
                worst = worst.min(r1);
                min_gap = min_gap.min(r2);
            }
        }
    }
    eprintln!(
        "random obtuse: {tested} sequences, worst lambda_min/lambda_max {worst:.1e}, smallest lambda_2/lambda_max {min_gap:.1e}"
    );
    assert!(tested >= 10, "only {tested} random sequences were valid");
}

/// `-W` (optionally without row/column `drop`, plus `shift` on the diagonal) for faer.
fn negated(lap: &Laplacian, shift: f64, drop: Option<usize>) -> SparseColMat<usize, f64> {
    let w = lap.stiffness();
    let p = w.pattern();
    let keep = |i: usize| {
        drop.map_or(Some(i), |d| match i.cmp(&d) {
            std::cmp::Ordering::Less => Some(i),
            std::cmp::Ordering::Equal => None,
            std::cmp::Ordering::Greater => Some(i - 1),
        })
    };
    let mut triplets = Vec::with_capacity(w.nnz());
    for r in 0..w.n() {
        for q in p.indptr()[r]..p.indptr()[r + 1] {
            let c = p.indices()[q] as usize;
            if let (Some(a), Some(b)) = (keep(r), keep(c)) {
                let v = -w.values()[q] + if r == c { shift } else { 0.0 };
                triplets.push(Triplet::new(a, b, v));
            }
        }
    }
    let n = w.n() - usize::from(drop.is_some());
    SparseColMat::try_new_from_triplets(n, n, &triplets).unwrap()
}

fn mat_vec(a: &SparseColMat<usize, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; x.len()];
    let (cp, ri, v) = (a.symbolic().col_ptr(), a.symbolic().row_idx(), a.val());
    for c in 0..x.len() {
        for q in cp[c]..cp[c + 1] {
            y[ri[q]] += v[q] * x[c];
        }
    }
    y
}

fn normalise(x: &mut [f64]) -> f64 {
    let n = x.iter().map(|v| v * v).sum::<f64>().sqrt();
    x.iter_mut().for_each(|v| *v /= n);
    n
}

fn check_sparse(lap: &Laplacian, what: &str) {
    let n = lap.n();
    let p = lap.stiffness().pattern();
    let dmax = (0..n)
        .map(|r| -lap.stiffness().values()[p.position(r, r).unwrap()])
        .fold(0.0, f64::max);
    let delta = 1e-12 * dmax;
    negated(lap, delta, None)
        .sp_cholesky(Side::Lower)
        .unwrap_or_else(|e| panic!("{what}: -W + {delta:e} I is not positive definite: {e:?}"));
    let grounded = negated(lap, 0.0, Some(0));
    let llt = grounded.sp_cholesky(Side::Lower).unwrap_or_else(|e| {
        panic!("{what}: grounded -W not positive definite (kernel > 1): {e:?}")
    });
    // Largest eigenvalue of the grounded matrix by power iteration, smallest by inverse iteration.
    let mut rng = Rng::new(3);
    let mut x: Vec<f64> = (0..n - 1).map(|_| rng.signed()).collect();
    normalise(&mut x);
    let mut top = 0.0;
    for _ in 0..60 {
        x = mat_vec(&grounded, &x);
        top = normalise(&mut x);
    }
    let mut y = Mat::<f64>::from_fn(n - 1, 1, |_, _| rng.signed());
    let mut bottom = 0.0;
    for _ in 0..40 {
        y = llt.solve(&y);
        let norm = y.col(0).iter().map(|v| v * v).sum::<f64>().sqrt();
        y.col_mut(0).iter_mut().for_each(|v| *v /= norm);
        bottom = 1.0 / norm;
    }
    eprintln!(
        "{what}: -W + 1e-12 max(diag) I and grounded -W factor; grounded lambda_min/lambda_max ~ {:.1e}",
        bottom / top
    );
    assert!(
        bottom / top > n as f64 * f64::EPSILON,
        "{what}: gap {:e} not resolvable",
        bottom / top
    );
}

#[test]
fn shared_sequences_are_negative_semidefinite_with_one_dimensional_kernel() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 6) else {
            return;
        };
        for dual in DUALS {
            for beta in [1e-2, 1.0, 1e2] {
                let lap = Laplacian::new(seq.clone(), &opts(beta, dual)).unwrap();
                check_sparse(&lap, &format!("{name} {dual:?} beta={beta}"));
            }
        }
    }
}
