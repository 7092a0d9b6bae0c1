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

use super::kernels::{predict, wrms};
use super::{Formula, NdfSettings};
use crate::hybrid::{HybridSystem, Stats};
use crate::linalg::partial::PartialFactor;
use crate::linalg::reduced::ReducedFactor;

/// Highest order.
pub(crate) const MAX_ORDER: usize = 5;
const NEWTON_MAXITER: usize = 4;
/// Smallest step as a fraction of the final time.
const MIN_STEP_OF_SPAN: f64 = 1e-12;
/// Iterations of the full-Newton rescue.
const FULL_NEWTON_MAXITER: usize = 8;
/// Halvings of a Newton increment allowed per corrector solve.
const NEWTON_BACKTRACKS: usize = 2;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// A step may grow by less than this without a change (CVODE's 1.5 is coarser).
const KEEP_STEP_BELOW: f64 = 1.2;
/// Refactorise when `c = h / alpha` has moved by more than this fraction ...
const LU_C_CHANGE: f64 = 0.3;
/// ... or after this many steps (CVODE: 20) ...
const LU_MAX_AGE: usize = 20;
/// ... and re-evaluate the Jacobian first once it is this many steps old (CVODE: 50).
const JAC_MAX_AGE: usize = 50;
/// Klopfenstein-Shampine NDF coefficients (`ode15s`), order 0..=5.
const KAPPA_NDF: [f64; 6] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// `R(order, factor)` of the step-size change, `(order+1)^2`, row-major in a 6x6.
fn compute_r(order: usize, factor: f64) -> [[f64; 6]; 6] {
    let mut r = [[0.0; 6]; 6];
    r[0][..=order].fill(1.0);
    for i in 1..=order {
        for j in 0..=order {
            let m = if j == 0 {
                0.0
            } else {
                (i as f64 - 1.0 - factor * j as f64) / i as f64
            };
            r[i][j] = r[i - 1][j] * m;
        }
    }
    r
}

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
    d: Vec<f64>,
    n_equal_steps: usize,
    alpha: [f64; 6],
    gamma: [f64; 6],
    error_const: [f64; 6],
    newton_tol: f64,
    jv: Vec<f64>,
    jac_current: bool,
    /// Newton contraction rate carried between corrector solves (CVODE's
    /// `crate`), reset to 1 with each new matrix.
    rate_est: f64,
    /// Accepted steps since the Jacobian and since the factorisation.
    jac_age: usize,
    lu_age: usize,
    /// The full Newton matrix's factors, planned when first needed (with a
    /// partial matrix they may never be).
    lu: Option<ReducedFactor>,
    /// The Newton matrix's pattern (the system's, then the diagonal).
    pattern: Vec<(usize, usize)>,
    /// The Newton matrix without the non-stiff block's couplings, with the
    /// block's `omega_max`; used while `c omega_max <= partial_rate`.
    partial: Option<(PartialFactor, f64)>,
    partial_rate: f64,
    /// The current factors are the partial ones.
    use_partial: bool,
    /// Factorise the full matrix for the rest of this step (the partial one
    /// did not converge).
    force_full: bool,
    lu_c: f64,
    vals: Vec<f64>,
    y_pred: Vec<f64>,
    psi: Vec<f64>,
    corr: Vec<f64>,
    y_new: Vec<f64>,
    f: Vec<f64>,
    dy: Vec<f64>,
    /// The last Newton increment.
    last_dy: Vec<f64>,
    /// Error weights `1 / (atol_i + rtol |y_i|)`.
    scale: Vec<f64>,
    tmp: Vec<f64>,
    safety: f64,
    error_norm: f64,
    /// Work counters (wall time excluded).
    pub stats: Stats,
}

