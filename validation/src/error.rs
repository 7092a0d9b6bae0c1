//! The error type of the validation crate.

use thiserror::Error;

/// What can go wrong while validating.
#[derive(Debug, Error)]
pub enum ValidationError {
    /// A shot or an input failed.
    #[error(transparent)]
    Airgun(#[from] airgun::Error),
    /// A fit failed.
    #[error(transparent)]
    Fit(#[from] airgun_fit::FitError),
    /// No coefficient in range reproduces the target velocity.
    #[error("no skirt friction coefficient in [0, {max}] gives {target} m/s (closest: {best:.2} m/s)", max = crate::calibrate::COEFFICIENT_MAX)]
    Unreachable {
        /// Target velocity, m/s.
        target: f64,
        /// Velocity at the end of the search range, m/s.
        best: f64,
    },
    /// A figure could not be written.
    #[error(transparent)]
    Plot(#[from] airgun_plot::PlotError),
    /// Writing the report failed.
    #[error("cannot write {path}: {message}")]
    Write {
        /// The path.
        path: String,
        /// The cause.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, ValidationError>;
