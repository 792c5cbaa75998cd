//! `meshseq_laplacian`: the 3D+t operator built from a sequence (SPEC §2–4).

use std::ffi::c_void;
use std::ptr::null_mut;
use std::sync::{Arc, OnceLock};

use crate::boundary::{Handle, Opaque, call, call_on, null};
use crate::error::{Error, Result};
use crate::raw;
use crate::sequence::{MESHSEQ_DEGENERATE_FAIL, MESHSEQ_DEGENERATE_SKIP, meshseq_sequence};
use crate::status::*;
use crate::user_data::UserData;
use meshseq::CsrMatrix;
use meshseq::DegeneratePolicy;
use meshseq::Quadrature;
use meshseq::SpatialDual;
use meshseq::{DEFAULT_GAUSSIAN_RADIUS, DEFAULT_GAUSSIAN_SIGMA, Weighting};
use meshseq::{Laplacian, LaplacianOptions, LaplacianProgress, LaplacianStage};

/// Spatial weights from the circumcentric dual: cot/2 integrated over time (default).
pub const MESHSEQ_SPATIAL_DUAL_COTANGENT: u32 = 0;
/// Spatial weights from the paper's centroid (barycentric) dual; all positive.
pub const MESHSEQ_SPATIAL_DUAL_BARYCENTRIC: u32 = 1;

/// Adaptive Gauss–Legendre time quadrature (default; tolerance in `quadrature_tolerance`).
pub const MESHSEQ_QUADRATURE_ADAPTIVE: u32 = 0;
/// Fixed Gauss–Legendre with `quadrature_nodes` (1..16) nodes per half interval; approximate.
pub const MESHSEQ_QUADRATURE_FIXED: u32 = 1;

/// The stiffness W (symmetric, negative semi-definite; libigl's cotmatrix sign).
pub const MESHSEQ_MATRIX_STIFFNESS: u32 = 0;
/// The symmetric Laplacian L = M^-1/2 W M^-1/2.
pub const MESHSEQ_MATRIX_SYMMETRIC: u32 = 1;
/// The unsymmetrised Laplacian Delta_u = M^-1 W.
pub const MESHSEQ_MATRIX_UNSYMMETRIC: u32 = 2;

/// The DEC weights and mass of the paper: measures of the dual cells (default).
pub const MESHSEQ_WEIGHTING_DEC: u32 = 0;
/// Yang et al. 2014: every spatial and temporal edge weight 1 (consecutive frames), mass 1.
/// beta, the spatial dual, the quadrature and the degenerate policy do not enter it.
pub const MESHSEQ_WEIGHTING_UNIFORM: u32 = 1;
/// Le Naour et al. 2013: spatial weights 1, mass 1, temporal weights exp(-d^2 / (2 sigma^2))
/// between the copies of a vertex d = 1..gaussian_radius frames apart (sigma = gaussian_sigma,
/// in frames). beta, the spatial dual, the quadrature and the degenerate policy do not enter it.
pub const MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME: u32 = 2;

/// Compressed sparse rows.
pub const MESHSEQ_FORMAT_CSR: u32 = 0;
/// Compressed sparse columns.
pub const MESHSEQ_FORMAT_CSC: u32 = 1;

