//! Space-time ARAP editing of a mesh sequence (SPEC §6, paper §5.3).
//!
//! Points are `X[k][i] = (sqrt(beta) t[k], p[k][i])` in R^4 (SPEC §2); each
//! vertex's cell is its spatial one-ring in its frame plus its temporal
//! neighbours. Only the region of interest (ROI) x window `[k0, k1]` is
//! solved, with edges leaving it dropped; everything else is copied through.
//! Key frames are soft-anchored as whole frames; the ROI boundary (every frame)
//! and the window ends are soft-anchored at rest unless switched off.
//!
//! A session made with [`ArapSession::new`] assembles its weights lazily, at
//! the first deform of a window `[k0, k1]`, and only for the frames that the
//! window's unknowns touch: `k0-R ..= k1+R` where they exist (`R` the temporal
//! band radius, 1 for the DEC weights). The cost and memory of editing a
//! window do not grow with the length of the capture, and the weights equal
//! the whole sequence operator's bit for bit.

use std::sync::Arc;
use std::time::Instant;

use super::defaults::{
    DEFAULT_ANDERSON_HISTORY, DEFAULT_MAX_ITERATIONS, DEFAULT_OBJECTIVE_TOLERANCE,
    DEFAULT_RELATIVE_TOLERANCE, check_anderson, default_kappa, name_kappa,
};
use super::graph::Graph;
use super::keyframe::{FrameEditOptions, FrameEditor, KeyFrameMethod, check_tolerance};
use super::progress::{ArapStats, Progress, SetupProgress, SetupStage};
use super::region::Region;
use super::solver::{Iterate, Prepared, SolveInput, solve};
use super::weights::ArapWeights;
use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::factor::{FactorProgress, FactorStage};
use crate::geometry::Vec3;
use crate::operator::{
    Laplacian, LaplacianOptions, LaplacianProgress, LaplacianStage, resolve_beta,
};
use crate::sequence::MeshSequence;
use crate::weighting::Weighting;

/// What happens to the time coordinate `sqrt(beta) t` (SPEC §6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TimeMode {
    /// Solved with the spatial coordinates, then discarded (each vertex keeps
    /// its frame); the largest drift is reported. The paper's choice.
    #[default]
    Free,
    /// Held at the rest values: only the three spatial columns are solved.
    Fixed,
}

/// Options of an [`ArapSession`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArapOptions {
    /// Time scale of the metric (SPEC §2), in (length unit / time unit)^2,
    /// finite and `> 0`; default 1. Ignored when `beta_relative` is set; a
    /// session's [`options`](ArapSession::options) hold the resolved value.
    pub beta: f64,
    /// Dimensionless beta (`Some(r)`, finite, `> 0`): `beta = r (l / dt)^2`
    /// with `l` the mean edge length and `dt` the mean frame interval of the
    /// rest sequence (see [`LaplacianOptions::beta_relative`]), so an edit
    /// does not depend on the capture's units. Default `None`.
    pub beta_relative: Option<f64>,
    /// Soft-constraint weight; `None`: [`crate::DEFAULT_KAPPA_SCALE`] times the mean
    /// diagonal entry of the whole sequence's `-W+` over the solved unknowns.
    pub kappa: Option<f64>,
    /// Stop when no spatial coordinate changes by more than this between two
    /// iterations; `None`: [`DEFAULT_RELATIVE_TOLERANCE`] times the rest
    /// bounding-box diagonal (the paper used 1e-3 absolute). This bounds the
    /// last step, not the distance from the converged solution, which is
    /// larger when the iteration converges slowly: the drag edits of
    /// docs/BENCHMARKS.md stopped at the default 27–113 tolerances from it.
    /// Lower it when accuracy matters more than speed.
    pub tolerance: Option<f64>,
    /// Also stop when the penalised objective decreased over an iteration
    /// by less than this fraction of its value (dimensionless, finite,
    /// `>= 0`; `0` turns the rule off); `None`:
    /// [`DEFAULT_OBJECTIVE_TOLERANCE`]. Applies to the static key-frame
    /// edits too.
    pub objective_tolerance: Option<f64>,
    /// Iteration limit after the initial guess; default
    /// [`DEFAULT_MAX_ITERATIONS`] (the paper's Table 1: 10–157).
    pub max_iterations: usize,
    /// Start each [`ArapSession::deform`] from the previous result's points
    /// and rotations when the system is unchanged (same ROI, window,
    /// key-frame set and anchors; for a key frame's static edit, the same
    /// handle vertices); default on. Off: every deform starts from the rest
    /// points with all `R = I`.
    pub warm_start: bool,
    /// Anchor ROI vertices with a neighbour outside the ROI, every frame of
    /// the window, at rest (default on).
    pub anchor_roi_boundary: bool,
    /// Anchor all ROI vertices of frames `k0` and `k1` at rest (default on;
    /// off lets an edit propagate through the whole window).
    pub anchor_window_ends: bool,
    /// Time coordinate handling (default [`TimeMode::Free`]).
    pub time: TimeMode,
    /// Weights of the space-time graph (default [`Weighting::Dec`]): the
    /// clamped DEC weights, or a uniform scheme's (whose
    /// [`Weighting::UniformGaussianTime`] band also joins frames `d = 2..r`
    /// apart). `beta` does not enter the uniform weights; it still scales the
    /// time coordinate of the points `X`.
    pub weighting: Weighting,
    /// Anderson acceleration of the local/global iteration (space-time and
    /// static key-frame stages) with this history length; `0` turns it off
    /// (the plain iteration). Default [`DEFAULT_ANDERSON_HISTORY`]. An
    /// accelerated step is kept only when it lowers the penalised
    /// objective, so the objective still never increases.
    pub anderson: usize,
}

