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

/// `W`'s rows sum to zero to rounding, and every value is finite.
fn assert_a_laplacian(lap: &Laplacian, what: &str) {
    let w = lap.stiffness();
    let ptr = w.pattern().indptr();
    for i in 0..w.n() {
        let row = &w.values()[ptr[i]..ptr[i + 1]];
        assert!(
            row.iter().all(|x| x.is_finite()),
            "{what}, row {i}: {row:?}"
        );
        let largest = row.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let sum: f64 = row.iter().sum();
        assert!(sum.abs() <= 1e-12 * largest, "{what}, row {i}: {row:?}");
    }
    assert!(
        lap.mass().iter().all(|&m| m.is_finite() && m > 0.0),
        "{what}"
    );
}

#[test]
fn every_valid_near_collapse_gets_an_operator_with_both_duals() {
    // SPEC's rule converges on its own down to about 1e-8; below, the spike is
    // narrower than its 30 bisections resolve, and the cotangent integrals
    // are taken in a variable centred on the dip (they failed with
    // QUADRATURE_NOT_CONVERGED before, from 1e-12 to about 3e-10).
    for ratio in [
        1e-6, 1e-7, 1e-8, 3e-9, 1e-9, 3e-10, 1e-10, 1e-11, 3e-12, 1.01e-12,
    ] {
        let seq = near_collapse(ratio).unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
        for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
            let lap = operator(&seq, dual).unwrap_or_else(|e| panic!("ratio {ratio:e}: {e}"));
            assert_a_laplacian(&lap, &format!("ratio {ratio:e}, {dual:?}"));
        }
    }
}

/// A triangle of a smoothed noisy samba (i.i.d. noise 0.3 mean edge lengths,
/// one space-time smoothing step; triangle 12011, frames 4 and 5), exactly:
/// its normal dips to 1.8e-7 of its largest length, far above the threshold,
/// and the spike is resolved long before the depth limit; but near the dip
/// the expanded normal cancels to a relative rounding of 1e-11 to 2e-10
/// from one node to the next, and the rule of SPEC §3.4 cannot reach its
/// 1e-10 of the pieces' own envelope ("no convergence within 30
/// bisections"). In the variable centred on the dip the normal is expanded
/// about the dip, and the values are smooth.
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
    assert_a_laplacian(&lap, "samba triangle 12011");
}
