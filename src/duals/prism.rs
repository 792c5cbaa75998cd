//! The integrals of one triangle over one interval `k..k+1`: the half next
//! to frame `k` and the half next to frame `k+1` (SPEC §3), with the
//! degenerate policy applied.

use super::moving_triangle::{AreaIntegrand, CotangentIntegrand, DipIntegrand, MovingTriangle};
use super::options::{DualOptions, SpatialDual};
use super::segment_integral::segment_length_integral;
use crate::error::Result;
use crate::geometry::{self, Vec3, sub};
use crate::quadrature::{self, Integrand, NotConverged, Quadrature};
use crate::sequence::{DegeneratePolicy, MeshSequence};

/// The time integrals of one triangle over one half interval.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct HalfIntegrals {
    /// `int A(lambda) dlambda`.
    pub(super) area: f64,
    /// Per corner `c`, for the edge opposite `c`: `int cot(theta_c)/2` (cotangent
    /// dual) or `int |s_c(lambda)|` (barycentric dual).
    pub(super) spatial: [f64; 3],
    /// Deepest bisection level used, [`NOT_ADAPTIVE`] for fixed nodes.
    pub(super) depth: u8,
}

/// The integrals of one triangle over one interval `k..k+1`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct PrismIntegrals {
    /// `[lambda in 0..1/2 (frame k), lambda in 1/2..1 (frame k+1)]`.
    pub(super) halves: [HalfIntegrals; 2],
    /// `A(1/2)`, the area at mid-interval.
    pub(super) mid_area: f64,
}

pub(super) const HALVES: [(f64, f64); 2] = [(0.0, 0.5), (0.5, 1.0)];

/// [`HalfIntegrals::depth`] of a fixed-node integral.
pub(super) const NOT_ADAPTIVE: u8 = u8::MAX;

/// The corner positions of triangle `f` at frames `k` and `k+1`.
fn corners(seq: &MeshSequence, k: usize, f: usize) -> ([Vec3; 3], [Vec3; 3]) {
    let t = seq.connectivity().triangles()[f];
    let (p0, p1) = (seq.frame(k), seq.frame(k + 1));
    let [a, b, c] = t.map(|v| v as usize);
    ([p0[a], p0[b], p0[c]], [p1[a], p1[b], p1[c]])
}

/// Integrals of triangle `f` over interval `k`, with degeneracies skipped and
/// non-convergence handled per the policy.
pub(super) fn prism(
    seq: &MeshSequence,
    opts: &DualOptions,
    k: usize,
    f: usize,
) -> Result<PrismIntegrals> {
    let skip = opts.degenerate == DegeneratePolicy::Skip;
    if skip && seq.is_collapsing(k, f) {
        return Ok(PrismIntegrals::default());
    }
    let (q0, q1) = corners(seq, k, f);
    let edges = MovingTriangle::new(q0, q1);
    let mut out = PrismIntegrals {
        mid_area: edges.area(0.5),
        ..Default::default()
    };
    for (half, &(l0, l1)) in HALVES.iter().enumerate() {
        if skip && seq.is_zero_area(k + half, f) {
            continue;
        }
        out.halves[half] = match half_integrals(&edges, &q0, &q1, opts, l0, l1) {
            Ok(h) => h,
            Err(_) if skip => HalfIntegrals::default(),
            Err((e, what)) => {
                let k = k + opts.first_frame;
                return Err(e.into_error(&format!(
                    "triangle {f}, interval {k} (frames {k}..{}), lambda in [{l0}, {l1}], {what}",
                    k + 1
                )));
            }
        };
    }
    Ok(out)
}

