//! `meshseq_arap`: a space-time ARAP editing session (SPEC §6).

use std::ffi::c_void;

use crate::boundary::{Handle, Opaque, call, call_on, call_on_mut, null};
use crate::error::{Error, Result, checked_mul};
use crate::key_frame::meshseq_key_frame_options;
use crate::laplacian::{MESHSEQ_WEIGHTING_DEC, meshseq_laplacian, weighting};
use crate::raw;
use crate::sequence::meshseq_sequence;
use crate::status::*;
use crate::user_data::UserData;
use meshseq::geometry::Vec3;
use meshseq::{
    ArapOptions, ArapSession, ArapStats, DEFAULT_MAX_ITERATIONS, KeyFrame, KeyFrameMethod,
    Progress, SetupProgress, SetupStage, StopReason, TimeMode,
};

/// The time coordinate is solved with the others, then discarded (default, the paper's).
pub const MESHSEQ_TIME_FREE: u32 = 0;
/// The time coordinate is held at its rest value; three columns are solved.
pub const MESHSEQ_TIME_FIXED: u32 = 1;

/// meshseq_arap_stats.stopped_by: the iteration limit ended the run (not converged).
pub const MESHSEQ_STOP_ITERATION_LIMIT: u32 = 0;
/// meshseq_arap_stats.stopped_by: no coordinate changed by more than the tolerance.
pub const MESHSEQ_STOP_COORDINATES: u32 = 1;
/// meshseq_arap_stats.stopped_by: the relative decrease of the penalised objective fell below
/// the objective tolerance.
pub const MESHSEQ_STOP_OBJECTIVE: u32 = 2;

/// Options of an editing session. Initialise with meshseq_arap_options_default(). Calls copy
/// it (the caller keeps ownership); an enum or 0/1 field outside its values is
/// MESHSEQ_ERR_INVALID_ARGUMENT, naming the field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_arap_options {
    /// `sizeof(meshseq_arap_options)`, set by meshseq_arap_options_default().
    pub struct_size: usize,
    /// Time scale of the metric diag(beta, 1, 1, 1), in (length unit / time unit)^2 (a point's
    /// time coordinate is sqrt(beta) t); finite and > 0 (default 1).
    pub beta: f64,
    /// Soft-constraint weight, finite and >= 0; 0 (default): 1e5 times the mean diagonal of -W+
    /// over the solved unknowns.
    pub kappa: f64,
    /// Stop when no coordinate changes by more than this between iterations (same unit as the
    /// positions), finite and >= 0; 0 (default): 1e-3 times the rest bounding-box diagonal.
    /// This bounds the last step, not the distance from the converged solution, which is larger
    /// when the iteration converges slowly (27-113 tolerances on the drag edits of
    /// docs/BENCHMARKS.md at the default): lower it when accuracy matters more than speed.
    pub tolerance: f64,
    /// Iteration limit after the initial guess (default 50); reaching it is not an error.
    pub max_iterations: u32,
    /// 1 (default): anchor ROI vertices next to a vertex outside the ROI, in every window frame;
    /// 0: do not.
    pub anchor_roi_boundary: u32,
    /// 1 (default): anchor all ROI vertices of the window's first and last frames; 0 lets an
    /// edit propagate through the whole window.
    pub anchor_window_ends: u32,
    /// MESHSEQ_TIME_FREE (default) or MESHSEQ_TIME_FIXED.
    pub time_mode: u32,
    /// Weights of the space-time graph: MESHSEQ_WEIGHTING_DEC (default, the clamped DEC
    /// weights), MESHSEQ_WEIGHTING_UNIFORM or MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME. beta does
    /// not enter the uniform weights (it still scales the time coordinate of the points).
    pub weighting: u32,
    /// Width of the Gaussian temporal weights in frames, finite and > 0 (default 1); used by
    /// MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME only.
    pub gaussian_sigma: f64,
    /// Temporal band radius r >= 1 in frames (default 2; the effective radius is min(r, K-1));
    /// used by MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME only.
    pub gaussian_radius: u32,
    /// Also stop when the penalised objective decreased over an iteration by less than this
    /// fraction of its value (dimensionless): 0 (default): 1e-5; > 0 and finite: that value; < 0:
    /// this rule off (only `tolerance` stops).
    pub objective_tolerance: f64,
    /// 1 (default): each deform starts from where the previous one on the same system (ROI,
    /// window, key-frame set, anchors; per key frame, the same handle vertices) ended; 0: every
    /// deform starts from the rest positions with all rotations the identity.
    pub warm_start: u32,
    /// Dimensionless beta: 0 (default) uses `beta`; a finite value r > 0 sets
    /// beta = r * (mean edge length / mean frame interval)^2 of the rest sequence (`beta` is then
    /// ignored; needs K >= 2; the value used is in meshseq_arap_stats.beta).
    pub beta_relative: f64,
    /// Anderson acceleration of the local/global iteration (space-time and key-frame stages):
    /// the history length m, 0 = off (the plain iteration), at most MESHSEQ_MAX_ANDERSON_HISTORY;
    /// default 5. An accelerated step is kept only when it lowers the penalised objective.
    pub anderson_history: u32,
}

/// Largest accepted meshseq_arap_options.anderson_history.
pub const MESHSEQ_MAX_ANDERSON_HISTORY: u32 = meshseq::MAX_ANDERSON_HISTORY as u32;

crate::versioned::versioned!(meshseq_arap_options {
    struct_size,
    beta,
    kappa,
    tolerance,
    max_iterations,
    anchor_roi_boundary,
    anchor_window_ends,
    time_mode,
    weighting,
    gaussian_sigma,
    gaussian_radius,
    objective_tolerance,
    warm_start,
    beta_relative,
    anderson_history
});

