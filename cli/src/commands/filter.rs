//! `meshseq filter SEQ_DIR --k K [--cutoff LAMBDA] --out DIR`: the positions
//! low-passed with the space-time harmonics, `sum_i g_i phi_i phi_i^T M x`
//! with `g_i = 1` for `lambda_i <= LAMBDA` and 0 above, written as OBJ
//! frames, a glTF animation, a before/after contact sheet and a report.

use meshseq::geometry::Vec3;
use meshseq::{Laplacian, LaplacianOptions, Spectrum, SpectrumOptions};

use crate::cli::FilterArgs;
use crate::contact_sheet::{self, EDITED, ORIGINAL, Row};
use crate::error::{CliError, CliResult};
use crate::glb;
use crate::output::StagedOutput;
use crate::progress::PairsBar;
use crate::sequence_io;

/// Frames shown in the contact sheet, at most (from the first).
const SHOWN_FRAMES: usize = 8;

pub fn run(args: &FilterArgs) -> CliResult<()> {
    if let Some(c) = args.cutoff
        && c.is_nan()
    {
        return Err(CliError::runtime("--cutoff must be a number, got NaN"));
    }
    let degenerate = args.degenerate.policy();
    let (seq, source) = sequence_io::load_input(&args.input, degenerate)?;
    let options = LaplacianOptions {
        beta: args.beta,
        degenerate,
        ..LaplacianOptions::default()
    };
    let lap = Laplacian::new(seq.clone(), &options)?;
    let bar = PairsBar::new(args.k);
    let mut update = |p| bar.update(p);
    let spectrum = Spectrum::new(
        &lap,
        &SpectrumOptions {
            k: args.k,
            ..SpectrumOptions::default()
        },
        Some(&mut update),
    );
    bar.finish();
    let spectrum = spectrum?;
    let cutoff = args.cutoff.unwrap_or(f64::INFINITY);
    let gain: Vec<f64> = spectrum
        .eigenvalues()
        .iter()
        .map(|&l| if l <= cutoff { 1.0 } else { 0.0 })
        .collect();
    let kept = gain.iter().filter(|&&g| g == 1.0).count();
    // Positions as three columns x, y, z over the unknowns k*V + i.
    let n = lap.n();
    let mut x = vec![0.0; 3 * n];
    for (u, p) in seq.positions().iter().enumerate() {
        for c in 0..3 {
            x[c * n + u] = p[c];
        }
    }
    let y = spectrum.filter(&x, 3, &gain)?;
    let filtered: Vec<Vec3> = (0..n).map(|u| [y[u], y[n + u], y[2 * n + u]]).collect();
    let moved = seq
        .positions()
        .iter()
        .zip(&filtered)
        .map(|(a, b)| {
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .fold(0.0f64, f64::max);

    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    let (cache_name, _) = sequence_io::stage_result(
        &mut out,
        &args.out,
        "filtered",
        &seq,
        &filtered,
        &source,
        args.obj_frames,
    )?;
    let name = source.name();
    let glb = glb::glb_bytes(
        &filtered,
        seq.connectivity().triangles(),
        seq.times(),
        &name,
    );
    out.write(&args.out.join("filtered.glb"), &glb)?;
    let rows = [
        Row {
            label: "original".into(),
            positions: seq.positions(),
            colour: ORIGINAL,
        },
        Row {
            label: "filtered".into(),
            positions: &filtered,
            colour: EDITED,
        },
    ];
    let last = seq.n_frames().min(SHOWN_FRAMES) - 1;
    let sheet = contact_sheet::frames_sheet(&seq, &rows, 0..=last, &[], args.view);
    out.write(&args.out.join("contact-sheet.png"), &sheet.to_png())?;
    let r = spectrum.report();
    let report = serde_json::json!({
        "sequence": source.path().display().to_string(),
        "cache": cache_name,
        "beta": args.beta,
        "k": spectrum.k(),
        "cutoff": args.cutoff,
        "kept": kept,
        "eigenvalues": spectrum.eigenvalues(),
        "largest_displacement": moved,
        "max_residual": r.residuals.iter().fold(0.0f64, |a, &b| a.max(b)),
        "solves": r.solves,
        "seconds": r.total_seconds,
    });
    let text =
        serde_json::to_string_pretty(&report).map_err(|e| CliError::runtime(e.to_string()))?;
    out.write(&args.out.join("report.json"), text.as_bytes())?;
    out.commit()?;
    say!(
        "kept {kept} of {} space-time harmonics (lambda <= {cutoff}); largest vertex displacement {moved:.4e}",
        spectrum.k()
    );
    say!(
        "wrote frames, filtered.glb, contact-sheet.png, report.json to {}",
        args.out.display()
    );
    Ok(())
}
