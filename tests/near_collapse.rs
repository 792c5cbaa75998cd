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
fn near_collapses_down_to_1e_9_get_a_cotangent_operator() {
    // 3e-9 and 1e-9 reach the depth limit with the cotangent's rounding above
    // the rule's tolerance (they failed before `DEPTH_LIMIT_TOLERANCE`).
    for ratio in [1e-6, 1e-7, 1e-8, 3e-9, 1e-9] {
        let seq = near_collapse(ratio).unwrap();
        let lap = operator(&seq, SpatialDual::Cotangent)
            .unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
        assert!(lap.stiffness().values().iter().all(|x| x.is_finite()));
        assert!(lap.mass().iter().all(|&m| m.is_finite() && m > 0.0));
    }
}

#[test]
fn closer_near_collapses_are_valid_and_fail_only_with_a_named_quadrature_error() {
    for ratio in [1e-11, 1e-10, 3e-10] {
        let seq = near_collapse(ratio).unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
        let bary = operator(&seq, SpatialDual::Barycentric)
            .unwrap_or_else(|e| panic!("ratio {ratio:e}, barycentric: {e}"));
        assert!(bary.stiffness().values().iter().all(|x| x.is_finite()));
        // The cotangent spike is narrower than 30 bisections resolve (today
        // from 1e-12 to about 3e-10): an operator with finite values, or a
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

/// A triangle of a smoothed noisy samba (i.i.d. noise 0.3 mean edge lengths,
/// one space-time smoothing step; triangle 12011, frames 4 and 5), exactly:
/// its normal dips to 1.8e-7 of its largest length, far above the threshold,
/// but its coordinates are about 100 edge lengths from the origin, so the
/// normal there carries a relative rounding of 1e-11 to 2e-10 and the
/// cotangent cannot be evaluated to the rule's 1e-10. The rule of SPEC §3.4
/// alone stopped at the depth limit ("no convergence within 30 bisections");
/// the depth limit's own tolerance (`quadrature::DEPTH_LIMIT_TOLERANCE`)
/// accepts those pieces.
#[test]
fn a_cotangent_limited_by_rounding_gets_an_operator() {
    let bits: [[u64; 3]; 6] = [
        [0x3fd755fadcd4b9f8, 0x3ff31faa220f63f9, 0x3fad6a928a855b99],
        [0x3fd710da06d0421f, 0x3ff33f712754ecb2, 0x3fb20ca04c627af7],
        [0x3fd6cc615ce63195, 0x3ff2ff055e714774, 0x3fb02ea9b65db276],
        [0x3fd6aac8937531ec, 0x3ff318f175a5705e, 0x3fac32e2e2518284],
        [0x3fd7459ab1c71c9e, 0x3ff31ad9650caf74, 0x3fb264186ae65cb0],
        [0x3fd6fb7df4d71ec4, 0x3ff31c1c1900f2d3, 0x3fb0360e08264373],
    ];
    let positions: Vec<[f64; 3]> = bits.iter().map(|p| p.map(f64::from_bits)).collect();
    let seq = Arc::new(
        MeshSequence::new(
            3,
            vec![[0, 1, 2]],
            positions,
            Some(vec![4.0, 5.0]),
            SequenceOptions::default(),
        )
        .expect("valid: the normal stays above 1e-12 of its largest length"),
    );
    let beta = f64::from_bits(0x3f3a2139dbcde58d);
    let lap = Laplacian::new(
        seq,
        &LaplacianOptions {
            beta,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(lap.stiffness().values().iter().all(|x| x.is_finite()));
    assert!(lap.mass().iter().all(|&m| m.is_finite() && m > 0.0));
    // And W stays a Laplacian: its rows sum to zero to rounding.
    let w = lap.stiffness();
    for i in 0..w.n() {
        let ptr = w.pattern().indptr();
        let row = &w.values()[ptr[i]..ptr[i + 1]];
        let largest = row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let sum: f64 = row.iter().sum();
        assert!(sum.abs() <= 1e-12 * largest, "row {i}: {row:?}");
    }
}