impl Default for meshseq_arap_options {
    fn default() -> Self {
        meshseq_arap_options {
            struct_size: std::mem::size_of::<Self>(),
            beta: 1.0,
            kappa: 0.0,
            tolerance: 0.0,
            max_iterations: DEFAULT_MAX_ITERATIONS as u32,
            anchor_roi_boundary: 1,
            anchor_window_ends: 1,
            time_mode: MESHSEQ_TIME_FREE,
            weighting: MESHSEQ_WEIGHTING_DEC,
            gaussian_sigma: meshseq::DEFAULT_GAUSSIAN_SIGMA,
            gaussian_radius: meshseq::DEFAULT_GAUSSIAN_RADIUS as u32,
            objective_tolerance: 0.0,
            warm_start: 1,
            beta_relative: 0.0,
            anderson_history: meshseq::DEFAULT_ANDERSON_HISTORY as u32,
        }
    }
}

fn flag(name: &str, v: u32) -> Result<bool> {
    match v {
        0 => Ok(false),
        1 => Ok(true),
        other => Err(Error::invalid_argument(format!(
            "options.{name} is {other}; expected 0 or 1"
        ))),
    }
}

fn positive_or_default(name: &str, v: f64) -> Result<Option<f64>> {
    if v == 0.0 {
        Ok(None)
    } else if v.is_finite() && v > 0.0 {
        Ok(Some(v))
    } else {
        Err(Error::invalid_argument(format!(
            "options.{name} is {v}; expected 0 (default) or a finite value > 0"
        )))
    }
}

impl meshseq_arap_options {
    fn to_rust(self) -> Result<ArapOptions> {
        let time = match self.time_mode {
            MESHSEQ_TIME_FREE => TimeMode::Free,
            MESHSEQ_TIME_FIXED => TimeMode::Fixed,
            other => {
                return Err(Error::invalid_argument(format!(
                    "options.time_mode is {other}, not one of MESHSEQ_TIME_*"
                )));
            }
        };
        Ok(ArapOptions {
            beta: self.beta,
            beta_relative: crate::laplacian::relative_beta(self.beta_relative)?,
            kappa: positive_or_default("kappa", self.kappa)?,
            tolerance: positive_or_default("tolerance", self.tolerance)?,
            max_iterations: self.max_iterations as usize,
            anchor_roi_boundary: flag("anchor_roi_boundary", self.anchor_roi_boundary)?,
            anchor_window_ends: flag("anchor_window_ends", self.anchor_window_ends)?,
            time,
            weighting: weighting(self.weighting, self.gaussian_sigma, self.gaussian_radius)?,
            objective_tolerance: match self.objective_tolerance {
                t if t < 0.0 && t.is_finite() => Some(0.0),
                t => positive_or_default("objective_tolerance", t)?,
            },
            warm_start: flag("warm_start", self.warm_start)?,
            anderson: self.anderson_history as usize,
        })
    }
}

/// Passed to the progress callback after the initial guess and after every iteration; the
/// pointer is valid during the callback only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_arap_progress {
    /// Iterations done after the initial guess (0: the initial guess).
    pub iteration: usize,
    /// ARAP energy E of the current result.
    pub energy: f64,
    /// Penalised objective (E plus the soft-constraint penalty; never increases).
    pub objective: f64,
    /// Largest change of a spatial coordinate in the last global step (same unit as the
    /// positions).
    pub max_change: f64,
}

/// Progress callback: return 0 to go on, any other value to cancel (the call
/// then returns MESHSEQ_ERR_CANCELLED and the session keeps its previous
/// result). It is called sequentially while meshseq_arap_deform() runs, from
/// one of the library's worker threads, and must not unwind (no C++ throw).
pub type meshseq_progress_fn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, progress: *const meshseq_arap_progress) -> i32,
>;

/// meshseq_arap_setup_progress.stage: the time integrals of the window's operator, counted in
/// frame intervals.
pub const MESHSEQ_SETUP_MEASURES: u32 = 0;
/// meshseq_arap_setup_progress.stage: the window operator's matrices (`total` = 1).
pub const MESHSEQ_SETUP_MATRICES: u32 = 1;
/// meshseq_arap_setup_progress.stage: a factorisation's ordering and symbolic analysis
/// (`total` = 2).
pub const MESHSEQ_SETUP_ANALYSIS: u32 = 2;
/// meshseq_arap_setup_progress.stage: a factorisation's numeric stage (supernodes, or 1).
pub const MESHSEQ_SETUP_NUMERIC: u32 = 3;
/// meshseq_arap_setup_progress.key_frame for the window's operator and space-time system.
pub const MESHSEQ_NO_KEY_FRAME: usize = usize::MAX;

/// Passed to the set-up callback of meshseq_arap_deform_with_setup(); the pointer is valid
/// during the callback only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_arap_setup_progress {
    /// MESHSEQ_SETUP_MEASURES, MESHSEQ_SETUP_MATRICES, MESHSEQ_SETUP_ANALYSIS or
    /// MESHSEQ_SETUP_NUMERIC.
    pub stage: u32,
    /// The handle key frame whose static system is factorised, or MESHSEQ_NO_KEY_FRAME for the
    /// window's operator and the space-time system.
    pub key_frame: usize,
    /// Units of the stage done (0 at its first report).
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// Set-up callback: return 0 to go on, any other value to cancel (the call then returns
/// MESHSEQ_ERR_CANCELLED naming the stage, and the session keeps its previous result). Called
/// sequentially, on the calling thread or one of the library's worker threads; it must not
/// unwind (no C++ throw).
pub type meshseq_setup_progress_fn = Option<
    unsafe extern "C" fn(
        user_data: *mut c_void,
        progress: *const meshseq_arap_setup_progress,
    ) -> i32,
>;