/// Options of meshseq_laplacian_new(). Initialise with
/// meshseq_laplacian_options_default(), then change fields. Read during the call only. An
/// enum field outside its MESHSEQ_ family is MESHSEQ_ERR_INVALID_ARGUMENT, naming the field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_laplacian_options {
    /// `sizeof(meshseq_laplacian_options)`, set by meshseq_laplacian_options_default().
    pub struct_size: usize,
    /// Time scale of the metric diag(beta, 1, 1, 1): a vertex's time coordinate is sqrt(beta) t,
    /// so beta is in (length unit / time unit)^2; finite and > 0 (default 1).
    pub beta: f64,
    /// MESHSEQ_SPATIAL_DUAL_COTANGENT (default) or MESHSEQ_SPATIAL_DUAL_BARYCENTRIC.
    pub spatial_dual: u32,
    /// MESHSEQ_QUADRATURE_ADAPTIVE (default) or MESHSEQ_QUADRATURE_FIXED.
    pub quadrature: u32,
    /// Relative tolerance of the adaptive quadrature, finite and > 0 (default 1e-10); used by
    /// MESHSEQ_QUADRATURE_ADAPTIVE only.
    pub quadrature_tolerance: f64,
    /// Nodes per half interval of the fixed quadrature, 1..16 (default 4); used by
    /// MESHSEQ_QUADRATURE_FIXED only.
    pub quadrature_nodes: u32,
    /// MESHSEQ_DEGENERATE_FAIL (default): a degenerate triangle accepted by the
    /// sequence, or a non-converging integral, is an error; MESHSEQ_DEGENERATE_SKIP:
    /// it gets zero weight.
    pub degenerate_policy: u32,
    /// MESHSEQ_WEIGHTING_DEC (default), MESHSEQ_WEIGHTING_UNIFORM or
    /// MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME.
    pub weighting: u32,
    /// Width of the Gaussian temporal weights in frames, finite and > 0 (default 1); used by
    /// MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME only.
    pub gaussian_sigma: f64,
    /// Temporal band radius r >= 1 in frames (default 2; offsets d >= K do not exist, so the
    /// effective radius is min(r, K-1)); used by MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME only.
    pub gaussian_radius: u32,
    /// Dimensionless beta: 0 (default) uses `beta`; a finite value r > 0 sets
    /// beta = r * (mean edge length / mean frame interval)^2 of the sequence (`beta` is then
    /// ignored; needs K >= 2), so the same r does the same in any length or time unit.
    pub beta_relative: f64,
}

crate::versioned::versioned!(meshseq_laplacian_options {
    struct_size,
    beta,
    spatial_dual,
    quadrature,
    quadrature_tolerance,
    quadrature_nodes,
    degenerate_policy,
    weighting,
    gaussian_sigma,
    gaussian_radius,
    beta_relative
});

impl Default for meshseq_laplacian_options {
    fn default() -> Self {
        meshseq_laplacian_options {
            struct_size: std::mem::size_of::<Self>(),
            beta: 1.0,
            spatial_dual: MESHSEQ_SPATIAL_DUAL_COTANGENT,
            quadrature: MESHSEQ_QUADRATURE_ADAPTIVE,
            quadrature_tolerance: Quadrature::DEFAULT_TOLERANCE,
            quadrature_nodes: 4,
            degenerate_policy: MESHSEQ_DEGENERATE_FAIL,
            weighting: MESHSEQ_WEIGHTING_DEC,
            gaussian_sigma: DEFAULT_GAUSSIAN_SIGMA,
            gaussian_radius: DEFAULT_GAUSSIAN_RADIUS as u32,
            beta_relative: 0.0,
        }
    }
}

impl meshseq_laplacian_options {
    fn to_rust(self) -> Result<LaplacianOptions> {
        let spatial_dual = match self.spatial_dual {
            MESHSEQ_SPATIAL_DUAL_COTANGENT => SpatialDual::Cotangent,
            MESHSEQ_SPATIAL_DUAL_BARYCENTRIC => SpatialDual::Barycentric,
            other => return Err(bad_enum("spatial_dual", other, "MESHSEQ_SPATIAL_DUAL_*")),
        };
        let quadrature = match self.quadrature {
            MESHSEQ_QUADRATURE_ADAPTIVE => Quadrature::Adaptive {
                tol: self.quadrature_tolerance,
            },
            MESHSEQ_QUADRATURE_FIXED => Quadrature::Fixed {
                nodes: self.quadrature_nodes as usize,
            },
            other => return Err(bad_enum("quadrature", other, "MESHSEQ_QUADRATURE_*")),
        };
        let degenerate = match self.degenerate_policy {
            MESHSEQ_DEGENERATE_FAIL => DegeneratePolicy::Fail,
            MESHSEQ_DEGENERATE_SKIP => DegeneratePolicy::Skip,
            other => return Err(bad_enum("degenerate_policy", other, "MESHSEQ_DEGENERATE_*")),
        };
        let opts = LaplacianOptions {
            beta: self.beta,
            beta_relative: relative_beta(self.beta_relative)?,
            spatial_dual,
            quadrature,
            degenerate,
            weighting: weighting(self.weighting, self.gaussian_sigma, self.gaussian_radius)?,
        };
        opts.validate()?;
        Ok(opts)
    }
}

