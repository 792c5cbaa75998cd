//! A triangle moving linearly between two frames (SPEC §2), as polynomials
//! in `lambda`, and the time integrands of its dual measures (SPEC §3.4):
//! area and the three `cot/2` with their envelopes, or the area alone.

use wide::f64x2;

use crate::geometry::{Vec3, cross, dot, sub};
use crate::quadrature::{Integrand, Sample};

/// A triangle moving linearly, as polynomials in `lambda`. With edge `c`
/// (opposite corner `c`, from corner `c+1` to `c+2`) `e_c = s_c + lambda d_c`:
/// the normal `n = e_1 x e_2 = n0 + lambda n1 + lambda^2 n2` (a vector
/// polynomial, so `|n|` keeps the accuracy of the interpolated edges near a
/// collapse) and the quadratics `-e_{c+1}.e_{c+2}` (`|e_{c+1}||e_{c+2}| cos
/// theta_c`). Evaluating them costs a fraction of re-forming the edges and
/// products at every node. The edges are kept for the rarely needed lengths.
#[derive(Debug, Clone, Copy)]
pub(super) struct MovingTriangle {
    normal: [Vec3; 3],
    cos: [[f64; 3]; 3],
    start: [Vec3; 3],
    delta: [Vec3; 3],
}

/// `[u.v, u.dv + du.v, du.dv]`: coefficients of `(u + l du).(v + l dv)`.
fn dot_poly(u: Vec3, du: Vec3, v: Vec3, dv: Vec3) -> [f64; 3] {
    [dot(u, v), dot(u, dv) + dot(du, v), dot(du, dv)]
}

#[inline]
fn quadratic(c: &[f64; 3], l: f64) -> f64 {
    c[0] + l * (c[1] + l * c[2])
}

impl MovingTriangle {
    pub(super) fn new(q0: [Vec3; 3], q1: [Vec3; 3]) -> Self {
        // Edge c runs from corner c+1 to corner c+2 (written out: this runs
        // once per prism and array closures here cost a tenth of the assembly).
        let s = [sub(q0[2], q0[1]), sub(q0[0], q0[2]), sub(q0[1], q0[0])];
        let e1 = [sub(q1[2], q1[1]), sub(q1[0], q1[2]), sub(q1[1], q1[0])];
        let d = [sub(e1[0], s[0]), sub(e1[1], s[1]), sub(e1[2], s[2])];
        let (sd, ds) = (cross(s[1], d[2]), cross(d[1], s[2]));
        let minus = |c: [f64; 3]| [-c[0], -c[1], -c[2]];
        MovingTriangle {
            normal: [
                cross(s[1], s[2]),
                [sd[0] + ds[0], sd[1] + ds[1], sd[2] + ds[2]],
                cross(d[1], d[2]),
            ],
            cos: [
                minus(dot_poly(s[1], d[1], s[2], d[2])),
                minus(dot_poly(s[2], d[2], s[0], d[0])),
                minus(dot_poly(s[0], d[0], s[1], d[1])),
            ],
            start: s,
            delta: d,
        }
    }

    /// The normal's coefficients `[n0, n1, n2]`.
    pub(super) fn normal_coefficients(&self) -> [Vec3; 3] {
        self.normal
    }

    /// `|e_c|^2` as a quadratic in `lambda`.
    fn squared_length(&self, c: usize) -> [f64; 3] {
        let (s, d) = (self.start[c], self.delta[c]);
        dot_poly(s, d, s, d)
    }

    /// `n(lambda)`, by Horner's rule in `lambda`.
    #[inline]
    fn normal_at(&self, l: f64) -> Vec3 {
        let [n0, n1, n2] = &self.normal;
        [0, 1, 2].map(|x| n0[x] + l * (n1[x] + l * n2[x]))
    }

