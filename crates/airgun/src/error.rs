//! The error type of the facade crate.

use airgun_model::ModelError;
use airgun_solve::SolveError;
use thiserror::Error;

/// Errors from input files, presets, overrides and shots.
#[derive(Debug, Error)]
pub enum Error {
    /// A file could not be read.
    #[error("cannot read {path}: {cause}")]
    Io {
        /// The path.
        path: String,
        /// The operating system's error (in the message, not a `source()`:
        /// printing the error chain would state it twice).
        cause: std::io::Error,
    },
    /// Malformed TOML or unknown or mistyped keys.
    #[error("{origin}: {message}")]
    Parse {
        /// File name or preset name.
        origin: String,
        /// What the parser said.
        message: String,
    },
    /// A value out of its range, reported in the units of the input file.
    #[error("{origin}: {key} = {value} is out of range: must be {allowed}")]
    Range {
        /// File name or preset name.
        origin: String,
        /// Input key, with its unit suffix.
        key: String,
        /// Value in the units of the key.
        value: f64,
        /// Accepted range in the units of the key.
        allowed: String,
    },
    /// Parameters that are valid alone but not together, or unusable input.
    #[error("{origin}: {message}")]
    Invalid {
        /// File name, preset name or option.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// An unknown preset name.
    #[error("unknown {kind} preset `{name}`; known presets: {known}")]
    UnknownPreset {
        /// "gun" or "pellet".
        kind: &'static str,
        /// The requested name.
        name: String,
        /// The available names.
        known: String,
    },
    /// The model rejected its parameters.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The integration failed.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
