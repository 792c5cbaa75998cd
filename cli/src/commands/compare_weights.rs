//! `meshseq compare-weights [--out DIR]`: the paper's Fig. 4. One space-time
//! ARAP edit of an unevenly tessellated bending bar (its frame 6 rotated and
//! moved to the right, given as a whole key frame) with each weighting scheme
//! — DEC at beta 1, uniform, uniform with Gaussian temporal weights — drawn
//! side by side, each triangle coloured by how much its edges changed length,
//! with the mean relative edge-length distortion of each scheme in the caption.
//! The experiment itself is [`WeightingComparison`].

use std::sync::Arc;

use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{BarShape, BarTessellation};
use meshseq::{MeshSequence, Weighting};
use meshseq_cli::experiments::weighting_comparison::{ComparisonRun, WeightingComparison};

use crate::cli::{CompareWeightsArgs, ViewAxis};
use crate::contact_sheet::{ORIGINAL, tile_size};
use crate::error::CliResult;
use crate::output::StagedOutput;
use crate::render::sheet::{SHEET_BACKGROUND, Sheet, TILE_BACKGROUND};
use crate::render::{Image, Rgb, View, aspect_ratio, bounding_box, render_mesh_with};

/// The lighter squares of the rest row's checkerboard (the darker ones are
/// [`ORIGINAL`]).
const CHECKER: Rgb = [195, 203, 215];
/// Colour of a triangle whose edges kept their lengths.
const UNCHANGED: Rgb = [205, 210, 220];
/// Colour of a triangle whose edges changed length by [`SATURATION`] or more.
const STRETCHED: Rgb = [215, 35, 25];
/// Relative edge-length change drawn fully [`STRETCHED`].
const SATURATION: f64 = 0.05;
/// Caption text: colour, font scale, line height and margin in pixels.
const INK: Rgb = [30, 30, 30];
const CAPTION_SCALE: i64 = 2;
const LINE: usize = 20;
const MARGIN: usize = 8;

pub fn run(args: &CompareWeightsArgs) -> CliResult<()> {
    let cmp = WeightingComparison::default();
    let seq = Arc::new(cmp.sequence()?);
    say!(
        "bending bar: {} vertices, {} frames; frame {} rotated by {} degrees about its centroid and moved by {:?}",
        seq.n_vertices(),
        seq.n_frames(),
        cmp.key_frame,
        cmp.rotation_degrees,
        cmp.translation
    );
    let mut runs = Vec::new();
    for weighting in WeightingComparison::weightings() {
        let run = cmp.run(&seq, weighting)?;
        say!(
            "  {:<30} mean relative edge-length distortion {:.5}  ({} iterations{})",
            label(&weighting),
            run.distortion,
            run.stats.iterations,
            if run.stats.converged {
                ""
            } else {
                ", iteration limit reached"
            }
        );
        runs.push(run);
    }
    let picture = picture(&cmp, &seq, &runs);
    let mut out = StagedOutput::new();
    out.create_dir(&args.out)?;
    let path = args.out.join("compare-weights.png");
    out.write(&path, &picture.to_png())?;
    out.commit()?;
    say!(
        "distortion: mean over all edges and all frames but the key frame of |l' - l| / l \
         (l rest length, l' edited length)"
    );
    say!(
        "wrote {} ({} x {} px): rows rest / one per weighting, columns frames 0..{}",
        path.display(),
        picture.width,
        picture.height,
        seq.n_frames() - 1
    );
    Ok(())
}

/// How a weighting is named in the picture and on the terminal.
fn label(w: &Weighting) -> String {
    match w {
        Weighting::Dec => "dec (beta=1)".into(),
        Weighting::Uniform => "uniform".into(),
        Weighting::UniformGaussianTime { sigma, radius } => {
            format!("gaussian time (sigma={sigma}, r={radius})")
        }
    }
}

/// Per triangle of frame `k`: the mean over its three edges of `|l' - l| / l`.
fn triangle_distortion(seq: &MeshSequence, edited: &[Vec3], k: usize) -> Vec<f64> {
    let v = seq.n_vertices();
    let (rest, moved) = (seq.frame(k), &edited[k * v..(k + 1) * v]);
    let change = |a: u32, b: u32| {
        let (a, b) = (a as usize, b as usize);
        let l = norm(sub(rest[a], rest[b]));
        (norm(sub(moved[a], moved[b])) - l).abs() / l
    };
    seq.connectivity()
        .triangles()
        .iter()
        .map(|&[a, b, c]| (change(a, b) + change(b, c) + change(c, a)) / 3.0)
        .collect()
}

