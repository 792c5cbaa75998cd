//! ARAP benchmarks (`cargo bench --bench arap --features bench-internals`, the feature
//! exposing the kernels timed here; the shared data must be at
//! `../shared/data` or `$MESHSEQ_DATA_DIR`):
//!
//! 1. rotation fitting: ns per 3x3 / 4x4 fit, ours vs nalgebra's SVD;
//! 2. one space-time iteration (local + global) over 9- and 19-frame windows;
//! 3. a paper-scale edit end to end (samba: 9971 vertices x 19 frames, 10
//!    iterations, factorisation and key-frame edit included);
//! 4. a libigl-style baseline in the same run: per-frame static ARAP, each
//!    frame factorised by faer's *simplicial* LLT (AMD ordering) and solved
//!    one column at a time, rotations by nalgebra's SVD, sequential.

use std::hint::black_box;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Par, Side};
use meshseq::bench_internals::{Mat, best_rotation, cotangent_weights, identity, svd_rotation};
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, SequenceOptions};

/// Deterministic pseudo-random numbers in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// Median over 7 runs of the ns per call of `f` over `inputs`.
fn ns_per_fit<const N: usize>(
    inputs: &[Mat<N>],
    mut f: impl FnMut(&Mat<N>, usize) -> Mat<N>,
) -> f64 {
    let runs = (0..7)
        .map(|_| {
            let t = Instant::now();
            for (i, s) in inputs.iter().enumerate() {
                black_box(f(black_box(s), i));
            }
            t.elapsed().as_secs_f64() * 1e9 / inputs.len() as f64
        })
        .collect();
    median(runs)
}

fn bench_rotations<const N: usize>() {
    let mut g = Lcg(42);
    let n = 20_000;
    let inputs: Vec<Mat<N>> = (0..n)
        .map(|_| std::array::from_fn(|_| std::array::from_fn(|_| g.next())))
        .collect();
    // Warm start as in ARAP: the previous fit of a slightly different matrix.
    let mut warm: Vec<Mat<N>> = vec![identity(); n];
    for (s, w) in inputs.iter().zip(&mut warm) {
        best_rotation(s, w);
    }
    let mut perturb = |eps: f64| -> Vec<Mat<N>> {
        inputs
            .iter()
            .map(|s| s.map(|row| row.map(|x| x + eps * g.next())))
            .collect()
    };
    let (early, late) = (perturb(1e-2), perturb(1e-6));
    let svd = ns_per_fit(&inputs, |s, _| svd_rotation(s));
    let cold = ns_per_fit(&inputs, |s, _| best_rotation(s, &mut identity()));
    let warmed = |inputs: &[Mat<N>]| {
        ns_per_fit(inputs, |s, i| {
            let mut w = warm[i];
            best_rotation(s, &mut w)
        })
    };
    let (early, late) = (warmed(&early), warmed(&late));
    println!(
        "rotation {N}x{N} (random S, ns per fit): nalgebra SVD + fix {svd:.0}; ours cold {cold:.0} \
         ({:.1}x faster), warm after a 1e-2 change {early:.0} ({:.1}x), after a 1e-6 change {late:.0} ({:.1}x)",
        svd / cold,
        svd / early,
        svd / late
    );
}

fn load(name: &str) -> Option<Arc<MeshSequence>> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join(name);
    if !dir.is_dir() {
        eprintln!(
            "skipping the real-data benchmarks: {} not found",
            dir.display()
        );
        return None;
    }
    let seq = meshseq::io::read_obj_sequence(&dir, None, SequenceOptions::default()).ok()?;
    Some(Arc::new(seq))
}

/// The edit of tests/arap.rs: in frame `key`, the lowest 3% of the vertices
/// of the foot holding the lowest vertex lifted by 5% of the diagonal; ROI:
/// within 25% of the diagonal of that vertex.
fn lift_a_foot(seq: &MeshSequence, key: usize) -> (Vec<u32>, Vec<u32>, f64) {
    let diag = seq.bounding_box_diagonal();
    let frame = seq.frame(key);
    let mut by_height: Vec<u32> = (0..seq.n_vertices() as u32).collect();
    by_height.sort_by(|&a, &b| frame[a as usize][1].total_cmp(&frame[b as usize][1]));
    let lowest = frame[by_height[0] as usize];
    let near = |i: u32, r: f64| norm(sub(frame[i as usize], lowest)) < r * diag;
    let foot: Vec<u32> = by_height
        .iter()
        .copied()
        .filter(|&i| near(i, 0.1))
        .collect();
    let handles = foot[..(foot.len() * 3 / 100).max(3)].to_vec();
    let roi = (0..seq.n_vertices() as u32)
        .filter(|&i| near(i, 0.25))
        .collect();
    (roi, handles, 0.05 * diag)
}

fn lifted(frame: &[Vec3], handles: &[u32], lift: f64) -> Vec<(u32, Vec3)> {
    handles
        .iter()
        .map(|&i| {
            let p = frame[i as usize];
            (i, [p[0], p[1] + lift, p[2]])
        })
        .collect()
}

