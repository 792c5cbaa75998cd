//! Weighting schemes of the space-time operator: the DEC weights of SPEC §2–4
//! and the two earlier space-time Laplacians the paper compares them with
//! (§5.5, Fig. 4), plus the layout of a temporal band wider than one frame.
//!
//! * [`Weighting::Dec`] (default): the dual-cell measures of SPEC §3
//!   ([`crate::duals`]); temporal edges join consecutive frames only.
//! * [`Weighting::Uniform`] (Yang et al. 2014): every spatial and temporal
//!   edge weight is 1, every mass 1; temporal edges join consecutive frames.
//! * [`Weighting::UniformGaussianTime`] (Le Naour et al. 2013): spatial
//!   weights 1, mass 1, and temporal edges from each vertex to the same vertex
//!   `d = 1..r` frames away with weight `exp(-d^2 / (2 sigma^2))`.
//!
//! The uniform schemes use no geometry at all: neither `beta` nor the
//! spatial dual, the quadrature or the degenerate-triangle policy enters
//! their weights or mass (the offsets `d` and `sigma` count frames, not
//! frame times). Space-time ARAP with a uniform scheme still places its
//! points at `X = (sqrt(beta) t, p)` (SPEC §6), so there `beta` scales the
//! time component of the rest edge vectors, not the weights.

use std::ops::Range;

use crate::error::{Error, ErrorKind, Result, checked_mul, try_vec};

/// Default `sigma` of [`Weighting::UniformGaussianTime`], in frames.
///
/// One frame: the nearest neighbours in time get `exp(-1/2) = 0.607`, those
/// two frames away `exp(-2) = 0.135`.
pub const DEFAULT_GAUSSIAN_SIGMA: f64 = 1.0;

/// Default band radius `r` of [`Weighting::UniformGaussianTime`], in frames.
///
/// Two frames, i.e. `2 sigma` at the default sigma: the first offset left
/// out, `d = 3`, would weigh `exp(-4.5) = 0.011`, 1.5% of the kept sum
/// `0.607 + 0.135`, and would add another `2V(K-3)` entries to the pattern.
pub const DEFAULT_GAUSSIAN_RADIUS: usize = 2;

/// Which weights the space-time operator (and ARAP) uses.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Weighting {
    /// The DEC dual-cell weights and mass of SPEC §2–4 (default).
    #[default]
    Dec,
    /// Yang et al. 2014: spatial and temporal weights 1 (consecutive frames
    /// only), mass 1, so `L = Delta_u = W`.
    Uniform,
    /// Le Naour et al. 2013: spatial weights 1, mass 1, temporal weights
    /// `exp(-d^2 / (2 sigma^2))` between the copies of a vertex `d = 1..radius`
    /// frames apart.
    UniformGaussianTime {
        /// Width of the Gaussian in frames; finite and `> 0`.
        sigma: f64,
        /// Band radius `r` in frames, `>= 1`. Offsets `d >= K` do not exist
        /// in a `K`-frame sequence: the effective radius is `min(r, K-1)`.
        radius: usize,
    },
}

impl Weighting {
    /// [`Weighting::UniformGaussianTime`] with [`DEFAULT_GAUSSIAN_SIGMA`] and
    /// [`DEFAULT_GAUSSIAN_RADIUS`].
    pub fn uniform_gaussian_time() -> Weighting {
        Weighting::UniformGaussianTime {
            sigma: DEFAULT_GAUSSIAN_SIGMA,
            radius: DEFAULT_GAUSSIAN_RADIUS,
        }
    }

