//! Near collapses just above the validation threshold of SPEC §1 (relative
//! 1e-12): one triangle whose apex passes within `ratio * max |n|` of its base
//! line at lambda = 1/4. Noise on the shared sequences comes no closer than
//! about 1e-6 (deepest bisection 21, `docs/RELIABILITY.md`, "Noisy captures");
//! this pins down what happens closer.

use std::sync::Arc;

use meshseq::{ErrorKind, Laplacian, LaplacianOptions, MeshSequence, SequenceOptions, SpatialDual};

/// The triangle of frame 0 and frame 1: normals of length 1 and about 3,
/// the smallest (at lambda = 1/4) about `3 * ratio`.
fn near_collapse(ratio: f64) -> Result<Arc<MeshSequence>, meshseq::Error> {
    let z = 12.0 * ratio;
    let f0 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
    let f1 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -3.0, z]];
    MeshSequence::new(
        3,
        vec![[0, 1, 2]],
        [f0, f1].concat(),
        None,
        SequenceOptions::default(),
    )
    .map(Arc::new)
}

fn operator(seq: &Arc<MeshSequence>, dual: SpatialDual) -> meshseq::Result<Laplacian> {
    Laplacian::new(
        seq.clone(),
        &LaplacianOptions {
            spatial_dual: dual,
            ..Default::default()
        },
    )
}

#[test]
fn below_the_threshold_is_a_collapse() {
    let e = near_collapse(1e-13).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::CollapsingTriangle);
    assert!(e.message().contains("triangle 0"), "{e}");
}

#[test]
fn near_collapses_down_to_1e_8_get_a_cotangent_operator() {
    for ratio in [1e-6, 1e-7, 1e-8] {
        let seq = near_collapse(ratio).unwrap();
        let lap = operator(&seq, SpatialDual::Cotangent)
            .unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
        assert!(lap.stiffness().values().iter().all(|x| x.is_finite()));
        assert!(lap.mass().iter().all(|&m| m.is_finite() && m > 0.0));
    }
}

#[test]
fn closer_near_collapses_are_valid_and_fail_only_with_a_named_quadrature_error() {
    for ratio in [1e-11, 1e-10, 1e-9] {
        let seq = near_collapse(ratio).unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
        let bary = operator(&seq, SpatialDual::Barycentric)
            .unwrap_or_else(|e| panic!("ratio {ratio:e}, barycentric: {e}"));
        assert!(bary.stiffness().values().iter().all(|x| x.is_finite()));
        // The cotangent spike is narrower than 30 bisections resolve (today
        // from 1e-12 to about 3e-9): an operator with finite values, or a
        // named error naming the triangle and interval, never anything else.
        match operator(&seq, SpatialDual::Cotangent) {
            Ok(lap) => assert!(lap.stiffness().values().iter().all(|x| x.is_finite())),
            Err(e) => {
                assert_eq!(
                    e.kind(),
                    ErrorKind::QuadratureNotConverged,
                    "ratio {ratio:e}: {e}"
                );
                assert!(e.message().starts_with("triangle 0, interval 0"), "{e}");
            }
        }
    }
}
