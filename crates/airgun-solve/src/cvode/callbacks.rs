//! What CVODE calls back into: the right-hand side, the root functions, the
//! Newton matrix `I - gamma J` (a user linear-system function, so CVODE's
//! own Jacobian-reuse heuristics decide when `J` is evaluated) and a direct
//! linear solver wrapping the banded-plus-border factorisation
//! ([`ReducedFactor`]) behind an opaque custom matrix.
//!
//! Every callback receives a pointer to the [`Context`] of one run, which
//! outlives the CVODE memory that holds it.

use crate::error::panic_message;
use crate::hybrid::HybridSystem;
use crate::linalg::reduced::ReducedFactor;
use std::ffi::{c_int, c_void, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use sundials_sys as sun;

/// The problem and the Newton matrix of one CVODE run.
pub(super) struct Context<'a, S: HybridSystem> {
    pub sys: &'a S,
    /// The mode the callbacks evaluate in (set at every restart).
    pub mode: S::Mode,
    pub n: usize,
    /// The Jacobian's values in the system's pattern order.
    jv: Vec<f64>,
    /// Values of `I - gamma J` in the order of the system's pattern
    /// followed by the diagonal.
    vals: Vec<f64>,
    lu: ReducedFactor,
    pub jacobian_evals: u64,
    pub factorisations: u64,
    /// Why the last callback failed, or CVODE's last error message.
    pub failure: Option<String>,
    /// The error weights of [`error_weights`]: the relative tolerance, the
    /// absolute tolerance and the factor of each component.
    pub weights: Option<ErrorWeights>,
}

/// What [`error_weights`] computes CVODE's weights from.
pub(super) struct ErrorWeights {
    pub rtol: f64,
    pub atol: Vec<f64>,
    pub factor: Vec<f64>,
}

impl<'a, S: HybridSystem> Context<'a, S> {
    pub fn new(sys: &'a S, mode: S::Mode) -> Self {
        let n = sys.dim();
        let mut pattern = sys.jacobian_pattern();
        let np = pattern.len();
        pattern.extend((0..n).map(|i| (i, i)));
        let mut vals = vec![0.0; np + n];
        vals[np..].fill(1.0);
        Self {
            sys,
            mode,
            n,
            jv: vec![0.0; np],
            vals,
            lu: ReducedFactor::plan(n, &pattern),
            jacobian_evals: 0,
            factorisations: 0,
            failure: None,
            weights: None,
        }
    }
}

/// The data of a serial vector of length `n`.
///
/// # Safety
/// `v` is a serial `N_Vector` of at least `n` entries, not aliased for the
/// slice's lifetime.
pub(super) unsafe fn slice<'v>(v: sun::N_Vector, n: usize) -> &'v mut [f64] {
    std::slice::from_raw_parts_mut(sun::N_VGetArrayPointer(v), n)
}

