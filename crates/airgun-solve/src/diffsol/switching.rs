//! Tsitouras 5(4) switching to the native NDF where the problem is stiff
//! ([`tsit45_ndf`]; the switching rule is [`crate::Switching`]'s).

use super::{problem, AdaptiveSettings, DiffsolStepper, Method};
use crate::error::{require_adaptive, SolveResult};
use crate::hybrid::{integrate, HybridSystem, Limits, SolutionOf};
use crate::methods::ndf::{NdfSettings, NdfStepper};
use crate::methods::switching::{SwitchTest, Switching};
use ::diffsol::NalgebraMat;

/// Settings of [`tsit45_ndf`].
#[derive(Clone, Debug, PartialEq)]
pub struct SwitchingSettings {
    /// Relative tolerance of both methods. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance of both methods, in units of
    /// [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Largest first step, s (of each method's first step); `None` (the
    /// default): [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span.
    pub h0: Option<f64>,
    /// Step-count cap, both methods' steps together. Default 10 million.
    pub max_steps: u64,
    /// When to switch. Default [`SwitchTest::default`].
    pub test: SwitchTest,
}

impl Default for SwitchingSettings {
    fn default() -> Self {
        let d = AdaptiveSettings::default();
        Self {
            rtol: d.rtol,
            atol: d.atol,
            t_end: d.t_end,
            h0: d.h0,
            max_steps: d.max_steps,
            test: SwitchTest::default(),
        }
    }
}

impl SwitchingSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        self.test.validate()
    }
}

