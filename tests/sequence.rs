//! Validation of mesh sequences (SPEC §1) and loading of the shared data.

mod common;

use meshseq::ErrorKind;
use meshseq::{DegeneratePolicy, MeshSequence, SequenceOptions};

fn strip() -> (Vec<[u32; 3]>, Vec<[f64; 3]>) {
    // Two triangles sharing edge (1,2).
    let tris = vec![[0, 1, 2], [1, 3, 2]];
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    (tris, p)
}

fn two_frames(p0: &[[f64; 3]], p1: &[[f64; 3]]) -> Vec<[f64; 3]> {
    p0.iter().chain(p1).copied().collect()
}

#[test]
fn shared_sequences_load_with_the_documented_counts() {
    // (name, V, F, K, boundary edges)
    let expected = [
        ("elastic-cow", 2904, 5804, 24, 0),
        ("samba", 9971, 19938, 25, 0),
        ("horse-gallop", 8431, 16843, 48, 19),
    ];
    for (name, v, f, k, b) in expected {
        let Some(seq) = common::load(name) else {
            return;
        };
        assert_eq!(
            (
                seq.n_vertices(),
                seq.n_triangles(),
                seq.n_frames(),
                seq.connectivity().n_boundary_edges()
            ),
            (v, f, k, b),
            "{name}"
        );
        assert!(seq.degeneracies().is_empty());
        let e = seq.connectivity().n_edges();
        assert_eq!(
            2 * e,
            3 * f + b,
            "{name}: every interior edge has two triangles"
        );
    }
}

#[test]
fn coincident_vertices_are_not_welded() {
    let Some(seq) = common::load("elastic-cow") else {
        return;
    };
    // 1-based 2210 and 2586 in the files: the surface touches itself there.
    let (a, b) = (2209, 2585);
    for k in 0..seq.n_frames() {
        assert_eq!(seq.frame(k)[a], seq.frame(k)[b]);
    }
    assert!(seq.connectivity().edge_index(a as u32, b as u32).is_none());
}

#[test]
fn zero_area_is_an_error_or_skipped() {
    let (tris, p) = strip();
    let mut flat = p.clone();
    flat[3] = [2.0, -1.0, 0.0]; // 1, 3, 2 collinear
    let pos = two_frames(&p, &flat);
    let e = MeshSequence::new(
        4,
        tris.clone(),
        pos.clone(),
        None,
        SequenceOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::ZeroAreaTriangle);
    assert_eq!(e.message(), "triangle 1 has zero area in frame 1");
    let skip = SequenceOptions {
        degenerate: DegeneratePolicy::Skip,
    };
    let seq = MeshSequence::new(4, tris, pos, None, skip).unwrap();
    assert_eq!(seq.degeneracies().zero_area, vec![(1, 1)]);
    assert!(seq.is_zero_area(1, 1) && !seq.is_zero_area(0, 1));
}

#[test]
fn collapse_between_frames_is_detected() {
    let (tris, p) = strip();
    let mut flipped = p.clone();
    flipped[3] = [-0.2, -0.2, 0.0]; // vertex 3 passes through edge (1,2)
    let pos = two_frames(&p, &flipped);
    let e = MeshSequence::new(
        4,
        tris.clone(),
        pos.clone(),
        None,
        SequenceOptions::default(),
    )
    .unwrap_err();
    assert_eq!(e.kind(), ErrorKind::CollapsingTriangle);
    assert_eq!(e.message(), "triangle 1 collapses between frames 0 and 1");
    let skip = SequenceOptions {
        degenerate: DegeneratePolicy::Skip,
    };
    let seq = MeshSequence::new(4, tris, pos, None, skip).unwrap();
    assert_eq!(seq.degeneracies().collapsing, vec![(0, 1)]);
}

#[test]
fn shared_data_never_collapses() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load(name) else {
            return;
        };
        assert!(seq.degeneracies().collapsing.is_empty(), "{name}");
    }
}

#[test]
fn times_are_validated() {
    let (tris, p) = strip();
    let pos: Vec<[f64; 3]> = (0..5).flat_map(|_| p.iter().copied()).collect();
    let bad = |t: Vec<f64>| {
        MeshSequence::new(
            4,
            tris.clone(),
            pos.clone(),
            Some(t),
            SequenceOptions::default(),
        )
        .unwrap_err()
    };
    let e = bad(vec![0.0, 1.0, 1.5, 2.0, 2.0]);
    assert_eq!(e.kind(), ErrorKind::TimesNotIncreasing);
    assert_eq!(e.message(), "times must increase: t[4]=2 after t[3]=2");
    let e = bad(vec![0.0, 1.0, f64::NAN, 2.0, 3.0]);
    assert_eq!(e.kind(), ErrorKind::NonFiniteTime);
    assert!(e.message().starts_with("t[2]=NaN"), "{e}");
    let e = bad(vec![0.0, 1.0]);
    assert_eq!(e.kind(), ErrorKind::DimensionMismatch);
    let seq = MeshSequence::new(
        4,
        tris.clone(),
        pos.clone(),
        None,
        SequenceOptions::default(),
    )
    .unwrap();
    assert_eq!(seq.times(), &[0.0, 1.0, 2.0, 3.0, 4.0]);
    let e = MeshSequence::new(4, tris, p, None, SequenceOptions::default()).unwrap_err();
    assert_eq!(e.message(), "K=1: at least 2 frames are needed");
}

#[test]
fn bounding_box_covers_all_frames() {
    let (tris, p) = strip();
    let moved: Vec<[f64; 3]> = p.iter().map(|q| [q[0] + 3.0, q[1], q[2] - 1.0]).collect();
    let seq = MeshSequence::new(
        4,
        tris,
        two_frames(&p, &moved),
        None,
        SequenceOptions::default(),
    )
    .unwrap();
    assert_eq!(seq.bounding_box(), ([0.0, 0.0, -1.0], [4.0, 1.0, 0.0]));
}

#[test]
fn mean_edge_length_and_frame_interval_are_the_model_units() {
    // The strip's 5 edges: four of length 1 and the diagonal sqrt(2); the
    // second frame is the first scaled by 3, at times 0.5 and 2.
    let (tris, p0) = strip();
    let p1: Vec<[f64; 3]> = p0.iter().map(|p| p.map(|x| 3.0 * x)).collect();
    let seq = MeshSequence::new(
        4,
        tris,
        two_frames(&p0, &p1),
        Some(vec![0.5, 2.0]),
        SequenceOptions::default(),
    )
    .unwrap();
    let one_frame = (4.0 + 2f64.sqrt()) / 5.0;
    assert!((seq.mean_edge_length() - 2.0 * one_frame).abs() < 1e-15);
    assert_eq!(seq.mean_frame_interval(), 1.5);
}

#[test]
fn an_unreadable_file_is_an_io_error_with_its_cause_as_source() {
    use std::error::Error as _;
    let missing = std::path::Path::new("no/such/dir/frame-000.obj");
    let err = meshseq::io::read_obj(missing).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::Io);
    assert!(err.message().contains("no/such/dir"), "{err}");
    let cause = err
        .source()
        .and_then(|s| s.downcast_ref::<std::io::Error>())
        .expect("the I/O error is the source");
    assert_eq!(cause.kind(), std::io::ErrorKind::NotFound);
    // Errors made without a cause have none.
    let plain = meshseq::Error::invalid_argument("x");
    assert!(plain.source().is_none());
}