/// One half interval `[l0, l1]` of one triangle.
fn half_integrals(
    edges: &MovingTriangle,
    q0: &[Vec3; 3],
    q1: &[Vec3; 3],
    opts: &DualOptions,
    l0: f64,
    l1: f64,
) -> Result<HalfIntegrals, (NotConverged, &'static str)> {
    const COT_NAMES: [&str; 4] = [
        "area",
        "cotangent at corner 0",
        "cotangent at corner 1",
        "cotangent at corner 2",
    ];
    match opts.spatial_dual {
        SpatialDual::Cotangent => {
            let f = CotangentIntegrand(edges);
            let (v, depth) = match opts.quadrature {
                Quadrature::Adaptive { tol } => {
                    let r = quadrature::adaptive_integrand(&f, l0, l1, tol)
                        .or_else(|e| across_the_dip(edges, l0, l1, tol).ok_or(e))
                        .map_err(|e| (e, COT_NAMES[e.component]))?;
                    (r.value, r.depth as u8)
                }
                Quadrature::Fixed { nodes } => (
                    quadrature::fixed(&|l| f.value(l), l0, l1, nodes),
                    NOT_ADAPTIVE,
                ),
            };
            Ok(HalfIntegrals {
                area: v[0],
                spatial: [v[1], v[2], v[3]],
                depth,
            })
        }
        SpatialDual::Barycentric => {
            let f = AreaIntegrand(edges);
            let (area, depth) = match opts.quadrature {
                Quadrature::Adaptive { tol } => {
                    let r =
                        quadrature::adaptive_integrand(&f, l0, l1, tol).map_err(|e| (e, "area"))?;
                    (r.value[0], r.depth as u8)
                }
                Quadrature::Fixed { nodes } => (
                    quadrature::fixed(&|l| f.value(l), l0, l1, nodes)[0],
                    NOT_ADAPTIVE,
                ),
            };
            let spatial = [0, 1, 2].map(|c| {
                let (a, b) = (centroid_segment(q0, c), centroid_segment(q1, c));
                segment_length_integral(a, sub(b, a), l0, l1)
            });
            Ok(HalfIntegrals {
                area,
                spatial,
                depth,
            })
        }
    }
}

/// Where SPEC §3.4's rule does not converge on a half interval (a triangle
/// that nearly collapses: the cotangent's spike is narrower than its 30
/// bisections resolve, or rounds above its tolerance), the same rule on the
/// same integrals in the variable centred on the dip ([`DipIntegrand`]). The
/// half interval is cut at the critical points of `|n|^2`, so that `|n|` is
/// monotone on each part and each part's dip is at one of its ends (two near
/// collapses in one half interval get one each). `None` when a part does
/// not converge either.
fn across_the_dip(
    edges: &MovingTriangle,
    l0: f64,
    l1: f64,
    tol: f64,
) -> Option<quadrature::Integral<4>> {
    let inside = geometry::normal_critical_points(edges.normal_coefficients())
        .into_iter()
        .flatten()
        .filter(|&c| l0 < c && c < l1);
    let mut cuts: Vec<f64> = [l0, l1].into_iter().chain(inside).collect();
    cuts.sort_by(f64::total_cmp);
    let mut sum = quadrature::Integral {
        value: [0.0; 4],
        depth: 0,
    };
    for part in cuts.windows(2) {
        let dip = DipIntegrand::new(edges, part[0], part[1])?;
        let (u0, u1) = dip.range(part[0], part[1]);
        let r = quadrature::adaptive_integrand(&dip, u0, u1, tol).ok()?;
        for (s, v) in sum.value.iter_mut().zip(r.value) {
            *s += v;
        }
        sum.depth = sum.depth.max(r.depth);
    }
    Some(sum)
}

