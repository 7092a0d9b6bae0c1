//! Adaptive integrators from diffsol (BDF, TR-BDF2, ESDIRK34, Tsit45) driving
//! the same hybrid event logic as the fixed-step Euler.
//!
//! The driver steps the solver; on a root it moves the state back to the root
//! time, lets the system edit the state and switch its mode, recomputes the
//! derivative and continues with the same solver object (diffsol restarts its
//! history because the state was modified). Root functions are gated by mode
//! by the system itself; only crossings from positive to non-positive count.

use crate::bordered::BorderedLu;
use crate::diffsol_eqn::HybridEqn;
use crate::driver::{apply_event, check_state};
use crate::error::{require_adaptive, SolveError, SolveResult};
use crate::jac_matrix::JacMatrix;
use crate::system::{HybridSystem, Solution, Stats, StopReason};
use diffsol::{
    FaerSparseLU, FaerSparseMat, LinearSolver, NalgebraLU, NalgebraMat, OdeBuilder,
    OdeSolverMethod, OdeSolverStopReason, Vector,
};
use std::time::Instant;

/// An adaptive integration method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Variable-order BDF (orders 1-5), implicit.
    Bdf,
    /// TR-BDF2, a 2nd-order L-stable ESDIRK.
    TrBdf2,
    /// ESDIRK34, a 3rd-order L-stable ESDIRK with 4 stages.
    Esdirk34,
    /// Tsitouras 5(4), explicit.
    Tsit45,
}

impl Method {
    /// Whether the method solves linear systems.
    pub fn is_implicit(self) -> bool {
        !matches!(self, Method::Tsit45)
    }
}

/// Linear solver and Jacobian storage of the implicit methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinearSolverKind {
    /// nalgebra dense matrix and LU (diffsol's default for dense problems).
    Dense,
    /// faer sparse matrix and sparse LU (diffsol's default for sparse problems).
    Sparse,
    /// faer sparse matrix, banded LU of the leading block plus a dense Schur
    /// complement for the border ([`BorderedLu`]).
    Bordered,
}

/// Settings of the adaptive integrators.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveSettings {
    /// Method. Default BDF.
    pub method: Method,
    /// Linear solver for implicit methods. Default bordered.
    pub linear_solver: LinearSolverKind,
    /// Relative tolerance. Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of the system's component scales
    /// ([`HybridSystem::scales`]). Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Initial step, s. Default 1e-7.
    pub h0: f64,
    /// Step-count cap (diffsol's default of 5000 is far too low). Default 10 million.
    pub max_steps: usize,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        Self {
            method: Method::Bdf,
            linear_solver: LinearSolverKind::Bordered,
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: 1e-7,
            max_steps: 10_000_000,
        }
    }
}

impl AdaptiveSettings {
    /// Check the settings.
    pub fn validate(&self) -> SolveResult<()> {
        require_adaptive(self.rtol, self.atol, self.t_end, self.h0)
    }
}

fn diffsol_err(t: f64, steps: u64, e: impl std::fmt::Display) -> SolveError {
    SolveError::Integrator {
        t,
        steps,
        what: e.to_string(),
        context: "at the start".into(),
    }
}

