//! A native variable-order NDF/BDF integrator (orders 1-5) with the hybrid
//! event logic, working on plain slices with the banded-plus-border
//! factorisation ([`crate::BorderedFactor`]) of the Newton matrix `I - c J`
//! built straight from the system's Jacobian pattern.
//!
//! The method is the one of [`crate::Method::Bdf`] (diffsol) and of
//! `ode15s`/SciPy `BDF`: fixed-leading-coefficient form on backward
//! differences, Newton with at most 4 iterations, order chosen among
//! `k - 1, k, k + 1` after `k + 1` steps at order `k` (see
//! `step`). What differs from the diffsol driver is the cost around
//! it: no generic vector layer, no sparse-matrix assembly, one pattern-ordered
//! value array per factorisation.
//!
//! Events: after each accepted step the root functions are evaluated at the
//! new state; on a crossing from positive to non-positive the root is found by
//! Illinois iteration on the step's interpolating polynomial (no re-stepping),
//! to a bracket of a few ulps of `t`; the state there (on the far side of the
//! root) goes to [`HybridSystem::on_root`] and the method restarts at order 1.

mod coefficients;
mod kernels;
mod matrix;
mod step;

use self::coefficients::MAX_ORDER;
use self::step::NdfCore;
use crate::diffsol::LOCAL_TOLERANCE_FLOOR;
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::hybrid::{
    first_step_bound, integrate_dense, interpolant_root_tol, locate_root, HybridSystem, Limits,
    SolutionOf, Stats, Stepper,
};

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
    /// before it). `None` (the default):
    /// [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span (1e-7 s for the
    /// 0.05 s shot).
    pub h0: Option<f64>,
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
    /// A step is also rejected when one component's estimated error exceeds
    /// this many times its own tolerance, whatever the RMS norm over all
    /// components says (that norm lets one of `n` components carry up to
    /// `sqrt(n)` times its tolerance: on the campaign's gun 3300, 94
    /// components at 40 elements, a breech of 7e-9 m^3 behind a port of
    /// nearly the chamber's bore lost 99.9% of its gas mass in 5 accepted
    /// steps against the sign of its derivative, its weighted errors up to
    /// 8, until Newton failed on a breech at 2e14 K). The step is then sized
    /// by that component; once the bound has cut a step and the retry's
    /// worst error has not fallen by at least the square root of the fall
    /// the order predicts, `(h_new / h_old)^((k+1)/2)`, the bound is lifted
    /// for that step and the RMS norm decides (at the port law's kink a
    /// component's error need not fall with h: campaign gun 648, 400
    /// elements, native BDF at 1e-5, had its step cut from 1e-6 s to 7e-9 s
    /// there, to the 10^6-step limit). `f64::INFINITY` turns the bound off. Default 5:
    /// over the campaign's first 1000 guns at 40 elements and 100 at 400,
    /// rtol = atol from 1e-2 to 1e-9, NDF and BDF (`airgun campaign --guns
    /// 1000 --only ndf,native-bdf`), it lowered the median muzzle-velocity
    /// error in 16 of the 20 cells (by up to half), raised it in 3 (by up to
    /// 24%, at 1e-2) and left the campaign's wall time unchanged (167 s
    /// against 169 s).
    pub component_bound: f64,
    /// Smallest step, s: a step the error test or Newton would cut below it
    /// is an error naming it. `None` (the default): only the floor of
    /// [`crate::min_step`] (10 ulps of `t`, 1e-6 of the first step).
    pub h_min: Option<f64>,
    /// Largest step, s (also of the first one). `None` (the default): no
    /// bound.
    pub h_max: Option<f64>,
    /// Stability-limit detection at orders 3-5, by trial: when the step
    /// stagnates at such an order, order 2 (A-stable) is tried for a few
    /// steps and kept for a while if its step holds (`step/stability.rs`;
    /// for undamped oscillatory modes, where the step of the higher orders
    /// is set by stability, not accuracy). Default `false`, as CVODE's
    /// `CVodeSetStabLimDet`: it pays off only at loose tolerances
    /// (`paper/TESTSET.md`, BEAM).
    pub stability_limit_detection: bool,
    /// Tolerance proportionality: the error test runs at the tolerances of
    /// [`NdfSettings::working_tolerances`], `rtol (rtol / A)^(1/q)` with
    /// `A` = [`NdfSettings::proportionality_anchor`] and `q` = `max_order` (and `atol`
    /// scaled alike), so that the global error follows the requested
    /// tolerance. A test of each step's error at order `q` gives steps of
    /// `tol^(1/(q+1))` and a global error of `tol^(q/(q+1))` (0.83 digits a
    /// decade at order 5; `paper/TESTSET.md`: 0.73 on ROBER, 0.79 on
    /// OREGO); the power `(1+q)/q` undoes that, as
    /// [`crate::Method::local_tolerance`] does for TR-BDF2 and RADAU5 by a
    /// power of its own. Looser than asked above the anchor, tighter below.
    /// Default `false`: the airgun's shots and campaigns keep the plain
    /// test.
    pub tolerance_proportionality: bool,
    /// The anchor `A` of [`NdfSettings::tolerance_proportionality`], the
    /// relative tolerance it leaves unchanged: it sets the accuracy
    /// delivered at a given `rtol`, not how it follows `rtol`. Default
    /// [`PROPORTIONALITY_ANCHOR`], 1e-9 (the stiff test set's digits as
    /// CVODE's at the same `rtol`); in (0, 1).
    pub proportionality_anchor: f64,
    /// The most [`NdfSettings::tolerance_proportionality`] may loosen the
    /// tolerances, as a factor of the requested ones (>= 1). Default
    /// infinity: only [`PROPORTIONALITY_CEILING`] bounds it; 1: the map only
    /// tightens (below the anchor), as on a gun, where the plain test at a
    /// loose `rtol` already errs by up to a few times `rtol`.
    pub proportionality_max_loosening: f64,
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
            h0: None,
            newton_tol: 0.03,
            non_stiff_rate: 0.25,
            component_bound: 5.0,
            h_min: None,
            h_max: None,
            stability_limit_detection: false,
            tolerance_proportionality: false,
            proportionality_anchor: PROPORTIONALITY_ANCHOR,
            proportionality_max_loosening: f64::INFINITY,
            max_steps: 10_000_000,
        }
    }
}

