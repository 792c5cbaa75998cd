//! `meshseq_factor`: a sparse Cholesky factorisation of an SPD system built
//! from a Laplacian, A = alpha M - W + diag(d) (SPEC §5).

use std::ffi::c_void;
use std::sync::Arc;

use crate::boundary::{Handle, Opaque, call, call_on, null};
use crate::error::{Error, Result, checked_mul};
use crate::laplacian::meshseq_laplacian;
use crate::raw;
use crate::status::meshseq_status;
use crate::user_data::UserData;
use meshseq::{Diagonal, Factor, FactorOptions, FactorProgress, FactorStage, Ordering, SystemSpec};

/// METIS nested dissection of the system's graph (default).
pub const MESHSEQ_ORDERING_METIS: u32 = 0;
/// METIS nested dissection of one frame's mesh graph, each vertex's K copies consecutive.
pub const MESHSEQ_ORDERING_METIS_FRAME_GRAPH: u32 = 1;
/// Approximate minimum degree.
pub const MESHSEQ_ORDERING_AMD: u32 = 2;

/// Options of meshseq_factor_new(). Initialise with meshseq_factor_options_default().
/// Read during the call only; a value outside the ones listed is MESHSEQ_ERR_INVALID_ARGUMENT.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_factor_options {
    /// `sizeof(meshseq_factor_options)`, set by meshseq_factor_options_default().
    pub struct_size: usize,
    /// MESHSEQ_ORDERING_METIS (default), MESHSEQ_ORDERING_METIS_FRAME_GRAPH or
    /// MESHSEQ_ORDERING_AMD.
    pub ordering: u32,
    /// 1: supernodal LL^T (default), 0: simplicial.
    pub supernodal: u32,
    /// 1: a parallel numeric factorisation on the library's threads (supernodal: independent
    /// subtrees of the elimination tree at once, then parallel dense kernels on the largest
    /// supernodes; simplicial: parallel dense kernels); 0: sequential (default). Supernodal
    /// solves use the library's threads for independent subtrees either way; the factor is the
    /// same for any thread count. The dense kernels' per-thread scratch (twice the L3 cache) is
    /// made by each of the library's threads when the pool starts, so neither mode allocates it
    /// later.
    pub parallel: u32,
}

crate::versioned::versioned!(meshseq_factor_options {
    struct_size,
    ordering,
    supernodal,
    parallel
});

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
    /// Weight of the mass M: alpha >= 0, finite (default 0).
    pub alpha: f64,
    /// d in full: #n_total doubles (n_total = V*K, global index k*V+i), finite and >= 0 (entries
    /// of held unknowns are ignored); or NULL (default). Not together with the pairs below.
    pub diagonal: *const f64,
    /// d as (index, weight) pairs, summed per index: #n_diagonal_entries uint32_t global indices
    /// < V*K (held ones are ignored). May be NULL when n_diagonal_entries is 0 (default NULL).
    pub diagonal_indices: *const u32,
    /// #n_diagonal_entries doubles, finite and >= 0, one per index. May be NULL when
    /// n_diagonal_entries is 0 (default NULL).
    pub diagonal_weights: *const f64,
    /// Number of (index, weight) pairs (default 0); nonzero with a non-NULL `diagonal` is
    /// MESHSEQ_ERR_INVALID_ARGUMENT.
    pub n_diagonal_entries: usize,
    /// The unknowns to solve for, #n_free strictly increasing uint32_t global indices < V*K,
    /// or NULL (default) for all.
    /// The others are held at values given at solve time (meshseq_factor_held_rhs()).
    pub free: *const u32,
    /// Number of free unknowns (ignored when `free` is NULL; default 0).
    pub n_free: usize,
}

crate::versioned::versioned!(meshseq_system {
    struct_size,
    alpha,
    diagonal,
    diagonal_indices,
    diagonal_weights,
    n_diagonal_entries,
    free,
    n_free
});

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

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_options_default(
    opts: *mut meshseq_factor_options,
) -> meshseq_status {
    call("meshseq_factor_options_default", || {
        raw::write(opts, meshseq_factor_options::default(), "opts")
    })
}

/// Fills `system` with the defaults (alpha 0, no d, all unknowns free: every pointer NULL and
/// every count 0) and sets `system->struct_size`.
///
/// @param system Out: the system to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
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

/// The fill-reducing ordering and the symbolic analysis: `total` = 2, `done` = 0 before the
/// ordering, 1 after it, 2 after the symbolic analysis.
pub const MESHSEQ_FACTOR_STAGE_ANALYSIS: u32 = 0;
/// The numeric factorisation. The library's own parallel supernodal factorisation (options
/// `parallel` = 1 and `supernodal` = 1) counts supernodes, reported after the independent subtrees
/// of the elimination tree and after every level above them; the sequential and the simplicial
/// factorisations are one call: `total` = 1, `done` = 0 before and 1 after it. The last report
/// (`done` = `total`) comes once the factor is complete and its pivots checked.
pub const MESHSEQ_FACTOR_STAGE_NUMERIC: u32 = 1;

