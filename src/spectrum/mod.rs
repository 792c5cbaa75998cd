//! Space-time harmonics: the `k` smallest generalised eigenpairs of the
//! operator, `-W phi = lambda M phi` (`lambda >= 0`, `phi^T M phi = 1`), and
//! what they are used for — spectral filtering, the heat-kernel signature,
//! projection coefficients and reconstruction.
//!
//! ## Method
//!
//! Shift-invert with a shift `sigma < 0`: the library's own [`Factor`] of
//! `A = -sigma M - W` (positive definite for `sigma < 0`) gives the operator
//! `T = A^-1 M`, self-adjoint in the mass inner product, with eigenvalues
//! `theta = 1 / (lambda - sigma)`: the smallest `lambda` are the largest
//! `theta`. A thick-restart block Lanczos iteration runs on `T`
//! (`lanczos.rs`): each step solves one block of `b` columns at once, the new
//! block is M-orthogonalised against everything kept (two passes of block
//! Gram–Schmidt), the Rayleigh–Ritz matrix `V^T M T V` is formed explicitly,
//! converged Ritz vectors are locked (deflated) at restarts, and the best
//! unconverged ones are kept as the restarted basis.
//!
//! The kernel of `W` (one constant per connected component of its graph of
//! non-zero entries) is known exactly; its M-normalised indicator vectors
//! are locked from the start, so the kernel is always complete, whatever the
//! block size.
//!
//! ## Convergence
//!
//! A pair `(lambda, phi)` with `phi^T M phi = 1` has converged when its true
//! residual satisfies
//!
//! `||(-W - lambda M) phi||_{M^-1} <= tol * lambda_bound`,
//!
//! where `||r||_{M^-1} = sqrt(sum_u r_u^2 / m_u)` (the residual of
//! `M^-1 (-W) phi = lambda phi` in the mass norm) and
//! `lambda_bound = max_u sum_v |W_uv| / m_u` is the Gershgorin bound on the
//! largest eigenvalue `lambda_max`. During the iteration the Lanczos
//! relation gives this residual for every Ritz pair without forming it; the
//! true residuals are computed again from the returned pairs and reported
//! ([`SpectrumReport::residuals`]). The returned pairs come from a final
//! Rayleigh–Ritz step with `-W` itself on the converged vectors.

mod basis;
mod lanczos;
mod uses;

use crate::error::{Error, ErrorKind, Result};
use crate::factor::{FactorOptions, FactorProgress};
use crate::operator::Laplacian;
use crate::sparse::CsrMatrix;

/// Default relative residual tolerance (see the module documentation).
pub const DEFAULT_SPECTRUM_TOLERANCE: f64 = 1e-10;
/// Default number of columns solved per Lanczos step.
pub const DEFAULT_BLOCK_SIZE: usize = 4;
/// Default limit on thick restarts.
pub const DEFAULT_MAX_RESTARTS: usize = 200;
/// The default shift is `-DEFAULT_SHIFT_SCALE * lambda_bound`.
pub const DEFAULT_SHIFT_SCALE: f64 = 1e-6;

/// Options of [`Spectrum::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectrumOptions {
    /// Number of eigenpairs wanted: `1 <= k`, and `k + 3 * block_size < n`.
    pub k: usize,
    /// The shift: finite and `< 0` (the matrix `-W - sigma M` is factorised
    /// by Cholesky, so the shift must lie below the spectrum). `None`:
    /// `-1e-6 * lambda_bound` ([`DEFAULT_SHIFT_SCALE`]).
    pub sigma: Option<f64>,
    /// Relative residual tolerance: finite, `0 < tol < 1` (default 1e-10).
    pub tolerance: f64,
    /// Columns per block solve, `>= 1` (default 4).
    pub block_size: usize,
    /// Thick restarts allowed before giving up (default 200).
    pub max_restarts: usize,
    /// How the shift-invert matrix is factorised.
    pub factor: FactorOptions,
}

impl Default for SpectrumOptions {
    fn default() -> Self {
        SpectrumOptions {
            k: 10,
            sigma: None,
            tolerance: DEFAULT_SPECTRUM_TOLERANCE,
            block_size: DEFAULT_BLOCK_SIZE,
            max_restarts: DEFAULT_MAX_RESTARTS,
            factor: FactorOptions::default(),
        }
    }
}

