//! `meshseq_sequence`: the rest mesh sequence handle.

use std::ffi::c_char;
use std::path::Path;
use std::sync::Arc;

use crate::boundary::{Handle, Opaque, call, call_on};
use crate::error::{Error, Result, checked_mul};
use crate::raw;
use crate::status::*;
use meshseq::geometry::Vec3;
use meshseq::{DegeneratePolicy, MeshSequence, SequenceOptions};

/// Zero-area and collapsing triangles are an error (default).
pub const MESHSEQ_DEGENERATE_FAIL: u32 = 0;
/// Zero-area and collapsing triangles are accepted and get zero weight on
/// the affected frame or interval.
pub const MESHSEQ_DEGENERATE_SKIP: u32 = 1;

/// Options of meshseq_sequence_new_f64() and friends. Initialise with
/// meshseq_sequence_options_default(), then change fields. Calls read it during the call only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct meshseq_sequence_options {
    /// `sizeof(meshseq_sequence_options)`, set by meshseq_sequence_options_default().
    pub struct_size: usize,
    /// MESHSEQ_DEGENERATE_FAIL (default) or MESHSEQ_DEGENERATE_SKIP; any other value is
    /// MESHSEQ_ERR_INVALID_ARGUMENT.
    pub degenerate_policy: u32,
}

crate::versioned::versioned!(meshseq_sequence_options {
    struct_size,
    degenerate_policy
});

impl Default for meshseq_sequence_options {
    fn default() -> Self {
        meshseq_sequence_options {
            struct_size: std::mem::size_of::<Self>(),
            degenerate_policy: MESHSEQ_DEGENERATE_FAIL,
        }
    }
}

impl meshseq_sequence_options {
    fn to_rust(self) -> Result<SequenceOptions> {
        let degenerate = match self.degenerate_policy {
            MESHSEQ_DEGENERATE_FAIL => DegeneratePolicy::Fail,
            MESHSEQ_DEGENERATE_SKIP => DegeneratePolicy::Skip,
            other => {
                return Err(Error::invalid_argument(format!(
                    "options.degenerate_policy is {other}; expected MESHSEQ_DEGENERATE_FAIL (0) or MESHSEQ_DEGENERATE_SKIP (1)"
                )));
            }
        };
        Ok(SequenceOptions { degenerate })
    }
}

/// A validated, immutable mesh sequence (opaque). Thread-safe for `const` calls.
pub struct meshseq_sequence {
    inner: Handle<Arc<MeshSequence>>,
}

impl Opaque for meshseq_sequence {
    type Inner = Arc<MeshSequence>;
    const NAME: &'static str = "sequence";
    fn handle(&self) -> &Handle<Arc<MeshSequence>> {
        &self.inner
    }
}

impl meshseq_sequence {
    pub(crate) fn boxed(sequence: Arc<MeshSequence>) -> *mut meshseq_sequence {
        Box::into_raw(Box::new(meshseq_sequence {
            inner: Handle::new(sequence),
        }))
    }
}

/// Fills `opts` with the defaults (and sets `opts->struct_size`).
///
/// @param opts Out: the options struct to initialise (every field is written). Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_options_default(
    opts: *mut meshseq_sequence_options,
) -> meshseq_status {
    call("meshseq_sequence_options_default", || {
        raw::write(opts, meshseq_sequence_options::default(), "opts")
    })
}

