//! Interactive editing: moving key-frame targets without rebuilding, warm
//! starts, the stopping rules and the progress of the static stage.

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{
    ArapOptions, ArapSession, DEFAULT_RELATIVE_TOLERANCE, ErrorKind, KeyFrame, MeshSequence,
    StopReason,
};

fn bar(k: usize) -> Arc<MeshSequence> {
    Arc::new(BarShape::default().static_sequence(k).unwrap())
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| norm(sub(*p, *q)))
        .fold(0.0, f64::max)
}

/// The drag of the benchmark on frame `key`: the lowest 3% of the vertices
/// moved by `f` times (5%, 10%, 0) of the frame's height, the top 10% held.
fn drag_handles(frame: &[Vec3], f: f64) -> Vec<(u32, Vec3)> {
    let mut by_height: Vec<u32> = (0..frame.len() as u32).collect();
    by_height.sort_by(|&a, &b| frame[a as usize][1].total_cmp(&frame[b as usize][1]));
    let height =
        frame[by_height[by_height.len() - 1] as usize][1] - frame[by_height[0] as usize][1];
    let n_low = (frame.len() * 3 / 100).max(1);
    let n_top = (frame.len() / 10).max(1);
    let low = by_height[..n_low].iter().map(|&i| {
        let p = frame[i as usize];
        (i, [p[0] + 0.05 * height * f, p[1] + 0.1 * height * f, p[2]])
    });
    let top = by_height[frame.len() - n_top..]
        .iter()
        .map(|&i| (i, frame[i as usize]));
    low.chain(top).collect()
}

fn targets(handles: &[(u32, Vec3)]) -> Vec<Vec3> {
    handles.iter().map(|h| h.1).collect()
}

/// A session on `seq`, window `window`, key frame `key` with the drag at `f`.
fn drag_session(
    seq: &Arc<MeshSequence>,
    options: ArapOptions,
    window: (usize, usize),
    key: usize,
    f: f64,
) -> ArapSession {
    let mut s = ArapSession::new(seq.clone(), options).unwrap();
    s.set_window(window.0, window.1).unwrap();
    s.add_key_frame(KeyFrame::Handles {
        frame: key,
        handles: drag_handles(seq.frame(key), f),
        method: Default::default(),
    })
    .unwrap();
    s
}

/// Drags in `steps` steps with set_key_frame_targets and warm deforms, then
/// solves the final targets cold and to convergence (the reference). Both
/// stopped results are approximations of the reference; the warm one must be
/// as close to it as the cold one, up to the stopping tolerance. (Measured
/// with the default Anderson acceleration: warm 1.8 / 0.8 / 8.3 and cold
/// 2.6 / 2.1 / 17.3 tolerances from the reference at relative tolerances
/// 1e-3 / 1e-4 / 1e-5; the plain iteration, which crawls, stopped 16 / 34 /
/// 256 tolerances from it.)
fn warm_drag_agrees_with_cold(
    seq: &Arc<MeshSequence>,
    window: (usize, usize),
    key: usize,
    steps: usize,
    relative_tolerance: f64,
) {
    let tolerance = relative_tolerance * seq.bounding_box_diagonal();
    let options = ArapOptions {
        tolerance: Some(tolerance),
        max_iterations: 500,
        ..ArapOptions::default()
    };
    let mut warm = drag_session(seq, options, window, key, 1.0 / steps as f64);
    let first = warm.deform(None).unwrap();
    assert!(first.key_frame_factor_seconds > 0.0);
    let mut warm_iterations = 0;
    for step in 2..=steps {
        let handles = drag_handles(seq.frame(key), step as f64 / steps as f64);
        warm.set_key_frame_targets(key, &targets(&handles)).unwrap();
        let st = warm.deform(None).unwrap();
        assert!(st.converged, "step {step}: {st:?}");
        assert_eq!(st.factor_seconds, 0.0, "space-time system rebuilt");
        assert_eq!(st.key_frame_factor_seconds, 0.0, "key frame rebuilt");
        warm_iterations += st.key_frame_iterations + st.iterations;
    }
    let cold_options = ArapOptions {
        warm_start: false,
        ..options
    };
    let mut cold = drag_session(seq, cold_options, window, key, 1.0);
    let st = cold.deform(None).unwrap();
    assert!(st.converged);
    let d = max_distance(warm.positions(), cold.positions());
    let reference_options = ArapOptions {
        tolerance: Some(1e-9 * seq.bounding_box_diagonal()),
        objective_tolerance: Some(0.0),
        max_iterations: 5000,
        warm_start: false,
        ..options
    };
    let mut reference = drag_session(seq, reference_options, window, key, 1.0);
    let rst = reference.deform(None).unwrap();
    let warm_error = max_distance(warm.positions(), reference.positions());
    let cold_error = max_distance(cold.positions(), reference.positions());
    println!(
        "  reference ({} + {} iterations): warm {:.3}, cold {:.3} tolerances from it",
        rst.key_frame_iterations,
        rst.iterations,
        warm_error / tolerance,
        cold_error / tolerance
    );
    assert!(
        warm_error <= cold_error + tolerance,
        "warm {warm_error:e}, cold {cold_error:e}, tolerance {tolerance:e}"
    );
    println!(
        "{} vertices, tolerance {relative_tolerance:e} of the diagonal: warm drag of {steps} steps \
         ({warm_iterations} iterations after the first) vs cold ({} + {} iterations): \
         largest distance {:.3} tolerances",
        seq.n_vertices(),
        st.key_frame_iterations,
        st.iterations,
        d / tolerance
    );
}

