//! A failed call of the C ABI: its status code and the detail message that
//! becomes the calling thread's last error. Errors of the Rust library convert
//! into it (their kind picks the status); the failures only the C boundary
//! knows — a NULL argument, a caller buffer too small — are made here.

use crate::status::*;

/// A failed call: `status` is never `MESHSEQ_OK`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Error {
    status: meshseq_status,
    message: String,
}

/// The result of an entry point's body.
pub(crate) type Result<T = (), E = Error> = std::result::Result<T, E>;

impl Error {
    /// A failure with `status` and a message naming the culprit.
    pub(crate) fn new(status: meshseq_status, message: impl Into<String>) -> Self {
        debug_assert_ne!(status, MESHSEQ_OK);
        Error {
            status,
            message: message.into(),
        }
    }

    /// `MESHSEQ_ERR_INVALID_ARGUMENT`.
    pub(crate) fn invalid_argument(message: impl Into<String>) -> Self {
        Error::new(MESHSEQ_ERR_INVALID_ARGUMENT, message)
    }

    /// `MESHSEQ_ERR_BUFFER_TOO_SMALL`.
    pub(crate) fn buffer_too_small(message: impl Into<String>) -> Self {
        Error::new(MESHSEQ_ERR_BUFFER_TOO_SMALL, message)
    }

    /// `MESHSEQ_ERR_NULL_ARGUMENT` for the required argument `name`.
    pub(crate) fn null(name: &str) -> Self {
        Error::new(
            MESHSEQ_ERR_NULL_ARGUMENT,
            format!("argument `{name}` is NULL"),
        )
    }

    /// The status code.
    pub(crate) fn status(&self) -> meshseq_status {
        self.status
    }

    /// The detail message.
    pub(crate) fn message(&self) -> &str {
        &self.message
    }
}

impl From<meshseq::Error> for Error {
    fn from(e: meshseq::Error) -> Self {
        Error::new(status_of(e.kind()), e.message())
    }
}

impl From<std::collections::TryReserveError> for Error {
    fn from(e: std::collections::TryReserveError) -> Self {
        meshseq::Error::from(e).into()
    }
}

/// `a * b` or `MESHSEQ_ERR_SIZE_OVERFLOW` naming `what`.
pub(crate) fn checked_mul(a: usize, b: usize, what: &str) -> Result<usize> {
    a.checked_mul(b).ok_or_else(|| {
        Error::new(
            MESHSEQ_ERR_SIZE_OVERFLOW,
            format!("{what}: {a} * {b} overflows"),
        )
    })
}