/// The default [`NdfSettings::proportionality_anchor`], the tolerance at
/// which [`NdfSettings::tolerance_proportionality`] leaves the tolerances
/// unchanged: 1e-9.
///
/// It sets where the map crosses the requested tolerance, not its slope,
/// and so the accuracy delivered at a given `rtol`. It was calibrated on
/// the stiff test set (`paper/TESTSET.md`, `airgun testset --only
/// ndf-prop,cvode`) so that the NDF's mixed-error digits at each `rtol`
/// match CVODE's: over the 42 cells of ROBER, HIRES, OREGO, VDPOL, POLLU
/// and BEAM at 1e-4 to 1e-10, 0.04 digits fewer on average and fewer steps
/// in every cell (with the anchor at 1e-6: 0.52 digits more, and 5 cells
/// over CVODE's steps). Measured over a grid of
/// anchors at order 5: 1e-8 and 5e-10 each leave one problem below 0.9
/// digits a decade (ROBER 0.88, 0.75), 3e-9 one cell above CVODE's steps
/// (VDPOL at 1e-10, by 0.4%), 1e-9 and 2e-9 neither. The margins are thin
/// (least slope 0.92, ROBER; most steps 0.97 of CVODE's, BEAM at 1e-7 and
/// VDPOL at 1e-10), since a slope fitted to seven tolerances of digits that
/// scatter by a few tenths moves by about 0.1 with the anchor. Another
/// error measure may want another anchor: the airgun's `ndf-prop` keeps
/// 1e-6 for the muzzle velocity.
pub const PROPORTIONALITY_ANCHOR: f64 = 1e-9;

/// The loosest relative tolerance [`NdfSettings::tolerance_proportionality`]
/// maps to, 1e-2 (at order 5 and the default anchor, the map of 6.8e-4;
/// of 2.2e-3 at 1e-6): the error test's
/// tolerance stays well below 1 whatever `rtol` is asked.
pub const PROPORTIONALITY_CEILING: f64 = 1e-2;