/// The `beta_relative` field: 0 is off, else finite and > 0.
pub(crate) fn relative_beta(v: f64) -> Result<Option<f64>> {
    if v == 0.0 {
        Ok(None)
    } else if v.is_finite() && v > 0.0 {
        Ok(Some(v))
    } else {
        Err(Error::invalid_argument(format!(
            "options.beta_relative is {v}; expected 0 (off) or a finite value > 0"
        )))
    }
}

fn bad_enum(field: &str, value: u32, family: &str) -> Error {
    Error::invalid_argument(format!("options.{field} is {value}, not one of {family}"))
}

/// The weighting of the `weighting`, `gaussian_sigma` and `gaussian_radius`
/// fields of an options struct (the last two checked only for the Gaussian
/// scheme, the only one that uses them); errors name the field.
pub(crate) fn weighting(kind: u32, sigma: f64, radius: u32) -> Result<Weighting> {
    match kind {
        MESHSEQ_WEIGHTING_DEC => Ok(Weighting::Dec),
        MESHSEQ_WEIGHTING_UNIFORM => Ok(Weighting::Uniform),
        MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME => {
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(Error::invalid_argument(format!(
                    "options.gaussian_sigma is {sigma}; expected a finite value > 0 (frames)"
                )));
            }
            if radius == 0 {
                return Err(Error::invalid_argument(
                    "options.gaussian_radius is 0; expected >= 1 (frames)",
                ));
            }
            Ok(Weighting::UniformGaussianTime {
                sigma,
                radius: radius as usize,
            })
        }
        other => Err(bad_enum("weighting", other, "MESHSEQ_WEIGHTING_*")),
    }
}

/// A read-only view of a sparse matrix owned by a handle: CSR (row `i` holds
/// columns `indices[indptr[i]..indptr[i+1]]`, sorted) or CSC (the same with
/// rows and columns exchanged). Owned by the Laplacian: valid until it is freed.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_sparse_view {
    /// Number of rows (= columns), V*K.
    pub n: usize,
    /// Number of stored entries (explicit zeros included), indptr[n].
    pub nnz: usize,
    /// #n+1 size_t offsets into `indices` and `values` (indptr[0] = 0, indptr[n] = nnz).
    pub indptr: *const usize,
    /// #nnz uint32_t global indices k*V+i: the column of each entry (CSR) or its row (CSC),
    /// increasing within a row (column).
    pub indices: *const u32,
    /// #nnz doubles, the entries, aligned with `indices`.
    pub values: *const f64,
}

/// The operator and the transposes that views hand out.
pub(crate) struct LaplacianState {
    pub(crate) laplacian: Arc<Laplacian>,
    unsymmetric_csc: OnceLock<CsrMatrix>,
}

impl LaplacianState {
    fn matrix(&self, matrix: u32, format: u32) -> Result<&CsrMatrix> {
        let csr = match matrix {
            MESHSEQ_MATRIX_STIFFNESS => self.laplacian.stiffness(),
            MESHSEQ_MATRIX_SYMMETRIC => self.laplacian.symmetric(),
            MESHSEQ_MATRIX_UNSYMMETRIC => self.laplacian.unsymmetric(),
            other => {
                return Err(Error::invalid_argument(format!(
                    "matrix is {other}, not one of MESHSEQ_MATRIX_*"
                )));
            }
        };
        match format {
            MESHSEQ_FORMAT_CSR => Ok(csr),
            // W and L are symmetric: their CSR arrays are their CSC arrays.
            MESHSEQ_FORMAT_CSC if matrix != MESHSEQ_MATRIX_UNSYMMETRIC => Ok(csr),
            MESHSEQ_FORMAT_CSC => Ok(self.unsymmetric_csc.get_or_init(|| csr.transpose(true))),
            other => Err(Error::invalid_argument(format!(
                "format is {other}, not one of MESHSEQ_FORMAT_*"
            ))),
        }
    }
}

/// The 3D+t Laplace operator of a sequence (opaque, immutable, thread-safe for `const` calls).
pub struct meshseq_laplacian {
    inner: Handle<LaplacianState>,
}

impl Opaque for meshseq_laplacian {
    type Inner = LaplacianState;
    const NAME: &'static str = "laplacian";
    fn handle(&self) -> &Handle<LaplacianState> {
        &self.inner
    }
}

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_options_default(
    opts: *mut meshseq_laplacian_options,
) -> meshseq_status {
    call("meshseq_laplacian_options_default", || {
        raw::write(opts, meshseq_laplacian_options::default(), "opts")
    })
}

