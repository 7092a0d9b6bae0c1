//! The error type of the solver crate.

use thiserror::Error;

/// Everything that can go wrong while integrating.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SolveError {
    /// A solver setting is out of range.
    #[error("{field} = {value} is out of range: must be {allowed}")]
    BadSetting {
        /// Name of the setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        allowed: &'static str,
    },
    /// The system reported a state it cannot represent.
    #[error(
        "the system rejected the state at t = {t:.6e} s after {steps} steps: {what}; {context}"
    )]
    InvalidState {
        /// Time, s.
        t: f64,
        /// Steps taken so far.
        steps: u64,
        /// The system's description.
        what: String,
        /// Phase and state, from [`crate::HybridSystem::describe`].
        context: String,
    },
    /// The system could not handle an event.
    #[error("event handling failed at t = {t:.6e} s: {what}")]
    Event {
        /// Time, s.
        t: f64,
        /// The system's description.
        what: String,
    },
    /// The integrator itself failed (step size underflow, Newton failures, ...).
    #[error("the integrator failed at t = {t:.6e} s after {steps} steps: {what}; {context}")]
    Integrator {
        /// Time, s.
        t: f64,
        /// Steps taken so far.
        steps: u64,
        /// The integrator's message.
        what: String,
        /// Phase and last accepted state, from [`crate::HybridSystem::describe`].
        context: String,
    },
    /// The step budget was exhausted.
    #[error("step limit of {max_steps} steps reached at t = {t:.6e} s")]
    StepLimit {
        /// The limit.
        max_steps: u64,
        /// Time reached, s.
        t: f64,
    },
}

/// `Ok` if `value` is finite and `ok` holds, else a [`SolveError::BadSetting`]
/// naming the field, its value and what is allowed.
pub(crate) fn require(
    field: &'static str,
    value: f64,
    allowed: &'static str,
    ok: bool,
) -> SolveResult<()> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SolveError::BadSetting {
            field,
            value,
            allowed,
        })
    }
}

/// The checks every adaptive method shares: `0 < rtol < 1`, `atol > 0`,
/// `t_end > 0` and, if given, `0 < h0 < t_end`.
pub(crate) fn require_adaptive(
    rtol: f64,
    atol: f64,
    t_end: f64,
    h0: Option<f64>,
) -> SolveResult<()> {
    require("rtol", rtol, "> 0 and < 1", rtol > 0.0 && rtol < 1.0)?;
    require("atol", atol, "> 0", atol > 0.0)?;
    require("t_end", t_end, "> 0 s", t_end > 0.0)?;
    match h0 {
        Some(h0) => require("h0", h0, "> 0 s and < t_end", h0 > 0.0 && h0 < t_end),
        None => Ok(()),
    }
}

/// The message of a caught panic (`catch_unwind`'s payload).
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| payload.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "unknown".into())
}

/// Result alias of this crate.
pub type SolveResult<T> = std::result::Result<T, SolveError>;
