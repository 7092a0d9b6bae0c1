//! The problems, each with the test set's interval, initial value,
//! reference solution (the `solut` of its Fortran source: RADAU or RADAU5
//! at `rtol = atol = h0 = 1.1e-18` in extended precision; BEAM's computed
//! here, see [`beam`]) and tolerance convention.

mod beam;
mod kinetics;
mod pollu;
mod vdpol;

pub use beam::beam;
pub use kinetics::{hires, orego, rober};
pub use pollu::pollu;
pub use vdpol::vdpol;

use crate::Problem;

/// Every problem, in the order of the tables.
pub fn all() -> Vec<Problem> {
    vec![rober(), hires(), orego(), vdpol(), pollu(), beam()]
}

/// The problem called `name` (case-insensitive).
pub fn by_name(name: &str) -> Option<Problem> {
    all()
        .into_iter()
        .find(|p| p.name.eq_ignore_ascii_case(name))
}
