//! Space-time ARAP editing (SPEC §6): the paper's behaviour on a bar and on
//! the shared data.

mod common;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{ArapOptions, ArapSession, ArapStats, KeyFrame, TimeMode};
use meshseq::{ErrorKind, MeshSequence};

/// The bar of the Fig. 3 experiment and its rest sequence of `k` copies.
fn bar(k: usize) -> (BarShape, Arc<MeshSequence>) {
    let shape = BarShape::default();
    (shape, Arc::new(shape.static_sequence(k).unwrap()))
}

/// Vertices whose rest height `y` satisfies `keep`.
fn vertices_where(seq: &MeshSequence, frame: usize, keep: impl Fn(Vec3) -> bool) -> Vec<u32> {
    (0..seq.n_vertices() as u32)
        .filter(|&i| keep(seq.frame(frame)[i as usize]))
        .collect()
}

/// Fig. 3 edit: bottom 15% of the bar outside the ROI, top 15% moved by
/// `shift` in x in the last frame.
fn fig3_session(seq: &Arc<MeshSequence>, options: ArapOptions, shift: f64) -> ArapSession {
    let last = seq.n_frames() - 1;
    let roi = vertices_where(seq, 0, |p| p[1] > 0.15);
    let handles = vertices_where(seq, last, |p| p[1] > 0.85)
        .into_iter()
        .map(|i| {
            let p = seq.frame(last)[i as usize];
            (i, [p[0] + shift, p[1], p[2]])
        })
        .collect();
    let mut s = ArapSession::new(seq.clone(), options).unwrap();
    s.set_region_of_interest(Some(&roi)).unwrap();
    s.set_key_frames(vec![KeyFrame::Handles {
        frame: last,
        handles,
        method: Default::default(),
    }])
    .unwrap();
    s
}

/// Mean displacement of frame `k` of the result from the rest frame.
fn mean_displacement(s: &ArapSession, k: usize) -> f64 {
    let rest = s.sequence().frame(k);
    let out = s.frame(k);
    rest.iter()
        .zip(out)
        .map(|(a, b)| norm(sub(*a, *b)))
        .sum::<f64>()
        / rest.len() as f64
}

/// `[a, b, ...]` in scientific notation.
fn sci(x: &[f64]) -> String {
    let items: Vec<String> = x.iter().map(|v| format!("{v:.3e}")).collect();
    format!("[{}]", items.join(", "))
}

fn print_stats(label: &str, st: &ArapStats) {
    println!(
        "{label}: {} iterations (converged {}), E {:.6e} -> {:.6e}, objective {:.6e} -> {:.6e}, \
         residual {:.2e}, drift {:.3e}, kappa {:.3e}, factor {:.3}s local {:.3}s global {:.3}s key {:.3}s",
        st.iterations,
        st.converged,
        st.energy[0],
        st.energy.last().unwrap(),
        st.objective[0],
        st.objective.last().unwrap(),
        st.constraint_residual,
        st.max_time_drift,
        st.kappa,
        st.factor_seconds,
        st.local_seconds,
        st.global_seconds,
        st.key_frame_seconds
    );
}

#[test]
fn fig3_middle_frame_follows_more_as_beta_shrinks() {
    let (_, seq) = bar(5);
    let mut ratios = Vec::new();
    for beta in [1000.0, 100.0, 10.0, 1.0, 0.1] {
        let options = ArapOptions {
            beta,
            ..ArapOptions::default()
        };
        let mut s = fig3_session(&seq, options, 0.3);
        let st = s.deform(None).unwrap();
        let ratio = mean_displacement(&s, 2) / mean_displacement(&s, 4);
        print_stats(&format!("beta {beta}"), &st);
        println!("beta {beta}: middle / key frame mean displacement = {ratio:.5}");
        ratios.push(ratio);
    }
    assert!(ratios.windows(2).all(|w| w[0] < w[1]), "{ratios:?}");
    assert!(ratios[0] < 1e-3, "{ratios:?}");
    assert!(ratios[4] > 0.3 && ratios[4] < 0.7, "{ratios:?}");
}

/// Mean displacement of every frame over the key frame's (frame 4).
fn follow_ratios(seq: &Arc<MeshSequence>, options: ArapOptions) -> Vec<f64> {
    let mut s = fig3_session(seq, options, 0.3);
    let st = s.deform(None).unwrap();
    let key = mean_displacement(&s, 4);
    let ratios: Vec<f64> = (0..5).map(|k| mean_displacement(&s, k) / key).collect();
    println!(
        "beta {}, {:?} time, no window-end anchors: {} iterations, frame / key-frame mean displacement {ratios:.4?}",
        options.beta, options.time, st.iterations
    );
    ratios
}

