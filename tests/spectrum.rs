//! The space-time spectrum: eigenpairs against a dense generalised symmetric
//! eigensolver, the static-sequence sum set, the kernel, filtering, the
//! heat-kernel signature, thread independence and bad options.

mod common;

use std::sync::Arc;

use meshseq::{
    BarShape, ErrorKind, FactorStage, Laplacian, LaplacianOptions, MeshSequence, SequenceOptions,
    SpatialDual, Spectrum, SpectrumOptions,
};
use nalgebra::{DMatrix, SymmetricEigen};

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift).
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

fn small_bar() -> BarShape {
    BarShape {
        n_around: 7,
        n_along: 9,
        ..BarShape::default()
    }
}

fn laplacian(seq: MeshSequence, beta: f64, dual: SpatialDual) -> Laplacian {
    let opts = LaplacianOptions {
        beta,
        spatial_dual: dual,
        ..Default::default()
    };
    Laplacian::new(Arc::new(seq), &opts).expect("operator")
}

fn spectrum(lap: &Laplacian, k: usize) -> Spectrum {
    let opts = SpectrumOptions {
        k,
        ..Default::default()
    };
    let s = Spectrum::new(lap, &opts, None).expect("spectrum");
    let r = s.report();
    eprintln!(
        "n={} k={k}: converged {}, {} steps, {} restarts, {} solves, max residual {:.2e}, \
         orthonormality {:.2e}",
        lap.n(),
        r.converged,
        r.steps,
        r.restarts,
        r.solves,
        r.residuals.iter().fold(0.0f64, |a, &b| a.max(b)),
        r.orthonormality_error
    );
    assert!(r.converged, "did not converge: {r:?}");
    assert!(r.residuals.iter().all(|&x| x <= 1e-10), "{:?}", r.residuals);
    assert!(
        r.orthonormality_error <= 1e-10,
        "{}",
        r.orthonormality_error
    );
    s
}

/// All eigenpairs of `-W phi = lambda M phi` (dense; ascending), the
/// eigenvectors M-orthonormal, column-major `n x n`.
fn dense_pairs(lap: &Laplacian) -> (Vec<f64>, Vec<f64>) {
    let n = lap.n();
    let w = lap.stiffness().to_dense();
    let m = lap.mass();
    let c = DMatrix::from_fn(n, n, |i, j| -w[i * n + j] / (m[i] * m[j]).sqrt());
    let c = (&c + c.transpose()) * 0.5;
    let e = SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
    let values = order.iter().map(|&i| e.eigenvalues[i]).collect();
    let mut vectors = Vec::with_capacity(n * n);
    for &i in &order {
        vectors.extend(
            e.eigenvectors
                .column(i)
                .iter()
                .zip(m)
                .map(|(u, mi)| u / mi.sqrt()),
        );
    }
    (values, vectors)
}

/// `A^T M B` for column-major `n x ca` and `n x cb`, `ca x cb` column-major.
fn m_gram(m: &[f64], a: &[f64], b: &[f64]) -> DMatrix<f64> {
    let n = m.len();
    let (ca, cb) = (a.len() / n, b.len() / n);
    DMatrix::from_fn(ca, cb, |i, j| {
        (0..n).map(|u| a[i * n + u] * m[u] * b[j * n + u]).sum()
    })
}

