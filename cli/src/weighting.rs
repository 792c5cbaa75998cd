//! The `--weighting`, `--sigma` and `--radius` flags as a library
//! [`Weighting`], and the names the tool prints for them.

use meshseq::Weighting;
use meshseq::{DEFAULT_GAUSSIAN_RADIUS, DEFAULT_GAUSSIAN_SIGMA};

use crate::cli::{WeightingArg, WeightingArgs};
use crate::error::{CliError, CliResult};

impl WeightingArgs {
    /// The weighting the flags ask for. `--sigma` and `--radius` belong to
    /// `--weighting uniform-gaussian-time` (defaults
    /// [`DEFAULT_GAUSSIAN_SIGMA`], [`DEFAULT_GAUSSIAN_RADIUS`]); with another
    /// weighting they are a usage error rather than silently ignored.
    pub fn weighting(&self) -> CliResult<Weighting> {
        match self.weighting {
            WeightingArg::UniformGaussianTime => Ok(Weighting::UniformGaussianTime {
                sigma: self.sigma.unwrap_or(DEFAULT_GAUSSIAN_SIGMA),
                radius: self.radius.unwrap_or(DEFAULT_GAUSSIAN_RADIUS),
            }),
            other => {
                if let Some(flag) = [
                    ("--sigma", self.sigma.is_some()),
                    ("--radius", self.radius.is_some()),
                ]
                .iter()
                .find_map(|&(flag, given)| given.then_some(flag))
                {
                    return Err(CliError::usage(format!(
                        "{flag} applies only to --weighting uniform-gaussian-time"
                    )));
                }
                Ok(match other {
                    WeightingArg::Dec => Weighting::Dec,
                    _ => Weighting::Uniform,
                })
            }
        }
    }
}

/// `dec`, `uniform` or `uniform-gaussian-time sigma=S radius=R`, for reports.
pub fn describe(w: &Weighting) -> String {
    match w {
        Weighting::Dec => "dec".into(),
        Weighting::Uniform => "uniform".into(),
        Weighting::UniformGaussianTime { sigma, radius } => {
            format!("uniform-gaussian-time sigma={sigma} radius={radius}")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(weighting: WeightingArg, sigma: Option<f64>, radius: Option<usize>) -> WeightingArgs {
        WeightingArgs {
            weighting,
            sigma,
            radius,
        }
    }

    #[test]
    fn flags_become_weightings() {
        assert_eq!(
            args(WeightingArg::Dec, None, None).weighting().unwrap(),
            Weighting::Dec
        );
        assert_eq!(
            args(WeightingArg::UniformGaussianTime, None, Some(3))
                .weighting()
                .unwrap(),
            Weighting::UniformGaussianTime {
                sigma: DEFAULT_GAUSSIAN_SIGMA,
                radius: 3
            }
        );
        let e = args(WeightingArg::Uniform, Some(2.0), None)
            .weighting()
            .unwrap_err();
        assert_eq!(e.code(), crate::error::EXIT_USAGE);
        assert!(e.to_string().contains("--sigma"), "{e}");
    }
}
