//! The command line (clap derive): subcommands and their arguments.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// Space-time Laplacian and space-time ARAP editing of triangle-mesh animations.
///
/// A sequence is a folder of OBJ files (one per frame, sorted by name, all
/// with the same vertex order and faces), or a rest OBJ plus a point cache
/// (MDD or PC2).
#[derive(Debug, Parser)]
#[command(name = "meshseq", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Edit a procedural bending bar with several beta values and show the effect
    /// (no input files needed).
    Demo(DemoArgs),
    /// Apply a space-time ARAP edit to an OBJ sequence.
    Edit(EditArgs),
    /// Write the space-time Laplacian of an OBJ sequence in Matrix Market format.
    Laplacian(LaplacianArgs),
    /// Counts, validation, bounding box and motion of an OBJ sequence.
    Info(InfoArgs),
    /// Space-time smoothing of an OBJ sequence: (M - t W) X' = M X per coordinate,
    /// t = strength x (mean edge length)^2.
    Smooth(SmoothArgs),
    /// The paper's Fig. 4: one edit of an unevenly tessellated bending bar with
    /// each weighting scheme, side by side, with the edge-length distortion of
    /// each (no input files needed).
    CompareWeights(CompareWeightsArgs),
    /// The smallest eigenpairs of the space-time operator (-W phi = lambda M phi):
    /// eigenvalues, eigenvectors, a picture of the harmonics and a report.
    Spectrum(SpectrumArgs),
    /// Low-pass an OBJ sequence's positions with the space-time harmonics:
    /// keep the components on the eigenpairs below a cut-off.
    Filter(FilterArgs),
    /// The smoothing quality benchmark: clean sequences plus noise, smoothed by
    /// space-time smoothing and by per-frame fairing, a temporal Gaussian and
    /// both, each at its best grid point; RMS error to the clean sequence.
    SmoothingQuality(SmoothingQualityArgs),
}

#[derive(Debug, clap::Args)]
pub struct SmoothingQualityArgs {
    /// Folder holding the sequence folders named by --cases.
    #[arg(long, value_name = "DIR")]
    pub data: PathBuf,
    /// Sequences, each NAME or NAME:FRAMES (the first FRAMES frames of
    /// DATA/NAME); "bar" is the procedural bending bar (24 frames).
    #[arg(
        long,
        value_name = "CASE,...",
        value_delimiter = ',',
        default_value = "bar,elastic-cow,samba:10,horse-gallop:10"
    )]
    pub cases: Vec<String>,
    /// Corruptions, each MODEL:LEVEL (iid, normals or rigid; level in mean edge lengths).
    #[arg(
        long,
        value_name = "MODEL:LEVEL,...",
        value_delimiter = ',',
        default_value = "iid:0.1,iid:0.3,normals:0.3,rigid:0.3"
    )]
    pub noise: Vec<String>,
    /// Space-time strengths.
    #[arg(
        long,
        value_name = "S,...",
        value_delimiter = ',',
        default_value = "0.02,0.05,0.1"
    )]
    pub strengths: Vec<f64>,
    /// Space-time relative betas (beta = B (l / dt)^2).
    #[arg(
        long,
        value_name = "B,...",
        value_delimiter = ',',
        default_value = "0.1,1"
    )]
    pub betas: Vec<f64>,
    /// Steps 1..=N of both implicit methods.
    #[arg(long, value_name = "N", default_value_t = 4)]
    pub steps: usize,
    /// Per-frame fairing strengths.
    #[arg(
        long,
        value_name = "S,...",
        value_delimiter = ',',
        default_value = "0.01,0.02,0.05,0.1,0.2,0.35,0.5,1"
    )]
    pub fairing_strengths: Vec<f64>,
    /// Temporal Gaussian sigmas, in frames.
    #[arg(
        long,
        value_name = "SIGMA,...",
        value_delimiter = ',',
        default_value = "0.3,0.4,0.5,0.75,1,1.5,2,3,4"
    )]
    pub sigmas: Vec<f64>,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Write every result (all grid points, all step times) to this JSON file.
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct FilterArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
    /// With --cache: also write the filtered frames as OBJ files (the
    /// filtered cache, in the input's format, is always written).
    #[arg(long)]
    pub obj_frames: bool,
    /// Number of eigenpairs computed (>= 1).
    #[arg(long, value_name = "K")]
    pub k: usize,
    /// Keep the pairs with eigenvalue <= LAMBDA (default: all K).
    #[arg(long, value_name = "LAMBDA")]
    pub cutoff: Option<f64>,
    /// Time scale of the space-time metric, > 0.
    #[arg(long, value_name = "B", default_value_t = 1.0, value_parser = parse_beta, allow_negative_numbers = true)]
    pub beta: f64,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// View direction of the contact sheet (looking along -AXIS).
    #[arg(long, value_enum, default_value_t = ViewAxis::Z)]
    pub view: ViewAxis,
    #[command(flatten)]
    pub degenerate: DegenerateArgs,
}