#[test]
fn a_warm_drag_agrees_with_a_cold_solve_on_the_bar() {
    let seq = bar(7);
    for relative in [DEFAULT_RELATIVE_TOLERANCE, 1e-4, 1e-5] {
        warm_drag_agrees_with_cold(&seq, (1, 5), 3, 6, relative);
    }
}

#[test]
fn set_key_frame_targets_checks_its_arguments_and_changes_nothing_on_error() {
    let seq = bar(5);
    let mut s = drag_session(&seq, ArapOptions::default(), (0, 4), 2, 0.5);
    s.add_key_frame(KeyFrame::Frame {
        frame: 4,
        positions: seq.frame(4).to_vec(),
    })
    .unwrap();
    let before = s.key_frames().to_vec();
    let n = targets(&drag_handles(seq.frame(2), 1.0)).len();
    let good = vec![[0.0; 3]; n];
    for (frame, t, what) in [
        (1, good.clone(), "frame 1 has no key frame"),
        (4, good.clone(), "frame 4 has no key frame given by handles"),
        (2, good[1..].to_vec(), "targets for its"),
        (
            2,
            {
                let mut t = good.clone();
                t[3][1] = f64::NAN;
                t
            },
            "target 3",
        ),
    ] {
        let e = s.set_key_frame_targets(frame, &t).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains(what), "{}", e.message());
        assert_eq!(s.key_frames(), &before[..]);
    }
    let moved = targets(&drag_handles(seq.frame(2), 1.0));
    s.set_key_frame_targets(2, &moved).unwrap();
    let KeyFrame::Handles { handles, .. } = &s.key_frames()[0] else {
        unreachable!()
    };
    assert_eq!(targets(handles), moved);
}

#[test]
fn reset_makes_the_next_deform_cold_and_readding_handles_rebuilds() {
    let seq = bar(5);
    let mut s = drag_session(&seq, ArapOptions::default(), (0, 4), 2, 0.5);
    s.deform(None).unwrap();
    let handles = drag_handles(seq.frame(2), 1.0);
    s.set_key_frame_targets(2, &targets(&handles)).unwrap();
    let warm = s.deform(None).unwrap();
    assert_eq!(warm.key_frame_factor_seconds, 0.0);
    s.reset();
    let after_reset = s.deform(None).unwrap();
    // A fresh session with the same final targets, cold: the same bits.
    let mut fresh = drag_session(&seq, ArapOptions::default(), (0, 4), 2, 1.0);
    let cold = fresh.deform(None).unwrap();
    assert_eq!(s.positions(), fresh.positions());
    assert_eq!(after_reset.iterations, cold.iterations);
    assert_eq!(after_reset.objective, cold.objective);
    // Giving the handles again (new targets) rebuilds the key frame.
    s.add_key_frame(KeyFrame::Handles {
        frame: 2,
        handles: drag_handles(seq.frame(2), 0.7),
        method: Default::default(),
    })
    .unwrap();
    let again = s.deform(None).unwrap();
    assert!(again.key_frame_factor_seconds > 0.0);
    assert_eq!(
        again.factor_seconds, 0.0,
        "the space-time system is unchanged"
    );
}