    /// `|n(lambda)| = 2 A(lambda)` (`sqrt(n.n)`: coordinates are far from overflow).
    #[inline]
    fn twice_area(&self, l: f64) -> f64 {
        let n = self.normal_at(l);
        dot(n, n).sqrt()
    }

    pub(super) fn area(&self, l: f64) -> f64 {
        0.5 * self.twice_area(l)
    }
}

/// Area and the three `cot/2`; envelopes: area and `1/(2 sin theta_c)`.
pub(super) struct CotangentIntegrand<'a>(pub(super) &'a MovingTriangle);

impl Integrand<4> for CotangentIntegrand<'_> {
    #[inline]
    fn value(&self, l: f64) -> [f64; 4] {
        let t = self.0;
        let twice_area = t.twice_area(l);
        let inv = 0.5 / twice_area;
        [
            0.5 * twice_area,
            quadratic(&t.cos[0], l) * inv,
            quadratic(&t.cos[1], l) * inv,
            quadratic(&t.cos[2], l) * inv,
        ]
    }

    fn sample(&self, l: f64) -> Sample<4> {
        let value = self.value(l);
        let envelope = self.envelope_sum(&[l], &[1.0]);
        Sample { value, envelope }
    }

    /// The per-point terms ([`point_terms`]) summed in point order.
    #[inline]
    fn weighted_sum<const M: usize>(&self, ls: &[f64; M], ws: &[f64; M]) -> [f64; 4] {
        point_terms(self.0, ls, ws).map(|terms| terms.iter().fold(0.0, |sum, &x| sum + x))
    }

    /// The area is its own envelope; for the cotangents, `1/(2 sin theta) =
    /// sqrt(1/4 + (cot/2)^2) >= max(1/2, |cot/2|)` pointwise, and the weights
    /// are positive and sum to the width, so `S >= max(width/2, |Q8|)`.
    #[inline]
    fn scale_lower_bound(&self, q8: &[f64; 4], width: f64) -> Option<[f64; 4]> {
        let cot = |q: f64| q.abs().max(0.5 * width);
        Some([q8[0].abs(), cot(q8[1]), cot(q8[2]), cot(q8[3])])
    }

    /// The area and `1/(2 sin theta_c) = |e_a| |e_b| / (2 |n|)`, points side by side.
    fn envelope_sum<const M: usize>(&self, ls: &[f64; M], ws: &[f64; M]) -> [f64; 4] {
        let t = self.0;
        let twice_area: [f64; M] = std::array::from_fn(|q| t.twice_area(ls[q]));
        let inv: [f64; M] = std::array::from_fn(|q| 0.5 / twice_area[q]);
        let length = |c: usize| -> [f64; M] {
            let squared = t.squared_length(c);
            std::array::from_fn(|q| quadratic(&squared, ls[q]).sqrt())
        };
        let lengths = [length(0), length(1), length(2)];
        let mut sum = [0.0; 4];
        for q in 0..M {
            sum[0] += ws[q] * (0.5 * twice_area[q]);
            for c in 0..3 {
                let (a, b) = ((c + 1) % 3, (c + 2) % 3);
                sum[c + 1] += ws[q] * (lengths[a][q] * lengths[b][q] * inv[q]);
            }
        }
        sum
    }
}

