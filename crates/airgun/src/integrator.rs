//! The integrator catalogue: every method the workspace offers, its
//! settings as the airgun layer sets them, its name and one-line summary
//! ([`CATALOGUE`], read by the CLI, the study, the benches and the tests),
//! and the one place that runs it on the model ([`Integrator::run`]).

use crate::hybrid::Hybrid;
pub use crate::tolerance::{tsit45_tolerance, TSIT45_CEILING};
use airgun_model::{EventKind, Mode};
use airgun_solve::{
    adaptive, euler, modal, ndf, ndf_modal, partitioned, tsit45_ndf, AdaptiveSettings,
    EulerSettings, Formula, Handover, HybridSystem, LinearSolverKind, LogPositive, Method,
    ModalSettings, NdfModalSettings, NdfSettings, PartitionedSettings, Solution, SolveResult,
    SwitchTest, SwitchingSettings,
};

/// Integrator and its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    /// The paper's explicit Euler with a fixed step `dt` (s).
    Euler {
        /// Step, s.
        dt: f64,
    },
    /// An adaptive diffsol method with its tolerances and linear solver.
    ///
    /// The explicit Tsitouras 5(4) runs alone for its step limit; a shot
    /// that uses it up with its step held by stability (a stiff gun) is
    /// finished by the native NDF from the state reached, within as many
    /// steps again ([`airgun_solve::Handover::AfterBudget`]; the shot's
    /// `stiff_steps` and `switches` say so). Every shot that fits in the
    /// limit is Tsit45's alone, step for step. Tsit45 and that NDF run at
    /// [`tsit45_tolerance`] of `rtol` and `atol`, tighter above 1e-6.
    Adaptive {
        /// Method.
        method: Method,
        /// Linear solver of the implicit methods.
        linear_solver: LinearSolverKind,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
    },
    /// The native NDF/BDF of [`airgun_solve::ndf`] (orders 1-5, banded-plus-border
    /// Newton solves on plain slices).
    Ndf {
        /// NDF (`ode15s`) or plain BDF coefficients.
        formula: Formula,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
        /// Leave the spring interior out of the Newton matrix while the steps
        /// are short against its period ([`NdfSettings::non_stiff_rate`]);
        /// `false` keeps the full matrix (for comparisons). Default true.
        partial_newton: bool,
        /// Stability-limit detection at orders 3-5
        /// ([`NdfSettings::stability_limit_detection`]). Default false.
        stability_limit_detection: bool,
        /// Tolerance proportionality: the error test at `rtol min(1, (rtol /
        /// 1e-6)^(1/5))` ([`NdfSettings::tolerance_proportionality`], anchored
        /// at [`GUN_PROPORTIONALITY_ANCHOR`], tightening only:
        /// [`NdfSettings::proportionality_max_loosening`] = 1).
        /// Default false.
        tolerance_proportionality: bool,
    },
    /// The partitioned scheme of [`airgun_solve::partitioned`]: velocity
    /// Verlet for the spring, piston and pellet, L-stable SDIRK2 for the gas
    /// and the ledger, error control blind to the spring's interior.
    Partitioned {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
        /// Keep the spring interior in the error norm (for studies).
        monitor_spring: bool,
        /// Step cap as a fraction of the Verlet stability limit
        /// `2 / omega_max`, in (0, 1] (default
        /// [`PartitionedSettings::default`]'s 0.5).
        stability_safety: f64,
    },
    /// The modal scheme of [`airgun_solve::modal`]: the spring's interior
    /// exactly in its normal modes, the piston, gas and pellet by two-stage
    /// Radau IIA, steps independent of the element count. A gun whose spring
    /// interior is not a linear chain ([`airgun_model::Model::linear_spring`]:
    /// guide friction, a force table, a lumped spring) is integrated by the
    /// native NDF at the same tolerances instead.
    Modal {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
    },
    /// The native NDF where its step resolves the spring's highest mode and
    /// the modal scheme where it does not ([`airgun_solve::ndf_modal`]); the
    /// native NDF alone where the spring is not a linear chain.
    NdfModal {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
    },
    /// diffsol's Tsitouras 5(4), switching to the native NDF where its step
    /// is held by stability and back where the NDF's step is one it could
    /// take ([`airgun_solve::tsit45_ndf`], LSODA-style).
    Switching {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
    },
    /// SUNDIALS CVODE's BDF (orders 1-5) with the analytic Jacobian, the
    /// bordered linear solver and its own root finding
    /// ([`airgun_solve::cvode`]; cargo feature `cvode`).
    #[cfg(feature = "cvode")]
    Cvode {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
        /// CVODE's own defaults (`cvode-defaults`) instead of the gun's
        /// (`cvode`): [`GUN_CVODE_NEWTON_COEFFICIENT`] with the Newton matrix
        /// at every step, [`GUN_CVODE_FIRST_STEP_GROWTH`], and the spring's
        /// interior held as a whole to the tolerance of one component
        /// ([`airgun_solve::CvodeSettings::block_as_one_component`]: without
        /// it the spring's highest modes, which CVODE's orders 3 and 4 let
        /// grow at their stability limit, took +2.4e-3 of the initial energy
        /// on the benchmark at 400 elements and rtol = atol = 1e-5; with it
        /// 6.0e-6, in 13% more steps).
        defaults: bool,
    },
}

