//! `meshseq_factor`: a sparse Cholesky factorisation of an SPD system built
//! from a Laplacian, A = alpha M - W + diag(d) (SPEC §5).

use std::sync::Arc;

use super::boundary::{Handle, Opaque, call, call_on, null};
use super::laplacian::meshseq_laplacian;
use super::raw;
use super::status::meshseq_status;
use crate::error::{Error, Result, checked_mul};
use crate::factor::{Diagonal, Factor, FactorOptions, Ordering, SystemSpec};

/// METIS nested dissection of the system's graph (default).
pub const MESHSEQ_ORDERING_METIS: u32 = 0;
/// METIS nested dissection of one frame's mesh graph, each vertex's K copies consecutive.
pub const MESHSEQ_ORDERING_METIS_FRAME_GRAPH: u32 = 1;
/// Approximate minimum degree.
pub const MESHSEQ_ORDERING_AMD: u32 = 2;

/// Options of meshseq_factor_new(). Initialise with meshseq_factor_options_default().
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_factor_options {
    /// `sizeof(meshseq_factor_options)`, set by meshseq_factor_options_default().
    pub struct_size: usize,
    /// MESHSEQ_ORDERING_METIS (default), MESHSEQ_ORDERING_METIS_FRAME_GRAPH or MESHSEQ_ORDERING_AMD.
    pub ordering: u32,
    /// 1: supernodal LL^T (default), 0: simplicial.
    pub supernodal: u32,
    /// 1: parallel dense kernels, 0: sequential (the default is what measured faster). Supernodal
    /// solves use the library's threads for independent subtrees either way.
    pub parallel: u32,
}

impl Default for meshseq_factor_options {
    fn default() -> Self {
        let d = FactorOptions::default();
        let ordering = match d.ordering {
            Ordering::Metis => MESHSEQ_ORDERING_METIS,
            Ordering::MetisFrameGraph => MESHSEQ_ORDERING_METIS_FRAME_GRAPH,
            Ordering::Amd => MESHSEQ_ORDERING_AMD,
        };
        meshseq_factor_options {
            struct_size: std::mem::size_of::<Self>(),
            ordering,
            supernodal: d.supernodal as u32,
            parallel: d.parallel as u32,
        }
    }
}

impl meshseq_factor_options {
    fn to_rust(self) -> Result<FactorOptions> {
        let ordering = match self.ordering {
            MESHSEQ_ORDERING_METIS => Ordering::Metis,
            MESHSEQ_ORDERING_METIS_FRAME_GRAPH => Ordering::MetisFrameGraph,
            MESHSEQ_ORDERING_AMD => Ordering::Amd,
            other => {
                return Err(Error::invalid_argument(format!(
                    "options.ordering is {other}, not one of MESHSEQ_ORDERING_*"
                )));
            }
        };
        let flag = |name: &str, v: u32| match v {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(Error::invalid_argument(format!(
                "options.{name} is {other}; expected 0 or 1"
            ))),
        };
        Ok(FactorOptions {
            ordering,
            supernodal: flag("supernodal", self.supernodal)?,
            parallel: flag("parallel", self.parallel)?,
        })
    }
}

/// The system to factorise: A = alpha M - W + diag(d), over all unknowns of
/// the Laplacian (n = V*K, global index k*V+i) or a subset of them. Every
/// pointer is borrowed for the call only. Initialise with meshseq_system_default().
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_system {
    /// `sizeof(meshseq_system)`, set by meshseq_system_default().
    pub struct_size: usize,
    /// alpha >= 0, finite (default 0).
    pub alpha: f64,
    /// d in full: #n doubles >= 0, or NULL.
    pub diagonal: *const f64,
    /// d as (index, weight) pairs added to `diagonal`: #n_diagonal_entries global indices, or NULL.
    pub diagonal_indices: *const u32,
    /// #n_diagonal_entries weights >= 0, or NULL.
    pub diagonal_weights: *const f64,
    /// Number of (index, weight) pairs.
    pub n_diagonal_entries: usize,
    /// The unknowns to solve for, #n_free strictly increasing global indices, or NULL for all.
    /// The others are held at values given at solve time (meshseq_factor_held_rhs()).
    pub free: *const u32,
    /// Number of free unknowns (ignored when `free` is NULL).
    pub n_free: usize,
}

