//! A native variable-order NDF/BDF integrator (orders 1-5) with the hybrid
//! event logic, working on plain slices with the banded-plus-border
//! factorisation ([`crate::BorderedFactor`]) of the Newton matrix `I - c J`
//! built straight from the system's Jacobian pattern.
//!
//! The method is the one of [`crate::Method::Bdf`] (diffsol) and of
//! `ode15s`/SciPy `BDF`: fixed-leading-coefficient form on backward
//! differences, Newton with at most 4 iterations, order chosen among
//! `k - 1, k, k + 1` after `k + 1` steps at order `k` (see
//! `ndf_step`). What differs from the diffsol driver is the cost around
//! it: no generic vector layer, no sparse-matrix assembly, one pattern-ordered
//! value array per factorisation.
//!
//! Events: after each accepted step the root functions are evaluated at the
//! new state; on a crossing from positive to non-positive the root is found by
//! Illinois iteration on the step's interpolating polynomial (no re-stepping),
//! to a bracket of a few ulps of `t`; the state there (on the far side of the
//! root) goes to [`HybridSystem::on_root`] and the method restarts at order 1.

use crate::driver::{apply_event, check_state, locate_root, ChatterGuard};
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::ndf_step::{NdfCore, MAX_ORDER};
use crate::system::{HybridSystem, Solution, StopReason};
use std::time::Instant;

/// Which multistep formulas.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Formula {
    /// Klopfenstein-Shampine numerical differentiation formulas (`ode15s`):
    /// BDF with a correction term, smaller error constants at orders 1-4.
    Ndf,
    /// Plain backward differentiation formulas.
    Bdf,
}

/// Settings of [`ndf`].
#[derive(Clone, Debug, PartialEq)]
pub struct NdfSettings {
    /// Formulas. Default [`Formula::Ndf`].
    pub formula: Formula,
    /// Highest order, 1 to 5. Default 5.
    pub max_order: usize,
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Largest first step, s; the starting-step estimate usually picks a
    /// smaller one (after an event the first step is at most the last one
    /// before it). Default 1e-7.
    pub h0: f64,
    /// Newton stops once its estimated remaining error is below this, in
    /// the weighted RMS norm of the error test (1 = the tolerance). Default
    /// 0.03 (SciPy's `BDF` at loose tolerances; it tightens to
    /// `sqrt(rtol)` below 9e-4, which costs a third more iterations here for
    /// no measurable gain).
    pub newton_tol: f64,
    /// Largest `c omega_max` (`c = h / alpha`, the factor of `J` in the
    /// Newton matrix; `omega_max` from [`HybridSystem::non_stiff_block`]) at
    /// which the Newton matrix leaves out the non-stiff block's couplings
    /// (modified Newton then contracts at about this rate on the block, and
    /// each solve skips the block's banded elimination; the sinks, read by
    /// no other row, keep only their diagonal too); 0 disables. A corrector
    /// that does not converge with the partial matrix is retried with a
    /// fresh Jacobian, then with full Newton (Jacobian at every iterate) on
    /// the partial matrix, and only then with the full matrix. Default 0.25.
    pub non_stiff_rate: f64,
    /// Step-count cap. Default 10 million.
    pub max_steps: u64,
}

impl Default for NdfSettings {
    fn default() -> Self {
        Self {
            formula: Formula::Ndf,
            max_order: MAX_ORDER,
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: 1e-7,
            newton_tol: 0.03,
            non_stiff_rate: 0.25,
            max_steps: 10_000_000,
        }
    }
}

impl NdfSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        require(
            "max_order",
            self.max_order as f64,
            "1 to 5",
            (1..=MAX_ORDER).contains(&self.max_order),
        )?;
        require(
            "newton_tol",
            self.newton_tol,
            "> 0 and < 1",
            self.newton_tol > 0.0 && self.newton_tol < 1.0,
        )?;
        require(
            "non_stiff_rate",
            self.non_stiff_rate,
            ">= 0 and < 1",
            (0.0..1.0).contains(&self.non_stiff_rate),
        )
    }
}