impl NdfSettings {
    /// The `(rtol, atol)` of the error test: the settings' own, or with
    /// [`NdfSettings::tolerance_proportionality`] both times
    /// `(rtol / A)^(1/max_order)` (`A` = [`NdfSettings::proportionality_anchor`]), the
    /// relative one not below [`crate::LOCAL_TOLERANCE_FLOOR`], not above
    /// [`PROPORTIONALITY_CEILING`] unless `rtol` itself is, and not above
    /// [`NdfSettings::proportionality_max_loosening`] times `rtol`.
    pub fn working_tolerances(&self) -> (f64, f64) {
        if !self.tolerance_proportionality {
            return (self.rtol, self.atol);
        }
        let power = 1.0 / self.max_order.clamp(1, MAX_ORDER) as f64;
        let rtol = (self.rtol * (self.rtol / self.proportionality_anchor).powf(power))
            .min(PROPORTIONALITY_CEILING.max(self.rtol))
            .min(self.rtol * self.proportionality_max_loosening)
            .max(LOCAL_TOLERANCE_FLOOR.min(self.rtol));
        (rtol, self.atol * rtol / self.rtol)
    }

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
        )?;
        if self.component_bound != f64::INFINITY {
            require(
                "component_bound",
                self.component_bound,
                ">= 1 (infinity: off)",
                self.component_bound >= 1.0,
            )?;
        }
        require(
            "proportionality_anchor",
            self.proportionality_anchor,
            "> 0 and < 1",
            self.proportionality_anchor > 0.0 && self.proportionality_anchor < 1.0,
        )?;
        if self.proportionality_max_loosening != f64::INFINITY {
            require(
                "proportionality_max_loosening",
                self.proportionality_max_loosening,
                ">= 1 (infinity: no bound but the ceiling)",
                self.proportionality_max_loosening >= 1.0,
            )?;
        }
        if let Some(h) = self.h_max {
            require("h_max", h, "> 0 s", h > 0.0)?;
        }
        if let Some(h) = self.h_min {
            let below = self.h_max.unwrap_or(f64::INFINITY);
            require("h_min", h, ">= 0 s and <= h_max", h >= 0.0 && h <= below)?;
        }
        Ok(())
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
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    ndf_dense(sys, t0, y0, mode0, settings, &[], observe).map(|(sol, _)| sol)
}

/// [`ndf`], and the states at the output `times` (sorted, within `[t0,
/// t_end]`) from the method's interpolating polynomial (see
/// [`crate::integrate_dense`]).
pub fn ndf_dense<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &NdfSettings,
    times: &[f64],
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<(SolutionOf<S>, Vec<Vec<f64>>)> {
    settings.validate()?;
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    let mut stepper = NdfStepper::new(sys, settings);
    integrate_dense(sys, &mut stepper, (t0, y0, mode0), &limits, times, observe)
}

/// The NDF/BDF method as a [`Stepper`]: the NDF core (`step.rs`) with the
/// first step's bound and the root search on its interpolant.
pub struct NdfStepper<'a, S: HybridSystem> {
    core: NdfCore<'a, S>,
    h0: Option<f64>,
    started: bool,
    /// Bound on the first step after the next restart ([`Stepper::limit_next_step`]).
    cap: f64,
    /// End of the last step (where its interpolating polynomial is anchored).
    t_last: f64,
}

impl<'a, S: HybridSystem> NdfStepper<'a, S> {
    /// A stepper for `sys` with `settings` (checked by [`NdfSettings::validate`]).
    pub fn new(sys: &'a S, settings: &NdfSettings) -> Self {
        Self {
            core: NdfCore::new(sys, settings),
            h0: settings.h0,
            started: false,
            cap: f64::INFINITY,
            t_last: f64::NAN,
        }
    }
}

