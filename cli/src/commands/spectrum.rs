//! `meshseq spectrum SEQ_DIR --k K --out DIR`: the smallest eigenpairs of
//! the space-time operator, `-W phi = lambda M phi`, written as
//! `eigenvalues.csv`, `eigenvectors.mtx` (Matrix Market array, `VK x k`),
//! `harmonics.png` (eigenfunctions over frames) and `report.json`.

use std::time::Instant;

use meshseq::geometry::Vec3;
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, Spectrum, SpectrumOptions};

use crate::cli::SpectrumArgs;
use crate::contact_sheet::tile_size;
use crate::error::CliResult;
use crate::matrix_market;
use crate::output::StagedOutput;
use crate::progress::PairsBar;
use crate::render::sheet::{Sheet, TILE_BACKGROUND};
use crate::render::{Image, Rgb, View, aspect_ratio, bounding_box, render_mesh_with};
use crate::sequence_io;

/// Eigenfunctions shown in the picture (after the kernel), at most.
const SHOWN_PAIRS: usize = 6;
/// Frames shown in the picture, at most (evenly spaced, first and last included).
const SHOWN_FRAMES: usize = 6;

pub fn run(args: &SpectrumArgs) -> CliResult<()> {
    let start = Instant::now();
    let degenerate = args.degenerate.policy();
    let (seq, source) = sequence_io::load_input(&args.input, degenerate)?;
    let options = LaplacianOptions {
        beta: args.beta,
        degenerate,
        ..LaplacianOptions::default()
    };
    let lap = Laplacian::new(seq.clone(), &options)?;
    let operator_seconds = start.elapsed().as_secs_f64();
    let defaults = SpectrumOptions::default();
    let spectrum_options = SpectrumOptions {
        k: args.k,
        sigma: args.sigma,
        tolerance: args.tolerance.unwrap_or(defaults.tolerance),
        block_size: args.block_size.unwrap_or(defaults.block_size),
        ..defaults
    };
    let bar = PairsBar::new(args.k);
    let mut update = |p| bar.update(p);
    let spectrum = Spectrum::new(&lap, &spectrum_options, Some(&mut update));
    bar.finish();
    let spectrum = spectrum?;
    let write_start = Instant::now();
    let (v, nf, n, k) = (seq.n_vertices(), seq.n_frames(), lap.n(), spectrum.k());
    let r = spectrum.report();

    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    let mut csv = String::from("index,eigenvalue,relative_residual\n");
    for (i, (l, res)) in spectrum.eigenvalues().iter().zip(&r.residuals).enumerate() {
        csv.push_str(&format!("{i},{l:?},{res:e}\n"));
    }
    out.write(&args.out.join("eigenvalues.csv"), csv.as_bytes())?;
    let comment = format!(
        "meshseq space-time eigenvectors of -W phi = lambda M phi, M-orthonormal\n\
         sequence {}: V = {v}, K = {nf}; beta = {:?}\n\
         row of vertex i at frame k = k*V + i + 1; column j = eigenpair j (eigenvalues.csv)",
        source.path().display(),
        args.beta
    );
    out.write_with(&args.out.join("eigenvectors.mtx"), |w| {
        matrix_market::write_dense(w, n, k, spectrum.eigenvectors(), &comment)
    })?;
    let picture = harmonics_picture(&seq, &spectrum, r.kernel_dimension, args.view);
    out.write(&args.out.join("harmonics.png"), &picture.to_png())?;
    let max_residual = r.residuals.iter().fold(0.0f64, |a, &b| a.max(b));
    let report = serde_json::json!({
        "sequence": source.path().display().to_string(),
        "vertices": v,
        "frames": nf,
        "unknowns": n,
        "beta": args.beta,
        "k": k,
        "sigma": r.sigma,
        "tolerance": spectrum_options.tolerance,
        "block_size": spectrum_options.block_size,
        "lambda_bound": r.lambda_bound,
        "kernel_dimension": r.kernel_dimension,
        "steps": r.steps,
        "restarts": r.restarts,
        "solves": r.solves,
        "converged": r.converged,
        "eigenvalues": spectrum.eigenvalues(),
        "residuals": r.residuals,
        "max_residual": max_residual,
        "orthonormality_error": r.orthonormality_error,
        "seconds": {
            "operator": operator_seconds,
            "factor": r.factor_seconds,
            "solve": r.solve_seconds,
            "basis": r.basis_seconds,
            "final": r.final_seconds,
            "spectrum_total": r.total_seconds,
            "write": write_start.elapsed().as_secs_f64(),
        },
    });
    let json = serde_json::to_string_pretty(&report).expect("a JSON value serialises");
    out.write(&args.out.join("report.json"), json.as_bytes())?;
    out.commit()?;
    say!(
        "{k} eigenpairs of {n} unknowns (V = {v}, K = {nf}, beta = {}): lambda {:.6e} .. {:.6e}",
        args.beta,
        spectrum.eigenvalues()[0],
        spectrum.eigenvalues()[k - 1]
    );
    say!(
        "{} block steps, {} restarts, {} solves; largest relative residual {max_residual:.2e}, \
         |Phi^T M Phi - I| {:.2e}; {:.2} s",
        r.steps,
        r.restarts,
        r.solves,
        r.orthonormality_error,
        r.total_seconds
    );
    say!(
        "wrote eigenvalues.csv, eigenvectors.mtx, harmonics.png, report.json to {}",
        args.out.display()
    );
    Ok(())
}

