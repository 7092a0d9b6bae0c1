//! The error type of the fit crate.

use thiserror::Error;

/// What can go wrong reading measurements or fitting them.
#[derive(Debug, Error)]
pub enum FitError {
    /// The data file could not be read.
    #[error("cannot read {path}: {cause}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's error (in the message, not a `source()`:
        /// printing the error chain would state it twice).
        cause: std::io::Error,
    },
    /// The header of the data file is unusable.
    #[error("{path}: header: {message}")]
    Header {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A row of the data file is unusable.
    #[error("{path}: line {line}, column `{column}`: {message}")]
    Row {
        /// The file.
        path: String,
        /// Line number in the file (1-based).
        line: u64,
        /// The column (or `row` for the row as a whole).
        column: String,
        /// What is wrong.
        message: String,
    },
    /// The data file has no measurement rows.
    #[error("{path}: no measurements (every line is a comment, blank or the header)")]
    Empty {
        /// The file.
        path: String,
    },
    /// A `--free` or `--free-by` specification is malformed or names nothing.
    #[error("{spec}: {message}")]
    Spec {
        /// The specification as given.
        spec: String,
        /// What is wrong.
        message: String,
    },
    /// A shot needed by the fit failed.
    #[error("{origin}: {cause}")]
    Shot {
        /// Which row and parameter values.
        origin: String,
        /// The cause (in the message, not a `source()`, as for `Io`).
        cause: airgun::Error,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, FitError>;
