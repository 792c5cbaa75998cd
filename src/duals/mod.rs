//! Dual cells of the space-time complex and their measures (SPEC §2–3):
//! temporal edge lengths, the prism time measure, vertex duals (mass),
//! spatial edge weights for both spatial duals, and temporal edge weights.
//!
//! * [`options`]: the spatial dual and what else the measures depend on;
//! * [`degeneracy`]: triangles flagged by the sequence under the fail policy;
//! * [`temporal_lengths`]: the 4D lengths `h` and the prism time measure `H`;
//! * [`moving_triangle`]: a triangle moving linearly between two frames and
//!   its time integrands (area, cotangents, their envelopes);
//! * [`prism`]: the integrals of one triangle over one interval's halves;
//! * [`segment_integral`]: the barycentric dual's closed-form segment integral;
//! * [`assembly`]: the per-interval sums and the per-frame measures.
//!
//! Every time integral belongs to one (interval, triangle, half interval).
//! The intervals are integrated in parallel, each summing its triangles into
//! per-vertex and per-edge sums in triangle order; a frame's measures then add
//! the sums of the half intervals before and after it. The order of every sum
//! is fixed, so results do not depend on the thread count, and no `(K-1) x F`
//! array of prism integrals is ever held (on samba that was 42 MB of page
//! faults, the part of the assembly that scaled worst on two threads).

mod assembly;
mod degeneracy;
mod moving_triangle;
mod options;
mod prism;
mod segment_integral;
mod temporal_lengths;

use rayon::prelude::*;

use crate::error::{Result, try_vec};
use crate::sequence::{DegeneratePolicy, MeshSequence};

pub use assembly::QuadratureStats;
use assembly::{interval_sums, mass, spatial_weights, temporal_duals, total_stats};
use degeneracy::reject_degeneracies;
pub(crate) use options::DualOptions;
pub use options::SpatialDual;
use temporal_lengths::{prism_lengths, temporal_lengths};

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

impl DualMeasures {
    /// Computes all measures of `seq` with `opts` (validated by the caller),
    /// calling `progress(done, K-1)`, if given, after each chunk of frame
    /// intervals integrated (see `assembly::interval_sums`); `false` cancels
    /// ([`ErrorKind::Cancelled`](crate::error::ErrorKind::Cancelled)). The
    /// measures do not depend on whether a callback is given.
    ///
    /// Errors: a degenerate triangle flagged in `seq` under
    /// [`DegeneratePolicy::Fail`] (naming triangle and frame or interval), or an
    /// adaptive integral that does not converge (naming triangle, interval and
    /// half interval; under [`DegeneratePolicy::Skip`] the triangle gets zero
    /// weight on that half interval instead).
    pub(crate) fn with_progress(
        seq: &MeshSequence,
        opts: &DualOptions,
        progress: Option<&mut dyn FnMut(usize, usize) -> bool>,
    ) -> Result<Self> {
        if opts.degenerate == DegeneratePolicy::Fail {
            reject_degeneracies(seq, opts.first_frame)?;
        }
        // Every array here is K x V, K x E or (K-1) x F: allocated fallibly.
        let temporal_lengths = temporal_lengths(seq, opts.beta)?;
        let prism_lengths = prism_lengths(seq, &temporal_lengths)?;
        let sums = interval_sums(seq, opts, &prism_lengths, progress)?;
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

    /// The measures of the same sequence with every length `2^e` times
    /// these ones' (computed at a smaller or larger scale): lengths and
    /// weights times `2^e`, areas `2^2e`, masses `2^3e` (exact unless a
    /// value leaves the normal range).
    pub(crate) fn rescaled(mut self, e: i32) -> Self {
        let scale = |x: &mut Vec<f64>, p: i32| {
            x.par_iter_mut()
                .for_each(|v| *v = crate::geometry::times_power_of_two(*v, p * e));
        };
        scale(&mut self.temporal_lengths, 1);
        scale(&mut self.prism_lengths, 1);
        scale(&mut self.mass, 3);
        scale(&mut self.spatial_weights, 1);
        scale(&mut self.temporal_duals, 2);
        scale(&mut self.temporal_weights, 1);
        self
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
