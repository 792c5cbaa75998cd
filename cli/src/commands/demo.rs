//! `meshseq demo`: the effect of beta on one space-time edit of a procedural
//! bar (no input files). Seven identical frames of a straight bar; its
//! bottom is outside the region of interest (so held in every frame); in the
//! middle frame the top is pushed sideways. Large beta decouples the frames:
//! only the key frame bends. Small beta couples them: the neighbours follow.

use std::sync::Arc;

use meshseq::ArapOptions;
use meshseq::BarShape;
use meshseq::MeshSequence;

use crate::arap_edit::{self, EditPlan};
use crate::cli::{DemoArgs, ViewAxis};
use crate::contact_sheet::{self, EDITED, Row};
use crate::edit_file::{EditFile, KeyFrameSpec, MoveSpec, resolve_key_frames};
use crate::error::{CliError, CliResult};
use crate::motion::displacement;
use crate::output::StagedOutput;
use crate::sequence_io;

/// Frames of the demo sequence, and the edited one.
const FRAMES: usize = 7;
const KEY_FRAME: usize = 3;
/// The beta values shown, one row each.
const BETAS: [f64; 3] = [1000.0, 10.0, 0.1];
/// Sideways push of the bar's top at the key frame (the bar is 1 long).
const PUSH: f64 = 0.4;

pub fn run(args: &DemoArgs) -> CliResult<()> {
    let bar = BarShape::default();
    let seq = Arc::new(bar.static_sequence(FRAMES)?);
    let edit = demo_edit(&seq);
    let resolved = resolve_key_frames(&edit.key_frames, &seq, args.out.as_path())?;

    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    sequence_io::stage_frames(&mut out, &args.out.join("rest"), &seq, seq.positions())?;
    let edit_json =
        serde_json::to_string_pretty(&edit).map_err(|e| CliError::runtime(e.to_string()))?;
    out.write(&args.out.join("edit.json"), edit_json.as_bytes())?;

    let mut results = Vec::new();
    for beta in BETAS {
        let plan = EditPlan {
            options: ArapOptions {
                beta,
                ..ArapOptions::default()
            },
            window: (0, FRAMES - 1),
            roi: edit.roi.clone(),
            key_frames: resolved.key_frames.clone(),
            degenerate: meshseq::DegeneratePolicy::Fail,
        };
        let result = arap_edit::run(&seq, &plan, &format!("beta {beta}"))?;
        sequence_io::stage_frames(
            &mut out,
            &args.out.join(beta_dir(beta)),
            &seq,
            &result.positions,
        )?;
        results.push((beta, result));
    }
    let rows: Vec<Row<'_>> = results
        .iter()
        .map(|(beta, r)| Row {
            label: format!("beta={beta}"),
            positions: &r.positions,
            colour: EDITED,
        })
        .collect();
    let picture =
        contact_sheet::frames_sheet(&seq, &rows, 0..=FRAMES - 1, &resolved.handles, ViewAxis::Z);
    let picture_path = args.out.join("beta-effect.png");
    out.write(&picture_path, &picture.to_png())?;
    out.commit()?;

    print_legend(&seq, &results);
    say!("\nwrote to {}:", args.out.display());
    say!(
        "  beta-effect.png  {} x {} px: rows beta = {}, columns frames 0..{} (key frame {KEY_FRAME}, handles in red)",
        picture.width,
        picture.height,
        BETAS.map(|b| b.to_string()).join(", "),
        FRAMES - 1
    );
    for beta in BETAS {
        let dir = format!("{}/", beta_dir(beta));
        say!("  {dir:<17}the edited sequence at beta {beta} (frame-000.obj ..)");
    }
    say!("  {:<17}the unedited bar, and edit.json the edit:", "rest/");
    say!(
        "  meshseq edit {0}/rest --edit {0}/edit.json --out {0}/edit --beta 10",
        args.out.display()
    );
    say!("  reproduces the beta=10 row.");
    Ok(())
}

/// The edit: ROI = all but the bottom 15% of the bar; at the key frame the
/// top 15% is pushed sideways in x.
fn demo_edit(seq: &MeshSequence) -> EditFile {
    let rest = seq.frame(KEY_FRAME);
    let ids = |keep: &dyn Fn(f64) -> bool| -> Vec<u32> {
        (0..rest.len() as u32)
            .filter(|&i| keep(rest[i as usize][1]))
            .collect()
    };
    EditFile {
        beta: None,
        window: Some([0, FRAMES - 1]),
        roi: Some(ids(&|y| y > 0.15)),
        time: None,
        temporal_anchors: None,
        max_iterations: None,
        key_frames: vec![KeyFrameSpec {
            frame: KEY_FRAME,
            handles: Vec::new(),
            moves: vec![MoveSpec {
                vertices: ids(&|y| y > 0.85),
                translate: [PUSH, 0.0, 0.0],
                rotate: None,
            }],
            fixed: Vec::new(),
            obj: None,
            method: None,
            sr_alpha: None,
        }],
    }
}

/// `beta-1000`, `beta-10`, `beta-0.1`.
fn beta_dir(beta: f64) -> String {
    format!("beta-{beta}")
}

/// Per beta: how far each frame moved, relative to the key frame's motion.
fn print_legend(seq: &MeshSequence, results: &[(f64, arap_edit::EditResult)]) {
    let v = seq.n_vertices();
    say!(
        "space-time ARAP on a bar of {FRAMES} identical frames, top pushed by {PUSH} at frame {KEY_FRAME}"
    );
    say!("mean vertex displacement of each frame / that of the key frame:");
    say_part!("  beta     iterations ");
    for k in 0..FRAMES {
        say_part!(" frame {k}");
    }
    say!("");
    for (beta, r) in results {
        let moved = |k: usize| displacement(seq.frame(k), &r.positions[k * v..(k + 1) * v]).mean;
        let key = moved(KEY_FRAME);
        say_part!("  {beta:<8} {:>10} ", r.stats.iterations);
        for k in 0..FRAMES {
            say_part!(" {:>7.3}", moved(k) / key);
        }
        say!("");
    }
}
