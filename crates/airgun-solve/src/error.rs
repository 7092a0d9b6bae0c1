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
    /// A fixed-step method's step left the system's domain: it cannot
    /// shrink its step, so it stops and names the step that would have
    /// stayed in ([`SolveError::step_that_fits`]).
    #[error(
        "the integrator failed at t = {t:.6e} s after {steps} steps: explicit Euler's fixed step \
         dt = {dt:.3e} s leaves the domain ({what}); {}; {context}",
        fits_advice(*.fits)
    )]
    FixedStepLeftDomain {
        /// Time at the start of the step, s.
        t: f64,
        /// Steps taken so far.
        steps: u64,
        /// The fixed step, s.
        dt: f64,
        /// The largest step found by halving `dt` whose end state the
        /// system accepts, s (`None`: none down to 1e-18 of `dt`).
        fits: Option<f64>,
        /// The system's description of the refused state.
        what: String,
        /// Phase and state at the start of the step.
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

impl SolveError {
    /// For [`SolveError::FixedStepLeftDomain`]: the step that stays in the
    /// domain where the fixed one left it, s.
    pub fn step_that_fits(&self) -> Option<f64> {
        match self {
            Self::FixedStepLeftDomain { fits, .. } => *fits,
            _ => None,
        }
    }
}

/// The advice of [`SolveError::FixedStepLeftDomain`].
fn fits_advice(fits: Option<f64>) -> String {
    fits.map_or(
        "no step down to 1e-18 of it stays in the domain".to_string(),
        |h| {
            format!(
                "a step of {h:.3e} s stays in it here (try --dt {h:.0e} or smaller, or an adaptive integrator)"
            )
        },
    )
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

thread_local! {
    /// Whether a panic on this thread is being caught by [`catch_quietly`].
    static CATCHING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// `catch_unwind` without the panic hook's report: a panic inside `f` (on
/// this thread) becomes `Err(message)` and prints nothing, where the default
/// hook would print "thread panicked at ..." (and, with `RUST_BACKTRACE`,
/// a backtrace) to stderr for a panic that is caught, retried from and
/// reported as an error. The hook of every other panic is the one installed
/// before: the first call wraps it once, and the wrapper passes everything
/// through unless this thread is inside `catch_quietly`.
pub(crate) fn catch_quietly<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    static WRAP: std::sync::Once = std::sync::Once::new();
    WRAP.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !CATCHING.with(|c| c.get()) {
                previous(info);
            }
        }));
    });
    let outer = CATCHING.with(|c| c.replace(true));
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    CATCHING.with(|c| c.set(outer));
    r.map_err(|payload| panic_message(payload.as_ref()))
}

/// Result alias of this crate.
pub type SolveResult<T> = std::result::Result<T, SolveError>;

#[cfg(test)]
mod tests {
    use super::catch_quietly;

    #[test]
    fn a_quietly_caught_panic_is_its_message_and_the_next_call_runs_normally() {
        let caught = catch_quietly(|| -> u8 { panic!("interpolation outside the step") });
        assert_eq!(caught, Err("interpolation outside the step".to_string()));
        assert_eq!(catch_quietly(|| 7), Ok(7));
        // Nested: the inner catch leaves the outer one catching.
        let nested = catch_quietly(|| {
            let inner = catch_quietly(|| -> u8 { panic!("inner") });
            assert_eq!(inner, Err("inner".to_string()));
            panic!("outer")
        });
        assert_eq!(nested, Err::<(), _>("outer".to_string()));
    }
}