/// The host's recipe for a drag (docs/BENCHMARKS.md): the plain iteration
/// while the mouse moves, the accelerated one on release. Switching
/// `anderson` with `set_options` keeps both factorisations and the warm
/// start, and the release deform goes on from the last drag step.
#[test]
fn switching_the_acceleration_between_deforms_keeps_the_factorisations() {
    let seq = bar(5);
    let mut s = drag_session(&seq, ArapOptions::default(), (0, 4), 2, 0.0);
    s.deform(None).unwrap();
    s.set_options(ArapOptions {
        anderson: 0,
        ..ArapOptions::default()
    })
    .unwrap();
    for step in 1..=4 {
        let handles = drag_handles(seq.frame(2), step as f64 / 4.0);
        s.set_key_frame_targets(2, &targets(&handles)).unwrap();
        let st = s.deform(None).unwrap();
        assert_eq!((st.factor_seconds, st.key_frame_factor_seconds), (0.0, 0.0));
        assert_eq!(st.anderson_accepted + st.anderson_rejected, 0);
    }
    let dragged = s.positions().to_vec();
    s.set_options(ArapOptions::default()).unwrap();
    let release = s.deform(None).unwrap();
    assert_eq!(
        (release.factor_seconds, release.key_frame_factor_seconds),
        (0.0, 0.0)
    );
    assert!(release.anderson_accepted > 0, "{release:?}");
    // Warm: the release starts where the drag ended, so its objective
    // starts no higher than a cold solve of the same targets starts.
    let mut cold = drag_session(&seq, ArapOptions::default(), (0, 4), 2, 1.0);
    let cold_stats = cold.deform(None).unwrap();
    assert!(release.objective[0] <= cold_stats.objective[0]);
    assert!(max_distance(&dragged, s.positions()) > 0.0);
}

#[test]
fn a_warm_start_never_raises_the_objective() {
    // A whole-frame key frame: the targets of the space-time stage are the
    // same in both deforms (a handle key frame's static edit would go on
    // converging, moving them).
    let seq = bar(5);
    let options = ArapOptions {
        tolerance: Some(1e-6 * seq.bounding_box_diagonal()),
        max_iterations: 300,
        ..ArapOptions::default()
    };
    let mut edit = drag_session(&seq, options, (0, 4), 2, 1.0);
    edit.deform(None).unwrap();
    let mut s = ArapSession::new(seq.clone(), options).unwrap();
    s.add_key_frame(KeyFrame::Frame {
        frame: 2,
        positions: edit.frame(2).to_vec(),
    })
    .unwrap();
    let first = s.deform(None).unwrap();
    let again = s.deform(None).unwrap();
    let end = *first.objective.last().unwrap();
    println!(
        "same targets again: {} iterations (first: {}), objective {:e} -> {:e} (first run ended \
         at {end:e})",
        again.iterations,
        first.iterations,
        again.objective[0],
        again.objective.last().unwrap()
    );
    assert!(again.objective[0] <= end * (1.0 + 1e-12));
    assert!(again.iterations < first.iterations);
}

#[test]
fn the_stopping_rule_reports_which_test_stopped_it() {
    let seq = bar(5);
    let diag = seq.bounding_box_diagonal();
    let run = |tolerance: f64, objective_tolerance: Option<f64>| {
        let options = ArapOptions {
            tolerance: Some(tolerance),
            objective_tolerance,
            max_iterations: 40,
            warm_start: false,
            ..ArapOptions::default()
        };
        drag_session(&seq, options, (0, 4), 2, 1.0)
            .deform(None)
            .unwrap()
    };
    // Only the iteration limit.
    let st = run(0.0, Some(0.0));
    assert_eq!(st.stopped_by, StopReason::IterationLimit);
    assert!(!st.converged);
    assert_eq!(st.iterations, 40);
    // Objective rule alone: stopped at the first iteration whose relative
    // decrease is below the tolerance.
    let st = run(0.0, Some(1e-4));
    assert_eq!(st.stopped_by, StopReason::Objective);
    assert!(st.converged);
    let rel: Vec<f64> = st
        .objective
        .windows(2)
        .map(|w| (w[0] - w[1]) / w[1])
        .collect();
    println!("relative decreases {rel:?}");
    assert!(*rel.last().unwrap() < 1e-4);
    assert!(rel[..rel.len() - 1].iter().all(|&r| r >= 1e-4));
    // Coordinate rule alone.
    let st = run(1e-3 * diag, Some(0.0));
    assert_eq!(st.stopped_by, StopReason::Coordinates);
    assert!(*st.max_change.last().unwrap() < 1e-3 * diag);
    // A negative objective tolerance is an error naming it.
    let options = ArapOptions {
        objective_tolerance: Some(-1.0),
        ..ArapOptions::default()
    };
    let e = ArapSession::new(seq.clone(), options).err().unwrap();
    assert!(
        e.message().contains("objective tolerance"),
        "{}",
        e.message()
    );
}

