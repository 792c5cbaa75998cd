//! The one place the tool drives the library's space-time ARAP session: an
//! [`EditPlan`] in, the edited positions and the solver's statistics out.
//! `edit` and `demo` both go through [`run`].

use std::sync::Arc;
use std::time::Instant;

use meshseq::MeshSequence;
use meshseq::geometry::Vec3;
use meshseq::{ArapOptions, ArapSession, ArapStats, DegeneratePolicy, KeyFrame, LaplacianOptions};

use crate::error::{CliError, CliResult};
use crate::progress::IterationBar;

/// Everything one edit needs.
#[derive(Debug, Clone)]
pub struct EditPlan {
    pub options: ArapOptions,
    /// Inclusive frame window.
    pub window: (usize, usize),
    /// Region of interest (`None`: all vertices).
    pub roi: Option<Vec<u32>>,
    pub key_frames: Vec<KeyFrame>,
    /// Degenerate triangles in the operator (the sequence was loaded with the same policy).
    pub degenerate: DegeneratePolicy,
}

/// What an edit produced.
pub struct EditResult {
    /// `K x V` points, frame-major (rest outside ROI x window).
    pub positions: Vec<Vec3>,
    pub stats: ArapStats,
    /// Wall-clock seconds of the whole edit (operator assembly included).
    pub total_seconds: f64,
    /// Seconds setting up the session (the operator of the window's frames
    /// is assembled by its deform: [`ArapStats::factor_seconds`]).
    pub setup_seconds: f64,
}

/// Checks the window against the sequence and the key frames against the
/// window, before any expensive work.
pub fn check_plan(seq: &MeshSequence, plan: &EditPlan) -> CliResult<()> {
    let (k0, k1) = plan.window;
    let last = seq.n_frames() - 1;
    if k0 > k1 || k1 > last {
        return Err(CliError::runtime(format!(
            "window [{k0}, {k1}] is impossible: the sequence has frames 0..={last}"
        )));
    }
    if let Some(kf) = plan
        .key_frames
        .iter()
        .find(|kf| kf.frame() < k0 || kf.frame() > k1)
    {
        return Err(CliError::runtime(format!(
            "key frame {} is outside the window [{k0}, {k1}]",
            kf.frame()
        )));
    }
    Ok(())
}

/// Runs the edit, showing a progress bar labelled `label` on a terminal.
pub fn run(seq: &Arc<MeshSequence>, plan: &EditPlan, label: &str) -> CliResult<EditResult> {
    check_plan(seq, plan)?;
    let start = Instant::now();
    // The session assembles the operator of the frames the window touches
    // only, in its first deform.
    let operator = LaplacianOptions {
        beta: plan.options.beta,
        beta_relative: plan.options.beta_relative,
        weighting: plan.options.weighting,
        degenerate: plan.degenerate,
        ..LaplacianOptions::default()
    };
    let mut session = ArapSession::with_operator_options(seq.clone(), plan.options, &operator)?;
    session.set_region_of_interest(plan.roi.as_deref())?;
    session.set_window(plan.window.0, plan.window.1)?;
    session.set_key_frames(plan.key_frames.clone())?;
    let setup_seconds = start.elapsed().as_secs_f64();
    let bar = IterationBar::new(label, plan.options.max_iterations);
    let mut on_progress = |p| bar.update(p);
    let stats = session.deform(Some(&mut on_progress));
    bar.finish();
    let stats = stats?;
    Ok(EditResult {
        positions: session.positions().to_vec(),
        stats,
        total_seconds: start.elapsed().as_secs_f64(),
        setup_seconds,
    })
}
