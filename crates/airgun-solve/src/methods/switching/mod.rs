//! Automatic switching between a non-stiff (explicit) and a stiff
//! (implicit) method inside one run, as LSODA does between Adams and BDF.
//!
//! An explicit method on a stiff stretch takes the steps its stability
//! allows, not those its accuracy needs: `h |lambda| <= b`, `lambda` the
//! eigenvalue of `df/dy` of largest modulus, `b` the extent of the method's
//! stability region (for Tsitouras 5(4) on the negative real axis about
//! 3.5: its controller holds `h lambda` at 3.51 on `y' = -1e5 (y - cos t)`,
//! a test of `diffsol/switching.rs`). [`Switching`] watches that product: every
//! [`SwitchTest::check_every`] accepted steps it estimates `|lambda|` by
//! power iteration on the analytic Jacobian ([`SpectralRadius`]) and
//! multiplies it by the mean step of those steps (the explicit step held by
//! stability keeps this product nearly constant while `|lambda|` changes),
//! and takes the larger of that product at this check and the last. Where `h |lambda|` has been
//! at least [`SwitchTest::to_stiff`] at [`SwitchTest::confirmations`] checks
//! in a row, the step is held by stability and the run goes on with the
//! stiff method from the current state; where the stiff method's own mean
//! step gives `h |lambda|` at most [`SwitchTest::to_non_stiff`] as many times,
//! the explicit method would be stable at that step, and the run goes back.
//! Each method keeps its own error control; a switch restarts the method
//! switched to from the accepted state (at order one, for a multistep
//! method), as an event does. Events do not switch: after one the method in
//! use goes on.
//!
//! As a fallback ([`Handover::AfterBudget`]) the same test runs only once
//! the explicit method has used a budget of steps, and moves the run to the
//! stiff method for good: a run that fits in the budget is the explicit
//! method's alone, step for step, and one that does not, on a stiff
//! problem, is finished rather than failed (`airgun`'s plain `tsit45`).
//!
//! [`Switching::on_frequency`] replaces the estimate by a frequency known
//! for the run, and [`SwitchTest::trial`] makes the stiff method a trial
//! judged on its own mean step: [`ndf_modal`], where the native NDF's step
//! near a linear chain's fastest period does not tell whether the modal
//! scheme's longer, dearer steps pay, and only a trial does.

mod chain;
mod radius;

pub use self::chain::{ndf_modal, NdfModalSettings};
pub use self::radius::{SpectralRadius, RADIUS_ITERATIONS};

use crate::error::{require, SolveError, SolveResult};
use crate::hybrid::{HybridSystem, Stats, Stepper};

/// When [`Switching`] changes method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchTest {
    /// Accepted steps between two estimates of `|lambda|` (each costs one
    /// Jacobian evaluation and [`RADIUS_ITERATIONS`] sparse products).
    /// Default 25.
    pub check_every: u64,
    /// `h |lambda|` at or above which the explicit method's step counts as
    /// held by its stability. Default 0.6, below every hold measured, since
    /// where Tsitouras 5(4)'s controller holds `h |lambda|` depends on the
    /// direction of `lambda`: 3.5 on a stiff linear problem with a real
    /// eigenvalue (a test of `diffsol/switching.rs`), 1.7 to 1.9 on the
    /// airgun benchmark at rtol 1e-7 (the breech gas behind the port, for
    /// the whole compression), 0.8 to 1.1 on the undamped modes of the test
    /// set's BEAM (where it then loses its accuracy: 0.03 digits at rtol
    /// 1e-4 and 5.9 at 1e-10, in 35,000 steps at every tolerance).
    pub to_stiff: f64,
    /// `h |lambda|` at or below which the stiff method's step is one the
    /// explicit method could take stably. Default 0.3 (half of
    /// [`SwitchTest::to_stiff`]; the gap keeps the run from changing method
    /// at every check).
    pub to_non_stiff: f64,
    /// Checks in a row that must agree before a switch. Default 2.
    pub confirmations: u32,
    /// The stiff method runs as a trial (where only its own steps tell
    /// whether it pays, [`crate::ndf_modal`]): the switch back is decided
    /// at one check, on its mean step since the switch (events included)
    /// instead of the last windows', and each switch back multiplies the
    /// checks in a row that the next switch to the stiff method needs by
    /// four. Measured under [`crate::ndf_modal`] on campaign guns 0-39 at
    /// rtol 1e-5 and 1e-7 (80 shots, wall time summed): 206 ms at 40
    /// elements (the NDF alone 178, the modal scheme 1384) and 4.30 s at 400
    /// (NDF 8.63, modal 3.83); deciding the trial at two checks, 222 ms and
    /// 4.68 s; multiplying by 16, 197 ms and 4.70 s. Default false.
    pub trial: bool,
    /// Whether the test runs from the start, both ways, or only as a
    /// fallback once the explicit method has used a budget of steps.
    /// Default [`Handover::Both`].
    pub handover: Handover,
}

