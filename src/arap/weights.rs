//! The clamped space-time weights ARAP uses (SPEC §6 Choice): `w+ = max(w, 0)`
//! for the spatial weights of the rest sequence and the temporal ones as they
//! are (they are positive). With negative weights the energy can go negative
//! and an unedited sequence is not a fixed point.

use crate::error::{Error, ErrorKind, Result};
use crate::operator::Laplacian;
use crate::weighting::TemporalBand;

/// Clamped ARAP weights of a sequence with `K` frames, `V` vertices and `E`
/// edges (in [`crate::connectivity::Connectivity::edges`] order), with
/// temporal edges over a band of radius `R` ([`TemporalBand`]; `R = 1`,
/// consecutive frames, for the DEC and uniform weightings).
///
/// Shapes: `spatial` is `K x E` (frame-major: `spatial[k*E + e]`), `temporal`
/// is the band's offset-major array: `(K-1) x V` for `R = 1`
/// (`temporal[k*V + i]` for the edge from frame `k` to `k+1`), followed by
/// the `(K-d) x V` edges from frame `k` to `k+d` for `d = 2..R`.
/// Every entry is finite and `>= 0`.
///
/// A session that assembles its own weights holds them only for the frames
/// its window touches: then frame `k` of these weights is frame
/// [`first_frame`](Self::first_frame)` + k` of the sequence, and the
/// accessors take the sequence's frame numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct ArapWeights {
    first_frame: usize,
    n_frames: usize,
    n_vertices: usize,
    n_edges: usize,
    band: TemporalBand,
    spatial: Vec<f64>,
    temporal: Vec<f64>,
}

impl ArapWeights {
    /// The clamped weights of the space-time operator `lap` (its spatial
    /// weights `max(w, 0)`, its temporal weights over its whole band as they are).
    pub fn from_laplacian(lap: &Laplacian) -> Result<ArapWeights> {
        Self::from_laplacian_at(lap, 0)
    }

    /// [`from_laplacian`](Self::from_laplacian) for the operator of frames
    /// `first_frame..` of a longer sequence ([`Laplacian::of_frames`]).
    pub(crate) fn from_laplacian_at(lap: &Laplacian, first_frame: usize) -> Result<ArapWeights> {
        let seq = lap.sequence();
        Ok(ArapWeights {
            first_frame,
            ..ArapWeights::with_band(
                seq.n_frames(),
                seq.n_vertices(),
                seq.connectivity().n_edges(),
                lap.band().radius(),
                lap.spatial_weights().to_vec(),
                lap.temporal_weights().to_vec(),
            )?
        })
    }

    /// Weights from any source (e.g. another spatial dual) with temporal
    /// edges between consecutive frames only (`temporal` is `(K-1) x V`),
    /// clamped to `>= 0`. Errors: wrong lengths
    /// ([`ErrorKind::DimensionMismatch`]), a non-finite entry
    /// ([`ErrorKind::InvalidArgument`]).
    pub fn new(
        n_frames: usize,
        n_vertices: usize,
        n_edges: usize,
        spatial: Vec<f64>,
        temporal: Vec<f64>,
    ) -> Result<ArapWeights> {
        ArapWeights::with_band(n_frames, n_vertices, n_edges, 1, spatial, temporal)
    }

    /// As [`new`](Self::new) with temporal edges over a band of requested
    /// radius `radius >= 1` (effective `R = min(radius, K-1)`): `temporal`
    /// holds [`TemporalBand::len`] entries, offset-major.
    pub fn with_band(
        n_frames: usize,
        n_vertices: usize,
        n_edges: usize,
        radius: usize,
        mut spatial: Vec<f64>,
        mut temporal: Vec<f64>,
    ) -> Result<ArapWeights> {
        let band = TemporalBand::new(n_frames, n_vertices, radius)?;
        let want_s = n_frames * n_edges;
        let want_t = band.len();
        if spatial.len() != want_s || temporal.len() != want_t {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "ARAP weights: expected {want_s} spatial (K x E) and {want_t} temporal \
                     (V * sum over d = 1..{} of (K-d)) entries, got {} and {}",
                    band.radius(),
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
            first_frame: 0,
            n_frames,
            n_vertices,
            n_edges,
            band,
            spatial,
            temporal,
        })
    }

    /// Number of frames `K` (of the sequence, or of the range of frames
    /// these weights cover).
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// The sequence's number of these weights' frame 0 (0 unless they cover
    /// only a range of frames).
    pub fn first_frame(&self) -> usize {
        self.first_frame
    }

    /// Whether they hold frames `first..=last` of the sequence.
    pub(crate) fn covers(&self, first: usize, last: usize) -> bool {
        first >= self.first_frame && last < self.first_frame + self.n_frames
    }

    /// Number of vertices `V`.
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of edges `E`.
    pub fn n_edges(&self) -> usize {
        self.n_edges
    }

    /// The effective temporal band radius `R`.
    pub fn radius(&self) -> usize {
        self.band.radius()
    }

    /// Clamped spatial weights of frame `k`, `E` entries.
    ///
    /// # Panics
    /// If frame `k` is not covered.
    pub fn spatial(&self, k: usize) -> &[f64] {
        let k = self.local(k, 0);
        &self.spatial[k * self.n_edges..(k + 1) * self.n_edges]
    }

    /// Index of frame `k` here, for an edge to frame `k + d`.
    fn local(&self, k: usize, d: usize) -> usize {
        assert!(
            k >= self.first_frame && k + d < self.first_frame + self.n_frames,
            "frames {k} and {k}+{d} out of range (the weights cover frames {}..{})",
            self.first_frame,
            self.first_frame + self.n_frames
        );
        k - self.first_frame
    }

    /// Temporal weights of the interval `k -> k+1`, `V` entries (`k < K-1`):
    /// [`temporal_at(1, k)`](Self::temporal_at).
    pub fn temporal(&self, k: usize) -> &[f64] {
        self.temporal_at(1, k)
    }

    /// Temporal weights of the edges from frame `k` to frame `k+d`, `V`
    /// entries (`1 <= d <= R`, `k + d < K`).
    ///
    /// # Panics
    /// If `d` is outside the band or `k + d >= K`.
    pub fn temporal_at(&self, d: usize, k: usize) -> &[f64] {
        let k = self.local(k, d);
        let start = self.band.offset_range(d).start + k * self.n_vertices;
        &self.temporal[start..start + self.n_vertices]
    }
}