/// Passed to the factorisation's progress callback; the pointer is valid during the callback
/// only. The stages come in order, MESHSEQ_FACTOR_STAGE_ANALYSIS then
/// MESHSEQ_FACTOR_STAGE_NUMERIC, each first reported with `done` = 0, `done` never decreasing
/// within a stage and ending at `total`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_factor_progress {
    /// The stage running: a MESHSEQ_FACTOR_STAGE_* value.
    pub stage: u32,
    /// Units of the stage done (see MESHSEQ_FACTOR_STAGE_ANALYSIS, MESHSEQ_FACTOR_STAGE_NUMERIC).
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// Factorisation progress callback: return 0 to go on, any other value to cancel (the call then
/// returns MESHSEQ_ERR_CANCELLED and builds nothing). Called sequentially while
/// meshseq_factor_new_with_progress() runs, on the calling thread or one of the library's worker
/// threads; it must not unwind (no C++ throw). It may make const calls on the Laplacian; freeing
/// the Laplacian from it is refused (the Laplacian stays valid).
pub type meshseq_factor_progress_fn = Option<
    unsafe extern "C" fn(user_data: *mut c_void, progress: *const meshseq_factor_progress) -> i32,
>;

/// Factorises A = alpha M - W + diag(d) of a Laplacian (restricted to the free
/// unknowns when `system->free` is set): ordering, symbolic analysis and
/// numeric factorisation. The same as meshseq_factor_new_with_progress() without a callback.
///
/// @param laplacian The Laplacian (borrowed for the call, not changed; the factor keeps what it
///                  needs, so the Laplacian may be freed first). Must not be NULL.
/// @param system    The system (required; read during the call only); its arrays are borrowed for
///                  the call only (the caller may free them on return).
/// @param opts      Options (read during the call only), or NULL for the defaults.
/// @param out       Out: the new factor, owned by the caller (release with meshseq_factor_free()).
///                  Must not be NULL; written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_NOT_POSITIVE_DEFINITE (the message names the failing unknown as
///         frame and vertex); MESHSEQ_ERR_INVALID_ARGUMENT (alpha or d negative or not finite, both
///         a full d and pairs, a diagonal index >= V*K, free list not increasing or out of range,
///         option values, a struct_size); MESHSEQ_ERR_NULL_ARGUMENT (`laplacian`, `system`, `out`,
///         or an array of `system` with a nonzero count); MESHSEQ_ERR_SIZE_OVERFLOW;
///         MESHSEQ_ERR_OUT_OF_MEMORY; MESHSEQ_ERR_POISONED (the Laplacian); MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_new(
    laplacian: *const meshseq_laplacian,
    system: *const meshseq_system,
    opts: *const meshseq_factor_options,
    out: *mut *mut meshseq_factor,
) -> meshseq_status {
    new_factor(
        "meshseq_factor_new",
        laplacian,
        system,
        opts,
        None,
        std::ptr::null_mut(),
        out,
    )
}

/// Factorises A = alpha M - W + diag(d) as meshseq_factor_new() does, reporting progress and
/// honouring cancel. The factor is bit-identical to meshseq_factor_new()'s, with or without a
/// callback and for any thread count.
///
/// @param laplacian The Laplacian (borrowed for the call, not changed; the factor keeps what it
///                  needs, so the Laplacian may be freed afterwards, not from the callback). Must
///                  not be NULL.
/// @param system    The system (required; read during the call only); its arrays are borrowed for
///                  the call only (the caller may free them on return, not from the callback).
/// @param opts      Options (read during the call only), or NULL for the defaults.
/// @param progress  Called at the start of each stage and as it advances, or NULL; see
///                  meshseq_factor_progress and meshseq_factor_progress_fn.
/// @param user_data Passed to `progress` as is; never dereferenced by the library. May be NULL.
/// @param out       Out: the new factor, owned by the caller (release with meshseq_factor_free()).
///                  Must not be NULL; written only on success (not on cancel).
/// @return The statuses of meshseq_factor_new(), and MESHSEQ_ERR_CANCELLED (the callback asked;
///         the message names the stage).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_new_with_progress(
    laplacian: *const meshseq_laplacian,
    system: *const meshseq_system,
    opts: *const meshseq_factor_options,
    progress: meshseq_factor_progress_fn,
    user_data: *mut c_void,
    out: *mut *mut meshseq_factor,
) -> meshseq_status {
    new_factor(
        "meshseq_factor_new_with_progress",
        laplacian,
        system,
        opts,
        progress,
        user_data,
        out,
    )
}

