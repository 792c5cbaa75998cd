//! SPEC §3.4: the quadrature on real data. The adaptive rule against a much
//! finer reference and the fixed 4-node mode's error (printed for the
//! record). (§4.1 item 6, the barycentric closed form against adaptive
//! quadrature, is a unit test of the library's `duals::segment_integral`.)

mod common;
mod operator_support;

use meshseq::geometry::{Vec3, cross, dot, norm};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, Quadrature, SpatialDual};
use operator_support::{gauss_legendre, integrate, rel_err};
use rayon::prelude::*;

fn with_quadrature(q: Quadrature, dual: SpatialDual) -> LaplacianOptions {
    LaplacianOptions {
        quadrature: q,
        spatial_dual: dual,
        ..Default::default()
    }
}

/// Test-side reference for one triangle's half interval: `[int A, int cot_c/2]`
/// by recursive bisection of a 16-node Gauss–Legendre rule until two levels
/// agree to an absolute `1e-12 * (width / 1/2)` or to the rounding floor
/// `100 eps int (l0^2+l1^2+l2^2)/(8A)` of the piece (cotangents by the law of cosines from
/// interpolated positions). The rounding floor matters near a cotangent spike,
/// where no width-proportional criterion converges: the library's relative
/// rule cannot be tightened much below its default either (at 1e-12 it no
/// longer converges on elastic-cow).
fn reference_half(q0: [Vec3; 3], q1: [Vec3; 3], l0: f64, l1: f64) -> [f64; 4] {
    // Relative to corner 0, so that rounding is relative to the edges, not to
    // the distance from the origin (the difference is exact math, p_c - p_0
    // interpolates linearly too).
    let local = |q: [Vec3; 3]| q.map(|p| [p[0] - q[0][0], p[1] - q[0][1], p[2] - q[0][2]]);
    let (q0, q1) = (local(q0), local(q1));
    let f = |l: f64| {
        let p = [0, 1, 2].map(|c| [0, 1, 2].map(|x| (1.0 - l) * q0[c][x] + l * q1[c][x]));
        let e = |i: usize, j: usize| [p[j][0] - p[i][0], p[j][1] - p[i][1], p[j][2] - p[i][2]];
        let sq = |v: Vec3| dot(v, v);
        let n = cross(e(0, 1), e(0, 2));
        let area = 0.5 * norm(n);
        let len2 = [sq(e(1, 2)), sq(e(2, 0)), sq(e(0, 1))];
        let cot = |c: usize| (len2[(c + 1) % 3] + len2[(c + 2) % 3] - len2[c]) / (4.0 * area);
        // Scale of the terms each value is computed from (its rounding is relative to it).
        let terms = (len2[0] + len2[1] + len2[2]) / (8.0 * area);
        [
            area,
            cot(0) / 2.0,
            cot(1) / 2.0,
            cot(2) / 2.0,
            area,
            terms,
            terms,
            terms,
        ]
    };
    let g = gauss_legendre(16);
    fn refine(
        g: &(Vec<f64>, Vec<f64>),
        f: &impl Fn(f64) -> [f64; 8],
        a: f64,
        b: f64,
        whole: [f64; 8],
        depth: u32,
    ) -> [f64; 4] {
        let m = 0.5 * (a + b);
        let (left, right) = (integrate(g, f, a, m), integrate(g, f, m, b));
        let fine: [f64; 4] = [0, 1, 2, 3].map(|c| left[c] + right[c]);
        // Rounding floor: 100 eps times the integral of the terms' scale over the piece.
        let ok = (0..4).all(|c| {
            (fine[c] - whole[c]).abs()
                <= (1e-12 * (b - a) / 0.5).max(100.0 * f64::EPSILON * whole[4 + c])
        });
        if ok || depth == 40 {
            assert!(
                ok,
                "reference did not converge on [{a}, {b}]: fine {fine:?} whole {whole:?}"
            );
            return fine;
        }
        let (l, r) = (
            refine(g, f, a, m, left, depth + 1),
            refine(g, f, m, b, right, depth + 1),
        );
        [0, 1, 2, 3].map(|c| l[c] + r[c])
    }
    refine(&g, &f, l0, l1, integrate(&g, &f, l0, l1), 0)
}

/// Reference mass and cotangent weights of `seq` (beta = 1) from [`reference_half`].
fn reference_measures(seq: &MeshSequence) -> (Vec<f64>, Vec<f64>) {
    let (v, nf, nt) = (seq.n_vertices(), seq.n_frames(), seq.n_triangles());
    let conn = seq.connectivity();
    let ne = conn.n_edges();
    let t = seq.times();
    let halves: Vec<[[f64; 4]; 2]> = (0..(nf - 1) * nt)
        .into_par_iter()
        .map(|idx| {
            let (k, f) = (idx / nt, idx % nt);
            let tri = conn.triangles()[f];
            let (q0, q1) = (
                tri.map(|x| seq.frame(k)[x as usize]),
                tri.map(|x| seq.frame(k + 1)[x as usize]),
            );
            [
                reference_half(q0, q1, 0.0, 0.5),
                reference_half(q0, q1, 0.5, 1.0),
            ]
        })
        .collect();
    let h = |k: usize, i: usize| {
        let d = [0, 1, 2].map(|x| seq.frame(k + 1)[i][x] - seq.frame(k)[i][x]);
        ((t[k + 1] - t[k]).powi(2) + dot(d, d)).sqrt()
    };
    let (mut m, mut w) = (vec![0.0; nf * v], vec![0.0; nf * ne]);
    for k in 0..nf - 1 {
        for (f, tri) in conn.triangles().iter().enumerate() {
            let big_h = tri.iter().map(|&i| h(k, i as usize)).sum::<f64>() / 3.0;
            for (half, frame) in [(0, k), (1, k + 1)] {
                let r = halves[k * nt + f][half];
                for &i in tri {
                    m[frame * v + i as usize] += big_h * r[0] / 3.0;
                }
                for c in 0..3 {
                    w[frame * ne + conn.triangle_edges()[f][c] as usize] += big_h * r[1 + c];
                }
            }
        }
    }
    (m, w)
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