/// CVODE's nonlinear convergence coefficient on a gun
/// ([`airgun_solve::CvodeSettings::newton_coefficient`]), with the Newton
/// matrix evaluated at every step: 1e-3 (CVODE's default 0.1, with its
/// matrix reuse). At CVODE's defaults, guns whose gas sits near equal
/// pressures across the port (the breech's tiny volume, on the regularised
/// port law) hold a constant step of 1e-9 to 1e-8 s for tens of
/// milliseconds: the error estimate of the breech gas is Newton's residue,
/// not the truncation error, and does not fall with the step. The benchmark
/// at 1e-3 took 19,599 steps (492 with these settings); campaign gun 0 at
/// 1e-3, 2.09 million (321). Measured on 100 campaign guns at 40 and 10 at
/// 400 elements, five tolerances (550 shots): 67 used up 10^6 steps at the
/// defaults; none with these settings (coefficient 3e-2 alone: 1; 1e-2 with
/// a matrix every step: 6).
#[cfg(feature = "cvode")]
pub const GUN_CVODE_NEWTON_COEFFICIENT: f64 = 1e-3;

/// The most CVODE's second step may grow over its first on a gun
/// ([`airgun_solve::CvodeSettings::first_step_growth`]): 100 (CVODE's
/// default 1e4). CVODE restarts at order 1 after every event; a piston
/// released from rest with its net force just above the seal friction took
/// a first step of 8e-10 s and a second of 3.7e-6 s, over which the force
/// fell below the friction, and the linear interpolant of that step put the
/// reversal 1e-10 s into it, where the force still drives the piston on: the
/// same reversal 100 times in a row (5 of 550 campaign shots at 1e-2 and
/// 1e-3, 100 guns). With 100 (and 10) none.
#[cfg(feature = "cvode")]
pub const GUN_CVODE_FIRST_STEP_GROWTH: f64 = 100.0;

impl Integrator {
    /// A diffsol method with `linear_solver` at `rtol` and `atol`.
    pub fn adaptive(method: Method, linear_solver: LinearSolverKind, rtol: f64, atol: f64) -> Self {
        Integrator::Adaptive {
            method,
            linear_solver,
            rtol,
            atol,
        }
    }

    /// BDF with the bordered linear solver at `rtol = atol = tol`.
    pub fn bdf(tol: f64) -> Self {
        Self::adaptive(Method::Bdf, LinearSolverKind::Bordered, tol, tol)
    }

    /// The native NDF at `rtol = atol = tol`.
    pub fn ndf(tol: f64) -> Self {
        Self::native(Formula::Ndf, tol, tol)
    }

    /// The native NDF or BDF at `rtol` and `atol`, with the partial Newton
    /// matrix.
    pub fn native(formula: Formula, rtol: f64, atol: f64) -> Self {
        Integrator::Ndf {
            formula,
            rtol,
            atol,
            partial_newton: true,
            stability_limit_detection: false,
            tolerance_proportionality: false,
        }
    }

