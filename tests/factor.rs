//! Factorisation of `alpha M - W + diag(d)` on space-time Laplacians of the
//! shared real sequences and of the synthetic bar.

mod common;
#[path = "common/spacetime.rs"]
mod spacetime;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::{Diagonal, Factor, FactorOptions, Ordering, SystemSpec};
use meshseq::{ErrorKind, MeshSequence};
use spacetime::{SpaceTime, space_time};

/// Deterministic pseudo-random numbers in [-1, 1) (xorshift), so failures reproduce.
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

fn bar(n_frames: usize) -> MeshSequence {
    BarShape::default()
        .bending_sequence(n_frames, 1.5)
        .expect("valid bar")
}

fn spec<'a>(st: &'a SpaceTime, alpha: f64, diagonal: Diagonal<'a>) -> SystemSpec<'a> {
    SystemSpec {
        stiffness: &st.stiffness,
        mass: &st.mass,
        alpha,
        diagonal,
        free: None,
        n_vertices: Some(st.n_vertices),
    }
}

/// Dense `d` of a [`Diagonal`] over `n` unknowns.
fn dense_d(d: Diagonal, n: usize) -> Vec<f64> {
    match d {
        Diagonal::None => vec![0.0; n],
        Diagonal::Full(d) => d.to_vec(),
        Diagonal::Sparse { indices, weights } => {
            let mut out = vec![0.0; n];
            for (&i, &w) in indices.iter().zip(weights) {
                out[i as usize] += w;
            }
            out
        }
    }
}

/// `y = (alpha M - S + diag(d)) x` restricted to rows and columns `free`
/// (`None`: all), for `nrhs` columns; computed from the stiffness directly.
fn apply(
    st: &SpaceTime,
    alpha: f64,
    d: &[f64],
    free: Option<&[u32]>,
    x: &[f64],
    nrhs: usize,
) -> Vec<f64> {
    let n_total = st.mass.len();
    let idx: Vec<usize> = match free {
        None => (0..n_total).collect(),
        Some(f) => f.iter().map(|&u| u as usize).collect(),
    };
    let n = idx.len();
    let mut full = vec![0.0; n_total * nrhs];
    for c in 0..nrhs {
        for (k, &u) in idx.iter().enumerate() {
            full[c * n_total + u] = x[c * n + k];
        }
    }
    let mut sx = vec![0.0; n_total * nrhs];
    st.stiffness.mul_dense(&full, &mut sx, nrhs).unwrap();
    let mut y = vec![0.0; n * nrhs];
    for c in 0..nrhs {
        for (k, &u) in idx.iter().enumerate() {
            let xu = full[c * n_total + u];
            y[c * n + k] = (alpha * st.mass[u] + d[u]) * xu - sx[c * n_total + u];
        }
    }
    y
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Largest relative residual `||A x - b|| / ||b||` over the columns.
fn relative_residual(
    st: &SpaceTime,
    alpha: f64,
    d: Diagonal,
    x: &[f64],
    b: &[f64],
    nrhs: usize,
) -> f64 {
    let dd = dense_d(d, st.mass.len());
    let ax = apply(st, alpha, &dd, None, x, nrhs);
    let n = st.mass.len();
    (0..nrhs)
        .map(|c| {
            let r: Vec<f64> = (0..n).map(|i| ax[c * n + i] - b[c * n + i]).collect();
            norm(&r) / norm(&b[c * n..(c + 1) * n])
        })
        .fold(0.0, f64::max)
}

/// A few unknowns per frame (spread over the mesh) with weight `kappa`.
fn anchors(st: &SpaceTime, per_frame: usize, kappa: f64) -> (Vec<u32>, Vec<f64>) {
    let v = st.n_vertices;
    let idx: Vec<u32> = (0..st.n_frames)
        .flat_map(|k| (0..per_frame).map(move |a| (k * v + a * v / per_frame) as u32))
        .collect();
    let w = vec![kappa; idx.len()];
    (idx, w)
}

/// Mean diagonal of `-W` (the scale of soft-constraint weights, SPEC §6).
fn mean_diag(st: &SpaceTime) -> f64 {
    let n = st.mass.len();
    (0..n).map(|i| -st.stiffness.get(i, i)).sum::<f64>() / n as f64
}

fn check_residuals(st: &SpaceTime, opts: &FactorOptions, label: &str) {
    let n = st.mass.len();
    let nrhs = 4;
    let b = noise(n * nrhs, 7);
    let d_full: Vec<f64> = noise(n, 3)
        .iter()
        .map(|x| (x + 1.0) * mean_diag(st))
        .collect();
    let (ai, aw) = anchors(st, 5, 1e5 * mean_diag(st));
    let cases: [(f64, Diagonal, &str); 5] = [
        (1.0, Diagonal::None, "M - W"),
        (1e-3, Diagonal::None, "1e-3 M - W"),
        (100.0, Diagonal::Full(&d_full), "100 M - W + d"),
        (0.0, Diagonal::Full(&d_full), "-W + d"),
        (
            0.0,
            Diagonal::Sparse {
                indices: &ai,
                weights: &aw,
            },
            "-W + anchors",
        ),
    ];
    let mut first: Option<Factor> = None;
    for (alpha, d, name) in cases {
        let f = match &first {
            None => Factor::new(&spec(st, alpha, d), opts).unwrap(),
            Some(f) => f.refactor(alpha, d).unwrap(),
        };
        let x = f.solve(&b, nrhs).unwrap();
        let res = relative_residual(st, alpha, d, &x, &b, nrhs);
        eprintln!(
            "{label} {name}: n = {n}, nnz(L) = {}, residual {res:.2e}",
            f.fill()
        );
        assert!(res < 1e-10, "{label} {name}: relative residual {res:.3e}");
        first.get_or_insert(f);
    }
}

#[test]
fn residuals_on_the_bar_for_every_option() {
    let st = space_time(&bar(6), None);
    for ordering in [Ordering::Metis, Ordering::MetisFrameGraph, Ordering::Amd] {
        for supernodal in [true, false] {
            for parallel in [false, true] {
                let opts = FactorOptions {
                    ordering,
                    supernodal,
                    parallel,
                };
                check_residuals(&st, &opts, &format!("bar {opts:?}"));
            }
        }
    }
}

#[test]
fn residuals_on_real_sequences() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 6) else {
            return;
        };
        let st = space_time(&seq, None);
        check_residuals(&st, &FactorOptions::default(), name);
    }
}

