//! `meshseq smooth SEQ_DIR|--rest R --cache C --strength S --out DIR`:
//! space-time smoothing of a sequence, written as OBJ frames (or, from a point
//! cache, as `edited.mdd` / `edited.pc2`, and OBJ frames with `--obj-frames`),
//! a glTF animation, a contact sheet (before / after) and a JSON report.

use std::time::Instant;

use meshseq::geometry::{Vec3, dot, sub};
use meshseq::{
    Held, MeshSequence, Restoration, SmoothingOptions, SpatialDual, frame_area, frame_volume,
    smooth_with_progress,
};
use serde_json::json;

use crate::cli::{DualArg, SmoothArgs};
use crate::contact_sheet::{self, EDITED, ORIGINAL, Row};
use crate::error::{CliError, CliResult};
use crate::glb;
use crate::output::StagedOutput;
use crate::progress::StepBar;
use crate::sequence_io;

pub fn run(args: &SmoothArgs) -> CliResult<()> {
    let start = Instant::now();
    let degenerate = args.degenerate.policy();
    let (seq, source) = sequence_io::load_input(&args.input, degenerate)?;
    let load_seconds = start.elapsed().as_secs_f64();
    if let Some(&f) = args
        .hold_frames
        .iter()
        .find(|&&f| f as usize >= seq.n_frames())
    {
        return Err(CliError::runtime(format!(
            "--hold-frames: frame {f} is out of range (the sequence has frames 0..={})",
            seq.n_frames() - 1
        )));
    }
    let options = SmoothingOptions {
        strength: args.strength,
        beta: args.beta,
        iterations: args.iterations,
        spatial_dual: match args.dual {
            DualArg::Cotangent => SpatialDual::Cotangent,
            DualArg::Barycentric => SpatialDual::Barycentric,
        },
        degenerate,
        restoration: if args.restore_volume {
            Restoration::VolumeOrArea
        } else {
            Restoration::None
        },
        ..SmoothingOptions::default()
    };
    let held = Held {
        vertices: &[],
        frames: &args.hold_frames,
    };
    let bar = StepBar::new("smooth", args.iterations);
    let smoothed = smooth_with_progress(&seq, &options, &held, &mut |p| bar.update(p));
    bar.finish();
    let smoothed = smoothed?;
    let total_seconds = start.elapsed().as_secs_f64();
    let result = &smoothed.sequence;

    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    let (cache_name, _) = sequence_io::stage_result(
        &mut out,
        &args.out,
        "edited",
        &seq,
        result.positions(),
        &source,
        args.obj_frames,
    )?;
    let name = source.name();
    let glb = glb::glb_bytes(
        result.positions(),
        seq.connectivity().triangles(),
        seq.times(),
        &name,
    );
    out.write(&args.out.join("edited.glb"), &glb)?;
    let rows = [
        Row {
            label: "before".into(),
            positions: seq.positions(),
            colour: ORIGINAL,
        },
        Row {
            label: "after".into(),
            positions: result.positions(),
            colour: EDITED,
        },
    ];
    let sheet = contact_sheet::frames_sheet(&seq, &rows, 0..=seq.n_frames() - 1, &[], args.view);
    out.write(&args.out.join("contact-sheet.png"), &sheet.to_png())?;
    let per_frame = per_frame_changes(&seq, result);
    let report = json!({
        "input": source.path().display().to_string(),
        "cache": cache_name,
        "frames": seq.n_frames(),
        "vertices": seq.n_vertices(),
        "mean_edge_length": seq.mean_edge_length(),
        "options": {
            "strength": options.strength,
            "t": options.strength * seq.mean_edge_length().powi(2),
            "beta": options.beta,
            "iterations": options.iterations,
            "spatial_dual": format!("{:?}", options.spatial_dual).to_lowercase(),
            "restore_volume": args.restore_volume,
            "hold_frames": args.hold_frames,
            "degenerate": format!("{:?}", degenerate).to_lowercase(),
        },
        "closed": per_frame.closed,
        "frames_report": per_frame.rows,
        "timings_seconds": {
            "load": load_seconds,
            "steps": smoothed.steps.iter().map(|s| json!({
                "assembly": s.assembly_seconds,
                "factorisation": s.factor_seconds,
                "solve": s.solve_seconds,
            })).collect::<Vec<_>>(),
            "total": total_seconds,
        },
    });
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| CliError::runtime(e.to_string()))?;
    out.write(&args.out.join("report.json"), text.as_bytes())?;
    out.commit()?;

    let worst = per_frame.max_rms;
    say!(
        "smoothed {} frames: {} step(s), strength {} (t = {:.4e}), beta {}; largest per-frame RMS change {:.4e} ({:.3} mean edge lengths), {:.2} s",
        seq.n_frames(),
        options.iterations,
        options.strength,
        options.strength * seq.mean_edge_length().powi(2),
        options.beta,
        worst,
        worst / seq.mean_edge_length(),
        total_seconds
    );
    say!("wrote to {}:", args.out.display());
    say!(
        "  {} .. {}   the smoothed sequence ({} frames)",
        sequence_io::frame_file_name(0, seq.n_frames()),
        sequence_io::frame_file_name(seq.n_frames() - 1, seq.n_frames()),
        seq.n_frames()
    );
    say!("  edited.glb        glTF 2.0: one mesh, a morph target per frame, an animation");
    say!("  contact-sheet.png rows before / after, every frame");
    say!("  report.json       per-frame RMS change and volume (or area) change, timings");
    Ok(())
}

struct FrameChanges {
    closed: bool,
    max_rms: f64,
    rows: Vec<serde_json::Value>,
}

/// Per frame: RMS vertex displacement, and the relative change of the
/// enclosed volume (closed meshes) or surface area (open meshes).
fn per_frame_changes(before: &MeshSequence, after: &MeshSequence) -> FrameChanges {
    let closed = before.connectivity().n_boundary_edges() == 0;
    let measure = |s: &MeshSequence, p: &[Vec3]| {
        if closed {
            frame_volume(s, p)
        } else {
            frame_area(s, p)
        }
    };
    let mut max_rms = 0.0f64;
    let rows = (0..before.n_frames())
        .map(|k| {
            let (a, b) = (before.frame(k), after.frame(k));
            let rms = (a
                .iter()
                .zip(b)
                .map(|(p, q)| {
                    let d = sub(*p, *q);
                    dot(d, d)
                })
                .sum::<f64>()
                / a.len() as f64)
                .sqrt();
            max_rms = max_rms.max(rms);
            let (m0, m1) = (measure(before, a), measure(after, b));
            json!({
                "frame": k,
                "rms_change": rms,
                "rms_change_mean_edges": rms / before.mean_edge_length(),
                if closed { "volume_before" } else { "area_before" }: m0,
                if closed { "volume_after" } else { "area_after" }: m1,
                "relative_change": (m1 - m0) / m0,
            })
        })
        .collect();
    FrameChanges {
        closed,
        max_rms,
        rows,
    }
}
