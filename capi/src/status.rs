//! Status codes of the C ABI. Numbered explicitly, never renumbered; a retired
//! code stays reserved.

use meshseq::ErrorKind;

/// Result of every fallible call: `MESHSEQ_OK` (0) or an error code.
/// The detail of the calling thread's last failure is in
/// meshseq_last_error_message().
pub type meshseq_status = i32;

/// Success.
pub const MESHSEQ_OK: meshseq_status = 0;
/// A required pointer argument is NULL.
pub const MESHSEQ_ERR_NULL_ARGUMENT: meshseq_status = 1;
/// An argument is outside its documented domain (count, option, index, struct_size).
pub const MESHSEQ_ERR_INVALID_ARGUMENT: meshseq_status = 2;
/// A size computation overflows size_t (or 32-bit indices).
pub const MESHSEQ_ERR_SIZE_OVERFLOW: meshseq_status = 3;
/// An allocation failed.
pub const MESHSEQ_ERR_OUT_OF_MEMORY: meshseq_status = 4;
/// A bug in the library (a caught panic); the handle involved is poisoned.
pub const MESHSEQ_ERR_INTERNAL: meshseq_status = 5;
/// The handle was poisoned by an earlier internal error and refuses work.
pub const MESHSEQ_ERR_POISONED: meshseq_status = 6;
/// A caller buffer is smaller than the result.
pub const MESHSEQ_ERR_BUFFER_TOO_SMALL: meshseq_status = 7;
/// An array length does not match the object it is used with.
pub const MESHSEQ_ERR_DIMENSION_MISMATCH: meshseq_status = 8;
/// Fewer than two frames.
pub const MESHSEQ_ERR_TOO_FEW_FRAMES: meshseq_status = 20;
/// A triangle references a vertex index >= V.
pub const MESHSEQ_ERR_INDEX_OUT_OF_RANGE: meshseq_status = 21;
/// A triangle uses one vertex twice.
pub const MESHSEQ_ERR_REPEATED_VERTEX: meshseq_status = 22;
/// Two triangles have the same vertices.
pub const MESHSEQ_ERR_DUPLICATE_TRIANGLE: meshseq_status = 23;
/// An edge has more than two triangles.
pub const MESHSEQ_ERR_NON_MANIFOLD_EDGE: meshseq_status = 24;
/// A vertex belongs to no triangle.
pub const MESHSEQ_ERR_ISOLATED_VERTEX: meshseq_status = 25;
/// A position coordinate is NaN or infinite.
pub const MESHSEQ_ERR_NON_FINITE_POSITION: meshseq_status = 26;
/// A frame time is NaN or infinite.
pub const MESHSEQ_ERR_NON_FINITE_TIME: meshseq_status = 27;
/// Frame times are not strictly increasing.
pub const MESHSEQ_ERR_TIMES_NOT_INCREASING: meshseq_status = 28;
/// A triangle has zero area at a frame.
pub const MESHSEQ_ERR_ZERO_AREA_TRIANGLE: meshseq_status = 29;
/// A triangle collapses between two frames.
pub const MESHSEQ_ERR_COLLAPSING_TRIANGLE: meshseq_status = 30;
/// A time integral did not converge within the quadrature depth limit.
pub const MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED: meshseq_status = 40;
/// An eigensolver did not reach its tolerance within its restart limit.
pub const MESHSEQ_ERR_NOT_CONVERGED: meshseq_status = 41;
/// A result (energy, residual, position, solution) is not finite: the input's scale overflows
/// double precision (e.g. squared lengths of coordinates near 1e160), or an iterative kernel
/// failed within its bound; the message names the quantity. Nothing was written.
pub const MESHSEQ_ERR_NON_FINITE_RESULT: meshseq_status = 42;
/// A system matrix is singular or indefinite.
pub const MESHSEQ_ERR_NOT_POSITIVE_DEFINITE: meshseq_status = 50;
/// Nothing anchors a region of an editing session (its solve would be singular).
pub const MESHSEQ_ERR_UNANCHORED: meshseq_status = 51;
/// A long computation was cancelled by its progress callback.
pub const MESHSEQ_ERR_CANCELLED: meshseq_status = 60;
/// A file could not be read or written.
pub const MESHSEQ_ERR_IO: meshseq_status = 70;
/// A file is malformed.
pub const MESHSEQ_ERR_PARSE: meshseq_status = 71;
/// The frame files of a sequence disagree (vertex count or faces).
pub const MESHSEQ_ERR_FRAME_MISMATCH: meshseq_status = 72;
/// The handle is inside another call (re-entered from its own progress callback, or used from a
/// second thread against the threading rules); nothing was done and the handle is unchanged.
pub const MESHSEQ_ERR_BUSY: meshseq_status = 80;