#[allow(clippy::too_many_arguments)] // mirrors the C signature
fn new_sequence<T: Copy + Into<f64>>(
    n_vertices: usize,
    n_triangles: usize,
    n_frames: usize,
    triangles: *const u32,
    positions: *const T,
    times: *const f64,
    opts: *const meshseq_sequence_options,
    out: *mut *mut meshseq_sequence,
) -> Result<()> {
    if out.is_null() {
        return Err(crate::boundary::null("out"));
    }
    let options = raw::options(opts, meshseq_sequence_options::default(), "opts")?.to_rust()?;
    if n_frames < 2 {
        return Err(Error::new(
            MESHSEQ_ERR_TOO_FEW_FRAMES,
            format!("K={n_frames}: at least 2 frames are needed"),
        ));
    }
    // Indices are 32-bit: larger counts can never be valid, so refuse them
    // before copying anything.
    if n_vertices > u32::MAX as usize {
        return Err(Error::new(
            MESHSEQ_ERR_SIZE_OVERFLOW,
            format!("V={n_vertices} does not fit 32-bit vertex indices"),
        ));
    }
    if n_triangles > (u32::MAX / 3) as usize {
        return Err(Error::new(
            MESHSEQ_ERR_SIZE_OVERFLOW,
            format!("F={n_triangles}: 3*F does not fit 32-bit indices"),
        ));
    }
    let n_corners = checked_mul(n_triangles, 3, "3*F")?;
    let n_points = checked_mul(n_vertices, n_frames, "V*K")?;
    // Global indices k*V + i are 32-bit: refuse before allocating V*K points.
    if n_points > u32::MAX as usize {
        return Err(Error::new(
            MESHSEQ_ERR_SIZE_OVERFLOW,
            format!(
                "V*K = {n_vertices}*{n_frames} = {n_points} does not fit 32-bit global \
                 indices k*V+i (at most {})",
                u32::MAX
            ),
        ));
    }
    let n_coords = checked_mul(n_points, 3, "V*K*3")?;
    let tris = raw::slice(triangles, n_corners, "triangles")?;
    let coords = raw::slice(positions, n_coords, "positions")?;
    let times = if times.is_null() {
        None
    } else {
        Some(raw::slice(times, n_frames, "times")?.to_vec())
    };
    let mut tri_vec: Vec<[u32; 3]> = Vec::new();
    tri_vec.try_reserve_exact(n_triangles)?;
    tri_vec.extend(tris.chunks_exact(3).map(|c| [c[0], c[1], c[2]]));
    let mut points: Vec<Vec3> = Vec::new();
    points.try_reserve_exact(n_points)?;
    points.extend(
        coords
            .chunks_exact(3)
            .map(|c| [c[0].into(), c[1].into(), c[2].into()]),
    );
    let sequence =
        crate::threads::install(|| MeshSequence::new(n_vertices, tri_vec, points, times, options))?;
    raw::write(out, meshseq_sequence::boxed(Arc::new(sequence)), "out")
}

/// Creates a sequence from double-precision positions. All inputs are copied (the
/// caller may free or change them on return); nothing is written to them.
///
/// @param n_vertices  V, the vertex count of every frame (>= 3, <= UINT32_MAX).
/// @param n_triangles F, the triangle count (>= 1; 3*F must fit uint32_t).
/// @param n_frames    K, the frame count (>= 2).
/// @param triangles   #F*3 uint32_t vertex indices (0-based, < V), triangle-major
///                    `[triangle][corner]`. Copied; must not be NULL.
/// @param positions   #K*V*3 doubles, frame-major `[frame][vertex][xyz]`: vertex i of frame k at
///                    `[(k*V + i)*3]`. Copied; must not be NULL.
/// @param times       #K doubles, finite and strictly increasing (copied), or NULL for 0, 1, ...,
///                    K-1.
/// @param opts        Options (read during the call only), or NULL for the defaults.
/// @param out         Out: the new sequence, owned by the caller (release with
///                    meshseq_sequence_free()). Must not be NULL; written only on success.
/// @return MESHSEQ_OK, or the validation error naming the culprit (MESHSEQ_ERR_TOO_FEW_FRAMES,
///         MESHSEQ_ERR_INDEX_OUT_OF_RANGE, MESHSEQ_ERR_REPEATED_VERTEX,
///         MESHSEQ_ERR_DUPLICATE_TRIANGLE, MESHSEQ_ERR_NON_MANIFOLD_EDGE,
///         MESHSEQ_ERR_ISOLATED_VERTEX, MESHSEQ_ERR_NON_FINITE_POSITION,
///         MESHSEQ_ERR_NON_FINITE_TIME, MESHSEQ_ERR_TIMES_NOT_INCREASING,
///         MESHSEQ_ERR_ZERO_AREA_TRIANGLE, MESHSEQ_ERR_COLLAPSING_TRIANGLE),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_INVALID_ARGUMENT (V or F is 0, a bad `opts`),
///         MESHSEQ_ERR_SIZE_OVERFLOW (V or 3*F beyond 32-bit indices, K*V*3 beyond size_t),
///         MESHSEQ_ERR_OUT_OF_MEMORY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_new_f64(
    n_vertices: usize,
    n_triangles: usize,
    n_frames: usize,
    triangles: *const u32,
    positions: *const f64,
    times: *const f64,
    opts: *const meshseq_sequence_options,
    out: *mut *mut meshseq_sequence,
) -> meshseq_status {
    call("meshseq_sequence_new_f64", || {
        new_sequence(
            n_vertices,
            n_triangles,
            n_frames,
            triangles,
            positions,
            times,
            opts,
            out,
        )
    })
}