/// A session on `lap` editing window `[k0, k0 + len - 1]`, key frame in the
/// middle; ROI the foot region, or (`whole`) every vertex.
fn session(lap: &Laplacian, k0: usize, len: usize, iterations: usize, whole: bool) -> ArapSession {
    let seq = lap.sequence();
    let key = k0 + len / 2;
    let (mut roi, handles, lift) = lift_a_foot(seq, key);
    if whole {
        roi = (0..seq.n_vertices() as u32).collect();
    }
    let options = ArapOptions {
        beta: lap.options().beta,
        tolerance: Some(0.0),
        objective_tolerance: Some(0.0),
        max_iterations: iterations,
        ..ArapOptions::default()
    };
    let mut s = ArapSession::with_laplacian(lap, options).expect("session");
    s.set_region_of_interest(Some(&roi)).expect("roi");
    s.set_window(k0, k0 + len - 1).expect("window");
    let handles = lifted(seq.frame(key), &handles, lift);
    s.set_key_frames(vec![KeyFrame::Handles {
        frame: key,
        handles,
        method: Default::default(),
    }])
    .expect("key frame");
    s
}

/// Seconds per local+global iteration (factorisation excluded: the second
/// deform reuses it), median of 3.
fn bench_iteration(lap: &Laplacian, name: &str, k0: usize, len: usize, whole: bool) -> f64 {
    let mut s = session(lap, k0, len, 5, whole);
    let first = s.deform(None).expect("deform");
    let per: Vec<f64> = (0..3)
        .map(|_| {
            let st = s.deform(None).expect("deform");
            (st.local_seconds + st.global_seconds) / (st.iterations + 1) as f64
        })
        .collect();
    let (local, global) = (first.local_seconds, first.global_seconds);
    let t = median(per);
    println!(
        "{name}: one space-time iteration over {len} frames ({} unknowns x 4 columns): {:.1} ms \
         (local share {:.0}%), factorisation {:.3} s",
        roi_size(&s, whole) * len,
        t * 1e3,
        100.0 * local / (local + global),
        first.factor_seconds
    );
    t
}

fn roi_size(s: &ArapSession, whole: bool) -> usize {
    let seq = s.sequence();
    if whole {
        seq.n_vertices()
    } else {
        lift_a_foot(seq, s.key_frames()[0].frame()).0.len()
    }
}

/// End to end (a fresh session: factorisation, static key-frame edit, initial
/// guess, 10 iterations), median of 3, seconds; plus the operator assembly.
fn bench_end_to_end(lap: &Laplacian, k0: usize, len: usize, whole: bool) -> f64 {
    let runs: Vec<(f64, f64)> = (0..3)
        .map(|_| {
            let t = Instant::now();
            let mut s = session(lap, k0, len, 10, whole);
            let st = s.deform(None).expect("deform");
            (t.elapsed().as_secs_f64(), st.factor_seconds)
        })
        .collect();
    let factor = median(runs.iter().map(|r| r.1).collect());
    let total = median(runs.iter().map(|r| r.0).collect());
    let what = if whole { "whole mesh" } else { "foot ROI" };
    println!(
        "space-time ARAP end to end ({what}, {len} frames, 10 iterations): {total:.2} s \
         (of which factorisation {factor:.2} s)"
    );
    total
}

/// libigl-style baseline: static ARAP on every frame of the window
/// independently (the same handles lifted in each), simplicial LLT, one
/// right-hand side at a time, nalgebra SVD rotations, 10 iterations.
fn baseline(seq: &MeshSequence, k0: usize, len: usize, whole: bool) -> f64 {
    let conn = seq.connectivity();
    let (mut roi, handles, lift) = lift_a_foot(seq, k0 + len / 2);
    if whole {
        roi = (0..seq.n_vertices() as u32).collect();
    }
    let mut local = vec![u32::MAX; seq.n_vertices()];
    for (r, &i) in roi.iter().enumerate() {
        local[i as usize] = r as u32;
    }
    let runs: Vec<f64> = (0..3)
        .map(|_| {
            let t = Instant::now();
            for k in k0..k0 + len {
                black_box(static_arap_simplicial(
                    seq.frame(k),
                    conn,
                    &roi,
                    &local,
                    &handles,
                    lift,
                ));
            }
            t.elapsed().as_secs_f64()
        })
        .collect();
    let t = median(runs);
    let what = if whole { "whole mesh" } else { "foot ROI" };
    println!(
        "libigl-style per-frame static ARAP ({what}, {len} frames, 10 iterations, simplicial LLT): {t:.2} s"
    );
    t
}

