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
//! Error control (exponent 1/2): on the implicit set, the difference between
//! the SDIRK result and the backward-Euler-like `y_n + h k_2`,
//! `(1 - gamma) h (k_1 - k_2)`; on the velocities, the difference between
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
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::hybrid::{
    first_step_bound, integrate, locate_root, min_step, underflow_message, HybridSystem, Limits,
    SolutionOf, Stats, Stepper, REFUSED_STEP_FACTOR,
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
    /// Size of the next attempt, s.
    h: f64,
    /// Step cap, s.
    h_max: f64,
    /// After a Newton failure the step may regrow only slowly past this.
    h_newton: f64,
    /// Size of the last accepted step, s.
    h_last: f64,
    /// The run's first step, s (with the time, it sets the smallest step);
    /// set with the first attempt `h` at the first restart, from the
    /// settings' `h0` and the span.
    h_first: f64,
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
            h: 0.0,
            h_max,
            h_newton: f64::INFINITY,
            h_last: 0.0,
            h_first: 0.0,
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
            self.h = first_step_bound(self.h0, t, t_end).min(self.h_max);
            self.h_first = self.h;
        }
        self.st.jacobian_stale();
        self.st.start_step(mode, t, y);
        Ok(())
    }

    /// Steps rejected by the error test, by Newton or because the system
    /// refuses their end state shrink and retry.
    fn limit_next_step(&mut self, h: f64) {
        self.h = self.h.min(h);
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        loop {
            let h_try = self.h.min(t_end - t);
            let attempt = self.st.step(mode, t, y, h_try, &mut self.y_new);
            let refused = match attempt {
                Some(e) if e <= 1.0 => sys.check(mode, t + h_try, &self.y_new).err(),
                _ => None,
            };
            let err = match (attempt, refused) {
                (Some(e), None) if e <= 1.0 => e,
                (other, refused) => {
                    self.st.stats.rejected_steps += 1;
                    let f = match (other, &refused) {
                        (_, Some(_)) => REFUSED_STEP_FACTOR,
                        (None, None) => 0.25,
                        (Some(e), None) => (0.9 / e.sqrt()).clamp(0.1, 0.5),
                    };
                    let why = match (other, refused) {
                        (_, Some(what)) => {
                            format!("the state at t = {:.6e} s was refused: {what}", t + h_try)
                        }
                        (None, None) => "Newton did not converge".into(),
                        (Some(e), None) => format!("the error test failed (error norm {e:.3e})"),
                    };
                    self.h = h_try * f;
                    if other.is_none() {
                        self.h_newton = self.h;
                    }
                    if self.h < min_step(t, self.h_first) {
                        return Err(SolveError::Integrator {
                            t,
                            steps: self.st.stats.steps,
                            what: underflow_message(self.h, t, self.h_first, Some(&why)),
                            context: sys.describe(mode, t, y),
                        });
                    }
                    continue;
                }
            };
            self.st.stats.steps += 1;
            self.h = (h_try * (0.9 / err.max(1e-10).sqrt()).clamp(0.2, 4.0))
                .min(self.h_max)
                .min(self.h_newton);
            self.h_newton *= 1.25;
            self.h_last = h_try;
            return Ok(t + h_try);
        }
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        std::mem::swap(y, &mut self.y_new);
    }

    /// [`locate_root`] on the step fraction, re-taking the step each time,
    /// to a bracket of 1e-10.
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
        let (st, h) = (&mut self.st, self.h_last);
        let fail = |st: &VerletSdirk<'_, S>, theta: f64| SolveError::Integrator {
            t: t + theta * h,
            steps: st.stats.steps,
            what: "the step to a root failed (Newton did not converge)".into(),
            context: sys.describe(mode, t, y),
        };
        let (which, hi) = locate_root(g_a, g_b, (0.0, 1.0), 1e-10, 60, |theta, g| {
            st.step(mode, t, y, theta * h, out)
                .ok_or_else(|| fail(st, theta))?;
            sys.roots(mode, t + theta * h, out, g);
            st.stats.root_evals += 1;
            Ok(())
        })?;
        st.step(mode, t, y, hi * h, out)
            .ok_or_else(|| fail(st, hi))?;
        Ok((which, t + hi * h))
    }

    fn accept(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        self.st.start_step(mode, t, y);
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.st.stats
    }
}