#[test]
fn residual_on_a_whole_real_sequence() {
    let Some(seq) = common::load("elastic-cow") else {
        return;
    };
    let st = space_time(&seq, None);
    check_residuals(&st, &FactorOptions::default(), "elastic-cow (all frames)");
}

#[test]
fn orderings_give_the_same_solution() {
    let st = space_time(&bar(5), None);
    let b = noise(st.mass.len() * 2, 11);
    let solve = |ordering| {
        let opts = FactorOptions {
            ordering,
            ..Default::default()
        };
        Factor::new(&spec(&st, 1.0, Diagonal::None), &opts)
            .unwrap()
            .solve(&b, 2)
            .unwrap()
    };
    let reference = solve(Ordering::Metis);
    let scale = reference.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for ordering in [Ordering::MetisFrameGraph, Ordering::Amd] {
        let x = solve(ordering);
        let diff = x
            .iter()
            .zip(&reference)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            diff < 1e-9 * scale,
            "{ordering:?}: differs by {diff:.3e} (scale {scale:.3e})"
        );
    }
}

#[test]
fn refactor_equals_a_fresh_factorisation() {
    let st = space_time(&bar(6), None);
    let n = st.mass.len();
    let b = noise(n * 4, 5);
    let (ai, aw) = anchors(&st, 3, 1e3);
    let opts = FactorOptions::default();
    let first = Factor::new(&spec(&st, 1.0, Diagonal::None), &opts).unwrap();
    for (alpha, d) in [
        (
            0.0,
            Diagonal::Sparse {
                indices: &ai,
                weights: &aw,
            },
        ),
        (2.5, Diagonal::None),
        (1.0, Diagonal::None),
    ] {
        let re = first.refactor(alpha, d).unwrap();
        assert!(re.shares_analysis_with(&first));
        let fresh = Factor::new(&spec(&st, alpha, d), &opts).unwrap();
        assert!(!fresh.shares_analysis_with(&first));
        assert_eq!(re.fill(), fresh.fill());
        let (x_re, x_fresh) = (re.solve(&b, 4).unwrap(), fresh.solve(&b, 4).unwrap());
        // Same ordering (METIS is seeded), same pattern, same values: same bits.
        assert!(
            x_re == x_fresh,
            "alpha = {alpha}: refactor differs from a fresh factorisation"
        );
    }
    // And a refactor with other values really changes the solution.
    let x1 = first.solve(&b, 4).unwrap();
    let x2 = first
        .refactor(2.5, Diagonal::None)
        .unwrap()
        .solve(&b, 4)
        .unwrap();
    assert!(x1 != x2);
}

