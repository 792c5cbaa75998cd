//! Dual cells of the space-time complex and their measures (SPEC §2–3):
//! temporal edge lengths, the prism time measure, vertex duals (mass),
//! spatial edge weights for both spatial duals, and temporal edge weights.
//!
//! Every time integral belongs to one (interval, triangle, half interval).
//! The intervals are integrated in parallel, each summing its triangles into
//! per-vertex and per-edge sums in triangle order; a frame's measures then add
//! the sums of the half intervals before and after it. The order of every sum
//! is fixed, so results do not depend on the thread count, and no `(K-1) x F`
//! array of prism integrals is ever held (on samba that was 42 MB of page
//! faults, the part of the assembly that scaled worst on two threads).

use rayon::prelude::*;
use wide::f64x2;

use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::geometry::{Vec3, cross, dot, norm, sub};
use crate::operator::LaplacianOptions;
use crate::quadrature::{self, Integrand, NotConverged, Quadrature, Sample};
use crate::sequence::{DegeneratePolicy, MeshSequence};

/// Which dual of a spatial edge is measured (SPEC §3.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpatialDual {
    /// Circumcentric dual, Hodge ratio `cot(theta)/2` integrated over time
    /// (default; the per-frame cotangent Laplacian for static sequences).
    #[default]
    Cotangent,
    /// The paper's centroid dual: midpoint-to-centroid segments, integrated in
    /// closed form and divided by the frame's edge length (all weights positive).
    Barycentric,
}

/// The measures of SPEC §2–3 for one sequence and one set of options.
///
/// Shapes (all frame-major, `V` vertices, `F` triangles, `E` edges, `K` frames):
/// temporal lengths `h` and weights `wt` are `(K-1) x V`, prism lengths `H` are
/// `(K-1) x F`, the mass `m` is `K x V`, spatial weights `w` are `K x E` (edge
/// order of [`crate::connectivity::Connectivity::edges`]).
#[derive(Debug, Clone, PartialEq)]
pub struct DualMeasures {
    temporal_lengths: Vec<f64>,
    prism_lengths: Vec<f64>,
    mass: Vec<f64>,
    spatial_weights: Vec<f64>,
    temporal_duals: Vec<f64>,
    temporal_weights: Vec<f64>,
    stats: QuadratureStats,
}

/// What the adaptive rule did (all zero for fixed-node quadrature).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QuadratureStats {
    /// Number of (triangle, half interval) integrations.
    pub integrations: usize,
    /// How many of them bisected at least once.
    pub bisected: usize,
    /// Deepest bisection level reached (0: none).
    pub max_depth: u32,
}

/// The time integrals of one triangle over one half interval.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct HalfIntegrals {
    /// `int A(lambda) dlambda`.
    area: f64,
    /// Per corner `c`, for the edge opposite `c`: `int cot(theta_c)/2` (cotangent
    /// dual) or `int |s_c(lambda)|` (barycentric dual).
    spatial: [f64; 3],
    /// Deepest bisection level used, [`NOT_ADAPTIVE`] for fixed nodes.
    depth: u8,
}

/// The integrals of one triangle over one interval `k..k+1`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct PrismIntegrals {
    /// `[lambda in 0..1/2 (frame k), lambda in 1/2..1 (frame k+1)]`.
    halves: [HalfIntegrals; 2],
    /// `A(1/2)`, the area at mid-interval.
    mid_area: f64,
}

const HALVES: [(f64, f64); 2] = [(0.0, 0.5), (0.5, 1.0)];

/// [`HalfIntegrals::depth`] of a fixed-node integral.
const NOT_ADAPTIVE: u8 = u8::MAX;

impl DualMeasures {
    /// Computes all measures of `seq` with `opts` (validated by the caller).
    ///
    /// Errors: a degenerate triangle flagged in `seq` under
    /// [`DegeneratePolicy::Fail`] (naming triangle and frame or interval), or an
    /// adaptive integral that does not converge (naming triangle, interval and
    /// half interval; under [`DegeneratePolicy::Skip`] the triangle gets zero
    /// weight on that half interval instead).
    pub fn new(seq: &MeshSequence, opts: &LaplacianOptions) -> Result<Self> {
        if opts.degenerate == DegeneratePolicy::Fail {
            reject_degeneracies(seq)?;
        }
        // Every array here is K x V, K x E or (K-1) x F: allocated fallibly.
        let temporal_lengths = temporal_lengths(seq, opts.beta)?;
        let prism_lengths = prism_lengths(seq, &temporal_lengths)?;
        let sums = interval_sums(seq, opts, &prism_lengths)?;
        let stats = total_stats(&sums);
        let mass = mass(seq, &sums)?;
        let spatial_weights = spatial_weights(seq, opts.spatial_dual, &sums)?;
        let temporal_duals = temporal_duals(seq, &sums)?;
        drop(sums);
        let mut temporal_weights = try_vec(temporal_duals.len(), 0.0)?;
        temporal_weights
            .par_iter_mut()
            .zip(&temporal_duals)
            .zip(&temporal_lengths)
            .for_each(|((w, &a), &h)| *w = a / h);
        Ok(DualMeasures {
            temporal_lengths,
            prism_lengths,
            mass,
            spatial_weights,
            temporal_duals,
            temporal_weights,
            stats,
        })
    }