/// Creates a sequence from single-precision positions (widened to double).
/// Same arguments, ownership and errors as meshseq_sequence_new_f64(), with
/// `positions` as #K*V*3 floats, frame-major.
///
/// @param n_vertices  V, the vertex count of every frame (>= 3, <= UINT32_MAX).
/// @param n_triangles F, the triangle count (>= 1; 3*F must fit uint32_t).
/// @param n_frames    K, the frame count (>= 2).
/// @param triangles   #F*3 uint32_t vertex indices (0-based, < V), triangle-major
///                    `[triangle][corner]`. Copied; must not be NULL.
/// @param positions   #K*V*3 floats, frame-major `[frame][vertex][xyz]`: vertex i of frame k at
///                    `[(k*V + i)*3]`. Copied; must not be NULL.
/// @param times       #K doubles, finite and strictly increasing (copied), or NULL for 0, 1, ...,
///                    K-1.
/// @param opts        Options (read during the call only), or NULL for the defaults.
/// @param out         Out: the new sequence, owned by the caller (release with
///                    meshseq_sequence_free()). Must not be NULL; written only on success.
/// @return MESHSEQ_OK, or the validation error naming the culprit (MESHSEQ_ERR_TOO_FEW_FRAMES,
///         MESHSEQ_ERR_INDEX_OUT_OF_RANGE, MESHSEQ_ERR_REPEATED_VERTEX,
///         MESHSEQ_ERR_DUPLICATE_TRIANGLE, MESHSEQ_ERR_NON_MANIFOLD_EDGE,
///         MESHSEQ_ERR_ISOLATED_VERTEX, MESHSEQ_ERR_NON_FINITE_POSITION,
///         MESHSEQ_ERR_NON_FINITE_TIME, MESHSEQ_ERR_TIMES_NOT_INCREASING,
///         MESHSEQ_ERR_ZERO_AREA_TRIANGLE, MESHSEQ_ERR_COLLAPSING_TRIANGLE),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_INVALID_ARGUMENT (V or F is 0, a bad `opts`),
///         MESHSEQ_ERR_SIZE_OVERFLOW (V or 3*F beyond 32-bit indices, K*V*3 beyond size_t),
///         MESHSEQ_ERR_OUT_OF_MEMORY or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_new_f32(
    n_vertices: usize,
    n_triangles: usize,
    n_frames: usize,
    triangles: *const u32,
    positions: *const f32,
    times: *const f64,
    opts: *const meshseq_sequence_options,
    out: *mut *mut meshseq_sequence,
) -> meshseq_status {
    call("meshseq_sequence_new_f32", || {
        new_sequence(
            n_vertices,
            n_triangles,
            n_frames,
            triangles,
            positions,
            times,
            opts,
            out,
        )
    })
}

