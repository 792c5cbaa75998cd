//! What the dual measures depend on: the spatial dual (SPEC §3.2) and the
//! geometric part of the operator's options.

use crate::quadrature::Quadrature;
use crate::sequence::DegeneratePolicy;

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

/// What the measures depend on: the geometric part of the operator's options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DualOptions {
    /// Time scale of the metric, finite and `> 0`.
    pub beta: f64,
    /// Spatial edge dual.
    pub spatial_dual: SpatialDual,
    /// Time quadrature.
    pub quadrature: Quadrature,
    /// Degenerate triangles: fail or give them zero weight.
    pub degenerate: DegeneratePolicy,
    /// Index in the caller's sequence of the measured sequence's frame 0
    /// (non-zero when it is a range of frames of a longer one): messages
    /// name frames and intervals by the caller's numbers.
    pub first_frame: usize,
}