#[derive(Debug, clap::Args)]
pub struct SpectrumArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
    /// Number of eigenpairs (>= 1).
    #[arg(long, value_name = "K")]
    pub k: usize,
    /// Time scale of the space-time metric, > 0.
    #[arg(long, value_name = "B", default_value_t = 1.0, value_parser = parse_beta, allow_negative_numbers = true)]
    pub beta: f64,
    /// Shift of the shift-invert solver, < 0 (default -1e-6 times the bound on
    /// the largest eigenvalue).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Relative residual tolerance (default 1e-10).
    #[arg(long, value_name = "TOL")]
    pub tolerance: Option<f64>,
    /// Columns per block solve (default 4).
    #[arg(long, value_name = "B")]
    pub block_size: Option<usize>,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// View direction of the picture (looking along -AXIS).
    #[arg(long, value_enum, default_value_t = ViewAxis::Z)]
    pub view: ViewAxis,
    #[command(flatten)]
    pub degenerate: DegenerateArgs,
}

#[derive(Debug, clap::Args)]
pub struct CompareWeightsArgs {
    /// Output folder (created if missing); the picture is compare-weights.png.
    #[arg(long, value_name = "DIR", default_value = "compare-weights-out")]
    pub out: PathBuf,
}

/// The weighting scheme of the space-time operator and its parameters.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct WeightingArgs {
    /// Weights of the space-time operator: dec (the paper's dual cells), uniform
    /// (every edge 1, mass 1; Yang et al. 2014) or uniform-gaussian-time (uniform
    /// in space, Gaussian in time over several frames; Le Naour et al. 2013).
    #[arg(long, value_enum, default_value_t = WeightingArg::Dec)]
    pub weighting: WeightingArg,
    /// Width of the Gaussian temporal weights, in frames (> 0; default 1). Only
    /// with --weighting uniform-gaussian-time.
    #[arg(long, value_name = "FRAMES", value_parser = parse_sigma, allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Temporal band radius: vertices are joined to themselves up to this many
    /// frames away (>= 1; default 2). Only with --weighting uniform-gaussian-time.
    #[arg(long, value_name = "FRAMES", value_parser = parse_radius, allow_negative_numbers = true)]
    pub radius: Option<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum WeightingArg {
    Dec,
    Uniform,
    UniformGaussianTime,
}

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder.
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
}

