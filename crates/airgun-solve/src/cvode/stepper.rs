//! [`CvodeStepper`]: the CVODE memory, its vectors, the custom matrix and
//! linear solver, and the [`Stepper`] that drives `CVode` one internal step
//! at a time (see the module documentation of `cvode`).

use super::callbacks::{
    self, error_weights, keep_error, linear_system, new_matrix, new_solver, rhs, roots, Context,
    ErrorWeights,
};
use super::CvodeSettings;
use crate::error::{SolveError, SolveResult};
use crate::hybrid::{above_floor, HybridSystem, Stats, Stepper, REFUSED_STEP_FACTOR};
use std::ffi::{c_int, c_long, c_void, CStr};
use sundials_sys as sun;

/// CVODE as a [`Stepper`] (see the module documentation).
pub struct CvodeStepper<'a, S: HybridSystem> {
    settings: CvodeSettings,
    sunctx: sun::SUNContext,
    mem: *mut c_void,
    y: sun::N_Vector,
    /// Dense output ([`Stepper::interpolate`], `CVodeGetDky`).
    dky: sun::N_Vector,
    abstol: sun::N_Vector,
    constraints: sun::N_Vector,
    a: sun::SUNMatrix,
    ls: sun::SUNLinearSolver,
    ctx: Box<Context<'a, S>>,
    /// SUNDIALS' last error message ([`keep_error`]).
    error: Box<Option<String>>,
    y_new: Vec<f64>,
    /// The root CVODE returned at the end of the last step.
    root: Option<(usize, f64)>,
    root_info: Vec<c_int>,
    /// Counters of the segments before the current one, this one's (as
    /// CVODE counts them) and the run's.
    done: Stats,
    segment: Stats,
    stats: Stats,
    initialised: bool,
    /// First step of the run (sets the step floor), last step, bound on the
    /// next first step.
    h_first: f64,
    cap: f64,
}

/// `Err` with CVODE's flag name and message unless `flag` is a success.
fn check_flag(flag: c_int, call: &str, error: &Option<String>) -> Result<(), String> {
    if flag >= 0 {
        return Ok(());
    }
    // SAFETY: CVodeGetReturnFlagName returns a static string for any flag.
    let name = unsafe { CStr::from_ptr(sun::CVodeGetReturnFlagName(flag as c_long)) };
    let detail = error.as_deref().map_or(String::new(), |m| format!(": {m}"));
    // Some flags (the constraint failure, -15) have no name in this version.
    let name = match name.to_string_lossy() {
        n if n == "NONE" => format!("flag {flag}"),
        n => n.into_owned(),
    };
    Err(format!("CVODE {call} returned {name}{detail}"))
}

