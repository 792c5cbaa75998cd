//! What the eigenpairs are used for: projection coefficients
//! `c = Phi^T M x`, reconstruction `Phi c`, spectral filtering
//! `sum_i g(lambda_i) phi_i phi_i^T M x` and the space-time heat-kernel
//! signature `HKS(u, t) = sum_i exp(-lambda_i t) phi_i(u)^2`.

use super::Spectrum;
use super::basis::{gram, times};
use crate::error::{Error, ErrorKind, Result};

fn mismatch(what: &str, got: usize, want: usize) -> Error {
    Error::new(
        ErrorKind::DimensionMismatch,
        format!("{what} has {got} entries, expected {want}"),
    )
}

impl Spectrum {
    /// Projection coefficients `C = Phi^T M X` of `ncols` signals: `x` is
    /// column-major `n x ncols` (e.g. the positions as 3 columns `x, y, z`
    /// over the unknowns `k*V + i`); the result is column-major `k x ncols`.
    pub fn coefficients(&self, x: &[f64], ncols: usize) -> Result<Vec<f64>> {
        let want = crate::error::checked_mul(self.n(), ncols, "n * ncols")?;
        if x.len() != want {
            return Err(mismatch("signal", x.len(), want));
        }
        Ok(gram(&self.mass, &self.eigenvectors, self.k(), x, ncols))
    }

    /// Reconstruction `X = Phi C` from coefficients `c` (column-major
    /// `k x ncols`); the result is column-major `n x ncols`.
    pub fn reconstruct(&self, c: &[f64], ncols: usize) -> Result<Vec<f64>> {
        let want = crate::error::checked_mul(self.k(), ncols, "k * ncols")?;
        if c.len() != want {
            return Err(mismatch("coefficients", c.len(), want));
        }
        Ok(times(self.n(), &self.eigenvectors, self.k(), c, ncols))
    }

    /// Spectral filter `Y = sum_i gain[i] phi_i phi_i^T M X` of `ncols`
    /// signals (`x`: column-major `n x ncols`, `gain`: `k` finite values, one
    /// per eigenvalue, e.g. `1` below a cut-off and `0` above for a
    /// low-pass). With all gains 1 it is the M-orthogonal projection onto
    /// the span of the eigenvectors.
    pub fn filter(&self, x: &[f64], ncols: usize, gain: &[f64]) -> Result<Vec<f64>> {
        if gain.len() != self.k() {
            return Err(mismatch("gain", gain.len(), self.k()));
        }
        if let Some(i) = gain.iter().position(|g| !g.is_finite()) {
            return Err(Error::invalid_argument(format!(
                "gain[{i}] must be finite, got {}",
                gain[i]
            )));
        }
        let mut c = self.coefficients(x, ncols)?;
        let k = self.k();
        for col in c.chunks_exact_mut(k.max(1)) {
            for (ci, g) in col.iter_mut().zip(gain) {
                *ci *= g;
            }
        }
        self.reconstruct(&c, ncols)
    }

    /// Heat-kernel signature `HKS(u, t) = sum_i exp(-lambda_i t) phi_i(u)^2`
    /// for every unknown `u` (vertex-frame `k*V + i`) and each time in
    /// `times` (finite, `>= 0`; units of squared length): column-major
    /// `n x times.len()`. Eigenvalues below zero by rounding count as zero.
    pub fn heat_kernel_signature(&self, times: &[f64]) -> Result<Vec<f64>> {
        if let Some(j) = times.iter().position(|t| !(t.is_finite() && *t >= 0.0)) {
            return Err(Error::invalid_argument(format!(
                "times[{j}] must be finite and >= 0, got {}",
                times[j]
            )));
        }
        let n = self.n();
        let mut out =
            crate::error::try_vec(crate::error::checked_mul(n, times.len(), "n * times")?, 0.0)?;
        for (j, &t) in times.iter().enumerate() {
            let col = &mut out[j * n..(j + 1) * n];
            for (i, &lam) in self.eigenvalues.iter().enumerate() {
                let w = (-lam.max(0.0) * t).exp();
                let phi = &self.eigenvectors[i * n..(i + 1) * n];
                for (o, &p) in col.iter_mut().zip(phi) {
                    *o += w * p * p;
                }
            }
        }
        Ok(out)
    }
}