/// Integrate `sys` with diffsol's Tsitouras 5(4), switching to the native
/// NDF ([`crate::ndf`], default settings at the same tolerances) where the
/// explicit method's step is held by its stability and back where the
/// NDF's step is one the explicit method could take
/// ([`crate::Switching`]). The counters are both methods' together;
/// [`crate::Stats::stiff_steps`] are the NDF's steps and
/// [`crate::Stats::switches`] the changes of method.
pub fn tsit45_ndf<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &SwitchingSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    settings.validate()?;
    let explicit = AdaptiveSettings {
        method: Method::Tsit45,
        rtol: settings.rtol,
        atol: settings.atol,
        t_end: settings.t_end,
        h0: settings.h0,
        max_steps: settings.max_steps,
        ..AdaptiveSettings::default()
    };
    let implicit = NdfSettings {
        rtol: settings.rtol,
        atol: settings.atol,
        t_end: settings.t_end,
        h0: settings.h0,
        max_steps: settings.max_steps,
        ..NdfSettings::default()
    };
    implicit.validate()?;
    // On nalgebra vectors, as [`crate::adaptive`] runs Tsit45.
    let p = problem::<S, NalgebraMat<f64>>(sys, t0, y0, mode0, &explicit)?;
    let solver = p.tsit45().map_err(|e| super::diffsol_err(t0, 0, e))?;
    let mut stepper = Switching::new(
        sys,
        DiffsolStepper::new(&p, solver),
        NdfStepper::new(sys, &implicit),
        settings.test,
    );
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::switching::Handover;
    use crate::{adaptive, Ode, SolveError};
    use approx::assert_relative_eq;

    /// `y' = -lambda(t) (y - cos t) - sin t`, whose solution from `y(0) = 1`
    /// is `cos t` whatever `lambda`.
    fn relaxation<'a>(lambda: impl Fn(f64) -> f64 + 'a) -> Ode<'a> {
        Ode::new(1, move |t, y, dy| {
            dy[0] = -lambda(t) * (y[0] - t.cos()) - t.sin()
        })
        .with_pattern(vec![(0, 0)])
    }

    /// Tsit45 alone on `ode` from `y(0) = 1` at rtol = atol = `rtol`.
    fn plain_tsit45<'a>(ode: &Ode<'a>, rtol: f64, t_end: f64) -> SolutionOf<Ode<'a>> {
        let alone = AdaptiveSettings {
            method: Method::Tsit45,
            rtol,
            atol: rtol,
            t_end,
            ..AdaptiveSettings::default()
        };
        adaptive(ode, 0.0, &[1.0], (), &alone, |_, _, _| {}).unwrap()
    }

    fn settings(rtol: f64, t_end: f64) -> SwitchingSettings {
        SwitchingSettings {
            rtol,
            atol: rtol,
            t_end,
            ..SwitchingSettings::default()
        }
    }

    #[test]
    fn a_stiff_problem_goes_to_the_ndf_and_takes_its_steps() {
        let ode = relaxation(|_| 1e5);
        let s = settings(1e-6, 10.0);
        let sol = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
        assert_relative_eq!(sol.y[0], 10f64.cos(), epsilon = 1e-5);
        assert_eq!(sol.stats.switches, 1, "{:?}", sol.stats);
        // Tsit45 alone needs about 10 lambda / 3.5 = 3e5 steps here.
        let plain = plain_tsit45(&ode, 1e-6, 10.0);
        // Where Tsit45's controller holds the step on a stiff problem: the
        // mean h lambda, against the threshold of 0.6.
        let h_lambda = 10.0 / plain.stats.steps as f64 * 1e5;
        assert!((2.5..3.6).contains(&h_lambda), "h lambda = {h_lambda}");
        assert!(sol.stats.steps < 2000, "{:?}", sol.stats);
        assert!(sol.stats.stiff_steps > sol.stats.steps / 2);
    }

    #[test]
    fn a_non_stiff_problem_stays_with_tsit45_step_for_step() {
        let ode = relaxation(|_| 1.0);
        let s = settings(1e-8, 10.0);
        let sol = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
        let plain = plain_tsit45(&ode, 1e-8, 10.0);
        assert_eq!(sol.stats.switches, 0);
        assert_eq!(sol.stats.stiff_steps, 0);
        assert_eq!(sol.stats.steps, plain.stats.steps);
        assert_eq!(sol.y, plain.y);
    }

    #[test]
    fn a_problem_that_relaxes_goes_back_to_tsit45() {
        // lambda falls from 1e5 to 1e5 e^-20 = 2e-4 over [0, 2], then
        // on to 10 non-stiff.
        let ode = relaxation(|t| 1e5 * (-10.0 * t).exp());
        let s = settings(1e-7, 10.0);
        let sol = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
        assert_relative_eq!(sol.y[0], 10f64.cos(), epsilon = 1e-5);
        assert_eq!(sol.stats.switches, 2, "{:?}", sol.stats);
        assert!(sol.stats.stiff_steps > 0 && sol.stats.stiff_steps < sol.stats.steps);
    }

    fn fallback(rtol: f64, t_end: f64, budget: u64) -> SwitchingSettings {
        SwitchingSettings {
            max_steps: 2 * budget,
            test: SwitchTest {
                handover: Handover::AfterBudget(budget),
                ..SwitchTest::default()
            },
            ..settings(rtol, t_end)
        }
    }

    #[test]
    fn a_fallback_hands_a_stiff_run_to_the_ndf_only_once_the_budget_is_used() {
        let ode = relaxation(|_| 1e5);
        // Tsit45 alone needs about 3e5 steps; a budget of 2000.
        let s = fallback(1e-6, 10.0, 2000);
        let sol = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
        assert_relative_eq!(sol.y[0], 10f64.cos(), epsilon = 1e-5);
        assert_eq!(sol.stats.switches, 1, "{:?}", sol.stats);
        let explicit = sol.stats.steps - sol.stats.stiff_steps;
        // The budget, then the test's two windows of 25 steps.
        assert!((2000..=2075).contains(&explicit), "{:?}", sol.stats);
        assert!(sol.stats.stiff_steps < 2000, "{:?}", sol.stats);
        // Only the checks after the budget evaluate Jacobians for the test.
        assert!(sol.stats.jacobian_evals < 100, "{:?}", sol.stats);
    }

    #[test]
    fn a_fallback_within_its_budget_is_tsit45_step_for_step() {
        let ode = relaxation(|_| 1e3);
        let s = fallback(1e-6, 1.0, 100_000);
        let sol = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
        let plain = plain_tsit45(&ode, 1e-6, 1.0);
        assert!(plain.stats.steps > 100, "{:?}", plain.stats);
        assert_eq!(sol.stats.switches, 0);
        assert_eq!(sol.stats.jacobian_evals, 0);
        assert_eq!(sol.stats.steps, plain.stats.steps);
        assert_eq!(sol.y, plain.y);
    }

    #[test]
    fn a_fallback_not_held_by_stability_ends_at_its_budget() {
        // Non-stiff, but too long for 200 steps: the NDF would need as many.
        let ode = relaxation(|_| 1.0);
        let s = fallback(1e-10, 100.0, 200);
        let e = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap_err();
        assert!(
            matches!(e, SolveError::StepLimit { max_steps: 200, .. }),
            "{e}"
        );
    }

    #[test]
    fn a_bad_test_setting_is_refused_by_name() {
        let ode = relaxation(|_| 1.0);
        let mut s = settings(1e-6, 1.0);
        s.test.to_non_stiff = 3.0;
        let e = tsit45_ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap_err();
        assert!(e.to_string().contains("to_non_stiff"), "{e}");
    }
}
