//! One step of the variable-order, variable-step numerical differentiation
//! formulas (NDF, orders 1-5, Klopfenstein-Shampine; BDF when the `kappa`
//! coefficients are zero) in the backward-difference form of Shampine and
//! Reichelt's `ode15s` (as in SciPy's `BDF`).
//!
//! The history is the array `D` of backward differences of the interpolating
//! polynomial at the current equal spacing `h`: `D_0 = y_n`, `D_j = nabla^j
//! y_n`. A step predicts `y_pred = sum_{j <= k} D_j`, solves
//! `y - y_pred - c (f(y) - psi) = 0`, `c = h / alpha_k`, by modified Newton
//! with the matrix `I - c J`, and estimates the local error as
//! `error_const_k * (y - y_pred)`. A step-size change by `factor` rescales `D`
//! (`D <- (R U)^T D`). The Newton matrix is refactorised whenever `c` changes,
//! the Jacobian re-evaluated only when Newton fails with an old one.

#![allow(clippy::needless_range_loop)] // the formulas index their coefficient tables

mod history;
mod newton;
mod stability;

use self::stability::StabilityProbe;
use super::coefficients::{Coefficients, MAX_ORDER};
use super::kernels::{predict, wmax, wrms};
use super::matrix::{NewtonMatrix, JAC_MAX_AGE};
use super::NdfSettings;
use crate::hybrid::{min_step, underflow_message, HybridSystem, Stats, REFUSED_STEP_FACTOR};

const NEWTON_MAXITER: usize = 4;
/// Iterations of the full-Newton rescue.
const FULL_NEWTON_MAXITER: usize = 8;
/// Halvings of a Newton increment allowed per corrector solve.
const NEWTON_BACKTRACKS: usize = 2;
/// Halvings of a full-Newton increment that fails the monotonicity test.
const FULL_NEWTON_HALVINGS: usize = 4;
const MIN_FACTOR: f64 = 0.2;
/// Effect of the rounding of `t + h` on the corrector, in units of the
/// error tolerance, above which the history is rescaled to the step taken
/// (see [`NdfCore::step`]).
const ROUNDING_EFFECT_TOL: f64 = 1e-3;
const MAX_FACTOR: f64 = 10.0;
/// A step may grow by less than this without a change (CVODE's 1.5 is coarser).
const KEEP_STEP_BELOW: f64 = 1.2;
/// The NDF/BDF stepper state.
pub(crate) struct NdfCore<'a, S: HybridSystem> {
    sys: &'a S,
    n: usize,
    rtol: f64,
    atol: Vec<f64>,
    max_order: usize,
    /// Order of the next step.
    pub order: usize,
    /// Size of the next step, s.
    pub h: f64,
    /// Order and size of the last accepted step.
    pub last: (usize, f64),
    /// The run's first step, s (with the time, it sets the smallest step;
    /// NaN until the first start).
    pub h_first: f64,
    d: Vec<f64>,
    n_equal_steps: usize,
    coef: Coefficients,
    newton_tol: f64,
    /// [`super::NdfSettings::component_bound`].
    component_bound: f64,
    /// The Newton matrix, its factors and when to renew them.
    matrix: NewtonMatrix,
    /// Scratch vectors of the Newton iterations.
    scratch: Scratch,
    /// Error weights `1 / (atol_i + rtol |y_i|)`.
    scale: Vec<f64>,
    safety: f64,
    error_norm: f64,
    /// Smallest and largest step allowed ([`NdfSettings::h_min`],
    /// [`NdfSettings::h_max`]; 0 and infinity when not given), s.
    h_min: f64,
    h_max: f64,
    /// Stability-limit detection ([`NdfSettings::stability_limit_detection`]).
    stability: Option<StabilityProbe>,
    /// Work counters (wall time excluded).
    pub stats: Stats,
}

