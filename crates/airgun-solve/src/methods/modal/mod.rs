//! A modal integrator for systems that contain a long uniform linear chain
//! ([`crate::LinearChain`], the finite-element spring) coupled through its
//! last node to a small stiff rest (piston, gas, pellet).
//!
//! The chain's interior is advanced **exactly** in its normal modes (a
//! discrete sine transform of type I, by one complex FFT for positions and
//! velocities together, `rustfft`), driven by the motion of its end; the
//! rest, the end included, by the two-stage Radau IIA collocation method
//! (order 3, stage order 2, L-stable, stiffly accurate; nodes `h/3` and `h`).
//! The end moves on its collocation polynomial, the quadratic through its
//! positions at `0`, `h/3` and `h`; the modes' response to it is exact, and
//! the chain's last node, which the rest reads, is the affine function of
//! the two stage positions that the modes give, so the simplified Newton
//! iteration on both stages of the rest (a dense system of twice the rest's
//! size, with the Jacobian of the step's start) carries the chain's reaction
//! in full. Newton starts from the last step's collocation polynomial,
//! extrapolated; the Jacobian is kept across steps while Newton contracts
//! fast, and the components no equation reads (the ledger) are split off
//! the Newton matrix exactly, so only the coupled block is factorised. No
//! step restriction comes from the chain: the step is set
//! by the rest's error alone and does not grow with the number of nodes
//! (`paper/NUMERICS.md` section 5 measures it from 10 to 10,000 nodes); a
//! step costs `O(N log N)` (the
//! transform for the physical state at its end) plus `O(N)` per node of the
//! collocation.
//!
//! **Error control.** The embedded order-2 estimate
//! `h (f_0 / 2 - 3 k_1 / 4 + k_2 / 4)` on every component of the rest,
//! filtered through `(I - h J / 3)^-1` (so that the stiff gas's transients
//! do not count as error, as in Hairer and Wanner's RADAU5), in the weighted
//! RMS norm of `atol * scales + rtol |y|`, exponent 1/3. The chain's
//! interior is not in the norm: it is exact for the end motion the rest
//! gives. Steps are taken on the ladder `2^(j/4)` s, so the modal
//! coefficients of a step size (`O(N)` sines, cosines and short power
//! series) are computed once and kept for the last few sizes, except the
//! last step to the final time.
//!
//! Events are located by Illinois iteration on the fraction of the step,
//! re-taking the step from its start, to a relative bracket of 1e-10.

mod modes;
mod step;

use self::step::ModalRadau;
use super::one_step::{locate_by_restepping, Control};
use crate::error::{require, require_adaptive, SolveError, SolveResult};
use crate::hybrid::{
    first_step_bound, integrate, HybridSystem, Limits, SolutionOf, Stats, Stepper,
};

/// Settings of the modal integrator.
#[derive(Clone, Debug, PartialEq)]
pub struct ModalSettings {
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Initial step, s; `None` (the default) is
    /// [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span.
    pub h0: Option<f64>,
    /// Newton stops when the weighted update falls below this fraction of
    /// the error tolerance. Default 0.03.
    pub newton_tol: f64,
    /// Step-count cap. Default 10 million.
    pub max_steps: u64,
}

impl Default for ModalSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: None,
            newton_tol: 0.03,
            max_steps: 10_000_000,
        }
    }
}

impl ModalSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        require(
            "newton_tol",
            self.newton_tol,
            "> 0 and < 1",
            self.newton_tol > 0.0 && self.newton_tol < 1.0,
        )
    }
}

/// Integrate `sys` with the modal scheme.
///
/// `sys.linear_chain()` must be `Some`. `observe` is called with every
/// accepted state (after events are applied).
pub fn modal<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &ModalSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    let mut stepper = ModalStepper::new(sys, settings)?;
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}

/// The step on the ladder `2^(j/4)` s at or below `h`.
fn on_ladder(h: f64) -> f64 {
    ((4.0 * h.log2()).floor() * 0.25).exp2()
}

/// The modal scheme as a [`Stepper`]: step-size control around the Radau
/// IIA step with the exact chain (`step.rs`), events located by re-stepping.
pub struct ModalStepper<'a, S: HybridSystem> {
    st: ModalRadau<'a, S>,
    ctl: Control,
    h0: Option<f64>,
    started: bool,
    y_new: Vec<f64>,
}

/// Exponent of the error norm in the step-size choice.
const EXPONENT: f64 = 1.0 / 3.0;
/// The last step is stretched to the final time if it would otherwise leave
/// less than a quarter step.
const STRETCH: f64 = 1.25;

impl<'a, S: HybridSystem> ModalStepper<'a, S> {
    /// A stepper for `sys` (which must provide a [`crate::LinearChain`]) with
    /// `settings`.
    pub fn new(sys: &'a S, settings: &ModalSettings) -> SolveResult<Self> {
        settings.validate()?;
        let chain = sys.linear_chain().ok_or(SolveError::BadSetting {
            field: "integrator",
            value: f64::NAN,
            allowed: "a system with a linear chain (HybridSystem::linear_chain)",
        })?;
        let ok = !chain.pos.is_empty()
            && chain.pos.len() == chain.vel.len()
            && chain.mass > 0.0
            && chain.stiffness > 0.0;
        require(
            "linear_chain.nodes",
            chain.pos.len() as f64,
            ">= 1 node with positive mass and stiffness",
            ok,
        )?;
        Ok(Self {
            st: ModalRadau::new(sys, &chain, settings),
            ctl: Control::new(f64::INFINITY, EXPONENT, on_ladder, STRETCH),
            h0: settings.h0,
            started: false,
            y_new: vec![0.0; sys.dim()],
        })
    }
}

impl<S: HybridSystem> Stepper<S> for ModalStepper<'_, S> {
    /// The chain's modes from `y`, the derivative of the rest there.
    fn restart(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<()> {
        if !self.started {
            self.started = true;
            self.ctl.start(first_step_bound(self.h0, t, t_end));
        }
        self.st.start_step(mode, t, y, true);
        Ok(())
    }

    fn limit_next_step(&mut self, h: f64) {
        self.ctl.limit(h);
    }

    /// The last step lands on the final time (off the ladder).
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

    /// The modes at the step's end become its successor's start.
    fn accept(&mut self, _: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        self.st.start_step(mode, t, y, false);
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.st.stats
    }
}
