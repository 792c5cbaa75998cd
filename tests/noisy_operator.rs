//! SPEC §3.4 rev 3 on noisy captures: a sequence that passes validation gets
//! an operator, and its integrals agree with the fine test-side reference.
//! The noisy elastic-cow (i.i.d. Gaussian noise of 0.1 mean edge lengths)
//! has triangles that flip between frames; under rev 2 their cotangent
//! integrals did not converge within 30 bisections.

mod common;
mod operator_support;

use meshseq::{
    Laplacian, LaplacianOptions, MeshSequence, Noise, NoiseModel, SequenceOptions, SpatialDual,
};
use operator_support::{reference_measures, rel_err};

fn noisy(seq: &MeshSequence, model: NoiseModel, level: f64, seed: u64) -> MeshSequence {
    Noise { model, level, seed }
        .apply(seq, SequenceOptions::default())
        .expect("the noised sequence passes validation")
}

/// Triangles whose normal reverses between two consecutive frames.
fn flipping_triangles(seq: &MeshSequence) -> usize {
    let mut n = 0;
    for k in 0..seq.n_frames() - 1 {
        for t in seq.connectivity().triangles() {
            let normal = |p: &[[f64; 3]]| {
                let [a, b, c] = t.map(|v| p[v as usize]);
                meshseq::geometry::cross(meshseq::geometry::sub(b, a), meshseq::geometry::sub(c, a))
            };
            if meshseq::geometry::dot(normal(seq.frame(k)), normal(seq.frame(k + 1))) < 0.0 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn noisy_elastic_cow_gets_an_operator_close_to_the_reference() {
    let Some(clean) = common::load("elastic-cow") else {
        return;
    };
    let seq = std::sync::Arc::new(noisy(&clean, NoiseModel::Isotropic, 0.1, 0));
    let flips = flipping_triangles(&seq);
    assert!(
        flips > 0,
        "the noise flips no triangle: not the failing case"
    );
    let (m_ref, w_ref) = reference_measures(&seq);
    for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
        let opts = LaplacianOptions {
            spatial_dual: dual,
            ..Default::default()
        };
        let lap = Laplacian::new(seq.clone(), &opts)
            .unwrap_or_else(|e| panic!("{dual:?} on the noisy cow ({flips} flips): {e}"));
        let s = lap.quadrature_stats();
        let m = rel_err(lap.mass(), &m_ref);
        let w = if dual == SpatialDual::Cotangent {
            rel_err(lap.spatial_weights(), &w_ref)
        } else {
            0.0
        };
        eprintln!(
            "noisy cow {dual:?} ({flips} flips): w {w:.1e}, m {m:.1e} vs reference, max depth {}, {:.2}% bisected",
            s.max_depth,
            100.0 * s.bisected as f64 / s.integrations as f64
        );
        assert!(w <= 1e-10 && m <= 1e-10, "{dual:?}: w {w:e}, m {m:e}");
        assert!(lap.mass().iter().all(|&x| x.is_finite() && x > 0.0));
        assert!(lap.spatial_weights().iter().all(|x| x.is_finite()));
    }
}
