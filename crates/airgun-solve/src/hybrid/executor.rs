//! The one hybrid event loop every method runs in.
//!
//! A method is a [`Stepper`]: it restarts from a state, takes one accepted
//! step, locates a root inside its last step and accepts a step without
//! event. [`integrate`] owns everything else, once for all methods: the time
//! and step limits, the root test after every step ([`crossing`]), applying
//! events through [`HybridSystem::on_root`], the guard against events that
//! fire without time passing ([`ChatterGuard`]), the state check
//! ([`HybridSystem::check`]), the observer and the [`Solution`](crate::hybrid::Solution).

use super::chatter::ChatterGuard;
use super::roots::crossing;
use super::solution::{Event, SolutionOf, Stats, StopReason};
use super::system::HybridSystem;
use crate::error::{require, SolveError, SolveResult};
use std::cmp::Ordering;
use std::time::Instant;

/// Retries of one step whose state at a located root the system refuses,
/// or inside which the root could not be located (a trial step failed),
/// each from the step's start (see [`LOCATION_RETRY_FACTOR`]), before the
/// run fails.
pub const MAX_RELOCATIONS: usize = 8;

/// A step whose located root state was refused is retaken no longer than
/// this fraction of the time from its start to the root (one whose root
/// could not be located, of its length).
pub const LOCATION_RETRY_FACTOR: f64 = 0.5;

/// Where and how long an integration may run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Final time, s (the run ends there if no terminal event fired).
    pub t_end: f64,
    /// Upper bound on accepted steps; reaching it is an error
    /// ([`SolveError::StepLimit`]).
    pub max_steps: u64,
}

impl Limits {
    /// Check the limits for a run starting at `t0`.
    pub fn validate(&self, t0: f64) -> SolveResult<()> {
        require("t_end", self.t_end, "> the initial time", self.t_end > t0)
    }
}

/// One integration method, as [`integrate`] drives it.
///
/// The executor calls [`Stepper::restart`] at the start and after every
/// event, then repeatedly [`Stepper::step`]; after each step it evaluates the
/// root functions at [`Stepper::y_new`] and, on a crossing, asks
/// [`Stepper::locate`] for the first root, else calls [`Stepper::accept`].
pub trait Stepper<S: HybridSystem> {
    /// Prepare to step from the accepted state `(t, y)` in `mode`: at the
    /// start of the run and after every event (the state may have been
    /// edited and the mode changed; multistep history is void).
    fn restart(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        t_end: f64,
    ) -> SolveResult<()>;

    /// Take one step from the accepted state `(t, y)`, no further than
    /// `t_end`, retrying internally as the method's error control demands.
    /// Returns the new time; the new state is [`Stepper::y_new`].
    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64>;

    /// The state at the end of the last step.
    fn y_new(&self) -> &[f64];

    /// Move the state at the end of the last step into `y` (the step is
    /// accepted). Default: a copy of [`Stepper::y_new`]; a stepper that keeps
    /// it in a vector of its own may swap the two.
    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        y.copy_from_slice(self.y_new());
    }

    /// The last step, from `(t, y)` to `t_new`, has a root crossing (`g_a`
    /// at its start, `g_b` at its end, see [`crossing`]): the first root to
    /// cross, and the time on its far side (where it is <= 0), with the
    /// state there in `out`. [`crate::locate_root`] does the search given a
    /// way to evaluate the state inside the step (dense output or
    /// re-stepping).
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        t_new: f64,
        g_a: &[f64],
        g_b: &[f64],
        out: &mut [f64],
    ) -> SolveResult<(usize, f64)>;

    /// The step ending at `(t, y)` has been accepted without event (the
    /// place for step-size and order selection, or for the derivative the
    /// next step starts from). Default: nothing.
    fn accept(&mut self, _sys: &S, _mode: &S::Mode, _t: f64, _y: &[f64]) {}

    /// Events have been firing in close succession ([`ChatterGuard`]): take
    /// the step after the coming [`Stepper::restart`] no longer than `h` s,
    /// so that an edit a long implicit step undoes at once (a piston
    /// released from the wall whose end-of-step force drives it back into
    /// it) is resolved. Default: nothing (fixed-step methods).
    fn limit_next_step(&mut self, _h: f64) {}

    /// For methods that find roots themselves (diffsol): replaces the
    /// executor's root evaluation, its test [`crossing`] and
    /// [`Stepper::locate`] for the last step, from `(t, y)`. `None` (the
    /// default): the executor tests. `Some(found)`: the first root and its
    /// time, with the state there in `out`, or no event.
    fn own_root(
        &mut self,
        _sys: &S,
        _mode: &S::Mode,
        _t: f64,
        _y: &[f64],
        _out: &mut [f64],
    ) -> Option<SolveResult<Option<(usize, f64)>>> {
        None
    }

    /// The system refused the state at the end of the last step, from
    /// `(t, y)` to `t_new` (`what`: its reason), and the method could not
    /// retry it smaller (it does not check its own states): the error.
    /// Default: [`SolveError::InvalidState`] with the refused state's
    /// description.
    fn refused(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        (t, y): (f64, &[f64]),
        t_new: f64,
        what: String,
    ) -> SolveError {
        let _ = (t, y);
        SolveError::InvalidState {
            t: t_new,
            steps: self.stats().steps,
            context: sys.describe(mode, t_new, self.y_new()),
            what,
        }
    }

    /// Whether [`Stepper::step`] returns only states the system accepts
    /// ([`HybridSystem::check`], a refused state being a rejected step);
    /// otherwise the executor checks every accepted state. Default false.
    fn checks_states(&self) -> bool {
        false
    }

    /// Work counters so far (the executor adds its own root evaluations and
    /// the wall time).
    fn stats(&self) -> &Stats;

    /// The method's dense output: the state at `t` inside the last step
    /// (between its start and [`Stepper::y_new`], or the located root),
    /// called before [`Stepper::accept`]. `false` (the default): the method
    /// has none, and [`integrate_dense`] interpolates linearly.
    fn interpolate(&self, _t: f64, _out: &mut [f64]) -> bool {
        false
    }
}

