#![doc = include_str!("../MODEL.md")]
#![warn(missing_docs)]

mod border;
mod error;
mod events;
mod force_table;
mod gas_ram;
mod layout;
mod ledger;
mod model;
mod momentum;
mod params;
mod port;
mod project;
mod rhs;
mod scalar;
mod spring;

pub use border::{Border, NB_IN, NB_OUT};
pub use error::{describe, Bound, ModelError, Result};
pub use events::{root, Dir, EventKind, Mode, PelletMode, PistonMode, Transition};
pub use force_table::ForceTable;
pub use gas_ram::GasRam;
pub use layout::{Layout, Lumped, Quad, NLUMPED, NQUAD};
pub use ledger::{Ledger, LedgerGroup, LedgerRow};
pub use model::{Model, MIN_CLEARANCE_RATIO};
pub use params::{
    Air, Barrel, Chamber, ChannelApprox, DeadSpace, Gun, Options, Pellet, Piston, SkirtPressure,
    SpringModel, DEFAULT_FLOW_REGULARISATION, MAX_ELEMENTS,
};
pub use port::{PortFlow, PortLaw};
pub use project::TRACE_OF_TOLERANCE;
pub use scalar::{Dual, Scalar};
pub use spring::{Spring, SpringSpec, SpringStress};
