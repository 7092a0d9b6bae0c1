//! The error type of the paper reproduction and the numerics study.

use thiserror::Error;

/// What can go wrong while reproducing the paper or running the study.
#[derive(Debug, Error)]
pub enum PaperError {
    /// A shot or an input failed.
    #[error(transparent)]
    Airgun(#[from] airgun::Error),
    /// A calibration against the paper's data failed.
    #[error(transparent)]
    Validation(#[from] airgun_validation::ValidationError),
    /// A figure could not be written.
    #[error(transparent)]
    Plot(#[from] airgun_plot::PlotError),
    /// A report or data file could not be written.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The path.
        path: String,
        /// The cause.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PaperError>;