/// The states at requested output times, filled in step by step.
struct Outputs<'t> {
    times: &'t [f64],
    states: Vec<Vec<f64>>,
}

impl Outputs<'_> {
    /// Record every requested time up to `t_b` inside the step from `(t_a,
    /// y_a)` to `(t_b, y_b)`: the method's dense output, else linear
    /// interpolation; `y_b` itself at `t_b`.
    fn sample<S: HybridSystem, St: Stepper<S>>(
        &mut self,
        stepper: &St,
        (t_a, y_a): (f64, &[f64]),
        (t_b, y_b): (f64, &[f64]),
    ) {
        while let Some(&t) = self.times.get(self.states.len()) {
            if t > t_b {
                break;
            }
            let mut y = y_b.to_vec();
            if t < t_b && !stepper.interpolate(t, &mut y) {
                let w = (t - t_a) / (t_b - t_a);
                for ((o, a), b) in y.iter_mut().zip(y_a).zip(y_b) {
                    *o = a + w * (b - a);
                }
            }
            self.states.push(y);
        }
    }
}

/// Run `stepper` on `sys` from `(t0, y0, mode0)` within `limits`. `observe`
/// is called with every accepted state (after events are applied).
pub fn integrate<S: HybridSystem, St: Stepper<S>>(
    sys: &S,
    stepper: &mut St,
    init: (f64, &[f64], S::Mode),
    limits: &Limits,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    integrate_dense(sys, stepper, init, limits, &[], observe).map(|(sol, _)| sol)
}