/// Checks the computed pairs against the dense ones: eigenvalues to 1e-9
/// relative (kernel: `|lambda| <= 1e-9 lambda_bound`), and each cluster of
/// computed vectors within the dense cluster's subspace, by the largest
/// principal angle, to the Davis–Kahan bound `residual / gap`.
fn check_against_dense(lap: &Laplacian, s: &Spectrum) {
    let (values, vectors) = dense_pairs(lap);
    let (n, k) = (lap.n(), s.k());
    let m = lap.mass();
    let bound = s.report().lambda_bound;
    let mut worst = 0.0f64;
    for (i, (&got, &want)) in s.eigenvalues().iter().zip(&values).enumerate() {
        let err = (got - want).abs();
        if want.abs() <= 1e-9 * bound {
            assert!(got.abs() <= 1e-9 * bound, "kernel pair {i}: {got:e}");
        } else {
            worst = worst.max(err / want);
            assert!(err <= 1e-9 * want, "pair {i}: {got} vs dense {want}");
        }
    }
    eprintln!("worst relative eigenvalue error {worst:.2e}");
    // Clusters of equal eigenvalues (relative 1e-8), dense side extended past k.
    let same = |a: f64, b: f64| (a - b).abs() <= 1e-8 * a.abs().max(b.abs()).max(1e-6 * bound);
    let mut i = 0;
    let mut worst_angle = 0.0f64;
    while i < k {
        let mut j = i + 1;
        while j < k && same(values[j], values[i]) {
            j += 1;
        }
        let mut jd = j;
        while jd < n && same(values[jd], values[i]) {
            jd += 1;
        }
        let gap_below = if i > 0 {
            values[i] - values[i - 1]
        } else {
            f64::INFINITY
        };
        let gap_above = if jd < n {
            values[jd] - values[jd - 1]
        } else {
            f64::INFINITY
        };
        let gap = gap_below.min(gap_above);
        let mine = &s.eigenvectors()[i * n..j * n];
        let dense = &vectors[i * n..jd * n];
        // sin of the largest angle: || (I - P_dense) mine ||_M, column by column.
        let c = m_gram(m, dense, mine);
        for col in 0..(j - i) {
            let mut out = mine[col * n..(col + 1) * n].to_vec();
            for (d, &cd) in c.column(col).iter().enumerate() {
                for (o, &x) in out.iter_mut().zip(&dense[d * n..(d + 1) * n]) {
                    *o -= cd * x;
                }
            }
            let sin: f64 = out
                .iter()
                .zip(m)
                .map(|(o, mu)| o * o * mu)
                .sum::<f64>()
                .sqrt();
            let resid = s.report().residuals[i + col] * bound;
            let allowed = 10.0 * resid / gap + 1e-12;
            worst_angle = worst_angle.max(sin);
            assert!(
                sin <= allowed,
                "pair {}: sin angle {sin:e} > {allowed:e} (cluster {i}..{j}, gap {gap:e})",
                i + col
            );
        }
        i = j;
    }
    eprintln!("largest principal angle sine {worst_angle:.2e}");
}

#[test]
fn eigenpairs_match_a_dense_solver_on_a_bending_bar() {
    let seq = small_bar().bending_sequence(8, 1.2).unwrap();
    for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
        let lap = laplacian(seq.clone(), 1.0, dual);
        let s = spectrum(&lap, 24);
        check_against_dense(&lap, &s);
    }
}

#[test]
fn repeated_eigenvalues_of_a_symmetric_static_bar_are_complete() {
    // The static bar is symmetric under rotation about its axis: its
    // spatial eigenvalues come in pairs, and sums of spatial and temporal
    // eigenvalues coincide further.
    let seq = small_bar().static_sequence(6).unwrap();
    let lap = laplacian(seq, 1.0, SpatialDual::Cotangent);
    let s = spectrum(&lap, 30);
    check_against_dense(&lap, &s);
}

/// Generalised eigenvalues of one frame's spatial stiffness and mass.
fn spatial_eigenvalues(lap: &Laplacian, frame: usize) -> Vec<f64> {
    let v = lap.sequence().n_vertices();
    let w = lap.stiffness();
    let m = &lap.mass()[frame * v..(frame + 1) * v];
    let off = |i: usize, j: usize| w.get(frame * v + i, frame * v + j);
    let mut c = DMatrix::from_fn(v, v, |i, j| {
        if i == j {
            0.0
        } else {
            -off(i, j) / (m[i] * m[j]).sqrt()
        }
    });
    for i in 0..v {
        let diag: f64 = (0..v).filter(|&j| j != i).map(|j| off(i, j)).sum();
        c[(i, i)] = diag / m[i];
    }
    let c = (&c + c.transpose()) * 0.5;
    let mut e: Vec<f64> = SymmetricEigen::new(c).eigenvalues.iter().copied().collect();
    e.sort_by(f64::total_cmp);
    e
}