impl Default for ArapOptions {
    fn default() -> Self {
        ArapOptions {
            beta: 1.0,
            beta_relative: None,
            kappa: None,
            tolerance: None,
            objective_tolerance: None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            warm_start: true,
            anchor_roi_boundary: true,
            anchor_window_ends: true,
            time: TimeMode::Free,
            weighting: Weighting::Dec,
            anderson: DEFAULT_ANDERSON_HISTORY,
        }
    }
}

/// An edited key frame.
#[derive(Debug, Clone, PartialEq)]
pub enum KeyFrame {
    /// Handle vertices `(vertex, target position)` of frame `frame`: the
    /// frame is first edited by static ARAP or SR-ARAP ([`FrameEditor`])
    /// with the ROI, then anchored as a whole.
    Handles {
        /// Frame index `< K`.
        frame: usize,
        /// Distinct ROI vertices and their targets.
        handles: Vec<(u32, [f64; 3])>,
        /// How the frame is edited (the space-time stage is the same).
        method: KeyFrameMethod,
    },
    /// The whole edited frame (from any tool): `V` positions; those of ROI
    /// vertices are anchored, the others ignored.
    Frame {
        /// Frame index `< K`.
        frame: usize,
        /// `V` positions.
        positions: Vec<[f64; 3]>,
    },
}

impl KeyFrame {
    /// The frame it edits.
    pub fn frame(&self) -> usize {
        match self {
            KeyFrame::Handles { frame, .. } | KeyFrame::Frame { frame, .. } => *frame,
        }
    }
}

/// What the factorisation depends on: when it changes, refactorise.
#[derive(Debug, Clone, PartialEq)]
struct SystemKey {
    roi: Option<Vec<u32>>,
    window: (usize, usize),
    key_frames: Vec<usize>,
    anchor_roi_boundary: bool,
    anchor_window_ends: bool,
    kappa: Option<f64>,
}

/// The prepared space-time system for one [`SystemKey`].
struct System {
    key: SystemKey,
    region: Region,
    prepared: Prepared,
    /// Per anchored unknown: `Some(j)` = target from key frame `j` (index
    /// into the session's sorted key frames), `None` = rest.
    anchor_source: Vec<Option<usize>>,
    /// Rest points `X` of the unknowns.
    rest: Vec<[f64; 4]>,
    /// Where the last successful deform on this system ended (warm start).
    last: Option<Iterate<4>>,
}

/// What a key frame's static editor depends on: when it changes, rebuild.
#[derive(Debug, Clone, PartialEq)]
struct EditorKey {
    frame: usize,
    roi: Option<Vec<u32>>,
    handles: Vec<u32>,
    method: KeyFrameMethod,
    anchor_roi_boundary: bool,
}

/// The factorised static editor of one handle key frame, kept across
/// deforms while its [`EditorKey`] holds.
struct CachedEditor {
    key: EditorKey,
    editor: FrameEditor,
    /// Where its last edit (of a successful deform) ended (warm start).
    last: Option<Iterate<3>>,
}

/// A space-time ARAP editing session on one sequence.
///
/// Shapes: unknown `(k, i)` for `k` in the window and `i` in the ROI; the
/// result [`positions`](Self::positions) is `K x V` points, frame-major.
pub struct ArapSession {
    seq: Arc<MeshSequence>,
    /// The weights of (at least) the frames the current system touches.
    weights: Option<ArapWeights>,
    /// How to assemble them when the window moves beyond them (`None`:
    /// they were given, for the whole sequence).
    assembly: Option<LaplacianOptions>,
    options: ArapOptions,
    roi: Option<Vec<u32>>,
    window: (usize, usize),
    key_frames: Vec<KeyFrame>,
    system: Option<System>,
    /// Static editors of handle key frames, at most one per frame.
    editors: Vec<CachedEditor>,
    positions: Vec<Vec3>,
}

impl ArapSession {
    /// A session on `seq` with the weights of its space-time operator
    /// (cotangent dual, default quadrature, `beta = options.beta`,
    /// `weighting = options.weighting`), assembled at the first
    /// [`deform`](Self::deform) for the frames the window touches only (see
    /// the module docs), and again when a new window reaches beyond them.
    ///
    /// Errors: invalid options ([`ErrorKind::InvalidArgument`]). The
    /// operator's own errors (a degenerate triangle under the fail policy,
    /// quadrature) come from the deform that assembles it, naming frames by
    /// their index in `seq`.
    pub fn new(seq: Arc<MeshSequence>, options: ArapOptions) -> Result<ArapSession> {
        let operator = LaplacianOptions {
            beta: options.beta,
            beta_relative: options.beta_relative,
            weighting: options.weighting,
            ..LaplacianOptions::default()
        };
        ArapSession::with_operator_options(seq, options, &operator)
    }