/// When [`Switching`] tests for a change of method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handover {
    /// From the start of the run, both ways (LSODA).
    Both,
    /// Not before the non-stiff method has taken this many accepted steps:
    /// until then the run is the non-stiff method's alone, step for step
    /// (no test, no Jacobian). From then on the test runs as usual, but
    /// only to the stiff method, which keeps the run to its end. If the
    /// test has not called for the stiff method within
    /// `check_every * (confirmations + 1)` further steps, the run ends
    /// with [`SolveError::StepLimit`] at this budget: the explicit method
    /// was not held by its stability, and an implicit one would need as
    /// many steps.
    AfterBudget(u64),
}

impl Default for SwitchTest {
    fn default() -> Self {
        Self {
            check_every: 25,
            to_stiff: 0.6,
            to_non_stiff: 0.3,
            confirmations: 2,
            trial: false,
            handover: Handover::Both,
        }
    }
}

impl SwitchTest {
    /// Check the test's settings, [`SwitchTest::to_non_stiff`] below
    /// [`SwitchTest::to_stiff`] (both methods' steps on one scale).
    pub fn validate(&self) -> SolveResult<()> {
        self.validate_each()?;
        require(
            "to_non_stiff",
            self.to_non_stiff,
            "in [0, to_stiff)",
            self.to_non_stiff < self.to_stiff,
        )
    }

    /// Check each setting on its own.
    pub(crate) fn validate_each(&self) -> SolveResult<()> {
        require(
            "check_every",
            self.check_every as f64,
            ">= 1",
            self.check_every >= 1,
        )?;
        require(
            "to_stiff",
            self.to_stiff,
            "finite and > 0",
            self.to_stiff.is_finite() && self.to_stiff > 0.0,
        )?;
        require(
            "to_non_stiff",
            self.to_non_stiff,
            "finite and >= 0",
            self.to_non_stiff.is_finite() && self.to_non_stiff >= 0.0,
        )?;
        require(
            "confirmations",
            self.confirmations as f64,
            ">= 1",
            self.confirmations >= 1,
        )?;
        match self.handover {
            Handover::Both => Ok(()),
            Handover::AfterBudget(b) => require("handover budget", b as f64, ">= 1", b >= 1),
        }
    }

    /// The non-stiff steps after which, under [`Handover::AfterBudget`], a
    /// run the test has not handed to the stiff method ends.
    fn budget_end(&self) -> Option<(u64, u64)> {
        match self.handover {
            Handover::Both => None,
            Handover::AfterBudget(b) => Some((
                b,
                b + self.check_every * (u64::from(self.confirmations) + 1),
            )),
        }
    }
}

/// Which method runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Active {
    NonStiff,
    Stiff,
}

/// The `|lambda|` the test multiplies the mean step by.
#[derive(Clone, Debug)]
enum Stiffness {
    /// Estimated at every check by power iteration on the Jacobian.
    Radius(SpectralRadius),
    /// Known and fixed for the run, 1/s (the highest frequency of a
    /// [`crate::LinearChain`], for [`ndf_modal`]).
    Fixed(f64),
}

/// A non-stiff method `A` and a stiff method `B` as one [`Stepper`] that
/// changes between them by [`SwitchTest`] (see the module documentation).
/// The run starts with `A`.
pub struct Switching<A, B> {
    non_stiff: A,
    stiff: B,
    active: Active,
    test: SwitchTest,
    stiffness: Stiffness,
    /// Start of the steps since the last check, s, and their count.
    window: (f64, u64),
    /// Checks in a row that called for a switch.
    votes: u32,
    /// Checks in a row the next switch to the stiff method needs.
    wait: u32,
    /// Time of the last switch and the accepted steps since.
    since_switch: (f64, u64),
    /// `h |lambda|` at the last check (0 before the first check since the
    /// last restart or switch).
    last_h_lambda: f64,
    /// A switch is due before the next step.
    pending: bool,
    /// Switches so far.
    switches: u64,
    /// Both methods' counters together, with the test's Jacobians.
    stats: Stats,
}

