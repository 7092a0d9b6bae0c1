//! The rules every method follows at the edge of what it can do: a state
//! the system refuses ([`crate::HybridSystem::check`]) is a rejected step,
//! retried smaller by [`REFUSED_STEP_FACTOR`], and no step is smaller than
//! [`min_step`], relative to the current time and to the problem's own time
//! scale (the run's first step), never to the final time.

/// The factor a step shrinks by when the system refuses the state at its
/// end (negative gas mass or energy, ...).
pub const REFUSED_STEP_FACTOR: f64 = 0.5;

/// Smallest step as a fraction of the run's first step (the method's
/// estimate of the problem's time scale at the start).
pub const MIN_STEP_OF_FIRST: f64 = 1e-6;

/// The smallest step a method may take at `t` in a run whose first step was
/// `h_first`: 10 ulps of `t` (below that time does not advance), and never
/// below [`MIN_STEP_OF_FIRST`] of the first step (a step that small makes
/// no progress a user could wait for).
#[inline]
pub fn min_step(t: f64, h_first: f64) -> f64 {
    (10.0 * t.abs() * f64::EPSILON).max(MIN_STEP_OF_FIRST * h_first.abs())
}

/// The message of a step-size underflow: the step, the floor and what set
/// it, and why the last attempt failed.
pub fn underflow_message(h: f64, t: f64, h_first: f64, why: Option<&str>) -> String {
    let floor = min_step(t, h_first);
    let set_by = if MIN_STEP_OF_FIRST * h_first.abs() >= 10.0 * t.abs() * f64::EPSILON {
        format!("{MIN_STEP_OF_FIRST:.0e} of the first step {h_first:.3e} s")
    } else {
        format!("10 ulps of t = {t:.6e} s")
    };
    let why = why.map_or(String::new(), |w| format!(" after: {w}"));
    format!("step size underflow (h = {h:.3e} s, below the floor {floor:.3e} s = {set_by}){why}")
}