    /// [`new`](Self::new) with the weights of the operator built with
    /// `operator` (another spatial dual, quadrature or degenerate policy),
    /// assembled in the same lazy, window-only way. Its beta (resolved on
    /// `seq`) and weighting must equal those of `options`.
    ///
    /// Errors: invalid options or a beta or weighting that differ
    /// ([`ErrorKind::InvalidArgument`]).
    pub fn with_operator_options(
        seq: Arc<MeshSequence>,
        options: ArapOptions,
        operator: &LaplacianOptions,
    ) -> Result<ArapSession> {
        let options = resolved(&seq, options)?;
        check_options(&options)?;
        operator.validate()?;
        let operator = LaplacianOptions {
            beta_relative: None,
            ..operator.resolved(&seq)?
        };
        check_operator(operator.beta, operator.weighting, &options)?;
        Ok(ArapSession {
            assembly: Some(operator),
            ..ArapSession::unweighted(seq, options)?
        })
    }

    /// A session using an existing operator's (clamped) weights; its beta
    /// and weighting must equal `options.beta` and `options.weighting`.
    pub fn with_laplacian(lap: &Laplacian, options: ArapOptions) -> Result<ArapSession> {
        let options = resolved(lap.sequence(), options)?;
        check_operator(lap.options().beta, lap.weighting(), &options)?;
        ArapSession::with_weights(
            lap.sequence().clone(),
            ArapWeights::from_laplacian(lap)?,
            options,
        )
    }

