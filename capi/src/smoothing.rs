//! `meshseq_smooth`: space-time smoothing of a sequence's positions,
//! `(M - t W) X' = M X` per coordinate, returned as a new sequence.

use std::ffi::c_void;

use meshseq::{
    DegeneratePolicy, FactorStage, Held, LaplacianStage, Restoration, SmoothingOptions,
    SmoothingProgress, SmoothingStage, SpatialDual, smooth_with_progress,
};

use crate::boundary::{call_on, null};
use crate::error::{Error, Result};
use crate::laplacian::{MESHSEQ_SPATIAL_DUAL_BARYCENTRIC, MESHSEQ_SPATIAL_DUAL_COTANGENT};
use crate::raw;
use crate::sequence::{MESHSEQ_DEGENERATE_FAIL, MESHSEQ_DEGENERATE_SKIP, meshseq_sequence};
use crate::status::*;
use crate::user_data::UserData;

/// Options of meshseq_smooth(). Initialise with meshseq_smoothing_options_default(), then
/// change fields. Read during the call only. An enum field outside its MESHSEQ_ family is
/// MESHSEQ_ERR_INVALID_ARGUMENT, naming the field.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_smoothing_options {
    /// `sizeof(meshseq_smoothing_options)`, set by meshseq_smoothing_options_default().
    pub struct_size: usize,
    /// Dimensionless strength, finite and >= 0 (default 1): t = strength * l^2, l the input's
    /// mean edge length (length unit squared). 0 returns a copy of the input.
    pub strength: f64,
    /// Time scale of the operator's metric, finite and > 0 (default 1), in (length unit / time
    /// unit)^2.
    pub beta: f64,
    /// Number of implicit steps, >= 1 (default 1).
    pub iterations: u32,
    /// Nonzero (default): re-assemble the operator on the current result before each step after
    /// the first; 0: reuse the first step's factorisation.
    pub reassemble: u32,
    /// MESHSEQ_SPATIAL_DUAL_COTANGENT (default) or MESHSEQ_SPATIAL_DUAL_BARYCENTRIC.
    pub spatial_dual: u32,
    /// MESHSEQ_DEGENERATE_FAIL (default) or MESHSEQ_DEGENERATE_SKIP: degenerate triangles in the
    /// operator and in the validation of the result.
    pub degenerate_policy: u32,
    /// Nonzero: rescale each frame's free vertices about their centroid to the input frame's
    /// enclosed volume (closed meshes) or surface area (open meshes); 0 (default): no restoration.
    pub restore_volume: u32,
}

crate::versioned::versioned!(meshseq_smoothing_options {
    struct_size,
    strength,
    beta,
    iterations,
    reassemble,
    spatial_dual,
    degenerate_policy,
    restore_volume
});

impl Default for meshseq_smoothing_options {
    fn default() -> Self {
        let d = SmoothingOptions::default();
        meshseq_smoothing_options {
            struct_size: std::mem::size_of::<Self>(),
            strength: d.strength,
            beta: d.beta,
            iterations: d.iterations as u32,
            reassemble: 1,
            spatial_dual: MESHSEQ_SPATIAL_DUAL_COTANGENT,
            degenerate_policy: MESHSEQ_DEGENERATE_FAIL,
            restore_volume: 0,
        }
    }
}

fn bad_enum(field: &str, value: u32, family: &str) -> Error {
    Error::invalid_argument(format!("options.{field} is {value}, not one of {family}"))
}

impl meshseq_smoothing_options {
    fn to_rust(self) -> Result<SmoothingOptions> {
        let spatial_dual = match self.spatial_dual {
            MESHSEQ_SPATIAL_DUAL_COTANGENT => SpatialDual::Cotangent,
            MESHSEQ_SPATIAL_DUAL_BARYCENTRIC => SpatialDual::Barycentric,
            other => return Err(bad_enum("spatial_dual", other, "MESHSEQ_SPATIAL_DUAL_*")),
        };
        let degenerate = match self.degenerate_policy {
            MESHSEQ_DEGENERATE_FAIL => DegeneratePolicy::Fail,
            MESHSEQ_DEGENERATE_SKIP => DegeneratePolicy::Skip,
            other => return Err(bad_enum("degenerate_policy", other, "MESHSEQ_DEGENERATE_*")),
        };
        let opts = SmoothingOptions {
            strength: self.strength,
            beta: self.beta,
            iterations: self.iterations as usize,
            reassemble: self.reassemble != 0,
            spatial_dual,
            degenerate,
            restoration: if self.restore_volume != 0 {
                Restoration::VolumeOrArea
            } else {
                Restoration::None
            },
            ..SmoothingOptions::default()
        };
        opts.validate()?;
        Ok(opts)
    }
}

