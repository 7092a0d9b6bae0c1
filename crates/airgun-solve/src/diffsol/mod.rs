//! Adaptive integrators from diffsol (BDF, TR-BDF2, ESDIRK34, Tsit45) in the
//! same hybrid event loop as every other method ([`crate::integrate`]).
//!
//! diffsol finds roots itself; on one the stepper moves the state back to the
//! root time, and after the event it hands the edited state and its
//! derivative to the same solver object (diffsol restarts its history because
//! the state was modified). Only crossings from positive to non-positive
//! count.

mod bordered_lu;
mod eqn;
mod jac_matrix;
mod switching;

pub use self::bordered_lu::BorderedLu;
pub use self::eqn::HybridEqn;
pub use self::jac_matrix::JacMatrix;
pub use self::switching::{tsit45_ndf, SwitchingSettings};

use crate::error::{catch_quietly, require_adaptive, SolveError, SolveResult};
use crate::hybrid::{
    above_floor, crossing, first_step_bound, integrate, interpolant_root_tol, locate_root,
    HybridSystem, Limits, SolutionOf, Stats, Stepper, REFUSED_STEP_FACTOR,
};
use ::diffsol::{
    FaerSparseLU, FaerSparseMat, LinearSolver, NalgebraLU, NalgebraMat, OdeBuilder,
    OdeSolverMethod, OdeSolverProblem, OdeSolverStopReason, Vector,
};

/// Restarts after a diffsol error before the error is final.
const MAX_SOLVER_ERRORS: i32 = 6;
/// Each restart after a diffsol error takes this fraction of the step before.
const SOLVER_ERROR_STEP_FACTOR: f64 = 0.25;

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

    /// The tolerance handed to diffsol for a requested tolerance `tol`
    /// (applied to rtol and atol alike): `tol` itself, except for TR-BDF2,
    /// `min(tol, T (tol / T)^(3/2))` with `T` = [`TRBDF2_ANCHOR`], but not
    /// below [`LOCAL_TOLERANCE_FLOOR`] (unless `tol` itself is).
    ///
    /// diffsol controls the error of each step. For a method of order `p`
    /// the global error then grows like `tol^(p/(p+1))`, which for the
    /// higher-order methods stays near `tol` over the tolerances of
    /// interest, but for 2nd-order TR-BDF2 is `tol^(2/3)`: measured on the
    /// campaign's random guns (`validation/CAMPAIGN.md` before this
    /// mapping), median muzzle-velocity errors of 2.4e-5, 1.4e-6 and 7.5e-8
    /// at 1e-5, 1e-7 and 1e-9 (slope 0.63 a decade). Tightening by the power
    /// 3/2 makes the error proportional to the requested tolerance (RADAU5
    /// maps its tolerance the same way, by a power); from 1e-5 up the
    /// tolerance is passed unchanged, since there the error is already
    /// within a few times `tol`. The cost: `(tol / T)^(-1/2)` times tighter,
    /// so about `(T / tol)^(1/6)` times the steps (2.2 times at 1e-7).
    ///
    /// Tsitouras 5(4) is given `tol`: what a problem at the edge of its
    /// stability region needs is the caller's to decide (the airgun layer
    /// tightens it on a stiff gun, `airgun::integrator::tsit45_tolerance`).
    pub fn local_tolerance(self, tol: f64) -> f64 {
        match self {
            Method::TrBdf2 if tol < TRBDF2_ANCHOR => (TRBDF2_ANCHOR
                * (tol / TRBDF2_ANCHOR).powf(1.5))
            .max(LOCAL_TOLERANCE_FLOOR)
            .min(tol),
            _ => tol,
        }
    }
}

/// The tolerance from which [`Method::local_tolerance`] tightens TR-BDF2's.
pub const TRBDF2_ANCHOR: f64 = 1e-5;