/// What meshseq_arap_deform() or a static deform (meshseq_arap_static_deform_f64()) did.
/// Initialise `struct_size` (e.g. with `sizeof`) before passing it: fields beyond it are not
/// written.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct meshseq_arap_stats {
    /// `sizeof(meshseq_arap_stats)`, set by the caller.
    pub struct_size: usize,
    /// Iterations after the initial guess.
    pub iterations: usize,
    /// 1 when a stopping rule (not the iteration limit) stopped it, else 0.
    pub converged: u32,
    /// Final ARAP energy E.
    pub energy: f64,
    /// Final penalised objective.
    pub objective: f64,
    /// Largest distance of an anchored point from its target (spatial part; same unit as the
    /// positions).
    pub constraint_residual: f64,
    /// Largest drift of a time coordinate, in frame-time units (free time mode; 0 in fixed
    /// time mode and for static edits).
    pub max_time_drift: f64,
    /// The soft-constraint weight used.
    pub kappa: f64,
    /// Wall-clock seconds assembling the window's weights (when needed), building and
    /// factorising the system (0 when reused).
    pub factor_seconds: f64,
    /// Wall-clock seconds in local steps.
    pub local_seconds: f64,
    /// Wall-clock seconds in global steps.
    pub global_seconds: f64,
    /// Wall-clock seconds in static key-frame edits (0 for static edits).
    pub key_frame_seconds: f64,
    /// Which rule ended the (space-time) iteration: MESHSEQ_STOP_ITERATION_LIMIT,
    /// MESHSEQ_STOP_COORDINATES or MESHSEQ_STOP_OBJECTIVE.
    pub stopped_by: u32,
    /// Local/global iterations of the static key-frame edits, summed (0 for static edits).
    pub key_frame_iterations: usize,
    /// The beta used, resolved from beta_relative when that was set (0 for static edits).
    pub beta: f64,
    /// Anderson-accelerated steps kept (they lowered the objective) in the space-time stage.
    pub anderson_accepted: usize,
    /// Anderson-accelerated steps refused (the plain step was taken instead) in the space-time
    /// stage.
    pub anderson_rejected: usize,
}

crate::versioned::versioned!(meshseq_arap_stats {
    struct_size,
    iterations,
    converged,
    energy,
    objective,
    constraint_residual,
    max_time_drift,
    kappa,
    factor_seconds,
    local_seconds,
    global_seconds,
    key_frame_seconds,
    stopped_by,
    key_frame_iterations,
    beta,
    anderson_accepted,
    anderson_rejected
});

/// The session and the history of its last deformation.
pub(crate) struct ArapState {
    session: ArapSession,
    last: Option<ArapStats>,
}

/// A space-time ARAP editing session (opaque). One thread at a time; different
/// sessions may run concurrently.
pub struct meshseq_arap {
    inner: Handle<ArapState>,
}

impl Opaque for meshseq_arap {
    type Inner = ArapState;
    const NAME: &'static str = "arap session";
    fn handle(&self) -> &Handle<ArapState> {
        &self.inner
    }
}

fn boxed(session: ArapSession) -> *mut meshseq_arap {
    Box::into_raw(Box::new(meshseq_arap {
        inner: Handle::new(ArapState {
            session,
            last: None,
        }),
    }))
}

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_options_default(opts: *mut meshseq_arap_options) -> meshseq_status {
    call("meshseq_arap_options_default", || {
        raw::write(opts, meshseq_arap_options::default(), "opts")
    })
}

/// Starts a session on a sequence; it builds its own Laplacian (cotangent
/// dual, default quadrature, `opts->beta` and `opts->weighting`) at the first
/// meshseq_arap_deform(), for the frames the window touches only (k0-1..k1+1
/// where they exist; k0-r..k1+r for the Gaussian weighting of radius r), and
/// again when a later window reaches beyond them: the cost and memory of an
/// edit follow the window, not the length of the sequence, and the weights
/// are the whole sequence operator's, bit for bit. ROI: all vertices;
/// window: all frames; no key frames.
///
/// @param sequence The rest sequence (borrowed for the call, not changed; the session keeps what it
///                 needs, so the sequence may be freed first). Must not be NULL.
/// @param opts     Options (copied into the session), or NULL for the defaults.
/// @param out      Out: the session, owned by the caller (release with meshseq_arap_free()). Must
///                 not be NULL; written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (an option or struct_size, named),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY, MESHSEQ_ERR_POISONED (the
///         sequence) or MESHSEQ_ERR_INTERNAL. The operator's own errors come from the deform that
///         assembles it.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_new(
    sequence: *const meshseq_sequence,
    opts: *const meshseq_arap_options,
    out: *mut *mut meshseq_arap,
) -> meshseq_status {
    call_on("meshseq_arap_new", sequence, |seq| {
        if out.is_null() {
            return Err(null("out"));
        }
        let options = raw::options(opts, meshseq_arap_options::default(), "opts")?.to_rust()?;
        let seq = seq.clone();
        let session = crate::threads::install(move || ArapSession::new(seq, options))?;
        raw::write(out, boxed(session), "out")
    })
}

/// Starts a session on an existing Laplacian's sequence and (clamped) weights;
/// `opts->beta` and the weighting of `opts` (weighting, gaussian_sigma, gaussian_radius) must
/// equal the Laplacian's.
///
/// @param laplacian The operator (borrowed for the call, not changed; the session copies its
///                  weights, so the Laplacian may be freed first). Must not be NULL.
/// @param opts      Options (copied into the session), or NULL for the defaults (then the Laplacian
///                  must have beta 1 and MESHSEQ_WEIGHTING_DEC).
/// @param out       Out: the session, owned by the caller (release with meshseq_arap_free()). Must
///                  not be NULL; written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (the betas or the weightings differ, an option
///         or struct_size; named), MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED (the Laplacian)
///         or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_new_with_laplacian(
    laplacian: *const meshseq_laplacian,
    opts: *const meshseq_arap_options,
    out: *mut *mut meshseq_arap,
) -> meshseq_status {
    call_on("meshseq_arap_new_with_laplacian", laplacian, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        let options = raw::options(opts, meshseq_arap_options::default(), "opts")?.to_rust()?;
        let session = ArapSession::with_laplacian(&state.laplacian, options)?;
        raw::write(out, boxed(session), "out")
    })
}