/// From the midpoint of the edge opposite corner `c` to the centroid:
/// `(2 q_c - q_{c+1} - q_{c+2}) / 6`.
fn centroid_segment(q: &[Vec3; 3], c: usize) -> Vec3 {
    let (a, b, o) = (q[(c + 1) % 3], q[(c + 2) % 3], q[c]);
    [0, 1, 2].map(|x| (2.0 * o[x] - a[x] - b[x]) / 6.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One triangle whose apex passes within `3 ratio` of its base line at
    /// `lambda = 1/4` (`max |n| = 3`): its normal is `(0, -z lambda, 1 - 4
    /// lambda)` with `z = 12 ratio`, exactly in floating point.
    fn near_collapse(ratio: f64) -> ([Vec3; 3], [Vec3; 3]) {
        let q0 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
        let q1 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -3.0, 12.0 * ratio]];
        (q0, q1)
    }

    /// The integrals of [`near_collapse`] over `[0, 1/2]` in closed form:
    /// `|n|^2 = A (x^2 + c^2)`, `x = lambda - 4/A`, `A = 16 + z^2`, `c = z/A`;
    /// `cot/2` is `1/(4|n|)` at corners 0 and 1, `|n|/2 - 1/(8|n|)` at 2.
    fn exact(ratio: f64) -> [f64; 4] {
        let z = 12.0 * ratio;
        let a = 16.0 + z * z;
        let c = z / a;
        // Antiderivatives of |n| and 1/|n| in x.
        let root = |x: f64| 0.5 * a.sqrt() * (x * x.hypot(c) + c * c * (x / c).asinh());
        let inverse = |x: f64| (x / c).asinh() / a.sqrt();
        let (x0, x1) = (-4.0 / a, 0.5 - 4.0 / a);
        let (root, inverse) = (root(x1) - root(x0), inverse(x1) - inverse(x0));
        [
            0.5 * root,
            0.25 * inverse,
            0.25 * inverse,
            0.5 * root - 0.125 * inverse,
        ]
    }

    fn opts() -> DualOptions {
        DualOptions {
            beta: 1.0,
            spatial_dual: SpatialDual::Cotangent,
            quadrature: Quadrature::default(),
            degenerate: DegeneratePolicy::Fail,
            first_frame: 0,
        }
    }

    /// Checks the integrals of `q0 -> q1` over `[l0, l1]` against `want`:
    /// within SPEC's tolerance (1e-10 of the largest) where its rule
    /// converges on its own, to rounding (1e-14) where it does not and the
    /// variable centred on the dip takes over. Returns whether SPEC's rule
    /// converged.
    fn check(q0: [Vec3; 3], q1: [Vec3; 3], (l0, l1): (f64, f64), want: [f64; 4]) -> bool {
        let edges = MovingTriangle::new(q0, q1);
        let spec_rule = quadrature::adaptive_integrand(&CotangentIntegrand(&edges), l0, l1, 1e-10);
        let h = half_integrals(&edges, &q0, &q1, &opts(), l0, l1)
            .unwrap_or_else(|(e, what)| panic!("{q1:?}, {what}: {e:?}"));
        let got = [h.area, h.spatial[0], h.spatial[1], h.spatial[2]];
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let bound = if spec_rule.is_ok() { 1e-10 } else { 1e-14 };
        for (c, (g, w)) in got.iter().zip(want).enumerate() {
            let err = (g - w).abs() / scale;
            assert!(
                err <= bound,
                "{q1:?}, component {c}: {g} vs {w} ({err:.1e}), depth {}",
                h.depth
            );
        }
        spec_rule.is_ok()
    }

    #[test]
    fn near_collapses_down_to_the_threshold_match_the_closed_form() {
        // SPEC's rule converges on its own down to 1e-8; from 1e-9 to just
        // above the validation threshold (1e-12) it does not.
        for ratio in [1e-6, 1e-7, 1e-8, 1e-9, 3e-10, 1e-10, 1e-11, 2e-12, 1.01e-12] {
            let (q0, q1) = near_collapse(ratio);
            let spec_rule = check(q0, q1, (0.0, 0.5), exact(ratio));
            assert_eq!(spec_rule, ratio >= 1e-8, "ratio {ratio:e}");
        }
    }

    #[test]
    fn a_triangle_nearly_flat_at_a_frame_matches_the_closed_form() {
        // The apex comes down to `delta` of the height above the base at frame
        // 1 (valid above 1e-12): |n| = 1 - k lambda, k = 1 - delta, and the
        // spike sits at the end of the half interval [1/2, 1].
        for delta in [1e-6f64, 1e-9, 1e-11, 2e-12] {
            let q0 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]];
            let q1 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, delta, 0.0]];
            // k as the triangle's polynomials have it (rounded); 1 - k and
            // 1 - k/2 are exact.
            let k: f64 = 1.0 - delta;
            // int |n| and int 1/|n| over [1/2, 1].
            let root = 0.5 - 0.375 * k;
            let inverse = ((1.0 - 0.5 * k) / (1.0 - k)).ln() / k;
            let want = [
                0.5 * root,
                0.25 * inverse,
                0.25 * inverse,
                0.5 * root - 0.125 * inverse,
            ];
            let spec_rule = check(q0, q1, (0.5, 1.0), want);
            assert_eq!(spec_rule, delta >= 1e-6, "delta {delta:e}");
        }
    }

    #[test]
    fn two_near_collapses_in_one_half_interval_match_a_graded_reference() {
        // A nearly planar triangle that flips and flips back inside [0, 1/2]:
        // n = (eps lambda, -eps, (lambda - 1/8)(lambda - 3/8)), all
        // coefficients exact in binary; |n| dips to eps (1.9e-10 of its
        // largest length, 0.54) at both roots.
        let eps = 1e-10;
        let q0 = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 3.0 / 64.0, eps]];
        let q1 = [[0.0, 0.0, 0.0], [1.0, 1.0, 0.0], [-1.0, -29.0 / 64.0, eps]];
        let edges = MovingTriangle::new(q0, q1);
        assert!(
            quadrature::adaptive_integrand(&CotangentIntegrand(&edges), 0.0, 0.5, 1e-10).is_err()
        );
        let h = half_integrals(&edges, &q0, &q1, &opts(), 0.0, 0.5)
            .unwrap_or_else(|(e, what)| panic!("{what}: {e:?}"));
        // The reference: Gauss-Legendre on pieces graded geometrically
        // towards each root r, in the offset x = lambda - r (so that the nodes
        // next to the root carry no rounding of lambda) and with n_z in
        // factored form: per corner c, -e_a.e_b over 2|n|.
        let integrand = |r: f64, x: f64| -> [f64; 4] {
            let l = r + x;
            let n = [eps * l, -eps, x * (x + r - (0.5 - r))];
            let norm = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            // Corners 0, b = (1, l, 0), c = (-l, 3/64 - l/2, eps).
            let (b, c) = ([1.0, l, 0.0], [-l, 3.0 / 64.0 - 0.5 * l, eps]);
            let dot = |u: [f64; 3], v: [f64; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
            let minus = |u: [f64; 3], v: [f64; 3]| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
            [
                0.5 * norm,
                dot(b, c) / (2.0 * norm),
                dot(minus(c, b), minus([0.0; 3], b)) / (2.0 * norm),
                dot(minus([0.0; 3], c), minus(b, c)) / (2.0 * norm),
            ]
        };
        let reference = |ratio: f64, nodes: usize| -> [f64; 4] {
            let mut cuts = vec![-0.125, 0.0, 0.125];
            let mut d = 0.125 * ratio;
            while d > 1e-16 {
                cuts.extend([-d, d]);
                d *= ratio;
            }
            cuts.sort_by(f64::total_cmp);
            let mut sum = [0.0; 4];
            for r in [0.125, 0.375] {
                for w in cuts.windows(2) {
                    let q = quadrature::fixed(&|x| integrand(r, x), w[0], w[1], nodes);
                    for c in 0..4 {
                        sum[c] += q[c];
                    }
                }
            }
            sum
        };
        let want = reference(0.5, 16);
        let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        // The reference itself: another grading and node count agree.
        for other in [reference(0.3, 16), reference(0.5, 12)] {
            for (a, b) in other.iter().zip(want) {
                assert!((a - b).abs() <= 1e-15 * scale, "{other:?} vs {want:?}");
            }
        }
        let got = [h.area, h.spatial[0], h.spatial[1], h.spatial[2]];
        for (c, (g, w)) in got.iter().zip(want).enumerate() {
            let err = (g - w).abs() / scale;
            assert!(err <= 1e-14, "component {c}: {g} vs {w} ({err:.1e})");
        }
    }
}
