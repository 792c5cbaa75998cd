//! Cost proportional to the window: a session assembles only the frames its
//! window touches, and what it assembles is the whole operator's, bit for bit.

mod common;

use std::sync::Arc;

use meshseq::geometry::Vec3;
use meshseq::{
    ArapOptions, ArapSession, BarShape, DegeneratePolicy, ErrorKind, KeyFrame, Laplacian,
    LaplacianOptions, MeshSequence, SequenceOptions, Weighting,
};

/// Bits of `x[range]`, for exact comparisons with a readable failure.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn point_bits(p: &[Vec3]) -> Vec<[u64; 3]> {
    p.iter().map(|q| q.map(f64::to_bits)).collect()
}

/// Frames `first..=last` assembled alone give the whole operator's temporal
/// weights of their intervals, and the spatial weights and mass of every
/// frame whose two intervals (or one, at the ends of the sequence) they hold.
fn check_ranges(name: &str, seq: &Arc<MeshSequence>, whole: &Laplacian, ranges: &[(usize, usize)]) {
    let (v, e, k_all) = (
        seq.n_vertices(),
        seq.connectivity().n_edges(),
        seq.n_frames(),
    );
    for &(first, last) in ranges {
        let part = Arc::new(seq.frames(first, last).unwrap());
        assert_eq!(part.times(), &seq.times()[first..=last]);
        let lap = Laplacian::new(part, whole.options()).unwrap();
        let intervals = first * v..last * v;
        assert!(
            bits(lap.temporal_weights()) == bits(&whole.temporal_weights()[intervals]),
            "{name} frames {first}..={last}: temporal weights differ"
        );
        let lo = if first == 0 { 0 } else { first + 1 };
        let hi = if last == k_all - 1 { last } else { last - 1 };
        for k in lo..=hi {
            let local = k - first;
            assert!(
                bits(&lap.spatial_weights()[local * e..(local + 1) * e])
                    == bits(&whole.spatial_weights()[k * e..(k + 1) * e]),
                "{name} frames {first}..={last}: spatial weights of frame {k} differ"
            );
            assert!(
                bits(&lap.mass()[local * v..(local + 1) * v])
                    == bits(&whole.mass()[k * v..(k + 1) * v]),
                "{name} frames {first}..={last}: mass of frame {k} differs"
            );
        }
    }
}

/// The key frame in the middle of `window`, its lowest vertex moved up by a
/// tenth of the height and the highest held.
fn key_frame(seq: &MeshSequence, (k0, k1): (usize, usize)) -> KeyFrame {
    let frame = (k0 + k1) / 2;
    let p = seq.frame(frame);
    let by_height = |a: &usize, b: &usize| p[*a][1].total_cmp(&p[*b][1]);
    let low = (0..p.len()).min_by(by_height).unwrap();
    let high = (0..p.len()).max_by(by_height).unwrap();
    let lift = 0.1 * (p[high][1] - p[low][1]);
    KeyFrame::Handles {
        frame,
        handles: vec![
            (low as u32, [p[low][0], p[low][1] + lift, p[low][2]]),
            (high as u32, p[high]),
        ],
        method: Default::default(),
    }
}

/// A windowed session of its own and one on the whole operator's weights
/// make the same edit, bit for bit (points, kappa, iterations).
fn check_sessions(name: &str, seq: &Arc<MeshSequence>, whole: &Laplacian, options: ArapOptions) {
    let k_all = seq.n_frames();
    for window in [(0, 2), (3, 5), (k_all - 3, k_all - 1), (0, k_all - 1)] {
        let run = |mut s: ArapSession| {
            s.set_window(window.0, window.1).unwrap();
            s.add_key_frame(key_frame(seq, window)).unwrap();
            let stats = s.deform(None).unwrap();
            (point_bits(s.positions()), stats.kappa, stats.iterations)
        };
        let own = run(ArapSession::new(seq.clone(), options).unwrap());
        let given = run(ArapSession::with_laplacian(whole, options).unwrap());
        assert!(
            own.0 == given.0,
            "{name} window {window:?}: the results differ"
        );
        assert_eq!(
            (own.1.to_bits(), own.2),
            (given.1.to_bits(), given.2),
            "{name} window {window:?}: kappa or iterations differ"
        );
    }
}