/// The weighted integrand at `M` points, per component: `(w/2) |n|` (the
/// area) and, per corner, `-e_a.e_b (w/2) / |n|` (`cot/2`, the weight folded
/// into the one division per point). Two points per instruction (`wide`:
/// SSE2 lanes on x86-64, square roots and divisions included, which the
/// compiler does not pack by itself there), with exactly the scalar
/// operations per lane, so the bits are those of [`point_terms_scalar`].
#[inline(always)]
pub(super) fn point_terms<const M: usize>(
    t: &MovingTriangle,
    ls: &[f64; M],
    ws: &[f64; M],
) -> [[f64; M]; 4] {
    let mut out = [[0.0; M]; 4];
    let [n0, n1, n2] = &t.normal;
    for q in (0..M - M % 2).step_by(2) {
        let l = f64x2::new([ls[q], ls[q + 1]]);
        // c0 + l (c1 + l c2), as `quadratic`.
        let poly = |c0: f64, c1: f64, c2: f64| {
            f64x2::splat(c0) + l * (f64x2::splat(c1) + l * f64x2::splat(c2))
        };
        let n: [f64x2; 3] = std::array::from_fn(|x| poly(n0[x], n1[x], n2[x]));
        let twice_area = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let half_w = f64x2::splat(0.5) * f64x2::new([ws[q], ws[q + 1]]);
        let w_inv = half_w / twice_area;
        let mut store = |c: usize, v: f64x2| {
            let [a, b] = v.to_array();
            (out[c][q], out[c][q + 1]) = (a, b);
        };
        store(0, half_w * twice_area);
        for c in 0..3 {
            let [c0, c1, c2] = t.cos[c];
            store(c + 1, poly(c0, c1, c2) * w_inv);
        }
    }
    if M % 2 == 1 {
        let q = M - 1;
        let last = point_terms_scalar(t, &[ls[q]], &[ws[q]]);
        for c in 0..4 {
            out[c][q] = last[c][0];
        }
    }
    out
}

/// [`point_terms`] one point at a time.
#[inline(always)]
pub(super) fn point_terms_scalar<const M: usize>(
    t: &MovingTriangle,
    ls: &[f64; M],
    ws: &[f64; M],
) -> [[f64; M]; 4] {
    let mut out = [[0.0; M]; 4];
    for q in 0..M {
        let (l, half_w) = (ls[q], 0.5 * ws[q]);
        let twice_area = t.twice_area(l);
        let w_inv = half_w / twice_area;
        out[0][q] = half_w * twice_area;
        for c in 0..3 {
            out[c + 1][q] = quadratic(&t.cos[c], l) * w_inv;
        }
    }
    out
}

/// The area alone (its own envelope).
pub(super) struct AreaIntegrand<'a>(pub(super) &'a MovingTriangle);

impl Integrand<1> for AreaIntegrand<'_> {
    #[inline]
    fn value(&self, l: f64) -> [f64; 1] {
        [self.0.area(l)]
    }

    fn sample(&self, l: f64) -> Sample<1> {
        let value = self.value(l);
        Sample {
            value,
            envelope: value,
        }
    }

    fn scale_lower_bound(&self, q8: &[f64; 1], _width: f64) -> Option<[f64; 1]> {
        Some([q8[0].abs()])
    }
}

/// [`CotangentIntegrand`] in the variable `u` of `lambda = c + mu sinh(u)`
/// on a piece where `|n|` is monotone: `c` the end where `|n|` is least,
/// `mu = |n(c)| / |n'(c)|` the width of the cotangent's spike there; values
/// and envelopes times `dlambda/du = mu cosh(u)`.
///
/// For a triangle that nearly collapses, `cot/2 ~ 1/|n|` is a spike of
/// width `mu` that bisecting `lambda` resolves only at depth `log2(1/mu)`,
/// and whose values the `lambda` form evaluates with a relative rounding of
/// about `eps |n0| / |n(c)|` (the expanded normal cancels there). In `u` the
/// spike is a smooth bump of width about 1, and the normal is expanded about
/// `c`, `n(c + t) = m0 + t m1 + t^2 n2`: its terms are as small as `|n|`
/// next to the dip, so the values are smooth there (the rounding of `m0` is
/// one fixed perturbation of the triangle, not noise from node to node).
pub(super) struct DipIntegrand<'a> {
    triangle: &'a MovingTriangle,
    centre: f64,
    width: f64,
    /// `[m0, m1, n2]`, the normal's coefficients in `t = lambda - centre`.
    normal: [Vec3; 3],
}