#[test]
fn fig3_without_window_end_anchors_every_frame_follows() {
    // On this unit-length bar (edges ~0.04) the frames follow the key frame
    // fully only for beta <= ~1e-3 (the weights scale like beta / size^2):
    // measured at beta 0.1 frame 0 moves 15% (free time) / 62% (fixed time)
    // of the key frame's displacement, at 1e-3 over 98%.
    let (_, seq) = bar(5);
    for time in [TimeMode::Free, TimeMode::Fixed] {
        let options = |beta| ArapOptions {
            beta,
            time,
            anchor_window_ends: false,
            ..ArapOptions::default()
        };
        let at_0_1 = follow_ratios(&seq, options(0.1));
        // Every frame moves, more the closer it is to the key frame.
        assert!(at_0_1[0] > 0.1, "{at_0_1:?}");
        assert!(at_0_1.windows(2).all(|w| w[0] < w[1]), "{at_0_1:?}");
        let at_1e_3 = follow_ratios(&seq, options(1e-3));
        assert!(at_1e_3.iter().all(|&r| r > 0.95), "{at_1e_3:?}");
    }
}

/// Largest distance of any result point from the rest sequence, relative to
/// the bounding-box diagonal.
fn relative_change(s: &ArapSession) -> f64 {
    let seq = s.sequence();
    let d = seq
        .positions()
        .iter()
        .zip(s.positions())
        .map(|(a, b)| norm(sub(*a, *b)))
        .fold(0.0, f64::max);
    d / seq.bounding_box_diagonal()
}

#[test]
fn null_edit_returns_the_rest_sequence() {
    let (_, seq) = bar(5);
    let roi = vertices_where(&seq, 0, |p| p[1] > 0.15);
    for time in [TimeMode::Free, TimeMode::Fixed] {
        for beta in [0.1, 1.0, 10.0, 100.0, 1e4] {
            // Tolerance 0: run all iterations, so every local/global step is
            // exercised on the unedited sequence.
            let options = ArapOptions {
                beta,
                time,
                tolerance: Some(0.0),
                max_iterations: 5,
                ..ArapOptions::default()
            };
            let mut s = ArapSession::new(seq.clone(), options).unwrap();
            s.set_region_of_interest(Some(&roi)).unwrap();
            let rest_frame = seq.frame(2).to_vec();
            let handles = vec![(roi[roi.len() - 1], rest_frame[roi[roi.len() - 1] as usize])];
            s.set_key_frames(vec![
                KeyFrame::Frame {
                    frame: 2,
                    positions: rest_frame,
                },
                KeyFrame::Handles {
                    frame: 4,
                    handles,
                    method: Default::default(),
                },
            ])
            .unwrap();
            let st = s.deform(None).unwrap();
            let err = relative_change(&s);
            println!(
                "null edit, {time:?} time, beta {beta}: max error {err:.2e} of the diagonal, {} iterations",
                st.iterations
            );
            assert_eq!(st.iterations, 5);
            assert!(err <= 1e-12, "beta {beta} {time:?}: {err:e}");
        }
    }
}

#[test]
fn penalised_objective_never_increases_and_targets_are_met() {
    let (_, seq) = bar(5);
    for (beta, time) in [
        (1.0, TimeMode::Free),
        (0.1, TimeMode::Free),
        (1.0, TimeMode::Fixed),
    ] {
        let options = ArapOptions {
            beta,
            time,
            max_iterations: 200,
            tolerance: Some(1e-6 * seq.bounding_box_diagonal()),
            ..ArapOptions::default()
        };
        let mut s = fig3_session(&seq, options, 0.4);
        let st = s.deform(None).unwrap();
        print_stats(&format!("beta {beta} {time:?}"), &st);
        // Allowance for rounding only: 1e-12 of the starting objective.
        let slack = 1e-12 * st.objective[0];
        for (n, w) in st.objective.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + slack,
                "objective rose at iteration {}: {w:?}",
                n + 1
            );
        }
        let rises = st.energy.windows(2).filter(|w| w[1] > w[0]).count();
        println!("  E rose in {rises} of {} iterations", st.iterations);
        // Handles: within the stated tolerance (1e-3 of the diagonal) of their targets.
        let KeyFrame::Handles { handles, .. } = &s.key_frames()[0] else {
            unreachable!()
        };
        let miss = handles
            .iter()
            .map(|(i, t)| norm(sub(s.frame(4)[*i as usize], *t)))
            .fold(0.0, f64::max);
        println!(
            "  largest handle miss {miss:.3e}, anchor residual {:.3e}",
            st.constraint_residual
        );
        assert!(miss <= 1e-3 * seq.bounding_box_diagonal(), "{miss}");
        assert!(st.constraint_residual <= 1e-3 * seq.bounding_box_diagonal());
    }
}