#[derive(Debug, clap::Args)]
pub struct EditArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
    /// With --cache: also write the edited frames as OBJ files (the edited
    /// cache, in the input's format, is always written).
    #[arg(long)]
    pub obj_frames: bool,
    /// The edit file (JSON; see the README).
    #[arg(long, value_name = "EDIT.json")]
    pub edit: PathBuf,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Time scale of the space-time metric (overrides the edit file).
    #[arg(long, value_name = "B", value_parser = parse_beta, allow_negative_numbers = true)]
    pub beta: Option<f64>,
    /// Dimensionless time scale R: beta = R * (mean edge length / mean frame
    /// interval)^2 of the sequence, the same in any unit (overrides --beta and
    /// the edit file's beta).
    #[arg(long, value_name = "R", value_parser = parse_beta, allow_negative_numbers = true, conflicts_with = "beta")]
    pub beta_relative: Option<f64>,
    /// Frame window K0:K1, inclusive (overrides the edit file).
    #[arg(long, value_name = "K0:K1", value_parser = parse_window)]
    pub window: Option<(usize, usize)>,
    /// Do not anchor the window's first and last frames at rest (lets the edit
    /// propagate through the whole window).
    #[arg(long)]
    pub no_temporal_anchors: bool,
    /// Time coordinate: solved and discarded (free) or held at rest (fixed).
    #[arg(long, value_enum)]
    pub time: Option<TimeArg>,
    /// Iteration limit of the ARAP solver (overrides the edit file).
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// History of the Anderson acceleration of the ARAP iteration (default
    /// 5; 0: the plain local/global iteration).
    #[arg(long, value_name = "M")]
    pub anderson: Option<usize>,
    /// Stop when no coordinate moved by more than T times the rest
    /// bounding-box diagonal in an iteration (default 1e-3). This bounds the
    /// last step, not the distance from the converged edit, which can be tens
    /// of times larger: lower it when accuracy matters.
    #[arg(long, value_name = "T", value_parser = parse_tolerance, allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
    /// Also stop when the penalised objective decreased by less than this
    /// fraction of its value over an iteration (default 1e-5; 0 turns this
    /// rule off).
    #[arg(long, value_name = "T", value_parser = parse_tolerance, allow_negative_numbers = true)]
    pub objective_tolerance: Option<f64>,
    /// View direction of the contact sheet (looking along -AXIS).
    #[arg(long, value_enum, default_value_t = ViewAxis::Z)]
    pub view: ViewAxis,
    #[command(flatten)]
    pub weighting: WeightingArgs,
    #[command(flatten)]
    pub degenerate: DegenerateArgs,
}

#[derive(Debug, clap::Args)]
pub struct LaplacianArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
    /// Time scale of the space-time metric, > 0.
    #[arg(long, value_name = "B", value_parser = parse_beta, allow_negative_numbers = true)]
    pub beta: f64,
    /// Which matrix: stiffness W, symmetric Laplacian L = M^-1/2 W M^-1/2, or
    /// unsymmetrised Lu = M^-1 W.
    #[arg(long, value_enum, default_value_t = MatrixArg::W)]
    pub matrix: MatrixArg,
    /// Spatial dual cells.
    #[arg(long, value_enum, default_value_t = DualArg::Cotangent)]
    pub dual: DualArg,
    /// Output file (.mtx); the mass vector goes beside it as FILE.mass.mtx.
    #[arg(long, value_name = "FILE.mtx")]
    pub out: PathBuf,
    #[command(flatten)]
    pub weighting: WeightingArgs,
    #[command(flatten)]
    pub degenerate: DegenerateArgs,
}

#[derive(Debug, clap::Args)]
pub struct SmoothArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
    /// With --cache: also write the smoothed frames as OBJ files (the
    /// smoothed cache, in the input's format, is always written).
    #[arg(long)]
    pub obj_frames: bool,
    /// Dimensionless strength >= 0: t = strength x (mean edge length)^2.
    #[arg(long, value_name = "S", value_parser = parse_strength, allow_negative_numbers = true)]
    pub strength: f64,
    /// Time scale of the space-time metric, > 0.
    #[arg(long, value_name = "B", default_value_t = 1.0, value_parser = parse_beta, allow_negative_numbers = true)]
    pub beta: f64,
    /// Implicit steps (>= 1), the operator re-assembled on the current result
    /// before each step after the first.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = parse_iterations)]
    pub iterations: usize,
    /// Spatial dual cells of the operator.
    #[arg(long, value_enum, default_value_t = DualArg::Cotangent)]
    pub dual: DualArg,
    /// Rescale each frame to its input volume (closed meshes) or area (open meshes).
    #[arg(long)]
    pub restore_volume: bool,
    /// Frames held where they are, comma-separated (e.g. 0,12).
    #[arg(long, value_name = "K,K,...", value_delimiter = ',')]
    pub hold_frames: Vec<u32>,
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// View direction of the contact sheet (looking along -AXIS).
    #[arg(long, value_enum, default_value_t = ViewAxis::Z)]
    pub view: ViewAxis,
    #[command(flatten)]
    pub degenerate: DegenerateArgs,
}