impl Default for meshseq_system {
    fn default() -> Self {
        meshseq_system {
            struct_size: std::mem::size_of::<Self>(),
            alpha: 0.0,
            diagonal: std::ptr::null(),
            diagonal_indices: std::ptr::null(),
            diagonal_weights: std::ptr::null(),
            n_diagonal_entries: 0,
            free: std::ptr::null(),
            n_free: 0,
        }
    }
}

/// A numeric Cholesky factorisation (opaque, immutable; solves may run
/// concurrently from any number of threads).
pub struct meshseq_factor {
    inner: Handle<Arc<Factor>>,
}

impl Opaque for meshseq_factor {
    type Inner = Arc<Factor>;
    const NAME: &'static str = "factor";
    fn handle(&self) -> &Handle<Arc<Factor>> {
        &self.inner
    }
}

fn boxed(f: Factor) -> *mut meshseq_factor {
    Box::into_raw(Box::new(meshseq_factor {
        inner: Handle::new(Arc::new(f)),
    }))
}

/// Fills `opts` with the defaults. @return MESHSEQ_OK or MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_options_default(
    opts: *mut meshseq_factor_options,
) -> meshseq_status {
    call("meshseq_factor_options_default", || {
        raw::write(opts, meshseq_factor_options::default(), "opts")
    })
}

/// Fills `system` with the defaults (alpha 0, no d, all unknowns free).
/// @return MESHSEQ_OK or MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_system_default(system: *mut meshseq_system) -> meshseq_status {
    call("meshseq_system_default", || {
        raw::write(system, meshseq_system::default(), "system")
    })
}

fn diagonal_of<'a>(s: &meshseq_system, n_total: usize) -> Result<Diagonal<'a>> {
    let full = !s.diagonal.is_null();
    let pairs = s.n_diagonal_entries > 0;
    match (full, pairs) {
        (true, true) => Err(Error::invalid_argument(
            "system gives both `diagonal` and (`diagonal_indices`, `diagonal_weights`); give one",
        )),
        (true, false) => Ok(Diagonal::Full(raw::slice(
            s.diagonal,
            n_total,
            "system.diagonal",
        )?)),
        (false, true) => Ok(Diagonal::Sparse {
            indices: raw::slice(
                s.diagonal_indices,
                s.n_diagonal_entries,
                "system.diagonal_indices",
            )?,
            weights: raw::slice(
                s.diagonal_weights,
                s.n_diagonal_entries,
                "system.diagonal_weights",
            )?,
        }),
        (false, false) => Ok(Diagonal::None),
    }
}

/// Factorises A = alpha M - W + diag(d) of a Laplacian (restricted to the free
/// unknowns when `system->free` is set): ordering, symbolic analysis and
/// numeric factorisation.
///
/// @param laplacian The Laplacian (borrowed for the call; the factor keeps what it needs).
/// @param system    The system (required); its arrays are borrowed for the call.
/// @param opts      Options, or NULL for the defaults.
/// @param out       Out: the new factor (release with meshseq_factor_free()). Written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_NOT_POSITIVE_DEFINITE (the message names the failing unknown as
///         frame and vertex); MESHSEQ_ERR_INVALID_ARGUMENT (alpha or d negative or not finite,
///         free list not increasing or out of range, option values); MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_new(
    laplacian: *const meshseq_laplacian,
    system: *const meshseq_system,
    opts: *const meshseq_factor_options,
    out: *mut *mut meshseq_factor,
) -> meshseq_status {
    call_on("meshseq_factor_new", laplacian, |state| {
        if out.is_null() {
            return Err(null("out"));
        }
        if system.is_null() {
            return Err(null("system"));
        }
        let sys = raw::options(system, meshseq_system::default(), "system")?;
        let options = raw::options(opts, meshseq_factor_options::default(), "opts")?.to_rust()?;
        let lap = &state.laplacian;
        let free = if sys.free.is_null() {
            None
        } else {
            Some(raw::slice(sys.free, sys.n_free, "system.free")?)
        };
        let spec = SystemSpec {
            stiffness: lap.stiffness(),
            mass: lap.mass(),
            alpha: sys.alpha,
            diagonal: diagonal_of(&sys, lap.n())?,
            free,
            n_vertices: Some(lap.sequence().n_vertices()),
        };
        let factor = super::threads::install(|| Factor::new(&spec, &options))?;
        raw::write(out, boxed(factor), "out")
    })
}

