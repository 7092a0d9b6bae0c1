//! Integrators and the hybrid event driver.
//!
//! This crate knows nothing about airguns: it integrates any [`HybridSystem`],
//! a set of ODEs `dy/dt = f(mode, t, y)` whose discrete `mode` changes when a
//! root function crosses zero. The physics crate implements the trait through
//! a thin adapter one layer up.
//!
//! * [`euler`]: fixed-step explicit Euler with events located by linear
//!   interpolation inside the step (the paper's integrator).
//! * [`adaptive`]: diffsol's BDF, TR-BDF2, ESDIRK34 and Tsit45 behind one
//!   [`Method`] choice. The system supplies its Jacobian in full through a
//!   fixed sparsity pattern ([`HybridSystem::jacobian_pattern`]), never probed,
//!   because entries that appear only in some modes would be missed. Storage
//!   and linear solver are chosen by [`LinearSolverKind`]: nalgebra dense LU,
//!   faer sparse LU, or [`BorderedLu`] (banded LU of a leading block plus a
//!   dense Schur complement of the border, found from the sparsity alone).
//!
//! * [`ndf`]: a native variable-order NDF/BDF (orders 1-5, `ode15s`-style)
//!   on plain slices with [`BorderedFactor`] for the Newton matrix, the
//!   same method as diffsol's BDF without the generic layers around it; while
//!   its steps are short against a [`NonStiffBlock`]'s period, the Newton
//!   matrix leaves that block's couplings out. Where the CPU has AVX2 its
//!   step runs a second compilation of the same code with 4-lane vector
//!   loops (chosen at run time; the same operations, the same results).
//!
//! * [`partitioned`]: velocity Verlet for a mechanical chain, an L-stable
//!   SDIRK2 for the small stiff remainder, error control that can leave the
//!   chain's interior out (for systems that provide a [`Partition`]).
//!
//! All return the same [`Solution`] with an event list and [`Stats`].
//!
//! # Adding an integrator
//!
//! Write a function with the signature of [`euler`] (system, initial time,
//! state and mode, settings, observer) that steps the system, checks the
//! root functions after each step (events fire when a root goes from positive
//! to zero or below), calls [`HybridSystem::on_root`] at the located root time,
//! continues in the returned mode and stops on a terminal jump; then add a
//! variant to `airgun::Integrator` and to the CLI's `--integrator`. The
//! integrator tests in `crates/airgun/tests/integrators.rs` show the checks a
//! new method should pass.

#![warn(missing_docs)]

mod adaptive;
mod banded;
mod bordered;
mod bordered_factor;
mod diffsol_eqn;
mod driver;
mod error;
mod euler;
mod jac_matrix;
mod ndf;
mod ndf_kernels;
mod ndf_step;
mod partial;
mod partitioned;
mod partitioned_step;
mod reduced;
mod system;
#[cfg(test)]
mod test_util;

pub use adaptive::{adaptive, AdaptiveSettings, LinearSolverKind, Method};
pub use bordered::BorderedLu;
pub use bordered_factor::BorderedFactor;
pub use diffsol_eqn::HybridEqn;
pub use error::{SolveError, SolveResult};
pub use euler::{euler, EulerSettings};
pub use jac_matrix::JacMatrix;
pub use ndf::{ndf, Formula, NdfSettings};
pub use partial::NonStiffBlock;
pub use partitioned::{partitioned, Partition, PartitionedSettings};
pub use reduced::ReducedFactor;
pub use system::{Event, HybridSystem, Jump, Solution, Stats, StopReason};
