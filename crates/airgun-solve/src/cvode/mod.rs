//! SUNDIALS CVODE (variable-order BDF, orders 1-5, Newton) as a stepper of
//! the one event loop, behind the cargo feature `cvode`: the reference
//! integrator a numerical analyst would otherwise pick.
//!
//! CVODE comes from `sundials-sys`, which builds SUNDIALS 7 from the source
//! it bundles (CMake and libclang at build time). What CVODE gets from the
//! system:
//!
//! * the right-hand side (a non-finite value is a recoverable failure, so
//!   CVODE retries smaller);
//! * the analytic Jacobian through a linear-system function, so CVODE's own
//!   heuristics decide when it is evaluated again (every 50 steps, after a
//!   convergence failure, when `gamma` moved by more than 20%), and a direct
//!   linear solver wrapping the banded-plus-border factorisation
//!   ([`crate::ReducedFactor`]) behind an opaque matrix: the same linear
//!   algebra as the native NDF, so the comparison is between the methods;
//! * the root functions through `CVodeRootInit`, direction positive to
//!   negative: events are located by CVODE's own root finder;
//! * [`HybridSystem::positive_components`] as CVODE inequality constraints
//!   (`>= 0`): a step whose corrected state leaves the domain is retried
//!   smaller by CVODE itself;
//! * absolute tolerances `atol * scales` per component, and optionally
//!   ([`CvodeSettings::block_as_one_component`]) error weights through
//!   `CVodeWFtolerances` that hold the non-stiff block's error as a whole
//!   to the tolerance of one component.
//!
//! CVODE takes one internal step per [`crate::Stepper::step`] (`CV_ONE_STEP`, with
//! the stop time at `t_end`); after an event it is reinitialised at the
//! event (`CVodeReInit`, order 1, its own initial-step estimate) and its
//! counters are summed over the segments.

mod callbacks;
mod stepper;

pub use self::stepper::CvodeStepper;
use crate::error::{require, require_adaptive, SolveResult};
use crate::hybrid::{integrate, HybridSystem, Limits, SolutionOf};

/// Settings of [`cvode`].
#[derive(Clone, Debug, PartialEq)]
pub struct CvodeSettings {
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of [`HybridSystem::scales`]. Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// First step, s; `None` (the default): CVODE's own estimate.
    pub h0: Option<f64>,
    /// Highest BDF order, 1 to 5. Default 5.
    pub max_order: usize,
    /// CVODE's BDF stability-limit detection (`CVodeSetStabLimDet`), which
    /// lowers the order when it sees the step limited by stability near the
    /// imaginary axis. Default false (CVODE's default).
    pub stability_limit_detection: bool,
    /// CVODE's nonlinear convergence coefficient (`CVodeSetNonlinConvCoef`):
    /// Newton stops once its estimated error is below this fraction of the
    /// error test's tolerance. Default 0.1 (CVODE's); in (0, 1).
    pub newton_coefficient: f64,
    /// Evaluate the Jacobian and factor the Newton matrix at every step
    /// (`CVodeSetLSetupFrequency(1)`, `CVodeSetJacEvalFrequency(1)`) instead
    /// of CVODE's reuse (a new matrix every 20 steps or when `gamma` moved
    /// by 30%, a new Jacobian every 50). Default false (CVODE's).
    pub newton_matrix_every_step: bool,
    /// The most the second step of a run (and of every segment after an
    /// event) may grow over the first (`CVodeSetEtaMaxFirstStep`). Default
    /// 1e4 (CVODE's); > 1.
    pub first_step_growth: f64,
    /// Hold the error of the system's non-stiff block
    /// ([`HybridSystem::non_stiff_block`], the spring's interior on a gun)
    /// as a whole to the tolerance of one component: its error weights are
    /// multiplied by the square root of the block's size (through
    /// `CVodeWFtolerances`, weights `sqrt(n_b) / (rtol |y_i| + atol_i)`), so
    /// that the sum of its squared weighted errors, not each of them, is
    /// what counts like one component in CVODE's RMS norm, and the error the
    /// block may carry does not grow with its size. Default false (CVODE's
    /// plain weights `1 / (rtol |y_i| + atol_i)`).
    ///
    /// Why: on an undamped chain CVODE's step is held by the stability of
    /// orders 3 and 4 near the imaginary axis (the benchmark at 400
    /// elements and rtol = atol = 1e-5: 7877 steps, 5200 of them at order 3
    /// with the step fixed at 1.09e-6 s for 6 ms), and the chain's highest
    /// modes grow until the error test holds them. The energy they take is
    /// not in the ledger: the closure was +2.4e-3 of the initial energy
    /// (the second difference of the node velocities 4.6 m/s RMS against
    /// the reference's 1e-3 at 8 ms). With this weighting: 6.0e-6, in 8925
    /// steps. Maximum order 2 (A-stable) instead gave -3.4e-4 with a
    /// muzzle-velocity error of 1.6e-4; stability-limit detection 1.4e-3.
    pub block_as_one_component: bool,
    /// Step-count cap. Default 10 million.
    pub max_steps: u64,
}

impl Default for CvodeSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: None,
            max_order: 5,
            stability_limit_detection: false,
            newton_coefficient: 0.1,
            newton_matrix_every_step: false,
            first_step_growth: 1e4,
            block_as_one_component: false,
            max_steps: 10_000_000,
        }
    }
}

impl CvodeSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)?;
        require(
            "max_order",
            self.max_order as f64,
            "1 to 5",
            (1..=5).contains(&self.max_order),
        )?;
        require(
            "newton_coefficient",
            self.newton_coefficient,
            "> 0 and < 1",
            self.newton_coefficient > 0.0 && self.newton_coefficient < 1.0,
        )?;
        require(
            "first_step_growth",
            self.first_step_growth,
            "> 1",
            self.first_step_growth > 1.0,
        )
    }
}

/// Integrate `sys` with CVODE. `observe` is called with every accepted
/// state (after events are applied).
pub fn cvode<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &CvodeSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<SolutionOf<S>> {
    settings.validate()?;
    let limits = Limits {
        t_end: settings.t_end,
        max_steps: settings.max_steps,
    };
    let mut stepper = CvodeStepper::new(sys, mode0, settings)?;
    integrate(sys, &mut stepper, (t0, y0, mode0), &limits, observe)
}