/// The free set of a region-of-interest solve: a band of vertices in a frame window.
fn roi(
    st: &SpaceTime,
    frames: std::ops::Range<usize>,
    vertices: std::ops::Range<usize>,
) -> Vec<u32> {
    let v = st.n_vertices;
    frames
        .flat_map(|k| vertices.clone().map(move |i| (k * v + i) as u32))
        .collect()
}

fn check_subset(st: &SpaceTime, alpha: f64, d: Diagonal, free: &[u32], opts: &FactorOptions) {
    let n_total = st.mass.len();
    let nrhs = 3;
    let b = noise(n_total * nrhs, 17);
    let full = Factor::new(&spec(st, alpha, d), opts).unwrap();
    let x = full.solve(&b, nrhs).unwrap();
    let sub = Factor::new(
        &SystemSpec {
            free: Some(free),
            ..spec(st, alpha, d)
        },
        opts,
    )
    .unwrap();
    assert_eq!(sub.n(), free.len());
    assert_eq!(sub.free(), Some(free));
    let n = free.len();
    let mut rhs = vec![0.0; n * nrhs];
    for c in 0..nrhs {
        for (k, &u) in free.iter().enumerate() {
            rhs[c * n + k] = b[c * n_total + u as usize];
        }
    }
    // Held values = the full solution; free values must then match it too.
    sub.held_rhs_correction(&x, &mut rhs, nrhs).unwrap();
    let xs = sub.solve(&rhs, nrhs).unwrap();
    let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut diff = 0.0f64;
    for c in 0..nrhs {
        for (k, &u) in free.iter().enumerate() {
            diff = diff.max((xs[c * n + k] - x[c * n_total + u as usize]).abs());
        }
    }
    eprintln!(
        "subset of {n} / {n_total}: max difference {:.2e} of {scale:.2e}",
        diff
    );
    assert!(
        diff < 1e-10 * scale,
        "subset solve differs by {diff:.3e} (scale {scale:.3e})"
    );
    // Its residual on the free rows, with the held coupling, is small as well.
    let dd = dense_d(d, n_total);
    let ax = apply(st, alpha, &dd, Some(free), &xs, nrhs);
    let r: Vec<f64> = ax.iter().zip(&rhs).map(|(a, b)| a - b).collect();
    assert!(norm(&r) < 1e-10 * norm(&rhs));
}

#[test]
fn subset_solve_equals_the_full_solve_with_held_values() {
    let st = space_time(&bar(6), None);
    let v = st.n_vertices;
    for opts in [
        FactorOptions::default(),
        FactorOptions {
            ordering: Ordering::MetisFrameGraph,
            ..Default::default()
        },
        FactorOptions {
            ordering: Ordering::Amd,
            supernodal: false,
            ..Default::default()
        },
    ] {
        // alpha = 0 and d only on held unknowns (vertex 0 of every frame):
        // the free block is definite only through its coupling to held ones.
        let held_anchors: Vec<u32> = (0..6).map(|k| (k * v) as u32).collect();
        let w = vec![1e3; held_anchors.len()];
        let d = Diagonal::Sparse {
            indices: &held_anchors,
            weights: &w,
        };
        check_subset(&st, 0.0, d, &roi(&st, 1..5, v / 4..3 * v / 4), &opts);
        check_subset(&st, 1.0, Diagonal::None, &roi(&st, 0..6, 0..v / 2), &opts);
    }
    if let Some(seq) = common::load_frames("samba", 4) {
        let st = space_time(&seq, None);
        let (ai, aw) = anchors(&st, 4, 1e5 * mean_diag(&st));
        let free: Vec<u32> = (0..st.mass.len() as u32).filter(|u| u % 7 != 3).collect();
        let d = Diagonal::Sparse {
            indices: &ai,
            weights: &aw,
        };
        check_subset(&st, 0.0, d, &free, &FactorOptions::default());
    }
}

