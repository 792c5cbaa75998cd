//! Progress reports and cancel of [`Factor::new_with_progress`] and
//! [`Factor::refactor_with_progress`].

use std::sync::Arc;

use super::{Diagonal, Factor, FactorOptions, FactorProgress, FactorStage, SystemSpec};
use crate::error::ErrorKind;
use crate::operator::{Laplacian, LaplacianOptions};
use crate::synthetic::BarShape;

fn bar_operator(frames: usize) -> Laplacian {
    let seq = BarShape::default().bending_sequence(frames, 1.5).unwrap();
    Laplacian::new(Arc::new(seq), &LaplacianOptions::default()).unwrap()
}

fn spec(lap: &Laplacian) -> SystemSpec<'_> {
    SystemSpec {
        stiffness: lap.stiffness(),
        mass: lap.mass(),
        alpha: 0.5,
        diagonal: Diagonal::None,
        free: None,
        n_vertices: Some(lap.sequence().n_vertices()),
    }
}

fn options(parallel: bool) -> FactorOptions {
    FactorOptions {
        parallel,
        ..FactorOptions::default()
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

/// The factor and every report, on a pool of `threads` threads.
fn with_reports(
    spec: &SystemSpec,
    opts: &FactorOptions,
    threads: usize,
) -> (Factor, Vec<FactorProgress>) {
    let mut seen = Vec::new();
    let f = pool(threads)
        .install(|| {
            Factor::new_with_progress(spec, opts, &mut |p| {
                seen.push(p);
                true
            })
        })
        .unwrap();
    (f, seen)
}

fn bits(f: &Factor) -> Vec<u64> {
    f.l_values.iter().map(|x| x.to_bits()).collect()
}

fn stage(seen: &[FactorProgress], stage: FactorStage) -> Vec<(usize, usize)> {
    seen.iter()
        .filter(|p| p.stage == stage)
        .map(|p| (p.done, p.total))
        .collect()
}

#[test]
fn the_sequential_factorisation_reports_analysis_then_one_numeric_call() {
    let lap = bar_operator(6);
    let (f, seen) = with_reports(&spec(&lap), &options(false), 1);
    use FactorStage::{Analysis, Numeric};
    let expected = [
        (Analysis, 0, 2),
        (Analysis, 1, 2),
        (Analysis, 2, 2),
        (Numeric, 0, 1),
        (Numeric, 1, 1),
    ];
    let got: Vec<_> = seen.iter().map(|p| (p.stage, p.done, p.total)).collect();
    assert_eq!(got, expected);
    let plain = Factor::new(&spec(&lap), &options(false)).unwrap();
    assert_eq!(bits(&f), bits(&plain), "the callback changed the factor");
}

#[test]
fn the_parallel_factorisation_reports_supernodes_up_to_the_total() {
    let lap = bar_operator(12);
    let spec = spec(&lap);
    let plain = pool(1).install(|| Factor::new(&spec, &options(true)).unwrap());
    let mut numeric_reports = Vec::new();
    for threads in [1, 2] {
        let (f, seen) = with_reports(&spec, &options(true), threads);
        assert_eq!(
            stage(&seen, FactorStage::Analysis),
            [(0, 2), (1, 2), (2, 2)]
        );
        assert!(seen[..3].iter().all(|p| p.stage == FactorStage::Analysis));
        let numeric = stage(&seen, FactorStage::Numeric);
        let total = numeric[0].1;
        let super::SymbolicCholeskyRaw::Supernodal(sn) = f.analysis.chol.raw() else {
            panic!("a supernodal factor");
        };
        assert_eq!(total, sn.n_supernodes());
        assert!(numeric.iter().all(|&(_, t)| t == total));
        assert_eq!(numeric[0].0, 0);
        assert_eq!(numeric.last().unwrap().0, total);
        // The subtrees, then at least one level above them, each once.
        assert!(numeric.len() >= 3, "{numeric:?}");
        assert!(numeric.windows(2).all(|w| w[0].0 < w[1].0), "{numeric:?}");
        assert_eq!(bits(&f), bits(&plain), "{threads} threads with a callback");
        numeric_reports.push(numeric);
    }
    // The schedule depends on the tree alone: so do the reports.
    assert_eq!(numeric_reports[0], numeric_reports[1]);
}

#[test]
fn cancelling_at_any_report_cancels_naming_the_stage() {
    let lap = bar_operator(6);
    let spec = spec(&lap);
    for parallel in [false, true] {
        let (_, all) = with_reports(&spec, &options(parallel), 2);
        for (stop_at, report) in all.iter().enumerate() {
            let mut calls = 0;
            let err = pool(2)
                .install(|| {
                    Factor::new_with_progress(&spec, &options(parallel), &mut |_| {
                        calls += 1;
                        calls <= stop_at
                    })
                })
                .unwrap_err();
            assert_eq!(err.kind(), ErrorKind::Cancelled, "{err}");
            assert_eq!(calls, stop_at + 1, "no report after the cancel");
            let name = match report.stage {
                FactorStage::Analysis => "analysis stage",
                FactorStage::Numeric => "numeric stage",
            };
            assert!(err.to_string().contains(name), "{err}");
            assert!(err.to_string().contains("cancelled"), "{err}");
        }
    }
}

#[test]
fn the_first_report_comes_after_validation() {
    let lap = bar_operator(3);
    let mut spec = spec(&lap);
    spec.alpha = -1.0;
    let mut calls = 0;
    let err = Factor::new_with_progress(&spec, &options(false), &mut |_| {
        calls += 1;
        true
    })
    .unwrap_err();
    assert_eq!(err.kind(), ErrorKind::InvalidArgument);
    assert_eq!(calls, 0);
}

#[test]
fn refactor_reports_the_numeric_stage_only_and_honours_cancel() {
    let lap = bar_operator(8);
    let spec = spec(&lap);
    for parallel in [false, true] {
        let f = Factor::new(&spec, &options(parallel)).unwrap();
        let mut seen = Vec::new();
        let re = f
            .refactor_with_progress(2.0, Diagonal::None, &mut |p| {
                seen.push(p);
                true
            })
            .unwrap();
        assert!(seen.iter().all(|p| p.stage == FactorStage::Numeric));
        assert_eq!(seen[0].done, 0);
        assert_eq!(seen.last().unwrap().done, seen[0].total);
        assert!(re.shares_analysis_with(&f));
        let plain = f.refactor(2.0, Diagonal::None).unwrap();
        assert_eq!(bits(&re), bits(&plain));
        let err = f
            .refactor_with_progress(2.0, Diagonal::None, &mut |_| false)
            .unwrap_err();
        assert_eq!(err.kind(), ErrorKind::Cancelled);
        assert!(err.to_string().contains("numeric stage"), "{err}");
    }
}
