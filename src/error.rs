//! The library's error type: a kind (what went wrong, stable) and a message
//! (which face, which frame, which argument).

use std::fmt;
use std::sync::Arc;

use rayon::prelude::*;

/// What went wrong. Each kind maps to exactly one C status code, so kinds are
/// only ever added, never renumbered or merged.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// An argument is outside its documented domain (a count, an option, a window).
    InvalidArgument,
    /// A size computation (`V*K*3`, `3*F`, ...) overflows `usize`.
    SizeOverflow,
    /// An allocation failed.
    OutOfMemory,
    /// A bug in the library (a caught panic).
    Internal,
    /// Fewer than two frames.
    TooFewFrames,
    /// A triangle references a vertex index `>= V`.
    IndexOutOfRange,
    /// A triangle uses one vertex twice.
    RepeatedVertex,
    /// Two triangles have the same vertex set.
    DuplicateTriangle,
    /// An edge has more than two incident triangles.
    NonManifoldEdge,
    /// A vertex belongs to no triangle.
    IsolatedVertex,
    /// A position coordinate is NaN or infinite.
    NonFinitePosition,
    /// A frame time is NaN or infinite.
    NonFiniteTime,
    /// Frame times are not strictly increasing.
    TimesNotIncreasing,
    /// A triangle has zero area at a frame.
    ZeroAreaTriangle,
    /// A triangle collapses between two frames.
    CollapsingTriangle,
    /// A time integral did not converge within the quadrature depth limit.
    QuadratureNotConverged,
    /// A system matrix is singular or indefinite.
    NotPositiveDefinite,
    /// An array has the wrong length for the object it is used with.
    DimensionMismatch,
    /// A file could not be read or written.
    Io,
    /// A file is malformed.
    Parse,
    /// The frames of a sequence disagree (vertex count or faces).
    FrameMismatch,
    /// A long computation was cancelled by its progress callback.
    Cancelled,
    /// A region that nothing anchors (its solve would be singular).
    Unanchored,
    /// An iterative eigensolver did not reach its tolerance within its
    /// restart limit.
    NotConverged,
    /// A result (energy, residual, position) is not finite: the input's
    /// scale overflows the arithmetic, or an iterative kernel failed.
    NonFiniteResult,
}

/// An error with a message naming the culprit, and for [`ErrorKind::Io`]
/// the operating system's error as its [`source`](std::error::Error::source).
#[derive(Debug, Clone)]
pub struct Error {
    kind: ErrorKind,
    message: String,
    source: Option<Arc<std::io::Error>>,
}

impl Error {
    /// An error of `kind` with a human-readable `message`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        Error {
            kind,
            message: message.into(),
            source: None,
        }
    }

    /// An [`ErrorKind::Io`] error on `path` caused by `cause` (its source);
    /// the message is `"{path}: {cause}"`.
    pub fn io(path: &std::path::Path, cause: std::io::Error) -> Self {
        Error {
            kind: ErrorKind::Io,
            message: format!("{}: {cause}", path.display()),
            source: Some(Arc::new(cause)),
        }
    }

    /// Shorthand for [`ErrorKind::InvalidArgument`].
    pub fn invalid_argument(message: impl Into<String>) -> Self {
        Error::new(ErrorKind::InvalidArgument, message)
    }

    /// The error's kind.
    pub fn kind(&self) -> ErrorKind {
        self.kind
    }

    /// The detail message (never empty for errors made by the library).
    pub fn message(&self) -> &str {
        &self.message
    }

    /// A cancellation (a progress callback asked to stop inside a stage of a
    /// longer job) with `context: ` before its message, saying where in
    /// the job it stopped; any other error unchanged.
    pub(crate) fn cancelled_in(mut self, context: impl fmt::Display) -> Self {
        if self.kind == ErrorKind::Cancelled {
            self.message = format!("{context}: {}", self.message);
        }
        self
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Errors are equal when their kinds and messages are (the I/O cause, if
/// any, is part of the message).
impl PartialEq for Error {
    fn eq(&self, other: &Self) -> bool {
        self.kind == other.kind && self.message == other.message
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source
            .as_deref()
            .map(|e| e as &(dyn std::error::Error + 'static))
    }
}

impl From<std::collections::TryReserveError> for Error {
    fn from(e: std::collections::TryReserveError) -> Self {
        Error::new(ErrorKind::OutOfMemory, format!("allocation failed: {e}"))
    }
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// `a * b` or a [`ErrorKind::SizeOverflow`] error naming `what`.
pub(crate) fn checked_mul(a: usize, b: usize, what: &str) -> Result<usize> {
    a.checked_mul(b).ok_or_else(|| {
        Error::new(
            ErrorKind::SizeOverflow,
            format!("{what}: {a} * {b} overflows"),
        )
    })
}

/// A vector of `len` copies of `value`, failing with `OutOfMemory` instead of aborting.
///
/// Large vectors are filled on the rayon pool: the fill is their first touch,
/// so the page faults of the operator's big arrays are spread over the threads
/// instead of serialising the parallel assembly.
pub(crate) fn try_vec<T: Clone + Send + Sync>(len: usize, value: T) -> Result<Vec<T>> {
    const PARALLEL_FILL: usize = 1 << 16;
    let mut v = Vec::new();
    v.try_reserve_exact(len)?;
    if len >= PARALLEL_FILL {
        // Writes into the reserved capacity (no reallocation).
        v.par_extend(rayon::iter::repeat_n(value, len));
    } else {
        v.resize(len, value);
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_cancellation_is_told_where_it_stopped() {
        let cancelled = Error::new(ErrorKind::Cancelled, "cancelled by the callback")
            .cancelled_in(format_args!("step {} of {}", 2, 3));
        assert_eq!(cancelled.kind(), ErrorKind::Cancelled);
        assert_eq!(
            cancelled.message(),
            "step 2 of 3: cancelled by the callback"
        );
        let other = Error::invalid_argument("frame 4 is out of range").cancelled_in("step 2 of 3");
        assert_eq!(other.kind(), ErrorKind::InvalidArgument);
        assert_eq!(other.message(), "frame 4 is out of range");
    }
}