impl<'a, S: HybridSystem> NdfCore<'a, S> {
    /// A stepper for `sys` with `settings`: absolute tolerances `atol` times
    /// [`HybridSystem::scales`], Newton matrices that leave out the
    /// couplings of [`HybridSystem::non_stiff_block`] while
    /// `c omega_max <= non_stiff_rate`.
    pub fn new(sys: &'a S, settings: &NdfSettings) -> Self {
        let rtol = settings.rtol;
        let atol: Vec<f64> = sys.scales().iter().map(|s| s * settings.atol).collect();
        let (max_order, newton_tol) = (settings.max_order, settings.newton_tol);
        let (block, partial_rate) = (sys.non_stiff_block(), settings.non_stiff_rate);
        let n = sys.dim();
        let mut pattern = sys.jacobian_pattern();
        let np = pattern.len();
        pattern.extend((0..n).map(|i| (i, i)));
        let partial = block
            .filter(|b| partial_rate > 0.0 && !b.components.is_empty())
            .map(|b| (PartialFactor::plan(n, &pattern, &b.components), b.omega_max));
        let mut gamma = [0.0; 6];
        for k in 1..=MAX_ORDER {
            gamma[k] = gamma[k - 1] + 1.0 / k as f64;
        }
        let kappa = match settings.formula {
            Formula::Ndf => KAPPA_NDF,
            Formula::Bdf => [0.0; 6],
        };
        let mut alpha = [0.0; 6];
        let mut error_const = [0.0; 6];
        for k in 0..=MAX_ORDER {
            alpha[k] = (1.0 - kappa[k]) * gamma[k];
            error_const[k] = kappa[k] * gamma[k] + 1.0 / (k as f64 + 1.0);
        }
        let mut vals = vec![0.0; np + n];
        vals[np..].fill(1.0);
        Self {
            sys,
            n,
            rtol,
            atol,
            max_order,
            order: 1,
            h: 0.0,
            last: (1, 0.0),
            d: vec![0.0; (MAX_ORDER + 3) * n],
            n_equal_steps: 0,
            alpha,
            gamma,
            error_const,
            newton_tol,
            jv: vec![0.0; np],
            jac_current: false,
            rate_est: 1.0,
            jac_age: 0,
            lu_age: 0,
            lu: None,
            partial,
            pattern,
            partial_rate,
            use_partial: false,
            force_full: false,
            lu_c: f64::NAN,
            vals,
            y_pred: vec![0.0; n],
            psi: vec![0.0; n],
            corr: vec![0.0; n],
            y_new: vec![0.0; n],
            f: vec![0.0; n],
            dy: vec![0.0; n],
            last_dy: vec![0.0; n],
            scale: vec![0.0; n],
            tmp: vec![0.0; (MAX_ORDER + 1) * n],
            safety: 0.9,
            error_norm: 0.0,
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
        let mut f0 = std::mem::take(&mut self.f);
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
        let mut y1 = std::mem::take(&mut self.y_new);
        for ((a, &b), &c) in y1.iter_mut().zip(y).zip(&f0) {
            *a = b + h0 * c;
        }
        let mut f1 = std::mem::take(&mut self.dy);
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
        self.h = (100.0 * h0).min(h1).min(h_max);
        self.d[..n].copy_from_slice(y);
        for (a, &b) in self.d[n..2 * n].iter_mut().zip(&f0) {
            *a = self.h * b;
        }
        self.order = 1;
        self.n_equal_steps = 0;
        self.lu_c = f64::NAN;
        self.jac_current = false;
        self.sys.jacobian(mode, t, y, &mut self.jv);
        self.stats.jacobian_evals += 1;
        self.jac_age = 0;
        self.f = f0;
        self.y_new = y1;
        self.dy = f1;
    }

    /// Rescale the differences for a step-size change by `factor`.
    #[inline(always)]
    fn change_d(&mut self, factor: f64) {
        let (n, order) = (self.n, self.order);
        let r = compute_r(order, factor);
        let u = compute_r(order, 1.0);
        let mut ru = [[0.0; 6]; 6];
        for i in 0..=order {
            for j in 0..=order {
                ru[i][j] = (0..=order).map(|m| r[i][m] * u[m][j]).sum();
            }
        }
        self.tmp[..(order + 1) * n].fill(0.0);
        for j in 1..=order {
            let out = &mut self.tmp[j * n..(j + 1) * n];
            for i in 1..=order {
                let w = ru[i][j];
                for (o, &x) in out.iter_mut().zip(&self.d[i * n..(i + 1) * n]) {
                    *o += w * x;
                }
            }
        }
        self.d[n..(order + 1) * n].copy_from_slice(&self.tmp[n..(order + 1) * n]);
        self.n_equal_steps = 0;
    }

    fn refactor(&mut self, c: f64) -> bool {
        let np = self.jv.len();
        for (v, &j) in self.vals[..np].iter_mut().zip(&self.jv) {
            *v = -c * j;
        }
        self.stats.factorisations += 1;
        self.lu_age = 0;
        self.rate_est = 1.0;
        let rate = self.partial_rate;
        let force_full = self.force_full;
        let ok = match self.partial.as_mut() {
            Some((pf, omega)) if !force_full && c * *omega <= rate => {
                self.use_partial = true;
                pf.factor(&self.vals).is_ok()
            }
            _ => {
                self.use_partial = false;
                let (n, pattern) = (self.n, &self.pattern);
                self.lu
                    .get_or_insert_with(|| ReducedFactor::plan(n, pattern))
                    .factor(&self.vals)
                    .is_ok()
            }
        };
        self.lu_c = if ok { c } else { f64::NAN };
        ok
    }

    /// The contraction rate the partial matrix is known to have at `c`
    /// (0 with the full matrix).
    fn partial_floor(&self, c: f64) -> f64 {
        match &self.partial {
            Some((_, omega)) if self.use_partial => c * omega,
            _ => 0.0,
        }
    }

    /// Solve with the current factors.
    #[inline(always)]
    fn solve(&self, b: &mut [f64]) {
        match &self.partial {
            Some((pf, _)) if self.use_partial => pf.solve(b),
            _ => self
                .lu
                .as_ref()
                .expect("full factors exist once used")
                .solve(b),
        }
    }

    fn eval_jacobian(&mut self, mode: &S::Mode, t: f64) {
        let y = std::mem::take(&mut self.y_pred);
        self.eval_jacobian_at(mode, t, &y);
        self.y_pred = y;
    }

    fn eval_jacobian_at(&mut self, mode: &S::Mode, t: f64, y: &[f64]) {
        self.sys.jacobian(mode, t, y, &mut self.jv);
        self.stats.jacobian_evals += 1;
        self.jac_current = true;
        self.jac_age = 0;
    }

    /// Modified Newton on the corrector; returns (converged, iterations).
    ///
    /// Converged once `rate / (1 - rate) * |increment|` (the estimated
    /// remaining error) is below the Newton tolerance; on the first
    /// iteration with the rate carried over from earlier solves with the
    /// same matrix (as CVODE), which saves about one iteration in eight.
    ///
    /// When an increment comes out no smaller than the one before (rate >= 1),
    /// the previous increment is halved instead of giving up, at most
    /// [`NEWTON_BACKTRACKS`] times: near equal port pressures the residual
    /// behaves like `sign(x) sqrt|x|`, on which full Newton steps jump from
    /// `x` to `-x` forever while the half step lands on the root.
    #[inline(always)]
    fn newton(&mut self, mode: &S::Mode, t_new: f64, c: f64) -> (bool, usize) {
        self.y_new.copy_from_slice(&self.y_pred);
        self.corr.fill(0.0);
        let mut dy_norm_old = f64::NAN;
        let mut f = std::mem::take(&mut self.f);
        let mut dy = std::mem::take(&mut self.dy);
        let mut last = std::mem::take(&mut self.last_dy);
        let mut backtracks = 0;
        let mut result = (false, 0);
        let mut k = 0;
        while k < NEWTON_MAXITER + 2 * backtracks {
            let y = std::mem::take(&mut self.y_new);
            self.rhs(mode, t_new, &y, &mut f);
            self.y_new = y;
            self.stats.newton_iterations += 1;
            k += 1;
            result = (false, k);
            for (((o, &fi), &p), &d) in dy.iter_mut().zip(&f).zip(&self.psi).zip(&self.corr) {
                *o = c * fi - p - d;
            }
            self.solve(&mut dy);
            if c != self.lu_c {
                // Factors of I - c' J for I - c J: scale the stiff part of the
                // correction back (CVODE's 2 / (1 + c / c')).
                let g = 2.0 / (1.0 + c / self.lu_c);
                dy.iter_mut().for_each(|v| *v *= g);
            }
            let dy_norm = self.rms(&dy);
            if !dy_norm.is_finite() {
                // A non-finite derivative (or a singular solve) anywhere.
                break;
            }
            let rate = dy_norm / dy_norm_old;
            if rate >= 1.0 && backtracks < NEWTON_BACKTRACKS {
                backtracks += 1;
                for (((y, cr), l), _) in self
                    .y_new
                    .iter_mut()
                    .zip(self.corr.iter_mut())
                    .zip(last.iter_mut())
                    .zip(&dy)
                {
                    *l *= 0.5;
                    *y -= *l;
                    *cr -= *l;
                }
                dy_norm_old = f64::NAN;
                continue;
            }
            let left = (NEWTON_MAXITER + 2 * backtracks).saturating_sub(k - 1);
            if rate.is_finite()
                && (rate >= 1.0
                    || rate.powi(left as i32) / (1.0 - rate) * dy_norm > self.newton_tol)
            {
                break;
            }
            for ((y, cr), &d) in self.y_new.iter_mut().zip(self.corr.iter_mut()).zip(&dy) {
                *y += d;
                *cr += d;
            }
            // Keep the increment for a backtrack; the next residual
            // overwrites the other buffer.
            std::mem::swap(&mut dy, &mut last);
            if rate.is_finite() {
                self.rate_est = rate.max(0.3 * self.rate_est);
            }
            // On the first iteration the rate is the one carried over. With
            // the partial matrix the block's updates alternate between its
            // positions and velocities, so the ratio of two updates can
            // understate the contraction: it is taken as at least the
            // block's bound `c omega_max`.
            let r = if rate.is_finite() {
                rate
            } else {
                self.rate_est
            }
            .max(self.partial_floor(c));
            if dy_norm == 0.0 || (r < 1.0 && r / (1.0 - r) * dy_norm < self.newton_tol) {
                result = (true, k);
                break;
            }
            dy_norm_old = dy_norm;
        }
        self.f = f;
        self.dy = dy;
        self.last_dy = last;
        result
    }

    /// Full Newton on the corrector: the Jacobian re-evaluated and the matrix
    /// refactorised at every iterate, at most [`FULL_NEWTON_MAXITER`]
    /// iterations; converged once an increment is below the Newton
    /// tolerance. For the corrector near a kink of the right-hand side (the
    /// regularised port law near equal pressures), where the slope at the
    /// predictor is not the slope at the solution.
    fn newton_full(&mut self, mode: &S::Mode, t_new: f64, c: f64) -> (bool, usize) {
        self.y_new.copy_from_slice(&self.y_pred);
        self.corr.fill(0.0);
        let mut f = std::mem::take(&mut self.f);
        let mut dy = std::mem::take(&mut self.dy);
        let mut result = (false, FULL_NEWTON_MAXITER);
        for k in 0..FULL_NEWTON_MAXITER {
            let y = std::mem::take(&mut self.y_new);
            self.rhs(mode, t_new, &y, &mut f);
            if k > 0 {
                self.eval_jacobian_at(mode, t_new, &y);
            }
            self.y_new = y;
            self.stats.newton_iterations += 1;
            if k > 0 && !self.refactor(c) {
                result = (false, k + 1);
                break;
            }
            for (((o, &fi), &p), &d) in dy.iter_mut().zip(&f).zip(&self.psi).zip(&self.corr) {
                *o = c * fi - p - d;
            }
            self.solve(&mut dy);
            let dy_norm = self.rms(&dy);
            if !dy_norm.is_finite() {
                result = (false, k + 1);
                break;
            }
            for ((y, cr), &d) in self.y_new.iter_mut().zip(self.corr.iter_mut()).zip(&dy) {
                *y += d;
                *cr += d;
            }
            if dy_norm <= self.newton_tol {
                result = (true, k + 1);
                break;
            }
        }
        self.f = f;
        self.dy = dy;
        result
    }

    /// Take one step from `t` (not past `t_end`): retries until the error test
    /// passes and the system accepts the new state ([`HybridSystem::check`];
    /// a rejected state halves the step). Returns the new time; the new state
    /// is [`NdfCore::y`]. Fails with a message when the step size falls below
    /// 10 ulps of `t` or 1e-12 of `t_end`.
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
        // Smallest step: 10 ulps of t, and never below 1e-12 of the span
        // (a step that small makes no progress a user could wait for).
        let min_step = (10.0 * t.abs() * f64::EPSILON).max(MIN_STEP_OF_SPAN * t_end.abs());
        // Why the last attempt was refused (for the underflow message).
        let mut last_rejected: Option<String> = None;
        // Error weights from y_n for the whole step (as CVODE).
        let yn = std::mem::take(&mut self.d);
        self.set_scale(&yn[..n]);
        self.d = yn;
        loop {
            if self.h < min_step {
                let why = last_rejected.map_or(String::new(), |w| format!(" after: {w}"));
                return Err(format!("step size underflow (h = {:.3e} s){why}", self.h));
            }
            let mut t_new = t + self.h;
            if t_new > t_end {
                t_new = t_end;
                let factor = (t_end - t) / self.h;
                self.change_d(factor);
                self.h = t_end - t;
            }
            let h = t_new - t;
            let order = self.order;
            let mut g = [0.0; MAX_ORDER + 1];
            for j in 1..=order {
                g[j] = self.gamma[j] / self.alpha[order];
            }
            let (d, y, psi) = (&self.d, &mut self.y_pred, &mut self.psi);
            match order {
                1 => predict::<1>(d, &g, y, psi),
                2 => predict::<2>(d, &g, y, psi),
                3 => predict::<3>(d, &g, y, psi),
                4 => predict::<4>(d, &g, y, psi),
                _ => predict::<5>(d, &g, y, psi),
            }
            let c = h / self.alpha[order];
            let (converged, iters) = loop {
                let stale = !(self.lu_c.is_finite()
                    && (c / self.lu_c - 1.0).abs() <= LU_C_CHANGE
                    && self.lu_age < LU_MAX_AGE);
                if stale {
                    if !self.jac_current && self.jac_age >= JAC_MAX_AGE {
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
                if self.jac_current && self.lu_c == c {
                    // Modified Newton fails even with a fresh matrix: full
                    // Newton (Jacobian at every iterate) before cutting h.
                    // With the partial matrix the block contracts at its
                    // bound, so a failure there is the rest's own
                    // nonlinearity (the port law near equal pressures); the
                    // full matrix is the last resort.
                    let full = self.newton_full(mode, t_new, c);
                    if full.0 || !self.use_partial {
                        break full;
                    }
                    self.force_full = true;
                    if !self.refactor(c) {
                        break (false, 0);
                    }
                    break self.newton_full(mode, t_new, c);
                }
                // Retry with a fresh Jacobian, factorised at this c.
                if !self.jac_current {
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
                self.lu_c = f64::NAN;
                continue;
            }
            self.safety =
                0.9 * (2 * NEWTON_MAXITER + 1) as f64 / (2 * NEWTON_MAXITER + iters) as f64;
            let ec = self.error_const[order];
            let err = ec.abs() * self.rms(&self.corr);
            let rejected_state = if err <= 1.0 {
                self.sys.check(mode, t_new, &self.y_new).err()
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
                    0.5
                };
                self.h *= factor;
                self.change_d(factor);
                continue;
            }
            self.error_norm = err;
            self.force_full = false;
            self.stats.steps += 1;
            self.n_equal_steps += 1;
            self.jac_current = false;
            self.jac_age += 1;
            self.lu_age += 1;
            // D_{k+2} = d - D_{k+1}, D_{k+1} = d, D_i += D_{i+1} downwards.
            let (lo, hi) = self.d.split_at_mut((order + 2) * n);
            for ((a, b), &d) in hi[..n]
                .iter_mut()
                .zip(lo[(order + 1) * n..].iter_mut())
                .zip(&self.corr)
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

    /// The interpolating polynomial of the last accepted step (ending at
    /// `t_n`) at `t`, into `out`.
    pub fn interpolate(&self, t_n: f64, t: f64, out: &mut [f64]) {
        let n = self.n;
        let (order, h) = self.last;
        let s = (t - t_n) / h;
        out.copy_from_slice(&self.d[..n]);
        let mut p = 1.0;
        for j in 1..=order {
            p *= (s + (j - 1) as f64) / j as f64;
            for (o, &x) in out.iter_mut().zip(&self.d[j * n..(j + 1) * n]) {
                *o += p * x;
            }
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
        let (n, order) = (self.n, self.order);
        if self.n_equal_steps < order + 1 {
            return;
        }
        let norm_of = |row: usize, ec: f64| ec.abs() * self.rms(&self.d[row * n..(row + 1) * n]);
        let e_m = if order > 1 {
            norm_of(order, self.error_const[order - 1])
        } else {
            f64::INFINITY
        };
        let e_p = if order < self.max_order {
            norm_of(order + 2, self.error_const[order + 1])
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
        let factor = MAX_FACTOR.min(self.safety * fmax);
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
