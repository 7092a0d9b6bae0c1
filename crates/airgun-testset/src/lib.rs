//! Stiff problems of the Bari test set for IVP solvers (Mazzia and
//! Magherini) with their published reference solutions (BEAM's computed
//! here), as plain ODEs for
//! the workspace's integrators, and a runner that measures mixed-error
//! significant correct digits, work counters and time ([`measure`]); the
//! table of `paper/TESTSET.md` ([`markdown`], `just testset`).
//!
//! Each problem carries its exact Jacobian (checked against central
//! differences by the tests) and the test set's tolerance convention
//! (`atol = atol_per_rtol * rtol`).

#![warn(missing_docs)]

mod problem;
pub mod problems;
mod report;
mod run;

pub use problem::{DenseJacobian, Problem, Rhs};
pub use report::{least_squares_slope, markdown, TestsetConfig};
pub use run::{measure, solve, Method, Run};
