//! Spring-piston airgun internal ballistics on top of the physics
//! ([`airgun_model`]) and the integrators ([`airgun_solve`]): input files and
//! presets with explicit units, `--set` overrides, and shots with their
//! timeline, peaks and energy budget.

#![warn(missing_docs)]

mod advice;
pub mod compare;
mod error;
mod fire;
mod hybrid;
pub mod input;
pub mod integrator;
pub mod keys;
pub mod recoil;
pub mod report;
mod request;
mod setup;
mod shot;
pub mod sweep;
mod tolerance;
mod trace;
pub mod units;

pub use advice::{advice, failure_context};
pub use airgun_model as model;
pub use airgun_solve as solve;
pub use error::{Error, Result};
pub use fire::{fire, flow_regularisation_for, ShotSettings};
pub use hybrid::Hybrid;
pub use integrator::{Formulation, Integrator, DEFAULT_ATOL, DEFAULT_EULER_DT, DEFAULT_RTOL};
pub use request::Request;
pub use setup::{Setup, GUN_PRESETS, GUN_TEMPLATE, PELLET_PRESETS, PELLET_TEMPLATE};
pub use shot::{Budget, EnergyRow, EventRecord, Outcome, Peak, Peaks, Shot, ShotStats};
pub use trace::{table_csv, table_json, trace_csv, trace_json, trace_table, Sample};
