//! [`ChatterGuard`]: the end of a run whose events fire without time
//! passing.

use super::solution::Event;
use crate::error::{SolveError, SolveResult};

/// Ends a run whose events keep firing without time passing (a Zeno
/// sequence, or a state edit that does not clear its root): more than
/// [`ChatterGuard::MAX`] events in a row, each within
/// [`ChatterGuard::SPAN`] of the final time of the one before.
pub struct ChatterGuard {
    /// [`ChatterGuard::SPAN`] of the final time, s.
    pub(crate) span: f64,
    count: usize,
}

impl ChatterGuard {
    /// Consecutive close events allowed.
    pub const MAX: usize = 100;
    /// Consecutive close events after which the next step is limited to
    /// the span ([`crate::Stepper::limit_next_step`]).
    pub const SUSPECT: usize = 10;
    /// Events closer than this fraction of the final time count as close.
    pub const SPAN: f64 = 1e-9;

    /// A guard for a run ending at `t_end`.
    pub fn new(t_end: f64) -> Self {
        Self {
            span: Self::SPAN * t_end.abs(),
            count: 0,
        }
    }

    /// Whether the last [`ChatterGuard::SUSPECT`] events or more came in
    /// close succession.
    pub fn suspect(&self) -> bool {
        self.count >= Self::SUSPECT
    }

    /// Record an event of root `which` at `t_event`, the step having started
    /// at `t_prev`; an error once the events chatter, naming the last of
    /// `events` (the run's events so far).
    pub fn record<E: std::fmt::Debug>(
        &mut self,
        t_prev: f64,
        t_event: f64,
        which: usize,
        events: &[Event<E>],
    ) -> SolveResult<()> {
        if t_event - t_prev > self.span {
            self.count = 0;
            return Ok(());
        }
        self.count += 1;
        if self.count < Self::MAX {
            return Ok(());
        }
        let last: Vec<String> = events
            .iter()
            .rev()
            .take(6)
            .rev()
            .map(|e| format!("{:?} at {:.9e} s", e.kind, e.t))
            .collect();
        Err(SolveError::Event {
            t: t_event,
            what: format!(
                "{} events in a row, each within {:.1e} s of the last (root {which}): \
                 the events chatter; the last events: {}",
                Self::MAX,
                self.span,
                last.join(", ")
            ),
        })
    }
}