impl<S: HybridSystem> Stepper<S> for NdfStepper<'_, S> {
    /// Order 1 from `(t, y)`; the first step at most `h0` at the start, at
    /// most the last one before an event.
    fn restart(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<()> {
        let h_max = if self.started {
            self.core
                .last
                .1
                .min(std::mem::replace(&mut self.cap, f64::INFINITY))
        } else {
            first_step_bound(self.h0, t, t_end)
        };
        self.started = true;
        self.core.start(mode, t, y, h_max.min(t_end - t));
        Ok(())
    }

    fn limit_next_step(&mut self, h: f64) {
        self.cap = h;
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        let t_new = self
            .core
            .step(mode, t, t_end)
            .map_err(|what| SolveError::Integrator {
                t,
                steps: self.core.stats.steps,
                what,
                context: sys.describe(mode, t, y),
            })?;
        self.t_last = t_new;
        Ok(t_new)
    }

    fn y_new(&self) -> &[f64] {
        self.core.y()
    }

    /// The last step's interpolating polynomial.
    fn interpolate(&self, t: f64, out: &mut [f64]) -> bool {
        self.core.interpolate(self.t_last, t, out);
        true
    }

    /// The first root crossing in `(t, t_new]` on the last step's
    /// interpolant ([`locate_root`], to a bracket of 4 ulps).
    fn locate(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        _: &[f64],
        t_new: f64,
        g_a: &[f64],
        g_b: &[f64],
        out: &mut [f64],
    ) -> SolveResult<(usize, f64)> {
        let core = &mut self.core;
        let tol = interpolant_root_tol(t, t_new);
        let found = locate_root(g_a, g_b, (t, t_new), tol, 200, |s, g| {
            core.interpolate(t_new, s, out);
            sys.roots(mode, s, out, g);
            core.stats.root_evals += 1;
            Ok::<(), ()>(())
        });
        let (which, t_root) = found.unwrap_or_else(|()| unreachable!("interpolation cannot fail"));
        core.interpolate(t_new, t_root, out);
        Ok((which, t_root))
    }

    fn accept(&mut self, _: &S, _: &S::Mode, _: f64, _: &[f64]) {
        self.core.adapt();
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.core.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn proportional(rtol: f64, atol: f64, max_order: usize) -> (f64, f64) {
        NdfSettings {
            rtol,
            atol,
            max_order,
            tolerance_proportionality: true,
            ..NdfSettings::default()
        }
        .working_tolerances()
    }

    #[test]
    fn the_working_tolerances_follow_the_power_of_the_order() {
        // Off: the settings' own.
        let plain = NdfSettings {
            rtol: 1e-9,
            atol: 3e-12,
            ..NdfSettings::default()
        };
        assert_eq!(plain.working_tolerances(), (1e-9, 3e-12));
        // Unchanged at the anchor; `rtol^(6/5)` about it at order 5, with
        // atol / rtol kept.
        let (r, a) = proportional(PROPORTIONALITY_ANCHOR, 2e-6, 5);
        assert_relative_eq!(r, PROPORTIONALITY_ANCHOR, max_relative = 1e-14);
        assert_relative_eq!(a, 2e-6, max_relative = 1e-14);
        let (r, a) = proportional(1e-12, 1e-16, 5);
        assert_relative_eq!(r, 10f64.powf(-12.6), max_relative = 1e-12);
        assert_relative_eq!(a / r, 1e-4, max_relative = 1e-12);
        let (r, _) = proportional(1e-4, 1e-4, 5);
        assert_relative_eq!(r, 1e-3, max_relative = 1e-12);
        // Another anchor: unchanged there.
        let at_1e6 = NdfSettings {
            rtol: 1e-6,
            atol: 1e-6,
            tolerance_proportionality: true,
            proportionality_anchor: 1e-6,
            ..NdfSettings::default()
        };
        assert_relative_eq!(at_1e6.working_tolerances().0, 1e-6, max_relative = 1e-14);
        let bad = NdfSettings {
            proportionality_anchor: 0.0,
            ..at_1e6.clone()
        };
        assert!(bad.validate().is_err());
        // Tighten-only: unchanged above the anchor, the map below it.
        let tighten = |rtol: f64| {
            NdfSettings {
                rtol,
                atol: rtol,
                proportionality_max_loosening: 1.0,
                ..at_1e6.clone()
            }
            .working_tolerances()
        };
        assert_eq!(tighten(1e-3), (1e-3, 1e-3));
        assert_relative_eq!(tighten(1e-11).0, 1e-12, max_relative = 1e-12);
        let loose = NdfSettings {
            proportionality_max_loosening: 0.5,
            ..at_1e6.clone()
        };
        assert!(loose.validate().is_err());
        // Not above the ceiling, unless asked for.
        assert_relative_eq!(proportional(5e-3, 5e-3, 5).0, PROPORTIONALITY_CEILING);
        assert_relative_eq!(proportional(0.5, 0.5, 5).0, 0.5);
        // At order 2, the power 3/2.
        let (r, _) = proportional(1e-11, 1e-11, 2);
        assert_relative_eq!(r, 1e-12, max_relative = 1e-12);
        // Not below the floor, unless asked for.
        assert_relative_eq!(proportional(1e-12, 1e-12, 1).0, LOCAL_TOLERANCE_FLOOR);
        assert_relative_eq!(proportional(1e-15, 1e-15, 5).0, 1e-15);
    }
}
