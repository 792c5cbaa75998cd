//! The tool's error type: a one-line message and the exit code it maps to.

use std::fmt;

/// Exit code of a runtime error: bad input data, an impossible edit, a failed
/// computation or an I/O failure.
pub const EXIT_RUNTIME: u8 = 1;
/// Exit code of a usage error: the command line itself is wrong (an unknown
/// flag, a missing argument, a value that does not parse); clap reports these.
pub const EXIT_USAGE: u8 = 2;

/// An error to show as `meshseq: error: <message>`.
#[derive(Debug)]
pub struct CliError {
    code: u8,
    message: String,
}

impl CliError {
    /// A runtime error (exit code [`EXIT_RUNTIME`]).
    pub fn runtime(message: impl Into<String>) -> Self {
        CliError {
            code: EXIT_RUNTIME,
            message: message.into(),
        }
    }

    /// A usage error found after parsing (exit code [`EXIT_USAGE`]): flags
    /// that parse alone but do not go together.
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            code: EXIT_USAGE,
            message: message.into(),
        }
    }

    /// The process exit code.
    pub fn code(&self) -> u8 {
        self.code
    }

    /// Prefixes the message with what was being done (`"{context}: {message}"`).
    pub fn context(self, context: impl fmt::Display) -> Self {
        CliError {
            code: self.code,
            message: format!("{context}: {}", self.message),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // One line on stderr, whatever the source put in the message.
        f.write_str(&self.message.replace('\n', " "))
    }
}

impl From<meshseq::Error> for CliError {
    fn from(e: meshseq::Error) -> Self {
        // The library's messages already name the file, line, frame or vertex.
        CliError::runtime(e.message())
    }
}

/// `std::io::Error` about `path`.
pub fn io_error(path: &std::path::Path, e: std::io::Error) -> CliError {
    CliError::runtime(format!("{}: {e}", path.display()))
}

/// Result with a [`CliError`].
pub type CliResult<T> = Result<T, CliError>;