/// Loads a folder of per-frame OBJ files (the files ending in .obj, any case, sorted by
/// file name; all with the same vertex count and faces; vertices are never merged by position).
///
/// @param dir   Path of the folder, NUL-terminated UTF-8. Read during the call only; must not be
///              NULL.
/// @param times #K doubles (K = number of .obj files), finite and strictly increasing (copied), or
///              NULL for 0, 1, ..., K-1.
/// @param opts  Options (read during the call only), or NULL for the defaults.
/// @param out   Out: the new sequence, owned by the caller (release with meshseq_sequence_free()).
///              Must not be NULL; written only on success.
/// @return MESHSEQ_OK, MESHSEQ_ERR_IO (missing folder, no .obj file), MESHSEQ_ERR_PARSE (file and
///         line in the message), MESHSEQ_ERR_FRAME_MISMATCH (the file that disagrees),
///         MESHSEQ_ERR_NULL_ARGUMENT (`dir` or `out`), MESHSEQ_ERR_INVALID_ARGUMENT (`dir` not
///         UTF-8, a bad `opts`), or any other error of meshseq_sequence_new_f64().
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_read_obj_dir(
    dir: *const c_char,
    times: *const f64,
    opts: *const meshseq_sequence_options,
    out: *mut *mut meshseq_sequence,
) -> meshseq_status {
    call("meshseq_sequence_read_obj_dir", || {
        if out.is_null() {
            return Err(crate::boundary::null("out"));
        }
        let dir = raw::c_str(dir, "dir")?;
        let options = raw::options(opts, meshseq_sequence_options::default(), "opts")?.to_rust()?;
        let n_frames = meshseq::io::frame_files(Path::new(dir))?.len();
        let times = if times.is_null() {
            None
        } else {
            Some(raw::slice(times, n_frames, "times")?.to_vec())
        };
        let sequence = crate::threads::install(|| {
            meshseq::io::read_obj_sequence(Path::new(dir), times, options)
        })?;
        raw::write(out, meshseq_sequence::boxed(Arc::new(sequence)), "out")
    })
}

/// Releases a sequence. NULL is a no-op. Objects built from it (Laplacians,
/// sessions) stay valid: they keep what they need.
///
/// @param sequence The sequence to release (owned by the caller until now), or NULL. It must not be
///                 in use by another call; it is invalid afterwards.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_free(sequence: *mut meshseq_sequence) {
    let _ = call("meshseq_sequence_free", || {
        crate::boundary::free_handle("meshseq_sequence_free", sequence)
    });
}

/// Counts of a sequence. Any out-pointer may be NULL (that count is skipped).
///
/// @param sequence    The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param n_vertices  Out (may be NULL): V.
/// @param n_triangles Out (may be NULL): F.
/// @param n_frames    Out (may be NULL): K.
/// @param n_edges     Out (may be NULL): E, the number of unique edges.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (sequence NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_counts(
    sequence: *const meshseq_sequence,
    n_vertices: *mut usize,
    n_triangles: *mut usize,
    n_frames: *mut usize,
    n_edges: *mut usize,
) -> meshseq_status {
    call_on("meshseq_sequence_counts", sequence, |s| {
        raw::write_optional(n_vertices, s.n_vertices());
        raw::write_optional(n_triangles, s.n_triangles());
        raw::write_optional(n_frames, s.n_frames());
        raw::write_optional(n_edges, s.connectivity().n_edges());
        Ok(())
    })
}

/// Copies the triangles, #F*3 vertex indices, triangle-major, as given at creation.
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #F*3 uint32_t; must not be NULL.
/// @param capacity Number of uint32_t `out` holds (>= 3*F).
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_BUFFER_TOO_SMALL,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_triangles(
    sequence: *const meshseq_sequence,
    out: *mut u32,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_sequence_triangles", sequence, |s| {
        raw::copy_out(
            s.connectivity().triangles().as_flattened(),
            out,
            capacity,
            "out",
        )
    })
}

/// Copies the unique edges, #E*2 vertex indices: pairs `(i, j)` with `i < j`,
/// sorted lexicographically (the order of all per-edge arrays of the library).
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #E*2 uint32_t, edge-major `[edge][end]`; must not be NULL.
/// @param capacity Number of uint32_t `out` holds (>= 2*E).
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_BUFFER_TOO_SMALL,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_edges(
    sequence: *const meshseq_sequence,
    out: *mut u32,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_sequence_edges", sequence, |s| {
        raw::copy_out(
            s.connectivity().edges().as_flattened(),
            out,
            capacity,
            "out",
        )
    })
}