impl SpectrumOptions {
    /// Checks the options for a problem of `n` unknowns; errors are
    /// [`ErrorKind::InvalidArgument`] naming the option and its value.
    pub fn validate(&self, n: usize) -> Result<()> {
        if self.k == 0 {
            return Err(Error::invalid_argument("k must be >= 1, got 0"));
        }
        if self.block_size == 0 {
            return Err(Error::invalid_argument("block_size must be >= 1, got 0"));
        }
        if !(self.tolerance.is_finite() && self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(Error::invalid_argument(format!(
                "tolerance must be finite, > 0 and < 1, got {}",
                self.tolerance
            )));
        }
        if let Some(s) = self.sigma
            && !(s.is_finite() && s < 0.0)
        {
            return Err(Error::invalid_argument(format!(
                "sigma must be finite and < 0 (-W - sigma M is factorised by Cholesky), got {s}"
            )));
        }
        let need = self
            .block_size
            .checked_mul(3)
            .and_then(|b| b.checked_add(self.k))
            .ok_or_else(|| Error::invalid_argument("k + 3 * block_size overflows"))?;
        if need >= n {
            return Err(Error::invalid_argument(format!(
                "k + 3 * block_size = {} + 3 * {} must be < n = {n} (use a dense solver \
                 for so small a problem)",
                self.k, self.block_size
            )));
        }
        Ok(())
    }
}

/// Reported to the progress callback while the shifted matrix is
/// factorised (with [`factor`](Self::factor) set) and after every block step;
/// returning `false` cancels ([`ErrorKind::Cancelled`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpectrumProgress {
    /// `Some` while `-W - sigma M` is factorised (before the first block
    /// step): the factorisation's stage and units, reported as
    /// [`Factor::new_with_progress`](crate::Factor::new_with_progress)
    /// reports them; `steps`, `restarts` and `solves` are then 0 and
    /// `converged` counts the kernel's exact pairs. `None` after a block step.
    pub factor: Option<FactorProgress>,
    /// Block Lanczos steps done.
    pub steps: usize,
    /// Thick restarts done.
    pub restarts: usize,
    /// Columns solved with the factor so far.
    pub solves: usize,
    /// Wanted pairs converged (locked or passing the residual bound).
    pub converged: usize,
    /// Pairs wanted (`k`).
    pub wanted: usize,
}

/// What a computation did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SpectrumReport {
    /// Whether all `k` pairs met the tolerance on their true residual
    /// recomputed from the returned pairs (the iteration stops on the same
    /// residual taken from the Lanczos relation, so this is false only when
    /// rounding separates the two).
    pub converged: bool,
    /// Block Lanczos steps.
    pub steps: usize,
    /// Thick restarts.
    pub restarts: usize,
    /// Columns solved with the factor (one block step solves `block_size`).
    pub solves: usize,
    /// The shift used.
    pub sigma: f64,
    /// `lambda_bound = max_u sum_v |W_uv| / m_u` (>= `lambda_max`).
    pub lambda_bound: f64,
    /// Dimension of the kernel of `W` (connected components of its graph).
    pub kernel_dimension: usize,
    /// True relative residual of each returned pair,
    /// `||(-W - lambda M) phi||_{M^-1} / lambda_bound`.
    pub residuals: Vec<f64>,
    /// `max |Phi^T M Phi - I|` over all entries.
    pub orthonormality_error: f64,
    /// Seconds factorising `-W - sigma M`.
    pub factor_seconds: f64,
    /// Seconds in triangular solves.
    pub solve_seconds: f64,
    /// Seconds in orthogonalisation, Rayleigh–Ritz and restarts.
    pub basis_seconds: f64,
    /// Seconds in the final Rayleigh–Ritz step and residuals.
    pub final_seconds: f64,
    /// Total seconds.
    pub total_seconds: f64,
}