impl<A, B> Switching<A, B> {
    /// `non_stiff` and `stiff` for `sys` with `test` (checked by
    /// [`SwitchTest::validate`]).
    pub fn new<S: HybridSystem>(sys: &S, non_stiff: A, stiff: B, test: SwitchTest) -> Self {
        Self::with(
            non_stiff,
            stiff,
            test,
            Stiffness::Radius(SpectralRadius::new(sys)),
        )
    }

    /// `non_stiff` and `stiff` with `test`, where the `|lambda|` of the test
    /// is `omega`, 1/s, for the whole run (no Jacobian): `A` is then the
    /// method whose step resolves the motion at frequency `omega`, `B` one
    /// whose step does not have to.
    pub fn on_frequency(non_stiff: A, stiff: B, test: SwitchTest, omega: f64) -> Self {
        Self::with(non_stiff, stiff, test, Stiffness::Fixed(omega))
    }

    fn with(non_stiff: A, stiff: B, test: SwitchTest, stiffness: Stiffness) -> Self {
        Self {
            non_stiff,
            stiff,
            active: Active::NonStiff,
            test,
            stiffness,
            window: (f64::NAN, 0),
            votes: 0,
            wait: test.confirmations,
            since_switch: (f64::NAN, 0),
            last_h_lambda: 0.0,
            pending: false,
            switches: 0,
            stats: Stats::default(),
        }
    }
}

impl<A, B> Switching<A, B> {
    /// Whether the counters are the first method's alone: no switch yet and
    /// no Jacobians of the test's own ([`Stiffness::Fixed`]). Then
    /// [`Stepper::stats`] hands out the first method's, and a run that never
    /// switches costs what that method alone costs (the benchmark at 40
    /// elements under [`crate::ndf_modal`]).
    fn first_alone(&self) -> bool {
        self.switches == 0 && matches!(self.stiffness, Stiffness::Fixed(_))
    }

    fn refresh<S: HybridSystem>(&mut self)
    where
        A: Stepper<S>,
        B: Stepper<S>,
    {
        if self.first_alone() {
            return;
        }
        let (a, b) = (self.non_stiff.stats(), self.stiff.stats());
        let mut s = a.plus(b);
        if let Stiffness::Radius(r) = &self.stiffness {
            s.jacobian_evals += r.jacobian_evals;
        }
        s.stiff_steps = b.steps;
        s.switches = self.switches;
        self.stats = s;
    }

    /// Start a new window of steps at `t`.
    fn open_window(&mut self, t: f64) {
        self.window = (t, 0);
    }

    /// The test starts afresh at `t` (after a restart or a switch): a new
    /// window, no votes, no previous `h |lambda|`.
    fn reset_test(&mut self, t: f64) {
        self.open_window(t);
        self.votes = 0;
        self.last_h_lambda = 0.0;
    }
}

/// Delegate a call to the method in use.
macro_rules! active {
    ($self:ident, $m:ident => $e:expr) => {
        match $self.active {
            Active::NonStiff => {
                let $m = &mut $self.non_stiff;
                $e
            }
            Active::Stiff => {
                let $m = &mut $self.stiff;
                $e
            }
        }
    };
}