#[test]
fn the_static_stage_reports_progress_and_can_be_cancelled() {
    let seq = bar(5);
    let options = ArapOptions {
        warm_start: false,
        ..ArapOptions::default()
    };
    let mut s = drag_session(&seq, options, (0, 4), 2, 1.0);
    let mut calls = 0;
    let mut count = |_| {
        calls += 1;
        true
    };
    let st = s.deform(Some(&mut count)).unwrap();
    assert_eq!(calls, st.key_frame_iterations + 1 + st.iterations + 1);
    let result = s.positions().to_vec();
    // Cancel at the static stage's first report: the result is kept.
    let handles = drag_handles(seq.frame(2), 0.3);
    s.set_key_frame_targets(2, &targets(&handles)).unwrap();
    let mut cancel = |_| false;
    let e = s.deform(Some(&mut cancel)).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::Cancelled);
    assert_eq!(s.positions(), &result[..]);
}

/// The bar edit of `drag_session` on `seq` with all lengths times `scale`.
fn scaled_edit(seq: &MeshSequence, scale: f64, options: ArapOptions) -> (Vec<Vec3>, f64) {
    let positions = seq
        .positions()
        .iter()
        .map(|p| p.map(|c| c * scale))
        .collect();
    let scaled = Arc::new(
        seq.with_positions(positions, meshseq::SequenceOptions::default())
            .unwrap(),
    );
    let mut s = drag_session(&scaled, options, (0, 6), 3, 1.0);
    let st = s.deform(None).unwrap();
    (s.positions().to_vec(), st.beta)
}

#[test]
fn a_relative_beta_makes_an_edit_independent_of_the_length_unit() {
    let seq = bar(7);
    let diag = seq.bounding_box_diagonal();
    let relative = ArapOptions {
        beta_relative: Some(0.5),
        anchor_window_ends: false,
        ..ArapOptions::default()
    };
    let (metres, beta_m) = scaled_edit(&seq, 1.0, relative);
    let (centimetres, beta_cm) = scaled_edit(&seq, 100.0, relative);
    let l = seq.mean_edge_length() / seq.mean_frame_interval();
    assert_eq!(beta_m, 0.5 * l * l);
    assert!(
        (beta_cm / beta_m - 1e4).abs() <= 1e-9 * 1e4,
        "{beta_cm} / {beta_m}"
    );
    let back: Vec<Vec3> = centimetres.iter().map(|p| p.map(|c| c / 100.0)).collect();
    let d = max_distance(&metres, &back);
    // The same absolute beta in both units: a different edit.
    let absolute = ArapOptions {
        beta: beta_m,
        beta_relative: None,
        ..relative
    };
    let (cm_absolute, _) = scaled_edit(&seq, 100.0, absolute);
    let back_absolute: Vec<Vec3> = cm_absolute.iter().map(|p| p.map(|c| c / 100.0)).collect();
    let d_absolute = max_distance(&metres, &back_absolute);
    println!(
        "beta {beta_m:.4e} (m), {beta_cm:.4e} (cm): results {:.2e} of the diagonal apart; \
         with the same absolute beta {:.2e}",
        d / diag,
        d_absolute / diag
    );
    assert!(d <= 1e-9 * diag, "{d:e}");
    assert!(d_absolute > 1e-3 * diag, "{d_absolute:e}");
}

#[test]
fn a_relative_beta_operator_equals_the_operator_of_the_resolved_beta() {
    use meshseq::{Laplacian, LaplacianOptions};
    let seq = bar(4);
    let relative = LaplacianOptions {
        beta_relative: Some(2.0),
        ..LaplacianOptions::default()
    };
    let lap = Laplacian::new(seq.clone(), &relative).unwrap();
    let l = seq.mean_edge_length() / seq.mean_frame_interval();
    assert_eq!(lap.options().beta, 2.0 * l * l);
    let explicit = Laplacian::new(
        seq.clone(),
        &LaplacianOptions {
            beta: 2.0 * l * l,
            ..LaplacianOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lap.stiffness().values(), explicit.stiffness().values());
    for bad in [0.0, -1.0, f64::NAN] {
        let o = LaplacianOptions {
            beta_relative: Some(bad),
            ..LaplacianOptions::default()
        };
        let e = Laplacian::new(seq.clone(), &o).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains("relative beta"), "{}", e.message());
    }
}