/// The tightest tolerance [`Method::local_tolerance`] maps to: 1e-13,
/// about 500 times the double-precision unit roundoff.
pub const LOCAL_TOLERANCE_FLOOR: f64 = 1e-13;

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
    /// Relative tolerance (diffsol is given
    /// [`Method::local_tolerance`] of it). Default 1e-6.
    pub rtol: f64,
    /// Absolute tolerance in units of the system's component scales
    /// ([`HybridSystem::scales`]; mapped like `rtol`). Default 1e-6.
    pub atol: f64,
    /// Final time, s. Default 0.05.
    pub t_end: f64,
    /// Initial step, s; `None` (the default) is
    /// [`crate::hybrid::FIRST_STEP_OF_SPAN`] of the span (1e-7 s for the
    /// 0.05 s shot).
    pub h0: Option<f64>,
    /// Step-count cap (diffsol's default of 5000 is far too low). Default 10 million.
    pub max_steps: u64,
}

impl Default for AdaptiveSettings {
    fn default() -> Self {
        Self {
            method: Method::Bdf,
            linear_solver: LinearSolverKind::Bordered,
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 0.05,
            h0: None,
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
) -> SolveResult<SolutionOf<S>> {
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

/// The diffsol problem of `sys` from `(t0, y0, mode0)` with the method,
/// tolerances, first step and step limit of `settings`.
fn problem<'a, S: HybridSystem, M: JacMatrix>(
    sys: &'a S,
    t0: f64,
    y0: &[f64],
    mode0: S::Mode,
    settings: &AdaptiveSettings,
) -> SolveResult<OdeSolverProblem<HybridEqn<'a, S, M>>> {
    let eqn = HybridEqn::<S, M>::new(sys, y0, mode0);
    let m = settings.method;
    let atol_local = m.local_tolerance(settings.atol);
    let atol: Vec<f64> = sys.scales().iter().map(|s| s * atol_local).collect();
    let mut problem = OdeBuilder::<M>::new()
        .rtol(m.local_tolerance(settings.rtol))
        .atol(atol)
        .t0(t0)
        .h0(first_step_bound(settings.h0, t0, settings.t_end))
        .build_from_eqn(eqn)
        .map_err(|e| diffsol_err(t0, 0, e))?;
    problem.ode_options.max_number_timesteps = settings.max_steps as usize;
    Ok(problem)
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
        ) -> SolveResult<SolutionOf<S>>
        where
            S: HybridSystem,
            LS: LinearSolver<$mat>,
        {
            let problem = problem::<S, $mat>(sys, t0, y0, mode0, settings)?;
            let limits = Limits {
                t_end: settings.t_end,
                max_steps: settings.max_steps,
            };
            let start = (t0, y0, mode0);
            let p = &problem;
            let err = |e| diffsol_err(t0, 0, e);
            match settings.method {
                Method::Bdf => {
                    let mut st = DiffsolStepper::new(p, p.bdf::<LS>().map_err(err)?);
                    integrate(sys, &mut st, start, &limits, observe)
                }
                Method::TrBdf2 => {
                    let mut st = DiffsolStepper::new(p, p.tr_bdf2::<LS>().map_err(err)?);
                    integrate(sys, &mut st, start, &limits, observe)
                }
                Method::Esdirk34 => {
                    let mut st = DiffsolStepper::new(p, p.esdirk34::<LS>().map_err(err)?);
                    integrate(sys, &mut st, start, &limits, observe)
                }
                Method::Tsit45 => {
                    let mut st = DiffsolStepper::new(p, p.tsit45().map_err(err)?);
                    integrate(sys, &mut st, start, &limits, observe)
                }
            }
        }
    };
}

runner!(run_dense, NalgebraMat<f64>);
runner!(run_sparse, FaerSparseMat<f64>);

/// A diffsol solver as a [`Stepper`].
struct DiffsolStepper<'a, S: HybridSystem, M: JacMatrix, Solver> {
    problem: &'a OdeSolverProblem<HybridEqn<'a, S, M>>,
    solver: Solver,
    started: bool,
    y_new: Vec<f64>,
    dy: Vec<f64>,
    /// The root diffsol reported in the last step: (time, index).
    root: Option<(f64, usize)>,
    /// Root functions at the start of a step with a reported root.
    g_a: Vec<f64>,
    /// Root functions at the end of that step.
    g_b: Vec<f64>,
    /// Steps whose end state the system refused.
    refusals: u64,
    /// Refused step ends the system moved back into the domain.
    projections: u64,
    /// The run's first step, s (with the time, it sets the smallest step).
    h_first: f64,
    /// The last accepted step (the first step before any), s.
    last_h: f64,
    /// Bound on the first step after the next restart ([`Stepper::limit_next_step`]).
    cap: f64,
    stats: Stats,
}