impl<'a, S: HybridSystem> NdfCore<'a, S> {
    /// A stepper for `sys` with `settings`: absolute tolerances `atol` times
    /// [`HybridSystem::scales`], Newton matrices that leave out the
    /// couplings of [`HybridSystem::non_stiff_block`] while
    /// `c omega_max <= non_stiff_rate`.
    pub fn new(sys: &'a S, settings: &NdfSettings) -> Self {
        let (rtol, atol) = settings.working_tolerances();
        let atol: Vec<f64> = sys.scales().iter().map(|s| s * atol).collect();
        let (max_order, newton_tol) = (settings.max_order, settings.newton_tol);
        let (block, partial_rate) = (sys.non_stiff_block(), settings.non_stiff_rate);
        let n = sys.dim();
        Self {
            sys,
            n,
            rtol,
            atol,
            max_order,
            order: 1,
            h: 0.0,
            last: (1, 0.0),
            h_first: f64::NAN,
            d: vec![0.0; (MAX_ORDER + 3) * n],
            n_equal_steps: 0,
            coef: Coefficients::new(settings.formula),
            newton_tol,
            component_bound: settings.component_bound,
            matrix: NewtonMatrix::new(n, sys.jacobian_pattern(), block, partial_rate),
            scratch: Scratch::new(n),
            scale: vec![0.0; n],
            safety: 0.9,
            error_norm: 0.0,
            h_min: settings.h_min.unwrap_or(0.0),
            h_max: settings.h_max.unwrap_or(f64::INFINITY),
            stability: settings.stability_limit_detection.then(StabilityProbe::new),
            stats: Stats::default(),
        }
    }

    /// The state at the end of the last accepted step.
    pub fn y(&self) -> &[f64] {
        &self.d[..self.n]
    }

    #[inline(always)]
    fn rms(&self, v: &[f64]) -> f64 {
        wrms(v, &self.scale)
    }

    #[inline(always)]
    fn set_scale(&mut self, y: &[f64]) {
        for ((s, a), v) in self.scale.iter_mut().zip(&self.atol).zip(y) {
            *s = 1.0 / (a + self.rtol * v.abs());
        }
    }

    fn rhs(&mut self, mode: &S::Mode, t: f64, y: &[f64], out: &mut [f64]) {
        self.stats.rhs_evals += 1;
        self.sys.rhs(mode, t, y, out);
    }