fn frame_of(s: &MeshSequence, frame: usize) -> Result<&[Vec3]> {
    if frame >= s.n_frames() {
        return Err(Error::invalid_argument(format!(
            "frame {frame} is out of range (K={})",
            s.n_frames()
        )));
    }
    Ok(s.frame(frame))
}

/// Copies the positions of one frame as doubles.
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param frame    Frame index k < K.
/// @param out      Out: receives #V*3 doubles, `[vertex][xyz]` (vertex i at `[3*i]`); must not be
///                 NULL.
/// @param capacity Number of doubles `out` holds (>= 3*V).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame out of range),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_frame_positions_f64(
    sequence: *const meshseq_sequence,
    frame: usize,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_sequence_frame_positions_f64", sequence, |s| {
        raw::copy_out(frame_of(s, frame)?.as_flattened(), out, capacity, "out")
    })
}

/// Copies the positions of one frame as floats (rounded from double).
/// Same arguments and errors as meshseq_sequence_frame_positions_f64().
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param frame    Frame index k < K.
/// @param out      Out: receives #V*3 floats, `[vertex][xyz]` (vertex i at `[3*i]`); must not be
///                 NULL.
/// @param capacity Number of floats `out` holds (>= 3*V).
/// @return MESHSEQ_OK, MESHSEQ_ERR_INVALID_ARGUMENT (frame out of range),
///         MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_frame_positions_f32(
    sequence: *const meshseq_sequence,
    frame: usize,
    out: *mut f32,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_sequence_frame_positions_f32", sequence, |s| {
        raw::copy_out_f32(frame_of(s, frame)?.as_flattened(), out, capacity, "out")
    })
}

/// Copies the frame times.
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param out      Out: receives #K doubles, increasing; must not be NULL.
/// @param capacity Number of doubles `out` holds (>= K).
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_BUFFER_TOO_SMALL,
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL; on failure nothing is written.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_times(
    sequence: *const meshseq_sequence,
    out: *mut f64,
    capacity: usize,
) -> meshseq_status {
    call_on("meshseq_sequence_times", sequence, |s| {
        raw::copy_out(s.times(), out, capacity, "out")
    })
}

/// The axis-aligned bounding box of all positions of all frames.
///
/// @param sequence The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param out_min  Out: 3 doubles, the smallest x, y, z. Must not be NULL.
/// @param out_max  Out: 3 doubles, the largest x, y, z. Must not be NULL.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (nothing written), MESHSEQ_ERR_POISONED or
///         MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_bounding_box(
    sequence: *const meshseq_sequence,
    out_min: *mut f64,
    out_max: *mut f64,
) -> meshseq_status {
    call_on("meshseq_sequence_bounding_box", sequence, |s| {
        let (lo, hi) = s.bounding_box();
        let min = raw::slice_mut(out_min, 3, "out_min")?;
        let max = raw::slice_mut(out_max, 3, "out_max")?;
        min.copy_from_slice(&lo);
        max.copy_from_slice(&hi);
        Ok(())
    })
}

/// Numbers of degenerate triangles accepted under MESHSEQ_DEGENERATE_SKIP
/// (both 0 under MESHSEQ_DEGENERATE_FAIL). Out-pointers may be NULL.
///
/// @param sequence     The sequence (borrowed for the call; not changed). Must not be NULL.
/// @param n_zero_area  Out (may be NULL): number of (frame, triangle) pairs with zero area.
/// @param n_collapsing Out (may be NULL): number of (interval, triangle) pairs that collapse
///                     between two frames.
/// @return MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT (sequence NULL; nothing written),
///         MESHSEQ_ERR_POISONED or MESHSEQ_ERR_INTERNAL.
#[unsafe(no_mangle)]
pub extern "C" fn meshseq_sequence_degenerate_counts(
    sequence: *const meshseq_sequence,
    n_zero_area: *mut usize,
    n_collapsing: *mut usize,
) -> meshseq_status {
    call_on("meshseq_sequence_degenerate_counts", sequence, |s| {
        raw::write_optional(n_zero_area, s.degeneracies().zero_area.len());
        raw::write_optional(n_collapsing, s.degeneracies().collapsing.len());
        Ok(())
    })
}