/// A new factorisation of the same pattern with another alpha and d: the
/// ordering and symbolic analysis are shared, only the numeric part is redone.
///
/// @param factor   The factor to start from (borrowed; unchanged).
/// @param alpha    alpha >= 0, finite.
/// @param diagonal d in full (#n_total doubles >= 0), or NULL for d = 0.
/// @param out      Out: the new factor (release with meshseq_factor_free()). Written only on success.
/// @return As meshseq_factor_new().
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_refactor(
    factor: *const meshseq_factor,
    alpha: f64,
    diagonal: *const f64,
    out: *mut *mut meshseq_factor,
) -> meshseq_status {
    call_on("meshseq_factor_refactor", factor, |f| {
        if out.is_null() {
            return Err(null("out"));
        }
        let d = if diagonal.is_null() {
            Diagonal::None
        } else {
            Diagonal::Full(raw::slice(diagonal, f.n_total(), "diagonal")?)
        };
        let refactored = super::threads::install(|| f.refactor(alpha, d))?;
        raw::write(out, boxed(refactored), "out")
    })
}

/// Releases a factor. NULL is a no-op.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_free(factor: *mut meshseq_factor) {
    let _ = call("meshseq_factor_free", || {
        raw::free(factor);
        Ok(())
    });
}

/// Dimensions. Any out-pointer may be NULL.
///
/// @param n_free  Out: the number of free unknowns n (the size of solves).
/// @param n_total Out: V*K, all unknowns of the Laplacian.
/// @param fill    Out: nnz of the Cholesky factor L (diagonal included).
/// @return MESHSEQ_OK or MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_dims(
    factor: *const meshseq_factor,
    n_free: *mut usize,
    n_total: *mut usize,
    fill: *mut usize,
) -> meshseq_status {
    call_on("meshseq_factor_dims", factor, |f| {
        raw::write_optional(n_free, f.n());
        raw::write_optional(n_total, f.n_total());
        raw::write_optional(fill, f.fill());
        Ok(())
    })
}

/// Solves A x = b for `nrhs` columns.
///
/// @param rhs  #n*nrhs doubles, column-major (n = free unknowns, in increasing global order).
/// @param out  Out: #n*nrhs doubles, column-major; may not overlap `rhs`.
/// @param nrhs Number of columns (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (nrhs = 0, overlap), MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_solve_into(
    factor: *const meshseq_factor,
    rhs: *const f64,
    out: *mut f64,
    nrhs: usize,
) -> meshseq_status {
    call_on("meshseq_factor_solve_into", factor, |f| {
        if nrhs == 0 {
            return Err(Error::invalid_argument("nrhs is 0"));
        }
        let len = checked_mul(f.n(), nrhs, "n*nrhs")?;
        raw::check_disjoint((rhs, len, "rhs"), (out.cast_const(), len, "out"))?;
        let b = raw::slice(rhs, len, "rhs")?;
        let x = raw::slice_mut(out, len, "out")?;
        super::threads::install(|| f.solve_into(b, x, nrhs))
    })
}

/// Moves the coupling of held unknowns to a right-hand side:
/// rhs_free += W[free, held] x_held (what a restricted solve needs).
///
/// @param x_full   #n_total*nrhs doubles, column-major; only the held rows are read.
/// @param rhs_free In/out: #n*nrhs doubles, column-major; updated only on success.
/// @param nrhs     Number of columns (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT or MESHSEQ_ERR_NULL_ARGUMENT.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_held_rhs(
    factor: *const meshseq_factor,
    x_full: *const f64,
    rhs_free: *mut f64,
    nrhs: usize,
) -> meshseq_status {
    call_on("meshseq_factor_held_rhs", factor, |f| {
        if nrhs == 0 {
            return Err(Error::invalid_argument("nrhs is 0"));
        }
        let len_x = checked_mul(f.n_total(), nrhs, "n_total*nrhs")?;
        let len_b = checked_mul(f.n(), nrhs, "n*nrhs")?;
        raw::check_disjoint(
            (x_full, len_x, "x_full"),
            (rhs_free.cast_const(), len_b, "rhs_free"),
        )?;
        let x = raw::slice(x_full, len_x, "x_full")?;
        let b = raw::slice_mut(rhs_free, len_b, "rhs_free")?;
        // The copy keeps `rhs_free` untouched on failure; it is as large as
        // the caller's buffer, so it must fail softly (OUT_OF_MEMORY).
        let mut updated = Vec::new();
        updated.try_reserve_exact(b.len())?;
        updated.extend_from_slice(b);
        f.held_rhs_correction(x, &mut updated, nrhs)?;
        b.copy_from_slice(&updated);
        Ok(())
    })
}