    /// A session with given weights (they must match `seq`'s `K`, `V`, `E`;
    /// their temporal band may have any radius). `options.weighting` is then
    /// only recorded: the weights are used as given.
    pub fn with_weights(
        seq: Arc<MeshSequence>,
        weights: ArapWeights,
        options: ArapOptions,
    ) -> Result<ArapSession> {
        let shape = (
            seq.n_frames(),
            seq.n_vertices(),
            seq.connectivity().n_edges(),
        );
        if (weights.n_frames(), weights.n_vertices(), weights.n_edges()) != shape {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!("ARAP weights do not match the sequence (K, V, E) = {shape:?}"),
            ));
        }
        let options = resolved(&seq, options)?;
        check_options(&options)?;
        Ok(ArapSession {
            weights: Some(weights),
            ..ArapSession::unweighted(seq, options)?
        })
    }

    /// A session with neither weights nor a way to assemble them.
    fn unweighted(seq: Arc<MeshSequence>, options: ArapOptions) -> Result<ArapSession> {
        let mut positions = try_vec(seq.positions().len(), [0.0; 3])?;
        positions.copy_from_slice(seq.positions());
        Ok(ArapSession {
            window: (0, seq.n_frames() - 1),
            positions,
            seq,
            weights: None,
            assembly: None,
            options,
            roi: None,
            key_frames: Vec::new(),
            system: None,
            editors: Vec::new(),
        })
    }

    /// The weights of frames `k0-R ..= k1+R` (where they exist), assembling
    /// them if the ones held do not cover these frames; the seconds spent.
    fn weights_for(
        &mut self,
        (k0, k1): (usize, usize),
        setup: &mut Option<&mut dyn FnMut(SetupProgress) -> bool>,
    ) -> Result<f64> {
        let radius = self.options.weighting.radius();
        let (first, last) = (
            k0.saturating_sub(radius),
            (k1 + radius).min(self.seq.n_frames() - 1),
        );
        if self.weights.as_ref().is_some_and(|w| w.covers(first, last)) {
            return Ok(0.0);
        }
        let Some(assembly) = &self.assembly else {
            return Err(Error::new(
                ErrorKind::Internal,
                "ARAP weights missing for the window",
            ));
        };
        let start = Instant::now();
        // Free the old weights first: the new ones may be as large.
        self.weights = None;
        let mut forward = setup.as_deref_mut().map(assembly_reporter);
        let lap = Laplacian::of_frames(
            &self.seq,
            first,
            last,
            assembly,
            forward
                .as_mut()
                .map(|f| f as &mut dyn FnMut(LaplacianProgress) -> bool),
        )?;
        self.weights = Some(ArapWeights::from_laplacian_at(&lap, first)?);
        Ok(start.elapsed().as_secs_f64())
    }

    /// The weights held (present once [`weights_for`](Self::weights_for)
    /// succeeded for the current system).
    fn weights(&self) -> Result<&ArapWeights> {
        self.weights
            .as_ref()
            .ok_or_else(|| Error::new(ErrorKind::Internal, "ARAP weights missing"))
    }

    /// The sequence being edited (the rest positions).
    pub fn sequence(&self) -> &Arc<MeshSequence> {
        &self.seq
    }

    /// The options.
    pub fn options(&self) -> &ArapOptions {
        &self.options
    }

    /// Replaces the options; `beta` and `weighting` must stay the same (the
    /// weights depend on them: build a new session for other values).
    pub fn set_options(&mut self, options: ArapOptions) -> Result<()> {
        let options = resolved(&self.seq, options)?;
        if options.beta != self.options.beta {
            return Err(Error::invalid_argument(
                "beta cannot change within a session: its weights depend on it",
            ));
        }
        if options.weighting != self.options.weighting {
            return Err(Error::invalid_argument(
                "the weighting cannot change within a session: its weights depend on it",
            ));
        }
        check_options(&options)?;
        self.options = options;
        Ok(())
    }

    /// Sets the region of interest (`None`: all vertices). Vertices must be
    /// distinct and `< V`.
    pub fn set_region_of_interest(&mut self, vertices: Option<&[u32]>) -> Result<()> {
        let region = Region::new(self.seq.connectivity(), vertices)?;
        self.roi = vertices.map(|_| region.vertices);
        Ok(())
    }

    /// Sets the frame window `[k0, k1]` (`k0 <= k1 < K`).
    pub fn set_window(&mut self, k0: usize, k1: usize) -> Result<()> {
        if k0 > k1 || k1 >= self.seq.n_frames() {
            return Err(Error::invalid_argument(format!(
                "window [{k0}, {k1}] is not inside the frames [0, {}]",
                self.seq.n_frames() - 1
            )));
        }
        self.window = (k0, k1);
        Ok(())
    }

    /// Replaces all key frames (frames distinct and `< K`, handles `< V`,
    /// whole frames of `V` finite points). Whether they lie in the window and
    /// ROI is checked by [`deform`](Self::deform).
    pub fn set_key_frames(&mut self, mut key_frames: Vec<KeyFrame>) -> Result<()> {
        key_frames.sort_by_key(KeyFrame::frame);
        if let Some(w) = key_frames.windows(2).find(|w| w[0].frame() == w[1].frame()) {
            return Err(Error::invalid_argument(format!(
                "frame {} is given as a key frame twice",
                w[0].frame()
            )));
        }
        for kf in &key_frames {
            self.check_key_frame(kf)?;
        }
        // A key frame given again is rebuilt unless it is identical (moving
        // targets without rebuilding: set_key_frame_targets).
        let old = std::mem::take(&mut self.key_frames);
        self.editors.retain(|c| {
            old.iter()
                .any(|k| k.frame() == c.key.frame && key_frames.contains(k))
        });
        self.key_frames = key_frames;
        Ok(())
    }

    /// Moves the targets of the handles of key frame `frame` (same handle
    /// vertices: `targets[h]` for its `h`-th handle, in the order they were
    /// given) without rebuilding its static system; the next
    /// [`deform`](Self::deform) reuses that factorisation and (with
    /// [`ArapOptions::warm_start`]) starts from the previous result.
    ///
    /// Errors ([`ErrorKind::InvalidArgument`], nothing changed): `frame` has
    /// no handle key frame, the number of targets differs from its number of
    /// handles, or a target is not finite.
    pub fn set_key_frame_targets(&mut self, frame: usize, targets: &[Vec3]) -> Result<()> {
        let Some(KeyFrame::Handles { handles, .. }) =
            self.key_frames.iter_mut().find(|k| k.frame() == frame)
        else {
            return Err(Error::invalid_argument(format!(
                "frame {frame} has no key frame given by handles"
            )));
        };
        if targets.len() != handles.len() {
            return Err(Error::invalid_argument(format!(
                "key frame {frame}: {} targets for its {} handles",
                targets.len(),
                handles.len()
            )));
        }
        if let Some(h) = targets
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::invalid_argument(format!(
                "key frame {frame}: target {h} (vertex {}) is not finite",
                handles[h].0
            )));
        }
        for (h, t) in handles.iter_mut().zip(targets) {
            h.1 = *t;
        }
        Ok(())
    }

    /// Adds (or replaces) the key frame of one frame.
    pub fn add_key_frame(&mut self, key_frame: KeyFrame) -> Result<()> {
        let mut all: Vec<KeyFrame> = self
            .key_frames
            .iter()
            .filter(|k| k.frame() != key_frame.frame())
            .cloned()
            .collect();
        all.push(key_frame);
        self.set_key_frames(all)
    }

    /// Removes every key frame.
    pub fn clear_key_frames(&mut self) {
        self.key_frames.clear();
        self.editors.clear();
    }

    /// The key frames, sorted by frame.
    pub fn key_frames(&self) -> &[KeyFrame] {
        &self.key_frames
    }

    /// Restores the result to the rest sequence (ROI, window and key frames
    /// stay); the next deform starts cold.
    pub fn reset(&mut self) {
        self.positions.copy_from_slice(self.seq.positions());
        if let Some(system) = &mut self.system {
            system.last = None;
        }
        for c in &mut self.editors {
            c.last = None;
        }
    }

    /// The current result, `K x V` points frame-major (the rest sequence
    /// until the first [`deform`](Self::deform), and outside ROI x window).
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The `V` result points of frame `k`.
    pub fn frame(&self, k: usize) -> &[Vec3] {
        let v = self.seq.n_vertices();
        &self.positions[k * v..(k + 1) * v]
    }

    /// Runs the deformation: edits handle key frames statically (each with
    /// its cached factorisation, rebuilt when its handle vertices, the ROI or
    /// the options it uses changed), (re)builds and factorises the system if
    /// the ROI, window, key-frame set or anchor options changed, then
    /// iterates; with [`ArapOptions::warm_start`] each stage starts from
    /// where the previous successful deform of the same system ended.
    /// `progress` is called after every iteration of every stage (the static
    /// key-frame edits first, in frame order, each counting from 0, then the
    /// space-time iteration); returning `false` cancels with
    /// [`ErrorKind::Cancelled`] (the previous result is kept and the session
    /// stays usable).
    ///
    /// Errors: key frames outside the window or handles outside the ROI
    /// ([`ErrorKind::InvalidArgument`]), an unanchored region
    /// ([`ErrorKind::Unanchored`]), factorisation failures.
    pub fn deform(
        &mut self,
        progress: Option<&mut dyn FnMut(Progress) -> bool>,
    ) -> Result<ArapStats> {
        self.deform_with_setup(progress, None)
    }

    /// [`deform`](Self::deform), also reporting its set-up to `setup`: the
    /// assembly of the window's operator ([`SetupStage::Measures`] per frame
    /// interval, then [`SetupStage::Matrices`]) and the factorisation of the
    /// space-time system ([`SetupStage::Analysis`], [`SetupStage::Numeric`];
    /// `key_frame: None`), then of each handle key frame's static system
    /// whose cached one cannot be reused (`key_frame: Some(frame)`), each
    /// stage first with `done = 0`. Only the work this deform does is
    /// reported: nothing when everything is reused. Returning `false`
    /// cancels with [`ErrorKind::Cancelled`] naming the stage; the result
    /// is kept and the session stays usable (the next deform redoes the
    /// cancelled set-up). The result does not depend on whether `setup` is
    /// given.
    pub fn deform_with_setup(
        &mut self,
        mut progress: Option<&mut dyn FnMut(Progress) -> bool>,
        mut setup: Option<&mut dyn FnMut(SetupProgress) -> bool>,
    ) -> Result<ArapStats> {
        let key = self.system_key();
        let mut factor_seconds = 0.0;
        if self.system.as_ref().is_none_or(|s| s.key != key) {
            self.system = None;
            let assembly_seconds = self.weights_for(key.window, &mut setup)?;
            let system = self.build_system(key, &mut setup)?;
            factor_seconds = assembly_seconds + system.prepared.factor_seconds;
            self.system = Some(system);
        }
        let start = Instant::now();
        let (key_targets, key_ends, key_frame_iterations, key_frame_factor_seconds) =
            self.key_frame_targets(reborrow(&mut progress), &mut setup)?;
        let key_frame_seconds = start.elapsed().as_secs_f64();
        let Some(system) = self.system.as_ref() else {
            return Err(Error::new(ErrorKind::Internal, "ARAP system missing"));
        };
        let targets = self.anchor_targets(system, &key_targets);
        let tolerance = match self.options.tolerance {
            Some(t) => t,
            None => DEFAULT_RELATIVE_TOLERANCE * self.seq.bounding_box_diagonal(),
        };
        let solved = match self.options.time {
            TimeMode::Free => 0..4,
            TimeMode::Fixed => 1..4,
        };
        let input = SolveInput {
            rest: &system.rest,
            targets: &targets,
            solved,
            spatial: 1..4,
            tolerance,
            objective_tolerance: self
                .options
                .objective_tolerance
                .unwrap_or(DEFAULT_OBJECTIVE_TOLERANCE),
            start: system.last.as_ref().filter(|_| self.options.warm_start),
            max_iterations: self.options.max_iterations,
            rotation_smoothness: None,
            anderson: self.options.anderson,
        };
        let (end, mut stats) = solve(&system.prepared, &input, progress)?;
        stats.check_finite(&end.points, "space-time ARAP")?;
        stats.kappa = system.prepared.kappa();
        stats.beta = self.options.beta;
        stats.factor_seconds = factor_seconds;
        stats.key_frame_seconds = key_frame_seconds;
        stats.key_frame_iterations = key_frame_iterations;
        stats.key_frame_factor_seconds = key_frame_factor_seconds;
        stats.max_time_drift = store_result(
            &self.seq,
            self.options.beta,
            system,
            &end.points,
            &mut self.positions,
        );
        // Success: keep where every stage ended for the next warm start.
        if let Some(system) = self.system.as_mut() {
            system.last = Some(end);
        }
        for (c, end) in self.editors.iter_mut().zip(key_ends) {
            if let Some(end) = end {
                c.last = Some(end);
            }
        }
        Ok(stats)
    }

    fn check_key_frame(&self, kf: &KeyFrame) -> Result<()> {
        let (n_frames, n_vertices) = (self.seq.n_frames(), self.seq.n_vertices());
        if kf.frame() >= n_frames {
            return Err(Error::invalid_argument(format!(
                "key frame {} is out of range (K = {n_frames})",
                kf.frame()
            )));
        }
        let finite = |p: &[f64; 3]| p.iter().all(|c| c.is_finite());
        match kf {
            KeyFrame::Handles {
                handles, method, ..
            } => {
                method.check().map_err(|e| {
                    Error::new(
                        e.kind(),
                        format!("key frame {}: {}", kf.frame(), e.message()),
                    )
                })?;
                check_handles(kf.frame(), handles, n_vertices)?;
            }
            KeyFrame::Frame { positions, .. } => {
                if positions.len() != n_vertices {
                    return Err(Error::new(
                        ErrorKind::DimensionMismatch,
                        format!(
                            "key frame {}: {} positions, V = {n_vertices}",
                            kf.frame(),
                            positions.len()
                        ),
                    ));
                }
                if let Some(i) = positions.iter().position(|p| !finite(p)) {
                    return Err(Error::invalid_argument(format!(
                        "key frame {}: position of vertex {i} is not finite",
                        kf.frame()
                    )));
                }
            }
        }
        Ok(())
    }

    fn system_key(&self) -> SystemKey {
        SystemKey {
            roi: self.roi.clone(),
            window: self.window,
            key_frames: self.key_frames.iter().map(KeyFrame::frame).collect(),
            anchor_roi_boundary: self.options.anchor_roi_boundary,
            anchor_window_ends: self.options.anchor_window_ends,
            kappa: self.options.kappa,
        }
    }

    /// Graph over ROI x window, anchors, kappa, factorisation.
    fn build_system(
        &self,
        key: SystemKey,
        setup: &mut Option<&mut dyn FnMut(SetupProgress) -> bool>,
    ) -> Result<System> {
        let conn = self.seq.connectivity();
        let region = Region::new(conn, key.roi.as_deref())?;
        let (k0, k1) = key.window;
        if let Some(&k) = key.key_frames.iter().find(|&&k| k < k0 || k > k1) {
            return Err(Error::invalid_argument(format!(
                "key frame {k} is outside the window [{k0}, {k1}]"
            )));
        }
        let nr = region.len();
        let unknown = |k: usize, r: usize| ((k - k0) * nr + r) as u32;
        let roi_edges = region.edges(conn);
        let weights = self.weights()?;
        let mut edges = Vec::new();
        for k in k0..=k1 {
            let w = weights.spatial(k);
            edges.extend(
                roi_edges
                    .iter()
                    .filter(|&&(_, _, e)| w[e] > 0.0)
                    .map(|&(a, b, e)| (unknown(k, a as usize), unknown(k, b as usize), w[e])),
            );
            // Temporal edges to frames k+1 .. k+R inside the window.
            for d in (1..=weights.radius()).take_while(|d| k + d <= k1) {
                let wt = weights.temporal_at(d, k);
                edges.extend(
                    region
                        .vertices
                        .iter()
                        .enumerate()
                        .map(|(r, &i)| (unknown(k, r), unknown(k + d, r), wt[i as usize])),
                );
            }
        }
        let graph = Graph::from_edges((k1 - k0 + 1) * nr, &edges);
        let (anchors, anchor_source) = anchors(&region, &key, &self.options);
        let kappa = match key.kappa {
            Some(k) => k,
            None => default_kappa(
                mean_diagonal(&self.seq, weights, &region, key.window),
                "ROI x window",
            )?,
        };
        let describe =
            |u: usize| format!("frame {} vertex {}", k0 + u / nr, region.vertices[u % nr]);
        let mut forward = setup.as_deref_mut().map(|cb| factor_reporter(cb, None));
        let prepared = Prepared::new(
            graph,
            anchors,
            kappa,
            Some(nr),
            &describe,
            forward
                .as_mut()
                .map(|f| f as &mut dyn FnMut(FactorProgress) -> bool),
        )
        .map_err(|e| name_kappa(e, kappa, key.kappa.is_none()))?;
        let root_beta = self.options.beta.sqrt();
        let rest = (k0..=k1)
            .flat_map(|k| {
                let (t, frame) = (root_beta * self.seq.times()[k], self.seq.frame(k));
                region.vertices.iter().map(move |&i| {
                    let p = frame[i as usize];
                    [t, p[0], p[1], p[2]]
                })
            })
            .collect();
        Ok(System {
            key,
            region,
            prepared,
            anchor_source,
            rest,
            last: None,
        })
    }

    /// The edited positions of every key frame's ROI vertices (`V` points
    /// per key frame, in key-frame order; static ARAP or SR-ARAP for handle
    /// key frames, through the cached editors, which this builds or rebuilds
    /// as needed), where each cached editor's edit ended (in the order of
    /// `self.editors`, `None` for those not run), the iterations done and
    /// the seconds spent building editors.
    #[allow(clippy::type_complexity)]
    fn key_frame_targets(
        &mut self,
        mut progress: Option<&mut dyn FnMut(Progress) -> bool>,
        setup: &mut Option<&mut dyn FnMut(SetupProgress) -> bool>,
    ) -> Result<(Vec<Vec<Vec3>>, Vec<Option<Iterate<3>>>, usize, f64)> {
        let conn = self.seq.connectivity();
        let options = &self.options;
        let roi = &self.roi;
        let editor_key =
            |frame: usize, handles: &[(u32, Vec3)], method: KeyFrameMethod| EditorKey {
                frame,
                roi: roi.clone(),
                handles: handles.iter().map(|h| h.0).collect(),
                method,
                anchor_roi_boundary: options.anchor_roi_boundary,
            };
        // How the editors iterate: changing it keeps their factorisations.
        let editor_options = |key: &EditorKey| FrameEditOptions {
            kappa: None,
            tolerance: options.tolerance,
            objective_tolerance: options.objective_tolerance,
            max_iterations: options.max_iterations,
            anchor_roi_boundary: key.anchor_roi_boundary,
            method: key.method,
            anderson: options.anderson,
        };
        // Drop editors that no longer match their key frame, build missing ones.
        let wanted: Vec<EditorKey> = self
            .key_frames
            .iter()
            .filter_map(|kf| match kf {
                KeyFrame::Handles {
                    frame,
                    handles,
                    method,
                } => Some(editor_key(*frame, handles, *method)),
                KeyFrame::Frame { .. } => None,
            })
            .collect();
        self.editors.retain(|c| wanted.contains(&c.key));
        for c in &mut self.editors {
            c.editor.set_iteration(&editor_options(&c.key))?;
        }
        let mut build_seconds = 0.0;
        for key in wanted {
            if self.editors.iter().any(|c| c.key == key) {
                continue;
            }
            let build = Instant::now();
            let frame = key.frame;
            let editor_options = editor_options(&key);
            let mut forward = setup
                .as_deref_mut()
                .map(|cb| factor_reporter(cb, Some(frame)));
            let editor = FrameEditor::with_progress(
                conn,
                self.seq.frame(frame),
                key.roi.as_deref(),
                &key.handles,
                &editor_options,
                forward
                    .as_mut()
                    .map(|f| f as &mut dyn FnMut(FactorProgress) -> bool),
            )
            .map_err(|e| Error::new(e.kind(), format!("key frame {frame}: {}", e.message())))?;
            self.editors.push(CachedEditor {
                key,
                editor,
                last: None,
            });
            build_seconds += build.elapsed().as_secs_f64();
        }
        let mut ends: Vec<Option<Iterate<3>>> = vec![None; self.editors.len()];
        let mut iterations = 0;
        let mut out = Vec::with_capacity(self.key_frames.len());
        for kf in &self.key_frames {
            match kf {
                KeyFrame::Frame { positions, .. } => out.push(positions.clone()),
                KeyFrame::Handles { frame, handles, .. } => {
                    let Some(c) = self.editors.iter().position(|c| c.key.frame == *frame) else {
                        return Err(Error::new(ErrorKind::Internal, "key-frame editor missing"));
                    };
                    let cached = &self.editors[c];
                    let targets: Vec<Vec3> = handles.iter().map(|h| h.1).collect();
                    let start = cached.last.as_ref().filter(|_| options.warm_start);
                    let (positions, end, st) = cached
                        .editor
                        .deform_from(&targets, start, reborrow(&mut progress))
                        .map_err(|e| {
                            Error::new(e.kind(), format!("key frame {frame}: {}", e.message()))
                        })?;
                    iterations += st.iterations;
                    ends[c] = Some(end);
                    out.push(positions);
                }
            }
        }
        Ok((out, ends, iterations, build_seconds))
    }

    /// The 4D target of every anchored unknown.
    fn anchor_targets(&self, system: &System, key_targets: &[Vec<Vec3>]) -> Vec<[f64; 4]> {
        let nr = system.region.len();
        let (k0, _) = system.key.window;
        let root_beta = self.options.beta.sqrt();
        system
            .prepared
            .anchors()
            .iter()
            .zip(&system.anchor_source)
            .map(|(&u, src)| {
                let u = u as usize;
                match src {
                    None => system.rest[u],
                    Some(j) => {
                        let k = k0 + u / nr;
                        let p = key_targets[*j][system.region.vertices[u % nr] as usize];
                        [root_beta * self.seq.times()[k], p[0], p[1], p[2]]
                    }
                }
            })
            .collect()
    }
}