/// meshseq_smoothing_progress.stage: between steps, before the first and after each
/// (`done` = `total` = 0).
pub const MESHSEQ_SMOOTHING_STAGE_STEPS: u32 = 0;
/// meshseq_smoothing_progress.stage: inside step `steps_done`, the time integrals of the operator
/// on the current result (`done` of `total` frame intervals).
pub const MESHSEQ_SMOOTHING_STAGE_MEASURES: u32 = 1;
/// meshseq_smoothing_progress.stage: inside step `steps_done`, the operator's matrices
/// (`total` = 1).
pub const MESHSEQ_SMOOTHING_STAGE_MATRICES: u32 = 2;
/// meshseq_smoothing_progress.stage: inside step `steps_done`, the ordering and symbolic analysis
/// of `M - t W` (`total` = 2).
pub const MESHSEQ_SMOOTHING_STAGE_ANALYSIS: u32 = 3;
/// meshseq_smoothing_progress.stage: inside step `steps_done`, its numeric factorisation
/// (supernodes, or 1).
pub const MESHSEQ_SMOOTHING_STAGE_NUMERIC: u32 = 4;

/// What meshseq_smooth() reports to its progress callback: before the first step
/// (`steps_done` 0) and after each step (MESHSEQ_SMOOTHING_STAGE_STEPS), and inside every step
/// that assembles and factorises through those stages. A step assembles the operator on the
/// current result (every step when `reassemble` is set, else the first), factorises `M - t W`
/// and solves.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default)]
pub struct meshseq_smoothing_progress {
    /// Implicit steps finished.
    pub steps_done: usize,
    /// Implicit steps asked for (`iterations`; 0 when strength is 0 and nothing is done).
    pub steps_total: usize,
    /// A MESHSEQ_SMOOTHING_STAGE_* value.
    pub stage: u32,
    /// Units of the stage done (0 for MESHSEQ_SMOOTHING_STAGE_STEPS).
    pub done: usize,
    /// Units of the stage in all (0 for MESHSEQ_SMOOTHING_STAGE_STEPS).
    pub total: usize,
}

/// Progress callback of meshseq_smooth(): return 0 to go on, any other value to cancel (the
/// call then returns MESHSEQ_ERR_CANCELLED and writes nothing). Called sequentially, from one
/// of the library's worker threads; `progress` is valid during the call only. It must not
/// unwind (no C++ throw).
pub type meshseq_smoothing_progress_fn = Option<
    unsafe extern "C" fn(
        user_data: *mut c_void,
        progress: *const meshseq_smoothing_progress,
    ) -> i32,
>;

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_smoothing_options_default(
    opts: *mut meshseq_smoothing_options,
) -> meshseq_status {
    crate::boundary::call("meshseq_smoothing_options_default", || {
        raw::write(opts, meshseq_smoothing_options::default(), "opts")
    })
}