#[test]
fn outside_the_region_and_window_nothing_changes() {
    let (_, seq) = bar(7);
    let roi = vertices_where(&seq, 0, |p| p[1] > 0.3 && p[0] > -0.05);
    let mut s = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
    s.set_region_of_interest(Some(&roi)).unwrap();
    s.set_window(2, 5).unwrap();
    let top = vertices_where(&seq, 4, |p| p[1] > 0.85 && p[0] > -0.05);
    let handles = top
        .iter()
        .map(|&i| {
            (
                i,
                [
                    seq.frame(4)[i as usize][0] + 0.2,
                    seq.frame(4)[i as usize][1],
                    0.0,
                ],
            )
        })
        .collect();
    s.set_key_frames(vec![KeyFrame::Handles {
        frame: 4,
        handles,
        method: Default::default(),
    }])
    .unwrap();
    s.deform(None).unwrap();
    let v = seq.n_vertices();
    let mut moved_inside = 0;
    for k in 0..7 {
        for i in 0..v {
            let (a, b) = (seq.frame(k)[i], s.frame(k)[i]);
            let inside = (2..=5).contains(&k) && roi.binary_search(&(i as u32)).is_ok();
            if inside {
                moved_inside += (a != b) as usize;
            } else {
                assert_eq!(
                    a.map(f64::to_bits),
                    b.map(f64::to_bits),
                    "frame {k} vertex {i}"
                );
            }
        }
    }
    assert!(
        moved_inside > roi.len(),
        "the edit must move something: {moved_inside}"
    );
    // A key frame outside the window is an error, not silently dropped.
    s.set_window(0, 3).unwrap();
    assert_eq!(
        s.deform(None).unwrap_err().kind(),
        ErrorKind::InvalidArgument
    );
}

#[test]
fn without_temporal_anchors_the_edit_reaches_the_whole_window() {
    // Window [1, 6] of 8 frames, key frame 4. beta = 0.01: small enough for
    // this bar that temporal coupling carries the edit (at beta = 1 it decays
    // to 4% of the key frame's displacement at frame 1, see the report).
    let (_, seq) = bar(8);
    let ratios = |ends: bool| {
        let options = ArapOptions {
            beta: 0.01,
            anchor_window_ends: ends,
            ..ArapOptions::default()
        };
        let mut s = fig3_session(&seq, options, 0.3);
        s.set_window(1, 6).unwrap();
        let KeyFrame::Handles { handles, .. } = s.key_frames()[0].clone() else {
            unreachable!()
        };
        s.set_key_frames(vec![KeyFrame::Handles {
            frame: 4,
            handles,
            method: Default::default(),
        }])
        .unwrap();
        let st = s.deform(None).unwrap();
        print_stats(&format!("window [1, 6], window-end anchors {ends}"), &st);
        let key = mean_displacement(&s, 4);
        let r: Vec<f64> = (0..8).map(|k| mean_displacement(&s, k) / key).collect();
        println!("  frame / key frame mean displacement: {r:.4?}");
        r
    };
    let free = ratios(false);
    assert_eq!((free[0], free[7]), (0.0, 0.0), "outside the window");
    assert!(free[1..7].iter().all(|&r| r > 0.5), "{free:?}");
    let anchored = ratios(true);
    assert!(anchored[1] < 1e-3 && anchored[6] < 1e-3, "{anchored:?}");
}

/// Rotation by `angle` about the z axis, then a translation.
fn rigid(p: Vec3, angle: f64, t: Vec3) -> Vec3 {
    let (s, c) = angle.sin_cos();
    [
        c * p[0] - s * p[1] + t[0],
        s * p[0] + c * p[1] + t[1],
        p[2] + t[2],
    ]
}

