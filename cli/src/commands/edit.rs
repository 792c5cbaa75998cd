//! `meshseq edit SEQ_DIR --edit EDIT.json --out DIR`: a space-time ARAP edit
//! of an OBJ sequence, written as OBJ frames, a glTF animation, a contact
//! sheet and a JSON report. With `--rest REST.obj --cache FILE` the edit is
//! written as a cache in the input's format (`edited.mdd` / `edited.pc2`),
//! and as OBJ frames only with `--obj-frames`.

use std::path::Path;

use meshseq::MeshSequence;
use meshseq::{ArapOptions, ArapStats, StopReason, TimeMode};
use serde_json::json;

use crate::arap_edit::{self, EditPlan, EditResult};
use crate::cli::{EditArgs, TimeArg};
use crate::contact_sheet::{self, EDITED, ORIGINAL, Row};
use crate::edit_file::{self, EditFile};
use crate::error::{CliError, CliResult};
use crate::glb;
use crate::output::StagedOutput;
use crate::sequence_io;
use crate::weighting::describe;

pub fn run(args: &EditArgs) -> CliResult<()> {
    let weighting = args.weighting.weighting()?;
    let file = edit_file::read(&args.edit)?;
    let (seq, source) = sequence_io::load_input(&args.input, args.degenerate.policy())?;
    let base_dir = args.edit.parent().unwrap_or(Path::new("."));
    let resolved = edit_file::resolve_key_frames(&file.key_frames, &seq, base_dir)
        .map_err(|e| e.context(args.edit.display()))?;
    let mut plan = plan(args, &file, &seq, resolved.key_frames)?;
    plan.options.weighting = weighting;
    let result = arap_edit::run(&seq, &plan, "edit")?;

    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    let (cache_name, obj_frames) = sequence_io::stage_result(
        &mut out,
        &args.out,
        "edited",
        &seq,
        &result.positions,
        &source,
        args.obj_frames,
    )?;
    let name = source.name();
    let glb = glb::glb_bytes(
        &result.positions,
        seq.connectivity().triangles(),
        seq.times(),
        &name,
    );
    out.write(&args.out.join("edited.glb"), &glb)?;
    let rows = [
        Row {
            label: "original".into(),
            positions: seq.positions(),
            colour: ORIGINAL,
        },
        Row {
            label: "edited".into(),
            positions: &result.positions,
            colour: EDITED,
        },
    ];
    let sheet = contact_sheet::frames_sheet(
        &seq,
        &rows,
        plan.window.0..=plan.window.1,
        &resolved.handles,
        args.view,
    );
    out.write(&args.out.join("contact-sheet.png"), &sheet.to_png())?;
    let report = report(args, source.path(), &seq, &plan, &result);
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| CliError::runtime(e.to_string()))?;
    out.write(&args.out.join("report.json"), text.as_bytes())?;
    out.commit()?;

    print_summary(&result.stats, &result);
    say!("wrote to {}:", args.out.display());
    if let Some(cache_name) = &cache_name {
        say!(
            "  {cache_name:<17} the edited point cache ({} frames)",
            seq.n_frames()
        );
    }
    if obj_frames {
        say!(
            "  {} .. {}   the edited sequence ({} frames)",
            sequence_io::frame_file_name(0, seq.n_frames()),
            sequence_io::frame_file_name(seq.n_frames() - 1, seq.n_frames()),
            seq.n_frames()
        );
    }
    say!("  edited.glb        glTF 2.0: one mesh, a morph target per frame, an animation");
    say!(
        "  contact-sheet.png rows original / edited, frames {}..={} (handles in red)",
        plan.window.0,
        plan.window.1
    );
    say!("  report.json       iterations, energy per iteration, residual, time drift, timings");
    Ok(())
}