fn new_factor(
    entry: &'static str,
    laplacian: *const meshseq_laplacian,
    system: *const meshseq_system,
    opts: *const meshseq_factor_options,
    progress: meshseq_factor_progress_fn,
    user_data: *mut c_void,
    out: *mut *mut meshseq_factor,
) -> meshseq_status {
    call_on(entry, laplacian, |state| {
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
        let user = UserData(user_data);
        let factor = crate::threads::install(move || match progress {
            None => Factor::new(&spec, &options),
            Some(f) => {
                let mut forward = |p: FactorProgress| -> bool {
                    let c = meshseq_factor_progress {
                        stage: match p.stage {
                            FactorStage::Analysis => MESHSEQ_FACTOR_STAGE_ANALYSIS,
                            FactorStage::Numeric => MESHSEQ_FACTOR_STAGE_NUMERIC,
                        },
                        done: p.done,
                        total: p.total,
                    };
                    // SAFETY: the caller's callback, called with its own user_data and
                    // a pointer to a live struct, as documented.
                    unsafe { f(user.get(), &c) == 0 }
                };
                Factor::new_with_progress(&spec, &options, &mut forward)
            }
        })?;
        raw::write(out, boxed(factor), "out")
    })
}

/// A new factorisation of the same pattern with another alpha and d: the
/// ordering and symbolic analysis are shared, only the numeric part is redone.
///
/// @param factor   The factor to start from (borrowed for the call; not changed). The two factors
///                 share the analysis by reference counting: either may be freed first. Must not be
///                 NULL.
/// @param alpha    alpha >= 0, finite.
/// @param diagonal d in full: #n_total doubles (n_total = V*K, global index k*V+i), finite and
///                 >= 0, read during the call only (entries of held unknowns are ignored); or NULL
///                 for d = 0. The d of `factor` is not carried over.
/// @param out      Out: the new factor, owned by the caller (release with meshseq_factor_free()).
///                 Must not be NULL; written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NOT_POSITIVE_DEFINITE (the failing unknown named),
///         MESHSEQ_ERR_INVALID_ARGUMENT (alpha or an entry of d negative or not finite, named),
///         MESHSEQ_ERR_NULL_ARGUMENT (`factor` or `out`), MESHSEQ_ERR_OUT_OF_MEMORY,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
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
        let refactored = crate::threads::install(|| f.refactor(alpha, d))?;
        raw::write(out, boxed(refactored), "out")
    })
}

/// Releases a factor. NULL is a no-op. Factors made from it by meshseq_factor_refactor() stay
/// valid.
///
/// @param factor The factor to release (owned by the caller until now), or NULL. It must not be in
///               use by another call; it is invalid afterwards.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_factor_free(factor: *mut meshseq_factor) {
    let _ = call("meshseq_factor_free", || {
        crate::boundary::free_handle("meshseq_factor_free", factor)
    });
}

/// Dimensions. Any out-pointer may be NULL.
///
/// @param factor  The factor (borrowed for the call; not changed). Must not be NULL.
/// @param n_free  Out (may be NULL): the number of free unknowns n (the size of solves).
/// @param n_total Out (may be NULL): V*K, all unknowns of the Laplacian.
/// @param fill    Out (may be NULL): nnz of the Cholesky factor L (diagonal included).
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (factor NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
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

/// Solves A x = b for `nrhs` columns. Any number of threads may solve with one factor at once.
///
/// @param factor The factor (borrowed for the call; not changed). Must not be NULL.
/// @param rhs    b: #n*nrhs doubles, column-major (n = free unknowns, rows in increasing global
///               order). Read during the call only; must not be NULL.
/// @param out    Out: x, #n*nrhs doubles, column-major, same rows; may not overlap `rhs` and must
///               not be NULL. Written only on success.
/// @param nrhs   Number of columns (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (nrhs = 0, overlap, a non-finite `rhs` entry,
///         named), MESHSEQ_ERR_NON_FINITE_RESULT (x overflows; named; `out` untouched),
///         MESHSEQ_ERR_SIZE_OVERFLOW (n*nrhs, or a count that wraps the address space),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY (workspace),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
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
        raw::check_finite_input(b, f.n(), "rhs")?;
        let x = raw::slice_mut(out, len, "out")?;
        raw::finite_into(x, f.n(), "out", |x| {
            Ok(crate::threads::install(|| f.solve_into(b, x, nrhs))?)
        })
    })
}

/// Moves the coupling of held unknowns to a right-hand side:
/// rhs_free += W[free, held] x_held (what a restricted solve needs; a no-op when all
/// unknowns are free).
///
/// @param factor   The factor (borrowed for the call; not changed). Must not be NULL.
/// @param x_full   #n_total*nrhs doubles, column-major over all unknowns (row k*V+i); only the held
///                 rows are read. Read during the call only; must not be NULL.
/// @param rhs_free In/out: #n*nrhs doubles, column-major (the free unknowns in increasing global
///                 order); must not overlap `x_full` and must not be NULL. Updated only on success.
/// @param nrhs     Number of columns (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (nrhs = 0, overlap), MESHSEQ_ERR_SIZE_OVERFLOW,
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_OUT_OF_MEMORY, MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL.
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
