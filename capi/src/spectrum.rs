//! `meshseq_spectrum`: the k smallest eigenpairs of -W phi = lambda M phi of a
//! Laplacian (shift-invert block Lanczos), and what they are used for:
//! spectral filtering, the heat-kernel signature, projection coefficients.

use std::ffi::c_void;

use crate::boundary::{Handle, Opaque, call, call_on, null};
use crate::error::{Error, Result, checked_mul};
use crate::laplacian::meshseq_laplacian;
use crate::raw;
use crate::status::meshseq_status;
use crate::user_data::UserData;
use meshseq::{FactorStage, Spectrum, SpectrumOptions, SpectrumProgress};

/// Options of meshseq_spectrum_new(). Initialise with meshseq_spectrum_options_default(),
/// then change fields. Read during the call only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_spectrum_options {
    /// `sizeof(meshseq_spectrum_options)`, set by meshseq_spectrum_options_default().
    pub struct_size: usize,
    /// Number of eigenpairs wanted, >= 1, with k + 3 * block_size < n (default 10).
    pub k: usize,
    /// The shift: finite and < 0 (-W - sigma M is factorised by Cholesky), or 0 (default) for
    /// -1e-6 * lambda_bound, lambda_bound = max_u sum_v |W_uv| / m_u (>= the largest eigenvalue).
    /// Units of the eigenvalues (1 / length^2).
    pub sigma: f64,
    /// Relative residual tolerance, finite, 0 < tol < 1 (default 1e-10): a pair converges when
    /// ||(-W - lambda M) phi||_{M^-1} <= tol * lambda_bound with phi^T M phi = 1.
    pub tolerance: f64,
    /// Columns per block solve, >= 1 (default 4).
    pub block_size: usize,
    /// Thick restarts allowed; past it the call fails with MESHSEQ_ERR_NOT_CONVERGED
    /// (default 200).
    pub max_restarts: usize,
}

crate::versioned::versioned!(meshseq_spectrum_options {
    struct_size,
    k,
    sigma,
    tolerance,
    block_size,
    max_restarts
});

impl Default for meshseq_spectrum_options {
    fn default() -> Self {
        let d = SpectrumOptions::default();
        meshseq_spectrum_options {
            struct_size: std::mem::size_of::<Self>(),
            k: d.k,
            sigma: 0.0,
            tolerance: d.tolerance,
            block_size: d.block_size,
            max_restarts: d.max_restarts,
        }
    }
}

impl meshseq_spectrum_options {
    fn to_rust(self) -> SpectrumOptions {
        SpectrumOptions {
            k: self.k,
            sigma: (self.sigma != 0.0).then_some(self.sigma),
            tolerance: self.tolerance,
            block_size: self.block_size,
            max_restarts: self.max_restarts,
            ..SpectrumOptions::default()
        }
    }
}

/// meshseq_spectrum_progress.stage: the ordering and symbolic analysis of -W - sigma M
/// (`done` of `total` = 2, as MESHSEQ_FACTOR_STAGE_ANALYSIS).
pub const MESHSEQ_SPECTRUM_STAGE_ANALYSIS: u32 = 0;
/// meshseq_spectrum_progress.stage: its numeric factorisation (`done` of `total`, as
/// MESHSEQ_FACTOR_STAGE_NUMERIC).
pub const MESHSEQ_SPECTRUM_STAGE_NUMERIC: u32 = 1;
/// meshseq_spectrum_progress.stage: a block Lanczos step finished (`done` = `total` = 0).
pub const MESHSEQ_SPECTRUM_STAGE_ITERATION: u32 = 2;