/// Releases a session. NULL is a no-op.
///
/// @param session The session to release (owned by the caller until now), or NULL. It must not be
///                inside a call (e.g. from its own progress callback): such a free is refused,
///                the session stays alive and the last error says MESHSEQ_ERR_BUSY. It is
///                invalid afterwards.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_free(session: *mut meshseq_arap) {
    let _ = call("meshseq_arap_free", || {
        crate::boundary::free_handle("meshseq_arap_free", session)
    });
}

/// Replaces the options (beta and the weighting must stay the ones the session was made with).
/// Takes effect at the next meshseq_arap_deform().
///
/// @param session The session (changed: its options; one thread at a time, not from its own
///                progress callback). Must not be NULL.
/// @param opts    The new options (copied into the session). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (a bad option or struct_size, or beta or the
///         weighting changed; named; nothing changed), MESHSEQ_ERR_NULL_ARGUMENT (`session` or
///         `opts`), MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_set_options(
    session: *mut meshseq_arap,
    opts: *const meshseq_arap_options,
) -> meshseq_status {
    call_on_mut("meshseq_arap_set_options", session, |s| {
        if opts.is_null() {
            return Err(null("opts"));
        }
        let options = raw::options(opts, meshseq_arap_options::default(), "opts")?.to_rust()?;
        Ok(s.session.set_options(options)?)
    })
}

/// Sets the region of interest: the vertices that may move (the others keep
/// their rest positions in every frame).
///
/// @param session    The session (changed: its ROI; one thread at a time, not from its own progress
///                   callback). Must not be NULL.
/// @param vertices   #n_vertices distinct uint32_t vertex indices < V, any order (copied: the
///                   caller may free them on return), or NULL for all vertices.
/// @param n_vertices Their number, >= 1 (ignored when `vertices` is NULL).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (an empty ROI, a repeated or out-of-range
///         vertex, named; nothing changed), MESHSEQ_ERR_NULL_ARGUMENT (`session`),
///         MESHSEQ_ERR_SIZE_OVERFLOW (n_vertices), MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_set_region_of_interest(
    session: *mut meshseq_arap,
    vertices: *const u32,
    n_vertices: usize,
) -> meshseq_status {
    call_on_mut("meshseq_arap_set_region_of_interest", session, |s| {
        let roi = if vertices.is_null() {
            None
        } else {
            Some(raw::slice(vertices, n_vertices, "vertices")?)
        };
        Ok(s.session.set_region_of_interest(roi)?)
    })
}

/// Sets the frame window [k0, k1] that is solved (the other frames keep their
/// rest positions).
///
/// @param session The session (changed: its window; one thread at a time, not from its own progress
///                callback). Must not be NULL.
/// @param k0      First frame of the window.
/// @param k1      Last frame of the window, k0 <= k1 < K.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (k0 > k1 or k1 >= K; nothing changed),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_set_window(
    session: *mut meshseq_arap,
    k0: usize,
    k1: usize,
) -> meshseq_status {
    call_on_mut("meshseq_arap_set_window", session, |s| {
        Ok(s.session.set_window(k0, k1)?)
    })
}

/// Adds (or replaces) the key frame `frame` given as handles: the session
/// runs a static ARAP on that frame moving each handle to its target, then
/// anchors the edited frame.
///
/// @param session   The session (changed: its key frames; one thread at a time, not from its own
///                  progress callback). Must not be NULL.
/// @param frame     Frame index < K (inside the window at deform time).
/// @param vertices  #n_handles distinct uint32_t ROI vertex indices (< V), copied. Must not be
///                  NULL. ROI membership is checked by meshseq_arap_deform().
/// @param targets   #n_handles*3 finite doubles `[handle][xyz]`, the target positions, copied. Must
///                  not be NULL.
/// @param n_handles Number of handles (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame >= K, n_handles = 0, a vertex >= V, a
///         non-finite target or a vertex given twice; the handle named; nothing changed),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_SIZE_OVERFLOW
///         (n_handles), MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_add_key_frame_handles(
    session: *mut meshseq_arap,
    frame: usize,
    vertices: *const u32,
    targets: *const f64,
    n_handles: usize,
) -> meshseq_status {
    call_on_mut("meshseq_arap_add_key_frame_handles", session, |s| {
        handles_key_frame(s, frame, vertices, targets, n_handles, KeyFrameMethod::Arap)
    })
}

/// As meshseq_arap_add_key_frame_handles(), with the static edit chosen by
/// `opts`: ARAP or SR-ARAP (the space-time stage is the same).
///
/// @param session   The session (changed: its key frames; one thread at a time, not from its own
///                  progress callback). Must not be NULL.
/// @param frame     Frame index < K (inside the window at deform time).
/// @param vertices  #n_handles distinct uint32_t ROI vertex indices (< V), copied. Must not be
///                  NULL. ROI membership is checked by meshseq_arap_deform().
/// @param targets   #n_handles*3 finite doubles `[handle][xyz]`, the target positions, copied. Must
///                  not be NULL.
/// @param n_handles Number of handles (>= 1).
/// @param opts      Key-frame options (copied into the session), or NULL for the defaults (ARAP).
/// @return As meshseq_arap_add_key_frame_handles(); MESHSEQ_ERR_INVALID_ARGUMENT also for a bad
///         `opts` (struct_size, method, or a negative or non-finite sr_alpha; named).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_add_key_frame_handles_ex(
    session: *mut meshseq_arap,
    frame: usize,
    vertices: *const u32,
    targets: *const f64,
    n_handles: usize,
    opts: *const meshseq_key_frame_options,
) -> meshseq_status {
    call_on_mut("meshseq_arap_add_key_frame_handles_ex", session, |s| {
        let method = meshseq_key_frame_options::read(opts, "opts")?;
        handles_key_frame(s, frame, vertices, targets, n_handles, method)
    })
}