/// Space-time smoothing: solves `(M - t W) X' = M X` for each coordinate (the factor of the
/// free unknowns shared by the three), `t = strength * l^2` with l the input's mean edge
/// length, `iterations` times; held vertices and frames keep their positions.
///
/// @param sequence        The input (borrowed for the call, not changed). Must not be NULL.
/// @param opts            Options (read during the call only), or NULL for the defaults.
/// @param held_vertices   #n_held_vertices vertex indices < V held in every frame (any order,
///                        repeats allowed; borrowed for the call); may be NULL when
///                        n_held_vertices is 0.
/// @param n_held_vertices Number of entries of held_vertices.
/// @param held_frames     #n_held_frames frame indices < K held entirely (borrowed for the
///                        call); may be NULL when n_held_frames is 0.
/// @param n_held_frames   Number of entries of held_frames.
/// @param progress        Called before the first step, after each, and through each step's
///                        assembly and factorisation (may be NULL); see
///                        meshseq_smoothing_progress and meshseq_smoothing_progress_fn.
/// @param user_data       Passed unchanged to `progress` (not dereferenced by the library).
/// @param out             Out: the smoothed sequence (same connectivity and times), owned by
///                        the caller (release with meshseq_sequence_free()). Must not be NULL;
///                        written only on success.
/// @return MESHSEQ_OK; MESHSEQ_ERR_INVALID_ARGUMENT (strength, beta, iterations, an enum field
///         or struct_size; the message names it); MESHSEQ_ERR_INDEX_OUT_OF_RANGE (a held vertex
///         or frame, named); MESHSEQ_ERR_ZERO_AREA_TRIANGLE, MESHSEQ_ERR_COLLAPSING_TRIANGLE
///         (in the input or the result, under the fail policy); MESHSEQ_ERR_NOT_POSITIVE_DEFINITE;
///         MESHSEQ_ERR_CANCELLED (the callback asked; nothing written); MESHSEQ_ERR_NULL_ARGUMENT; MESHSEQ_ERR_SIZE_OVERFLOW; MESHSEQ_ERR_OUT_OF_MEMORY;
///         MESHSEQ_ERR_POISONED (the sequence); MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_smooth(
    sequence: *const meshseq_sequence,
    opts: *const meshseq_smoothing_options,
    held_vertices: *const u32,
    n_held_vertices: usize,
    held_frames: *const u32,
    n_held_frames: usize,
    progress: meshseq_smoothing_progress_fn,
    user_data: *mut c_void,
    out: *mut *mut meshseq_sequence,
) -> meshseq_status {
    call_on("meshseq_smooth", sequence, |seq| {
        if out.is_null() {
            return Err(null("out"));
        }
        let options =
            raw::options(opts, meshseq_smoothing_options::default(), "opts")?.to_rust()?;
        let vertices = raw::slice(held_vertices, n_held_vertices, "held_vertices")?.to_vec();
        let frames = raw::slice(held_frames, n_held_frames, "held_frames")?.to_vec();
        let seq = seq.clone();
        let user = UserData(user_data);
        let mut forward = move |q: SmoothingProgress| -> bool {
            let Some(f) = progress else { return true };
            let (stage, done, total) = match q.stage {
                SmoothingStage::Steps => (MESHSEQ_SMOOTHING_STAGE_STEPS, 0, 0),
                SmoothingStage::Operator(o) => (
                    match o.stage {
                        LaplacianStage::Measures => MESHSEQ_SMOOTHING_STAGE_MEASURES,
                        LaplacianStage::Matrices => MESHSEQ_SMOOTHING_STAGE_MATRICES,
                    },
                    o.done,
                    o.total,
                ),
                SmoothingStage::Factor(o) => (
                    match o.stage {
                        FactorStage::Analysis => MESHSEQ_SMOOTHING_STAGE_ANALYSIS,
                        FactorStage::Numeric => MESHSEQ_SMOOTHING_STAGE_NUMERIC,
                    },
                    o.done,
                    o.total,
                ),
            };
            let p = meshseq_smoothing_progress {
                steps_done: q.steps_done,
                steps_total: q.steps_total,
                stage,
                done,
                total,
            };
            // SAFETY: the caller's callback, called with its own user_data and a
            // pointer to a live struct, as documented.
            unsafe { f(user.get(), &p) == 0 }
        };
        let smoothed = crate::threads::install(move || {
            smooth_with_progress(
                &seq,
                &options,
                &Held {
                    vertices: &vertices,
                    frames: &frames,
                },
                &mut forward,
            )
        })?;
        let handle = meshseq_sequence::boxed(std::sync::Arc::new(smoothed.sequence));
        raw::write(out, handle, "out")
    })
}
