//! SPEC §3.4: the quadrature on real data. The adaptive rule against a much
//! finer reference and the fixed 4-node mode's error (printed for the
//! record). (§4.1 item 6, the barycentric closed form against adaptive
//! quadrature, is a unit test of the library's `duals::segment_integral`.)

mod common;
mod operator_support;

use meshseq::{Laplacian, LaplacianOptions, Quadrature, SpatialDual};
use operator_support::{reference_measures, rel_err};

fn with_quadrature(q: Quadrature, dual: SpatialDual) -> LaplacianOptions {
    LaplacianOptions {
        quadrature: q,
        spatial_dual: dual,
        ..Default::default()
    }
}

#[test]
fn adaptive_rule_matches_a_fine_reference_on_real_data() {
    for name in common::SEQUENCES {
        let Some(seq) = common::load(name) else {
            return;
        };
        let (m_ref, w_ref) = reference_measures(&seq);
        for dual in [SpatialDual::Cotangent, SpatialDual::Barycentric] {
            let run = |q| Laplacian::new(seq.clone(), &with_quadrature(q, dual)).unwrap();
            let (adaptive, fixed4, fixed16) = (
                run(Quadrature::default()),
                run(Quadrature::Fixed { nodes: 4 }),
                run(Quadrature::Fixed { nodes: 16 }),
            );
            let err = |l: &Laplacian| {
                let w = if dual == SpatialDual::Cotangent {
                    rel_err(l.spatial_weights(), &w_ref)
                } else {
                    0.0
                };
                [w, rel_err(l.mass(), &m_ref)]
            };
            let (a, f4, f16) = (err(&adaptive), err(&fixed4), err(&fixed16));
            let s = adaptive.quadrature_stats();
            eprintln!(
                "{name} {dual:?} vs reference: adaptive 1e-10 w {:.1e}, m {:.1e} | fixed 4 nodes w {:.1e}, m {:.1e} | fixed 16 w {:.1e}, m {:.1e} | adaptive max depth {}, {:.2}% bisected",
                a[0],
                a[1],
                f4[0],
                f4[1],
                f16[0],
                f16[1],
                s.max_depth,
                100.0 * s.bisected as f64 / s.integrations as f64
            );
            assert!(
                a.iter().all(|&e| e <= 1e-10),
                "{name} {dual:?}: adaptive error {a:?}"
            );
            // The adaptive rule is the accurate one; the fixed mode is documented as approximate.
            assert!(a[0] <= f4[0] && a[1] <= f4[1]);
        }
    }
}