    /// Start (or restart after an event) at order 1 from `(t, y)` with the
    /// step of Hairer's starting-step estimate, at most `h_max`.
    pub fn start(&mut self, mode: &S::Mode, t: f64, y: &[f64], h_max: f64) {
        let n = self.n;
        let mut f0 = std::mem::take(&mut self.scratch.f);
        self.rhs(mode, t, y, &mut f0);
        self.set_scale(y);
        let d0 = self.rms(y);
        let d1 = self.rms(&f0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(h_max);
        let mut y1 = std::mem::take(&mut self.scratch.y_new);
        for ((a, &b), &c) in y1.iter_mut().zip(y).zip(&f0) {
            *a = b + h0 * c;
        }
        let mut f1 = std::mem::take(&mut self.scratch.dy);
        self.rhs(mode, t + h0, &y1, &mut f1);
        for (a, &b) in f1.iter_mut().zip(&f0) {
            *a -= b;
        }
        let d2 = self.rms(&f1) / h0;
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).sqrt()
        };
        self.h = (100.0 * h0)
            .min(h1)
            .min(h_max)
            .min(self.h_max)
            .max(self.h_min);
        if self.h_first.is_nan() {
            self.h_first = self.h;
        }
        self.d[..n].copy_from_slice(y);
        for (a, &b) in self.d[n..2 * n].iter_mut().zip(&f0) {
            *a = self.h * b;
        }
        self.order = 1;
        self.n_equal_steps = 0;
        self.matrix.lu_c = f64::NAN;
        self.matrix.jac_current = false;
        self.sys.jacobian(mode, t, y, &mut self.matrix.jv);
        self.stats.jacobian_evals += 1;
        self.matrix.jac_age = 0;
        self.scratch.f = f0;
        self.scratch.y_new = y1;
        self.scratch.dy = f1;
    }

    /// Take one step from `t` (not past `t_end`): retries until the error test
    /// passes and the system accepts the new state ([`HybridSystem::check`];
    /// a rejected state halves the step). Returns the new time; the new state
    /// is [`NdfCore::y`]. Fails with a message when the step size falls below
    /// [`crate::min_step`] of `t` and the first step.
    pub fn step(&mut self, mode: &S::Mode, t: f64, t_end: f64) -> Result<f64, String> {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.step_avx2(mode, t, t_end) };
        }
        self.step_impl(mode, t, t_end)
    }

    /// [`NdfCore::step`] with its vector loops compiled for AVX2 (4 lanes
    /// instead of SSE2's 2; the same operations in the same order, so the
    /// same results).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2(&mut self, mode: &S::Mode, t: f64, t_end: f64) -> Result<f64, String> {
        self.step_impl(mode, t, t_end)
    }

    #[inline(always)]
    fn step_impl(&mut self, mode: &S::Mode, t: f64, t_end: f64) -> Result<f64, String> {
        let n = self.n;
        let floor = min_step(t, self.h_first);
        // Why the last attempt was refused (for the underflow message).
        let mut last_rejected: Option<String> = None;
        // The step size and worst weighted error of this step's last
        // rejection by the component bound alone, and whether the bound still
        // applies to this step (see the error test below).
        let mut bound_last: Option<(f64, f64)> = None;
        let mut bound_applies = true;
        // Error weights from y_n for the whole step (as CVODE).
        let yn = std::mem::take(&mut self.d);
        self.set_scale(&yn[..n]);
        self.d = yn;
        loop {
            if self.h < self.h_min && t_end - t > self.h_min {
                return Err(format!(
                    "the step fell to {:.3e} s, below the minimum step h_min = {:.3e} s \
                     (NdfSettings::h_min){}",
                    self.h,
                    self.h_min,
                    last_rejected
                        .as_deref()
                        .map_or(String::new(), |w| format!(" after: {w}"))
                ));
            }
            if self.h < floor {
                return Err(underflow_message(
                    self.h,
                    t,
                    self.h_first,
                    last_rejected.as_deref(),
                ));
            }
            let mut t_new = t + self.h;
            if t_new > t_end {
                t_new = t_end;
                let factor = (t_end - t) / self.h;
                self.change_d(factor);
                self.h = t_end - t;
            }
            let h = t_new - t;
            // `t + h` rounds to the nearest double, so the step taken is
            // `t_new - t`, off `self.h` by up to half an ulp of `t`. The
            // history is scaled to `self.h`, and the mismatch enters the
            // corrector as about `(t_new - t - self.h) f`, in the error norm
            // `|t_new - t - self.h| / self.h` times that of the first
            // difference `D_1` (about `h f`). Where that is more than
            // `ROUNDING_EFFECT_TOL` of the tolerance, the history is
            // rescaled to the step taken. On the test set's VDPOL in its fast
            // transitions (steps of 1e-9 s at t = 0.8, |f| up to 1.3e11) the
            // mismatch is 1e-7 of the step but 1 to 10 in the error norm at
            // rtol 1e-11: without the rescaling, 6412 rejected steps of
            // 26,004; with it, 22 of 7797. It costs one weighted norm of
            // `D_1` per step.
            if h != self.h {
                let mismatch = ((h - self.h) / self.h).abs();
                if mismatch * self.rms(&self.d[n..2 * n]) > ROUNDING_EFFECT_TOL {
                    self.rescale_d(h / self.h);
                    self.h = h;
                }
            }
            let order = self.order;
            let mut g = [0.0; MAX_ORDER + 1];
            for j in 1..=order {
                g[j] = self.coef.gamma[j] / self.coef.alpha[order];
            }
            let (d, y, psi) = (&self.d, &mut self.scratch.y_pred, &mut self.scratch.psi);
            match order {
                1 => predict::<1>(d, &g, y, psi),
                2 => predict::<2>(d, &g, y, psi),
                3 => predict::<3>(d, &g, y, psi),
                4 => predict::<4>(d, &g, y, psi),
                _ => predict::<5>(d, &g, y, psi),
            }
            let c = h / self.coef.alpha[order];
            let (converged, iters) = loop {
                let stale = self.matrix.stale(c);
                if stale {
                    if self.matrix.renew
                        || (!self.matrix.jac_current && self.matrix.jac_age >= JAC_MAX_AGE)
                    {
                        self.eval_jacobian(mode, t_new);
                    }
                    if !self.refactor(c) {
                        break (false, 0);
                    }
                }
                let (ok, it) = self.newton(mode, t_new, c);
                if ok {
                    break (ok, it);
                }
                if self.matrix.jac_current && self.matrix.lu_c == c {
                    // Modified Newton fails even with a fresh matrix: full
                    // Newton (Jacobian at every iterate) before cutting h.
                    // With the partial matrix the block contracts at its
                    // bound, so a failure there is the rest's own
                    // nonlinearity (the port law near equal pressures); the
                    // full matrix is the last resort.
                    let full = self.newton_full(mode, t_new, c);
                    if full.0 || !self.matrix.use_partial {
                        break full;
                    }
                    self.matrix.force_full = true;
                    if !self.refactor(c) {
                        break (false, 0);
                    }
                    break self.newton_full(mode, t_new, c);
                }
                // Retry with a fresh Jacobian, factorised at this c.
                if !self.matrix.jac_current {
                    self.eval_jacobian(mode, t_new);
                }
                if !self.refactor(c) {
                    break (false, 0);
                }
            };
            if !converged {
                self.stats.newton_failures += 1;
                last_rejected = Some(format!(
                    "Newton did not converge at t = {t_new:.6e} s, also with a fresh Jacobian"
                ));
                self.h *= 0.5;
                self.change_d(0.5);
                self.matrix.lu_c = f64::NAN;
                continue;
            }
            self.safety =
                0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
            let ec = self.coef.error_const[order];
            let mut err = ec.abs() * self.rms(&self.scratch.corr);
            // A step whose worst component exceeds `component_bound` times
            // its own tolerance is rejected too, sized by that component
            // (`NdfSettings::component_bound`), unless the bound has already
            // cut this step once and that component's error did not fall
            // with h at even half the order (a component at a kink of its
            // law, where shrinking the step does not help).
            let worst = ec.abs() * wmax(&self.scratch.corr, &self.scale) / self.component_bound;
            if bound_applies && worst > 1.0 {
                if err <= 1.0 {
                    if let Some((h_last, worst_last)) = bound_last {
                        let expected = (h / h_last).powi(order as i32 + 1);
                        bound_applies = worst <= worst_last * expected.sqrt();
                    }
                    if bound_applies {
                        bound_last = Some((h, worst));
                        err = worst;
                    }
                } else {
                    err = err.max(worst);
                }
            }
            let rejected_state = if err <= 1.0 {
                self.sys.check(mode, t_new, &self.scratch.y_new).err()
            } else {
                None
            };
            let valid = err <= 1.0 && rejected_state.is_none();
            if let Some(what) = rejected_state {
                last_rejected = Some(format!(
                    "the state at t = {t_new:.6e} s was refused: {what}"
                ));
            } else if err > 1.0 {
                last_rejected = Some(format!("the error test failed (error norm {err:.3e})"));
            }
            if !valid {
                self.stats.rejected_steps += 1;
                let factor = if err > 1.0 {
                    MIN_FACTOR.max(self.safety * err.powf(-1.0 / (order as f64 + 1.0)))
                } else {
                    REFUSED_STEP_FACTOR
                };
                self.h *= factor;
                self.change_d(factor);
                continue;
            }
            self.error_norm = err;
            self.matrix.force_full = false;
            self.stats.steps += 1;
            self.n_equal_steps += 1;
            self.matrix.jac_current = false;
            self.matrix.jac_age += 1;
            self.matrix.lu_age += 1;
            // D_{k+2} = d - D_{k+1}, D_{k+1} = d, D_i += D_{i+1} downwards.
            let (lo, hi) = self.d.split_at_mut((order + 2) * n);
            for ((a, b), &d) in hi[..n]
                .iter_mut()
                .zip(lo[(order + 1) * n..].iter_mut())
                .zip(&self.scratch.corr)
            {
                *a = d - *b;
                *b = d;
            }
            for i in (0..=order).rev() {
                let (a, b) = self.d.split_at_mut((i + 1) * n);
                for (x, &y) in a[i * n..].iter_mut().zip(&b[..n]) {
                    *x += y;
                }
            }
            self.last = (order, h);
            return Ok(t_new);
        }
    }

    /// After an accepted step without event: choose the order and step size
    /// of the next step (once the order has been held for `order + 1` steps).
    pub fn adapt(&mut self) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above).
            return unsafe { self.adapt_avx2() };
        }
        self.adapt_impl()
    }

    /// [`NdfCore::adapt`] compiled for AVX2 (as [`NdfCore::step_avx2`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn adapt_avx2(&mut self) {
        self.adapt_impl()
    }

    #[inline(always)]
    fn adapt_impl(&mut self) {
        let max_order = match &mut self.stability {
            Some(probe) => {
                probe.observe(self.last.0, self.last.1);
                probe.order_cap(self.max_order)
            }
            None => self.max_order,
        };
        if self.order > max_order {
            // A stability probe or its cap: the lower order needs only the
            // first differences of the history.
            self.order = max_order;
            self.n_equal_steps = 0;
            return;
        }
        let (n, order) = (self.n, self.order);
        if self.n_equal_steps < order + 1 {
            return;
        }
        let norm_of = |row: usize, ec: f64| ec.abs() * self.rms(&self.d[row * n..(row + 1) * n]);
        let e_m = if order > 1 {
            norm_of(order, self.coef.error_const[order - 1])
        } else {
            f64::INFINITY
        };
        let e_p = if order < max_order {
            norm_of(order + 2, self.coef.error_const[order + 1])
        } else {
            f64::INFINITY
        };
        let factors = [
            e_m.powf(-1.0 / order as f64),
            self.error_norm.powf(-1.0 / (order as f64 + 1.0)),
            e_p.powf(-1.0 / (order as f64 + 2.0)),
        ];
        let (best, fmax) =
            factors.iter().enumerate().fold(
                (1, factors[1]),
                |b, (i, &f)| if f > b.1 { (i, f) } else { b },
            );
        let factor = MAX_FACTOR.min(self.safety * fmax).min(self.h_max / self.h);
        if best == 1 && (1.0..KEEP_STEP_BELOW).contains(&factor) {
            // Not worth a change of the history; look again after another
            // `order + 1` steps, as after a change (SciPy's `BDF` changes
            // every time, CVODE waits `q + 1` steps between order decisions).
            self.n_equal_steps = 0;
            return;
        }
        self.order = order + best - 1;
        self.h *= factor;
        self.change_d(factor);
    }
}

/// The work vectors of a step, each `n` long (`tmp`: `(MAX_ORDER + 1) n`).
struct Scratch {
    /// Predicted state.
    y_pred: Vec<f64>,
    /// `psi` of the corrector equation.
    psi: Vec<f64>,
    /// Accumulated correction `y - y_pred`.
    corr: Vec<f64>,
    /// Newton iterate.
    y_new: Vec<f64>,
    /// Right-hand side at the iterate.
    f: Vec<f64>,
    /// Newton increment (and residual).
    dy: Vec<f64>,
    /// The last Newton increment.
    last_dy: Vec<f64>,
    /// Rescaled differences of a step-size change; the trial point,
    /// correction and simplified increment of damped full Newton.
    tmp: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Self {
            y_pred: vec![0.0; n],
            psi: vec![0.0; n],
            corr: vec![0.0; n],
            y_new: vec![0.0; n],
            f: vec![0.0; n],
            dy: vec![0.0; n],
            last_dy: vec![0.0; n],
            tmp: vec![0.0; (MAX_ORDER + 1) * n],
        }
    }
}