    /// The partitioned scheme at `rtol = atol = tol` with its default error
    /// norm and step cap.
    pub fn partitioned(tol: f64) -> Self {
        Integrator::Partitioned {
            rtol: tol,
            atol: tol,
            monitor_spring: false,
            stability_safety: PartitionedSettings::default().stability_safety,
        }
    }

    /// The same method at tolerances `rtol` and `atol` (explicit Euler,
    /// which has none, unchanged).
    pub fn with_tolerances(&self, rtol: f64, atol: f64) -> Self {
        let mut out = self.clone();
        match &mut out {
            Self::Euler { .. } => {}
            Self::Adaptive {
                rtol: r, atol: a, ..
            }
            | Self::Ndf {
                rtol: r, atol: a, ..
            }
            | Self::Partitioned {
                rtol: r, atol: a, ..
            }
            | Self::Modal { rtol: r, atol: a }
            | Self::NdfModal { rtol: r, atol: a }
            | Self::Switching { rtol: r, atol: a } => {
                *r = rtol;
                *a = atol;
            }
            #[cfg(feature = "cvode")]
            Self::Cvode {
                rtol: r, atol: a, ..
            } => {
                *r = rtol;
                *a = atol;
            }
        }
        out
    }

    /// The tolerances `(rtol, atol)`, `None` for explicit Euler.
    pub fn tolerances(&self) -> Option<(f64, f64)> {
        match *self {
            Self::Euler { .. } => None,
            Self::Adaptive { rtol, atol, .. }
            | Self::Ndf { rtol, atol, .. }
            | Self::Partitioned { rtol, atol, .. }
            | Self::Modal { rtol, atol }
            | Self::NdfModal { rtol, atol }
            | Self::Switching { rtol, atol } => Some((rtol, atol)),
            #[cfg(feature = "cvode")]
            Self::Cvode { rtol, atol, .. } => Some((rtol, atol)),
        }
    }

    /// A short human-readable description.
    pub fn describe(&self) -> String {
        match self {
            Integrator::Euler { dt } => format!("explicit Euler, dt = {dt:e} s"),
            Integrator::Modal { rtol, atol } => {
                format!("modal spring / Radau IIA, rtol = {rtol:e}, atol = {atol:e}")
            }
            Integrator::NdfModal { rtol, atol } => {
                format!("native NDF / modal where the spring is stiff, rtol = {rtol:e}, atol = {atol:e}")
            }
            Integrator::Switching { rtol, atol } => {
                format!("Tsit45 switching to the native NDF where stiff, rtol = {rtol:e}, atol = {atol:e}")
            }
            #[cfg(feature = "cvode")]
            Integrator::Cvode {
                rtol,
                atol,
                defaults,
            } => {
                let which = if *defaults { ", CVODE's defaults" } else { "" };
                format!("SUNDIALS CVODE BDF, rtol = {rtol:e}, atol = {atol:e}{which}")
            }
            Integrator::Ndf {
                formula,
                rtol,
                atol,
                partial_newton,
                stability_limit_detection,
                tolerance_proportionality,
            } => format!(
                "native {}, rtol = {rtol:e}, atol = {atol:e}{}{}{}",
                match formula {
                    Formula::Ndf => "NDF",
                    Formula::Bdf => "BDF",
                },
                if *partial_newton {
                    ""
                } else {
                    ", full Newton matrix"
                },
                if *stability_limit_detection {
                    ", stability-limit detection"
                } else {
                    ""
                },
                if *tolerance_proportionality {
                    ", tolerance proportionality"
                } else {
                    ""
                }
            ),
            Integrator::Partitioned {
                rtol,
                atol,
                monitor_spring,
                stability_safety,
            } => format!(
                "partitioned Verlet/SDIRK2, rtol = {rtol:e}, atol = {atol:e}, step cap {stability_safety} x 2/omega_max{}",
                if *monitor_spring {
                    ", spring interior monitored"
                } else {
                    ""
                }
            ),
            Integrator::Adaptive {
                method,
                linear_solver,
                rtol,
                atol,
            } => {
                let ls = if method.is_implicit() {
                    format!(", {linear_solver:?} linear solver").to_lowercase()
                } else {
                    String::new()
                };
                let local = |tol| match method {
                    Method::Tsit45 => tsit45_tolerance(tol),
                    _ => method.local_tolerance(tol),
                };
                let (lr, la) = (local(*rtol), local(*atol));
                let local = if (lr, la) == (*rtol, *atol) {
                    String::new()
                } else {
                    format!(" (run at {lr:.1e}, {la:.1e})")
                };
                format!("{method:?}, rtol = {rtol:e}, atol = {atol:e}{local}{ls}")
            }
        }
    }
}

