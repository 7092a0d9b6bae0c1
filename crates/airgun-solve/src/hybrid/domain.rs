//! The rules every method follows at the edge of what it can do: a state
//! the system refuses ([`crate::HybridSystem::check`]) is a rejected step,
//! retried smaller by [`REFUSED_STEP_FACTOR`], and no step is smaller than
//! [`min_step`], relative to the current time and to the problem's own time
//! scale (the run's first step), never to the final time.

/// The factor a step shrinks by when the system refuses the state at its
/// end (negative gas mass or energy, ...).
pub const REFUSED_STEP_FACTOR: f64 = 0.5;

/// The largest first step, as a fraction of the span `t_end - t0`, when a
/// method's settings give none (`h0: None`): 1e-7 s for the 0.05 s shot.
/// The methods' starting-step estimates usually choose less.
pub const FIRST_STEP_OF_SPAN: f64 = 2e-6;

/// The first step's bound: `h0` if given, else [`FIRST_STEP_OF_SPAN`] of the
/// span from `t0` to `t_end`.
#[inline]
pub fn first_step_bound(h0: Option<f64>, t0: f64, t_end: f64) -> f64 {
    h0.unwrap_or(FIRST_STEP_OF_SPAN * (t_end - t0))
}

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

/// A retry from `t` with the step `h` (after `why` failed): `Err` with the
/// underflow message when `h` is below [`min_step`].
pub fn above_floor(h: f64, t: f64, h_first: f64, why: &str) -> Result<(), String> {
    if h < min_step(t, h_first) {
        Err(underflow_message(h, t, h_first, Some(why)))
    } else {
        Ok(())
    }
}
