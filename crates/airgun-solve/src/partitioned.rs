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
//! [`Partition::unmonitored`] (the interior of a spring, whose surge the
//! quantities of interest barely feel) are left out of the norm; the step is
//! capped by [`Partition::max_step`], the stability limit of the explicit part.
//!
//! Events are located by Illinois iteration on the fraction of the step,
//! re-taking the step from its start, to a relative bracket of 1e-10 of the
//! step; the state is handed to [`HybridSystem::on_root`] on the far side of
//! the root.

use crate::driver::{apply_event, check_state, locate_root};
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::partitioned_step::Stepper;
use crate::system::{HybridSystem, Solution, StopReason};
use std::time::Instant;

/// How a system splits for [`partitioned`].
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// `(position, velocity)` index pairs with `d position / dt = velocity`,
    /// advanced explicitly.
    pub pairs: Vec<(usize, usize)>,
    /// Indices left out of the error norm.
    pub unmonitored: Vec<usize>,
    /// Largest stable step of the explicit part, s (for velocity Verlet on an
    /// undamped chain, `2 / omega_max`).
    pub max_step: f64,
}

/// Settings of the partitioned integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct PartitionedSettings {
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Initial step, s. Default 1e-7.
    pub h0: f64,
    /// Safety factor applied to [`Partition::max_step`]. Default 0.9.
    pub stability_safety: f64,
    /// Put every component in the error norm, ignoring
    /// [`Partition::unmonitored`] (for studies). Default false.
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
            h0: 1e-7,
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
    mut observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<Solution<S::Mode>> {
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
    let start = Instant::now();
    let h_max = part.max_step * settings.stability_safety;
    let mut st = Stepper::new(sys, &part, settings);
    let nr = sys.num_roots();
    let dim = sys.dim();
    let (mut t, mut y, mut mode) = (t0, y0.to_vec(), mode0);
    let mut y1 = vec![0.0; dim];
    let mut g0 = vec![0.0; nr];
    let mut g1 = vec![0.0; nr];
    let mut events = Vec::new();
    let mut h = settings.h0.min(h_max);
    // After a Newton failure the step may regrow only slowly past this.
    let mut h_newton = f64::INFINITY;
    sys.roots(&mode, t, &y, &mut g0);
    st.stats.root_evals += 1;
    st.start_step(&mode, t, &y);
    observe(t, &y, &mode);
    let stop = loop {
        if t >= settings.t_end * (1.0 - 1e-15) {
            break StopReason::TimeLimit;
        }
        if st.stats.steps >= settings.max_steps {
            return Err(SolveError::StepLimit {
                max_steps: settings.max_steps,
                t,
            });
        }
        let h_try = h.min(settings.t_end - t);
        let err = match st.step(&mode, t, &y, h_try, &mut y1) {
            Some(e) if e <= 1.0 => e,
            other => {
                // Rejected by the error test or by Newton: shrink and retry.
                st.stats.rejected_steps += 1;
                let f = other.map_or(0.25, |e| (0.9 / e.sqrt()).clamp(0.1, 0.5));
                h = h_try * f;
                if other.is_none() {
                    h_newton = h;
                }
                if h < 1e-12 * t.abs().max(1e-6) {
                    return Err(SolveError::Integrator {
                        t,
                        steps: st.stats.steps,
                        what: format!("step size underflow (h = {h:.3e} s)"),
                        context: sys.describe(&mode, t, &y),
                    });
                }
                continue;
            }
        };
        st.stats.steps += 1;
        h = (h_try * (0.9 / err.max(1e-10).sqrt()).clamp(0.2, 4.0))
            .min(h_max)
            .min(h_newton);
        h_newton *= 1.25;
        sys.roots(&mode, t + h_try, &y1, &mut g1);
        st.stats.root_evals += 1;
        let crossing = (0..nr).any(|i| g0[i] > 0.0 && g1[i] <= 0.0);
        if !crossing {
            t += h_try;
            std::mem::swap(&mut y, &mut y1);
            std::mem::swap(&mut g0, &mut g1);
        } else {
            let (which, theta) = locate(&mut st, &mode, t, &y, h_try, &g0, &g1, &mut y1)?;
            t += theta * h_try;
            std::mem::swap(&mut y, &mut y1);
            if let Some(label) = apply_event(sys, &mut mode, which, t, &mut y, &mut events)? {
                observe(t, &y, &mode);
                break StopReason::Terminal(label);
            }
            st.jacobian_stale();
            sys.roots(&mode, t, &y, &mut g0);
            st.stats.root_evals += 1;
        }
        check_state(sys, &mode, t, &y, st.stats.steps)?;
        st.start_step(&mode, t, &y);
        observe(t, &y, &mode);
    };
    let mut stats = st.stats.clone();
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

/// Find the first root crossing inside a step of size `h` from `(t, y)`:
/// [`locate_root`] on the step fraction, re-taking the step each time, to a
/// bracket of 1e-10. Returns the root index and the fraction on the far side
/// of the root, with the state there in `out`.
#[allow(clippy::too_many_arguments)]
fn locate<S: HybridSystem>(
    st: &mut Stepper<'_, S>,
    mode: &S::Mode,
    t: f64,
    y: &[f64],
    h: f64,
    g0: &[f64],
    g1: &[f64],
    out: &mut [f64],
) -> SolveResult<(usize, f64)> {
    let sys = st.sys;
    let fail = |st: &Stepper<'_, S>, theta: f64| SolveError::Integrator {
        t: t + theta * h,
        steps: st.stats.steps,
        what: "the step to a root failed (Newton did not converge)".into(),
        context: sys.describe(mode, t, y),
    };
    let (which, hi) = locate_root(g0, g1, (0.0, 1.0), 1e-10, 60, |theta, g| {
        st.step(mode, t, y, theta * h, out)
            .ok_or_else(|| fail(st, theta))?;
        sys.roots(mode, t + theta * h, out, g);
        st.stats.root_evals += 1;
        Ok(())
    })?;
    st.step(mode, t, y, hi * h, out)
        .ok_or_else(|| fail(st, hi))?;
    Ok((which, hi))
}