/// The anchor of `ndf-prop`'s tolerance proportionality on a gun
/// ([`airgun_solve::NdfSettings::proportionality_anchor`]): 1e-6, where the
/// plain NDF's muzzle-velocity error is already 4-5 times rtol. The solver
/// crate's default, 1e-9, is calibrated on the stiff test set's endpoint
/// errors against CVODE's; on the benchmark it left 42 / 33 / 4.0 / 8.0 /
/// 15 / 5.6 / 4.9 times rtol from 1e-3 to 1e-9. Above the anchor the map
/// is not applied on a gun (it only tightens): loosened 4 times at 1e-3, it
/// left the 400-element campaign's median error at 1.1e-2 (11 x rtol),
/// where the plain test's is 1.9e-3.
pub const GUN_PROPORTIONALITY_ANCHOR: f64 = 1e-6;

/// Default Euler step, s: the benchmark muzzle velocity is converged to
/// better than 0.1% with it (see the README for the measurement).
pub const DEFAULT_EULER_DT: f64 = 2e-8;

/// Default relative tolerance: with [`DEFAULT_ATOL`] the benchmark muzzle
/// velocity is within 1e-6 of its converged value (the measured errors of
/// every integrator at this tolerance: `paper/NUMERICS.md` section 2,
/// written by `just study`).
pub const DEFAULT_RTOL: f64 = 1e-7;
/// Default absolute tolerance, in units of [`airgun_model::Model::scales`].
pub const DEFAULT_ATOL: f64 = 1e-7;

impl Default for Integrator {
    /// The native NDF ([`Integrator::ndf`]) at [`DEFAULT_RTOL`] and
    /// [`DEFAULT_ATOL`]: the fastest integrator at 1e-6 accuracy on the
    /// 40-element benchmark (`paper/NUMERICS.md`).
    fn default() -> Self {
        Self::native(Formula::Ndf, DEFAULT_RTOL, DEFAULT_ATOL)
    }
}

/// How the state is integrated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Formulation {
    /// The model's own variables (the default): the gas masses and energies
    /// themselves, whose linear balances (mass and energy moved between
    /// chamber, breech and the ledger) every linear multistep and
    /// Runge-Kutta method keeps exactly; a state with a negative gas mass
    /// or energy is a rejected step.
    #[default]
    Conservative,
    /// The gas masses and energies as logarithms ([`LogPositive`]): positive
    /// by construction and controlled relative to their size, but the linear
    /// balances are no longer kept by the method (the closure is about 100
    /// times larger at rtol 1e-7 on the benchmark, and loose tolerances
    /// give poor answers; see the README). For numerical studies.
    LogGas,
}

impl Integrator {
    /// Integrate the model from `(y0, mode0)` at t = 0 until `t_end` (s) or a
    /// terminal event, in at most `max_steps` steps (`None`: the method's
    /// default, 10^7), in `formulation`; `observe` sees every accepted state
    /// (in the model's variables).
    pub fn run(
        &self,
        sys: &Hybrid<'_>,
        (y0, mode0): (&[f64], Mode),
        (t_end, max_steps): (f64, Option<u64>),
        formulation: Formulation,
        mut observe: impl FnMut(f64, &[f64], &Mode),
    ) -> SolveResult<Solution<Mode, EventKind>> {
        match formulation {
            Formulation::Conservative => self.run_on(sys, (y0, mode0), (t_end, max_steps), observe),
            Formulation::LogGas => {
                let positive: Vec<usize> = sys
                    .positive_components()
                    .into_iter()
                    .filter(|&i| y0[i] > 0.0)
                    .collect();
                let w = LogPositive::new(sys, &positive);
                let mut z0 = vec![0.0; y0.len()];
                w.to_log(y0, &mut z0)
                    .expect("the components kept are positive");
                let mut y = vec![0.0; y0.len()];
                let obs = |t: f64, z: &[f64], m: &Mode| {
                    w.to_original(z, &mut y);
                    observe(t, &y, m);
                };
                let mut sol = self.run_on(&w, (&z0, mode0), (t_end, max_steps), obs)?;
                let z = sol.y.clone();
                w.to_original(&z, &mut sol.y);
                Ok(sol)
            }
        }
    }