/// The dual measures' time integrals (DEC weighting only): `done` of `total` = K-1 frame
/// intervals integrated. Most of the work of meshseq_laplacian_new().
pub const MESHSEQ_LAPLACIAN_STAGE_MEASURES: u32 = 0;
/// The values of W, L and Delta_u from the weights: `total` = 1, reported with `done` = 0 before
/// and `done` = 1 once the operator is complete.
pub const MESHSEQ_LAPLACIAN_STAGE_MATRICES: u32 = 1;

/// Passed to the Laplacian's progress callback; the pointer is valid during the callback only.
/// The stages come in order, MESHSEQ_LAPLACIAN_STAGE_MEASURES (DEC weighting only) then
/// MESHSEQ_LAPLACIAN_STAGE_MATRICES, each first reported with `done` = 0, `done` never decreasing
/// within a stage and ending at `total`.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_laplacian_progress {
    /// The stage running: a MESHSEQ_LAPLACIAN_STAGE_* value.
    pub stage: u32,
    /// Units of the stage done (frame intervals for MESHSEQ_LAPLACIAN_STAGE_MEASURES).
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// Laplacian progress callback: return 0 to go on, any other value to cancel (the call then
/// returns MESHSEQ_ERR_CANCELLED and builds nothing). Called sequentially while
/// meshseq_laplacian_new_with_progress() runs, on the calling thread or one of the library's
/// worker threads (the integrals advance in chunks of as many frame intervals as the library has
/// threads); it must not unwind (no C++ throw). It may make const calls on the sequence; freeing
/// the sequence from it is refused (the sequence stays valid).
pub type meshseq_laplacian_progress_fn = Option<
    unsafe extern "C" fn(
        user_data: *mut c_void,
        progress: *const meshseq_laplacian_progress,
    ) -> i32,
>;

/// Builds the 3D+t operator of a sequence: temporal lengths, dual measures,
/// the stiffness W, mass M, L and Delta_u (frame-major, #V*K unknowns).
/// The same as meshseq_laplacian_new_with_progress() without a callback.
///
/// @param sequence The sequence (borrowed for the call, not changed; the Laplacian keeps what it
///                 needs, so the sequence may be freed first). Must not be NULL.
/// @param opts     Options (read during the call only), or NULL for the defaults.
/// @param out      Out: the new Laplacian, owned by the caller (release with
///                 meshseq_laplacian_free()). Must not be NULL; written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_INVALID_ARGUMENT (beta not finite and > 0, bad option value,
///         tolerance, node count, struct_size; the message names it);
///         MESHSEQ_ERR_ZERO_AREA_TRIANGLE or MESHSEQ_ERR_COLLAPSING_TRIANGLE (a degenerate triangle
///         the sequence accepted under skip, with the fail policy here);
///         MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED (triangle and interval named);
///         MESHSEQ_ERR_NULL_ARGUMENT; MESHSEQ_ERR_SIZE_OVERFLOW; MESHSEQ_ERR_OUT_OF_MEMORY;
///         MESHSEQ_ERR_POISONED (the sequence); MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_new(
    sequence: *const meshseq_sequence,
    opts: *const meshseq_laplacian_options,
    out: *mut *mut meshseq_laplacian,
) -> meshseq_status {
    new_laplacian(
        "meshseq_laplacian_new",
        sequence,
        opts,
        None,
        null_mut(),
        out,
    )
}

/// Builds the 3D+t operator of a sequence as meshseq_laplacian_new() does, reporting progress
/// and honouring cancel. The operator is bit-identical to meshseq_laplacian_new()'s, with or
/// without a callback and for any thread count.
///
/// @param sequence  The sequence (borrowed for the call, not changed; the Laplacian keeps what it
///                  needs, so the sequence may be freed afterwards, not from the callback). Must not
///                  be NULL.
/// @param opts      Options (read during the call only), or NULL for the defaults.
/// @param progress  Called at the start of each stage and as it advances, or NULL; see
///                  meshseq_laplacian_progress and meshseq_laplacian_progress_fn.
/// @param user_data Passed to `progress` as is; never dereferenced by the library. May be NULL.
/// @param out       Out: the new Laplacian, owned by the caller (release with
///                  meshseq_laplacian_free()). Must not be NULL; written only on success (not on
///                  cancel).
/// @return The statuses of meshseq_laplacian_new(), and MESHSEQ_ERR_CANCELLED (the callback asked;
///         the message names the stage).
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_new_with_progress(
    sequence: *const meshseq_sequence,
    opts: *const meshseq_laplacian_options,
    progress: meshseq_laplacian_progress_fn,
    user_data: *mut c_void,
    out: *mut *mut meshseq_laplacian,
) -> meshseq_status {
    new_laplacian(
        "meshseq_laplacian_new_with_progress",
        sequence,
        opts,
        progress,
        user_data,
        out,
    )
}