/// Run `f` on the context, turning a panic into CVODE's unrecoverable
/// failure (-1) with the panic's message kept.
unsafe fn guarded<S: HybridSystem>(
    data: *mut c_void,
    f: impl FnOnce(&mut Context<'_, S>) -> c_int,
) -> c_int {
    let ctx = &mut *(data as *mut Context<'_, S>);
    match catch_unwind(AssertUnwindSafe(|| f(&mut *ctx))) {
        Ok(flag) => flag,
        Err(panic) => {
            let what = panic_message(panic.as_ref());
            ctx.failure = Some(format!("a callback panicked: {what}"));
            -1
        }
    }
}

/// `ydot = f(mode, t, y)`; a state the system refuses
/// ([`HybridSystem::check`]: negative gas mass or energy, ...) or a
/// non-finite rate is a recoverable failure (1): CVODE retries with a
/// smaller step. (With the rates of refused states let through, Newton
/// iterates and step-size estimates built on them sent CVODE's trial steps
/// to states with -10^15 kg of gas, and the run ended in repeated
/// convergence failures: campaign guns 294, 385, 597 and 739.)
pub(super) unsafe extern "C" fn rhs<S: HybridSystem>(
    t: f64,
    y: sun::N_Vector,
    ydot: sun::N_Vector,
    data: *mut c_void,
) -> c_int {
    guarded::<S>(data, |ctx| {
        let (y, dy) = (slice(y, ctx.n), slice(ydot, ctx.n));
        if let Err(what) = ctx.sys.check(&ctx.mode, t, y) {
            ctx.failure = Some(format!("the state at t = {t:.6e} s was refused: {what}"));
            return 1;
        }
        ctx.sys.rhs(&ctx.mode, t, y, dy);
        if dy.iter().all(|v| v.is_finite()) {
            0
        } else {
            ctx.failure = Some(format!(
                "the right-hand side is not finite at t = {t:.6e} s"
            ));
            1
        }
    })
}

/// CVODE's error weights (`CVodeWFtolerances`): `factor_i / (rtol |y_i| +
/// atol_i)`; a weight that is not positive and finite (a non-finite state)
/// fails the call.
pub(super) unsafe extern "C" fn error_weights<S: HybridSystem>(
    y: sun::N_Vector,
    ewt: sun::N_Vector,
    data: *mut c_void,
) -> c_int {
    guarded::<S>(data, |ctx| {
        let (y, ewt) = (slice(y, ctx.n), slice(ewt, ctx.n));
        let Some(w) = ctx.weights.as_ref() else {
            return -1;
        };
        let mut ok = true;
        for (((e, y), a), f) in ewt.iter_mut().zip(y.iter()).zip(&w.atol).zip(&w.factor) {
            *e = f / (w.rtol * y.abs() + a);
            ok &= e.is_finite() && *e > 0.0;
        }
        if ok {
            0
        } else {
            ctx.failure = Some("an error weight is not positive and finite".into());
            -1
        }
    })
}

/// The system's root functions.
pub(super) unsafe extern "C" fn roots<S: HybridSystem>(
    t: f64,
    y: sun::N_Vector,
    g: *mut f64,
    data: *mut c_void,
) -> c_int {
    guarded::<S>(data, |ctx| {
        let nr = ctx.sys.num_roots();
        let g = std::slice::from_raw_parts_mut(g, nr);
        ctx.sys.roots(&ctx.mode, t, slice(y, ctx.n), g);
        0
    })
}

/// CVODE's linear-system function: `J` evaluated again unless CVODE says
/// the saved one will do (`jok`), then `I - gamma J` factorised. A
/// factorisation that fails (singular, or non-finite entries from a state
/// outside the domain) is a recoverable failure.
#[allow(clippy::too_many_arguments)]
pub(super) unsafe extern "C" fn linear_system<S: HybridSystem>(
    t: f64,
    y: sun::N_Vector,
    _fy: sun::N_Vector,
    _a: sun::SUNMatrix,
    jok: c_int,
    jcur: *mut c_int,
    gamma: f64,
    data: *mut c_void,
    _t1: sun::N_Vector,
    _t2: sun::N_Vector,
    _t3: sun::N_Vector,
) -> c_int {
    guarded::<S>(data, |ctx| {
        if jok == 0 {
            ctx.sys.jacobian(&ctx.mode, t, slice(y, ctx.n), &mut ctx.jv);
            ctx.jacobian_evals += 1;
            *jcur = 1;
        } else {
            *jcur = 0;
        }
        let np = ctx.jv.len();
        for (v, &j) in ctx.vals[..np].iter_mut().zip(&ctx.jv) {
            *v = -gamma * j;
        }
        ctx.factorisations += 1;
        match ctx.lu.factor(&ctx.vals) {
            Ok(()) => 0,
            Err(what) => {
                ctx.failure = Some(format!("the Newton matrix at t = {t:.6e} s: {what}"));
                1
            }
        }
    })
}

unsafe extern "C" fn matrix_id(_: sun::SUNMatrix) -> sun::SUNMatrix_ID {
    sun::SUNMatrix_ID_SUNMATRIX_CUSTOM
}

unsafe extern "C" fn solver_type(_: sun::SUNLinearSolver) -> sun::SUNLinearSolver_Type {
    sun::SUNLinearSolver_Type_SUNLINEARSOLVER_DIRECT
}

unsafe extern "C" fn solver_setup(_: sun::SUNLinearSolver, _: sun::SUNMatrix) -> c_int {
    0
}

/// `x = (I - gamma J)^{-1} b` with the factors of [`linear_system`].
unsafe extern "C" fn solver_solve<S: HybridSystem>(
    ls: sun::SUNLinearSolver,
    _a: sun::SUNMatrix,
    x: sun::N_Vector,
    b: sun::N_Vector,
    _tol: f64,
) -> c_int {
    guarded::<S>((*ls).content, |ctx| {
        let (x, b) = (slice(x, ctx.n), slice(b, ctx.n));
        x.copy_from_slice(b);
        ctx.lu.solve(x);
        if x.iter().all(|v| v.is_finite()) {
            0
        } else {
            1
        }
    })
}

/// The opaque matrix CVODE hands to [`linear_system`] (it holds nothing:
/// the values live in the [`Context`]).
pub(super) unsafe fn new_matrix(sunctx: sun::SUNContext) -> sun::SUNMatrix {
    let a = sun::SUNMatNewEmpty(sunctx);
    if !a.is_null() {
        (*(*a).ops).getid = Some(matrix_id);
    }
    a
}

/// The direct linear solver on the context's factors.
pub(super) unsafe fn new_solver<S: HybridSystem>(
    sunctx: sun::SUNContext,
    ctx: *mut Context<'_, S>,
) -> sun::SUNLinearSolver {
    let ls = sun::SUNLinSolNewEmpty(sunctx);
    if !ls.is_null() {
        let ops = &mut *(*ls).ops;
        ops.gettype = Some(solver_type);
        ops.setup = Some(solver_setup);
        ops.solve = Some(solver_solve::<S>);
        (*ls).content = ctx as *mut c_void;
    }
    ls
}

/// SUNDIALS' error handler: keep the message (CVODE's flag alone says
/// little) instead of printing it.
pub(super) unsafe extern "C" fn keep_error(
    _line: c_int,
    func: *const std::ffi::c_char,
    _file: *const std::ffi::c_char,
    msg: *const std::ffi::c_char,
    _code: sun::SUNErrCode,
    data: *mut c_void,
    _sunctx: sun::SUNContext,
) {
    let text = |p: *const std::ffi::c_char| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    let slot = &mut *(data as *mut Option<String>);
    *slot = Some(format!("{}: {}", text(func), text(msg)));
}
