//! Fit the airgun model to measured muzzle velocities.
//!
//! * [`data`]: the measurement CSV format (a row per configuration; mean and
//!   standard error, SD and shot count, or a chronograph string), read with
//!   the `csv` crate, every bad cell an error naming file, line and column;
//! * [`free`]: the free parameters, shared (`--free KEY`) or one per group
//!   (`--free-by pellet:pellet.skirt_friction`), with bounds;
//! * [`problem`]: the rows' shots and their sensitivities by central
//!   differences, fired in parallel;
//! * [`mod@solve`]: weighted Levenberg-Marquardt (the `levenberg-marquardt`
//!   crate, MINPACK's algorithm) in bound-respecting coordinates;
//! * [`mod@fit`]: standard errors and correlations from the sensitivities at
//!   the solution, the combinations the data cannot determine (from the
//!   singular values), residuals, and leave-one-out cross-validation.
//!
//! The residual of row `i` is `(v_model,i - v_measured,i) / se_i`, so the
//! fit minimises chi-squared; standard errors are those of the measurement
//! errors alone (multiply by `sqrt(chi2 / dof)` for the misfit-scaled ones).

#![warn(missing_docs)]

pub mod data;
mod error;
pub mod fit;
pub mod free;
pub mod problem;
pub mod solve;

pub use data::{MeasuredShot, StringStats};
pub use error::{FitError, Result};
pub use fit::{covers, fit, refit, Direction, Fit, FitOptions, FittedParameter, RowFit};
pub use free::{FreeSpec, Parameter};
pub use problem::{chronograph_velocity, FitSettings, Problem};
pub use solve::{solve, Solution};
