//! The hybrid-system layer: the problem trait, what a system may say about
//! its structure, the solution types, root location and the one event loop
//! ([`integrate`]) that every method runs in.

mod chatter;
mod domain;
mod executor;
mod ode;
mod positive;
mod roots;
mod solution;
mod structure;
mod system;

pub use chatter::ChatterGuard;
pub use domain::{
    above_floor, first_step_bound, min_step, underflow_message, FIRST_STEP_OF_SPAN,
    MIN_STEP_OF_FIRST, REFUSED_STEP_FACTOR,
};
pub use executor::{
    integrate, integrate_dense, Limits, Stepper, LOCATION_RETRY_FACTOR, MAX_RELOCATIONS,
};
pub use ode::{colour_columns, Ode, OdeFn};
pub use positive::LogPositive;
pub use roots::{crossing, first_crossing, interpolant_root_tol, locate_root};
pub use solution::{Event, Solution, SolutionOf, Stats, StopReason};
pub use structure::{LinearChain, NonStiffBlock, Partition};
pub use system::{HybridSystem, Jump};