/// Passed to the spectrum's progress callback through the factorisation of -W - sigma M
/// (stages MESHSEQ_SPECTRUM_STAGE_ANALYSIS, MESHSEQ_SPECTRUM_STAGE_NUMERIC; `steps`,
/// `restarts` and `solves` are then 0, `converged` counts the kernel's exact pairs) and
/// after every block step (MESHSEQ_SPECTRUM_STAGE_ITERATION); the pointer is valid during the
/// callback only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_spectrum_progress {
    /// Block Lanczos steps done.
    pub steps: usize,
    /// Thick restarts done.
    pub restarts: usize,
    /// Columns solved with the factor so far.
    pub solves: usize,
    /// Wanted pairs converged so far.
    pub converged: usize,
    /// Pairs wanted (k).
    pub wanted: usize,
    /// A MESHSEQ_SPECTRUM_STAGE_* value.
    pub stage: u32,
    /// Units of the factorisation stage done (0 after a block step).
    pub done: usize,
    /// Units of the factorisation stage in all (0 after a block step).
    pub total: usize,
}

/// Spectrum progress callback: return 0 to go on, any other value to cancel (the call then
/// returns MESHSEQ_ERR_CANCELLED). Called sequentially while meshseq_spectrum_new() runs, on the
/// calling thread or one of the library's worker threads; it must not unwind (no C++ throw).
pub type meshseq_spectrum_progress_fn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, progress: *const meshseq_spectrum_progress) -> i32,
>;

/// What meshseq_spectrum_new() did. Initialise `struct_size` (e.g. with `sizeof`) before
/// passing it: fields beyond it are not written.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct meshseq_spectrum_stats {
    /// `sizeof(meshseq_spectrum_stats)`, set by the caller.
    pub struct_size: usize,
    /// Block Lanczos steps.
    pub steps: usize,
    /// Thick restarts.
    pub restarts: usize,
    /// Columns solved with the factor.
    pub solves: usize,
    /// Dimension of the kernel of W (connected components).
    pub kernel_dimension: usize,
    /// The shift used.
    pub sigma: f64,
    /// lambda_bound = max_u sum_v |W_uv| / m_u.
    pub lambda_bound: f64,
    /// Largest relative true residual ||(-W - lambda M) phi||_{M^-1} / lambda_bound.
    pub max_residual: f64,
    /// max |Phi^T M Phi - I|.
    pub orthonormality_error: f64,
    /// Wall-clock seconds factorising -W - sigma M.
    pub factor_seconds: f64,
    /// Wall-clock seconds in triangular solves.
    pub solve_seconds: f64,
    /// Wall-clock seconds in orthogonalisation, Rayleigh-Ritz and restarts.
    pub basis_seconds: f64,
    /// Wall-clock seconds in total.
    pub total_seconds: f64,
}

crate::versioned::versioned!(meshseq_spectrum_stats {
    struct_size,
    steps,
    restarts,
    solves,
    kernel_dimension,
    sigma,
    lambda_bound,
    max_residual,
    orthonormality_error,
    factor_seconds,
    solve_seconds,
    basis_seconds,
    total_seconds
});

/// The k smallest eigenpairs of a Laplacian (opaque, immutable; any number of threads may use
/// one concurrently).
pub struct meshseq_spectrum {
    inner: Handle<Spectrum>,
}

impl Opaque for meshseq_spectrum {
    type Inner = Spectrum;
    const NAME: &'static str = "spectrum";
    fn handle(&self) -> &Handle<Spectrum> {
        &self.inner
    }
}

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_options_default(
    opts: *mut meshseq_spectrum_options,
) -> meshseq_status {
    call("meshseq_spectrum_options_default", || {
        raw::write(opts, meshseq_spectrum_options::default(), "opts")
    })
}