impl<'a, S: HybridSystem> CvodeStepper<'a, S> {
    /// A stepper for `sys` (the CVODE memory is created at the first restart).
    pub fn new(sys: &'a S, mode0: S::Mode, settings: &CvodeSettings) -> SolveResult<Self> {
        settings.validate()?;
        let n = sys.dim();
        let setup = |what: &str| SolveError::Integrator {
            t: 0.0,
            steps: 0,
            what: format!("CVODE could not be set up: {what}"),
            context: String::new(),
        };
        let mut ctx = Box::new(Context::new(sys, mode0));
        let mut error: Box<Option<String>> = Box::new(None);
        // SAFETY: SUNDIALS constructors; every pointer is checked before use
        // and owned by the stepper, which frees them in `Drop`.
        unsafe {
            let mut sunctx: sun::SUNContext = std::ptr::null_mut();
            if sun::SUNContext_Create(0, &mut sunctx) != 0 || sunctx.is_null() {
                return Err(setup("SUNContext_Create failed"));
            }
            // Warnings (roots identically zero after a restart, `t + h = t`)
            // would go to stdout, into the CLI's JSON: discarded; errors
            // reach the stepper's message through `keep_error`.
            let mut logger: sun::SUNLogger = std::ptr::null_mut();
            sun::SUNContext_GetLogger(sunctx, &mut logger);
            if !logger.is_null() {
                sun::SUNLogger_SetWarningFilename(logger, c"/dev/null".as_ptr());
            }
            sun::SUNContext_ClearErrHandlers(sunctx);
            sun::SUNContext_PushErrHandler(
                sunctx,
                Some(keep_error),
                &mut *error as *mut Option<String> as *mut c_void,
            );
            let len = n as sun::sunindextype;
            let y = sun::N_VNew_Serial(len, sunctx);
            let dky = sun::N_VNew_Serial(len, sunctx);
            let abstol = sun::N_VNew_Serial(len, sunctx);
            let constraints = sun::N_VNew_Serial(len, sunctx);
            let a = new_matrix(sunctx);
            let ls = new_solver(sunctx, &mut *ctx as *mut Context<'a, S>);
            let mut stepper = Self {
                settings: settings.clone(),
                sunctx,
                mem: std::ptr::null_mut(),
                y,
                dky,
                abstol,
                constraints,
                a,
                ls,
                ctx,
                error,
                y_new: vec![0.0; n],
                root: None,
                root_info: vec![0; sys.num_roots()],
                done: Stats::default(),
                segment: Stats::default(),
                stats: Stats::default(),
                initialised: false,
                h_first: 0.0,
                cap: f64::INFINITY,
            };
            if y.is_null()
                || abstol.is_null()
                || constraints.is_null()
                || a.is_null()
                || ls.is_null()
            {
                return Err(setup("out of memory"));
            }
            let scales = sys.scales();
            let tol = callbacks::slice(abstol, n);
            for (t, s) in tol.iter_mut().zip(&scales) {
                *t = settings.atol * s;
            }
            if settings.block_as_one_component {
                let mut factor = vec![1.0; n];
                if let Some(block) = sys.non_stiff_block() {
                    let f = (block.components.len() as f64).sqrt();
                    for &i in &block.components {
                        factor[i] = f;
                    }
                }
                stepper.ctx.weights = Some(ErrorWeights {
                    rtol: settings.rtol,
                    atol: tol.to_vec(),
                    factor,
                });
            }
            let c = callbacks::slice(constraints, n);
            c.fill(0.0);
            for i in sys.positive_components() {
                c[i] = 1.0;
            }
            stepper.mem = sun::CVodeCreate(sun::CV_BDF, sunctx);
            if stepper.mem.is_null() {
                return Err(setup("CVodeCreate failed"));
            }
            Ok(stepper)
        }
    }

    /// Create (first call) or reinitialise CVODE at `(t, y)` with the
    /// callbacks evaluating in `mode`.
    fn init(&mut self, mode: &S::Mode, t: f64, y: &[f64], h_init: f64) -> Result<(), String> {
        self.ctx.mode = *mode;
        self.root = None;
        let n = self.ctx.n;
        let mem = self.mem;
        let s = &self.settings;
        let data = &mut *self.ctx as *mut Context<'a, S> as *mut c_void;
        // SAFETY: `mem`, the vectors, matrix and solver are valid for the
        // stepper's lifetime; `data` points to the boxed context, which does
        // not move.
        unsafe {
            callbacks::slice(self.y, n).copy_from_slice(y);
            let err = &*self.error;
            if !self.initialised {
                self.initialised = true;
                check_flag(
                    sun::CVodeInit(mem, Some(rhs::<S>), t, self.y),
                    "CVodeInit",
                    err,
                )?;
                check_flag(sun::CVodeSetUserData(mem, data), "CVodeSetUserData", err)?;
                check_flag(
                    sun::CVodeSVtolerances(mem, s.rtol, self.abstol),
                    "CVodeSVtolerances",
                    err,
                )?;
                if self.ctx.weights.is_some() {
                    check_flag(
                        sun::CVodeWFtolerances(mem, Some(error_weights::<S>)),
                        "CVodeWFtolerances",
                        err,
                    )?;
                }
                check_flag(
                    sun::CVodeSetLinearSolver(mem, self.ls, self.a),
                    "CVodeSetLinearSolver",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetLinSysFn(mem, Some(linear_system::<S>)),
                    "CVodeSetLinSysFn",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetMaxNumSteps(mem, s.max_steps.min(c_long::MAX as u64) as c_long),
                    "CVodeSetMaxNumSteps",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetMaxOrd(mem, s.max_order as c_int),
                    "CVodeSetMaxOrd",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetStabLimDet(mem, s.stability_limit_detection as c_int),
                    "CVodeSetStabLimDet",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetNonlinConvCoef(mem, s.newton_coefficient),
                    "CVodeSetNonlinConvCoef",
                    err,
                )?;
                check_flag(
                    sun::CVodeSetEtaMaxFirstStep(mem, s.first_step_growth),
                    "CVodeSetEtaMaxFirstStep",
                    err,
                )?;
                if s.newton_matrix_every_step {
                    check_flag(
                        sun::CVodeSetLSetupFrequency(mem, 1),
                        "CVodeSetLSetupFrequency",
                        err,
                    )?;
                    check_flag(
                        sun::CVodeSetJacEvalFrequency(mem, 1),
                        "CVodeSetJacEvalFrequency",
                        err,
                    )?;
                }
                if callbacks::slice(self.constraints, n)
                    .iter()
                    .any(|&c| c != 0.0)
                {
                    check_flag(
                        sun::CVodeSetConstraints(mem, self.constraints),
                        "CVodeSetConstraints",
                        err,
                    )?;
                }
                let nr = self.root_info.len();
                if nr > 0 {
                    check_flag(
                        sun::CVodeRootInit(mem, nr as c_int, Some(roots::<S>)),
                        "CVodeRootInit",
                        err,
                    )?;
                    let mut dir = vec![-1 as c_int; nr];
                    check_flag(
                        sun::CVodeSetRootDirection(mem, dir.as_mut_ptr()),
                        "CVodeSetRootDirection",
                        err,
                    )?;
                }
            } else {
                self.done = self.stats.clone();
                self.segment = Stats::default();
                check_flag(sun::CVodeReInit(mem, t, self.y), "CVodeReInit", err)?;
            }
            check_flag(sun::CVodeSetStopTime(mem, s.t_end), "CVodeSetStopTime", err)?;
            let h = if h_init.is_finite() { h_init } else { 0.0 };
            check_flag(sun::CVodeSetInitStep(mem, h), "CVodeSetInitStep", err)?;
        }
        Ok(())
    }

    /// CVODE's counters of the current segment.
    fn read_counters(&mut self) {
        let mem = self.mem;
        let get = |f: unsafe extern "C" fn(*mut c_void, *mut c_long) -> c_int| {
            let mut v: c_long = 0;
            // SAFETY: `mem` is a valid CVODE memory; the getters only read.
            unsafe { f(mem, &mut v) };
            v.max(0) as u64
        };
        self.segment = Stats {
            steps: get(sun::CVodeGetNumSteps),
            rejected_steps: get(sun::CVodeGetNumErrTestFails) + get(sun::CVodeGetNumStepSolveFails),
            rhs_evals: get(sun::CVodeGetNumRhsEvals),
            newton_iterations: get(sun::CVodeGetNumNonlinSolvIters),
            newton_failures: get(sun::CVodeGetNumNonlinSolvConvFails),
            root_evals: get(sun::CVodeGetNumGEvals),
            ..Stats::default()
        };
        self.stats = self.total();
    }

    /// The counters of the whole run so far.
    fn total(&self) -> Stats {
        // The Jacobians and factorisations are counted by the context.
        Stats {
            jacobian_evals: self.ctx.jacobian_evals,
            factorisations: self.ctx.factorisations,
            ..self.done.plus(&self.segment)
        }
    }
}

impl<S: HybridSystem> Drop for CvodeStepper<'_, S> {
    fn drop(&mut self) {
        // SAFETY: each pointer was created by the matching constructor and
        // is freed once; CVODE first, as it refers to the others.
        unsafe {
            if !self.mem.is_null() {
                sun::CVodeFree(&mut self.mem);
            }
            for v in [self.y, self.dky, self.abstol, self.constraints] {
                if !v.is_null() {
                    sun::N_VDestroy(v);
                }
            }
            if !self.ls.is_null() {
                sun::SUNLinSolFreeEmpty(self.ls);
            }
            if !self.a.is_null() {
                sun::SUNMatFreeEmpty(self.a);
            }
            sun::SUNContext_Free(&mut self.sunctx);
        }
    }
}

