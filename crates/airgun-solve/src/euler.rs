//! The paper's integrator: explicit Euler with a fixed step.
//!
//! Events are handled step by step as a simple code does: after each step the
//! root functions are compared with their values before it; the first one to
//! cross is located by linear interpolation within the step (exact for the
//! piecewise-linear Euler trajectory), the step is cut there, the event is
//! applied and stepping resumes with the full step. The scheme is first order
//! in the step, events included.

use crate::driver::{apply_event, check_state};
use crate::error::{require, SolveError, SolveResult};
use crate::system::{HybridSystem, Solution, Stats, StopReason};
use std::time::Instant;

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
    mut observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<Solution<S::Mode>> {
    settings.validate()?;
    let start = Instant::now();
    let n = sys.dim();
    let nr = sys.num_roots();
    let mut stats = Stats::default();
    let mut t = t0;
    let mut y = y0.to_vec();
    let mut mode = mode0;
    let mut f = vec![0.0; n];
    let mut y_new = vec![0.0; n];
    let mut g = vec![0.0; nr];
    let mut g_new = vec![0.0; nr];
    let mut events = Vec::new();
    sys.roots(&mode, t, &y, &mut g);
    stats.root_evals += 1;
    observe(t, &y, &mode);
    let stop = loop {
        if t >= settings.t_end * (1.0 - 1e-15) {
            break StopReason::TimeLimit;
        }
        if stats.steps >= settings.max_steps {
            return Err(SolveError::StepLimit {
                max_steps: settings.max_steps,
                t,
            });
        }
        let h = settings.dt.min(settings.t_end - t);
        sys.rhs(&mode, t, &y, &mut f);
        stats.rhs_evals += 1;
        for i in 0..n {
            y_new[i] = y[i] + h * f[i];
        }
        sys.roots(&mode, t + h, &y_new, &mut g_new);
        stats.root_evals += 1;
        let mut first: Option<(usize, f64)> = None;
        for i in 0..nr {
            if g[i] > 0.0 && g_new[i] <= 0.0 {
                let theta = g[i] / (g[i] - g_new[i]);
                if first.is_none_or(|(_, th)| theta < th) {
                    first = Some((i, theta));
                }
            }
        }
        stats.steps += 1;
        match first {
            None => {
                std::mem::swap(&mut y, &mut y_new);
                std::mem::swap(&mut g, &mut g_new);
                t += h;
            }
            Some((which, theta)) => {
                for i in 0..n {
                    y[i] += theta * h * f[i];
                }
                t += theta * h;
                if let Some(label) = apply_event(sys, &mut mode, which, t, &mut y, &mut events)? {
                    observe(t, &y, &mode);
                    break StopReason::Terminal(label);
                }
                sys.roots(&mode, t, &y, &mut g);
                stats.root_evals += 1;
            }
        }
        check_state(sys, &mode, t, &y, stats.steps)?;
        observe(t, &y, &mode);
    };
    stats.wall_time_s = start.elapsed().as_secs_f64();
    Ok(Solution {
        t,
        y,
        mode,
        events,
        stop,
        stats,
    })
}