/// Colours of the bar's triangles that show its cells: the quads of the tube
/// (two triangles each, ring by ring, as [`BarShape::triangles`] lists them)
/// alternate between [`ORIGINAL`] and [`CHECKER`]; the caps are [`ORIGINAL`].
fn checkerboard(shape: &BarShape) -> impl Fn(usize) -> Rgb {
    let (na, tube) = (shape.n_around, 2 * shape.n_around * (shape.n_along - 1));
    move |t| {
        let (ring, j) = ((t / 2) / na, (t / 2) % na);
        if t < tube && (ring + j) % 2 == 1 {
            CHECKER
        } else {
            ORIGINAL
        }
    }
}

/// [`UNCHANGED`] to [`STRETCHED`], linearly in `d / SATURATION`.
fn heat(d: f64) -> Rgb {
    let t = (d / SATURATION).clamp(0.0, 1.0);
    std::array::from_fn(|c| {
        (UNCHANGED[c] as f64 + t * (STRETCHED[c] as f64 - UNCHANGED[c] as f64)).round() as u8
    })
}

/// The sheet (rest row, one row per weighting, a column per frame, one view
/// fitted to everything shown) with the caption below it.
fn picture(cmp: &WeightingComparison, seq: &MeshSequence, runs: &[ComparisonRun]) -> Image {
    let (v, n_frames) = (seq.n_vertices(), seq.n_frames());
    let shown = std::iter::once(seq.positions())
        .chain(runs.iter().map(|r| r.positions.as_slice()))
        .flat_map(|p| p.chunks_exact(v));
    let bbox = bounding_box(shown);
    let (width, height) = tile_size(aspect_ratio(ViewAxis::Z, bbox));
    let view = View::fit(ViewAxis::Z, bbox, width, height);
    let triangles = seq.connectivity().triangles();
    let checker = checkerboard(&cmp.shape);
    let mut tiles = vec![
        (0..n_frames)
            .map(|k| render_mesh_with(seq.frame(k), triangles, &view, &checker, TILE_BACKGROUND))
            .collect::<Vec<_>>(),
    ];
    for run in runs {
        tiles.push(
            (0..n_frames)
                .map(|k| {
                    let d = triangle_distortion(seq, &run.positions, k);
                    let frame = &run.positions[k * v..(k + 1) * v];
                    render_mesh_with(frame, triangles, &view, |t| heat(d[t]), TILE_BACKGROUND)
                })
                .collect(),
        );
    }
    let row_labels = std::iter::once("rest".to_string())
        .chain(runs.iter().map(|r| match r.weighting {
            Weighting::Dec => "dec".to_string(),
            Weighting::Uniform => "uniform".to_string(),
            Weighting::UniformGaussianTime { .. } => "gaussian".to_string(),
        }))
        .collect();
    let column_labels = (0..n_frames)
        .map(|k| {
            if k == cmp.key_frame {
                format!("key {k}")
            } else {
                format!("{k}")
            }
        })
        .collect();
    let sheet = Sheet {
        row_labels,
        column_labels,
        tiles,
    }
    .compose();
    let caption = caption(cmp, seq, runs);
    let mut img = Image::new(
        sheet.width,
        sheet.height + caption.len() * LINE + MARGIN,
        SHEET_BACKGROUND,
    );
    img.blit(&sheet, 0, 0);
    for (n, line) in caption.iter().enumerate() {
        let y = sheet.height + MARGIN / 2 + n * LINE;
        img.text(MARGIN as i64, y as i64, line, CAPTION_SCALE, INK);
    }
    img
}

/// The caption lines (the 5x7 font has lowercase letters, digits and a few
/// signs only).
fn caption(cmp: &WeightingComparison, seq: &MeshSequence, runs: &[ComparisonRun]) -> Vec<String> {
    let grading = match cmp.shape.tessellation {
        BarTessellation::Uniform => "evenly spaced cells".to_string(),
        BarTessellation::Graded { along, around } => {
            format!("cells graded {along}:1 along and {around}:1 around")
        }
    };
    let scores = runs
        .iter()
        .map(|r| format!("{} {:.5}", label(&r.weighting), r.distortion))
        .collect::<Vec<_>>()
        .join("    ");
    vec![
        format!(
            "bending bar, {} vertices, {} frames, {grading}. frame {} (key) rotated by {} deg and moved right by {}.",
            seq.n_vertices(),
            seq.n_frames(),
            cmp.key_frame,
            cmp.rotation_degrees,
            cmp.translation[0]
        ),
        format!(
            "colour: relative edge-length change per triangle, grey 0 to red {SATURATION} or more."
        ),
        "mean relative edge-length distortion, all edges of all frames but the key frame:".into(),
        scores,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heat_runs_from_unchanged_to_stretched() {
        assert_eq!(heat(0.0), UNCHANGED);
        assert_eq!(heat(SATURATION), STRETCHED);
        assert_eq!(heat(1.0), STRETCHED);
        let mid = heat(SATURATION / 2.0);
        assert!(mid[0] > UNCHANGED[0] && mid[2] < UNCHANGED[2]);
    }
}