fn new_laplacian(
    entry: &'static str,
    sequence: *const meshseq_sequence,
    opts: *const meshseq_laplacian_options,
    progress: meshseq_laplacian_progress_fn,
    user_data: *mut c_void,
    out: *mut *mut meshseq_laplacian,
) -> meshseq_status {
    call_on(entry, sequence, |seq| {
        if out.is_null() {
            return Err(null("out"));
        }
        let options =
            raw::options(opts, meshseq_laplacian_options::default(), "opts")?.to_rust()?;
        let seq = seq.clone();
        let user = UserData(user_data);
        let laplacian = crate::threads::install(move || match progress {
            None => Laplacian::new(seq, &options),
            Some(f) => {
                let mut forward = |p: LaplacianProgress| -> bool {
                    let c = meshseq_laplacian_progress {
                        stage: match p.stage {
                            LaplacianStage::Measures => MESHSEQ_LAPLACIAN_STAGE_MEASURES,
                            LaplacianStage::Matrices => MESHSEQ_LAPLACIAN_STAGE_MATRICES,
                        },
                        done: p.done,
                        total: p.total,
                    };
                    // SAFETY: the caller's callback, called with its own user_data and
                    // a pointer to a live struct, as documented.
                    unsafe { f(user.get(), &c) == 0 }
                };
                Laplacian::new_with_progress(seq, &options, &mut forward)
            }
        })?;
        let state = LaplacianState {
            laplacian: Arc::new(laplacian),
            unsymmetric_csc: OnceLock::new(),
        };
        let boxed = Box::into_raw(Box::new(meshseq_laplacian {
            inner: Handle::new(state),
        }));
        raw::write(out, boxed, "out")
    })
}

/// Releases a Laplacian. NULL is a no-op. Factorisations and sessions built
/// from it stay valid; the views meshseq_laplacian_view() gave become invalid.
///
/// @param laplacian The Laplacian to release (owned by the caller until now), or NULL. It must not
///                  be in use by another call; it is invalid afterwards.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_free(laplacian: *mut meshseq_laplacian) {
    let _ = call("meshseq_laplacian_free", || {
        crate::boundary::free_handle("meshseq_laplacian_free", laplacian)
    });
}

/// Dimensions. Any out-pointer may be NULL.
///
/// @param laplacian  The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param n_vertices Out (may be NULL): V.
/// @param n_frames   Out (may be NULL): K.
/// @param n          Out (may be NULL): V*K, the number of rows (= columns) of W, L and Delta_u.
/// @param nnz        Out (may be NULL): stored entries of each of them, VK + 2EK + 2V sum_{d=1..R}
///                   (K-d) with R the temporal band radius (meshseq_laplacian_band(); VK + 2EK +
///                   2V(K-1) for R = 1), explicit zeros kept.
/// @param block_nnz  Out (may be NULL): stored entries of one spatial block L^(k), V + 2E.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (laplacian NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_dims(
    laplacian: *const meshseq_laplacian,
    n_vertices: *mut usize,
    n_frames: *mut usize,
    n: *mut usize,
    nnz: *mut usize,
    block_nnz: *mut usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_dims", laplacian, |s| {
        let l = &s.laplacian;
        raw::write_optional(n_vertices, l.sequence().n_vertices());
        raw::write_optional(n_frames, l.sequence().n_frames());
        raw::write_optional(n, l.n());
        raw::write_optional(nnz, l.stiffness().nnz());
        let seq = l.sequence();
        raw::write_optional(
            block_nnz,
            seq.n_vertices() + 2 * seq.connectivity().n_edges(),
        );
        Ok(())
    })
}