/// Computes the k smallest eigenpairs of -W phi = lambda M phi (lambda >= 0, phi M-orthonormal)
/// of a Laplacian: factorisation of -W - sigma M, then thick-restart block Lanczos on the
/// shift-inverted operator; the kernel (one constant per connected component) is exact.
///
/// @param laplacian The Laplacian (borrowed for the call, not changed; the spectrum keeps what it
///                  needs, so the Laplacian may be freed first). Must not be NULL.
/// @param opts      Options (read during the call only), or NULL for the defaults.
/// @param progress  Called through the factorisation and after every block step, or NULL; see
///                  meshseq_spectrum_progress and meshseq_spectrum_progress_fn.
/// @param user_data Passed to `progress` as is; never dereferenced by the library. May be NULL.
/// @param stats     Out (may be NULL): what the computation did; its struct_size must be set by the
///                  caller (fields beyond it are not written). Written only on success.
/// @param out       Out: the new spectrum, owned by the caller (release with
///                  meshseq_spectrum_free()). Must not be NULL; written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_INVALID_ARGUMENT (k, sigma, tolerance, block_size, k too large
///         for n, a struct_size; named); MESHSEQ_ERR_NOT_CONVERGED (max_restarts reached);
///         MESHSEQ_ERR_CANCELLED (the callback asked); MESHSEQ_ERR_NOT_POSITIVE_DEFINITE
///         (factorisation); MESHSEQ_ERR_NULL_ARGUMENT; MESHSEQ_ERR_SIZE_OVERFLOW;
///         MESHSEQ_ERR_OUT_OF_MEMORY; MESHSEQ_ERR_POISONED (the Laplacian); MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_new(
    laplacian: *const meshseq_laplacian,
    opts: *const meshseq_spectrum_options,
    progress: meshseq_spectrum_progress_fn,
    user_data: *mut c_void,
    stats: *mut meshseq_spectrum_stats,
    out: *mut *mut meshseq_spectrum,
) -> meshseq_status {
    call_on("meshseq_spectrum_new", laplacian, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        let struct_size = raw::output_size(stats, "stats")?;
        let options = raw::options(opts, meshseq_spectrum_options::default(), "opts")?.to_rust();
        let user = UserData(user_data);
        let mut forward = move |p: SpectrumProgress| -> bool {
            let Some(f) = progress else { return true };
            let (stage, done, total) = match p.factor {
                Some(f) => (
                    match f.stage {
                        FactorStage::Analysis => MESHSEQ_SPECTRUM_STAGE_ANALYSIS,
                        FactorStage::Numeric => MESHSEQ_SPECTRUM_STAGE_NUMERIC,
                    },
                    f.done,
                    f.total,
                ),
                None => (MESHSEQ_SPECTRUM_STAGE_ITERATION, 0, 0),
            };
            let c = meshseq_spectrum_progress {
                steps: p.steps,
                restarts: p.restarts,
                solves: p.solves,
                converged: p.converged,
                wanted: p.wanted,
                stage,
                done,
                total,
            };
            // SAFETY: the caller's callback, called with its own user_data and a
            // pointer to a live struct, as documented.
            unsafe { f(user.get(), &c) == 0 }
        };
        let lap = &state.laplacian;
        let spectrum = crate::threads::install(move || {
            let cb: Option<&mut dyn FnMut(SpectrumProgress) -> bool> = Some(&mut forward);
            Spectrum::new(lap, &options, cb)
        })?;
        let r = spectrum.report();
        let st = meshseq_spectrum_stats {
            struct_size,
            steps: r.steps,
            restarts: r.restarts,
            solves: r.solves,
            kernel_dimension: r.kernel_dimension,
            sigma: r.sigma,
            lambda_bound: r.lambda_bound,
            max_residual: r.residuals.iter().fold(0.0, |a: f64, &b| a.max(b)),
            orthonormality_error: r.orthonormality_error,
            factor_seconds: r.factor_seconds,
            solve_seconds: r.solve_seconds,
            basis_seconds: r.basis_seconds,
            total_seconds: r.total_seconds,
        };
        let boxed = Box::into_raw(Box::new(meshseq_spectrum {
            inner: Handle::new(spectrum),
        }));
        raw::write(out, boxed, "out")?;
        raw::write_versioned(stats, &st, struct_size);
        Ok(())
    })
}

/// Releases a spectrum. NULL is a no-op.
///
/// @param spectrum The spectrum to release (owned by the caller until now), or NULL. It must not be
///                 in use by another call; it is invalid afterwards.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_free(spectrum: *mut meshseq_spectrum) {
    let _ = call("meshseq_spectrum_free", || {
        crate::boundary::free_handle("meshseq_spectrum_free", spectrum)
    });
}

