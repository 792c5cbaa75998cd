//! The space-time Laplace operator (SPEC §4): stiffness `W`, mass `M`, the
//! symmetric Laplacian `L = M^-1/2 W M^-1/2` and the unsymmetrised
//! `Delta_u = M^-1 W`, all `VK x VK` on one shared sparsity pattern
//! ([`pattern`]), assembled by [`assembly`].
//!
//! Global index of vertex `i` of frame `k` is `k*V + i`. With a temporal band
//! of radius `R` ([`TemporalBand`]; `R = 1` except for
//! [`Weighting::UniformGaussianTime`]), row `(k, i)` stores, in increasing
//! column order: `(k-d, i)` for `d = R..1` with `k-d >= 0`, then `(k, j)` for
//! `j` in `{i} ∪ neighbours(i)` sorted, then `(k+d, i)` for `d = 1..R` with
//! `k+d < K`.

mod assembly;
mod pattern;
#[cfg(test)]
mod progress_tests;

use std::sync::Arc;

use rayon::prelude::*;

use crate::duals::{DualMeasures, DualOptions, QuadratureStats, SpatialDual};
use crate::error::{Error, Result, try_vec};
use crate::quadrature::Quadrature;
use crate::sequence::{DegeneratePolicy, MeshSequence};
use crate::sparse::{CsrMatrix, SparsityPattern};
use crate::weighting::{TemporalBand, UniformWeights, Weighting};

use assembly::{Weights, check_finite, scaled, stiffness_values};
pub use pattern::space_time_pattern;
use pattern::{RowTemplate, space_time_pattern_from};

/// Options of [`Laplacian::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaplacianOptions {
    /// Time scale of the metric `diag(beta, 1, 1, 1)`, in (length unit /
    /// time unit)^2: finite, `> 0` (default 1). Ignored when
    /// [`beta_relative`](Self::beta_relative) is set.
    pub beta: f64,
    /// Dimensionless beta: `Some(r)` sets `beta = r (l / dt)^2`, `l` the
    /// mean edge length ([`MeshSequence::mean_edge_length`]) and `dt` the
    /// mean frame interval ([`MeshSequence::mean_frame_interval`]) of the
    /// sequence, so the same `r` does the same on a capture in any length or
    /// time unit. `r` finite and `> 0`; needs `K >= 2`. Default `None`. The
    /// operator's [`options`](Laplacian::options) hold the resolved beta.
    pub beta_relative: Option<f64>,
    /// Spatial edge dual (default [`SpatialDual::Cotangent`]).
    pub spatial_dual: SpatialDual,
    /// Time quadrature (default adaptive, `tol = 1e-10`).
    pub quadrature: Quadrature,
    /// Degenerate triangles flagged in the sequence: fail (default) or give them zero weight.
    pub degenerate: DegeneratePolicy,
    /// Weighting scheme (default [`Weighting::Dec`], SPEC §2–4). Under the
    /// uniform schemes `beta`, `spatial_dual`, `quadrature` and `degenerate`
    /// do not enter the weights or the mass (they are still validated).
    pub weighting: Weighting,
}

impl Default for LaplacianOptions {
    fn default() -> Self {
        LaplacianOptions {
            beta: 1.0,
            beta_relative: None,
            spatial_dual: SpatialDual::default(),
            quadrature: Quadrature::default(),
            degenerate: DegeneratePolicy::default(),
            weighting: Weighting::default(),
        }
    }
}

impl LaplacianOptions {
    /// These options with `beta` resolved for `seq`: `beta_relative *
    /// (l / dt)^2` when [`beta_relative`](Self::beta_relative) is set (kept),
    /// else unchanged. Errors ([`ErrorKind::InvalidArgument`](crate::ErrorKind::InvalidArgument)):
    /// a relative beta that is not finite and `> 0`, or one on a sequence of
    /// one frame.
    pub fn resolved(&self, seq: &MeshSequence) -> Result<LaplacianOptions> {
        Ok(LaplacianOptions {
            beta: resolve_beta(seq, self.beta, self.beta_relative)?,
            ..*self
        })
    }

