//! Integrators and the hybrid event driver.
//!
//! This crate knows nothing about airguns: it integrates any [`HybridSystem`],
//! a set of ODEs `dy/dt = f(mode, t, y)` whose discrete `mode` changes when a
//! root function crosses zero. The physics crate implements the trait through
//! a thin adapter one layer up.

#![warn(missing_docs)]

mod error;
mod euler;
mod system;

pub use error::{SolveError, SolveResult};
pub use euler::{euler, EulerSettings};
pub use system::{Event, HybridSystem, Jump, Solution, Stats, StopReason};
