//! One module per subcommand.

mod compare_weights;
mod demo;
mod edit;
mod filter;
mod info;
mod laplacian;
mod smooth;
mod smoothing_quality;
mod spectrum;

use crate::cli::{Cli, Command};
use crate::error::CliResult;

/// Runs the parsed command line.
pub fn run(cli: Cli) -> CliResult<()> {
    match cli.command {
        Command::Demo(args) => demo::run(&args),
        Command::Edit(args) => edit::run(&args),
        Command::Laplacian(args) => laplacian::run(&args),
        Command::Info(args) => info::run(&args),
        Command::Smooth(args) => smooth::run(&args),
        Command::CompareWeights(args) => compare_weights::run(&args),
        Command::Spectrum(args) => spectrum::run(&args),
        Command::Filter(args) => filter::run(&args),
        Command::SmoothingQuality(args) => smoothing_quality::run(&args),
    }
}

/// `[x, y, z]` with 6 significant digits, for printing.
pub fn fmt_point(p: [f64; 3]) -> String {
    format!("[{:.6}, {:.6}, {:.6}]", p[0], p[1], p[2])
}
