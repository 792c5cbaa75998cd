//! As-rigid-as-possible editing (SPEC §6, paper §5.2–5.3), in the vocabulary
//! of CGAL's `Surface_mesh_deformation`: a *region of interest* (ROI) of
//! vertices is deformed, *handles* are moved to *targets*, [`deform`] runs
//! the iterations, [`reset`] restores the rest positions.
//!
//! * [`rotation`]: the best rotation of a 3x3 / 4x4 covariance (local step).
//! * [`keyframe`]: static ARAP on one frame (Sorkine–Alexa 2007) with the
//!   clamped cotangent weights of that frame, or SR-ARAP (Levi–Gotsman 2015)
//!   — how key frames given as handles are edited.
//! * [`session`]: space-time ARAP over a window of frames with the clamped
//!   weights of the space-time operator, points `X = (sqrt(beta) t, p)` in R^4.
//!
//! Both editors share one iteration (`solver`): an initial guess by a global
//! solve with all rotations `R = I`, then alternating local (rotation fits,
//! in parallel) and global (one prefactorised sparse Cholesky, increment
//! form) steps. Results do not depend on the thread count.
//!
//! [`deform`]: session::ArapSession::deform
//! [`reset`]: session::ArapSession::reset

pub mod keyframe;
mod region;
pub mod rotation;
mod rotation_smoothness;
pub mod session;
mod solver;
mod weights;

pub use keyframe::{FrameEditOptions, FrameEditor, KeyFrameMethod, cotangent_weights};
pub use session::{ArapOptions, ArapSession, KeyFrame, TimeMode};
pub use weights::ArapWeights;

/// Default penalty scale: `kappa = DEFAULT_KAPPA_SCALE x` the mean diagonal
/// entry of `-W+` over the solved unknowns (SPEC §6).
pub const DEFAULT_KAPPA_SCALE: f64 = 1e5;

/// Default tolerance, relative to the rest bounding-box diagonal: iterations
/// stop when no spatial coordinate changed by more than this (SPEC §6).
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1e-3;

/// Default weight `alpha` of SR-ARAP's rotation-smoothness term (relative
/// to the frame's surface area), CGAL's `SRE_ARAP` default.
pub const DEFAULT_SR_ALPHA: f64 = 0.02;

/// Default iteration limit. SPEC §6 leaves it open; the paper's Table 1
/// reports 10–157 iterations to its (absolute) 1e-3 stopping rule, most
/// edits under 40, and 10 iterations for its largest example.
pub const DEFAULT_MAX_ITERATIONS: usize = 50;

/// Reported to the progress callback after every iteration (the initial
/// guess is iteration 0); returning `false` from the callback cancels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Progress {
    /// Local/global iterations done after the initial guess.
    pub iteration: usize,
    /// ARAP energy `E` of the current points and rotations (SR-ARAP: with
    /// the rotation-smoothness term).
    pub energy: f64,
    /// Penalised objective `E + 2 kappa sum |X'_a - x_a|^2` (what the global
    /// step minimises; never increases for ARAP — SR-ARAP's Jacobi local
    /// step does not guarantee it).
    pub objective: f64,
    /// Largest change of a spatial coordinate in the last global step.
    pub max_change: f64,
}

/// What a deformation did. Per-iteration vectors have `iterations + 1`
/// entries: index 0 is the initial guess (all `R = I`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArapStats {
    /// Local/global iterations after the initial guess.
    pub iterations: usize,
    /// Whether the stopping rule (rather than the iteration limit) ended it.
    pub converged: bool,
    /// ARAP energy `E` (no penalty; SR-ARAP: with the rotation-smoothness
    /// term) after each global step.
    pub energy: Vec<f64>,
    /// Penalised objective after each global step.
    pub objective: Vec<f64>,
    /// Largest spatial coordinate change of each global step.
    pub max_change: Vec<f64>,
    /// Largest distance of an anchored point from its target (spatial part).
    pub constraint_residual: f64,
    /// Largest `|t' - t|` over solved vertices, in frame-time units (free
    /// time mode; zero otherwise and for static edits).
    pub max_time_drift: f64,
    /// The penalty weight used.
    pub kappa: f64,
    /// Seconds building and factorising the system (zero when reused).
    pub factor_seconds: f64,
    /// Seconds in local steps (rotation fits and energy).
    pub local_seconds: f64,
    /// Seconds in global steps (residual and solve).
    pub global_seconds: f64,
    /// Seconds in static key-frame edits (their own factorisations included).
    pub key_frame_seconds: f64,
}