#[test]
fn rigid_motion_of_the_key_frame_moves_every_frame_rigidly() {
    let (_, seq) = bar(5);
    let diag = seq.bounding_box_diagonal();
    let (angle, shift) = (0.5, [0.2, -0.1, 0.3]);
    for time in [TimeMode::Free, TimeMode::Fixed] {
        let options = ArapOptions {
            anchor_window_ends: false,
            time,
            tolerance: Some(1e-9 * diag),
            max_iterations: 500,
            ..ArapOptions::default()
        };
        let mut s = ArapSession::new(seq.clone(), options).unwrap();
        let moved = seq
            .frame(2)
            .iter()
            .map(|&p| rigid(p, angle, shift))
            .collect();
        s.set_key_frames(vec![KeyFrame::Frame {
            frame: 2,
            positions: moved,
        }])
        .unwrap();
        let st = s.deform(None).unwrap();
        print_stats(&format!("rigid key frame, {time:?} time"), &st);
        let err = (0..5)
            .flat_map(|k| {
                let s = &s;
                let seq = &seq;
                (0..seq.n_vertices())
                    .map(move |i| norm(sub(s.frame(k)[i], rigid(seq.frame(k)[i], angle, shift))))
            })
            .fold(0.0, f64::max);
        println!(
            "  largest distance from the rigid motion: {:.2e} of the diagonal",
            err / diag
        );
        assert!(err <= 1e-3 * diag, "{time:?}: {err}");
    }
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (_, seq) = bar(5);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = fig3_session(&seq, ArapOptions::default(), 0.3);
            let st = s.deform(None).unwrap();
            (s.positions().to_vec(), st.energy, st.objective)
        })
    };
    let (p1, e1, o1) = run(1);
    let (p2, e2, o2) = run(2);
    let bits = |p: &[Vec3]| {
        p.iter()
            .flat_map(|q| q.map(f64::to_bits))
            .collect::<Vec<_>>()
    };
    assert_eq!(bits(&p1), bits(&p2));
    assert_eq!(e1, e2);
    assert_eq!(o1, o2);
}

#[test]
fn cancel_keeps_the_session_usable_and_unanchored_is_an_error() {
    let (_, seq) = bar(5);
    let mut s = fig3_session(&seq, ArapOptions::default(), 0.3);
    let mut calls = 0;
    let mut cancel = |_: meshseq::Progress| {
        calls += 1;
        calls < 3
    };
    let err = s.deform(Some(&mut cancel)).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Cancelled);
    assert_eq!(
        s.positions(),
        seq.positions(),
        "a cancelled deform leaves the result alone"
    );
    let st = s.deform(None).unwrap();
    assert!(st.converged);
    assert_eq!(st.factor_seconds, 0.0, "the factorisation is reused");
    s.reset();
    assert_eq!(s.positions(), seq.positions());
    // Nothing anchors a whole-mesh ROI without window ends or key frames.
    let mut free = ArapSession::new(
        seq.clone(),
        ArapOptions {
            anchor_window_ends: false,
            ..ArapOptions::default()
        },
    )
    .unwrap();
    assert_eq!(free.deform(None).unwrap_err().kind(), ErrorKind::Unanchored);
}

/// A realistic edit on real data: in key frame `key`, the lowest 3% of the
/// vertices of one foot (the one holding the lowest vertex) are lifted by 5%
/// of the bounding-box diagonal; the ROI is the vertices within 25% of the
/// diagonal of that lowest vertex (the rest of the body is fixed).
fn lift_a_foot(seq: &Arc<MeshSequence>, key: usize) -> (Vec<u32>, Vec<(u32, Vec3)>) {
    let diag = seq.bounding_box_diagonal();
    let frame = seq.frame(key);
    let mut by_height: Vec<u32> = (0..seq.n_vertices() as u32).collect();
    by_height.sort_by(|&a, &b| frame[a as usize][1].total_cmp(&frame[b as usize][1]));
    let lowest = frame[by_height[0] as usize];
    let near = |i: u32, r: f64| norm(sub(frame[i as usize], lowest)) < r * diag;
    // The lowest 3% of the foot's vertices (the foot: within 10% of the diagonal).
    let foot: Vec<u32> = by_height
        .iter()
        .copied()
        .filter(|&i| near(i, 0.1))
        .collect();
    let handles = foot[..(foot.len() * 3 / 100).max(3)]
        .iter()
        .map(|&i| {
            let p = frame[i as usize];
            (i, [p[0], p[1] + 0.05 * diag, p[2]])
        })
        .collect();
    let roi = (0..seq.n_vertices() as u32)
        .filter(|&i| near(i, 0.25))
        .collect();
    (roi, handles)
}