/// Writes the spatial part of `x` into `positions` (rest elsewhere);
/// returns the largest time drift in frame-time units.
fn store_result(
    seq: &MeshSequence,
    beta: f64,
    system: &System,
    x: &[[f64; 4]],
    positions: &mut [Vec3],
) -> f64 {
    let v = seq.n_vertices();
    let nr = system.region.len();
    let (k0, _) = system.key.window;
    positions.copy_from_slice(seq.positions());
    let mut drift = 0.0f64;
    for (u, (xu, ru)) in x.iter().zip(&system.rest).enumerate() {
        let (k, i) = (k0 + u / nr, system.region.vertices[u % nr] as usize);
        positions[k * v + i] = [xu[1], xu[2], xu[3]];
        drift = drift.max((xu[0] - ru[0]).abs());
    }
    drift / beta.sqrt()
}

/// Anchored unknowns (increasing) and, per anchor, its key frame (index
/// into the sorted key frames) or `None` for rest: a key frame anchors all
/// its ROI vertices; otherwise the window ends (option) anchor theirs and the
/// ROI boundary (option) its own, in every frame.
fn anchors(
    region: &Region,
    key: &SystemKey,
    options: &ArapOptions,
) -> (Vec<u32>, Vec<Option<usize>>) {
    let (k0, k1) = key.window;
    let nr = region.len();
    let mut anchors = Vec::new();
    let mut source = Vec::new();
    for k in k0..=k1 {
        let key_index = key.key_frames.iter().position(|&f| f == k);
        let whole = key_index.is_some() || (options.anchor_window_ends && (k == k0 || k == k1));
        for r in 0..nr {
            if whole || (options.anchor_roi_boundary && region.boundary[r]) {
                anchors.push(((k - k0) * nr + r) as u32);
                source.push(key_index);
            }
        }
    }
    (anchors, source)
}