fn export_into(
    m: &CsrMatrix,
    indptr: *mut usize,
    indptr_capacity: usize,
    indices: *mut u32,
    indices_capacity: usize,
    values: *mut f64,
    values_capacity: usize,
) -> Result<()> {
    // Check every buffer before writing any, so a failure writes nothing.
    for (name, cap, need) in [
        ("indptr", indptr_capacity, m.n() + 1),
        ("indices", indices_capacity, m.nnz()),
        ("values", values_capacity, m.nnz()),
    ] {
        if cap < need {
            return Err(Error::buffer_too_small(format!(
                "`{name}` holds {cap} elements, {need} are needed"
            )));
        }
    }
    for (name, ptr) in [
        ("indptr", indptr.is_null()),
        ("indices", indices.is_null()),
        ("values", values.is_null()),
    ] {
        if ptr {
            return Err(null(name));
        }
    }
    raw::copy_out(m.pattern().indptr(), indptr, indptr_capacity, "indptr")?;
    raw::copy_out(m.pattern().indices(), indices, indices_capacity, "indices")?;
    raw::copy_out(m.values(), values, values_capacity, "values")
}

/// Copies W, L or Delta_u in CSR or CSC form into caller buffers. Query the
/// sizes with meshseq_laplacian_dims(): #n+1 offsets, #nnz indices and values.
///
/// @param laplacian        The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param matrix           MESHSEQ_MATRIX_STIFFNESS, _SYMMETRIC or _UNSYMMETRIC.
/// @param format           MESHSEQ_FORMAT_CSR or MESHSEQ_FORMAT_CSC.
/// @param indptr           Out: receives #n+1 size_t offsets (n = V*K). Must not be NULL.
/// @param indptr_capacity  Number of size_t `indptr` holds (>= n+1).
/// @param indices          Out: receives #nnz uint32_t global indices k*V+i: the column of each
///                         entry (CSR) or its row (CSC), increasing within a row (column). Must not
///                         be NULL.
/// @param indices_capacity Number of uint32_t `indices` holds (>= nnz).
/// @param values           Out: receives #nnz doubles, aligned with `indices`. Must not be NULL.
/// @param values_capacity  Number of doubles `values` holds (>= nnz).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (matrix or format),
///         MESHSEQ_ERR_BUFFER_TOO_SMALL (the buffer named), MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_export(
    laplacian: *const meshseq_laplacian,
    matrix: u32,
    format: u32,
    indptr: *mut usize,
    indptr_capacity: usize,
    indices: *mut u32,
    indices_capacity: usize,
    values: *mut f64,
    values_capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_export", laplacian, |s| {
        let m = s.matrix(matrix, format)?;
        export_into(
            m,
            indptr,
            indptr_capacity,
            indices,
            indices_capacity,
            values,
            values_capacity,
        )
    })
}

/// A borrowed, read-only view of W, L or Delta_u in CSR or CSC form, valid
/// until the Laplacian is freed (no copy).
///
/// @param laplacian The Laplacian (borrowed; not changed: the first CSC view of Delta_u computes
///                  and keeps its transpose inside). It owns the arrays of the view, which stay
///                  valid until meshseq_laplacian_free(). Must not be NULL.
/// @param matrix    MESHSEQ_MATRIX_STIFFNESS, _SYMMETRIC or _UNSYMMETRIC.
/// @param format    MESHSEQ_FORMAT_CSR or MESHSEQ_FORMAT_CSC.
/// @param out       Out: the view (n = V*K, nnz and three pointers into the Laplacian's storage:
///                  never write through them or free them). Must not be NULL; written only on
///                  success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (matrix or format), MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_view(
    laplacian: *const meshseq_laplacian,
    matrix: u32,
    format: u32,
    out: *mut meshseq_sparse_view,
) -> meshseq_status {
    call_on("meshseq_laplacian_view", laplacian, |s| {
        let m = s.matrix(matrix, format)?;
        let view = meshseq_sparse_view {
            n: m.n(),
            nnz: m.nnz(),
            indptr: m.pattern().indptr().as_ptr(),
            indices: m.pattern().indices().as_ptr(),
            values: m.values().as_ptr(),
        };
        raw::write(out, view, "out")
    })
}

