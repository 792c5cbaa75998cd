//! Progress reports and cancel of [`Laplacian::new_with_progress`].

use std::sync::Arc;

use super::{Laplacian, LaplacianOptions, LaplacianProgress, LaplacianStage};
use crate::error::ErrorKind;
use crate::sequence::MeshSequence;
use crate::synthetic::BarShape;
use crate::weighting::Weighting;

fn bar(frames: usize) -> Arc<MeshSequence> {
    let shape = BarShape {
        n_around: 10,
        n_along: 8,
        ..BarShape::default()
    };
    Arc::new(shape.bending_sequence(frames, 1.2).unwrap())
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn with_reports(
    seq: &Arc<MeshSequence>,
    opts: &LaplacianOptions,
    threads: usize,
) -> (Laplacian, Vec<LaplacianProgress>) {
    let mut seen = Vec::new();
    let lap = pool(threads)
        .install(|| {
            Laplacian::new_with_progress(seq.clone(), opts, &mut |p| {
                seen.push(p);
                true
            })
        })
        .unwrap();
    (lap, seen)
}

/// Every value of the operator, as bits.
fn bits(lap: &Laplacian) -> Vec<u64> {
    [
        lap.stiffness().values(),
        lap.symmetric().values(),
        lap.unsymmetric().values(),
        lap.mass(),
        lap.spatial_weights(),
        lap.temporal_weights(),
    ]
    .iter()
    .flat_map(|v| v.iter().map(|x| x.to_bits()))
    .collect()
}

fn stage(seen: &[LaplacianProgress], stage: LaplacianStage) -> Vec<(usize, usize)> {
    seen.iter()
        .filter(|p| p.stage == stage)
        .map(|p| (p.done, p.total))
        .collect()
}

#[test]
fn the_measures_are_reported_per_interval_then_the_matrices() {
    let seq = bar(7);
    let opts = LaplacianOptions::default();
    let plain = bits(&Laplacian::new(seq.clone(), &opts).unwrap());
    // One thread: every interval is its own chunk.
    let (lap, seen) = with_reports(&seq, &opts, 1);
    let measures: Vec<_> = (0..=6).map(|d| (d, 6)).collect();
    assert_eq!(stage(&seen, LaplacianStage::Measures), measures);
    assert_eq!(stage(&seen, LaplacianStage::Matrices), [(0, 1), (1, 1)]);
    // In that order: the measures first.
    assert!(
        seen[..7]
            .iter()
            .all(|p| p.stage == LaplacianStage::Measures)
    );
    assert_eq!(bits(&lap), plain, "1 thread with a callback");
    // Two threads: chunks of two intervals, the same operator.
    let (lap, seen) = with_reports(&seq, &opts, 2);
    assert_eq!(
        stage(&seen, LaplacianStage::Measures),
        [(0, 6), (2, 6), (4, 6), (6, 6)]
    );
    assert_eq!(stage(&seen, LaplacianStage::Matrices), [(0, 1), (1, 1)]);
    assert_eq!(bits(&lap), plain, "2 threads with a callback");
}

#[test]
fn the_uniform_weightings_report_the_matrices_only() {
    let seq = bar(4);
    let opts = LaplacianOptions {
        weighting: Weighting::Uniform,
        ..LaplacianOptions::default()
    };
    let (lap, seen) = with_reports(&seq, &opts, 2);
    assert!(seen.iter().all(|p| p.stage == LaplacianStage::Matrices));
    assert_eq!(stage(&seen, LaplacianStage::Matrices), [(0, 1), (1, 1)]);
    assert_eq!(bits(&lap), bits(&Laplacian::new(seq, &opts).unwrap()));
}

#[test]
fn cancelling_at_any_report_builds_nothing_and_names_the_stage() {
    let seq = bar(5);
    let opts = LaplacianOptions::default();
    let (_, all) = with_reports(&seq, &opts, 1);
    assert_eq!(all.len(), 5 + 2);
    for (stop_at, report) in all.iter().enumerate() {
        let mut calls = 0;
        let err = pool(1)
            .install(|| {
                Laplacian::new_with_progress(seq.clone(), &opts, &mut |_| {
                    calls += 1;
                    calls <= stop_at
                })
            })
            .unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Cancelled, "{err}");
        assert_eq!(calls, stop_at + 1, "no report after the cancel");
        let name = match report.stage {
            LaplacianStage::Measures => "measures stage",
            LaplacianStage::Matrices => "matrices stage",
        };
        assert!(err.to_string().contains(name), "{err}");
    }
}

#[test]
fn invalid_options_fail_before_the_first_report() {
    let seq = bar(3);
    let opts = LaplacianOptions {
        beta: -1.0,
        ..LaplacianOptions::default()
    };
    let mut calls = 0;
    let err = Laplacian::new_with_progress(seq, &opts, &mut |_| {
        calls += 1;
        true
    })
    .unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidArgument);
    assert_eq!(calls, 0);
}
