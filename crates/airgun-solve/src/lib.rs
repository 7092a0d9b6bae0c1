//! Integrators and the hybrid event driver.
//!
//! This crate knows nothing about airguns: it integrates any [`HybridSystem`],
//! a set of ODEs `dy/dt = f(mode, t, y)` whose discrete `mode` changes when a
//! root function crosses zero. The physics crate implements the trait through
//! a thin adapter one layer up.

#![warn(missing_docs)]

mod adaptive;
mod banded;
mod bordered;
mod diffsol_eqn;
mod error;
mod euler;
mod jac_matrix;
mod system;

pub use adaptive::{adaptive, AdaptiveSettings, LinearSolverKind, Method};
pub use bordered::BorderedLu;
pub use diffsol_eqn::HybridEqn;
pub use error::{SolveError, SolveResult};
pub use euler::{euler, EulerSettings};
pub use jac_matrix::JacMatrix;
pub use system::{Event, HybridSystem, Jump, Solution, Stats, StopReason};