fn static_arap_simplicial(
    frame: &[Vec3],
    conn: &meshseq::Connectivity,
    roi: &[u32],
    local: &[u32],
    handles: &[u32],
    lift: f64,
) -> Vec<Vec3> {
    let n = roi.len();
    let w = cotangent_weights(conn, frame);
    // Neighbour lists within the ROI and the Laplacian + soft anchors.
    let mut nbrs: Vec<Vec<(usize, f64)>> = vec![Vec::new(); n];
    let mut diag = vec![0.0; n];
    let mut full_diag = vec![0.0; frame.len()];
    let mut boundary = vec![false; n];
    for (&[i, j], &we) in conn.edges().iter().zip(&w) {
        full_diag[i as usize] += we;
        full_diag[j as usize] += we;
        let (a, b) = (local[i as usize], local[j as usize]);
        match (a != u32::MAX, b != u32::MAX) {
            (true, true) => {
                nbrs[a as usize].push((b as usize, we));
                nbrs[b as usize].push((a as usize, we));
                diag[a as usize] += we;
                diag[b as usize] += we;
            }
            (true, false) => boundary[a as usize] = true,
            (false, true) => boundary[b as usize] = true,
            _ => {}
        }
    }
    let kappa = 1e5 * roi.iter().map(|&i| full_diag[i as usize]).sum::<f64>() / n as f64;
    let mut target: Vec<Option<Vec3>> = (0..n)
        .map(|r| boundary[r].then(|| frame[roi[r] as usize]))
        .collect();
    for &h in handles {
        let p = frame[h as usize];
        target[local[h as usize] as usize] = Some([p[0], p[1] + lift, p[2]]);
    }
    let mut triplets = Vec::new();
    for a in 0..n {
        let d = diag[a] + if target[a].is_some() { kappa } else { 0.0 };
        triplets.push(Triplet::new(a, a, d));
        for &(b, we) in &nbrs[a] {
            if b > a {
                triplets.push(Triplet::new(a, b, -we));
            }
        }
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets).expect("matrix");
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
        ..Default::default()
    };
    let symbolic =
        factorize_symbolic_cholesky(a.symbolic(), Side::Upper, SymmetricOrdering::Amd, params)
            .expect("symbolic");
    let mut l = vec![0.0; symbolic.len_val()];
    let req = symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
    let mut mem = MemBuffer::new(req);
    let llt = symbolic
        .factorize_numeric_llt(
            &mut l,
            a.as_ref(),
            Side::Upper,
            LltRegularization::default(),
            Par::Seq,
            MemStack::new(&mut mem),
            Default::default(),
        )
        .expect("numeric");
    let mut solve_mem = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq));
    let rest: Vec<Vec3> = roi.iter().map(|&i| frame[i as usize]).collect();
    let mut x = rest.clone();
    let mut rot = vec![identity::<3>(); n];
    let mut column = vec![0.0; n];
    for iteration in 0..=10 {
        if iteration > 0 {
            for a in 0..n {
                let mut s = [[0.0; 3]; 3];
                for &(b, we) in &nbrs[a] {
                    let e = sub(rest[a], rest[b]);
                    let ep = sub(x[a], x[b]);
                    for c in 0..3 {
                        for d in 0..3 {
                            s[c][d] += we * e[c] * ep[d];
                        }
                    }
                }
                rot[a] = svd_rotation(&s);
            }
        }
        // Right-hand side b = sum w/2 (R_a + R_b) e + kappa x, one column at a time.
        let mut next = x.clone();
        for c in 0..3 {
            for a in 0..n {
                let mut b = 0.0;
                for &(nb, we) in &nbrs[a] {
                    let e = sub(rest[a], rest[nb]);
                    b += 0.5
                        * we
                        * (0..3)
                            .map(|d| (rot[a][c][d] + rot[nb][c][d]) * e[d])
                            .sum::<f64>();
                }
                if let Some(t) = target[a] {
                    b += kappa * t[c];
                }
                column[a] = b;
            }
            llt.solve_in_place_with_conj(
                Conj::No,
                MatMut::from_column_major_slice_mut(&mut column, n, 1),
                Par::Seq,
                MemStack::new(&mut solve_mem),
            );
            for a in 0..n {
                next[a][c] = column[a];
            }
        }
        x = next;
    }
    x
}

fn main() {
    bench_rotations::<3>();
    bench_rotations::<4>();
    let Some(samba) = load("samba") else {
        return;
    };
    let t = Instant::now();
    let lap = Laplacian::new(samba.clone(), &LaplacianOptions::default()).expect("operator");
    println!(
        "samba ({} vertices x {} frames): operator assembly {:.2} s",
        samba.n_vertices(),
        samba.n_frames(),
        t.elapsed().as_secs_f64()
    );
    for whole in [false, true] {
        bench_iteration(&lap, "samba", 8, 9, whole);
        bench_iteration(&lap, "samba", 3, 19, whole);
    }
    if let Some(horse) = load("horse-gallop") {
        let lap_h = Laplacian::new(horse, &LaplacianOptions::default()).expect("operator");
        bench_iteration(&lap_h, "horse-gallop", 0, 9, false);
        bench_iteration(&lap_h, "horse-gallop", 0, 9, true);
    }
    for whole in [false, true] {
        let ours = bench_end_to_end(&lap, 3, 19, whole);
        let base = baseline(&samba, 3, 19, whole);
        println!("  ratio ours / baseline: {:.2}", ours / base);
    }
}
