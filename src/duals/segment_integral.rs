//! The barycentric dual's time integral in closed form (SPEC §3.2): the
//! length of a segment moving linearly, `int |a + lambda d| dlambda`.

use crate::geometry::{Vec3, cross, dot, norm};

/// `int_{l0}^{l1} |a + lambda d| dlambda` in closed form (SPEC §3.2), `l0 <= l1`.
///
/// This is `G(u(l1)) - G(u(l0))` with `G(u) = |d|/2 [u sqrt(u^2+c^2) + c^2
/// asinh(u/c)]`, rearranged so that no two large terms cancel: with
/// `P = (a + lambda d).d/|d|` (`= |d| u`), `Q = |a x d|/|d|` (`= |d| c`) and
/// `S = |a + lambda d|`, on one side of `lambda* = -(a.d)/|d|^2`
/// `u1 r1 - u0 r0` becomes `(u1-u0)(u1+u0)(u1^2+u0^2+c^2)/(u1 r1 + u0 r0)` and
/// the `asinh` difference `ln((P1+S1)/(P0+S0))` via `ln_1p` of an exact-width
/// quotient; across `lambda*` both parts are sums of like-signed terms (the
/// `asinh` ones evaluated as `asinh(P1/Q) + asinh(-P0/Q)`). So it
/// stays accurate as `d -> 0` and `c -> 0`; `d = 0` and `c = 0` are exact cases.
pub(super) fn segment_length_integral(a: Vec3, d: Vec3, l0: f64, l1: f64) -> f64 {
    let width = l1 - l0;
    let dd = dot(d, d);
    if dd == 0.0 || width == 0.0 {
        return norm(a) * width;
    }
    let dn = dd.sqrt();
    let ad = dot(a, d);
    let q = norm(cross(a, d)) / dn;
    let (p0, p1) = ((ad + l0 * dd) / dn, (ad + l1 * dd) / dn);
    let at = |l: f64| norm([a[0] + l * d[0], a[1] + l * d[1], a[2] + l * d[2]]);
    let (s0, s1) = (at(l0), at(l1));
    let q2_over_d = q * q / dn;
    let (term1, term2) = if p0 >= 0.0 || p1 <= 0.0 {
        let term1 = width * (p0 + p1) * (p0 * p0 + p1 * p1 + q * q) / (p0 * s0 + p1 * s1);
        let term2 = if q == 0.0 {
            0.0
        } else if p0 >= 0.0 {
            let x = width * dn * (s0 + s1 + p0 + p1) / ((s0 + s1) * (p0 + s0));
            q2_over_d * x.ln_1p()
        } else {
            let x = width * dn * (s0 + s1 - p0 - p1) / ((s0 + s1) * (s1 - p1));
            q2_over_d * x.ln_1p()
        };
        (term1, term2)
    } else {
        let term1 = (p1 * s1 - p0 * s0) / dn;
        // asinh(P1/Q) + asinh(-P0/Q): like-signed, accurate for |P| << Q (tiny d).
        let term2 = if q * q == 0.0 {
            0.0
        } else {
            q2_over_d * ((p1 / q).asinh() + (-p0 / q).asinh())
        };
        (term1, term2)
    };
    0.5 * (term1 + term2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two half intervals of an interval.
    const HALVES: [(f64, f64); 2] = [(0.0, 0.5), (0.5, 1.0)];
    use crate::geometry::dot;
    use crate::quadrature;

    /// Composite 16-node Gauss–Legendre on 4096 pieces, split at `lambda*`.
    fn reference(a: Vec3, d: Vec3, l0: f64, l1: f64) -> f64 {
        let f = |l: f64| [norm([a[0] + l * d[0], a[1] + l * d[1], a[2] + l * d[2]])];
        let dd = dot(d, d);
        let star = if dd > 0.0 { -dot(a, d) / dd } else { l0 };
        let mut cuts = vec![l0];
        if star > l0 && star < l1 {
            cuts.push(star);
        }
        cuts.push(l1);
        let mut s = 0.0;
        for w in cuts.windows(2) {
            let n = 4096;
            for p in 0..n {
                let x = w[0] + (w[1] - w[0]) * p as f64 / n as f64;
                let y = w[0] + (w[1] - w[0]) * (p + 1) as f64 / n as f64;
                s += quadrature::fixed(&f, x, y, 16)[0];
            }
        }
        s
    }

    #[test]
    fn closed_form_exact_cases() {
        // d = 0: constant length.
        let a = [0.3, -0.4, 1.2];
        assert_eq!(
            segment_length_integral(a, [0.0; 3], 0.5, 1.0),
            0.5 * norm(a)
        );
        // c = 0, crossing the origin at lambda = 0.25: int_0^0.5 |lambda - 0.25| * 2.
        let r = segment_length_integral([-0.5, 0.0, 0.0], [2.0, 0.0, 0.0], 0.0, 0.5);
        assert!((r - 0.125).abs() < 1e-16, "{r}");
        // c = 0, not crossing: linear length.
        let r = segment_length_integral([1.0, 0.0, 0.0], [2.0, 0.0, 0.0], 0.0, 0.5);
        assert!((r - 0.75).abs() < 1e-16, "{r}");
    }

    #[test]
    fn closed_form_matches_fine_quadrature() {
        let cases: [(Vec3, Vec3); 8] = [
            ([1.0, 0.2, -0.3], [-0.5, 0.7, 0.1]),
            ([1.0, 0.0, 0.0], [-2.0, 1e-7, 0.0]),
            ([1.0, 0.0, 0.0], [1e-9, 2e-9, 0.0]),
            ([0.1, 0.2, 0.3], [-0.4, -0.4, -0.6]),
            ([1.0, 1.0, 0.0], [-1.0, -1.0, 1e-12]),
            ([3.0, -1.0, 2.0], [0.01, 0.0, -0.02]),
            // Tiny d crossing lambda* = 0.2 (a cap vertex of the bar barely moving).
            ([1e-17, 0.0, 0.0577], [-1e-17, -2e-17, 0.0]),
            ([0.0, 0.0, 1.0], [1e-3, -1e-3, 1e-12]),
        ];
        for (a, d) in cases {
            for (l0, l1) in HALVES {
                let (got, want) = (
                    segment_length_integral(a, d, l0, l1),
                    reference(a, d, l0, l1),
                );
                assert!(
                    ((got - want) / want).abs() < 1e-13,
                    "a={a:?} d={d:?}: {got} vs {want}"
                );
            }
        }
    }

    /// Deterministic xorshift numbers.
    struct Rng(u64);

    impl Rng {
        /// Uniform in [0, 1).
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        /// Uniform in [-1, 1)^3.
        fn vec3(&mut self) -> Vec3 {
            [0, 1, 2].map(|_| 2.0 * self.next() - 1.0)
        }
    }

    /// `int_{l0}^{l1} |a + lambda d|` by the adaptive rule at 1e-14, split at lambda*.
    fn adaptive_length(a: Vec3, d: Vec3, l0: f64, l1: f64) -> f64 {
        let f = |l: f64| {
            let s = norm([a[0] + l * d[0], a[1] + l * d[1], a[2] + l * d[2]]);
            crate::quadrature::Sample {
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
            .map(|&(x, y)| crate::quadrature::adaptive(&f, x, y, 1e-14).unwrap().value[0])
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
        let mut rng = Rng(5u64.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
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
        for name in crate::test_data::SEQUENCES {
            let Some(seq) = crate::test_data::load_frames(name, 3) else {
                break;
            };
            for_each_segment(&seq, |a, d| check_closed_form(a, d, &mut worst));
        }
        eprintln!(
            "barycentric closed form vs adaptive 1e-14: worst relative difference {worst:.1e}"
        );
    }

    fn for_each_segment(seq: &crate::sequence::MeshSequence, mut f: impl FnMut(Vec3, Vec3)) {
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
}