#[test]
fn static_sequence_spectrum_is_the_sum_set() {
    let bar = small_bar();
    let base = bar.static_sequence(2).unwrap();
    let n_frames = 7;
    let dt = 0.4;
    let frame: Vec<[f64; 3]> = base.frame(0).to_vec();
    let positions: Vec<[f64; 3]> = (0..n_frames).flat_map(|_| frame.iter().copied()).collect();
    let times: Vec<f64> = (0..n_frames).map(|k| k as f64 * dt).collect();
    for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
        for beta in [0.5, 1.0, 4.0] {
            let seq = MeshSequence::with_connectivity(
                base.connectivity().clone(),
                n_frames,
                positions.clone(),
                Some(times.clone()),
                SequenceOptions::default(),
            )
            .unwrap();
            let lap = laplacian(seq, beta, dual);
            let k = 30;
            let s = spectrum(&lap, k);
            let mu = spatial_eigenvalues(&lap, 1);
            let h = beta.sqrt() * dt;
            let kk = n_frames as f64;
            let mut sums: Vec<f64> = mu
                .iter()
                .flat_map(|&m| {
                    (0..n_frames).map(move |q| {
                        let sn = (std::f64::consts::PI * q as f64 / (2.0 * (kk - 1.0))).sin();
                        m + 4.0 / (h * h) * sn * sn
                    })
                })
                .collect();
            sums.sort_by(f64::total_cmp);
            let bound = s.report().lambda_bound;
            let mut worst = 0.0f64;
            for (i, (&got, &want)) in s.eigenvalues().iter().zip(&sums).enumerate() {
                let err = (got - want).abs();
                if want.abs() <= 1e-9 * bound {
                    assert!(
                        got.abs() <= 1e-9 * bound,
                        "{dual:?} beta {beta}: kernel {got:e}"
                    );
                } else {
                    worst = worst.max(err / want);
                    assert!(
                        err <= 1e-9 * want,
                        "{dual:?} beta {beta}: pair {i}: {got} vs sum set {want}"
                    );
                }
            }
            eprintln!("{dual:?} beta {beta}: sum set to {worst:.2e} relative");
        }
    }
}

/// Two bars side by side in one mesh: two connected components.
fn two_bars(n_frames: usize) -> MeshSequence {
    let bar = small_bar();
    let v = bar.n_vertices();
    let mut tris = bar.triangles();
    tris.extend(
        bar.triangles()
            .iter()
            .map(|t| [t[0] + v as u32, t[1] + v as u32, t[2] + v as u32]),
    );
    let one = bar.bending_sequence(n_frames, 0.8).unwrap();
    let positions = (0..n_frames)
        .flat_map(|k| {
            let f = one.frame(k).to_vec();
            let moved: Vec<[f64; 3]> = f.iter().map(|p| [p[0] + 0.5, p[1], 0.7 * p[2]]).collect();
            f.into_iter().chain(moved)
        })
        .collect();
    MeshSequence::new(2 * v, tris, positions, None, SequenceOptions::default()).unwrap()
}

#[test]
fn the_kernel_is_one_constant_per_component() {
    let lap = laplacian(two_bars(5), 1.0, SpatialDual::Cotangent);
    let s = spectrum(&lap, 6);
    let bound = s.report().lambda_bound;
    assert_eq!(s.report().kernel_dimension, 2);
    assert!(
        s.eigenvalues()[..2]
            .iter()
            .all(|l| l.abs() <= 1e-10 * bound)
    );
    assert!(s.eigenvalues()[2] > 1e-6 * bound, "{:?}", s.eigenvalues());
    // Each component's indicator lies in the span of the first two vectors.
    let (n, v) = (lap.n(), lap.sequence().n_vertices() / 2);
    let m = lap.mass();
    for comp in 0..2 {
        let ind: Vec<f64> = (0..n)
            .map(|u| f64::from(u8::from((u % (2 * v)) / v == comp)))
            .collect();
        let norm2: f64 = ind.iter().zip(m).map(|(a, b)| a * a * b).sum();
        let c = m_gram(m, &s.eigenvectors()[..2 * n], &ind);
        let inside: f64 = c.iter().map(|x| x * x).sum::<f64>() / norm2;
        assert!((1.0 - inside).abs() <= 1e-12, "component {comp}: {inside}");
    }
    check_against_dense(&lap, &s);
}