#[test]
fn real_data_edits_converge() {
    for name in ["samba", "horse-gallop"] {
        // 11 frames loaded, a 9-frame window [1, 9], key frame 5.
        let Some(seq) = common::load_frames(name, 11) else {
            return;
        };
        let (roi, handles) = lift_a_foot(&seq, 5);
        for beta in [0.1, 1.0] {
            let options = ArapOptions {
                beta,
                ..ArapOptions::default()
            };
            let mut s = ArapSession::new(seq.clone(), options).unwrap();
            s.set_region_of_interest(Some(&roi)).unwrap();
            s.set_window(1, 9).unwrap();
            s.set_key_frames(vec![KeyFrame::Handles {
                frame: 5,
                handles: handles.clone(),
                method: Default::default(),
            }])
            .unwrap();
            let st = s.deform(None).unwrap();
            print_stats(
                &format!(
                    "{name} (V {}, ROI {}, {} handles) beta {beta}",
                    seq.n_vertices(),
                    roi.len(),
                    handles.len()
                ),
                &st,
            );
            println!("  energies: {}", sci(&st.energy));
            let diag = seq.bounding_box_diagonal();
            let changes: Vec<f64> = st.max_change.iter().map(|c| c / diag).collect();
            println!("  largest changes / diagonal: {}", sci(&changes));
            assert!(
                st.converged,
                "{name} beta {beta}: not converged in {} iterations",
                st.iterations
            );
            let slack = 1e-12 * st.objective[0];
            assert!(st.objective.windows(2).all(|w| w[1] <= w[0] + slack));
            let miss = handles
                .iter()
                .map(|(i, t)| norm(sub(s.frame(5)[*i as usize], *t)))
                .fold(0.0, f64::max);
            assert!(
                miss <= 1e-3 * seq.bounding_box_diagonal(),
                "{name}: handle miss {miss}"
            );
            // Neighbouring frames follow part of the way.
            let lift = |k: usize| {
                handles
                    .iter()
                    .map(|(i, _)| s.frame(k)[*i as usize][1] - seq.frame(k)[*i as usize][1])
                    .sum::<f64>()
                    / handles.len() as f64
            };
            println!(
                "  mean handle lift per frame 1..=9 / diagonal: {:.4?}",
                (1..=9)
                    .map(|k| lift(k) / seq.bounding_box_diagonal())
                    .collect::<Vec<_>>()
            );
        }
    }
}

/// Anderson acceleration (the default) against the plain iteration on the
/// Fig. 3 edit, to a tight tolerance: both objectives never increase, both
/// end at the same fixed point, and the accelerated one gets there in a
/// fraction of the iterations (measured: see the printed counts).
#[test]
fn anderson_acceleration_reaches_the_same_result_in_fewer_iterations() {
    let (_, seq) = bar(5);
    let tight = ArapOptions {
        max_iterations: 3000,
        tolerance: Some(1e-8 * seq.bounding_box_diagonal()),
        objective_tolerance: Some(0.0),
        ..ArapOptions::default()
    };
    let run = |anderson: usize| {
        let mut s = fig3_session(&seq, ArapOptions { anderson, ..tight }, 0.4);
        let st = s.deform(None).unwrap();
        let slack = 1e-12 * st.objective[0];
        assert!(
            st.objective.windows(2).all(|w| w[1] <= w[0] + slack),
            "anderson {anderson}: the objective rose"
        );
        assert!(
            st.converged,
            "anderson {anderson}: {} iterations",
            st.iterations
        );
        (st, s.positions().to_vec())
    };
    let (plain, plain_x) = run(0);
    let (fast, fast_x) = run(meshseq::DEFAULT_ANDERSON_HISTORY);
    assert_eq!(plain.anderson_accepted + plain.anderson_rejected, 0);
    assert!(fast.anderson_accepted > 0);
    println!(
        "plain {} + {} iterations, Anderson {} + {} ({} accepted, {} refused)",
        plain.key_frame_iterations,
        plain.iterations,
        fast.key_frame_iterations,
        fast.iterations,
        fast.anderson_accepted,
        fast.anderson_rejected
    );
    assert!(
        2 * fast.iterations < plain.iterations,
        "{} vs {}",
        fast.iterations,
        plain.iterations
    );
    let d = plain_x
        .iter()
        .zip(&fast_x)
        .map(|(a, b)| norm(sub(*a, *b)))
        .fold(0.0, f64::max);
    assert!(d < 1e-5 * seq.bounding_box_diagonal(), "{d}");
}
