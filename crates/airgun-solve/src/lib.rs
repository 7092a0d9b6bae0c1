//! Integrators and the hybrid event loop.
//!
//! This crate knows nothing about airguns: it integrates any [`HybridSystem`],
//! a set of ODEs `dy/dt = f(mode, t, y)` whose discrete `mode` changes when a
//! root function crosses zero, with the system's own event type
//! ([`HybridSystem::Event`]). The physics crate implements the trait through
//! a thin adapter one layer up.
//!
//! The source follows the architecture:
//!
//! * `hybrid/`: the trait ([`HybridSystem`], [`Jump`]), what a system may say
//!   about its structure ([`Partition`], [`NonStiffBlock`]), the solution
//!   types ([`Solution`], [`Event`], [`StopReason`], [`Stats`]), root
//!   location ([`crossing`], [`locate_root`]) and the one event loop,
//!   [`integrate`], that runs every method (a [`Stepper`]) within
//!   [`Limits`]: time and step limits, the root test after every step,
//!   events, the [`ChatterGuard`], the state check, the observer; with
//!   [`integrate_dense`] (and [`ndf_dense`]) also the states at requested
//!   output times from each method's dense output ([`Stepper::interpolate`]).
//!   [`Ode`] is a plain ODE for users outside the model: a right-hand side,
//!   an exact Jacobian or finite differences grouped by a colouring of the
//!   pattern ([`colour_columns`]), per-component absolute tolerances.
//! * `methods/`: the workspace's own steppers. [`EulerStepper`] (the
//!   paper's fixed-step explicit Euler; events by linear interpolation inside
//!   the step); [`NdfStepper`] (a variable-order NDF/BDF, orders 1-5,
//!   `ode15s`-style, on plain slices with [`BorderedFactor`] for the Newton
//!   matrix; while its steps are short against a [`NonStiffBlock`]'s period
//!   the Newton matrix leaves that block's couplings out; where the CPU has
//!   AVX2 its step runs a second compilation of the same code with 4-lane
//!   vector loops, the same operations and results); [`PartitionedStepper`]
//!   (velocity Verlet for a mechanical chain, an L-stable SDIRK2 for the
//!   small stiff remainder, error control that can leave the chain's
//!   interior out); [`Switching`] (a non-stiff and a stiff stepper as one,
//!   changing between them where an estimate of `h |lambda|` by power
//!   iteration, [`SpectralRadius`], says the explicit step is held by its
//!   stability, as LSODA does; [`tsit45_ndf`] runs it with diffsol's
//!   Tsit45 and the native NDF; [`ndf_modal`] with the native NDF and the
//!   modal scheme, on a linear chain's highest frequency and a trial of the
//!   modal scheme that decides whether it pays).
//! * `linalg/`: banded and dense LU, the banded-plus-border factorisation
//!   ([`BorderedFactor`]), the same after eliminating two-entry rows
//!   ([`ReducedFactor`]), the partial Newton matrix.
//! * `cvode/` (cargo feature `cvode`): SUNDIALS CVODE's BDF (`cvode`, `CvodeSettings`) as a
//!   stepper of the same loop, with the analytic Jacobian on a custom direct
//!   linear solver over [`ReducedFactor`] and its own root finding.
//! * `diffsol/`: diffsol's BDF, TR-BDF2, ESDIRK34 and Tsit45 behind one
//!   [`Method`] choice ([`adaptive`]), as a stepper of the same loop. The
//!   system supplies its Jacobian in full through a fixed sparsity pattern
//!   ([`HybridSystem::jacobian_pattern`]), never probed, because entries that
//!   appear only in some modes would be missed; storage and linear solver by
//!   [`LinearSolverKind`]: nalgebra dense LU, faer sparse LU, or
//!   [`BorderedLu`].
//!
//! Every method returns the same [`Solution`] with its typed event list and
//! [`Stats`]; [`euler`], [`ndf`], [`partitioned`], [`modal`], [`adaptive`],
//! [`tsit45_ndf`] and [`ndf_modal`] are the entry points with their settings.
//!
//! # Adding an integrator
//!
//! Write one file under `methods/` with the method's settings and a type
//! that implements [`Stepper`]: `restart` (from a state, at the start and
//! after every event), `step` (one accepted step, with the method's own
//! retries), `y_new`, `locate` (the first root inside the last step: dense
//! output or re-stepping with [`locate_root`], or the method's own
//! interpolation), optionally `accept` (step-size and order selection) and
//! `checks_states`. The entry point is then
//! `integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)`; the
//! executor does everything else. Declare it in `methods/mod.rs`, re-export
//! it here and add one entry to
//! the airgun layer's catalogue (`airgun::integrator`: a variant of
//! `Integrator`, its arm of `Integrator::run`, and its `CATALOGUE` row,
//! which gives it its `--integrator` name on the command line and in the
//! study). The tests in `crates/airgun/tests/integrators.rs` show the
//! checks a new method should pass.

#![warn(missing_docs)]

#[cfg(feature = "cvode")]
mod cvode;
mod diffsol;
mod error;
mod hybrid;
mod linalg;
mod methods;
#[cfg(test)]
mod test_util;

#[cfg(feature = "cvode")]
pub use crate::cvode::{cvode, CvodeSettings, CvodeStepper};
pub use crate::diffsol::{
    adaptive, tsit45_ndf, AdaptiveSettings, BorderedLu, HybridEqn, JacMatrix, LinearSolverKind,
    Method, SwitchingSettings, LOCAL_TOLERANCE_FLOOR, TRBDF2_ANCHOR,
};
pub use error::{SolveError, SolveResult};
pub use hybrid::{
    above_floor, colour_columns, crossing, first_crossing, first_step_bound, integrate,
    integrate_dense, interpolant_root_tol, locate_root, min_step, underflow_message, ChatterGuard,
    Event, HybridSystem, Jump, Limits, LinearChain, LogPositive, NonStiffBlock, Ode, OdeFn,
    Partition, Solution, SolutionOf, Stats, Stepper, StopReason, FIRST_STEP_OF_SPAN,
    LOCATION_RETRY_FACTOR, MAX_RELOCATIONS, MIN_STEP_OF_FIRST, REFUSED_STEP_FACTOR,
};
pub use linalg::bordered_factor::BorderedFactor;
pub use linalg::reduced::ReducedFactor;
pub use methods::euler::{euler, EulerSettings, EulerStepper};
pub use methods::modal::{modal, ModalSettings, ModalStepper};
pub use methods::ndf::{
    ndf, ndf_dense, Formula, NdfSettings, NdfStepper, PROPORTIONALITY_ANCHOR,
    PROPORTIONALITY_CEILING,
};
pub use methods::partitioned::{partitioned, PartitionedSettings, PartitionedStepper};
pub use methods::switching::{
    ndf_modal, Handover, NdfModalSettings, SpectralRadius, SwitchTest, Switching, RADIUS_ITERATIONS,
};
