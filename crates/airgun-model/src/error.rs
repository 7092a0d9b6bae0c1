//! The error type of the model crate.

use thiserror::Error;

/// Everything that can go wrong when building or evaluating the model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    /// A parameter lies outside the range the model accepts.
    #[error("{field} = {value} is out of range: must be {}", describe(*lo, *hi, 1.0))]
    OutOfRange {
        /// Dotted name of the field, e.g. `chamber.port_diameter`.
        field: String,
        /// The offending value in SI units.
        value: f64,
        /// Lower bound (SI units).
        lo: Bound,
        /// Upper bound (SI units).
        hi: Bound,
    },
    /// Parameters that are individually valid but inconsistent with each other.
    #[error("inconsistent parameters: {0}")]
    Inconsistent(String),
    /// The chamber keeps (almost) no gas volume at the end of the stroke
    /// (`MODEL.md`, reference choice 14).
    #[error(
        "the chamber keeps {volume:e} m^3 of gas volume at the end of the stroke \
         (seal cavity plus transfer channel), below {ratio:e} of its swept volume {swept:e} m^3: \
         as the volume goes to zero the gas state is undefined; set \
         chamber.seal_cavity_depth >= {min_depth:e} m"
    )]
    NoClearance {
        /// Gas volume left at the end of the stroke, m^3.
        volume: f64,
        /// Swept volume `A_p L`, m^3.
        swept: f64,
        /// The smallest accepted ratio of the two.
        ratio: f64,
        /// The smallest seal-cavity depth that gives it, m.
        min_depth: f64,
    },
    /// A state that the physics cannot represent (negative gas mass, NaN, ...).
    #[error("invalid state at t = {t:.6e} s: {what}")]
    InvalidState {
        /// Simulation time in seconds.
        t: f64,
        /// What is wrong with the state.
        what: String,
    },
}

/// Describe an accepted range, with bounds divided by `scale` (to show them
/// in input units).
pub fn describe(lo: Bound, hi: Bound, scale: f64) -> String {
    let f = |b: Bound| match b {
        Bound::Incl(v) => Some(format!(">= {}", v / scale)),
        Bound::Excl(v) => Some(format!("> {}", v / scale)),
        Bound::None => None,
    };
    let hi_s = f(hi).map(|s| s.replacen('>', "<", 1));
    match (f(lo), hi_s) {
        (Some(a), Some(b)) => format!("{a} and {b}"),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => "finite".into(),
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, ModelError>;

/// Check `lo <= v <= hi` (either bound may be open) and report the field on failure.
pub(crate) fn check(field: &str, v: f64, lo: Bound, hi: Bound) -> Result<()> {
    let ok_lo = match lo {
        Bound::Incl(b) => v >= b,
        Bound::Excl(b) => v > b,
        Bound::None => true,
    };
    let ok_hi = match hi {
        Bound::Incl(b) => v <= b,
        Bound::Excl(b) => v < b,
        Bound::None => true,
    };
    if v.is_finite() && ok_lo && ok_hi {
        return Ok(());
    }
    Err(ModelError::OutOfRange {
        field: field.into(),
        value: v,
        lo,
        hi,
    })
}

/// A bound of an accepted range (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Inclusive.
    Incl(f64),
    /// Exclusive.
    Excl(f64),
    /// Unbounded.
    None,
}

/// Shorthand: strictly positive.
pub(crate) fn positive(field: &str, v: f64) -> Result<()> {
    check(field, v, Bound::Excl(0.0), Bound::None)
}

/// Shorthand: non-negative.
pub(crate) fn non_negative(field: &str, v: f64) -> Result<()> {
    check(field, v, Bound::Incl(0.0), Bound::None)
}
