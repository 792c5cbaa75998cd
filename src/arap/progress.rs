//! What the ARAP iterations report: to the progress callback after every
//! iteration, and as the statistics of a finished run.

use crate::error::{Error, ErrorKind, Result};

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

/// A stage of a deform's set-up, the work before its iterations (reported by
/// [`ArapSession::deform_with_setup`](crate::ArapSession::deform_with_setup)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SetupStage {
    /// The time integrals of the window's operator, counted in frame
    /// intervals ([`LaplacianStage::Measures`](crate::LaplacianStage::Measures)).
    Measures,
    /// Its matrices (`total = 1`; [`LaplacianStage::Matrices`](crate::LaplacianStage::Matrices)).
    Matrices,
    /// A factorisation's ordering and symbolic analysis
    /// ([`FactorStage::Analysis`](crate::FactorStage::Analysis)).
    Analysis,
    /// A factorisation's numeric stage ([`FactorStage::Numeric`](crate::FactorStage::Numeric)).
    Numeric,
}

/// Reported to the set-up callback of
/// [`ArapSession::deform_with_setup`](crate::ArapSession::deform_with_setup):
/// first with `done = 0` of each stage, then as it advances, up to
/// `done = total`. Returning `false` cancels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SetupProgress {
    /// The stage running.
    pub stage: SetupStage,
    /// The handle key frame whose static system is factorised, or `None`
    /// for the window's operator and its space-time system.
    pub key_frame: Option<usize>,
    /// Units of the stage done.
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// Which rule ended an iteration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StopReason {
    /// The iteration limit (not converged).
    #[default]
    IterationLimit,
    /// No spatial coordinate changed by more than the (coordinate) tolerance
    /// in the last global step.
    Coordinates,
    /// The penalised objective decreased over the last iteration by less
    /// than the objective tolerance times its value (checked first).
    Objective,
}

/// What a deformation did. Per-iteration vectors have `iterations + 1`
/// entries: index 0 is the initial guess (all `R = I`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ArapStats {
    /// Local/global iterations after the initial guess.
    pub iterations: usize,
    /// Whether a stopping rule (rather than the iteration limit) ended it.
    pub converged: bool,
    /// Which rule ended it (of the space-time stage, for a session).
    pub stopped_by: StopReason,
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
    /// The beta used (resolved from a relative beta; zero for static edits).
    pub beta: f64,
    /// Seconds assembling the window's weights (when the ones held do
    /// not cover it), building and factorising the system (zero when reused).
    pub factor_seconds: f64,
    /// Seconds in local steps (rotation fits and energy).
    pub local_seconds: f64,
    /// Seconds in global steps (residual and solve).
    pub global_seconds: f64,
    /// Seconds in static key-frame edits (their own factorisations included).
    pub key_frame_seconds: f64,
    /// Local/global iterations of the static key-frame edits, summed.
    pub key_frame_iterations: usize,
    /// Of [`key_frame_seconds`](Self::key_frame_seconds), the seconds
    /// building and factorising key frames' static systems (zero when every
    /// one was reused).
    pub key_frame_factor_seconds: f64,
    /// Anderson-accelerated steps taken (they lowered the objective; of the
    /// space-time stage, for a session).
    pub anderson_accepted: usize,
    /// Anderson-accelerated steps refused (the plain step was taken and the
    /// history restarted).
    pub anderson_rejected: usize,
}

impl ArapStats {
    /// Errors ([`ErrorKind::NonFiniteResult`], naming the quantity) when the
    /// final energy, objective or constraint residual, the time drift, or one
    /// of the result `points` is not finite. `what` names the edit.
    pub(crate) fn check_finite<const D: usize>(
        &self,
        points: &[[f64; D]],
        what: &str,
    ) -> Result<()> {
        let last = |v: &[f64]| v.last().copied().unwrap_or(0.0);
        let quantities = [
            ("energy", last(&self.energy)),
            ("objective", last(&self.objective)),
            ("constraint residual", self.constraint_residual),
            ("time drift", self.max_time_drift),
        ];
        let culprit = match quantities.iter().find(|(_, x)| !x.is_finite()) {
            Some((name, x)) => format!("its {name} is {x}"),
            None => match points.iter().position(|p| p.iter().any(|c| !c.is_finite())) {
                Some(i) => format!("point {i} of the solved region is {:?}", points[i]),
                None => return Ok(()),
            },
        };
        Err(Error::new(
            ErrorKind::NonFiniteResult,
            format!(
                "{what}: the result is not finite ({culprit}, after {} iterations): the \
                 coordinates or targets are too large for their squared lengths to be \
                 represented in double precision, or a rotation fit failed; nothing was changed",
                self.iterations
            ),
        ))
    }
}