#[test]
fn window_assembly_matches_the_whole_operator_on_the_shared_sequences() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 7) else {
            return;
        };
        let options = ArapOptions {
            max_iterations: 2,
            ..ArapOptions::default()
        };
        let whole = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap();
        check_ranges(
            name,
            &seq,
            &whole,
            &[(0, 2), (2, 5), (4, 6), (0, 6), (3, 4)],
        );
        check_sessions(name, &seq, &whole, options);
    }
}

#[test]
fn window_assembly_matches_for_a_wider_temporal_band_and_another_beta() {
    let seq = Arc::new(
        BarShape::default()
            .bending_sequence(9, std::f64::consts::FRAC_PI_3)
            .unwrap(),
    );
    for weighting in [Weighting::Dec, Weighting::uniform_gaussian_time()] {
        let options = ArapOptions {
            beta: 0.01,
            weighting,
            max_iterations: 6,
            ..ArapOptions::default()
        };
        let whole = Laplacian::new(
            seq.clone(),
            &LaplacianOptions {
                beta: 0.01,
                weighting,
                ..LaplacianOptions::default()
            },
        )
        .unwrap();
        check_sessions(weighting.name(), &seq, &whole, options);
    }
}

/// The bar over 10 frames with triangle 0 flattened in frame 7 (accepted by
/// the sequence under the skip policy).
fn bar_flat_at_frame_7() -> Arc<MeshSequence> {
    let clean = BarShape::default().static_sequence(10).unwrap();
    let (v, t) = (clean.n_vertices(), clean.connectivity().triangles()[0]);
    let mut p = clean.positions().to_vec();
    let [a, b, c] = t.map(|i| 7 * v + i as usize);
    p[c] = [0, 1, 2].map(|x| 0.5 * (p[a][x] + p[b][x]));
    let options = SequenceOptions {
        degenerate: DegeneratePolicy::Skip,
    };
    Arc::new(clean.with_positions(p, options).unwrap())
}

#[test]
fn only_the_frames_a_window_touches_are_assembled() {
    let seq = bar_flat_at_frame_7();
    // The whole operator refuses the flat triangle (fail policy)...
    let err = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::ZeroAreaTriangle);
    // ...and so does a session only when its window touches frame 7.
    let mut s = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
    s.set_window(1, 5).unwrap();
    s.add_key_frame(key_frame(&seq, (1, 5))).unwrap();
    let edited = s.deform(None).unwrap();
    assert!(edited.iterations >= 1);
    let after_first = s.positions().to_vec();
    // Frame 7 is the neighbour of the window [2, 6]: the interval 6..7
    // holds the flat triangle's prism.
    s.set_window(2, 6).unwrap();
    let err = s.deform(None).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::ZeroAreaTriangle, "{err}");
    assert!(
        err.message().contains("in frame 7"),
        "the error names the sequence's frame: {err}"
    );
    // Nothing changed, and the session still works on a window that does
    // not reach frame 7.
    assert!(point_bits(s.positions()) == point_bits(&after_first));
    s.set_window(1, 5).unwrap();
    s.deform(None).unwrap();
}

#[test]
fn a_range_of_frames_is_checked() {
    let seq = BarShape::default().static_sequence(5).unwrap();
    for (first, last) in [(3, 2), (0, 5), (2, 2)] {
        let err = seq.frames(first, last).unwrap_err();
        let kind = if first == last {
            ErrorKind::TooFewFrames
        } else {
            ErrorKind::InvalidArgument
        };
        assert_eq!(err.kind(), kind, "frames {first}..={last}: {err}");
    }
    let part = seq.frames(1, 4).unwrap();
    assert_eq!((part.n_frames(), part.frame(0)), (4, seq.frame(1)));
}