/// The status code of an error kind.
pub(crate) fn status_of(kind: ErrorKind) -> meshseq_status {
    use ErrorKind as K;
    match kind {
        K::InvalidArgument => MESHSEQ_ERR_INVALID_ARGUMENT,
        K::SizeOverflow => MESHSEQ_ERR_SIZE_OVERFLOW,
        K::OutOfMemory => MESHSEQ_ERR_OUT_OF_MEMORY,
        K::Internal => MESHSEQ_ERR_INTERNAL,
        K::TooFewFrames => MESHSEQ_ERR_TOO_FEW_FRAMES,
        K::IndexOutOfRange => MESHSEQ_ERR_INDEX_OUT_OF_RANGE,
        K::RepeatedVertex => MESHSEQ_ERR_REPEATED_VERTEX,
        K::DuplicateTriangle => MESHSEQ_ERR_DUPLICATE_TRIANGLE,
        K::NonManifoldEdge => MESHSEQ_ERR_NON_MANIFOLD_EDGE,
        K::IsolatedVertex => MESHSEQ_ERR_ISOLATED_VERTEX,
        K::NonFinitePosition => MESHSEQ_ERR_NON_FINITE_POSITION,
        K::NonFiniteTime => MESHSEQ_ERR_NON_FINITE_TIME,
        K::TimesNotIncreasing => MESHSEQ_ERR_TIMES_NOT_INCREASING,
        K::ZeroAreaTriangle => MESHSEQ_ERR_ZERO_AREA_TRIANGLE,
        K::CollapsingTriangle => MESHSEQ_ERR_COLLAPSING_TRIANGLE,
        K::QuadratureNotConverged => MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED,
        K::NotPositiveDefinite => MESHSEQ_ERR_NOT_POSITIVE_DEFINITE,
        K::DimensionMismatch => MESHSEQ_ERR_DIMENSION_MISMATCH,
        K::Io => MESHSEQ_ERR_IO,
        K::Parse => MESHSEQ_ERR_PARSE,
        K::FrameMismatch => MESHSEQ_ERR_FRAME_MISMATCH,
        K::Cancelled => MESHSEQ_ERR_CANCELLED,
        K::Unanchored => MESHSEQ_ERR_UNANCHORED,
        K::NotConverged => MESHSEQ_ERR_NOT_CONVERGED,
        K::NonFiniteResult => MESHSEQ_ERR_NON_FINITE_RESULT,
        // Every kind of the library has its code above; a kind added without
        // one is a bug, reported as such rather than as a wrong code.
        _ => MESHSEQ_ERR_INTERNAL,
    }
}

/// Static, NUL-terminated description of a status code.
pub(crate) fn describe(status: meshseq_status) -> &'static str {
    match status {
        MESHSEQ_OK => "success\0",
        MESHSEQ_ERR_NULL_ARGUMENT => "a required pointer argument is NULL\0",
        MESHSEQ_ERR_INVALID_ARGUMENT => "invalid argument\0",
        MESHSEQ_ERR_SIZE_OVERFLOW => "size overflow\0",
        MESHSEQ_ERR_OUT_OF_MEMORY => "out of memory\0",
        MESHSEQ_ERR_INTERNAL => "internal error\0",
        MESHSEQ_ERR_POISONED => "handle poisoned by an earlier internal error\0",
        MESHSEQ_ERR_BUFFER_TOO_SMALL => "buffer too small\0",
        MESHSEQ_ERR_DIMENSION_MISMATCH => "dimension mismatch\0",
        MESHSEQ_ERR_TOO_FEW_FRAMES => "fewer than two frames\0",
        MESHSEQ_ERR_INDEX_OUT_OF_RANGE => "vertex index out of range\0",
        MESHSEQ_ERR_REPEATED_VERTEX => "triangle repeats a vertex\0",
        MESHSEQ_ERR_DUPLICATE_TRIANGLE => "duplicate triangle\0",
        MESHSEQ_ERR_NON_MANIFOLD_EDGE => "non-manifold edge\0",
        MESHSEQ_ERR_ISOLATED_VERTEX => "isolated vertex\0",
        MESHSEQ_ERR_NON_FINITE_POSITION => "non-finite position\0",
        MESHSEQ_ERR_NON_FINITE_TIME => "non-finite frame time\0",
        MESHSEQ_ERR_TIMES_NOT_INCREASING => "frame times not strictly increasing\0",
        MESHSEQ_ERR_ZERO_AREA_TRIANGLE => "zero-area triangle\0",
        MESHSEQ_ERR_COLLAPSING_TRIANGLE => "triangle collapses between frames\0",
        MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED => "time quadrature did not converge\0",
        MESHSEQ_ERR_NOT_CONVERGED => "eigensolver did not converge\0",
        MESHSEQ_ERR_NON_FINITE_RESULT => "result not finite\0",
        MESHSEQ_ERR_NOT_POSITIVE_DEFINITE => "matrix not positive definite\0",
        MESHSEQ_ERR_UNANCHORED => "region not anchored\0",
        MESHSEQ_ERR_CANCELLED => "cancelled\0",
        MESHSEQ_ERR_IO => "i/o error\0",
        MESHSEQ_ERR_PARSE => "malformed file\0",
        MESHSEQ_ERR_FRAME_MISMATCH => "frames disagree\0",
        MESHSEQ_ERR_BUSY => "handle busy: another call on it is running\0",
        _ => "unknown status code\0",
    }
}
