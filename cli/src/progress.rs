//! Progress bars: ARAP iterations (with the energy), spectrum pairs and
//! smoothing steps, on a terminal; nothing when stderr is redirected (logs and
//! tests stay clean).

use std::io::IsTerminal;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use meshseq::{
    FactorProgress, FactorStage, LaplacianStage, Progress, SmoothingProgress, SmoothingStage,
    SpectrumProgress,
};

/// A bar over the iteration limit; hidden unless stderr is a terminal.
pub struct IterationBar {
    bar: ProgressBar,
}

impl IterationBar {
    /// A bar for up to `max_iterations` iterations, prefixed by `label`.
    pub fn new(label: &str, max_iterations: usize) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(max_iterations as u64),
            if std::io::stderr().is_terminal() {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        // The template is a constant, so it always parses.
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} iterations  {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(label.to_string());
        IterationBar { bar }
    }

    /// Shows one iteration's numbers; always lets the solve go on.
    pub fn update(&self, p: Progress) -> bool {
        self.bar.set_position(p.iteration as u64);
        self.bar.set_message(format!(
            "energy {:.4e}  largest change {:.2e}",
            p.energy, p.max_change
        ));
        true
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// The spectrum's progress bar: converged pairs out of `k`; hidden unless
/// stderr is a terminal.
pub struct PairsBar {
    bar: ProgressBar,
}

impl PairsBar {
    /// A bar for `k` pairs.
    pub fn new(k: usize) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(k as u64),
            if std::io::stderr().is_terminal() {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        if let Ok(style) = ProgressStyle::with_template("eigenpairs [{bar:30}] {pos}/{len}  {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        PairsBar { bar }
    }

    /// Shows the factorisation's stage, or one block step's numbers; always
    /// lets the solver go on.
    pub fn update(&self, p: SpectrumProgress) -> bool {
        self.bar.set_position(p.converged as u64);
        self.bar.set_message(match p.factor {
            Some(f) => factorising(f),
            None => format!(
                "{} steps, {} restarts, {} solves",
                p.steps, p.restarts, p.solves
            ),
        });
        true
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A bar over a smoothing's steps; hidden unless stderr is a
/// terminal.
pub struct StepBar {
    bar: ProgressBar,
}

impl StepBar {
    /// A bar for `steps` steps, prefixed by `label`.
    pub fn new(label: &str, steps: usize) -> Self {
        let bar = ProgressBar::with_draw_target(
            Some(steps as u64),
            if std::io::stderr().is_terminal() {
                ProgressDrawTarget::stderr()
            } else {
                ProgressDrawTarget::hidden()
            },
        );
        // The template is a constant, so it always parses.
        if let Ok(style) =
            ProgressStyle::with_template("{prefix} [{bar:30}] {pos}/{len} steps  {elapsed}  {msg}")
        {
            bar.set_style(style.progress_chars("=> "));
        }
        bar.set_prefix(label.to_string());
        bar.tick();
        StepBar { bar }
    }

    /// Shows a smoothing's finished steps and what the current one is doing;
    /// always lets the work go on.
    pub fn update(&self, p: SmoothingProgress) -> bool {
        self.bar.set_position(p.steps_done as u64);
        self.bar.set_message(match p.stage {
            SmoothingStage::Steps => String::new(),
            SmoothingStage::Operator(o) => match o.stage {
                LaplacianStage::Measures => {
                    format!("operator: intervals {}/{}", o.done, o.total)
                }
                LaplacianStage::Matrices => "operator: matrices".to_string(),
            },
            SmoothingStage::Factor(f) => factorising(f),
        });
        true
    }

    /// Removes the bar.
    pub fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// A factorisation's stage, for a bar's message.
fn factorising(f: FactorProgress) -> String {
    match f.stage {
        FactorStage::Analysis => format!("factorising: analysis {}/{}", f.done, f.total),
        FactorStage::Numeric => format!("factorising: numeric {}/{}", f.done, f.total),
    }
}