/// A shorter-lived reborrow of a progress callback, to pass it to a stage
/// and keep it for the next.
fn reborrow<'a>(
    progress: &'a mut Option<&mut dyn FnMut(Progress) -> bool>,
) -> Option<&'a mut dyn FnMut(Progress) -> bool> {
    match progress {
        Some(cb) => Some(&mut **cb),
        None => None,
    }
}

/// Mean over ROI x window of the diagonal of the whole sequence's `-W+`.
fn mean_diagonal(
    seq: &MeshSequence,
    weights: &ArapWeights,
    region: &Region,
    (k0, k1): (usize, usize),
) -> f64 {
    let conn = seq.connectivity();
    let n_frames = seq.n_frames();
    let mut total = 0.0;
    let mut diag = vec![0.0; conn.n_vertices()];
    for k in k0..=k1 {
        diag.iter_mut().for_each(|d| *d = 0.0);
        for (&[i, j], &w) in conn.edges().iter().zip(weights.spatial(k)) {
            diag[i as usize] += w;
            diag[j as usize] += w;
        }
        let radius = weights.radius();
        for &i in &region.vertices {
            let i = i as usize;
            let before: f64 = (1..=radius.min(k))
                .map(|d| weights.temporal_at(d, k - d)[i])
                .sum();
            let after: f64 = (1..=radius.min(n_frames - 1 - k))
                .map(|d| weights.temporal_at(d, k)[i])
                .sum();
            total += diag[i] + before + after;
        }
    }
    total / (region.len() * (k1 - k0 + 1)) as f64
}