/// Copies the mass (vertex dual measures, the diagonal of M) m, #V*K doubles, frame-major:
/// entry k*V+i for vertex i of frame k (all 1 under the uniform weightings).
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param out       Out: receives #V*K doubles. Must not be NULL.
/// @param capacity  Number of doubles `out` holds (>= V*K).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_mass(
    laplacian: *const meshseq_laplacian,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_mass", laplacian, |s| {
        raw::copy_out(s.laplacian.mass(), out, capacity, "out")
    })
}

/// Copies the spatial edge weights w, #K*E doubles, frame-major (entry k*E+e for edge e of
/// frame k); edges in the order of meshseq_sequence_edges().
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param out       Out: receives #K*E doubles. Must not be NULL.
/// @param capacity  Number of doubles `out` holds (>= K*E).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_spatial_weights(
    laplacian: *const meshseq_laplacian,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_spatial_weights", laplacian, |s| {
        raw::copy_out(s.laplacian.spatial_weights(), out, capacity, "out")
    })
}

/// Copies the temporal edge weights wt over the whole temporal band, #n_temporal doubles
/// (meshseq_laplacian_band()), offset-major: first the (K-1)*V weights of offset 1 (entry
/// k*V+i couples vertex i of frames k and k+1), then for d = 2..R the (K-d)*V weights coupling
/// frames k and k+d. With R = 1 (MESHSEQ_WEIGHTING_DEC, MESHSEQ_WEIGHTING_UNIFORM) these are
/// exactly #(K-1)*V doubles.
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param out       Out: receives #n_temporal doubles. Must not be NULL.
/// @param capacity  Number of doubles `out` holds (>= n_temporal).
/// @return MESHSEQ_OK, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_temporal_weights(
    laplacian: *const meshseq_laplacian,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_temporal_weights", laplacian, |s| {
        raw::copy_out(s.laplacian.temporal_weights(), out, capacity, "out")
    })
}

fn frame_index(s: &LaplacianState, k: usize, n_blocks: usize, what: &str) -> Result<()> {
    if k >= n_blocks {
        return Err(Error::invalid_argument(format!(
            "{what} {k} is out of range ({n_blocks} exist for K={})",
            s.laplacian.sequence().n_frames()
        )));
    }
    Ok(())
}

/// Copies the spatial block L^(k) (the V x V diagonal block of L at frame k)
/// in CSR form: #V+1 offsets, #block_nnz (see meshseq_laplacian_dims())
/// local vertex indices and values.
///
/// @param laplacian        The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param frame            Frame k < K.
/// @param indptr           Out: receives #V+1 size_t offsets. Must not be NULL.
/// @param indptr_capacity  Number of size_t `indptr` holds (>= V+1).
/// @param indices          Out: receives #block_nnz uint32_t local vertex indices (< V), increasing
///                         within a row. Must not be NULL.
/// @param indices_capacity Number of uint32_t `indices` holds (>= block_nnz).
/// @param values           Out: receives #block_nnz doubles, aligned with `indices`. Must not be
///                         NULL.
/// @param values_capacity  Number of doubles `values` holds (>= block_nnz).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame), MESHSEQ_ERR_BUFFER_TOO_SMALL (the
///         buffer named), MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL;
///         on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_spatial_block(
    laplacian: *const meshseq_laplacian,
    frame: usize,
    indptr: *mut usize,
    indptr_capacity: usize,
    indices: *mut u32,
    indices_capacity: usize,
    values: *mut f64,
    values_capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_spatial_block", laplacian, |s| {
        frame_index(s, frame, s.laplacian.sequence().n_frames(), "frame")?;
        let block = s.laplacian.spatial_block(frame);
        export_into(
            &block,
            indptr,
            indptr_capacity,
            indices,
            indices_capacity,
            values,
            values_capacity,
        )
    })
}

/// Copies the temporal block D^(k): the diagonal of L coupling frames k and
/// k+1, D[k][i] = wt[k][i] / sqrt(m[k][i] m[k+1][i]), #V doubles. With a band radius R > 1
/// the blocks coupling frames k and k+d are copied by meshseq_laplacian_temporal_band_block().
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param interval  k < K-1.
/// @param out       Out: receives #V doubles, entry i for vertex i. Must not be NULL.
/// @param capacity  Number of doubles `out` holds (>= V).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (interval), MESHSEQ_ERR_BUFFER_TOO_SMALL,
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure
///         nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_temporal_block(
    laplacian: *const meshseq_laplacian,
    interval: usize,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_temporal_block", laplacian, |s| {
        frame_index(
            s,
            interval,
            s.laplacian.sequence().n_frames() - 1,
            "interval",
        )?;
        raw::copy_out(&s.laplacian.temporal_block(interval), out, capacity, "out")
    })
}