/// Counts. Any out-pointer may be NULL.
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param n        Out (may be NULL): the number of unknowns n = V*K (rows of the eigenvectors).
/// @param k        Out (may be NULL): the number of eigenpairs.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (spectrum NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_dims(
    spectrum: *const meshseq_spectrum,
    n: *mut usize,
    k: *mut usize,
) -> meshseq_status {
    call_on("meshseq_spectrum_dims", spectrum, |s| {
        raw::write_optional(n, s.n());
        raw::write_optional(k, s.k());
        Ok(())
    })
}

/// Copies the eigenvalues, #k doubles, ascending (units 1 / length^2).
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #k doubles. Must not be NULL.
/// @param capacity Number of doubles `out` holds (>= k).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_eigenvalues(
    spectrum: *const meshseq_spectrum,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_spectrum_eigenvalues", spectrum, |s| {
        raw::copy_out(s.eigenvalues(), out, capacity, "out")
    })
}

/// Copies all eigenvectors, #n*k doubles, column-major (column i is eigenvector i, row k*V+j is
/// vertex j of frame k), M-orthonormal.
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #n*k doubles. Must not be NULL.
/// @param capacity Number of doubles `out` holds (>= n*k).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_eigenvectors(
    spectrum: *const meshseq_spectrum,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_spectrum_eigenvectors", spectrum, |s| {
        raw::copy_out(s.eigenvectors(), out, capacity, "out")
    })
}

/// Copies one eigenvector, #n doubles (row k*V+j is vertex j of frame k).
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param index    Which eigenvector, < k.
/// @param out      Out: receives #n doubles. Must not be NULL.
/// @param capacity Number of doubles `out` holds (>= n).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (index >= k), MESHSEQ_ERR_BUFFER_TOO_SMALL,
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure
///         nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_eigenvector(
    spectrum: *const meshseq_spectrum,
    index: usize,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_spectrum_eigenvector", spectrum, |s| {
        if index >= s.k() {
            return Err(Error::invalid_argument(format!(
                "index {index} is out of range (k = {})",
                s.k()
            )));
        }
        raw::copy_out(s.eigenvector(index), out, capacity, "out")
    })
}

/// The two arrays of an (input, output) computation, checked.
fn io_slices<'a>(
    input: (*const f64, usize, &str),
    output: (*mut f64, usize, &str),
) -> Result<(&'a [f64], &'a mut [f64])> {
    raw::check_disjoint(
        (input.0, input.1, input.2),
        (output.0.cast_const(), output.1, output.2),
    )?;
    let a = raw::slice(input.0, input.1, input.2)?;
    let b = raw::slice_mut(output.0, output.1, output.2)?;
    Ok((a, b))
}

fn check_ncols(ncols: usize) -> Result<()> {
    if ncols == 0 {
        return Err(Error::invalid_argument("ncols is 0"));
    }
    Ok(())
}

/// Projection coefficients C = Phi^T M X of `ncols` signals.
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param x        #n*ncols doubles, column-major (row k*V+j: vertex j of frame k; e.g. the
///                 positions as three columns x, y, z). Read during the call only; must not be NULL.
/// @param ncols    Number of signals (>= 1).
/// @param out      Out: #k*ncols doubles, column-major; must not overlap `x` nor be NULL.
///                 Written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (ncols = 0, overlap),
///         MESHSEQ_ERR_SIZE_OVERFLOW, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_coefficients(
    spectrum: *const meshseq_spectrum,
    x: *const f64,
    ncols: usize,
    out: *mut f64,
) -> meshseq_status {
    call_on("meshseq_spectrum_coefficients", spectrum, |s| {
        check_ncols(ncols)?;
        let (xs, o) = io_slices(
            (x, checked_mul(s.n(), ncols, "n*ncols")?, "x"),
            (out, checked_mul(s.k(), ncols, "k*ncols")?, "out"),
        )?;
        let c = crate::threads::install(|| s.coefficients(xs, ncols))?;
        o.copy_from_slice(&c);
        Ok(())
    })
}