/// [`integrate`], and the states at the output `times` (sorted, within
/// `[t0, t_end]`) from the method's dense output ([`Stepper::interpolate`];
/// linear interpolation inside the step for methods without one). At an
/// event time the state before the event is given. A run that ends at a
/// terminal event returns the states of the times up to it only.
pub fn integrate_dense<S: HybridSystem, St: Stepper<S>>(
    sys: &S,
    stepper: &mut St,
    (t0, y0, mode0): (f64, &[f64], S::Mode),
    limits: &Limits,
    times: &[f64],
    mut observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<(SolutionOf<S>, Vec<Vec<f64>>)> {
    limits.validate(t0)?;
    let unsorted = times
        .windows(2)
        .find(|w| {
            !matches!(
                w[0].partial_cmp(&w[1]),
                Some(Ordering::Less | Ordering::Equal)
            )
        })
        .map(|w| w[1]);
    let outside = times
        .iter()
        .copied()
        .find(|&t| !(t0..=limits.t_end).contains(&t));
    if let Some(bad) = unsorted.or(outside) {
        return Err(SolveError::BadSetting {
            field: "output times",
            value: bad,
            allowed: "sorted, within [t0, t_end]",
        });
    }
    let mut outputs = Outputs {
        times,
        states: Vec::with_capacity(times.len()),
    };
    let start = Instant::now();
    let t_end = limits.t_end;
    let nr = sys.num_roots();
    let (mut t, mut y, mut mode) = (t0, y0.to_vec(), mode0);
    let mut g_a = vec![0.0; nr];
    let mut g_b = vec![0.0; nr];
    let mut y_root = vec![0.0; y0.len()];
    let mut events = Vec::new();
    let mut chatter = ChatterGuard::new(t_end);
    let mut root_evals = 0;
    // Retries of the current step because its located root state was refused.
    let mut relocations = 0;
    stepper.restart(sys, &mode, t, &y, t_end)?;
    sys.roots(&mode, t, &y, &mut g_a);
    root_evals += 1;
    outputs.sample(stepper, (t, &y), (t, &y));
    observe(t, &y, &mode);
    let stop = loop {
        if t >= t_end * (1.0 - 1e-15) {
            break StopReason::TimeLimit;
        }
        let steps = stepper.stats().steps;
        if steps >= limits.max_steps {
            return Err(SolveError::StepLimit {
                max_steps: limits.max_steps,
                t,
            });
        }
        let t_new = stepper.step(sys, &mode, t, &y, t_end)?;
        let own = stepper.own_root(sys, &mode, t, &y, &mut y_root);
        let executor_tested = own.is_none();
        let root = match own {
            Some(found) => found?,
            None => {
                sys.roots(&mode, t_new, stepper.y_new(), &mut g_b);
                root_evals += 1;
                if crossing(&g_a, &g_b) {
                    match stepper.locate(sys, &mode, t, &y, t_new, &g_a, &g_b, &mut y_root) {
                        Ok(found) => Some(found),
                        // A trial step inside the step failed (Newton, in a
                        // method that locates by re-stepping): the step is
                        // void, retaken from its start at most half as long.
                        Err(_) if relocations < MAX_RELOCATIONS => {
                            relocations += 1;
                            stepper.limit_next_step(LOCATION_RETRY_FACTOR * (t_new - t));
                            stepper.restart(sys, &mode, t, &y, t_end)?;
                            continue;
                        }
                        Err(e) => return Err(e),
                    }
                } else {
                    None
                }
            }
        };
        let Some((which, t_root)) = root else {
            if !stepper.checks_states() {
                if let Err(what) = sys.check(&mode, t_new, stepper.y_new()) {
                    return Err(stepper.refused(sys, &mode, (t, &y), t_new, what));
                }
            }
            outputs.sample(stepper, (t, &y), (t_new, stepper.y_new()));
            t = t_new;
            relocations = 0;
            stepper.take_y_new(&mut y);
            if executor_tested {
                std::mem::swap(&mut g_a, &mut g_b);
            }
            stepper.accept(sys, &mode, t, &y);
            observe(t, &y, &mode);
            continue;
        };
        if let Err(what) = sys.check(&mode, t_root, &y_root) {
            // The state at the root, inside the step, is outside the domain
            // (interpolated, it can be even where the step's end is not):
            // the step is void, retaken from its start at most half as long.
            if relocations < MAX_RELOCATIONS {
                relocations += 1;
                stepper.limit_next_step(LOCATION_RETRY_FACTOR * (t_root - t));
                stepper.restart(sys, &mode, t, &y, t_end)?;
                continue;
            }
            return Err(SolveError::InvalidState {
                t: t_root,
                steps: stepper.stats().steps,
                context: sys.describe(&mode, t_root, &y_root),
                what: format!(
                    "{what} (the state where root {which} was located, after {MAX_RELOCATIONS} \
                     retries of the step from t = {t:.6e} s, each at most half as long)"
                ),
            });
        }
        relocations = 0;
        outputs.sample(stepper, (t, &y), (t_root, &y_root));
        std::mem::swap(&mut y, &mut y_root);
        chatter.record(t, t_root, which, &events)?;
        t = t_root;
        if let Some(kind) = apply_event(sys, &mut mode, which, t, &mut y, &mut events)? {
            observe(t, &y, &mode);
            break StopReason::Terminal(kind);
        }
        check_state(sys, &mode, t, &y, stepper.stats().steps)?;
        if chatter.suspect() {
            stepper.limit_next_step(chatter.span);
        }
        stepper.restart(sys, &mode, t, &y, t_end)?;
        sys.roots(&mode, t, &y, &mut g_a);
        root_evals += 1;
        observe(t, &y, &mode);
    };
    let mut stats = stepper.stats().clone();
    stats.root_evals += root_evals;
    stats.wall_time_s = start.elapsed().as_secs_f64();
    let sol = SolutionOf::<S> {
        t,
        y,
        mode,
        events,
        stop,
        stats,
    };
    Ok((sol, outputs.states))
}

/// Apply root `which` at `t`: the system edits `y` and returns the new mode,
/// the event is recorded and `mode` switched. Returns the event if it is
/// terminal (the integration stops there), `None` otherwise.
fn apply_event<S: HybridSystem>(
    sys: &S,
    mode: &mut S::Mode,
    which: usize,
    t: f64,
    y: &mut [f64],
    events: &mut Vec<Event<S::Event>>,
) -> SolveResult<Option<S::Event>> {
    let jump = sys
        .on_root(mode, which, t, y)
        .map_err(|what| SolveError::Event { t, what })?;
    events.push(Event {
        kind: jump.event,
        root: which,
        t,
    });
    *mode = jump.mode;
    Ok(jump.terminal.then_some(jump.event))
}

/// Reject a state the system cannot represent, with its description.
fn check_state<S: HybridSystem>(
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