    /// Checks `beta` (finite, `> 0`), the quadrature parameters and the
    /// weighting's `sigma` and `radius`; errors are
    /// [`ErrorKind::InvalidArgument`](crate::ErrorKind::InvalidArgument) naming the offending value.
    pub fn validate(&self) -> Result<()> {
        if let Some(r) = self.beta_relative {
            if !(r.is_finite() && r > 0.0) {
                return Err(Error::invalid_argument(format!(
                    "relative beta must be finite and > 0, got {r}"
                )));
            }
        } else if !(self.beta.is_finite() && self.beta > 0.0) {
            return Err(Error::invalid_argument(format!(
                "beta must be finite and > 0, got {}",
                self.beta
            )));
        }
        self.quadrature.validate()?;
        self.weighting.validate()
    }

    /// The options the dual measures depend on (beta resolved), frames
    /// named from `first_frame`.
    fn dual_options(&self, first_frame: usize) -> DualOptions {
        DualOptions {
            beta: self.beta,
            spatial_dual: self.spatial_dual,
            quadrature: self.quadrature,
            degenerate: self.degenerate,
            first_frame,
        }
    }
}

/// The stage of an operator assembly reported to its progress callback
/// ([`Laplacian::new_with_progress`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LaplacianStage {
    /// The time integrals of the dual measures (SPEC §3), counted in frame
    /// intervals (`K-1` in all): most of the work. Only under
    /// [`Weighting::Dec`]; the uniform weightings measure nothing.
    Measures,
    /// The values of `W`, `L` and `Delta_u` from the weights (the pattern
    /// is built before the first report): `total = 1`, reported before (`done = 0`) and after
    /// (`done = 1`, the operator complete).
    Matrices,
}

/// Reported to the progress callback of [`Laplacian::new_with_progress`];
/// returning `false` cancels ([`ErrorKind::Cancelled`](crate::ErrorKind::Cancelled)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaplacianProgress {
    /// The stage running.
    pub stage: LaplacianStage,
    /// Units of the stage done (frame intervals for
    /// [`LaplacianStage::Measures`]).
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// The progress callback of an assembly, if any.
pub(crate) type LaplacianCallback<'a> = Option<&'a mut dyn FnMut(LaplacianProgress) -> bool>;

/// Calls `progress` (if any) with `stage`, `done` of `total`: the error when
/// it asks to stop.
fn report(
    progress: &mut LaplacianCallback,
    stage: LaplacianStage,
    done: usize,
    total: usize,
) -> Result<()> {
    let Some(cb) = progress.as_deref_mut() else {
        return Ok(());
    };
    if cb(LaplacianProgress { stage, done, total }) {
        return Ok(());
    }
    let at = match stage {
        LaplacianStage::Measures => {
            format!("the measures stage, at {done} of {total} frame intervals")
        }
        LaplacianStage::Matrices if done == 0 => "the matrices stage, before it".to_string(),
        LaplacianStage::Matrices => "the matrices stage, after it".to_string(),
    };
    Err(Error::new(
        crate::error::ErrorKind::Cancelled,
        format!("operator assembly cancelled by the progress callback in {at}"),
    ))
}

/// The space-time Laplacian of one sequence (SPEC §4).
///
/// Shapes: `n = V*K`; [`stiffness`](Self::stiffness), [`symmetric`](Self::symmetric)
/// and [`unsymmetric`](Self::unsymmetric) are `n x n` CSR matrices on one shared
/// [`pattern`](Self::pattern); [`mass`](Self::mass) has `n` entries. `W` is
/// symmetric negative semi-definite (off-diagonal entries are the weights,
/// each diagonal entry minus its row's off-diagonal sum, as libigl's `cotmatrix`).
/// Temporal edges form a band of radius `R` ([`band`](Self::band)): `R = 1`
/// (consecutive frames) except under [`Weighting::UniformGaussianTime`].
#[derive(Debug, Clone)]
pub struct Laplacian {
    sequence: Arc<MeshSequence>,
    options: LaplacianOptions,
    weights: Weights,
    band: TemporalBand,
    template: RowTemplate,
    spatial_pattern: Arc<SparsityPattern>,
    stiffness: CsrMatrix,
    symmetric: CsrMatrix,
    unsymmetric: CsrMatrix,
    /// Where `sequence` sits in the caller's and the scale it is measured at.
    placement: Placement,
}

/// Where an assembled sequence sits in the caller's sequence, and the power
/// of two its coordinates are measured at.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Placement {
    /// Index of its frame 0 in the sequence it was cut from
    /// ([`Laplacian::of_frames`]; 0 otherwise): errors name frames by it.
    first_frame: usize,
    /// The measures are computed on the coordinates times `2^-e` (and
    /// `beta` times `2^-2e`), then scaled back exactly (see
    /// [`scale_exponent`]); 0 for every model of ordinary size.
    scale_exponent: i32,
}

