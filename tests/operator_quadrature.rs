//! SPEC §3.4 and §4.1 item 6: the quadrature on real data. The adaptive rule
//! against a much finer reference, the fixed 4-node mode's error (printed for
//! the record), and the barycentric closed form against adaptive quadrature.

mod common;
mod operator_support;

use std::sync::Arc;

use meshseq::duals::segment_length_integral;
use meshseq::geometry::{Vec3, cross, dot, norm};
use meshseq::quadrature::{self, Sample};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, Quadrature, SpatialDual};
use operator_support::{Rng, rel_err};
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
    let g = quadrature::gauss_legendre(16);
    fn refine(
        g: &quadrature::GaussLegendre,
        f: &impl Fn(f64) -> [f64; 8],
        a: f64,
        b: f64,
        whole: [f64; 8],
        depth: u32,
    ) -> [f64; 4] {
        let m = 0.5 * (a + b);
        let (left, right) = (g.integrate(f, a, m), g.integrate(f, m, b));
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
    refine(g, &f, l0, l1, g.integrate(&f, l0, l1), 0)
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

/// `int_{l0}^{l1} |a + lambda d|` by the adaptive rule at 1e-14, split at lambda*.
fn adaptive_length(a: Vec3, d: Vec3, l0: f64, l1: f64) -> f64 {
    let f = |l: f64| {
        let s = norm([a[0] + l * d[0], a[1] + l * d[1], a[2] + l * d[2]]);
        Sample {
            value: [s],
            envelope: [s],
        }
    };
    let dd = dot(d, d);
    let star = if dd > 0.0 { -dot(a, d) / dd } else { l0 };
    let pieces = if star > l0 && star < l1 {
        vec![(l0, star), (star, l1)]
    } else {
        vec![(l0, l1)]
    };
    pieces
        .iter()
        .map(|&(x, y)| quadrature::adaptive(&f, x, y, 1e-14).unwrap().value[0])
        .sum()
}

fn check_closed_form(a: Vec3, d: Vec3, worst: &mut f64) {
    for (l0, l1) in [(0.0, 0.5), (0.5, 1.0)] {
        let (closed, quad) = (
            segment_length_integral(a, d, l0, l1),
            adaptive_length(a, d, l0, l1),
        );
        let e = ((closed - quad) / quad).abs();
        *worst = worst.max(e);
        assert!(
            e <= 1e-12,
            "a={a:?} d={d:?} [{l0},{l1}]: {closed} vs {quad}"
        );
    }
}

#[test]
fn barycentric_closed_form_matches_adaptive_quadrature() {
    let mut worst = 0.0;
    // Random segments, including nearly static ones (d -> 0) and ones passing
    // close to the origin (c -> 0).
    let mut rng = Rng::new(5);
    for case in 0..3000 {
        let a = rng.vec3();
        let d = match case % 3 {
            0 => rng.vec3(),
            1 => {
                let s = 10f64.powi(-(rng.next() * 12.0) as i32);
                let r = rng.vec3();
                [s * r[0], s * r[1], s * r[2]]
            }
            _ => {
                // Passes within c of the origin at lambda* in (0, 1).
                let star = rng.next();
                // Down to 1e-6: closer passes need more than 30 bisections at 1e-14
                // for the reference (c = 0 itself is an exact case, unit-tested).
                let c = 10f64.powi(-(rng.next() * 7.0) as i32);
                let r = rng.vec3();
                [
                    -(a[0] + c * r[0]) / star,
                    -(a[1] + c * r[1]) / star,
                    -(a[2] + c * r[2]) / star,
                ]
            }
        };
        check_closed_form(a, d, &mut worst);
    }
    // Every centroid segment of three real sequences (first 3 frames).
    for name in common::SEQUENCES {
        let Some(seq) = common::load_frames(name, 3) else {
            break;
        };
        for_each_segment(&seq, |a, d| check_closed_form(a, d, &mut worst));
    }
    eprintln!("barycentric closed form vs adaptive 1e-14: worst relative difference {worst:.1e}");
}

fn for_each_segment(seq: &Arc<MeshSequence>, mut f: impl FnMut(Vec3, Vec3)) {
    let seg = |q: [Vec3; 3], c: usize| {
        [0, 1, 2].map(|x| (2.0 * q[c][x] - q[(c + 1) % 3][x] - q[(c + 2) % 3][x]) / 6.0)
    };
    for k in 0..seq.n_frames() - 1 {
        for t in seq.connectivity().triangles() {
            let (q0, q1) = (
                t.map(|v| seq.frame(k)[v as usize]),
                t.map(|v| seq.frame(k + 1)[v as usize]),
            );
            for c in 0..3 {
                let (a, b) = (seg(q0, c), seg(q1, c));
                f(a, [b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
            }
        }
    }
}
