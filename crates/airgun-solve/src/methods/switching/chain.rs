//! The native NDF where its step resolves a linear chain's fastest mode,
//! the modal scheme where it does not ([`ndf_modal`]).

use crate::error::{require_adaptive, SolveError, SolveResult};
use crate::hybrid::{integrate, HybridSystem, Limits, SolutionOf, Stats, Stepper};
use crate::methods::modal::{ModalSettings, ModalStepper};
use crate::methods::ndf::{NdfSettings, NdfStepper};
use crate::methods::switching::{SwitchTest, Switching};

/// Settings of [`ndf_modal`].
#[derive(Clone, Debug, PartialEq)]
pub struct NdfModalSettings {
    /// Relative tolerance of both methods. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance of both methods, in units of
    /// [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Largest first step, s; `None` (the default):
    /// [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span.
    pub h0: Option<f64>,
    /// Step-count cap, both methods' steps together. Default 10 million.
    pub max_steps: u64,
    /// When to switch, with `omega_max` of the chain as `|lambda|`. Default
    /// [`NdfModalSettings::TEST`].
    pub test: SwitchTest,
}

impl NdfModalSettings {
    /// The default test: every 25 accepted steps, to the modal scheme where
    /// the NDF's mean step has been at least `0.4 / omega_max` at two
    /// checks in a row (the NDF's step is then about where the chain's
    /// fastest mode holds it: from 0.25 to 0.8 / omega_max on the benchmark
    /// at 256 to 4096 elements, and the campaign's guns reach 0.6 at 40
    /// elements too, so this alone cannot tell whether the modal scheme
    /// pays); back at the first check where the modal scheme's mean step
    /// since the switch is at most `1.5 / omega_max` (its steps cost 2 to 5
    /// times the NDF's, `paper/NUMERICS.md` section 5), the next trial
    /// waiting four times as many checks ([`SwitchTest::trial`]).
    pub const TEST: SwitchTest = SwitchTest {
        check_every: 25,
        to_stiff: 0.4,
        to_non_stiff: 1.5,
        confirmations: 2,
        trial: true,
        handover: crate::methods::switching::Handover::Both,
    };

    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        self.test.validate_each()
    }
}

impl Default for NdfModalSettings {
    fn default() -> Self {
        let d = ModalSettings::default();
        Self {
            rtol: d.rtol,
            atol: d.atol,
            t_end: d.t_end,
            h0: d.h0,
            max_steps: d.max_steps,
            test: Self::TEST,
        }
    }
}

/// Integrate `sys` with the native NDF ([`crate::ndf`]) where its step
/// resolves the fastest mode of the system's linear chain and with the
/// modal scheme ([`crate::modal`]) where it does not, by the rule of
/// [`Switching`] with `|lambda|` the chain's highest frequency
/// ([`crate::LinearChain::omega_max`]). Both methods run at their default
/// settings and the same tolerances. `sys.linear_chain()` must be `Some`.
pub fn ndf_modal<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &NdfModalSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    settings.validate()?;
    let chain = sys.linear_chain().ok_or(SolveError::BadSetting {
        field: "integrator",
        value: f64::NAN,
        allowed: "a system with a linear chain (HybridSystem::linear_chain)",
    })?;
    let ndf = NdfSettings {
        rtol: settings.rtol,
        atol: settings.atol,
        t_end: settings.t_end,
        h0: settings.h0,
        max_steps: settings.max_steps,
        ..NdfSettings::default()
    };
    ndf.validate()?;
    let modal = ModalSettings {
        rtol: settings.rtol,
        atol: settings.atol,
        t_end: settings.t_end,
        h0: settings.h0,
        max_steps: settings.max_steps,
        ..ModalSettings::default()
    };
    modal.validate()?;
    let mut stepper = Switching::on_frequency(
        NdfStepper::new(sys, &ndf),
        Deferred {
            sys,
            settings: modal,
            stepper: None,
            none: Stats::default(),
        },
        settings.test,
        chain.omega_max(),
    );
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}

/// The modal stepper, built at its first restart (the first switch to it):
/// a run that never switches does not pay for the modes' tables and the
/// transform's plan (the benchmark at 40 elements).
struct Deferred<'a, S: HybridSystem> {
    sys: &'a S,
    settings: ModalSettings,
    stepper: Option<ModalStepper<'a, S>>,
    /// The counters before it is built.
    none: Stats,
}

impl<'a, S: HybridSystem> Deferred<'a, S> {
    /// The error of a call before the first restart ([`Switching`] makes
    /// none).
    fn unbuilt(t: f64) -> SolveError {
        SolveError::BadSetting {
            field: "ndf_modal",
            value: t,
            allowed: "a modal stepper restarted before it steps",
        }
    }

    /// The stepper, or the error of a call at `t` before it was built.
    fn built(&mut self, t: f64) -> SolveResult<&mut ModalStepper<'a, S>> {
        self.stepper.as_mut().ok_or_else(|| Self::unbuilt(t))
    }
}

impl<'a, S: HybridSystem> Stepper<S> for Deferred<'a, S> {
    fn restart(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        t_end: f64,
    ) -> SolveResult<()> {
        if self.stepper.is_none() {
            self.stepper = Some(ModalStepper::new(self.sys, &self.settings)?);
        }
        self.built(t)?.restart(sys, mode, t, y, t_end)
    }

    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        self.built(t)?.step(sys, mode, t, y, t_end)
    }

    fn y_new(&self) -> &[f64] {
        self.stepper.as_ref().map_or(&[], |m| m.y_new())
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        if let Some(m) = &mut self.stepper {
            m.take_y_new(y);
        }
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
        self.built(t)?.locate(sys, mode, t, y, t_new, g_a, g_b, out)
    }

    fn accept(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        if let Some(m) = &mut self.stepper {
            m.accept(sys, mode, t, y);
        }
    }

    fn limit_next_step(&mut self, h: f64) {
        if let Some(m) = &mut self.stepper {
            Stepper::<S>::limit_next_step(m, h);
        }
    }

    fn own_root(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        out: &mut [f64],
    ) -> Option<SolveResult<Option<(usize, f64)>>> {
        self.stepper.as_mut()?.own_root(sys, mode, t, y, out)
    }

    fn refused(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        (t, y): (f64, &[f64]),
        t_new: f64,
        what: String,
    ) -> SolveError {
        match &mut self.stepper {
            Some(m) => m.refused(sys, mode, (t, y), t_new, what),
            None => Self::unbuilt(t),
        }
    }

    fn checks_states(&self) -> bool {
        self.stepper.as_ref().is_some_and(|m| m.checks_states())
    }

    fn stats(&self) -> &Stats {
        self.stepper.as_ref().map_or(&self.none, |m| m.stats())
    }

    fn interpolate(&self, t: f64, out: &mut [f64]) -> bool {
        self.stepper.as_ref().is_some_and(|m| m.interpolate(t, out))
    }
}
