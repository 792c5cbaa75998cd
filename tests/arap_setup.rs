//! A deform's set-up (the window's operator, the space-time and key-frame
//! factorisations) reports its progress and can be cancelled at any report.

use std::sync::Arc;

use meshseq::geometry::Vec3;
use meshseq::{
    ArapOptions, ArapSession, BarShape, ErrorKind, KeyFrame, MeshSequence, SetupProgress,
    SetupStage,
};

fn bar() -> Arc<MeshSequence> {
    Arc::new(BarShape::default().bending_sequence(6, 0.6).unwrap())
}

/// A session on frames 1..4 with handles on frame 2.
fn session(seq: &Arc<MeshSequence>) -> ArapSession {
    let mut s = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
    s.set_window(1, 4).unwrap();
    let p = seq.frame(2);
    let last = p.len() - 1;
    s.add_key_frame(KeyFrame::Handles {
        frame: 2,
        handles: vec![
            (0, p[0]),
            (last as u32, [p[last][0] + 0.1, p[last][1], p[last][2]]),
        ],
        method: Default::default(),
    })
    .unwrap();
    s
}

fn bits(p: &[Vec3]) -> Vec<[u64; 3]> {
    p.iter().map(|q| q.map(f64::to_bits)).collect()
}

/// Every set-up report of one deform, and its result.
fn reports(s: &mut ArapSession) -> (Vec<SetupProgress>, Vec<[u64; 3]>) {
    let mut seen = Vec::new();
    let mut record = |p: SetupProgress| {
        seen.push(p);
        true
    };
    s.deform_with_setup(None, Some(&mut record)).unwrap();
    (seen, bits(s.positions()))
}

#[test]
fn the_set_up_reports_assembly_then_each_factorisation() {
    let seq = bar();
    let mut plain = session(&seq);
    plain.deform(None).unwrap();
    let mut s = session(&seq);
    let (seen, result) = reports(&mut s);
    assert!(
        result == bits(plain.positions()),
        "the result depends on the callback"
    );
    // In order: the measures of the 5 intervals of frames 0..5, the
    // matrices, the space-time factorisation, then the key frame's.
    let stages: Vec<(SetupStage, Option<usize>)> =
        seen.iter().map(|p| (p.stage, p.key_frame)).collect();
    let mut expected = vec![(SetupStage::Measures, None), (SetupStage::Matrices, None)];
    expected.extend([(SetupStage::Analysis, None), (SetupStage::Numeric, None)]);
    expected.extend([
        (SetupStage::Analysis, Some(2)),
        (SetupStage::Numeric, Some(2)),
    ]);
    let mut order = stages.clone();
    order.dedup();
    assert_eq!(order, expected, "{seen:?}");
    let measures: Vec<_> = seen
        .iter()
        .filter(|p| p.stage == SetupStage::Measures)
        .map(|p| (p.done, p.total))
        .collect();
    assert_eq!(measures.first(), Some(&(0, 5)));
    assert_eq!(measures.last(), Some(&(5, 5)));
    for stage in [SetupStage::Analysis, SetupStage::Numeric] {
        for key_frame in [None, Some(2)] {
            let of: Vec<_> = seen
                .iter()
                .filter(|p| p.stage == stage && p.key_frame == key_frame)
                .collect();
            assert_eq!(
                of.first().map(|p| p.done),
                Some(0),
                "{stage:?} {key_frame:?}"
            );
            let last = of.last().unwrap();
            assert_eq!(last.done, last.total, "{stage:?} {key_frame:?}");
        }
    }
    // Everything is reused by the next deform: nothing to report.
    let (again, _) = reports(&mut s);
    assert!(again.is_empty(), "{again:?}");
}

#[test]
fn cancelling_at_any_set_up_report_keeps_the_result_and_the_session() {
    let seq = bar();
    let mut reference = session(&seq);
    reference.deform(None).unwrap();
    let n_reports = reports(&mut session(&seq)).0.len();
    assert!(n_reports >= 8, "{n_reports} reports");
    for stop_at in 0..n_reports {
        let mut s = session(&seq);
        let rest = bits(s.positions());
        let mut calls = 0;
        let mut cancel = |p: SetupProgress| {
            calls += 1;
            let _ = p;
            calls <= stop_at
        };
        let err = s.deform_with_setup(None, Some(&mut cancel)).unwrap_err();
        assert_eq!(
            err.kind(),
            ErrorKind::Cancelled,
            "at report {stop_at}: {err}"
        );
        assert_eq!(
            calls,
            stop_at + 1,
            "at report {stop_at}: reported after cancelling"
        );
        assert!(
            bits(s.positions()) == rest,
            "at report {stop_at}: the result changed"
        );
        // The session redoes what was cancelled and gives the same edit.
        s.deform(None).unwrap();
        assert!(
            bits(s.positions()) == bits(reference.positions()),
            "at report {stop_at}: the edit after the cancel differs"
        );
    }
}