/// Diverging colour map on `[-1, 1]`: blue, white, red.
pub fn diverging(t: f64) -> Rgb {
    let t = t.clamp(-1.0, 1.0);
    let (blue, white, red) = (
        [49.0, 84.0, 178.0],
        [245.0, 245.0, 245.0],
        [190.0, 40.0, 40.0],
    );
    let (a, b, s) = if t < 0.0 {
        (white, blue, -t)
    } else {
        (white, red, t)
    };
    [0, 1, 2].map(|c| (a[c] + (b[c] - a[c]) * s).round() as u8)
}

/// Rows: the first eigenfunctions after the kernel (each scaled to its
/// largest magnitude over all frames), columns: evenly spaced frames;
/// a colour bar below.
fn harmonics_picture(
    seq: &MeshSequence,
    s: &Spectrum,
    kernel: usize,
    axis: crate::cli::ViewAxis,
) -> Image {
    let (v, nf) = (seq.n_vertices(), seq.n_frames());
    let first = kernel.min(s.k().saturating_sub(1));
    let pairs: Vec<usize> = (first..s.k()).take(SHOWN_PAIRS).collect();
    let n_cols = nf.min(SHOWN_FRAMES);
    let frames: Vec<usize> = (0..n_cols)
        .map(|c| {
            if n_cols == 1 {
                0
            } else {
                c * (nf - 1) / (n_cols - 1)
            }
        })
        .collect();
    let positions = seq.positions();
    let bbox = bounding_box(frames.iter().map(|&k| &positions[k * v..(k + 1) * v]));
    let (width, height) = tile_size(aspect_ratio(axis, bbox));
    let view = View::fit(axis, bbox, width, height);
    let triangles = seq.connectivity().triangles();
    let tiles = pairs
        .iter()
        .map(|&i| {
            let phi = s.eigenvector(i);
            let scale = phi
                .iter()
                .fold(0.0f64, |a, b| a.max(b.abs()))
                .max(f64::MIN_POSITIVE);
            frames
                .iter()
                .map(|&k| {
                    let frame: &[Vec3] = &positions[k * v..(k + 1) * v];
                    let values = &phi[k * v..(k + 1) * v];
                    render_mesh_with(
                        frame,
                        triangles,
                        &view,
                        |t| {
                            let [a, b, c] = triangles[t];
                            let mean =
                                (values[a as usize] + values[b as usize] + values[c as usize])
                                    / 3.0;
                            diverging(mean / scale)
                        },
                        TILE_BACKGROUND,
                    )
                })
                .collect()
        })
        .collect();
    let sheet = Sheet {
        row_labels: pairs
            .iter()
            .map(|&i| format!("phi {i}  l={:.3e}", s.eigenvalues()[i]))
            .collect(),
        column_labels: frames.iter().map(|k| format!("{k}")).collect(),
        tiles,
    }
    .compose();
    with_legend(sheet)
}

/// The picture with a colour bar and its labels below.
fn with_legend(sheet: Image) -> Image {
    const BAR_H: usize = 14;
    const PAD: usize = 8;
    let text_h = 7 * 2;
    let mut img = Image::new(
        sheet.width,
        sheet.height + BAR_H + text_h + 3 * PAD,
        [255, 255, 255],
    );
    img.blit(&sheet, 0, 0);
    let bar_w = (sheet.width / 2)
        .max(100)
        .min(sheet.width.saturating_sub(2 * PAD));
    let x0 = (sheet.width - bar_w) / 2;
    let y0 = sheet.height + PAD;
    for x in 0..bar_w {
        let t = 2.0 * x as f64 / (bar_w.max(2) - 1) as f64 - 1.0;
        img.fill_rect((x0 + x) as i64, y0 as i64, 1, BAR_H as i64, diverging(t));
    }
    let ink = [30, 30, 30];
    let ty = (y0 + BAR_H + PAD) as i64;
    img.text(x0 as i64, ty, "-max", 2, ink);
    img.text((x0 + bar_w / 2) as i64 - 5, ty, "0", 2, ink);
    img.text((x0 + bar_w) as i64 - 46, ty, "max", 2, ink);
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_colour_map_diverges_from_white() {
        assert_eq!(diverging(0.0), [245, 245, 245]);
        assert_eq!(diverging(1.0), [190, 40, 40]);
        assert_eq!(diverging(-1.0), [49, 84, 178]);
        assert_eq!(diverging(7.0), diverging(1.0));
    }
}