    fn run_on<S: HybridSystem<Mode = Mode, Event = EventKind>>(
        &self,
        sys: &S,
        (y0, mode0): (&[f64], Mode),
        (t_end, max_steps): (f64, Option<u64>),
        observe: impl FnMut(f64, &[f64], &Mode),
    ) -> SolveResult<Solution<Mode, EventKind>> {
        if let Integrator::Modal { rtol, atol } | Integrator::NdfModal { rtol, atol } = *self {
            // Both need the spring's interior as a linear chain; without
            // one, the native NDF at the same tolerances.
            if sys.linear_chain().is_none() {
                let fallback = Integrator::native(Formula::Ndf, rtol, atol);
                return fallback.run_on(sys, (y0, mode0), (t_end, max_steps), observe);
            }
        }
        match *self {
            Integrator::Euler { dt } => {
                let s = EulerSettings {
                    dt,
                    t_end,
                    max_steps: max_steps.unwrap_or(EulerSettings::default().max_steps),
                };
                euler(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::Adaptive {
                method,
                linear_solver,
                rtol,
                atol,
            } => {
                let d = AdaptiveSettings::default();
                if method == Method::Tsit45 {
                    let budget = max_steps.unwrap_or(d.max_steps);
                    let s = SwitchingSettings {
                        rtol: tsit45_tolerance(rtol),
                        atol: tsit45_tolerance(atol),
                        t_end,
                        max_steps: budget.saturating_mul(2),
                        test: SwitchTest {
                            handover: Handover::AfterBudget(budget),
                            ..SwitchTest::default()
                        },
                        ..SwitchingSettings::default()
                    };
                    return tsit45_ndf(sys, 0.0, y0, mode0, &s, observe);
                }
                let s = AdaptiveSettings {
                    method,
                    linear_solver,
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    ..d
                };
                adaptive(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::Ndf {
                formula,
                rtol,
                atol,
                partial_newton,
                stability_limit_detection,
                tolerance_proportionality,
            } => {
                let d = NdfSettings::default();
                let s = NdfSettings {
                    formula,
                    rtol,
                    atol,
                    stability_limit_detection,
                    tolerance_proportionality,
                    proportionality_anchor: GUN_PROPORTIONALITY_ANCHOR,
                    proportionality_max_loosening: 1.0,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    non_stiff_rate: if partial_newton {
                        d.non_stiff_rate
                    } else {
                        0.0
                    },
                    ..d
                };
                ndf(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::Partitioned {
                rtol,
                atol,
                monitor_spring,
                stability_safety,
            } => {
                let d = PartitionedSettings::default();
                let s = PartitionedSettings {
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    monitor_all: monitor_spring,
                    stability_safety,
                    ..d
                };
                partitioned(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::Modal { rtol, atol } => {
                let d = ModalSettings::default();
                let s = ModalSettings {
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    ..d
                };
                modal(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::NdfModal { rtol, atol } => {
                let d = NdfModalSettings::default();
                let s = NdfModalSettings {
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    ..d
                };
                ndf_modal(sys, 0.0, y0, mode0, &s, observe)
            }
            Integrator::Switching { rtol, atol } => {
                let d = SwitchingSettings::default();
                let s = SwitchingSettings {
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(d.max_steps),
                    ..d
                };
                tsit45_ndf(sys, 0.0, y0, mode0, &s, observe)
            }
            #[cfg(feature = "cvode")]
            Integrator::Cvode {
                rtol,
                atol,
                defaults,
            } => {
                let d = airgun_solve::CvodeSettings::default();
                let base = if defaults {
                    d
                } else {
                    airgun_solve::CvodeSettings {
                        newton_coefficient: GUN_CVODE_NEWTON_COEFFICIENT,
                        newton_matrix_every_step: true,
                        first_step_growth: GUN_CVODE_FIRST_STEP_GROWTH,
                        block_as_one_component: true,
                        ..d
                    }
                };
                let s = airgun_solve::CvodeSettings {
                    rtol,
                    atol,
                    t_end,
                    max_steps: max_steps.unwrap_or(base.max_steps),
                    ..base
                };
                airgun_solve::cvode(sys, 0.0, y0, mode0, &s, observe)
            }
        }
    }
}

/// What a catalogue entry builds its integrator from: the options the
/// command line offers for every method (each method reads those it has).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance of the adaptive methods. Default [`DEFAULT_RTOL`].
    pub rtol: f64,
    /// Absolute tolerance, in units of [`airgun_model::Model::scales`].
    /// Default [`DEFAULT_ATOL`].
    pub atol: f64,
    /// Euler step, s. Default [`DEFAULT_EULER_DT`].
    pub dt: f64,
    /// Linear solver of diffsol's implicit methods. Default bordered.
    pub linear_solver: LinearSolverKind,
    /// Native NDF/BDF: leave the spring interior out of the Newton matrix
    /// while it may ([`Integrator::Ndf::partial_newton`]). Default true.
    pub partial_newton: bool,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            dt: DEFAULT_EULER_DT,
            linear_solver: LinearSolverKind::Bordered,
            partial_newton: true,
        }
    }
}

impl Options {
    /// The defaults with `rtol = atol = tol` and Euler step `dt = tol`
    /// (for studies that sweep one number per method).
    pub fn at(tol: f64) -> Self {
        Self {
            rtol: tol,
            atol: tol,
            dt: tol,
            ..Self::default()
        }
    }

    /// These options with another linear solver.
    pub fn with_linear_solver(self, linear_solver: LinearSolverKind) -> Self {
        Self {
            linear_solver,
            ..self
        }
    }
}

/// One method of the catalogue.
#[derive(Clone, Copy, Debug)]
pub struct Entry {
    /// Name on the command line (`--integrator`) and in the study.
    pub name: &'static str,
    /// One-line summary.
    pub summary: &'static str,
    /// Whether the method takes a linear solver ([`Options::linear_solver`]).
    pub takes_linear_solver: bool,
    /// The integrator with these options.
    pub build: fn(&Options) -> Integrator,
}

fn diffsol(method: Method, o: &Options) -> Integrator {
    Integrator::adaptive(method, o.linear_solver, o.rtol, o.atol)
}

fn native(formula: Formula, o: &Options) -> Integrator {
    native_with(formula, o, false, false)
}

/// The native NDF or BDF with its stability-limit detection or tolerance
/// proportionality.
fn native_with(
    formula: Formula,
    o: &Options,
    stability_limit_detection: bool,
    tolerance_proportionality: bool,
) -> Integrator {
    Integrator::Ndf {
        formula,
        rtol: o.rtol,
        atol: o.atol,
        partial_newton: o.partial_newton,
        stability_limit_detection,
        tolerance_proportionality,
    }
}

/// Every integrator of the workspace, in the order the CLI lists them
/// (`cvode` with the cargo feature `cvode`).
pub const CATALOGUE: &[Entry] = &[
    Entry {
        name: "euler",
        summary: "The paper's explicit Euler with a fixed step (--dt)",
        takes_linear_solver: false,
        build: |o| Integrator::Euler { dt: o.dt },
    },
    Entry {
        name: "bdf",
        summary: "Variable-order BDF (diffsol), implicit",
        takes_linear_solver: true,
        build: |o| diffsol(Method::Bdf, o),
    },
    Entry {
        name: "trbdf2",
        summary: "TR-BDF2 (diffsol), implicit, 2nd order",
        takes_linear_solver: true,
        build: |o| diffsol(Method::TrBdf2, o),
    },
    Entry {
        name: "esdirk34",
        summary: "ESDIRK34 (diffsol), implicit, 3rd order",
        takes_linear_solver: true,
        build: |o| diffsol(Method::Esdirk34, o),
    },
    Entry {
        name: "tsit45",
        summary: "Tsitouras 5(4) (diffsol), explicit; a stiff gun that uses up its step limit \
                  is finished by the native NDF",
        takes_linear_solver: false,
        build: |o| diffsol(Method::Tsit45, o),
    },
    Entry {
        name: "tsit45-ndf",
        summary: "Tsitouras 5(4) (diffsol), switching to the native NDF where its step is held \
                  by stability and back where it is not (LSODA-style; h |lambda| by power \
                  iteration on the Jacobian every 25 steps)",
        takes_linear_solver: false,
        build: |o| Integrator::Switching {
            rtol: o.rtol,
            atol: o.atol,
        },
    },
    Entry {
        name: "partitioned",
        summary: "Partitioned: velocity Verlet for spring, piston and pellet, L-stable SDIRK2 \
                  for the gas; error control blind to the spring's interior",
        takes_linear_solver: false,
        build: |o| Integrator::Partitioned {
            rtol: o.rtol,
            atol: o.atol,
            monitor_spring: false,
            stability_safety: PartitionedSettings::default().stability_safety,
        },
    },
    Entry {
        name: "ndf",
        summary: "Native NDF (ode15s formulas, orders 1-5) on the bordered solver, implicit",
        takes_linear_solver: false,
        build: |o| native(Formula::Ndf, o),
    },
    Entry {
        name: "ndf-stald",
        summary: "Native NDF with stability-limit detection (order 2 where orders 3-5 are held \
                  by undamped modes)",
        takes_linear_solver: false,
        build: |o| native_with(Formula::Ndf, o, true, false),
    },
    Entry {
        name: "ndf-prop",
        summary: "Native NDF with tolerance proportionality (global error following rtol; \
                  error test at rtol (rtol / 1e-6)^(1/5) below 1e-6, at rtol above)",
        takes_linear_solver: false,
        build: |o| native_with(Formula::Ndf, o, false, true),
    },
    Entry {
        name: "native-bdf",
        summary: "Native BDF (orders 1-5) on the bordered solver, implicit",
        takes_linear_solver: false,
        build: |o| native(Formula::Bdf, o),
    },
    Entry {
        name: "modal",
        summary: "Modal: the spring's interior exact in its normal modes, piston, gas and pellet \
                  by two-stage Radau IIA; steps independent of the element count (the NDF where \
                  the spring is not a linear chain)",
        takes_linear_solver: false,
        build: |o| Integrator::Modal {
            rtol: o.rtol,
            atol: o.atol,
        },
    },
    Entry {
        name: "ndf-modal",
        summary: "The native NDF where its step resolves the spring's highest mode, the modal \
                  scheme where it does not (switching on the mean step times omega_max: to modal \
                  at 0.4, back at 0.2)",
        takes_linear_solver: false,
        build: |o| Integrator::NdfModal {
            rtol: o.rtol,
            atol: o.atol,
        },
    },
    #[cfg(feature = "cvode")]
    Entry {
        name: "cvode",
        summary: "SUNDIALS CVODE BDF (orders 1-5) with the analytic Jacobian on the bordered \
                  solver and its own root finding, implicit (reference); Newton to 1e-3 of the \
                  tolerance with a new matrix every step, second step at most 100 x the first, the \
                  spring's interior held as a whole to one component's tolerance",
        takes_linear_solver: false,
        build: |o| Integrator::Cvode {
            rtol: o.rtol,
            atol: o.atol,
            defaults: false,
        },
    },
    #[cfg(feature = "cvode")]
    Entry {
        name: "cvode-defaults",
        summary: "cvode with CVODE's own defaults (Newton coefficient 0.1, matrix reuse, second \
                  step up to 1e4 x the first, plain error weights): stalls at steps of 1e-9 s on \
                  guns whose gas sits near equal pressures",
        takes_linear_solver: false,
        build: |o| Integrator::Cvode {
            rtol: o.rtol,
            atol: o.atol,
            defaults: true,
        },
    },
];

/// The catalogue entry called `name`.
pub fn entry(name: &str) -> Option<&'static Entry> {
    CATALOGUE.iter().find(|e| e.name == name)
}