    /// `h[k][i]`, `(K-1) x V`: 4D length of the temporal edge `v[k][i] -> v[k+1][i]`.
    pub fn temporal_lengths(&self) -> &[f64] {
        &self.temporal_lengths
    }

    /// `H[k][f]`, `(K-1) x F`: mean temporal length of prism `f x [k, k+1]`.
    pub fn prism_lengths(&self) -> &[f64] {
        &self.prism_lengths
    }

    /// `m[k][i]`, `K x V`: measure of the vertex dual (the mass).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// `w[k][e]`, `K x E`: spatial edge weights (dual measure / primal length).
    pub fn spatial_weights(&self) -> &[f64] {
        &self.spatial_weights
    }

    /// `dualT[k][i]`, `(K-1) x V`: barycentric area of vertex `i` at mid-interval.
    pub fn temporal_duals(&self) -> &[f64] {
        &self.temporal_duals
    }

    /// `wt[k][i] = dualT[k][i] / h[k][i]`, `(K-1) x V`: temporal edge weights.
    pub fn temporal_weights(&self) -> &[f64] {
        &self.temporal_weights
    }

    /// What the adaptive quadrature did.
    pub fn quadrature_stats(&self) -> QuadratureStats {
        self.stats
    }
}

fn reject_degeneracies(seq: &MeshSequence) -> Result<()> {
    let d = seq.degeneracies();
    if let Some(&(k, f)) = d.zero_area.first() {
        return Err(Error::new(
            ErrorKind::ZeroAreaTriangle,
            format!("triangle {f} has zero area in frame {k} (degenerate policy: fail)"),
        ));
    }
    if let Some(&(k, f)) = d.collapsing.first() {
        return Err(Error::new(
            ErrorKind::CollapsingTriangle,
            format!(
                "triangle {f} collapses between frames {k} and {} (degenerate policy: fail)",
                k + 1
            ),
        ));
    }
    Ok(())
}

/// `h[k][i] = sqrt(beta (t[k+1]-t[k])^2 + |p[k+1][i] - p[k][i]|^2)`, `(K-1) x V`.
fn temporal_lengths(seq: &MeshSequence, beta: f64) -> Result<Vec<f64>> {
    let (v, t) = (seq.n_vertices(), seq.times());
    let sqrt_beta = beta.sqrt();
    let mut h = try_vec((seq.n_frames() - 1) * v, 0.0)?;
    h.par_chunks_mut(v).enumerate().for_each(|(k, hk)| {
        let dt = sqrt_beta * (t[k + 1] - t[k]);
        let (p0, p1) = (seq.frame(k), seq.frame(k + 1));
        // One square root where squares can neither overflow nor underflow;
        // `hypot` (several times slower) for extreme beta or coordinates.
        let plain = (1e-150..1e150).contains(&dt);
        for (i, hi) in hk.iter_mut().enumerate() {
            let d = sub(p1[i], p0[i]);
            let squared = dot(d, d);
            *hi = if plain && squared < 1e300 {
                (dt * dt + squared).sqrt()
            } else {
                dt.hypot(squared.sqrt())
            };
        }
    });
    Ok(h)
}

/// `H[k][f] = (h[k][a] + h[k][b] + h[k][c]) / 3`, `(K-1) x F`.
fn prism_lengths(seq: &MeshSequence, h: &[f64]) -> Result<Vec<f64>> {
    let (v, tris) = (seq.n_vertices(), seq.connectivity().triangles());
    let mut big_h = try_vec((seq.n_frames() - 1) * tris.len(), 0.0)?;
    big_h
        .par_chunks_mut(tris.len())
        .enumerate()
        .for_each(|(k, hk)| {
            let hv = &h[k * v..(k + 1) * v];
            for (out, t) in hk.iter_mut().zip(tris) {
                *out = (hv[t[0] as usize] + hv[t[1] as usize] + hv[t[2] as usize]) / 3.0;
            }
        });
    Ok(big_h)
}