impl Laplacian {
    /// Assembles the operator of `seq` with `opts` (computing the pattern).
    ///
    /// Errors: invalid options ([`ErrorKind::InvalidArgument`](crate::ErrorKind::InvalidArgument)); under
    /// [`DegeneratePolicy::Fail`] a degenerate triangle flagged in `seq`
    /// ([`ErrorKind::ZeroAreaTriangle`](crate::ErrorKind::ZeroAreaTriangle), [`ErrorKind::CollapsingTriangle`](crate::ErrorKind::CollapsingTriangle)); an
    /// adaptive integral that does not converge
    /// ([`ErrorKind::QuadratureNotConverged`](crate::ErrorKind::QuadratureNotConverged), zero weight under `Skip`).
    /// A vertex whose every triangle is skipped has zero mass; its rows of `L`
    /// and `Delta_u` are then zero. The uniform weightings compute no
    /// geometric measure, so none of these geometric errors arises for them.
    pub fn new(seq: Arc<MeshSequence>, opts: &LaplacianOptions) -> Result<Laplacian> {
        let placement = Placement {
            first_frame: 0,
            scale_exponent: scale_exponent(&seq),
        };
        Self::build(seq, opts, placement, None)
    }

    /// The operator of frames `first..=last` of `seq` alone
    /// ([`MeshSequence::frames`]), its beta resolved on the whole of `seq`.
    /// The prisms of those frames' intervals are integrated exactly as in
    /// the whole sequence's operator, so every weight that depends only on
    /// them — the temporal weights of the intervals, the spatial weights
    /// and mass of frames `first+1..last` (and of `first` when it is 0,
    /// `last` when it is `K-1`) — equals the whole operator's bit for bit.
    /// Errors name frames by their index in `seq`.
    pub(crate) fn of_frames(
        seq: &MeshSequence,
        first: usize,
        last: usize,
        opts: &LaplacianOptions,
        progress: LaplacianCallback,
    ) -> Result<Laplacian> {
        let opts = LaplacianOptions {
            beta_relative: None,
            ..opts.resolved(seq)?
        };
        let placement = Placement {
            first_frame: first,
            scale_exponent: scale_exponent(seq),
        };
        let part = Arc::new(seq.frames(first, last)?);
        Self::build(part, &opts, placement, progress)
    }

    /// [`new`](Self::new), reporting progress: `progress` is called on the
    /// calling thread, sequentially, first with `done = 0` of each stage
    /// before its work, then as it advances — under [`Weighting::Dec`]
    /// [`LaplacianStage::Measures`] after every chunk of frame intervals (as
    /// many intervals as the rayon pool has threads: after every interval on
    /// one thread), up to `done = total = K-1`; then
    /// [`LaplacianStage::Matrices`] with `done = 0` and, the operator
    /// complete, `done = 1`. Returning `false` from any call cancels with
    /// [`ErrorKind::Cancelled`](crate::ErrorKind::Cancelled), the message
    /// naming the stage; nothing is returned. The operator is bit-identical
    /// to the one [`new`](Self::new) builds, for any thread count.
    ///
    /// Errors: those of [`new`](Self::new), and `Cancelled`.
    pub fn new_with_progress(
        seq: Arc<MeshSequence>,
        opts: &LaplacianOptions,
        progress: &mut dyn FnMut(LaplacianProgress) -> bool,
    ) -> Result<Laplacian> {
        let placement = Placement {
            first_frame: 0,
            scale_exponent: scale_exponent(&seq),
        };
        Self::build(seq, opts, placement, Some(progress))
    }

    fn build(
        seq: Arc<MeshSequence>,
        opts: &LaplacianOptions,
        placement: Placement,
        progress: LaplacianCallback,
    ) -> Result<Laplacian> {
        let opts = &opts.resolved(&seq)?;
        opts.validate()?;
        let template = RowTemplate::new(seq.connectivity());
        let band = TemporalBand::new(seq.n_frames(), seq.n_vertices(), opts.weighting.radius())?;
        let pattern = space_time_pattern_from(&template, &band)?;
        Self::assemble(seq, opts, template, band, pattern, placement, progress)
    }

