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

mod anderson;
mod defaults;
mod graph;
mod keyframe;
mod progress;
mod region;
pub(crate) mod rotation;
mod rotation_smoothness;
mod session;
mod solver;
mod weights;

pub use defaults::{
    DEFAULT_ANDERSON_HISTORY, DEFAULT_KAPPA_SCALE, DEFAULT_MAX_ITERATIONS,
    DEFAULT_OBJECTIVE_TOLERANCE, DEFAULT_RELATIVE_TOLERANCE, DEFAULT_SR_ALPHA,
    MAX_ANDERSON_HISTORY,
};
#[cfg(feature = "bench-internals")]
pub use keyframe::cotangent_weights;
pub use keyframe::{FrameEditOptions, FrameEditor, KeyFrameMethod};
pub use progress::{ArapStats, Progress, SetupProgress, SetupStage, StopReason};
pub use session::{ArapOptions, ArapSession, KeyFrame, TimeMode};
pub use weights::ArapWeights;