    /// `"dec"`, `"uniform"` or `"uniform_gaussian_time"`.
    pub fn name(&self) -> &'static str {
        match self {
            Weighting::Dec => "dec",
            Weighting::Uniform => "uniform",
            Weighting::UniformGaussianTime { .. } => "uniform_gaussian_time",
        }
    }

    /// Checks `sigma` (finite, `> 0`) and `radius` (`>= 1`) of the Gaussian
    /// scheme; errors are [`ErrorKind::InvalidArgument`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if let Weighting::UniformGaussianTime { sigma, radius } = *self {
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(Error::invalid_argument(format!(
                    "weighting uniform_gaussian_time: sigma must be finite and > 0 (frames), got {sigma}"
                )));
            }
            if radius == 0 {
                return Err(Error::invalid_argument(
                    "weighting uniform_gaussian_time: radius must be >= 1 (frames), got 0",
                ));
            }
        }
        Ok(())
    }

    /// The requested band radius `r`: 1 for [`Dec`](Weighting::Dec) and
    /// [`Uniform`](Weighting::Uniform).
    pub fn radius(&self) -> usize {
        match *self {
            Weighting::Dec | Weighting::Uniform => 1,
            Weighting::UniformGaussianTime { radius, .. } => radius,
        }
    }

    /// Whether this is one of the geometry-free uniform schemes.
    pub fn is_uniform(&self) -> bool {
        !matches!(self, Weighting::Dec)
    }

    /// The temporal weight of a uniform scheme at offset `d >= 1` frames:
    /// 1 ([`Uniform`](Weighting::Uniform)) or `exp(-d^2 / (2 sigma^2))`; `None`
    /// for [`Dec`](Weighting::Dec), whose weights depend on the geometry.
    pub fn uniform_temporal_weight(&self, d: usize) -> Option<f64> {
        match *self {
            Weighting::Dec => None,
            Weighting::Uniform => Some(1.0),
            Weighting::UniformGaussianTime { sigma, .. } => {
                let d = d as f64;
                Some((-(d * d) / (2.0 * sigma * sigma)).exp())
            }
        }
    }
}

/// The temporal edges of a band of radius `R` over `K` frames of `V`
/// vertices: vertex `i` of frame `k` is joined to vertex `i` of frame `k + d`
/// for `d = 1..=R` and `k + d < K`, `R = min(r, K-1)` for a requested `r`.
///
/// Per-edge arrays over the band are offset-major: all `(K-1) x V` edges of
/// offset 1 (frame-major, `k*V + i`), then the `(K-2) x V` of offset 2, and
/// so on; [`len`](Self::len) `= V * sum_{d=1..R} (K-d)`. For `R = 1` this is
/// the `(K-1) x V` layout of SPEC §4.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TemporalBand {
    n_frames: usize,
    n_vertices: usize,
    radius: usize,
    len: usize,
}