fn handles_key_frame(
    s: &mut ArapState,
    frame: usize,
    vertices: *const u32,
    targets: *const f64,
    n_handles: usize,
    method: KeyFrameMethod,
) -> Result<()> {
    let v = raw::slice(vertices, n_handles, "vertices")?;
    let t = raw::slice(
        targets,
        checked_mul(n_handles, 3, "3*n_handles")?,
        "targets",
    )?;
    let handles = v
        .iter()
        .zip(t.chunks_exact(3))
        .map(|(&i, p)| (i, [p[0], p[1], p[2]]))
        .collect();
    Ok(s.session.add_key_frame(KeyFrame::Handles {
        frame,
        handles,
        method,
    })?)
}

/// Moves the targets of the handles of an existing handle key frame (same vertices, in the order
/// they were given) without rebuilding its static system: the next meshseq_arap_deform() reuses
/// that key frame's factorisation and, with `warm_start`, starts from the previous result. The
/// fast path of an interactive drag.
///
/// @param session   The session (changed: the key frame's targets; one thread at a time, not from
///                  its own progress callback). Must not be NULL.
/// @param frame     The frame of a key frame given by handles.
/// @param targets   #n_handles*3 finite doubles `[handle][xyz]`, the new targets in the order of
///                  the key frame's handle vertices, copied. Must not be NULL.
/// @param n_handles Number of handles; must equal that key frame's.
/// @return MESHSEQ_OK; MESHSEQ_ERR_INVALID_ARGUMENT (frame has no handle key frame, the count
///         differs, or a target is not finite; named; nothing changed); MESHSEQ_ERR_NULL_ARGUMENT;
///         MESHSEQ_ERR_SIZE_OVERFLOW (n_handles); MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_set_key_frame_targets(
    session: *mut meshseq_arap,
    frame: usize,
    targets: *const f64,
    n_handles: usize,
) -> meshseq_status {
    call_on_mut("meshseq_arap_set_key_frame_targets", session, |s| {
        let t = raw::slice(
            targets,
            checked_mul(n_handles, 3, "3*n_handles")?,
            "targets",
        )?;
        let targets: Vec<Vec3> = t.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        Ok(s.session.set_key_frame_targets(frame, &targets)?)
    })
}

fn whole_frame<T: Copy + Into<f64>>(
    s: &mut ArapState,
    frame: usize,
    positions: *const T,
) -> Result<()> {
    let n = checked_mul(s.session.sequence().n_vertices(), 3, "3*V")?;
    let p = raw::slice(positions, n, "positions")?;
    let positions: Vec<Vec3> = p
        .chunks_exact(3)
        .map(|c| [c[0].into(), c[1].into(), c[2].into()])
        .collect();
    Ok(s.session
        .add_key_frame(KeyFrame::Frame { frame, positions })?)
}

/// Adds (or replaces) the key frame `frame` given as the whole edited frame
/// (from any tool); its ROI vertices are anchored.
///
/// @param session   The session (changed: its key frames; one thread at a time, not from its own
///                  progress callback). Must not be NULL.
/// @param frame     Frame index < K (inside the window at deform time).
/// @param positions #V*3 finite doubles `[vertex][xyz]` (copied: the caller may free them on
///                  return); those of vertices outside the ROI are ignored. Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame >= K or a non-finite position; named;
///         nothing changed), MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or
///         MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_add_key_frame_positions_f64(
    session: *mut meshseq_arap,
    frame: usize,
    positions: *const f64,
) -> meshseq_status {
    call_on_mut("meshseq_arap_add_key_frame_positions_f64", session, |s| {
        whole_frame(s, frame, positions)
    })
}

/// As meshseq_arap_add_key_frame_positions_f64() with #V*3 floats.
///
/// @param session   The session (changed: its key frames; one thread at a time, not from its own
///                  progress callback). Must not be NULL.
/// @param frame     Frame index < K (inside the window at deform time).
/// @param positions #V*3 finite floats `[vertex][xyz]` (copied, widened to double); those of
///                  vertices outside the ROI are ignored. Must not be NULL.
/// @return As meshseq_arap_add_key_frame_positions_f64().
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_add_key_frame_positions_f32(
    session: *mut meshseq_arap,
    frame: usize,
    positions: *const f32,
) -> meshseq_status {
    call_on_mut("meshseq_arap_add_key_frame_positions_f32", session, |s| {
        whole_frame(s, frame, positions)
    })
}

/// Removes every key frame (the result and the history stay until the next deformation or reset).
///
/// @param session The session (changed: its key frames; one thread at a time, not from its own
///                progress callback). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_clear_key_frames(session: *mut meshseq_arap) -> meshseq_status {
    call_on_mut("meshseq_arap_clear_key_frames", session, |s| {
        s.session.clear_key_frames();
        Ok(())
    })
}

/// Restores the result to the rest sequence (ROI, window, key frames stay) and clears the
/// history (meshseq_arap_history() then gives 0 values).
///
/// @param session The session (changed: its result and history; one thread at a time, not from its
///                own progress callback). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_reset(session: *mut meshseq_arap) -> meshseq_status {
    call_on_mut("meshseq_arap_reset", session, |s| {
        s.session.reset();
        s.last = None;
        Ok(())
    })
}

fn stats_out(st: &ArapStats, struct_size: usize) -> meshseq_arap_stats {
    meshseq_arap_stats {
        struct_size,
        iterations: st.iterations,
        converged: st.converged as u32,
        energy: st.energy.last().copied().unwrap_or(0.0),
        objective: st.objective.last().copied().unwrap_or(0.0),
        constraint_residual: st.constraint_residual,
        max_time_drift: st.max_time_drift,
        kappa: st.kappa,
        factor_seconds: st.factor_seconds,
        local_seconds: st.local_seconds,
        global_seconds: st.global_seconds,
        key_frame_seconds: st.key_frame_seconds,
        stopped_by: match st.stopped_by {
            StopReason::IterationLimit => MESHSEQ_STOP_ITERATION_LIMIT,
            StopReason::Coordinates => MESHSEQ_STOP_COORDINATES,
            StopReason::Objective => MESHSEQ_STOP_OBJECTIVE,
        },
        key_frame_iterations: st.key_frame_iterations,
        beta: st.beta,
        anderson_accepted: st.anderson_accepted,
        anderson_rejected: st.anderson_rejected,
    }
}