/// The edit file's settings with the command line's overrides.
fn plan(
    args: &EditArgs,
    file: &EditFile,
    seq: &MeshSequence,
    key_frames: Vec<meshseq::KeyFrame>,
) -> CliResult<EditPlan> {
    let defaults = ArapOptions::default();
    let time = match args.time {
        Some(TimeArg::Free) => TimeMode::Free,
        Some(TimeArg::Fixed) => TimeMode::Fixed,
        None => file.time.map_or(defaults.time, TimeMode::from),
    };
    let options = ArapOptions {
        beta: args.beta.or(file.beta).unwrap_or(defaults.beta),
        beta_relative: args.beta_relative,
        anchor_window_ends: !args.no_temporal_anchors && file.temporal_anchors.unwrap_or(true),
        max_iterations: args
            .max_iterations
            .or(file.max_iterations)
            .unwrap_or(defaults.max_iterations),
        time,
        anderson: args.anderson.unwrap_or(defaults.anderson),
        tolerance: args
            .tolerance
            .map(|t| t * seq.bounding_box_diagonal())
            .or(defaults.tolerance),
        objective_tolerance: args.objective_tolerance.or(defaults.objective_tolerance),
        ..defaults
    };
    if !(options.beta.is_finite() && options.beta > 0.0) {
        return Err(CliError::runtime(format!(
            "beta must be finite and > 0, got {}",
            options.beta
        )));
    }
    let window = args
        .window
        .or(file.window.map(|[a, b]| (a, b)))
        .unwrap_or((0, seq.n_frames() - 1));
    if let Some(roi) = &file.roi
        && let Some((j, v)) = roi
            .iter()
            .enumerate()
            .find(|&(_, &v)| v as usize >= seq.n_vertices())
    {
        return Err(CliError::runtime(format!(
            "{}: roi[{j}]: vertex {v} is out of range (V = {})",
            args.edit.display(),
            seq.n_vertices()
        )));
    }
    let plan = EditPlan {
        options,
        window,
        roi: file.roi.clone(),
        key_frames,
        degenerate: args.degenerate.policy(),
    };
    arap_edit::check_plan(seq, &plan)?;
    Ok(plan)
}

fn report(
    args: &EditArgs,
    input: &Path,
    seq: &MeshSequence,
    plan: &EditPlan,
    result: &EditResult,
) -> serde_json::Value {
    let st = &result.stats;
    json!({
        "input": input.display().to_string(),
        "edit_file": args.edit.display().to_string(),
        "frames": seq.n_frames(),
        "vertices": seq.n_vertices(),
        "window": [plan.window.0, plan.window.1],
        "roi_vertices": plan.roi.as_ref().map_or(seq.n_vertices(), Vec::len),
        "key_frames": plan.key_frames.iter().map(|k| k.frame()).collect::<Vec<_>>(),
        "options": {
            "beta": st.beta,
            "beta_relative": plan.options.beta_relative,
            "time": format!("{:?}", plan.options.time).to_lowercase(),
            "temporal_anchors": plan.options.anchor_window_ends,
            "roi_boundary_anchors": plan.options.anchor_roi_boundary,
            "max_iterations": plan.options.max_iterations,
            "anderson_history": plan.options.anderson,
            "tolerance": plan.options.tolerance.unwrap_or(
                meshseq::DEFAULT_RELATIVE_TOLERANCE * seq.bounding_box_diagonal()
            ),
            "objective_tolerance": plan.options.objective_tolerance.unwrap_or(
                meshseq::DEFAULT_OBJECTIVE_TOLERANCE
            ),
            "weighting": describe(&plan.options.weighting),
            "kappa": st.kappa,
        },
        "iterations": st.iterations,
        "converged": st.converged,
        "stopped_by": stop_reason(st.stopped_by),
        "anderson_accepted": st.anderson_accepted,
        "anderson_rejected": st.anderson_rejected,
        "key_frame_iterations": st.key_frame_iterations,
        "energy": st.energy,
        "objective": st.objective,
        "max_change": st.max_change,
        "constraint_residual": st.constraint_residual,
        "max_time_drift": st.max_time_drift,
        "timings_seconds": {
            "setup": result.setup_seconds,
            "factorisation": st.factor_seconds,
            "key_frames": st.key_frame_seconds,
            "local_steps": st.local_seconds,
            "global_steps": st.global_seconds,
            "total": result.total_seconds,
        },
    })
}

/// One paragraph about the solve.
pub fn print_summary(st: &ArapStats, result: &EditResult) {
    let first = st.energy.first().copied().unwrap_or(0.0);
    let last = st.energy.last().copied().unwrap_or(0.0);
    say!(
        "ARAP: {} iterations ({}), beta {:.4e}, energy {first:.4e} -> {last:.4e}, constraint \
         residual {:.2e}, time drift {:.3e} frames, {:.2} s",
        st.iterations,
        stop_reason(st.stopped_by),
        st.beta,
        st.constraint_residual,
        st.max_time_drift,
        result.total_seconds
    );
}

/// How the report names the rule that stopped the iteration.
fn stop_reason(reason: StopReason) -> &'static str {
    match reason {
        StopReason::IterationLimit => "iteration limit reached",
        StopReason::Coordinates => "converged: coordinate tolerance",
        StopReason::Objective => "converged: objective tolerance",
    }
}
