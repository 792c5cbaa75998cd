//! Numerical extremes: every case gives finite results or a named error,
//! never NaN or infinity silently.

use std::sync::Arc;

use meshseq::operator::{Laplacian, LaplacianOptions};
use meshseq::synthetic::BarShape;
use meshseq::{ErrorKind, MeshSequence};

fn all_finite(lap: &Laplacian) -> bool {
    [lap.stiffness(), lap.symmetric(), lap.unsymmetric()]
        .iter()
        .all(|m| m.values().iter().all(|x| x.is_finite()))
        && lap.mass().iter().all(|&m| m.is_finite() && m > 0.0)
}

fn finite_or_named(seq: &Arc<MeshSequence>, beta: f64) -> Result<(), ErrorKind> {
    let opts = LaplacianOptions {
        beta,
        ..LaplacianOptions::default()
    };
    match Laplacian::new(seq.clone(), &opts) {
        Ok(lap) => {
            assert!(
                all_finite(&lap),
                "beta = {beta:e}: non-finite values without an error"
            );
            Ok(())
        }
        Err(e) => {
            assert!(!e.message().is_empty());
            Err(e.kind())
        }
    }
}

#[test]
fn beta_over_the_useful_range_gives_finite_operators() {
    let bar = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let moving = Arc::new(bar.bending_sequence(4, 1.0).unwrap());
    let still = Arc::new(bar.static_sequence(4).unwrap());
    for beta in [1e-12, 1e-6, 1.0, 1e6, 1e12] {
        assert_eq!(
            finite_or_named(&moving, beta),
            Ok(()),
            "moving, beta = {beta:e}"
        );
        assert_eq!(
            finite_or_named(&still, beta),
            Ok(()),
            "static, beta = {beta:e}"
        );
    }
}

#[test]
fn beta_beyond_the_representable_range_is_a_named_error() {
    // Found by fuzzing: a subnormal beta made L overflow to infinity.
    let bar = BarShape {
        n_around: 6,
        n_along: 5,
        ..BarShape::default()
    };
    let still = Arc::new(bar.static_sequence(3).unwrap());
    for beta in [2.1219957905e-314, 1e-300, 1e300] {
        match finite_or_named(&still, beta) {
            Ok(()) => {}
            Err(kind) => assert_eq!(kind, ErrorKind::InvalidArgument, "beta = {beta:e}"),
        }
    }
}