/// The window operator's assembly progress as set-up progress.
fn assembly_reporter<'a, 'b: 'a>(
    cb: &'a mut (dyn FnMut(SetupProgress) -> bool + 'b),
) -> impl FnMut(LaplacianProgress) -> bool + 'a {
    move |p: LaplacianProgress| {
        cb(SetupProgress {
            stage: match p.stage {
                LaplacianStage::Measures => SetupStage::Measures,
                LaplacianStage::Matrices => SetupStage::Matrices,
            },
            key_frame: None,
            done: p.done,
            total: p.total,
        })
    }
}

/// A factorisation's progress as set-up progress for `key_frame`.
fn factor_reporter<'a>(
    cb: &'a mut dyn FnMut(SetupProgress) -> bool,
    key_frame: Option<usize>,
) -> impl FnMut(FactorProgress) -> bool + 'a {
    move |p: FactorProgress| {
        cb(SetupProgress {
            stage: match p.stage {
                FactorStage::Analysis => SetupStage::Analysis,
                FactorStage::Numeric => SetupStage::Numeric,
            },
            key_frame,
            done: p.done,
            total: p.total,
        })
    }
}

/// An operator with `beta` and `weighting` gives the weights `options` ask for.
fn check_operator(beta: f64, weighting: Weighting, options: &ArapOptions) -> Result<()> {
    if beta != options.beta {
        return Err(Error::invalid_argument(format!(
            "the operator was built with beta = {beta}, the options ask for beta = {}",
            options.beta
        )));
    }
    if weighting != options.weighting {
        return Err(Error::invalid_argument(format!(
            "the operator was built with weighting {weighting:?}, the options ask for {:?}",
            options.weighting
        )));
    }
    Ok(())
}