    /// The operator of the same sequence with other options, reusing this
    /// operator's pattern when the temporal band has the same radius (the
    /// pattern depends only on connectivity, `K` and the band radius).
    pub fn with_options(&self, opts: &LaplacianOptions) -> Result<Laplacian> {
        let seq = &self.sequence;
        let opts = &opts.resolved(seq)?;
        opts.validate()?;
        let band = TemporalBand::new(seq.n_frames(), seq.n_vertices(), opts.weighting.radius())?;
        let pattern = if band == self.band {
            self.pattern().clone()
        } else {
            space_time_pattern_from(&self.template, &band)?
        };
        Self::assemble(
            seq.clone(),
            opts,
            self.template.clone(),
            band,
            pattern,
            self.placement,
            None,
        )
    }

    /// The operator on `pattern`, reporting to `progress` (see
    /// [`Laplacian::new_with_progress`]).
    fn assemble(
        seq: Arc<MeshSequence>,
        opts: &LaplacianOptions,
        template: RowTemplate,
        band: TemporalBand,
        pattern: Arc<SparsityPattern>,
        placement: Placement,
        mut progress: LaplacianCallback,
    ) -> Result<Laplacian> {
        let first_frame = placement.first_frame;
        let weights = match opts.weighting {
            Weighting::Dec => {
                let intervals = seq.n_frames() - 1;
                report(&mut progress, LaplacianStage::Measures, 0, intervals)?;
                let mut go_on = progress.as_deref_mut().map(|cb| {
                    move |done, total| {
                        cb(LaplacianProgress {
                            stage: LaplacianStage::Measures,
                            done,
                            total,
                        })
                    }
                });
                let measures = measure(
                    &seq,
                    &opts.dual_options(first_frame),
                    placement.scale_exponent,
                    go_on
                        .as_mut()
                        .map(|f| f as &mut dyn FnMut(usize, usize) -> bool),
                )?;
                Weights::Dec(measures)
            }
            uniform => Weights::Uniform(UniformWeights::new(
                &uniform,
                &band,
                seq.connectivity().n_edges(),
            )?),
        };
        report(&mut progress, LaplacianStage::Matrices, 0, 1)?;
        let stiffness = stiffness_values(&seq, &template, &band, &pattern, &weights)?;
        // Scale factors 1/sqrt(m) and 1/m (0 for a vertex without mass).
        let inverse = |x: f64| if x == 0.0 { 0.0 } else { 1.0 / x };
        let mass = weights.mass();
        let (mut inv_root, mut inv_mass) = (try_vec(mass.len(), 0.0)?, try_vec(mass.len(), 0.0)?);
        inv_root
            .par_iter_mut()
            .zip(&mut inv_mass)
            .zip(mass)
            .for_each(|((r, i), &m)| {
                *r = inverse(m.sqrt());
                *i = inverse(m);
            });
        let n_vertices = seq.n_vertices();
        let (symmetric, unsymmetric) =
            scaled(&pattern, &stiffness, n_vertices, &inv_root, &inv_mass)?;
        for (name, values) in [
            ("the mass", weights.mass()),
            ("W", &stiffness[..]),
            ("L", &symmetric[..]),
            ("Delta_u", &unsymmetric[..]),
        ] {
            check_finite(name, values, &pattern, n_vertices, first_frame, opts.beta)?;
        }
        let spatial_pattern = Arc::new(template.spatial_pattern()?);
        let laplacian = Laplacian {
            sequence: seq,
            options: *opts,
            weights,
            band,
            template,
            spatial_pattern,
            stiffness: CsrMatrix::new(pattern.clone(), stiffness)?,
            symmetric: CsrMatrix::new(pattern.clone(), symmetric)?,
            unsymmetric: CsrMatrix::new(pattern, unsymmetric)?,
            placement,
        };
        report(&mut progress, LaplacianStage::Matrices, 1, 1)?;
        Ok(laplacian)
    }

    /// The sequence it was built on.
    pub fn sequence(&self) -> &Arc<MeshSequence> {
        &self.sequence
    }

    /// The options it was built with (beta resolved: see
    /// [`LaplacianOptions::beta_relative`]).
    pub fn options(&self) -> &LaplacianOptions {
        &self.options
    }

    /// The weighting scheme it was built with.
    pub fn weighting(&self) -> Weighting {
        self.options.weighting
    }

    /// The temporal band of its pattern (effective radius `R`, layout of
    /// [`temporal_weights`](Self::temporal_weights)).
    pub fn band(&self) -> &TemporalBand {
        &self.band
    }

    /// `n = V*K`, the number of rows.
    pub fn n(&self) -> usize {
        self.stiffness.n()
    }