impl<S: HybridSystem> Stepper<S> for CvodeStepper<'_, S> {
    /// CVODE (re)initialised at `(t, y)`: order 1, its own first-step
    /// estimate unless [`CvodeSettings::h0`] (at the start) or a bound from
    /// [`Stepper::limit_next_step`] is given.
    fn restart(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], _: f64) -> SolveResult<()> {
        let h = if self.h_first == 0.0 {
            self.settings.h0.unwrap_or(f64::NAN)
        } else {
            std::mem::replace(&mut self.cap, f64::INFINITY)
        };
        self.init(mode, t, y, h)
            .map_err(|what| SolveError::Integrator {
                t,
                steps: self.stats.steps,
                what,
                context: sys.describe(mode, t, y),
            })
    }

    fn limit_next_step(&mut self, h: f64) {
        self.cap = h;
    }

    /// One internal CVODE step (or up to the root CVODE found inside it); a
    /// step whose end state the system refuses is taken again from `(t, y)`
    /// with [`REFUSED_STEP_FACTOR`] of its size.
    fn step(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64], t_end: f64) -> SolveResult<f64> {
        loop {
            let mut t_new = t;
            *self.error = None;
            self.ctx.failure = None;
            // SAFETY: CVODE was initialised by `restart`; `self.y` is its output vector.
            let flag = unsafe { sun::CVode(self.mem, t_end, self.y, &mut t_new, sun::CV_ONE_STEP) };
            self.read_counters();
            if self.h_first == 0.0 {
                let mut h: f64 = 0.0;
                // SAFETY: a getter on a valid CVODE memory.
                unsafe { sun::CVodeGetActualInitStep(self.mem, &mut h) };
                self.h_first = h;
            }
            if let Err(what) = check_flag(flag, "CVode", &self.error) {
                let what = match self.ctx.failure.take() {
                    Some(cb) => format!("{what} (last callback failure: {cb})"),
                    None => what,
                };
                return Err(SolveError::Integrator {
                    t: t_new,
                    steps: self.stats.steps,
                    what,
                    context: format!("last accepted state: {}", sys.describe(mode, t, y)),
                });
            }
            // SAFETY: `self.y` has the system's length.
            self.y_new
                .copy_from_slice(unsafe { callbacks::slice(self.y, self.ctx.n) });
            self.root = None;
            if flag == sun::CV_ROOT_RETURN {
                // SAFETY: `root_info` has one entry per root function.
                unsafe { sun::CVodeGetRootInfo(self.mem, self.root_info.as_mut_ptr()) };
                let which = self.root_info.iter().position(|&r| r != 0);
                self.root = which.map(|w| (w, t_new));
                // The executor checks the state at the root and retakes the
                // step if it is refused.
                return Ok(t_new);
            }
            let Err(what) = sys.check(mode, t_new, &self.y_new) else {
                return Ok(t_new);
            };
            // Counted as rejected; `init` below carries it into `done`.
            self.stats.rejected_steps += 1;
            let h = (t_new - t) * REFUSED_STEP_FACTOR;
            let why = format!("the state at t = {t_new:.6e} s was refused: {what}");
            let steps = self.stats.steps;
            above_floor(h, t, self.h_first, &why)
                .and_then(|()| self.init(mode, t, y, h))
                .map_err(|what| SolveError::Integrator {
                    t,
                    steps,
                    what,
                    context: sys.describe(mode, t, y),
                })?;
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
        unreachable!("CVODE locates its own roots (CvodeStepper::own_root)")
    }

    /// The root CVODE's `CVodeRootInit` found in the last step, if any.
    fn own_root(
        &mut self,
        _: &S,
        _: &S::Mode,
        _: f64,
        _: &[f64],
        out: &mut [f64],
    ) -> Option<SolveResult<Option<(usize, f64)>>> {
        let found = self.root.take();
        if found.is_some() {
            out.copy_from_slice(&self.y_new);
        }
        Some(Ok(found))
    }

    fn checks_states(&self) -> bool {
        true
    }

    fn stats(&self) -> &Stats {
        &self.stats
    }

    /// CVODE's own interpolant of the last step (`CVodeGetDky`).
    fn interpolate(&self, t: f64, out: &mut [f64]) -> bool {
        // SAFETY: `mem` and `dky` are valid; CVODE writes into `dky` only.
        unsafe {
            if sun::CVodeGetDky(self.mem, t, 0, self.dky) < 0 {
                return false;
            }
            out.copy_from_slice(callbacks::slice(self.dky, self.ctx.n));
        }
        true
    }
}