/// What to do with degenerate triangles when building a sequence.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct DegenerateArgs {
    /// Triangles with zero area in a frame or collapsing between two frames:
    /// fail (a named error, default) or skip (zero weight in the operator).
    #[arg(long, value_enum, default_value_t = DegenerateArg::Fail)]
    pub degenerate: DegenerateArg,
}

impl DegenerateArgs {
    /// The library's policy.
    pub fn policy(&self) -> meshseq::DegeneratePolicy {
        match self.degenerate {
            DegenerateArg::Fail => meshseq::DegeneratePolicy::Fail,
            DegenerateArg::Skip => meshseq::DegeneratePolicy::Skip,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DegenerateArg {
    Fail,
    Skip,
}

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    #[command(flatten)]
    pub input: SequenceArgs,
}

/// The input sequence: a folder of OBJ frames, or a rest mesh and a point cache.
#[derive(Debug, Clone, clap::Args)]
pub struct SequenceArgs {
    /// Folder of OBJ frames (or give --rest and --cache instead).
    #[arg(required_unless_present = "cache", conflicts_with = "cache")]
    pub seq_dir: Option<PathBuf>,
    /// Rest mesh of a point cache (OBJ; its faces are used), with --cache.
    #[arg(long, value_name = "REST.obj", requires = "cache")]
    pub rest: Option<PathBuf>,
    /// Point cache of the rest mesh's vertices (.mdd or .pc2; frame times
    /// from the file), with --rest.
    #[arg(long, value_name = "FILE.mdd|FILE.pc2", requires = "rest")]
    pub cache: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TimeArg {
    Free,
    Fixed,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MatrixArg {
    #[value(name = "W")]
    W,
    #[value(name = "L")]
    L,
    #[value(name = "Lu")]
    Lu,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DualArg {
    Cotangent,
    Barycentric,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ViewAxis {
    X,
    Y,
    Z,
}

/// A finite beta > 0.
fn parse_beta(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(b) if b.is_finite() && b > 0.0 => Ok(b),
        Ok(b) => Err(format!("beta must be finite and > 0, got {b}")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// A finite tolerance >= 0.
fn parse_tolerance(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(x) => Err(format!("the tolerance must be finite and >= 0, got {x}")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// A finite strength >= 0.
fn parse_strength(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        Ok(x) => Err(format!("the strength must be finite and >= 0, got {x}")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// At least one step.
fn parse_iterations(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(n) if n >= 1 => Ok(n),
        Ok(_) => Err("the number of iterations must be >= 1".into()),
        Err(_) => Err(format!("'{s}' is not a whole number")),
    }
}

/// A finite sigma > 0 (frames).
fn parse_sigma(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => Ok(x),
        Ok(x) => Err(format!("sigma must be finite and > 0 (frames), got {x}")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

/// A band radius >= 1 (frames).
fn parse_radius(s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(r) if r >= 1 => Ok(r),
        Ok(_) => Err("the radius must be >= 1 (frames)".into()),
        Err(_) => Err(format!("'{s}' is not a whole number of frames")),
    }
}

/// `K0:K1` with `K0 <= K1`.
fn parse_window(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("'{s}' is not K0:K1"))?;
    let parse = |x: &str| {
        x.trim()
            .parse::<usize>()
            .map_err(|_| format!("'{x}' in '{s}' is not a frame index"))
    };
    let (k0, k1) = (parse(a)?, parse(b)?);
    if k0 > k1 {
        return Err(format!("window {k0}:{k1} ends before it starts"));
    }
    Ok((k0, k1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse() {
        assert_eq!(parse_window("6:18"), Ok((6, 18)));
        assert!(parse_window("6").is_err());
        assert!(parse_window("9:3").is_err());
        assert!(parse_window("a:3").is_err());
    }

    #[test]
    fn sigma_and_radius_parse() {
        assert_eq!(parse_sigma("0.5"), Ok(0.5));
        assert!(parse_sigma("0").is_err());
        assert!(parse_sigma("-1").is_err());
        assert!(parse_sigma("inf").is_err());
        assert_eq!(parse_radius("3"), Ok(3));
        assert!(parse_radius("0").is_err());
        assert!(parse_radius("1.5").is_err());
    }

    #[test]
    fn command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