    /// The shared `n x n` pattern of `W`, `L` and `Delta_u`.
    pub fn pattern(&self) -> &Arc<SparsityPattern> {
        self.stiffness.pattern()
    }

    /// Stiffness `W`, `n x n`, symmetric negative semi-definite.
    pub fn stiffness(&self) -> &CsrMatrix {
        &self.stiffness
    }

    /// Mass `m[k*V + i]`, `n` entries (the diagonal of `M`; all 1 under the
    /// uniform weightings).
    pub fn mass(&self) -> &[f64] {
        self.weights.mass()
    }

    /// Symmetric Laplacian `L = M^-1/2 W M^-1/2`, `n x n`.
    pub fn symmetric(&self) -> &CsrMatrix {
        &self.symmetric
    }

    /// Unsymmetrised Laplacian `Delta_u = M^-1 W`, `n x n` (same pattern).
    pub fn unsymmetric(&self) -> &CsrMatrix {
        &self.unsymmetric
    }

    /// Spatial weights `w[k*E + e]`, `K x E` (edge order of the connectivity).
    pub fn spatial_weights(&self) -> &[f64] {
        self.weights.spatial_weights()
    }

    /// All temporal weights, [`band().len()`](TemporalBand::len) entries in the
    /// band's offset-major layout: `(K-1) x V` (`wt[k*V + i]`, the edge from
    /// frame `k` to `k+1`) when the band radius `R` is 1, as for
    /// [`Weighting::Dec`] and [`Weighting::Uniform`]; otherwise the offset-1
    /// block followed by the `(K-d) x V` blocks of `d = 2..R`
    /// ([`temporal_weights_at`](Self::temporal_weights_at)).
    pub fn temporal_weights(&self) -> &[f64] {
        self.weights.temporal_weights()
    }

    /// Temporal weights of offset `d`, `(K-d) x V`: entry `k*V + i` joins
    /// vertex `i` of frames `k` and `k+d`.
    ///
    /// # Panics
    /// If `d` is 0 or larger than the band radius `R`.
    pub fn temporal_weights_at(&self, d: usize) -> &[f64] {
        &self.temporal_weights()[self.band.offset_range(d)]
    }

    /// All measures of SPEC §2–3 (temporal and prism lengths, duals, weights);
    /// `None` under the uniform weightings, which measure nothing.
    pub fn measures(&self) -> Option<&DualMeasures> {
        match &self.weights {
            Weights::Dec(m) => Some(m),
            Weights::Uniform(_) => None,
        }
    }

    /// What the adaptive quadrature did (all zero under the uniform weightings).
    pub fn quadrature_stats(&self) -> QuadratureStats {
        self.measures()
            .map_or_else(QuadratureStats::default, DualMeasures::quadrature_stats)
    }

    /// The spatial block `L^(k)` of `L`, `V x V` (`k < K`), on a pattern shared
    /// by all frames.
    ///
    /// # Panics
    /// If `k >= K`.
    pub fn spatial_block(&self, k: usize) -> CsrMatrix {
        let (v, nf) = (self.sequence.n_vertices(), self.sequence.n_frames());
        assert!(k < nf, "frame {k} out of range (K={nf})");
        let indptr = self.pattern().indptr();
        let vals = self.symmetric.values();
        // Row (k, i) starts with its temporal neighbours at earlier frames.
        let skip_first = self.band.n_before(k);
        let mut out = Vec::with_capacity(self.spatial_pattern.nnz());
        for i in 0..v {
            let start = indptr[k * v + i] + skip_first;
            out.extend_from_slice(&vals[start..start + self.template.row(i).len()]);
        }
        CsrMatrix::new(self.spatial_pattern.clone(), out).expect("block fits its pattern")
    }

    /// The temporal block `D^(k)` of `L` coupling frames `k` and `k+1`
    /// (`k < K-1`): `V` entries `L[(k,i),(k+1,i)] = wt[k][i] / sqrt(m[k][i] m[k+1][i])`.
    /// The same as [`temporal_block_at(k, 1)`](Self::temporal_block_at), for any band radius.
    ///
    /// # Panics
    /// If `k >= K-1`.
    pub fn temporal_block(&self, k: usize) -> Vec<f64> {
        self.temporal_block_at(k, 1)
    }