/// The `k` smallest eigenpairs of `-W phi = lambda M phi`.
///
/// Shapes: `n` unknowns (`V*K` for an operator); eigenvalues ascending,
/// eigenvectors column-major `n x k`, M-orthonormal.
#[derive(Debug, Clone)]
pub struct Spectrum {
    n_vertices: Option<usize>,
    eigenvalues: Vec<f64>,
    eigenvectors: Vec<f64>,
    mass: Vec<f64>,
    report: SpectrumReport,
}

impl Spectrum {
    /// The `k` smallest eigenpairs of an operator's `-W phi = lambda M phi`.
    ///
    /// `progress` is called sequentially on the calling thread: through the
    /// factorisation of `-W - sigma M` (each of its reports, with
    /// [`SpectrumProgress::factor`] set), then after every block step;
    /// returning `false` at any of them cancels.
    ///
    /// Errors: [`ErrorKind::InvalidArgument`] for bad options
    /// ([`SpectrumOptions::validate`]) or a zero mass (naming frame and
    /// vertex); [`ErrorKind::Cancelled`] when `progress` returns `false`;
    /// [`ErrorKind::NotConverged`] past `max_restarts`; the factorisation's
    /// errors.
    pub fn new(
        laplacian: &Laplacian,
        options: &SpectrumOptions,
        progress: Option<&mut dyn FnMut(SpectrumProgress) -> bool>,
    ) -> Result<Spectrum> {
        let v = laplacian.sequence().n_vertices();
        Self::from_matrices(
            laplacian.stiffness(),
            laplacian.mass(),
            Some(v),
            options,
            progress,
        )
    }

    /// The same for any symmetric negative semi-definite `stiffness` (`n x n`)
    /// and positive diagonal `mass` (`n` entries); `n_vertices` (when the
    /// unknowns are frame-major `k*V + i`) lets errors name frame and vertex.
    pub fn from_matrices(
        stiffness: &CsrMatrix,
        mass: &[f64],
        n_vertices: Option<usize>,
        options: &SpectrumOptions,
        progress: Option<&mut dyn FnMut(SpectrumProgress) -> bool>,
    ) -> Result<Spectrum> {
        let n = stiffness.n();
        if mass.len() != n {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!("mass has {} entries, expected {n}", mass.len()),
            ));
        }
        if let Some(v) = n_vertices
            && (v == 0 || n % v != 0)
        {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!("n_vertices = {v} does not divide the stiffness size {n}"),
            ));
        }
        options.validate(n)?;
        if let Some(u) = mass.iter().position(|m| !(m.is_finite() && *m > 0.0)) {
            let at = match n_vertices {
                Some(v) => format!("unknown {u} (frame {}, vertex {})", u / v, u % v),
                None => format!("unknown {u}"),
            };
            return Err(Error::invalid_argument(format!(
                "the mass of {at} is {}; the spectrum needs a positive mass everywhere",
                mass[u]
            )));
        }
        let out = lanczos::run(stiffness, mass, n_vertices, options, progress)?;
        Ok(Spectrum {
            n_vertices,
            eigenvalues: out.eigenvalues,
            eigenvectors: out.eigenvectors,
            mass: mass.to_vec(),
            report: out.report,
        })
    }

    /// Number of unknowns `n`.
    pub fn n(&self) -> usize {
        self.mass.len()
    }

    /// Number of pairs `k`.
    pub fn k(&self) -> usize {
        self.eigenvalues.len()
    }

    /// `V` when the unknowns are frame-major.
    pub fn n_vertices(&self) -> Option<usize> {
        self.n_vertices
    }

    /// The eigenvalues `lambda_0 <= ... <= lambda_{k-1}` (units of `W / M`:
    /// inverse squared length).
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }

    /// The eigenvectors, column-major `n x k`, M-orthonormal.
    pub fn eigenvectors(&self) -> &[f64] {
        &self.eigenvectors
    }

    /// Eigenvector `i` (`n` entries).
    ///
    /// # Panics
    /// If `i >= k`.
    pub fn eigenvector(&self, i: usize) -> &[f64] {
        let n = self.n();
        &self.eigenvectors[i * n..(i + 1) * n]
    }

    /// The mass `M` it was computed with (`n` entries).
    pub fn mass(&self) -> &[f64] {
        &self.mass
    }

    /// What the computation did.
    pub fn report(&self) -> &SpectrumReport {
        &self.report
    }
}