/// Runs the edit: static key-frame edits, (re)factorisation when the ROI,
/// window, key frames or anchors changed (after assembling the operator of
/// the frames the window touches, for a session from meshseq_arap_new(), when
/// the weights held do not cover them), then local/global iterations until
/// the tolerance or the iteration limit (reaching the limit is not an error:
/// `stats->converged` is then 0). At least one key frame is needed. The set-up
/// (assembly, factorisations) is reported only by meshseq_arap_deform_with_setup().
///
/// @param session   The session (changed: its result, history and cached factorisation; one thread
///                  at a time). Must not be NULL. On failure its result and history are unchanged.
/// @param progress  Called after the initial guess (iteration 0) and after every iteration of
///                  every stage: each static key-frame edit given by handles (in frame order, each
///                  counting from 0), then the space-time iteration (from 0 again); or NULL.
///                  Called sequentially, on the calling thread or on one of the library's
///                  worker threads; it must not unwind. Calls it makes on this session return
///                  MESHSEQ_ERR_BUSY (nothing changed); other handles may be used.
/// @param user_data Passed to `progress` as is; never dereferenced by the library. May be NULL.
/// @param stats     Out (may be NULL): what the run did; its struct_size must be set by the caller
///                  (fields beyond it are not written). Written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_CANCELLED (the callback asked; the previous result is kept);
///         MESHSEQ_ERR_UNANCHORED (nothing anchors part of the region);
///         MESHSEQ_ERR_INVALID_ARGUMENT (no key frame, a key frame outside the window, a handle
///         outside the ROI, a bad stats->struct_size; named); MESHSEQ_ERR_NON_FINITE_RESULT (the
///         energy, residual or a position overflowed; nothing changed);
///         MESHSEQ_ERR_NOT_POSITIVE_DEFINITE
///         (factorisation); an error of meshseq_laplacian_new() on the frames the window touches
///         (ZERO_AREA_TRIANGLE, COLLAPSING_TRIANGLE, QUADRATURE_NOT_CONVERGED, SIZE_OVERFLOW;
///         frames named by their index in the sequence); MESHSEQ_ERR_OUT_OF_MEMORY;
///         MESHSEQ_ERR_NULL_ARGUMENT;
///         MESHSEQ_ERR_POISONED; MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_deform(
    session: *mut meshseq_arap,
    progress: meshseq_progress_fn,
    user_data: *mut c_void,
    stats: *mut meshseq_arap_stats,
) -> meshseq_status {
    deform(
        "meshseq_arap_deform",
        session,
        progress,
        None,
        user_data,
        stats,
    )
}

/// meshseq_arap_deform(), also reporting its set-up to `setup_progress`: the assembly of the
/// window's operator (MESHSEQ_SETUP_MEASURES per frame interval, then MESHSEQ_SETUP_MATRICES),
/// the factorisation of the space-time system (MESHSEQ_SETUP_ANALYSIS, MESHSEQ_SETUP_NUMERIC;
/// key_frame = MESHSEQ_NO_KEY_FRAME), then of each handle key frame's static system that cannot
/// be reused (key_frame = its frame); each stage first with done = 0. Only work this call does is
/// reported: nothing when everything is reused. The result is the same with or without it.
///
/// @param session        The session (changed: its result, history, cached weights and
///                       factorisations; one thread at a time). Must not be NULL. On failure its
///                       result and history are unchanged.
/// @param progress       The iteration callback of meshseq_arap_deform() (borrowed for the call),
///                       or NULL.
/// @param setup_progress Called as described above, sequentially, on the calling thread or one of
///                       the library's worker threads; return non-zero to cancel (the call returns
///                       MESHSEQ_ERR_CANCELLED naming the stage; the result is kept and the next
///                       deform redoes the cancelled set-up). Calls it makes on this session return
///                       MESHSEQ_ERR_BUSY. Must not unwind. May be NULL.
/// @param user_data      Passed to both callbacks as is; never dereferenced by the library. May
///                       be NULL.
/// @param stats          Out (may be NULL): one meshseq_arap_stats owned by the caller, its
///                       struct_size set by the caller (fields beyond it are not written); written
///                       only on success.
/// @return The statuses of meshseq_arap_deform(); MESHSEQ_ERR_CANCELLED also when
///         `setup_progress` asks.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_deform_with_setup(
    session: *mut meshseq_arap,
    progress: meshseq_progress_fn,
    setup_progress: meshseq_setup_progress_fn,
    user_data: *mut c_void,
    stats: *mut meshseq_arap_stats,
) -> meshseq_status {
    deform(
        "meshseq_arap_deform_with_setup",
        session,
        progress,
        setup_progress,
        user_data,
        stats,
    )
}

