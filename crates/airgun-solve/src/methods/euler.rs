//! The paper's integrator: explicit Euler with a fixed step.
//!
//! Events are handled step by step as a simple code does: after each step the
//! root functions are compared with their values before it; the first one to
//! cross is located by linear interpolation within the step (exact for the
//! piecewise-linear Euler trajectory), the step is cut there, the event is
//! applied and stepping resumes with the full step. The scheme is first order
//! in the step, events included.

use crate::error::{require, SolveError, SolveResult};
use crate::hybrid::{
    first_crossing, integrate, HybridSystem, Limits, SolutionOf, Stats, Stepper,
    REFUSED_STEP_FACTOR,
};

/// Settings of the fixed-step Euler integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct EulerSettings {
    /// Step size, s. Default 2e-8.
    pub dt: f64,
    /// Final time, s (the shot ends there if no terminal event fired). Default 0.05.
    pub t_end: f64,
    /// Upper bound on steps; exceeding it is an error. Default 100 million.
    pub max_steps: u64,
}

impl Default for EulerSettings {
    fn default() -> Self {
        Self {
            dt: 2e-8,
            t_end: 0.05,
            max_steps: 100_000_000,
        }
    }
}

impl EulerSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require("dt", self.dt, "> 0 s", self.dt > 0.0)?;
        require("t_end", self.t_end, "> 0 s", self.t_end > 0.0)?;
        require(
            "dt",
            self.dt,
            "large enough that t_end / dt stays within max_steps",
            self.t_end / self.dt <= self.max_steps as f64,
        )
    }
}

/// Integrate `sys` from `(t0, y0, mode0)` with explicit Euler.
///
/// `observe` is called with every accepted state (after events are applied).
pub fn euler<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &EulerSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    settings.validate()?;
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    let mut stepper = EulerStepper::new(sys.dim(), settings.dt);
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}

/// The explicit Euler step, `y_{n+1} = y_n + h f(t_n, y_n)`.
pub struct EulerStepper {
    dt: f64,
    /// Size of the last step, s.
    h: f64,
    /// `f(t_n, y_n)` of the last step.
    f: Vec<f64>,
    y_new: Vec<f64>,
    stats: Stats,
}

impl EulerStepper {
    /// A stepper for `n` components with step `dt`, s.
    pub fn new(n: usize, dt: f64) -> Self {
        Self {
            dt,
            h: 0.0,
            f: vec![0.0; n],
            y_new: vec![0.0; n],
            stats: Stats::default(),
        }
    }
}

impl<S: HybridSystem> Stepper<S> for EulerStepper {
    fn restart(&mut self, _: &S, _: &S::Mode, _: f64, _: &[f64], _: f64) -> SolveResult<()> {
        Ok(())
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        self.h = self.dt.min(t_end - t);
        sys.rhs(mode, t, y, &mut self.f);
        self.stats.rhs_evals += 1;
        for ((yn, &yi), &fi) in self.y_new.iter_mut().zip(y).zip(&self.f) {
            *yn = yi + self.h * fi;
        }
        self.stats.steps += 1;
        Ok(t + self.h)
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        std::mem::swap(y, &mut self.y_new);
    }

    /// The first root by linear interpolation of the root functions over
    /// the step (exact for the piecewise-linear Euler trajectory).
    fn locate(
        &mut self,
        _: &S,
        _: &S::Mode,
        t: f64,
        y: &[f64],
        _t_new: f64,
        g_a: &[f64],
        g_b: &[f64],
        out: &mut [f64],
    ) -> SolveResult<(usize, f64)> {
        let (which, theta) = first_crossing(g_a, g_b).expect("the executor found a crossing");
        for ((o, &yi), &fi) in out.iter_mut().zip(y).zip(&self.f) {
            *o = yi + theta * self.h * fi;
        }
        Ok((which, t + theta * self.h))
    }

    /// The step from `(t, y)` left the system's domain: a fixed-step method
    /// cannot shrink it, so the error says which step would have stayed in
    /// (found by halving, [`crate::REFUSED_STEP_FACTOR`] at a time).
    fn refused(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        (t, y): (f64, &[f64]),
        _: f64,
        what: String,
    ) -> SolveError {
        let mut h = self.h;
        let mut fits = None;
        for _ in 0..60 {
            h *= REFUSED_STEP_FACTOR;
            for ((yn, &yi), &fi) in self.y_new.iter_mut().zip(y).zip(&self.f) {
                *yn = yi + h * fi;
            }
            if sys.check(mode, t + h, &self.y_new).is_ok() {
                fits = Some(h);
                break;
            }
        }
        SolveError::FixedStepLeftDomain {
            t,
            steps: self.stats.steps,
            dt: self.h,
            fits,
            what,
            context: sys.describe(mode, t, y),
        }
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}