impl<'a, S, M, Solver> DiffsolStepper<'a, S, M, Solver>
where
    S: HybridSystem,
    M: JacMatrix,
    Solver: OdeSolverMethod<'a, HybridEqn<'a, S, M>>,
{
    fn new(problem: &'a OdeSolverProblem<HybridEqn<'a, S, M>>, solver: Solver) -> Self {
        let n = problem.eqn.sys.dim();
        // The floor's scale: diffsol's own first step, but no more than the
        // bound the problem was built with (diffsol's Tsit45 starts from an
        // estimate of its own, 2.4e-2 s on campaign gun 26, which would put
        // the floor at 2.4e-8 s, above the steps the shot needs).
        let h_first = solver.state().h.abs().min(problem.h0.abs());
        Self {
            problem,
            solver,
            started: false,
            y_new: vec![0.0; n],
            dy: vec![0.0; n],
            root: None,
            g_a: Vec::new(),
            g_b: Vec::new(),
            refusals: 0,
            projections: 0,
            h_first,
            last_h: h_first,
            cap: f64::INFINITY,
            stats: Stats::default(),
        }
    }

    fn steps(&self) -> u64 {
        self.solver.get_statistics().number_of_steps as u64
    }

    /// Put `y` and its derivative at `t` into the solver's state (diffsol then
    /// restarts at order one from it).
    fn load_state(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64]) {
        sys.rhs(mode, t, y, &mut self.dy);
        let st = self.solver.state_mut();
        let ctx = st.y.context().clone();
        st.y.copy_from(&M::V::from_slice(y, ctx.clone()));
        st.dy.copy_from(&M::V::from_slice(&self.dy, ctx));
    }

    /// The counters from diffsol's statistics and the equations', plus the
    /// steps refused by the system.
    fn update_stats(&mut self) {
        let st = self.solver.get_statistics();
        let eqn = &self.problem.eqn;
        self.stats = Stats {
            steps: st.number_of_steps as u64,
            rejected_steps: st.number_of_error_test_failures as u64 + self.refusals,
            rhs_evals: eqn.rhs_evals.get(),
            jacobian_evals: eqn.jac_evals.get(),
            factorisations: st.number_of_linear_solver_setups as u64,
            newton_iterations: st.number_of_nonlinear_solver_iterations as u64,
            newton_failures: st.number_of_nonlinear_solver_fails as u64,
            root_evals: 0,
            projections: self.projections,
            ..Stats::default()
        };
    }
}