fn deform(
    name: &'static str,
    session: *mut meshseq_arap,
    progress: meshseq_progress_fn,
    setup_progress: meshseq_setup_progress_fn,
    user_data: *mut c_void,
    stats: *mut meshseq_arap_stats,
) -> meshseq_status {
    call_on_mut(name, session, |s| {
        let struct_size = raw::output_size(stats, "stats")?;
        if s.session.key_frames().is_empty() {
            return Err(Error::invalid_argument(
                "no key frame: add one (handles or a whole frame) before deforming",
            ));
        }
        let user = UserData(user_data);
        let mut forward = move |p: Progress| -> bool {
            let Some(f) = progress else { return true };
            let c = meshseq_arap_progress {
                iteration: p.iteration,
                energy: p.energy,
                objective: p.objective,
                max_change: p.max_change,
            };
            // SAFETY: the caller's callback, called with its own user_data and a
            // pointer to a live struct, as documented.
            unsafe { f(user.get(), &c) == 0 }
        };
        let mut forward_setup = move |p: SetupProgress| -> bool {
            let Some(f) = setup_progress else { return true };
            let c = meshseq_arap_setup_progress {
                stage: match p.stage {
                    SetupStage::Measures => MESHSEQ_SETUP_MEASURES,
                    SetupStage::Matrices => MESHSEQ_SETUP_MATRICES,
                    SetupStage::Analysis => MESHSEQ_SETUP_ANALYSIS,
                    SetupStage::Numeric => MESHSEQ_SETUP_NUMERIC,
                },
                key_frame: p.key_frame.unwrap_or(MESHSEQ_NO_KEY_FRAME),
                done: p.done,
                total: p.total,
            };
            // SAFETY: the caller's callback, called with its own user_data and a
            // pointer to a live struct, as documented.
            unsafe { f(user.get(), &c) == 0 }
        };
        let session = &mut s.session;
        let result = crate::threads::install(move || {
            let cb: Option<&mut dyn FnMut(Progress) -> bool> = Some(&mut forward);
            let setup: Option<&mut dyn FnMut(SetupProgress) -> bool> = match setup_progress {
                Some(_) => Some(&mut forward_setup),
                None => None,
            };
            session.deform_with_setup(cb, setup)
        })?;
        let out = stats_out(&result, struct_size);
        s.last = Some(result);
        raw::write_versioned(stats, &out, struct_size);
        Ok(())
    })
}

/// Copies the energy and penalised objective after each global step of the
/// last deformation (iterations + 1 values each: the initial guess first).
///
/// @param session   The session (borrowed for the call; not changed). Must not be NULL.
/// @param energy    Out (may be NULL: skipped): `capacity` doubles; receives the `count` energies.
/// @param objective Out (may be NULL: skipped): `capacity` doubles; receives the `count`
///                  objectives.
/// @param capacity  Number of doubles each non-NULL buffer holds (>= count).
/// @param count     Out (may be NULL): the number of values (0 before the first deformation and
///                  after meshseq_arap_reset()); written also on MESHSEQ_ERR_BUFFER_TOO_SMALL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL (nothing written but `count`),
///         MESHSEQ_ERR_NULL_ARGUMENT (`session`), MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_history(
    session: *const meshseq_arap,
    energy: *mut f64,
    objective: *mut f64,
    capacity: usize,
    count: *mut usize,
) -> meshseq_status {
    call_on("meshseq_arap_history", session, |s| {
        let (e, o) = s
            .last
            .as_ref()
            .map_or((&[][..], &[][..]), |st| (&st.energy[..], &st.objective[..]));
        raw::write_optional(count, e.len());
        if !energy.is_null() {
            raw::copy_out(e, energy, capacity, "energy")?;
        }
        if !objective.is_null() {
            raw::copy_out(o, objective, capacity, "objective")?;
        }
        Ok(())
    })
}

/// Copies the current result: #K*V*3 doubles, frame-major (the rest sequence
/// before the first deformation and outside ROI x window).
///
/// @param session  The session (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #K*V*3 doubles, frame-major `[frame][vertex][xyz]`. Must not be
///                 NULL.
/// @param capacity Number of doubles `out` holds (>= K*V*3).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED, MESHSEQ_ERR_BUSY or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_positions_f64(
    session: *const meshseq_arap,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_arap_positions_f64", session, |s| {
        raw::copy_out(s.session.positions().as_flattened(), out, capacity, "out")
    })
}

/// As meshseq_arap_positions_f64() with #K*V*3 floats (rounded).
///
/// @param session  The session (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #K*V*3 floats, frame-major `[frame][vertex][xyz]`. Must not be
///                 NULL.
/// @param capacity Number of floats `out` holds (>= K*V*3).
/// @return As meshseq_arap_positions_f64().
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_positions_f32(
    session: *const meshseq_arap,
    out: *mut f32,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_arap_positions_f32", session, |s| {
        raw::copy_out_f32(s.session.positions().as_flattened(), out, capacity, "out")
    })
}

/// Static ARAP on one frame of a sequence (Sorkine–Alexa 2007, clamped
/// cotangent weights of that frame): the handles move to their targets, the
/// vertices outside the ROI stay, the rest follows as rigidly as possible.
/// This is the edit a handle key frame gets inside a session.
///
/// @param sequence  The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param frame     Frame index < K whose positions are the rest shape.
/// @param roi       #n_roi distinct uint32_t vertex indices < V (any order), read during the call
///                  only; or NULL for all vertices.
/// @param n_roi     Size of `roi`, >= 1 (ignored when `roi` is NULL).
/// @param handles   #n_handles distinct uint32_t ROI vertex indices, read during the call only.
///                  Must not be NULL.
/// @param targets   #n_handles*3 finite doubles `[handle][xyz]`, their target positions, read
///                  during the call only. Must not be NULL.
/// @param n_handles Number of handles (>= 1).
/// @param opts      Options (read during the call only), or NULL: only kappa, tolerance,
///                  max_iterations and anchor_roi_boundary are used (beta, time_mode and the
///                  weighting do not apply to one frame); every field but beta is still checked.
/// @param out       Out: #V*3 doubles `[vertex][xyz]`, the edited frame (vertices outside the ROI
///                  at their rest positions). Must not be NULL; written only on success.
/// @param capacity  Number of doubles `out` holds (>= 3*V).
/// @param stats     Out (may be NULL; struct_size set by the caller, fields beyond it not written):
///                  what the run did. Written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame >= K, a bad `opts` or stats struct_size,
///         an empty, repeated or out-of-range ROI vertex, a handle outside the ROI or repeated, a
///         non-finite target, n_handles = 0; named), MESHSEQ_ERR_NON_FINITE_RESULT (the energy,
///         residual or a position overflowed), MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_UNANCHORED,
///         MESHSEQ_ERR_NOT_POSITIVE_DEFINITE, MESHSEQ_ERR_SIZE_OVERFLOW, MESHSEQ_ERR_OUT_OF_MEMORY,
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED (the sequence) or MESHSEQ_ERR_INTERNAL;
///         on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_static_deform_f64(
    sequence: *const meshseq_sequence,
    frame: usize,
    roi: *const u32,
    n_roi: usize,
    handles: *const u32,
    targets: *const f64,
    n_handles: usize,
    opts: *const meshseq_arap_options,
    out: *mut f64,
    capacity: usize,
    stats: *mut meshseq_arap_stats,
) -> meshseq_status {
    call_on("meshseq_arap_static_deform_f64", sequence, |seq| {
        let edit = StaticEdit {
            frame,
            roi: (roi, n_roi),
            handles: (handles, targets, n_handles),
            opts,
            method: KeyFrameMethod::Arap,
        };
        static_deform(seq, edit, out, capacity, stats)
    })
}