impl<S, A, B> Stepper<S> for Switching<A, B>
where
    S: HybridSystem,
    A: Stepper<S>,
    B: Stepper<S>,
{
    /// The method in use restarts (events do not switch); the test's
    /// window starts afresh.
    fn restart(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        t_end: f64,
    ) -> SolveResult<()> {
        self.reset_test(t);
        self.pending = false;
        active!(self, m => m.restart(sys, mode, t, y, t_end))?;
        self.refresh::<S>();
        Ok(())
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        if self.pending {
            self.pending = false;
            self.active = match self.active {
                Active::NonStiff => Active::Stiff,
                Active::Stiff => {
                    if self.test.trial {
                        self.wait = self.wait.saturating_mul(4);
                    }
                    Active::NonStiff
                }
            };
            self.switches += 1;
            self.since_switch = (t, 0);
            self.reset_test(t);
            active!(self, m => m.restart(sys, mode, t, y, t_end))?;
        }
        if let (Active::NonStiff, Some((budget, end))) = (self.active, self.test.budget_end()) {
            if self.non_stiff.stats().steps >= end {
                return Err(SolveError::StepLimit {
                    max_steps: budget,
                    t,
                });
            }
        }
        let stepped = active!(self, m => m.step(sys, mode, t, y, t_end));
        self.refresh::<S>();
        stepped
    }

    fn y_new(&self) -> &[f64] {
        match self.active {
            Active::NonStiff => self.non_stiff.y_new(),
            Active::Stiff => self.stiff.y_new(),
        }
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        active!(self, m => m.take_y_new(y))
    }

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
    ) -> SolveResult<(usize, f64)> {
        let found = active!(self, m => m.locate(sys, mode, t, y, t_new, g_a, g_b, out));
        self.refresh::<S>();
        found
    }

    /// The method in use accepts; at the end of a window, the test.
    fn accept(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        active!(self, m => m.accept(sys, mode, t, y));
        if let Some((budget, _)) = self.test.budget_end() {
            // A fallback: no test before the budget, none after the switch.
            if self.active == Active::Stiff || self.non_stiff.stats().steps < budget {
                self.open_window(t);
                self.refresh::<S>();
                return;
            }
        }
        self.window.1 += 1;
        self.since_switch.1 += 1;
        let (t0, steps) = self.window;
        if steps >= self.test.check_every {
            let h_mean = (t - t0) / steps as f64;
            let rho = match &mut self.stiffness {
                Stiffness::Radius(r) => r.estimate(sys, mode, t, y),
                Stiffness::Fixed(omega) => *omega,
            };
            // The larger of this check's and the last one's: at its
            // stability limit the explicit method's stiff components flip
            // sign from step to step, and where `df/dy` depends on them (the
            // port law near equal pressures) the estimate at every other
            // check is the smaller (the benchmark at rtol 1e-3: 1.8e6 and
            // 6.3e5 1/s by turns).
            let hl = if self.test.trial && self.active == Active::Stiff {
                let (ts, n) = self.since_switch;
                (t - ts) / n as f64 * rho
            } else {
                (h_mean * rho).max(self.last_h_lambda)
            };
            self.last_h_lambda = h_mean * rho;
            let vote = match self.active {
                Active::NonStiff => hl >= self.test.to_stiff,
                Active::Stiff => hl <= self.test.to_non_stiff,
            };
            self.votes = if vote { self.votes + 1 } else { 0 };
            let needed = match self.active {
                Active::NonStiff => self.wait,
                // The trial's mean since the switch is a vote of all its
                // steps: one check decides.
                Active::Stiff if self.test.trial => 1,
                Active::Stiff => self.test.confirmations,
            };
            if self.votes >= needed {
                self.pending = true;
            }
            self.open_window(t);
        }
        self.refresh::<S>();
    }

    fn limit_next_step(&mut self, h: f64) {
        active!(self, m => Stepper::<S>::limit_next_step(m, h))
    }

    fn own_root(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        out: &mut [f64],
    ) -> Option<SolveResult<Option<(usize, f64)>>> {
        let found = active!(self, m => m.own_root(sys, mode, t, y, out));
        self.refresh::<S>();
        found
    }

    fn refused(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        (t, y): (f64, &[f64]),
        t_new: f64,
        what: String,
    ) -> SolveError {
        active!(self, m => m.refused(sys, mode, (t, y), t_new, what))
    }

    fn checks_states(&self) -> bool {
        match self.active {
            Active::NonStiff => self.non_stiff.checks_states(),
            Active::Stiff => self.stiff.checks_states(),
        }
    }

    fn stats(&self) -> &Stats {
        if self.first_alone() {
            return self.non_stiff.stats();
        }
        &self.stats
    }

    fn interpolate(&self, t: f64, out: &mut [f64]) -> bool {
        match self.active {
            Active::NonStiff => self.non_stiff.interpolate(t, out),
            Active::Stiff => self.stiff.interpolate(t, out),
        }
    }
}