/// y = A x for `nrhs` columns, A one of W, L, Delta_u.
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param matrix    MESHSEQ_MATRIX_STIFFNESS, _SYMMETRIC or _UNSYMMETRIC.
/// @param x         #n*nrhs doubles, column-major (n = V*K; row k*V+i is vertex i of frame k). Read
///                  during the call only; must not be NULL.
/// @param y         Out: #n*nrhs doubles, column-major, same rows; must not overlap `x` and must
///                  not be NULL. Written only on success.
/// @param nrhs      Number of columns (>= 1).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (matrix, nrhs = 0, overlapping buffers, a
///         non-finite `x` entry, named), MESHSEQ_ERR_NON_FINITE_RESULT (y overflows; named; `y`
///         untouched), MESHSEQ_ERR_SIZE_OVERFLOW (n*nrhs, or a count that wraps the address space),
///         MESHSEQ_ERR_OUT_OF_MEMORY, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_apply(
    laplacian: *const meshseq_laplacian,
    matrix: u32,
    x: *const f64,
    y: *mut f64,
    nrhs: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_apply", laplacian, |s| {
        let m = s.matrix(matrix, MESHSEQ_FORMAT_CSR)?;
        if nrhs == 0 {
            return Err(Error::invalid_argument("nrhs is 0"));
        }
        let len = crate::error::checked_mul(m.n(), nrhs, "n*nrhs")?;
        raw::check_disjoint((x, len, "x"), (y.cast_const(), len, "y"))?;
        let xs = raw::slice(x, len, "x")?;
        raw::check_finite_input(xs, m.n(), "x")?;
        let ys = raw::slice_mut(y, len, "y")?;
        raw::finite_into(ys, m.n(), "y", |ys| {
            Ok(crate::threads::install(|| m.mul_dense(xs, ys, nrhs))?)
        })
    })
}

/// The temporal band of the operator: temporal edges couple vertex i of frames k and k+d for
/// d = 1..R, k+d < K. Any out-pointer may be NULL.
///
/// @param laplacian  The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param radius     Out (may be NULL): the effective band radius R = min(r, K-1) (1 for
///                   MESHSEQ_WEIGHTING_DEC and MESHSEQ_WEIGHTING_UNIFORM).
/// @param n_temporal Out (may be NULL): the number of temporal weights, V * sum_{d=1..R} (K-d)
///                   (meshseq_laplacian_temporal_weights()).
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (laplacian NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_band(
    laplacian: *const meshseq_laplacian,
    radius: *mut usize,
    n_temporal: *mut usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_band", laplacian, |s| {
        let band = s.laplacian.band();
        raw::write_optional(radius, band.radius());
        raw::write_optional(n_temporal, band.len());
        Ok(())
    })
}

/// Copies the diagonal block of L coupling frames k and k+d: L[(k,i),(k+d,i)], #V doubles
/// (d = 1 gives meshseq_laplacian_temporal_block()).
///
/// @param laplacian The Laplacian (borrowed for the call; not changed). Must not be NULL.
/// @param interval  First frame k, with k + offset < K.
/// @param offset    d, 1 <= d <= R (meshseq_laplacian_band()).
/// @param out       Out: #V doubles (entry i for vertex i), owned by the caller; must not be NULL.
///                  Nothing is written on failure.
/// @param capacity  Capacity of `out` in doubles (>= V).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (offset outside the band, or k + d >= K),
///         MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_laplacian_temporal_band_block(
    laplacian: *const meshseq_laplacian,
    interval: usize,
    offset: usize,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_laplacian_temporal_band_block", laplacian, |s| {
        let radius = s.laplacian.band().radius();
        if offset == 0 || offset > radius {
            return Err(Error::invalid_argument(format!(
                "offset is {offset}; the temporal band has offsets 1..={radius}"
            )));
        }
        let n_frames = s.laplacian.sequence().n_frames();
        frame_index(s, interval, n_frames - offset, "interval")?;
        raw::copy_out(
            &s.laplacian.temporal_block_at(interval, offset),
            out,
            capacity,
            "out",
        )
    })
}
