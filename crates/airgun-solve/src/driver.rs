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

/// Ends a run whose events keep firing without time passing (a Zeno
/// sequence, or a state edit that does not clear its root): more than
/// [`ChatterGuard::MAX`] events in a row, each within
/// [`ChatterGuard::SPAN`] of the final time of the one before.
pub(crate) struct ChatterGuard {
    span: f64,
    count: usize,
}

impl ChatterGuard {
    /// Consecutive close events allowed.
    pub const MAX: usize = 100;
    /// Events closer than this fraction of the final time count as close.
    pub const SPAN: f64 = 1e-9;

    /// A guard for a run ending at `t_end`.
    pub fn new(t_end: f64) -> Self {
        Self {
            span: Self::SPAN * t_end.abs(),
            count: 0,
        }
    }

    /// Record an event of root `which` at `t_event`, the step having started
    /// at `t_prev`; an error once the events chatter.
    pub fn record(&mut self, t_prev: f64, t_event: f64, which: usize) -> SolveResult<()> {
        if t_event - t_prev > self.span {
            self.count = 0;
            return Ok(());
        }
        self.count += 1;
        if self.count < Self::MAX {
            return Ok(());
        }
        Err(SolveError::Event {
            t: t_event,
            what: format!(
                "{} events in a row, each within {:.1e} s of the last (root {which}): \
                 the events chatter",
                Self::MAX,
                self.span
            ),
        })
    }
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

/// The first root crossing from positive to non-positive on `(lo, hi]`, by
/// Illinois iteration (regula falsi with the stale end's value halved) on
/// the root functions `eval(s, g)` of the parameter `s` (a time or a step
/// fraction), until the bracket is at most `tol` wide or after
/// `max_iter` evaluations. `g_lo` and `g_hi` are the root functions at the
/// ends. If another root is found to cross first, the search follows it
/// (the bracket's left end is kept: every root was still positive there).
/// Returns the root and the parameter on its far side (where it is <= 0).
pub(crate) fn locate_root<E>(
    g_lo: &[f64],
    g_hi: &[f64],
    (lo, hi): (f64, f64),
    tol: f64,
    max_iter: usize,
    mut eval: impl FnMut(f64, &mut [f64]) -> Result<(), E>,
) -> Result<(usize, f64), E> {
    let nr = g_lo.len();
    let first = |ga: &[f64], gb: &[f64]| {
        (0..nr)
            .filter(|&i| ga[i] > 0.0 && gb[i] <= 0.0)
            .min_by(|&a, &b| {
                let fa = ga[a] / (ga[a] - gb[a]);
                let fb = ga[b] / (ga[b] - gb[b]);
                fa.total_cmp(&fb)
            })
    };
    let mut which = first(g_lo, g_hi).expect("a crossing exists");
    let (mut lo, mut hi) = (lo, hi);
    let mut ga = g_lo.to_vec();
    let (mut f_lo, mut f_hi) = (g_lo[which], g_hi[which]);
    let mut g = vec![0.0; nr];
    let mut side = 0i8;
    for _ in 0..max_iter {
        if hi - lo <= tol {
            break;
        }
        let mut s = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        eval(s, &mut g)?;
        if let Some(j) = first(&ga, &g).filter(|&j| j != which) {
            // Another root crosses before this one: bracket it on [lo, s].
            which = j;
            (hi, f_hi, f_lo) = (s, g[j], ga[j]);
            side = 0;
            continue;
        }
        if g[which] <= 0.0 {
            (hi, f_hi) = (s, g[which]);
            if side == -1 {
                f_lo *= 0.5;
            }
            side = -1;
        } else {
            (lo, f_lo) = (s, g[which]);
            ga.copy_from_slice(&g);
            if side == 1 {
                f_hi *= 0.5;
            }
            side = 1;
        }
    }
    Ok((which, hi))
}