/// `options` with beta resolved for `seq` (`beta_relative` kept).
fn resolved(seq: &MeshSequence, options: ArapOptions) -> Result<ArapOptions> {
    Ok(ArapOptions {
        beta: resolve_beta(seq, options.beta, options.beta_relative)?,
        ..options
    })
}

/// Handles of a key frame: at least one, each vertex `< V` with a finite
/// target, no vertex twice.
fn check_handles(frame: usize, handles: &[(u32, [f64; 3])], n_vertices: usize) -> Result<()> {
    if handles.is_empty() {
        return Err(Error::invalid_argument(format!(
            "key frame {frame}: no handles (at least one is needed)"
        )));
    }
    for (h, &(v, p)) in handles.iter().enumerate() {
        if v as usize >= n_vertices {
            return Err(Error::invalid_argument(format!(
                "key frame {frame}: handle {h} is vertex {v}, out of range (V = {n_vertices})"
            )));
        }
        if let Some(c) = p.iter().position(|c| !c.is_finite()) {
            return Err(Error::invalid_argument(format!(
                "key frame {frame}: the target of handle {h} (vertex {v}) is {p:?}: \
                 coordinate {c} is not finite"
            )));
        }
    }
    let mut order: Vec<usize> = (0..handles.len()).collect();
    order.sort_by_key(|&h| handles[h].0);
    if let Some(w) = order
        .windows(2)
        .find(|w| handles[w[0]].0 == handles[w[1]].0)
    {
        let (a, b) = (w[0].min(w[1]), w[0].max(w[1]));
        let same = if handles[a].1 == handles[b].1 {
            "the same target"
        } else {
            "different targets"
        };
        return Err(Error::invalid_argument(format!(
            "key frame {frame}: vertex {} is given twice (handles {a} and {b}, {same}); \
             handles must be distinct",
            handles[a].0
        )));
    }
    Ok(())
}

fn check_options(options: &ArapOptions) -> Result<()> {
    options.weighting.validate()?;
    if !(options.beta.is_finite() && options.beta > 0.0) {
        return Err(Error::invalid_argument(format!(
            "beta must be finite and > 0, got {}",
            options.beta
        )));
    }
    if let Some(k) = options.kappa
        && !(k.is_finite() && k > 0.0)
    {
        return Err(Error::invalid_argument(format!(
            "kappa must be finite and > 0, got {k}"
        )));
    }
    if let Some(t) = options.tolerance {
        check_tolerance(t)?;
    }
    if let Some(t) = options.objective_tolerance {
        check_tolerance(t)
            .map_err(|e| Error::invalid_argument(format!("objective {}", e.message())))?;
    }
    check_anderson(options.anderson)
}