impl<'a> DipIntegrand<'a> {
    /// Centred on the end of `[l0, l1]` where `|n|` is least (`|n|` monotone
    /// on it: no critical point of `|n|^2` inside); `None` when the normal's
    /// derivative vanishes there too, or the width is not a positive finite
    /// number.
    pub(super) fn new(triangle: &'a MovingTriangle, l0: f64, l1: f64) -> Option<Self> {
        let centre = if triangle.twice_area(l0) <= triangle.twice_area(l1) {
            l0
        } else {
            l1
        };
        let [_, n1, n2] = triangle.normal;
        let m0 = triangle.normal_at(centre);
        let m1 = [0, 1, 2].map(|x| n1[x] + 2.0 * centre * n2[x]);
        let width = dot(m0, m0).sqrt() / dot(m1, m1).sqrt();
        (width.is_finite() && width > 0.0).then_some(DipIntegrand {
            triangle,
            centre,
            width,
            normal: [m0, m1, n2],
        })
    }

    /// The range of `u` that maps onto `[l0, l1]`.
    pub(super) fn range(&self, l0: f64, l1: f64) -> (f64, f64) {
        let u = |l: f64| ((l - self.centre) / self.width).asinh();
        (u(l0), u(l1))
    }

    /// `lambda - centre`, `dlambda/du` and `|n|` at `u`.
    #[inline]
    fn map(&self, u: f64) -> (f64, f64, f64) {
        let t = self.width * u.sinh();
        let [m0, m1, n2] = &self.normal;
        let n = [0, 1, 2].map(|x| m0[x] + t * (m1[x] + t * n2[x]));
        (t, self.width * u.cosh(), dot(n, n).sqrt())
    }
}

impl DipIntegrand<'_> {
    /// The values at `u`, with `lambda` and `jacobian / (2 |n|)` for the envelopes.
    #[inline]
    fn values(&self, u: f64) -> ([f64; 4], f64, f64) {
        let (t, jacobian, twice_area) = self.map(u);
        let l = self.centre + t;
        let cos = &self.triangle.cos;
        let inv = 0.5 * jacobian / twice_area;
        let value = [
            0.5 * twice_area * jacobian,
            quadratic(&cos[0], l) * inv,
            quadratic(&cos[1], l) * inv,
            quadratic(&cos[2], l) * inv,
        ];
        (value, l, inv)
    }
}