/// Integrate `sys` with the native NDF/BDF method. `observe` is called with
/// every accepted state (after events are applied).
pub fn ndf<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &NdfSettings,
    mut observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<Solution<S::Mode>> {
    settings.validate()?;
    let start = Instant::now();
    let atol: Vec<f64> = sys.scales().iter().map(|s| s * settings.atol).collect();
    let ndf = settings.formula == Formula::Ndf;
    let mut core = NdfCore::new(
        sys,
        settings.rtol,
        atol,
        settings.max_order,
        ndf,
        settings.newton_tol,
        sys.non_stiff_block(),
        settings.non_stiff_rate,
    );
    let nr = sys.num_roots();
    let (mut t, mut y, mut mode) = (t0, y0.to_vec(), mode0);
    let mut g0 = vec![0.0; nr];
    let mut g1 = vec![0.0; nr];
    let mut events = Vec::new();
    let mut chatter = ChatterGuard::new(settings.t_end);
    core.start(&mode, t, &y, settings.h0.min(settings.t_end - t));
    sys.roots(&mode, t, &y, &mut g0);
    core.stats.root_evals += 1;
    observe(t, &y, &mode);
    let stop = loop {
        if t >= settings.t_end * (1.0 - 1e-15) {
            break StopReason::TimeLimit;
        }
        if core.stats.steps >= settings.max_steps {
            return Err(SolveError::StepLimit {
                max_steps: settings.max_steps,
                t,
            });
        }
        let t_new = core
            .step(&mode, t, settings.t_end)
            .map_err(|what| SolveError::Integrator {
                t,
                steps: core.stats.steps,
                what,
                context: sys.describe(&mode, t, &y),
            })?;
        sys.roots(&mode, t_new, core.y(), &mut g1);
        core.stats.root_evals += 1;
        if (0..nr).any(|i| g0[i] > 0.0 && g1[i] <= 0.0) {
            let (which, t_root) = locate(&mut core, &mode, t, t_new, &g0, &g1, &mut y);
            chatter.record(t, t_root, which)?;
            t = t_root;
            if let Some(label) = apply_event(sys, &mut mode, which, t, &mut y, &mut events)? {
                observe(t, &y, &mode);
                break StopReason::Terminal(label);
            }
            // The step only returns states the system accepts (`NdfCore::step`);
            // an edited one is checked here.
            check_state(sys, &mode, t, &y, core.stats.steps)?;
            core.start(&mode, t, &y, core.last.1.min(settings.t_end - t));
            sys.roots(&mode, t, &y, &mut g0);
            core.stats.root_evals += 1;
        } else {
            t = t_new;
            y.copy_from_slice(core.y());
            std::mem::swap(&mut g0, &mut g1);
            core.adapt();
        }
        observe(t, &y, &mode);
    };
    let mut stats = core.stats.clone();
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

/// The first root crossing in `(t_a, t_b]` on the last step's interpolant
/// ([`locate_root`], to a bracket of 4 ulps). Returns the root and the time
/// on its far side, with the state there in `out`.
fn locate<S: HybridSystem>(
    core: &mut NdfCore<'_, S>,
    mode: &S::Mode,
    t_a: f64,
    t_b: f64,
    g_a: &[f64],
    g_b: &[f64],
    out: &mut [f64],
) -> (usize, f64) {
    let sys = core.sys();
    let tol = 4.0 * f64::EPSILON * t_b.abs().max(t_a.abs()).max(f64::MIN_POSITIVE);
    let found = locate_root(g_a, g_b, (t_a, t_b), tol, 200, |t, g| {
        core.interpolate(t_b, t, out);
        sys.roots(mode, t, out, g);
        core.stats.root_evals += 1;
        Ok::<(), ()>(())
    });
    let (which, t) = found.unwrap_or_else(|()| unreachable!("interpolation cannot fail"));
    core.interpolate(t_b, t, out);
    (which, t)
}