#[test]
fn concurrent_solves_on_one_handle_agree() {
    let st = space_time(&bar(8), None);
    let n = st.mass.len();
    let f =
        Arc::new(Factor::new(&spec(&st, 1.0, Diagonal::None), &FactorOptions::default()).unwrap());
    let rhs: Vec<Vec<f64>> = (0..8).map(|t| noise(n * 4, 100 + t)).collect();
    let serial: Vec<Vec<f64>> = rhs.iter().map(|b| f.solve(b, 4).unwrap()).collect();
    std::thread::scope(|s| {
        let handles: Vec<_> = rhs
            .iter()
            .map(|b| {
                let f = &f;
                s.spawn(move || (0..5).map(|_| f.solve(b, 4).unwrap()).collect::<Vec<_>>())
            })
            .collect();
        for (h, want) in handles.into_iter().zip(&serial) {
            for got in h.join().unwrap() {
                assert!(
                    &got == want,
                    "a concurrent solve differs from the serial one"
                );
            }
        }
    });
}

#[test]
fn factorisations_from_eight_threads_match_the_serial_one() {
    // METIS keeps its random state in C globals: before its calls were
    // serialised, concurrent orderings raced and gave other fills.
    let st = space_time(&bar(6), None);
    let n = st.mass.len();
    let b = noise(n * 2, 7);
    for ordering in [Ordering::Metis, Ordering::MetisFrameGraph] {
        let opts = FactorOptions {
            ordering,
            ..FactorOptions::default()
        };
        let serial = Factor::new(&spec(&st, 1.0, Diagonal::None), &opts).unwrap();
        let (fill, x) = (serial.fill(), serial.solve(&b, 2).unwrap());
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| {
                    s.spawn(|| {
                        (0..3)
                            .map(|_| {
                                let f =
                                    Factor::new(&spec(&st, 1.0, Diagonal::None), &opts).unwrap();
                                (f.fill(), f.solve(&b, 2).unwrap())
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for h in handles {
                for (got_fill, got_x) in h.join().unwrap() {
                    assert_eq!(got_fill, fill, "{ordering:?}: another fill");
                    assert!(got_x == x, "{ordering:?}: another solution");
                }
            }
        });
    }
}

#[test]
fn factor_is_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Factor>();
}

/// Factorise and solve inside a rayon pool of `threads` threads.
fn solve_with_threads(st: &SpaceTime, opts: FactorOptions, threads: usize, b: &[f64]) -> Vec<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (ai, aw) = anchors(st, 4, 1e4);
        let d = Diagonal::Sparse {
            indices: &ai,
            weights: &aw,
        };
        let f = Factor::new(&spec(st, 0.0, d), &opts).unwrap();
        let f = f.refactor(0.5, d).unwrap();
        f.solve(b, 4).unwrap()
    })
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let seq = common::load_frames("elastic-cow", 8).unwrap_or_else(|| Arc::new(bar(24)));
    let st = space_time(&seq, None);
    let b = noise(st.mass.len() * 4, 23);
    for parallel in [false, true] {
        for supernodal in [true, false] {
            let opts = FactorOptions {
                parallel,
                supernodal,
                ..Default::default()
            };
            let one = solve_with_threads(&st, opts, 1, &b);
            let two = solve_with_threads(&st, opts, 2, &b);
            assert!(one == two, "{opts:?}: 1 and 2 threads give different bits");
        }
    }
}