impl Integrand<4> for DipIntegrand<'_> {
    fn value(&self, u: f64) -> [f64; 4] {
        self.values(u).0
    }

    fn sample(&self, u: f64) -> Sample<4> {
        let (value, l, inv) = self.values(u);
        let length = |c: usize| quadratic(&self.triangle.squared_length(c), l).sqrt();
        let lengths = [length(0), length(1), length(2)];
        let envelope = [
            value[0],
            lengths[1] * lengths[2] * inv,
            lengths[2] * lengths[0] * inv,
            lengths[0] * lengths[1] * inv,
        ];
        Sample { value, envelope }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two half intervals of an interval.
    const HALVES: [(f64, f64); 2] = [(0.0, 0.5), (0.5, 1.0)];
    use crate::quadrature;

    /// The cotangent integrand without its cheap scale bound: every integral
    /// takes the full path of SPEC §3.4 (envelopes at the top-level nodes).
    struct WithoutBound<'a>(CotangentIntegrand<'a>);

    impl Integrand<4> for WithoutBound<'_> {
        fn value(&self, l: f64) -> [f64; 4] {
            self.0.value(l)
        }
        fn sample(&self, l: f64) -> Sample<4> {
            self.0.sample(l)
        }
        fn weighted_sum<const M: usize>(&self, ls: &[f64; M], ws: &[f64; M]) -> [f64; 4] {
            self.0.weighted_sum(ls, ws)
        }
        fn envelope_sum<const M: usize>(&self, ls: &[f64; M], ws: &[f64; M]) -> [f64; 4] {
            self.0.envelope_sum(ls, ws)
        }
    }

    #[test]
    fn packed_and_scalar_point_terms_give_the_same_bits() {
        let q0 = [[0.1, -0.3, 0.2], [1.2, 0.1, -0.4], [0.3, 0.9, 0.05]];
        let q1 = [[0.15, -0.2, 0.1], [1.0, 0.3, -0.2], [0.2, 1.1, 0.3]];
        let t = MovingTriangle::new(q0, q1);
        let ls: [f64; 5] = [0.01, 0.13, 0.29, 0.37, 0.49];
        let ws: [f64; 5] = [0.03, 0.07, 0.11, 0.13, 0.17];
        let bits = |x: [[f64; 5]; 4]| x.map(|r| r.map(f64::to_bits));
        assert_eq!(
            bits(point_terms(&t, &ls, &ws)),
            bits(point_terms_scalar(&t, &ls, &ws))
        );
    }

    #[test]
    fn the_scale_bound_changes_no_bit() {
        // Random triangles under large random motions (obtuse, nearly flat,
        // angles crossing 90 degrees), and a right angle that stays right.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut cases: Vec<([Vec3; 3], [Vec3; 3])> = (0..3000)
            .map(|n| {
                let motion = [0.01, 0.1, 0.5][n % 3];
                let q0: [Vec3; 3] =
                    std::array::from_fn(|_| [uniform(), uniform(), 0.3 * uniform()]);
                let q1 = q0.map(|p| p.map(|x| x + motion * uniform()));
                (q0, q1)
            })
            .collect();
        // Flips: one corner crosses the opposite edge during the interval (the
        // normal reverses, the cotangent spikes far above S): the pieces that
        // resolve the spike are accepted by their own envelope E, mostly via
        // the cheap bound.
        cases.extend((0..1500).map(|n| {
            let q0: [Vec3; 3] = std::array::from_fn(|_| [uniform(), uniform(), 0.3 * uniform()]);
            let mut q1 = q0.map(|p| p.map(|x| x + 0.01 * uniform()));
            let c = n % 3;
            let (a, b) = (q0[(c + 1) % 3], q0[(c + 2) % 3]);
            let e = sub(b, a);
            let r = sub(q0[c], a);
            let t = dot(r, e) / dot(e, e);
            // Reflect across the opposite edge's line, plus an out-of-line
            // offset of 10^-(1..7) so that |n| dips but does not vanish.
            let offset = 10f64.powi(-(1 + n as i32 % 7)) * uniform();
            q1[c] = std::array::from_fn(|x| 2.0 * (a[x] + t * e[x]) - q0[c][x] + offset);
            (q0, q1)
        }));
        let right = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        cases.push((right, right.map(|p| p.map(|x| 2.0 * x))));
        let (mut fast, mut bisected, mut deepest) = (0, 0, 0);
        for (q0, q1) in cases {
            let t = MovingTriangle::new(q0, q1);
            for (l0, l1) in HALVES {
                let with = quadrature::adaptive_integrand(&CotangentIntegrand(&t), l0, l1, 1e-10);
                let without = quadrature::adaptive_integrand(
                    &WithoutBound(CotangentIntegrand(&t)),
                    l0,
                    l1,
                    1e-10,
                );
                match (with, without) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(a.depth, b.depth);
                        assert_eq!(a.value.map(f64::to_bits), b.value.map(f64::to_bits));
                        deepest = deepest.max(a.depth);
                        if a.depth == 0 {
                            fast += 1;
                        } else {
                            bisected += 1;
                        }
                    }
                    (Err(a), Err(b)) => assert_eq!(a, b),
                    (a, b) => panic!("{a:?} vs {b:?}"),
                }
            }
        }
        // Both paths were exercised, and flips bisect deeply.
        assert!(
            fast > 100 && bisected > 1000 && deepest > 12,
            "{fast} accepted at once, {bisected} bisected, deepest {deepest}"
        );
    }
}
