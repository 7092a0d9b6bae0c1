//! A partitioned integrator for systems made of a nearly conservative
//! mechanical chain coupled to a small stiff subsystem.
//!
//! The state splits into `(position, velocity)` pairs, advanced explicitly by
//! velocity Verlet (kick, drift, kick), and everything else (the *implicit
//! set*: gas masses and energies, ledger quadratures), advanced over the drift
//! by the two-stage, L-stable, stiffly accurate SDIRK of order 2
//! (`gamma = 1 - 1/sqrt 2`) with the mechanical state moving on the drift line
//! `x(t_n + s) = x_n + s v_{n+1/2}`. Only the implicit set enters the Newton
//! iterations, so each step solves a small dense system instead of one the size
//! of the chain.
//!
//! Newton (modified, on each stage) starts from the last accepted step's
//! final stage derivative, halves an increment that does not contract, stops
//! on the rate-based estimate of the remaining error and, failing with a
//! fresh Jacobian, falls back to damped full Newton.
//!
//! Error control (exponent 1/2): on the implicit set, the difference between
//! the SDIRK result and the backward-Euler-like `y_n + h k_2`,
//! `(1 - gamma) h (k_1 - k_2)`, filtered by `(I - gamma h J)^-1` (without the
//! filter the estimate on a stiff component is the Newton residual magnified
//! by `h |lambda|`: at loose tolerances on wide ports, steps of 1e-8 s at
//! error norm 0.85); on the velocities, the difference between
//! Verlet and symplectic Euler, `h/2 (a_{n+1} - a_n)`. Components listed in
//! [`crate::Partition::unmonitored`] (the interior of a spring, whose surge the
//! quantities of interest barely feel) are left out of the norm; the step is
//! capped by [`crate::Partition::max_step`], the stability limit of the explicit part.
//!
//! Events are located by Illinois iteration on the fraction of the step,
//! re-taking the step from its start, to a relative bracket of 1e-10 of the
//! step; the state is handed to [`HybridSystem::on_root`] on the far side of
//! the root.

mod step;

use self::step::VerletSdirk;
use super::one_step::{locate_by_restepping, Control};
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::hybrid::{
    first_step_bound, integrate, HybridSystem, Limits, SolutionOf, Stats, Stepper,
};

/// Settings of the partitioned integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionedSettings {
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Initial step, s; `None` (the default) is
    /// [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span (1e-7 s for the
    /// 0.05 s shot).
    pub h0: Option<f64>,
    /// Safety factor applied to [`crate::Partition::max_step`]. Default 0.9.
    pub stability_safety: f64,
    /// Put every component in the error norm, ignoring
    /// [`crate::Partition::unmonitored`] (for studies). Default false.
    pub monitor_all: bool,
    /// Step-count cap. Default 10 million.
    pub max_steps: u64,
}

impl Default for PartitionedSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: None,
            stability_safety: 0.5,
            monitor_all: false,
            max_steps: 10_000_000,
        }
    }
}

impl PartitionedSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        require(
            "stability_safety",
            self.stability_safety,
            "> 0 and <= 1",
            self.stability_safety > 0.0 && self.stability_safety <= 1.0,
        )
    }
}

/// Integrate `sys` with the partitioned Verlet / SDIRK2 scheme.
///
/// `sys.partition()` must be `Some`. `observe` is called with every accepted
/// state (after events are applied).
pub fn partitioned<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &PartitionedSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    let mut stepper = PartitionedStepper::new(sys, settings)?;
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}

/// The partitioned scheme as a [`Stepper`]: step-size control around
/// the Verlet / SDIRK2 step (`step.rs`), events located by re-stepping.
pub struct PartitionedStepper<'a, S: HybridSystem> {
    st: VerletSdirk<'a, S>,
    ctl: Control,
    /// The settings' first-step bound.
    h0: Option<f64>,
    /// The first restart has been made.
    started: bool,
    y_new: Vec<f64>,
}

impl<'a, S: HybridSystem> PartitionedStepper<'a, S> {
    /// A stepper for `sys` (which must provide a [`crate::Partition`]) with
    /// `settings`.
    pub fn new(sys: &'a S, settings: &PartitionedSettings) -> SolveResult<Self> {
        settings.validate()?;
        let part = sys.partition().ok_or(SolveError::BadSetting {
            field: "integrator",
            value: f64::NAN,
            allowed: "a system that provides a partition (HybridSystem::partition)",
        })?;
        require(
            "partition.max_step",
            part.max_step,
            "> 0 s",
            part.max_step > 0.0,
        )?;
        let h_max = part.max_step * settings.stability_safety;
        Ok(Self {
            st: VerletSdirk::new(sys, &part, settings),
            ctl: Control::new(h_max, 0.5, std::convert::identity, 1.0),
            h0: settings.h0,
            started: false,
            y_new: vec![0.0; sys.dim()],
        })
    }
}

impl<S: HybridSystem> Stepper<S> for PartitionedStepper<'_, S> {
    /// The derivative at `(t, y)`; after an event the Jacobian is stale.
    fn restart(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<()> {
        if !self.started {
            self.started = true;
            self.ctl.start(first_step_bound(self.h0, t, t_end));
        }
        self.st.jacobian_stale();
        self.st.drop_last_stage();
        self.st.start_step(mode, t, y);
        Ok(())
    }

    /// Steps rejected by the error test, by Newton or because the system
    /// refuses their end state shrink and retry.
    fn limit_next_step(&mut self, h: f64) {
        self.ctl.limit(h);
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        self.ctl
            .step(&mut self.st, sys, mode, (t, y), t_end, &mut self.y_new)
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        std::mem::swap(y, &mut self.y_new);
    }

    /// By re-taking the step from its start at fractions of its length,
    /// to a bracket of 1e-10 of the step.
    fn locate(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        _: f64,
        g_a: &[f64],
        g_b: &[f64],
        out: &mut [f64],
    ) -> SolveResult<(usize, f64)> {
        let h = self.ctl.h_last;
        locate_by_restepping(&mut self.st, sys, mode, (t, y), h, g_a, g_b, out)
    }

    fn accept(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        self.st.carry_last_stage();
        self.st.start_step(mode, t, y);
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.st.stats
    }
}