/// The `(frame, vertex)` named by an error message "... (frame k, vertex i) ...".
fn named_frame_vertex(msg: &str) -> (usize, usize) {
    let tail = &msg[msg.find("(frame ").expect("message names a frame") + 7..];
    let (k, rest) = tail.split_once(", vertex ").expect("and a vertex");
    let i = &rest[..rest.find(')').unwrap()];
    (k.parse().unwrap(), i.parse().unwrap())
}

#[test]
fn a_singular_matrix_is_an_error_naming_frame_and_vertex() {
    let opts_all = [
        FactorOptions::default(),
        FactorOptions {
            supernodal: false,
            ordering: Ordering::Amd,
            ..Default::default()
        },
        FactorOptions {
            ordering: Ordering::MetisFrameGraph,
            ..Default::default()
        },
    ];
    // Frames 0..=2 and 3..6 are decoupled; only frames 0..=2 are anchored.
    let st = space_time(&bar(7), Some(2));
    let v = st.n_vertices;
    let idx: Vec<u32> = (0..3).map(|k| (k * v + 5) as u32).collect();
    let w = vec![10.0; idx.len()];
    for opts in opts_all {
        let d = Diagonal::Sparse {
            indices: &idx,
            weights: &w,
        };
        let err = Factor::new(&spec(&st, 0.0, d), &opts).unwrap_err();
        assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite, "{err}");
        let (k, i) = named_frame_vertex(err.message());
        eprintln!("{opts:?}: {err}");
        assert!(
            (3..7).contains(&k) && i < v,
            "named frame {k} vertex {i}: {err}"
        );
        // Anchoring the other component too makes it definite.
        let idx2: Vec<u32> = idx.iter().copied().chain([(5 * v + 1) as u32]).collect();
        let w2 = vec![10.0; idx2.len()];
        let d2 = Diagonal::Sparse {
            indices: &idx2,
            weights: &w2,
        };
        let f = Factor::new(&spec(&st, 0.0, d2), &opts).unwrap();
        // And a refactor back to the singular system fails the same way.
        let err2 = f.refactor(0.0, d).unwrap_err();
        assert_eq!(err2.kind(), ErrorKind::NotPositiveDefinite);
        // alpha = 0 without any d on the connected sequence: singular.
        let connected = space_time(&bar(4), None);
        let err3 = Factor::new(&spec(&connected, 0.0, Diagonal::None), &opts).unwrap_err();
        assert_eq!(err3.kind(), ErrorKind::NotPositiveDefinite, "{err3}");
        let (k, i) = named_frame_vertex(err3.message());
        assert!(k < 4 && i < connected.n_vertices);
    }
}

#[test]
fn an_indefinite_matrix_is_an_error() {
    let st = space_time(&bar(3), None);
    // S positive semi-definite instead of negative: A = M + W is indefinite.
    let flipped: Vec<f64> = st.stiffness.values().iter().map(|x| -x).collect();
    let s = meshseq::CsrMatrix::new(st.stiffness.pattern().clone(), flipped).unwrap();
    let spec = SystemSpec {
        stiffness: &s,
        ..spec(&st, 1.0, Diagonal::None)
    };
    let err = Factor::new(&spec, &FactorOptions::default()).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite, "{err}");
    let (k, i) = named_frame_vertex(err.message());
    assert!(k < 3 && i < st.n_vertices);
}