/// The corner positions of triangle `f` at frames `k` and `k+1`.
fn corners(seq: &MeshSequence, k: usize, f: usize) -> ([Vec3; 3], [Vec3; 3]) {
    let t = seq.connectivity().triangles()[f];
    let (p0, p1) = (seq.frame(k), seq.frame(k + 1));
    let [a, b, c] = t.map(|v| v as usize);
    ([p0[a], p0[b], p0[c]], [p1[a], p1[b], p1[c]])
}

/// A triangle moving linearly, as polynomials in `lambda`. With edge `c`
/// (opposite corner `c`, from corner `c+1` to `c+2`) `e_c = s_c + lambda d_c`:
/// the normal `n = e_1 x e_2 = n0 + lambda n1 + lambda^2 n2` (a vector
/// polynomial, so `|n|` keeps the accuracy of the interpolated edges near a
/// collapse) and the quadratics `-e_{c+1}.e_{c+2}` (`|e_{c+1}||e_{c+2}| cos
/// theta_c`). Evaluating them costs a fraction of re-forming the edges and
/// products at every node. The edges are kept for the rarely needed lengths.
#[derive(Debug, Clone, Copy)]
struct MovingTriangle {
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
    fn new(q0: [Vec3; 3], q1: [Vec3; 3]) -> Self {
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

    /// `|e_c|^2` as a quadratic in `lambda`.
    fn squared_length(&self, c: usize) -> [f64; 3] {
        let (s, d) = (self.start[c], self.delta[c]);
        dot_poly(s, d, s, d)
    }

    /// `|n(lambda)| = 2 A(lambda)` (`sqrt(n.n)`: coordinates are far from overflow).
    #[inline]
    fn twice_area(&self, l: f64) -> f64 {
        let [n0, n1, n2] = &self.normal;
        let n = [0, 1, 2].map(|x| n0[x] + l * (n1[x] + l * n2[x]));
        dot(n, n).sqrt()
    }

    fn area(&self, l: f64) -> f64 {
        0.5 * self.twice_area(l)
    }
}

/// Area and the three `cot/2`; envelopes: area and `1/(2 sin theta_c)`.
struct CotangentIntegrand<'a>(&'a MovingTriangle);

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
fn point_terms<const M: usize>(t: &MovingTriangle, ls: &[f64; M], ws: &[f64; M]) -> [[f64; M]; 4] {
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
fn point_terms_scalar<const M: usize>(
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
struct AreaIntegrand<'a>(&'a MovingTriangle);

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

/// Integrals of triangle `f` over interval `k`, with degeneracies skipped and
/// non-convergence handled per the policy.
fn prism(
    seq: &MeshSequence,
    opts: &LaplacianOptions,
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
    opts: &LaplacianOptions,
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

/// From the midpoint of the edge opposite corner `c` to the centroid:
/// `(2 q_c - q_{c+1} - q_{c+2}) / 6`.
fn centroid_segment(q: &[Vec3; 3], c: usize) -> Vec3 {
    let (a, b, o) = (q[(c + 1) % 3], q[(c + 2) % 3], q[c]);
    [0, 1, 2].map(|x| (2.0 * o[x] - a[x] - b[x]) / 6.0)
}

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
pub fn segment_length_integral(a: Vec3, d: Vec3, l0: f64, l1: f64) -> f64 {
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

/// The integrals of one interval `k..k+1`, summed per vertex and edge (SPEC
/// §3.1-3.3), triangles in increasing order; index 0 of each pair is the half
/// interval next to frame `k`, index 1 the one next to frame `k+1`.
struct IntervalSums {
    /// `sum_f H[k][f] int A_f`, per vertex (`V` each; the 1/3 comes later).
    area: [Vec<f64>; 2],
    /// `sum_f H[k][f] int (spatial integrand)`, per edge (`E` each).
    spatial: [Vec<f64>; 2],
    /// `sum_f A_f(1/2)`, per vertex (`V`).
    mid_area: Vec<f64>,
    stats: QuadratureStats,
}

/// The sums of every interval, intervals in parallel (each one sequential
/// over its triangles, so the sums do not depend on the thread count); the
/// first error in (interval, triangle) order is returned. Only these per-frame
/// sums are kept, not the `(K-1) x F` prism integrals.
fn interval_sums(
    seq: &MeshSequence,
    opts: &LaplacianOptions,
    big_h: &[f64],
) -> Result<Vec<IntervalSums>> {
    let n_tris = seq.n_triangles();
    let sums: Vec<Result<IntervalSums>> = (0..seq.n_frames() - 1)
        .into_par_iter()
        .map(|k| one_interval(seq, opts, &big_h[k * n_tris..(k + 1) * n_tris], k))
        .collect();
    sums.into_iter().collect()
}

fn one_interval(
    seq: &MeshSequence,
    opts: &LaplacianOptions,
    big_h: &[f64],
    k: usize,
) -> Result<IntervalSums> {
    let conn = seq.connectivity();
    let (v, e) = (seq.n_vertices(), conn.n_edges());
    let mut out = IntervalSums {
        area: [try_vec(v, 0.0)?, try_vec(v, 0.0)?],
        spatial: [try_vec(e, 0.0)?, try_vec(e, 0.0)?],
        mid_area: try_vec(v, 0.0)?,
        stats: QuadratureStats::default(),
    };
    for (f, (tri, edges)) in conn
        .triangles()
        .iter()
        .zip(conn.triangle_edges())
        .enumerate()
    {
        let p = prism(seq, opts, k, f)?;
        let h = big_h[f];
        for (half, hi) in p.halves.iter().enumerate() {
            if hi.depth != NOT_ADAPTIVE {
                out.stats.integrations += 1;
                out.stats.bisected += usize::from(hi.depth > 0);
                out.stats.max_depth = out.stats.max_depth.max(u32::from(hi.depth));
            }
            for &i in tri {
                out.area[half][i as usize] += h * hi.area;
            }
            for (c, &edge) in edges.iter().enumerate() {
                out.spatial[half][edge as usize] += h * hi.spatial[c];
            }
        }
        for &i in tri {
            out.mid_area[i as usize] += p.mid_area;
        }
    }
    Ok(out)
}

fn total_stats(sums: &[IntervalSums]) -> QuadratureStats {
    sums.iter()
        .fold(QuadratureStats::default(), |a, s| QuadratureStats {
            integrations: a.integrations + s.stats.integrations,
            bisected: a.bisected + s.stats.bisected,
            max_depth: a.max_depth.max(s.stats.max_depth),
        })
}

/// `out[k] = (after[k] + before[k]) / divisor`, frames in parallel: for frame `k`
/// the half after it (interval `k`) and the half before it (interval `k-1`),
/// `pick` choosing the per-vertex or per-edge sums of a half.
fn per_frame(
    sums: &[IntervalSums],
    len: usize,
    divisor: f64,
    pick: impl Fn(&IntervalSums, usize) -> &[f64] + Sync,
) -> Result<Vec<f64>> {
    let nf = sums.len() + 1;
    let mut out = try_vec(nf * len, 0.0)?;
    out.par_chunks_mut(len).enumerate().for_each(|(k, ok)| {
        let after = (k + 1 < nf).then(|| pick(&sums[k], 0));
        let before = (k > 0).then(|| pick(&sums[k - 1], 1));
        for (i, o) in ok.iter_mut().enumerate() {
            let a = after.map_or(0.0, |x| x[i]);
            let b = before.map_or(0.0, |x| x[i]);
            *o = (a + b) / divisor;
        }
    });
    Ok(out)
}

/// `m[k][i]`, `K x V` (SPEC §3.1).
fn mass(seq: &MeshSequence, sums: &[IntervalSums]) -> Result<Vec<f64>> {
    per_frame(sums, seq.n_vertices(), 3.0, |s, half| &s.area[half])
}

/// `w[k][e]`, `K x E` (SPEC §3.2): for the barycentric dual divided by the
/// frame's edge length.
fn spatial_weights(
    seq: &MeshSequence,
    dual: SpatialDual,
    sums: &[IntervalSums],
) -> Result<Vec<f64>> {
    let edges = seq.connectivity().edges();
    let mut w = per_frame(sums, edges.len(), 1.0, |s, half| &s.spatial[half])?;
    if dual == SpatialDual::Barycentric {
        w.par_chunks_mut(edges.len())
            .enumerate()
            .for_each(|(k, wk)| {
                let p = seq.frame(k);
                for (we, &[i, j]) in wk.iter_mut().zip(edges) {
                    let l = norm(sub(p[i as usize], p[j as usize]));
                    *we = if l > 0.0 { *we / l } else { 0.0 };
                }
            });
    }
    Ok(w)
}

/// `dualT[k][i] = (1/3) sum_f A_f(1/2)`, `(K-1) x V` (SPEC §3.3).
fn temporal_duals(seq: &MeshSequence, sums: &[IntervalSums]) -> Result<Vec<f64>> {
    let v = seq.n_vertices();
    let mut d = try_vec(sums.len() * v, 0.0)?;
    d.par_chunks_mut(v).zip(sums).for_each(|(dk, s)| {
        dk.iter_mut()
            .zip(&s.mid_area)
            .for_each(|(x, &a)| *x = a / 3.0)
    });
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let right = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        cases.push((right, right.map(|p| p.map(|x| 2.0 * x))));
        let (mut fast, mut bisected) = (0, 0);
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
        // Both paths were exercised.
        assert!(
            fast > 100 && bisected > 10,
            "{fast} accepted at once, {bisected} bisected"
        );
    }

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
}