/// Reconstruction X = Phi C from coefficients.
///
/// @param spectrum     The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param coefficients #k*ncols doubles, column-major. Read during the call only; must not be NULL.
/// @param ncols        Number of signals (>= 1).
/// @param out          Out: #n*ncols doubles, column-major (row k*V+j); must not overlap
///                     `coefficients` nor be NULL. Written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (ncols = 0, overlap),
///         MESHSEQ_ERR_SIZE_OVERFLOW, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_reconstruct(
    spectrum: *const meshseq_spectrum,
    coefficients: *const f64,
    ncols: usize,
    out: *mut f64,
) -> meshseq_status {
    call_on("meshseq_spectrum_reconstruct", spectrum, |s| {
        check_ncols(ncols)?;
        let (c, o) = io_slices(
            (
                coefficients,
                checked_mul(s.k(), ncols, "k*ncols")?,
                "coefficients",
            ),
            (out, checked_mul(s.n(), ncols, "n*ncols")?, "out"),
        )?;
        let x = crate::threads::install(|| s.reconstruct(c, ncols))?;
        o.copy_from_slice(&x);
        Ok(())
    })
}

/// Spectral filter Y = sum_i gain[i] phi_i phi_i^T M X of `ncols` signals (gain 1 on every pair:
/// the M-orthogonal projection onto their span).
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param x        #n*ncols doubles, column-major (row k*V+j). Read during the call only; must not
///                 be NULL.
/// @param ncols    Number of signals (>= 1).
/// @param gain     #k finite doubles, one per eigenvalue (ascending order). Read during the call
///                 only; must not be NULL.
/// @param out      Out: #n*ncols doubles, column-major; must not overlap `x` nor be NULL. Written
///                 only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (ncols = 0, overlap, a non-finite gain;
///         named), MESHSEQ_ERR_SIZE_OVERFLOW, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_filter(
    spectrum: *const meshseq_spectrum,
    x: *const f64,
    ncols: usize,
    gain: *const f64,
    out: *mut f64,
) -> meshseq_status {
    call_on("meshseq_spectrum_filter", spectrum, |s| {
        check_ncols(ncols)?;
        let len = checked_mul(s.n(), ncols, "n*ncols")?;
        let (xs, o) = io_slices((x, len, "x"), (out, len, "out"))?;
        let g = raw::slice(gain, s.k(), "gain")?;
        let y = crate::threads::install(|| s.filter(xs, ncols, g))?;
        o.copy_from_slice(&y);
        Ok(())
    })
}

/// The space-time heat-kernel signature HKS(u, t) = sum_i exp(-lambda_i t) phi_i(u)^2 of every
/// vertex-frame u = k*V+j, for each of `n_times` times.
///
/// @param spectrum The spectrum (borrowed for the call; not changed). Must not be NULL.
/// @param times    #n_times doubles, finite and >= 0 (units length^2). Read during the call only;
///                 must not be NULL.
/// @param n_times  Number of times (>= 1).
/// @param out      Out: #n*n_times doubles, column-major (column j for times[j], row u); must not
///                 overlap `times` nor be NULL. Written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (n_times = 0, overlap, a negative or
///         non-finite time; named), MESHSEQ_ERR_SIZE_OVERFLOW, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_OUT_OF_MEMORY, MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_spectrum_heat_kernel_signature(
    spectrum: *const meshseq_spectrum,
    times: *const f64,
    n_times: usize,
    out: *mut f64,
) -> meshseq_status {
    call_on("meshseq_spectrum_heat_kernel_signature", spectrum, |s| {
        if n_times == 0 {
            return Err(Error::invalid_argument("n_times is 0"));
        }
        let (t, o) = io_slices(
            (times, n_times, "times"),
            (out, checked_mul(s.n(), n_times, "n*n_times")?, "out"),
        )?;
        let h = crate::threads::install(|| s.heat_kernel_signature(t))?;
        o.copy_from_slice(&h);
        Ok(())
    })
}
