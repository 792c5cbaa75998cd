//! The clamped space-time weights ARAP uses (SPEC §6 Choice): `w+ = max(w, 0)`
//! for the spatial weights of the rest sequence and the temporal ones as they
//! are (they are positive). With negative weights the energy can go negative
//! and an unedited sequence is not a fixed point.

use crate::error::{Error, ErrorKind, Result};
use crate::operator::Laplacian;

/// Clamped ARAP weights of a sequence with `K` frames, `V` vertices and `E`
/// edges (in [`crate::connectivity::Connectivity::edges`] order).
///
/// Shapes: `spatial` is `K x E` (frame-major: `spatial[k*E + e]`), `temporal`
/// is `(K-1) x V` (`temporal[k*V + i]` for the edge from frame `k` to `k+1`).
/// Every entry is finite and `>= 0`.
#[derive(Debug, Clone, PartialEq)]
pub struct ArapWeights {
    n_frames: usize,
    n_vertices: usize,
    n_edges: usize,
    spatial: Vec<f64>,
    temporal: Vec<f64>,
}

impl ArapWeights {
    /// The clamped weights of the space-time operator `lap` (its spatial
    /// weights `max(w, 0)`, its temporal weights as they are).
    pub fn from_laplacian(lap: &Laplacian) -> Result<ArapWeights> {
        let seq = lap.sequence();
        ArapWeights::new(
            seq.n_frames(),
            seq.n_vertices(),
            seq.connectivity().n_edges(),
            lap.spatial_weights().to_vec(),
            lap.temporal_weights().to_vec(),
        )
    }

    /// Weights from any source (e.g. another spatial dual), clamped to
    /// `>= 0`. Errors: wrong lengths ([`ErrorKind::DimensionMismatch`]), a
    /// non-finite entry ([`ErrorKind::InvalidArgument`]).
    pub fn new(
        n_frames: usize,
        n_vertices: usize,
        n_edges: usize,
        mut spatial: Vec<f64>,
        mut temporal: Vec<f64>,
    ) -> Result<ArapWeights> {
        let want_s = n_frames * n_edges;
        let want_t = n_frames.saturating_sub(1) * n_vertices;
        if spatial.len() != want_s || temporal.len() != want_t {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "ARAP weights: expected {want_s} spatial (K x E) and {want_t} temporal \
                     ((K-1) x V) entries, got {} and {}",
                    spatial.len(),
                    temporal.len()
                ),
            ));
        }
        if let Some(p) = spatial.iter().chain(&temporal).position(|w| !w.is_finite()) {
            return Err(Error::invalid_argument(format!(
                "ARAP weights: entry {p} is not finite"
            )));
        }
        for w in spatial.iter_mut().chain(temporal.iter_mut()) {
            *w = w.max(0.0);
        }
        Ok(ArapWeights {
            n_frames,
            n_vertices,
            n_edges,
            spatial,
            temporal,
        })
    }

    /// Number of frames `K`.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// Number of vertices `V`.
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of edges `E`.
    pub fn n_edges(&self) -> usize {
        self.n_edges
    }

    /// Clamped spatial weights of frame `k`, `E` entries.
    pub fn spatial(&self, k: usize) -> &[f64] {
        &self.spatial[k * self.n_edges..(k + 1) * self.n_edges]
    }

    /// Temporal weights of the interval `k -> k+1`, `V` entries (`k < K-1`).
    pub fn temporal(&self, k: usize) -> &[f64] {
        &self.temporal[k * self.n_vertices..(k + 1) * self.n_vertices]
    }
}