impl TemporalBand {
    /// The band of requested radius `radius` (`>= 1`) over `n_frames` frames
    /// of `n_vertices` vertices. Errors: `radius = 0`
    /// ([`ErrorKind::InvalidArgument`]), a size that overflows
    /// ([`ErrorKind::SizeOverflow`]).
    pub fn new(n_frames: usize, n_vertices: usize, radius: usize) -> Result<TemporalBand> {
        if radius == 0 {
            return Err(Error::invalid_argument("temporal band radius must be >= 1"));
        }
        let radius = radius.min(n_frames.saturating_sub(1));
        // sum_{d=1..R} (K - d) = R K - R (R + 1) / 2 (R < K, no underflow).
        let edges_per_vertex =
            checked_mul(radius, n_frames, "R*K")? - checked_mul(radius, radius + 1, "R*(R+1)")? / 2;
        let len = checked_mul(n_vertices, edges_per_vertex, "V*sum(K-d)")?;
        Ok(TemporalBand {
            n_frames,
            n_vertices,
            radius,
            len,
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

    /// The effective radius `R = min(r, K-1)`.
    pub fn radius(&self) -> usize {
        self.radius
    }

    /// Number of temporal edges, `V * sum_{d=1..R} (K-d)`.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the band has no edges (`K = 1`).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The entries of offset `d` (`1 <= d <= R`) in a band array: `(K-d) x V`,
    /// entry `k*V + i` of the range for the edge from `(k, i)` to `(k+d, i)`.
    ///
    /// # Panics
    /// If `d` is 0 or larger than the radius.
    pub fn offset_range(&self, d: usize) -> Range<usize> {
        assert!(
            (1..=self.radius).contains(&d),
            "temporal offset {d} is outside the band 1..={}",
            self.radius
        );
        // sum_{d'=1..d-1} (K - d') = (d-1) K - (d-1) d / 2.
        let before = (d - 1) * self.n_frames - (d - 1) * d / 2;
        let start = self.n_vertices * before;
        start..start + self.n_vertices * (self.n_frames - d)
    }

    /// Number of temporal neighbours of a vertex of frame `k` at earlier
    /// frames, `min(k, R)`.
    pub fn n_before(&self, k: usize) -> usize {
        k.min(self.radius)
    }

    /// Number of temporal neighbours of a vertex of frame `k` at later
    /// frames, `min(K-1-k, R)`.
    pub fn n_after(&self, k: usize) -> usize {
        (self.n_frames - 1 - k).min(self.radius)
    }
}

/// Weights and mass of a uniform scheme on a band: shapes as
/// [`crate::duals::DualMeasures`] (spatial `K x E`, mass `K x V`) with the
/// temporal weights over the whole [`TemporalBand`] (offset-major).
#[derive(Debug, Clone, PartialEq)]
pub struct UniformWeights {
    spatial: Vec<f64>,
    temporal: Vec<f64>,
    mass: Vec<f64>,
}

impl UniformWeights {
    /// The weights of the uniform scheme `weighting` (not
    /// [`Weighting::Dec`]) for `n_edges` edges on `band`.
    pub fn new(weighting: &Weighting, band: &TemporalBand, n_edges: usize) -> Result<Self> {
        let (k, v) = (band.n_frames(), band.n_vertices());
        let mut temporal = try_vec(band.len(), 0.0)?;
        for d in 1..=band.radius() {
            let w = weighting.uniform_temporal_weight(d).ok_or_else(|| {
                Error::new(ErrorKind::Internal, "DEC weights are not uniform weights")
            })?;
            temporal[band.offset_range(d)].fill(w);
        }
        Ok(UniformWeights {
            spatial: try_vec(checked_mul(k, n_edges, "K*E")?, 1.0)?,
            temporal,
            mass: try_vec(checked_mul(k, v, "K*V")?, 1.0)?,
        })
    }

    /// Spatial weights, `K x E`, all 1.
    pub fn spatial_weights(&self) -> &[f64] {
        &self.spatial
    }

    /// Temporal weights over the band, offset-major.
    pub fn temporal_weights(&self) -> &[f64] {
        &self.temporal
    }

    /// Mass, `K x V`, all 1.
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_layout_is_offset_major() {
        let b = TemporalBand::new(5, 3, 2).unwrap();
        assert_eq!(b.radius(), 2);
        assert_eq!(b.len(), 3 * (4 + 3));
        assert_eq!(b.offset_range(1), 0..12);
        assert_eq!(b.offset_range(2), 12..21);
        assert_eq!((b.n_before(0), b.n_after(0)), (0, 2));
        assert_eq!((b.n_before(1), b.n_after(3)), (1, 1));
        assert_eq!((b.n_before(4), b.n_after(4)), (2, 0));
        // A radius beyond the sequence is clamped to K-1.
        let c = TemporalBand::new(3, 2, 10).unwrap();
        assert_eq!((c.radius(), c.len()), (2, 2 * (2 + 1)));
        assert!(TemporalBand::new(3, 2, 0).is_err());
        // One frame: no temporal edges.
        assert!(TemporalBand::new(1, 4, 2).unwrap().is_empty());
    }

    #[test]
    fn gaussian_weights_and_validation() {
        let g = Weighting::UniformGaussianTime {
            sigma: 2.0,
            radius: 3,
        };
        assert_eq!(g.uniform_temporal_weight(2), Some((-0.5f64).exp()));
        assert_eq!(Weighting::Uniform.uniform_temporal_weight(3), Some(1.0));
        assert_eq!(Weighting::Dec.uniform_temporal_weight(1), None);
        assert!(g.validate().is_ok());
        for sigma in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let bad = Weighting::UniformGaussianTime { sigma, radius: 2 };
            assert!(bad.validate().unwrap_err().message().contains("sigma"));
        }
        let bad = Weighting::UniformGaussianTime {
            sigma: 1.0,
            radius: 0,
        };
        assert!(bad.validate().unwrap_err().message().contains("radius"));
    }
}