    /// The diagonal block of `L` coupling frames `k` and `k+d`: `V` entries
    /// `L[(k,i),(k+d,i)]` (`1 <= d <= R`, `k+d < K`).
    ///
    /// # Panics
    /// If `d` is 0 or beyond the band radius `R`, or `k + d >= K`.
    pub fn temporal_block_at(&self, k: usize, d: usize) -> Vec<f64> {
        let (v, nf) = (self.sequence.n_vertices(), self.sequence.n_frames());
        assert!(
            (1..=self.band.radius()).contains(&d),
            "temporal offset {d} is outside the band 1..={}",
            self.band.radius()
        );
        assert!(k + d < nf, "frames {k} and {k}+{d} out of range (K={nf})");
        let indptr = self.pattern().indptr();
        // Row (k, i): earlier temporal neighbours, the spatial row, then
        // (k+1, i), ..., (k+R', i).
        let before = self.band.n_before(k);
        (0..v)
            .map(|i| {
                let at = indptr[k * v + i] + before + self.template.row(i).len() + d - 1;
                self.symmetric.values()[at]
            })
            .collect()
    }
}

/// Models whose frame 0 has a mean edge length inside `2^-SCALE_RANGE ..=
/// 2^SCALE_RANGE` are measured as they are; others at a power-of-two scale.
const SCALE_RANGE: i32 = 64;

/// The exponent `e` at which `seq` is measured: 0 when the mean edge length
/// `l` of its frame 0 lies in `2^-64 ..= 2^64` (every model of ordinary size:
/// their bits do not change), else `l` rounded to a power of two `2^e`. The
/// time integrands hold squared areas, fourth powers of the lengths: beyond
/// about `1e±75` they leave the range of `f64` and the quadrature fails.
/// Scaling the coordinates by `2^-e` and `beta` by `2^-2e` scales every
/// length by exactly `2^-e`, so the measures come back exactly by powers of
/// two (lengths and weights `2^e`, areas `2^2e`, masses `2^3e`).
fn scale_exponent(seq: &MeshSequence) -> i32 {
    let l = seq.frame_mean_edge_length(0);
    if !(l.is_finite() && l > 0.0) {
        return 0;
    }
    let e = l.log2().round() as i32;
    if e.abs() <= SCALE_RANGE { 0 } else { e }
}

/// The dual measures of `seq`, computed at the scale `2^-scale_exponent`
/// and scaled back (see [`scale_exponent`]).
fn measure(
    seq: &MeshSequence,
    opts: &DualOptions,
    scale_exponent: i32,
    progress: Option<&mut dyn FnMut(usize, usize) -> bool>,
) -> Result<DualMeasures> {
    if scale_exponent == 0 {
        return DualMeasures::with_progress(seq, opts, progress);
    }
    let scaled = seq.scaled_by_power_of_two(-scale_exponent)?;
    let beta = crate::geometry::times_power_of_two(opts.beta, -2 * scale_exponent);
    if !(beta.is_finite() && beta > 0.0) {
        return Err(Error::invalid_argument(format!(
            "beta = {:e} is outside the range the operator can represent for a model of this \
             size (mean edge length about 2^{scale_exponent}: beta / 2^{} is {beta:e})",
            opts.beta,
            2 * scale_exponent
        )));
    }
    let opts = DualOptions { beta, ..*opts };
    Ok(DualMeasures::with_progress(&scaled, &opts, progress)?.rescaled(scale_exponent))
}

/// `beta`, or `relative (l / dt)^2` of `seq` when `relative` is given (see
/// [`LaplacianOptions::beta_relative`]).
pub(crate) fn resolve_beta(seq: &MeshSequence, beta: f64, relative: Option<f64>) -> Result<f64> {
    let Some(r) = relative else {
        return Ok(beta);
    };
    if !(r.is_finite() && r > 0.0) {
        return Err(Error::invalid_argument(format!(
            "relative beta must be finite and > 0, got {r}"
        )));
    }
    if seq.n_frames() < 2 {
        return Err(Error::invalid_argument(
            "a relative beta needs a frame interval: the sequence has one frame",
        ));
    }
    let scale = seq.mean_edge_length() / seq.mean_frame_interval();
    let beta = r * scale * scale;
    if !(beta.is_finite() && beta > 0.0) {
        return Err(Error::invalid_argument(format!(
            "relative beta {r} resolves to beta = {beta} (mean edge length {}, mean frame \
             interval {})",
            seq.mean_edge_length(),
            seq.mean_frame_interval()
        )));
    }
    Ok(beta)
}