impl<'a, S, M, Solver> Stepper<S> for DiffsolStepper<'a, S, M, Solver>
where
    S: HybridSystem,
    M: JacMatrix,
    Solver: OdeSolverMethod<'a, HybridEqn<'a, S, M>>,
{
    /// At the start: the stop time. After an event: the new mode, and the
    /// edited state with its derivative in the solver.
    fn restart(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        t_end: f64,
    ) -> SolveResult<()> {
        if !self.started {
            self.started = true;
            let steps = self.steps();
            return self
                .solver
                .set_stop_time(t_end)
                .map_err(|e| diffsol_err(t, steps, e));
        }
        self.problem.eqn.mode.set(*mode);
        self.load_state(sys, mode, t, y);
        // The time too: after an event the solver is already there, but a
        // switching run ([`tsit45_ndf`]) comes back to it from a later time.
        *self.solver.state_mut().t = t;
        if self.cap.is_finite() {
            let st = self.solver.state_mut();
            *st.h = st.h.abs().min(self.cap);
            self.cap = f64::INFINITY;
        }
        Ok(())
    }

    fn limit_next_step(&mut self, h: f64) {
        self.cap = h;
    }

    /// One diffsol step; a step whose end state the system refuses is
    /// taken again from `(t, y)` with [`REFUSED_STEP_FACTOR`] of its size,
    /// and a step diffsol itself gives up on from `(t, y)` with a smaller
    /// step (the solver restarts at order one from the given state).
    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], _: f64) -> SolveResult<f64> {
        // Solver errors in a row since the last accepted step.
        let mut errors = 0;
        loop {
            // diffsol 0.19 can panic inside its root finder
            // (`InterpolationTimeOutsideCurrentStep`, found by the campaign):
            // an error here, not a crash.
            // diffsol's own failure or a panic: what the retry says, what
            // the final error says, and the time it names.
            let stepped = match catch_quietly(|| self.solver.step()) {
                Ok(Ok(reason)) => Ok(reason),
                Ok(Err(e)) => Err((
                    format!("diffsol failed: {e}"),
                    e.to_string(),
                    self.solver.state().t,
                )),
                Err(message) => {
                    let what = format!("diffsol panicked: {message}");
                    Err((what.clone(), what, t))
                }
            };
            let context = || format!("last accepted state: {}", sys.describe(mode, t, y));
            let (why, h) = match stepped {
                Ok(reason) => {
                    self.root = match reason {
                        OdeSolverStopReason::RootFound(t_root, which) => Some((t_root, which)),
                        _ => None,
                    };
                    let state = self.solver.state();
                    self.y_new = state.y.clone_as_vec();
                    let t_new = state.t;
                    self.update_stats();
                    let Err(what) = sys.check(mode, t_new, &self.y_new) else {
                        self.last_h = t_new - t;
                        return Ok(t_new);
                    };
                    // Within the tolerance of the domain (a gas volume that
                    // has all but emptied): the state moved back into it,
                    // and diffsol restarts from there. Not with a root in
                    // the step (the interpolant the root needs is void).
                    // (The absolute tolerances, the projection's bound, are
                    // the problem's; a refused step is rare enough to copy
                    // them.)
                    let atol = self.problem.atol.clone_as_vec();
                    if self.root.is_none() && sys.project(mode, t_new, &mut self.y_new, &atol) {
                        self.projections += 1;
                        self.update_stats();
                        let y_new = std::mem::take(&mut self.y_new);
                        self.load_state(sys, mode, t_new, &y_new);
                        self.y_new = y_new;
                        self.last_h = t_new - t;
                        return Ok(t_new);
                    }
                    (
                        format!("the state at t = {t_new:.6e} s was refused: {what}"),
                        (t_new - t) * REFUSED_STEP_FACTOR,
                    )
                }
                // diffsol's own failure (its Newton iteration failing at
                // every step size it tried, typically) or a panic inside its
                // step (its root finder asking for a time outside the step
                // it just took; the solver's state is replaced by the step's
                // start below): taken again from the step's start at order
                // one with the last accepted step times
                // SOLVER_ERROR_STEP_FACTOR^k at the k-th restart in a row, at
                // most MAX_SOLVER_ERRORS times.
                Err((why, _, _)) if errors < MAX_SOLVER_ERRORS => {
                    errors += 1;
                    (why, self.last_h * SOLVER_ERROR_STEP_FACTOR.powi(errors))
                }
                Err((_, what, t_err)) => {
                    return Err(SolveError::Integrator {
                        t: t_err,
                        steps: self.steps(),
                        what: format!("{what} ({MAX_SOLVER_ERRORS} restarts from t = {t:.6e} s at smaller steps failed too)"),
                        context: context(),
                    })
                }
            };
            self.refusals += 1;
            self.update_stats();
            above_floor(h, t, self.h_first, &why).map_err(|what| SolveError::Integrator {
                t,
                steps: self.steps(),
                what,
                context: sys.describe(mode, t, y),
            })?;
            self.load_state(sys, mode, t, y);
            let st = self.solver.state_mut();
            *st.t = t;
            *st.h = h;
            self.root = None;
        }
    }

    fn y_new(&self) -> &[f64] {
        &self.y_new
    }

    fn locate(
        &mut self,
        _: &S,
        _: &S::Mode,
        _: f64,
        _: &[f64],
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> SolveResult<(usize, f64)> {
        unreachable!("diffsol locates its own roots (DiffsolStepper::own_root)")
    }

    /// The root diffsol found in the last step, if it crosses from positive
    /// (at the step's start, `(t, y)`): the state moved back to it. diffsol
    /// reports the first sign change in either direction; one from below is
    /// no event of this mode, but a crossing from positive later in the same
    /// step would be lost with it (campaign gun 124 at 1e-2: the piston
    /// released a hair off the wall while its velocity changed sign crossed
    /// the wall unseen), so then the stepper searches the step's interpolant
    /// itself ([`locate_root`], to a bracket of 4 ulps). Without such a
    /// crossing the step stands.
    fn own_root(
        &mut self,
        sys: &S,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        out: &mut [f64],
    ) -> Option<SolveResult<Option<(usize, f64)>>> {
        let Some((t_root, which)) = self.root.take() else {
            return Some(Ok(None));
        };
        let nr = sys.num_roots();
        self.g_a.resize(nr, 0.0);
        sys.roots(mode, t, y, &mut self.g_a);
        let steps = self.steps();
        let (which, t_root) = if self.g_a[which] > 0.0 {
            (which, t_root)
        } else {
            let t_new = self.solver.state().t;
            self.g_b.resize(nr, 0.0);
            sys.roots(mode, t_new, &self.y_new, &mut self.g_b);
            if !crossing(&self.g_a, &self.g_b) {
                return Some(Ok(None));
            }
            let tol = interpolant_root_tol(t, t_new);
            let solver = &self.solver;
            let found = locate_root(&self.g_a, &self.g_b, (t, t_new), tol, 200, |s, g| {
                let ys = solver.interpolate(s)?;
                sys.roots(mode, s, &ys.clone_as_vec(), g);
                Ok::<(), ::diffsol::error::DiffsolError>(())
            });
            match found {
                Ok(found) => found,
                Err(e) => return Some(Err(diffsol_err(t_new, steps, e))),
            }
        };
        Some(match self.solver.state_mut_back(t_root) {
            Ok(()) => {
                out.copy_from_slice(&self.solver.state().y.clone_as_vec());
                Ok(Some((which, t_root)))
            }
            Err(e) => Err(diffsol_err(t_root, steps, e)),
        })
    }

    fn take_y_new(&mut self, y: &mut Vec<f64>) {
        std::mem::swap(y, &mut self.y_new);
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// `m.local_tolerance` is non-decreasing and never looser than asked,
    /// from 1e-15 to 1e-1.
    fn assert_monotone_and_not_looser(m: Method) {
        let mut last = 0.0;
        for k in 0..=140 {
            let tol = 10f64.powf(-15.0 + 0.1 * k as f64);
            let l = m.local_tolerance(tol);
            assert!(l >= last && l <= tol, "{m:?}: {tol:e} -> {l:e}");
            last = l;
        }
    }

    #[test]
    fn trbdf2_tightens_its_tolerance_by_the_power_three_halves_below_the_anchor() {
        for m in [Method::Bdf, Method::Esdirk34, Method::Tsit45] {
            for tol in [1e-2, 1e-7, 1e-12] {
                assert_eq!(m.local_tolerance(tol), tol);
            }
        }
        let t = Method::TrBdf2;
        // Unchanged from the anchor up, continuous at it.
        assert_eq!(t.local_tolerance(1e-3), 1e-3);
        assert_relative_eq!(
            t.local_tolerance(TRBDF2_ANCHOR),
            TRBDF2_ANCHOR,
            max_relative = 1e-15
        );
        assert_relative_eq!(t.local_tolerance(1e-7), 1e-8, max_relative = 1e-12);
        assert_relative_eq!(t.local_tolerance(1e-9), 1e-11, max_relative = 1e-12);
        // Not below the floor, unless asked for.
        assert_eq!(t.local_tolerance(1e-11), LOCAL_TOLERANCE_FLOOR);
        assert_eq!(t.local_tolerance(1e-14), 1e-14);
        assert_monotone_and_not_looser(t);
    }
}