/// Integrate `sys` with an adaptive method.
pub fn adaptive<S: HybridSystem>(
    sys: &S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &AdaptiveSettings,
    observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<Solution<S::Mode>> {
    settings.validate()?;
    use LinearSolverKind as K;
    if !settings.method.is_implicit() {
        // No linear solver: run on nalgebra vectors (diffsol's explicit RK fails
        // at t = 0 on faer vectors in 0.19; see the README's notes).
        return run_dense::<S, NalgebraLU<f64>>(sys, t0, y0, mode0, settings, observe);
    }
    match settings.linear_solver {
        K::Dense => run_dense::<S, NalgebraLU<f64>>(sys, t0, y0, mode0, settings, observe),
        K::Sparse => run_sparse::<S, FaerSparseLU<f64>>(sys, t0, y0, mode0, settings, observe),
        K::Bordered => run_sparse::<S, BorderedLu>(sys, t0, y0, mode0, settings, observe),
    }
}

macro_rules! runner {
    ($name:ident, $mat:ty) => {
        fn $name<S, LS>(
            sys: &S,
            t0: f64,
            y0: &[f64],
            mode0: S::Mode,
            settings: &AdaptiveSettings,
            observe: impl FnMut(f64, &[f64], &S::Mode),
        ) -> SolveResult<Solution<S::Mode>>
        where
            S: HybridSystem,
            LS: LinearSolver<$mat>,
        {
            let start = Instant::now();
            let eqn = HybridEqn::<S, $mat>::new(sys, y0, mode0);
            let atol: Vec<f64> = sys.scales().iter().map(|s| s * settings.atol).collect();
            let mut problem = OdeBuilder::<$mat>::new()
                .rtol(settings.rtol)
                .atol(atol)
                .t0(t0)
                .h0(settings.h0)
                .build_from_eqn(eqn)
                .map_err(|e| diffsol_err(t0, 0, e))?;
            problem.ode_options.max_number_timesteps = settings.max_steps;
            let mut sol = match settings.method {
                Method::Bdf => {
                    let s = problem.bdf::<LS>().map_err(|e| diffsol_err(t0, 0, e))?;
                    drive(&problem, s, settings, observe)?
                }
                Method::TrBdf2 => {
                    let s = problem.tr_bdf2::<LS>().map_err(|e| diffsol_err(t0, 0, e))?;
                    drive(&problem, s, settings, observe)?
                }
                Method::Esdirk34 => {
                    let s = problem
                        .esdirk34::<LS>()
                        .map_err(|e| diffsol_err(t0, 0, e))?;
                    drive(&problem, s, settings, observe)?
                }
                Method::Tsit45 => {
                    let s = problem.tsit45().map_err(|e| diffsol_err(t0, 0, e))?;
                    drive(&problem, s, settings, observe)?
                }
            };
            sol.stats.rhs_evals = problem.eqn.rhs_evals.get();
            sol.stats.jacobian_evals = problem.eqn.jac_evals.get();
            sol.stats.wall_time_s = start.elapsed().as_secs_f64();
            Ok(sol)
        }
    };
}

runner!(run_dense, NalgebraMat<f64>);
runner!(run_sparse, FaerSparseMat<f64>);

fn drive<'a, S, M, Solver>(
    problem: &'a diffsol::OdeSolverProblem<HybridEqn<'a, S, M>>,
    mut solver: Solver,
    settings: &AdaptiveSettings,
    mut observe: impl FnMut(f64, &[f64], &S::Mode),
) -> SolveResult<Solution<S::Mode>>
where
    S: HybridSystem,
    M: JacMatrix,
    Solver: OdeSolverMethod<'a, HybridEqn<'a, S, M>>,
{
    let eqn = &problem.eqn;
    let sys = eqn.sys;
    let nr = sys.num_roots();
    let mut mode = eqn.mode.get();
    let mut events = Vec::new();
    let mut g_prev = vec![0.0; nr];
    let mut y = solver.state().y.clone_as_vec();
    let mut dy = vec![0.0; y.len()];
    let mut y_prev = y.clone();
    observe(solver.state().t, &y, &mode);
    let steps = |s: &Solver| s.get_statistics().number_of_steps as u64;
    solver
        .set_stop_time(settings.t_end)
        .map_err(|e| diffsol_err(solver.state().t, 0, e))?;
    let stop = loop {
        let reason = solver.step().map_err(|e| SolveError::Integrator {
            t: solver.state().t,
            steps: steps(&solver),
            what: e.to_string(),
            context: format!(
                "last accepted state: {}",
                sys.describe(&mode, solver.state().t, &y_prev)
            ),
        })?;
        match reason {
            OdeSolverStopReason::InternalTimestep | OdeSolverStopReason::TstopReached => {
                let t = solver.state().t;
                y = solver.state().y.clone_as_vec();
                check_state(sys, &mode, t, &y, steps(&solver))?;
                observe(t, &y, &mode);
                y_prev.copy_from_slice(&y);
                if reason == OdeSolverStopReason::TstopReached {
                    break StopReason::TimeLimit;
                }
            }
            OdeSolverStopReason::RootFound(t_root, which) => {
                sys.roots(&mode, t_root, &y_prev, &mut g_prev);
                if g_prev[which] <= 0.0 {
                    // A crossing from below: not an event of this mode. Accept the step.
                    let t = solver.state().t;
                    y = solver.state().y.clone_as_vec();
                    observe(t, &y, &mode);
                    y_prev.copy_from_slice(&y);
                    continue;
                }
                solver
                    .state_mut_back(t_root)
                    .map_err(|e| diffsol_err(t_root, steps(&solver), e))?;
                y = solver.state().y.clone_as_vec();
                let terminal = apply_event(sys, &mut mode, which, t_root, &mut y, &mut events)?;
                eqn.mode.set(mode);
                if let Some(label) = terminal {
                    observe(t_root, &y, &mode);
                    break StopReason::Terminal(label);
                }
                sys.rhs(&mode, t_root, &y, &mut dy);
                {
                    let st = solver.state_mut();
                    let ctx = st.y.context().clone();
                    st.y.copy_from(&M::V::from_slice(&y, ctx.clone()));
                    st.dy.copy_from(&M::V::from_slice(&dy, ctx));
                }
                observe(t_root, &y, &mode);
                y_prev.copy_from_slice(&y);
            }
        }
    };
    let st = solver.get_statistics();
    let stats = Stats {
        steps: st.number_of_steps as u64,
        rejected_steps: st.number_of_error_test_failures as u64,
        rhs_evals: 0,
        jacobian_evals: 0,
        factorisations: st.number_of_linear_solver_setups as u64,
        newton_iterations: st.number_of_nonlinear_solver_iterations as u64,
        newton_failures: st.number_of_nonlinear_solver_fails as u64,
        root_evals: 0,
        wall_time_s: 0.0,
    };
    let t = if let StopReason::Terminal(_) = stop {
        events.last().map_or(solver.state().t, |e| e.t)
    } else {
        solver.state().t
    };
    Ok(Solution {
        t,
        y,
        mode,
        events,
        stop,
        stats,
    })
}
