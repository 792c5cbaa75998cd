//! The integrals of one triangle over one interval `k..k+1`: the half next
//! to frame `k` and the half next to frame `k+1` (SPEC §3), with the
//! degenerate policy applied.

use super::moving_triangle::{AreaIntegrand, CotangentIntegrand, MovingTriangle};
use super::options::{DualOptions, SpatialDual};
use super::segment_integral::segment_length_integral;
use crate::error::Result;
use crate::geometry::{Vec3, sub};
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