/// As meshseq_arap_static_deform_f64(), with the method chosen by `key_opts`:
/// static ARAP or SR-ARAP. With SR-ARAP the reported energy includes the
/// rotation-smoothness term, and the objective is not guaranteed to decrease.
///
/// @param sequence  The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param frame     Frame index < K whose positions are the rest shape.
/// @param roi       #n_roi distinct uint32_t vertex indices < V (any order), read during the call
///                  only; or NULL for all vertices.
/// @param n_roi     Size of `roi`, >= 1 (ignored when `roi` is NULL).
/// @param handles   #n_handles distinct uint32_t ROI vertex indices, read during the call only.
///                  Must not be NULL.
/// @param targets   #n_handles*3 finite doubles `[handle][xyz]`, their target positions, read
///                  during the call only. Must not be NULL.
/// @param n_handles Number of handles (>= 1).
/// @param opts      Options (read during the call only), or NULL: only kappa, tolerance,
///                  max_iterations and anchor_roi_boundary are used (beta, time_mode and the
///                  weighting do not apply to one frame); every field but beta is still checked.
/// @param key_opts  Key-frame options (read during the call only), or NULL for the defaults (ARAP).
/// @param out       Out: #V*3 doubles `[vertex][xyz]`, the edited frame (vertices outside the ROI
///                  at their rest positions). Must not be NULL; written only on success.
/// @param capacity  Number of doubles `out` holds (>= 3*V).
/// @param stats     Out (may be NULL; struct_size set by the caller, fields beyond it not written):
///                  what the run did. Written only on success.
/// @return As meshseq_arap_static_deform_f64(); MESHSEQ_ERR_INVALID_ARGUMENT also for a bad
///         `key_opts` (struct_size, method, or a negative or non-finite sr_alpha; named).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_arap_static_deform_ex_f64(
    sequence: *const meshseq_sequence,
    frame: usize,
    roi: *const u32,
    n_roi: usize,
    handles: *const u32,
    targets: *const f64,
    n_handles: usize,
    opts: *const meshseq_arap_options,
    key_opts: *const meshseq_key_frame_options,
    out: *mut f64,
    capacity: usize,
    stats: *mut meshseq_arap_stats,
) -> meshseq_status {
    call_on("meshseq_arap_static_deform_ex_f64", sequence, |seq| {
        let edit = StaticEdit {
            frame,
            roi: (roi, n_roi),
            handles: (handles, targets, n_handles),
            opts,
            method: meshseq_key_frame_options::read(key_opts, "key_opts")?,
        };
        static_deform(seq, edit, out, capacity, stats)
    })
}

/// The caller's arguments of a static edit (pointers as given).
struct StaticEdit {
    frame: usize,
    roi: (*const u32, usize),
    handles: (*const u32, *const f64, usize),
    opts: *const meshseq_arap_options,
    method: KeyFrameMethod,
}

fn static_deform(
    seq: &meshseq::MeshSequence,
    edit: StaticEdit,
    out: *mut f64,
    capacity: usize,
    stats: *mut meshseq_arap_stats,
) -> Result<()> {
    let StaticEdit {
        frame,
        roi: (roi, n_roi),
        handles: (handles, targets, n_handles),
        opts,
        method,
    } = edit;
    let o = raw::options(opts, meshseq_arap_options::default(), "opts")?.to_rust()?;
    if frame >= seq.n_frames() {
        return Err(Error::invalid_argument(format!(
            "frame {frame} is out of range (K={})",
            seq.n_frames()
        )));
    }
    let struct_size = raw::output_size(stats, "stats")?;
    let need = checked_mul(seq.n_vertices(), 3, "3*V")?;
    if capacity < need {
        return Err(Error::buffer_too_small(format!(
            "`out` holds {capacity} doubles, {need} are needed"
        )));
    }
    let roi = if roi.is_null() {
        None
    } else {
        Some(raw::slice(roi, n_roi, "roi")?)
    };
    let h = raw::slice(handles, n_handles, "handles")?;
    let t = raw::slice(
        targets,
        checked_mul(n_handles, 3, "3*n_handles")?,
        "targets",
    )?;
    let targets: Vec<Vec3> = t.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let options = meshseq::FrameEditOptions {
        kappa: o.kappa,
        tolerance: o.tolerance,
        max_iterations: o.max_iterations,
        anchor_roi_boundary: o.anchor_roi_boundary,
        method,
        objective_tolerance: o.objective_tolerance,
        anderson: o.anderson,
    };
    let (result, st) = crate::threads::install(|| {
        let editor =
            meshseq::FrameEditor::new(seq.connectivity(), seq.frame(frame), roi, h, &options)?;
        editor.deform(&targets, None)
    })?;
    raw::copy_out(result.as_flattened(), out, capacity, "out")?;
    raw::write_versioned(stats, &stats_out(&st, struct_size), struct_size);
    Ok(())
}
