//! Space-time ARAP with the comparison weightings: the band in the ARAP
//! weights and graph, unedited sequences kept, edits with each weighting, a
//! session's weighting fixed, refused parameters.

use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{ArapOptions, ArapSession, ArapWeights, KeyFrame};
use meshseq::{ErrorKind, Laplacian, MeshSequence, Weighting};

#[path = "common/weighting.rs"]
mod weighting_common;
use weighting_common::{bending, gaussian, with};

/// Degree of every vertex in the mesh.
fn degrees(seq: &MeshSequence) -> Vec<usize> {
    let mut deg = vec![0; seq.n_vertices()];
    for &[i, j] in seq.connectivity().edges() {
        deg[i as usize] += 1;
        deg[j as usize] += 1;
    }
    deg
}

fn all_weightings() -> [Weighting; 4] {
    [
        Weighting::Dec,
        Weighting::Uniform,
        Weighting::uniform_gaussian_time(),
        gaussian(1.5, 3),
    ]
}

fn largest_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| norm(sub(*p, *q)))
        .fold(0.0, f64::max)
}

#[test]
fn bad_sigma_and_radius_are_refused() {
    let seq = bending(3);
    for (weighting, field) in [
        (gaussian(0.0, 2), "sigma"),
        (gaussian(f64::NAN, 2), "sigma"),
        (gaussian(-1.0, 2), "sigma"),
        (gaussian(1.0, 0), "radius"),
    ] {
        let options = ArapOptions {
            weighting,
            ..ArapOptions::default()
        };
        let e = ArapSession::new(seq.clone(), options).err().unwrap();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains(field), "{}", e.message());
    }
}

#[test]
fn arap_weights_carry_the_band() {
    let seq = bending(5);
    let lap = Laplacian::new(seq.clone(), &with(gaussian(1.0, 2))).unwrap();
    let w = ArapWeights::from_laplacian(&lap).unwrap();
    assert_eq!(w.radius(), 2);
    assert_eq!(w.temporal(1), w.temporal_at(1, 1));
    assert!(w.temporal_at(2, 2).iter().all(|&x| x == (-2.0f64).exp()));
    assert!(w.temporal_at(1, 3).iter().all(|&x| x == (-0.5f64).exp()));
    let (k, v, e) = (5, seq.n_vertices(), seq.connectivity().n_edges());
    let e1 = ArapWeights::new(k, v, e, vec![1.0; k * e], vec![1.0; (k - 1) * v]).unwrap();
    assert_eq!(e1.radius(), 1);
    let err =
        ArapWeights::with_band(k, v, e, 2, vec![1.0; k * e], vec![1.0; (k - 1) * v]).unwrap_err();
    assert_eq!(err.kind(), ErrorKind::DimensionMismatch);
    let ok = ArapWeights::with_band(k, v, e, 2, vec![1.0; k * e], vec![1.0; (2 * k - 3) * v]);
    assert!(ok.is_ok());
}

#[test]
fn arap_runs_with_each_weighting_and_keeps_an_unedited_sequence() {
    let seq = bending(6);
    let diag = seq.bounding_box_diagonal();
    for weighting in all_weightings() {
        let options = ArapOptions {
            weighting,
            ..ArapOptions::default()
        };
        let mut s = ArapSession::new(seq.clone(), options).unwrap();
        // A null edit: the key frame is its own rest frame.
        s.set_key_frames(vec![KeyFrame::Frame {
            frame: 3,
            positions: seq.frame(3).to_vec(),
        }])
        .unwrap();
        s.deform(None).unwrap();
        let moved = largest_distance(s.positions(), seq.positions());
        assert!(
            moved <= 1e-12 * diag,
            "{weighting:?}: null edit moved {:e} of the diagonal",
            moved / diag
        );
        // A real edit: frame 3 moved up by 0.2, frames 0 and 5 anchored.
        let lifted: Vec<Vec3> = seq
            .frame(3)
            .iter()
            .map(|p| [p[0], p[1] + 0.2, p[2]])
            .collect();
        s.set_key_frames(vec![KeyFrame::Frame {
            frame: 3,
            positions: lifted.clone(),
        }])
        .unwrap();
        let st = s.deform(None).unwrap();
        assert!(st.converged, "{weighting:?}");
        assert!(
            st.objective
                .windows(2)
                .all(|o| o[1] <= o[0] * (1.0 + 1e-12)),
            "{weighting:?}: objective increased"
        );
        assert!(largest_distance(s.frame(3), &lifted) <= 1e-3 * diag);
        assert!(largest_distance(s.frame(0), seq.frame(0)) <= 1e-3 * diag);
        // The edit reached the free frames between.
        assert!(largest_distance(s.frame(2), seq.frame(2)) > 0.02);
    }
}

#[test]
fn the_gaussian_band_enters_the_arap_system() {
    let seq = bending(6);
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let run = |weighting: Weighting| {
        let mut s = ArapSession::new(
            seq.clone(),
            ArapOptions {
                weighting,
                ..ArapOptions::default()
            },
        )
        .unwrap();
        let lifted: Vec<Vec3> = seq
            .frame(3)
            .iter()
            .map(|p| [p[0] + 0.2, p[1], p[2]])
            .collect();
        s.set_key_frames(vec![KeyFrame::Frame {
            frame: 3,
            positions: lifted,
        }])
        .unwrap();
        let st = s.deform(None).unwrap();
        (st.kappa, s.positions().to_vec())
    };
    // Default kappa = 1e5 x the mean diagonal of -W+: degree plus the
    // Gaussian weights of the band neighbours that exist.
    let (sigma, radius) = (1.2, 3);
    let weight = |d: usize| (-((d * d) as f64) / (2.0 * sigma * sigma)).exp();
    let deg = degrees(&seq);
    let mut total = 0.0;
    for k in 0..nf {
        for &di in &deg {
            let t: f64 = (1..=radius)
                .filter(|&d| d <= k)
                .chain((1..=radius).filter(|&d| k + d < nf))
                .map(weight)
                .sum();
            total += di as f64 + t;
        }
    }
    let want = 1e5 * total / (v * nf) as f64;
    let (kappa, wide) = run(gaussian(sigma, radius));
    assert!((kappa - want).abs() <= 1e-12 * want, "{kappa} vs {want}");
    // Offsets 2 and 3 change the result.
    let (_, narrow) = run(gaussian(sigma, 1));
    assert!(largest_distance(&wide, &narrow) > 1e-3);
}

#[test]
fn a_session_keeps_its_weighting() {
    let seq = bending(4);
    let lap = Laplacian::new(seq.clone(), &with(Weighting::Uniform)).unwrap();
    let e = ArapSession::with_laplacian(&lap, ArapOptions::default())
        .err()
        .unwrap();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    assert!(e.message().contains("weighting"), "{}", e.message());
    let options = ArapOptions {
        weighting: Weighting::Uniform,
        ..ArapOptions::default()
    };
    let mut s = ArapSession::with_laplacian(&lap, options).unwrap();
    let e = s
        .set_options(ArapOptions {
            weighting: Weighting::Dec,
            ..options
        })
        .unwrap_err();
    assert!(e.message().contains("weighting"), "{}", e.message());
    assert!(
        s.set_options(ArapOptions {
            max_iterations: 7,
            ..options
        })
        .is_ok()
    );
}
