//! The pieces of the hybrid event logic shared by every integrator: applying
//! an event and checking an accepted state.

use crate::error::{SolveError, SolveResult};
use crate::system::{Event, HybridSystem};

/// Apply root `which` at `t`: the system edits `y` and returns the new mode,
/// the event is recorded and `mode` switched. Returns the label of a
/// terminal event (the integration stops there), `None` otherwise.
pub(crate) fn apply_event<S: HybridSystem>(
    sys: &S,
    mode: &mut S::Mode,
    which: usize,
    t: f64,
    y: &mut [f64],
    events: &mut Vec<Event>,
) -> SolveResult<Option<&'static str>> {
    let jump = sys
        .on_root(mode, which, t, y)
        .map_err(|what| SolveError::Event { t, what })?;
    events.push(Event {
        label: jump.label,
        root: which,
        t,
    });
    *mode = jump.mode;
    Ok(jump.terminal.then_some(jump.label))
}

/// Reject a state the system cannot represent, with its description.
pub(crate) fn check_state<S: HybridSystem>(
    sys: &S,
    mode: &S::Mode,
    t: f64,
    y: &[f64],
    steps: u64,
) -> SolveResult<()> {
    sys.check(mode, t, y)
        .map_err(|what| SolveError::InvalidState {
            t,
            steps,
            what,
            context: sys.describe(mode, t, y),
        })
}
