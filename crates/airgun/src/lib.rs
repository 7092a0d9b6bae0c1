//! Spring-piston airgun internal ballistics on top of the physics
//! ([`airgun_model`]) and the integrators ([`airgun_solve`]): input files and
//! presets with explicit units, `--set` overrides, and shots with their
//! timeline, peaks and energy budget.

#![warn(missing_docs)]

mod error;
pub mod input;
mod setup;
mod shot;
pub mod sweep;
pub mod units;

pub use airgun_model as model;
pub use airgun_solve as solve;
pub use error::{Error, Result};
pub use setup::{Setup, GUN_PRESETS, GUN_TEMPLATE, PELLET_PRESETS, PELLET_TEMPLATE};
pub use shot::{
    fire, trace_csv, trace_table, Budget, EnergyRow, EventRecord, Hybrid, Integrator, Outcome,
    Peak, Peaks, Sample, Shot, ShotSettings, ShotStats, DEFAULT_ATOL, DEFAULT_EULER_DT,
    DEFAULT_RTOL,
};