#[test]
fn wrong_sizes_are_dimension_errors_naming_the_argument() {
    let st = space_time(&bar(3), None);
    let n = st.mass.len();
    let opts = FactorOptions::default();
    let expect = |r: meshseq::Result<()>, what: &str| {
        let e = r.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::DimensionMismatch, "{what}: {e}");
        assert!(e.message().starts_with(what), "{what}: {e}");
    };
    let short = vec![1.0; n - 1];
    expect(
        Factor::new(
            &SystemSpec {
                mass: &short,
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        )
        .map(drop),
        "mass",
    );
    expect(
        Factor::new(&spec(&st, 1.0, Diagonal::Full(&short)), &opts).map(drop),
        "diagonal",
    );
    let (idx, w) = ([1u32, 2], [1.0]);
    let d = Diagonal::Sparse {
        indices: &idx,
        weights: &w,
    };
    expect(
        Factor::new(&spec(&st, 1.0, d), &opts).map(drop),
        "diagonal weights",
    );
    expect(
        Factor::new(
            &SystemSpec {
                n_vertices: Some(7),
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        )
        .map(drop),
        "n_vertices",
    );
    let f = Factor::new(&spec(&st, 1.0, Diagonal::None), &opts).unwrap();
    expect(
        f.refactor(1.0, Diagonal::Full(&short)).map(drop),
        "diagonal",
    );
    let (b, mut out) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    expect(f.solve_into(&b[..2 * n - 1], &mut out, 2), "rhs");
    expect(f.solve_into(&b, &mut out[..n], 2), "out");
    expect(f.solve_into(&b, &mut out, 3), "rhs");
    let mut rhs = vec![0.0; n];
    expect(f.held_rhs_correction(&b[..n - 1], &mut rhs, 1), "x_full");
    expect(
        f.held_rhs_correction(&b[..n], &mut rhs[..n - 1], 1),
        "rhs_free",
    );
}

#[test]
fn bad_arguments_are_invalid_argument_errors() {
    let st = space_time(&bar(3), None);
    let n = st.mass.len();
    let opts = FactorOptions::default();
    let expect = |r: meshseq::Result<Factor>, what: &str| {
        let e = r.unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument, "{what}: {e}");
        assert!(e.message().contains(what), "{what}: {e}");
    };
    for alpha in [-1.0, f64::NAN, f64::INFINITY] {
        expect(
            Factor::new(&spec(&st, alpha, Diagonal::None), &opts),
            "alpha",
        );
    }
    let f = Factor::new(&spec(&st, 1.0, Diagonal::None), &opts).unwrap();
    expect(f.refactor(-0.5, Diagonal::None), "alpha");
    expect(f.refactor(f64::NAN, Diagonal::None), "alpha");
    let mut d = vec![0.0; n];
    d[3] = -1.0;
    expect(
        Factor::new(&spec(&st, 1.0, Diagonal::Full(&d)), &opts),
        "diagonal[3]",
    );
    d[3] = f64::NAN;
    expect(f.refactor(1.0, Diagonal::Full(&d)), "diagonal[3]");
    let (idx, w) = ([1u32, 2], [1.0, -2.0]);
    expect(
        f.refactor(
            1.0,
            Diagonal::Sparse {
                indices: &idx,
                weights: &w,
            },
        ),
        "diagonal weights[1]",
    );
    let (idx, w) = ([1u32, n as u32], [1.0, 2.0]);
    expect(
        f.refactor(
            1.0,
            Diagonal::Sparse {
                indices: &idx,
                weights: &w,
            },
        ),
        "diagonal index [1]",
    );
    let mut m = st.mass.clone();
    m[0] = f64::NAN;
    expect(
        Factor::new(
            &SystemSpec {
                mass: &m,
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        ),
        "mass[0]",
    );
    let unsorted = [3u32, 2];
    expect(
        Factor::new(
            &SystemSpec {
                free: Some(&unsorted),
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        ),
        "strictly increasing",
    );
    let outside = [3u32, n as u32];
    expect(
        Factor::new(
            &SystemSpec {
                free: Some(&outside),
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        ),
        "out of range",
    );
    let frame = FactorOptions {
        ordering: Ordering::MetisFrameGraph,
        ..opts
    };
    expect(
        Factor::new(
            &SystemSpec {
                n_vertices: None,
                ..spec(&st, 1.0, Diagonal::None)
            },
            &frame,
        ),
        "n_vertices",
    );
    // A non-symmetric stiffness.
    let mut vals = st.stiffness.values().to_vec();
    let p = st.stiffness.pattern().position(0, 1).unwrap();
    vals[p] += 0.5;
    let s = meshseq::CsrMatrix::new(st.stiffness.pattern().clone(), vals).unwrap();
    expect(
        Factor::new(
            &SystemSpec {
                stiffness: &s,
                ..spec(&st, 1.0, Diagonal::None)
            },
            &opts,
        ),
        "symmetric",
    );
}

#[test]
fn an_empty_free_set_solves_nothing() {
    let st = space_time(&bar(2), None);
    let f = Factor::new(
        &SystemSpec {
            free: Some(&[]),
            ..spec(&st, 1.0, Diagonal::None)
        },
        &FactorOptions::default(),
    )
    .unwrap();
    assert_eq!((f.n(), f.fill()), (0, 0));
    let mut out = [];
    f.solve_into(&[], &mut out, 4).unwrap();
}

#[test]
fn the_failing_pivot_is_named_exactly() {
    // A = diag(1, 2, -1, 1): the third unknown (index 2) is the first bad pivot.
    let p = meshseq::SparsityPattern::new(4, vec![0, 1, 2, 3, 4], vec![0, 1, 2, 3]).unwrap();
    let s = meshseq::CsrMatrix::new(Arc::new(p), vec![-1.0, -2.0, 1.0, -1.0]).unwrap();
    let mass = [0.0; 4];
    for supernodal in [true, false] {
        for ordering in [Ordering::Metis, Ordering::Amd] {
            let opts = FactorOptions {
                ordering,
                supernodal,
                ..Default::default()
            };
            let spec = SystemSpec {
                stiffness: &s,
                mass: &mass,
                alpha: 0.0,
                diagonal: Diagonal::None,
                free: None,
                n_vertices: None,
            };
            let err = Factor::new(&spec, &opts).unwrap_err();
            assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite);
            assert!(
                err.message().contains("unknown 2 has pivot"),
                "{opts:?}: {err}"
            );
            // A zero pivot (not just a negative one) is caught as well.
            let d = [0.0, 0.0, 1.0, 0.0];
            let err = Factor::new(
                &SystemSpec {
                    diagonal: Diagonal::Full(&d),
                    ..spec
                },
                &opts,
            )
            .unwrap_err();
            assert!(
                err.message().contains("unknown 2 has pivot"),
                "{opts:?}: {err}"
            );
            let d = [0.0, 0.0, 2.0, 0.0];
            let f = Factor::new(
                &SystemSpec {
                    diagonal: Diagonal::Full(&d),
                    ..spec
                },
                &opts,
            )
            .unwrap();
            let x = f.solve(&[1.0, 2.0, 3.0, 4.0], 1).unwrap();
            let want = [1.0, 1.0, 3.0, 4.0];
            assert!(
                x.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
                "{x:?}"
            );
        }
    }
}

#[test]
fn a_singular_real_sequence_is_detected() {
    // -W alone (alpha = 0, no d) has the constants as kernel: the last pivot
    // is rounding noise, which must not pass as a pivot.
    let Some(seq) = common::load("elastic-cow") else {
        return;
    };
    let st = space_time(&seq, None);
    for opts in [
        FactorOptions::default(),
        FactorOptions {
            ordering: Ordering::Amd,
            ..Default::default()
        },
    ] {
        let err = Factor::new(&spec(&st, 0.0, Diagonal::None), &opts).unwrap_err();
        eprintln!("{opts:?}: {err}");
        assert_eq!(err.kind(), ErrorKind::NotPositiveDefinite, "{err}");
        let (k, i) = named_frame_vertex(err.message());
        assert!(k < st.n_frames && i < st.n_vertices);
    }
}

#[test]
fn concurrent_factorisations_are_deterministic() {
    // METIS keeps global random state: factorisations started from several
    // threads at once must still all get the same ordering and bits.
    let st = space_time(&bar(6), None);
    let b = noise(st.mass.len() * 4, 31);
    let solve = || {
        Factor::new(&spec(&st, 1.0, Diagonal::None), &FactorOptions::default())
            .unwrap()
            .solve(&b, 4)
            .unwrap()
    };
    let reference = solve();
    std::thread::scope(|s| {
        let handles: Vec<_> = (0..6)
            .map(|_| s.spawn(|| (0..4).map(|_| solve()).collect::<Vec<_>>()))
            .collect();
        for h in handles {
            for x in h.join().unwrap() {
                assert!(
                    x == reference,
                    "a concurrent factorisation gave different bits"
                );
            }
        }
    });
}