#[test]
fn filtering_with_unit_gain_is_the_m_orthogonal_projection() {
    let lap = laplacian(
        small_bar().bending_sequence(6, 1.0).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let s = spectrum(&lap, 16);
    let n = lap.n();
    let m = lap.mass();
    let x = noise(2 * n, 7);
    let y = s.filter(&x, 2, &vec![1.0; s.k()]).unwrap();
    // The residual is M-orthogonal to every eigenvector ...
    let r: Vec<f64> = x.iter().zip(&y).map(|(a, b)| a - b).collect();
    let c = m_gram(m, s.eigenvectors(), &r);
    let scale = m_gram(m, &x, &x).diagonal().max().sqrt();
    assert!(c.amax() <= 1e-12 * scale, "{}", c.amax());
    // ... and the result lies in their span: filtering again changes nothing.
    let y2 = s.filter(&y, 2, &vec![1.0; s.k()]).unwrap();
    let d = y
        .iter()
        .zip(&y2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    let ymax = y.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    assert!(d <= 1e-12 * ymax, "{d}");
    // Coefficients and reconstruction agree with the filter; a zero gain
    // removes a pair.
    let coef = s.coefficients(&x, 2).unwrap();
    let back = s.reconstruct(&coef, 2).unwrap();
    let d = back
        .iter()
        .zip(&y)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(d <= 1e-13 * ymax, "{d}");
    let mut gain = vec![1.0; s.k()];
    gain[3] = 0.0;
    let z = s.filter(&x, 2, &gain).unwrap();
    let c3 = m_gram(m, s.eigenvector(3), &z);
    assert!(c3.amax() <= 1e-12 * scale);
    // Bad inputs.
    assert_eq!(
        s.filter(&x, 2, &gain[1..]).unwrap_err().kind(),
        ErrorKind::DimensionMismatch
    );
    assert_eq!(
        s.filter(&x[1..], 2, &gain).unwrap_err().kind(),
        ErrorKind::DimensionMismatch
    );
    gain[0] = f64::NAN;
    let e = s.filter(&x, 2, &gain).unwrap_err();
    assert!(e.message().contains("gain[0]"), "{}", e.message());
}

#[test]
fn heat_kernel_signature_tends_to_the_inverse_total_mass() {
    let lap = laplacian(
        small_bar().bending_sequence(6, 1.0).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let s = spectrum(&lap, 8);
    let total: f64 = lap.mass().iter().sum();
    let t_large = 60.0 / s.eigenvalues()[1];
    let hks = s.heat_kernel_signature(&[0.0, t_large]).unwrap();
    let n = lap.n();
    let far = &hks[n..];
    let worst = far
        .iter()
        .map(|h| (h * total - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12, "HKS * total mass deviates by {worst:e}");
    // At t = 0 it is sum_i phi_i(u)^2.
    for u in [0, n / 2, n - 1] {
        let want: f64 = (0..s.k()).map(|i| s.eigenvector(i)[u].powi(2)).sum();
        assert!((hks[u] - want).abs() <= 1e-14 * want);
    }
    let e = s.heat_kernel_signature(&[1.0, -1.0]).unwrap_err();
    assert!(e.message().contains("times[1]"), "{}", e.message());
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let lap = laplacian(
        small_bar().bending_sequence(8, 1.2).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| spectrum(&lap, 12))
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.eigenvalues(), b.eigenvalues());
    assert_eq!(a.eigenvectors(), b.eigenvectors());
    assert_eq!(a.report().solves, b.report().solves);
}

#[test]
fn block_sizes_and_shifts_agree() {
    let lap = laplacian(
        small_bar().bending_sequence(6, 1.0).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let reference = spectrum(&lap, 12);
    for (b, sigma) in [(1, None), (3, Some(-1e-3)), (6, Some(-10.0))] {
        let opts = SpectrumOptions {
            k: 12,
            block_size: b,
            sigma,
            ..Default::default()
        };
        let s = Spectrum::new(&lap, &opts, None).unwrap();
        assert!(s.report().converged, "block {b}: {:?}", s.report());
        for (x, y) in s.eigenvalues().iter().zip(reference.eigenvalues()) {
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1e-9 * s.report().lambda_bound));
        }
    }
}

#[test]
fn progress_reports_and_cancels() {
    let lap = laplacian(
        small_bar().bending_sequence(6, 1.0).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let mut seen = Vec::new();
    let mut record = |p: meshseq::SpectrumProgress| {
        seen.push(p);
        true
    };
    let opts = SpectrumOptions {
        k: 10,
        ..Default::default()
    };
    let s = Spectrum::new(&lap, &opts, Some(&mut record)).unwrap();
    // The factorisation's reports come first, then one per block step.
    let n_factor = seen.iter().take_while(|p| p.factor.is_some()).count();
    assert!(n_factor >= 4, "{n_factor} factorisation reports");
    let (factor, steps) = seen.split_at(n_factor);
    assert_eq!(factor[0].factor.unwrap().stage, FactorStage::Analysis);
    let last = factor[n_factor - 1].factor.unwrap();
    assert_eq!((last.stage, last.done), (FactorStage::Numeric, last.total));
    assert!(factor.iter().all(|p| p.steps == 0 && p.solves == 0));
    assert_eq!(steps.len(), s.report().steps);
    assert!(steps.iter().all(|p| p.factor.is_none()));
    assert!(steps.windows(2).all(|w| w[1].solves > w[0].solves));
    assert_eq!(steps.last().unwrap().converged, 10);
    // Reporting changes nothing.
    let quiet = Spectrum::new(&lap, &opts, None).unwrap();
    assert_eq!(quiet.eigenvalues(), s.eigenvalues());
    assert_eq!(quiet.eigenvectors(), s.eigenvectors());
    let mut stop = |p: meshseq::SpectrumProgress| p.steps < 2;
    let e = Spectrum::new(&lap, &opts, Some(&mut stop)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Cancelled);
    // Cancelling at any of the factorisation's reports stops there, the
    // message naming the stage.
    for (at, report) in factor.iter().enumerate() {
        let mut calls = 0;
        let mut stop = |_: meshseq::SpectrumProgress| {
            calls += 1;
            calls <= at
        };
        let e = Spectrum::new(&lap, &opts, Some(&mut stop)).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::Cancelled);
        let stage = match report.factor.unwrap().stage {
            FactorStage::Analysis => "analysis stage",
            FactorStage::Numeric => "numeric stage",
        };
        assert!(e.message().contains(stage), "{at}: {}", e.message());
        assert!(e.message().starts_with("spectrum: "), "{}", e.message());
        assert_eq!(calls, at + 1);
    }
}

#[test]
fn bad_options_are_rejected_precisely() {
    let lap = laplacian(
        small_bar().bending_sequence(3, 1.0).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let n = lap.n();
    let cases: [(SpectrumOptions, &str); 7] = [
        (
            SpectrumOptions {
                k: 0,
                ..Default::default()
            },
            "k must be >= 1",
        ),
        (
            SpectrumOptions {
                sigma: Some(0.0),
                ..Default::default()
            },
            "sigma must be finite and < 0",
        ),
        (
            SpectrumOptions {
                sigma: Some(f64::NAN),
                ..Default::default()
            },
            "sigma must be",
        ),
        (
            SpectrumOptions {
                tolerance: 0.0,
                ..Default::default()
            },
            "tolerance must be",
        ),
        (
            SpectrumOptions {
                tolerance: 1.0,
                ..Default::default()
            },
            "tolerance must be",
        ),
        (
            SpectrumOptions {
                block_size: 0,
                ..Default::default()
            },
            "block_size must be >= 1",
        ),
        (
            SpectrumOptions {
                k: n,
                ..Default::default()
            },
            "must be < n",
        ),
    ];
    for (opts, want) in cases {
        let e = Spectrum::new(&lap, &opts, None).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(
            e.message().contains(want),
            "{} (wanted {want})",
            e.message()
        );
    }
}

/// Residuals and M-orthonormality on the first three frames of a shared
/// sequence (8.7k unknowns), checked here from the returned pairs.
#[test]
fn a_shared_sequence_prefix_meets_the_tolerance() {
    let Some(seq) = common::load_frames("elastic-cow", 3) else {
        return;
    };
    let lap = Laplacian::new(seq, &LaplacianOptions::default()).unwrap();
    let s = spectrum(&lap, 20);
    let (n, k) = (lap.n(), s.k());
    let m = lap.mass();
    let mut wphi = vec![0.0; n * k];
    lap.stiffness()
        .mul_dense(s.eigenvectors(), &mut wphi, k)
        .unwrap();
    let bound = s.report().lambda_bound;
    for i in 0..k {
        let (phi, wp) = (s.eigenvector(i), &wphi[i * n..(i + 1) * n]);
        let r: f64 = (0..n)
            .map(|u| (-wp[u] - s.eigenvalues()[i] * m[u] * phi[u]).powi(2) / m[u])
            .sum::<f64>()
            .sqrt();
        assert!(r <= 1e-10 * bound, "pair {i}: residual {:e}", r / bound);
    }
    let g = m_gram(m, s.eigenvectors(), s.eigenvectors());
    let err = (g - DMatrix::identity(k, k)).amax();
    assert!(err <= 1e-10, "|Phi^T M Phi - I| = {err:e}");
    assert!(s.eigenvalues().windows(2).all(|w| w[0] <= w[1]));
}

/// Residuals and M-orthonormality for k = 50 on every shared sequence
/// (minutes: `cargo test --release --test spectrum -- --ignored`).
#[test]
#[ignore]
fn shared_sequences_k50() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load(name) else {
            return;
        };
        let lap = Laplacian::new(seq, &LaplacianOptions::default()).unwrap();
        let s = spectrum(&lap, 50);
        eprintln!("{name}: {:?}", s.report());
    }
}

#[test]
fn the_restart_limit_is_an_error() {
    let lap = laplacian(
        small_bar().bending_sequence(8, 1.2).unwrap(),
        1.0,
        SpatialDual::Cotangent,
    );
    let opts = SpectrumOptions {
        k: 24,
        max_restarts: 0,
        ..Default::default()
    };
    let e = Spectrum::new(&lap, &opts, None).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::NotConverged);
    assert!(e.message().contains("max_restarts = 0"), "{}", e.message());
}
