//! The corrector solves of the NDF step: modified Newton with the carried
//! contraction rate and backtracking, and the full-Newton rescue.

use super::{
    NdfCore, FULL_NEWTON_HALVINGS, FULL_NEWTON_MAXITER, NEWTON_BACKTRACKS, NEWTON_MAXITER,
};
use crate::hybrid::HybridSystem;

impl<S: HybridSystem> NdfCore<'_, S> {
    /// Factorise `I - c J`, counted.
    pub(super) fn refactor(&mut self, c: f64) -> bool {
        self.stats.factorisations += 1;
        self.matrix.refactor(c)
    }

    pub(super) fn eval_jacobian(&mut self, mode: &S::Mode, t: f64) {
        let y = std::mem::take(&mut self.scratch.y_pred);
        self.eval_jacobian_at(mode, t, &y);
        self.matrix.renew = false;
        self.scratch.y_pred = y;
    }

    pub(super) fn eval_jacobian_at(&mut self, mode: &S::Mode, t: f64, y: &[f64]) {
        self.sys.jacobian(mode, t, y, &mut self.matrix.jv);
        self.stats.jacobian_evals += 1;
        self.matrix.jac_current = true;
        self.matrix.jac_age = 0;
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
    pub(super) fn newton(&mut self, mode: &S::Mode, t_new: f64, c: f64) -> (bool, usize) {
        self.scratch.y_new.copy_from_slice(&self.scratch.y_pred);
        self.scratch.corr.fill(0.0);
        let mut dy_norm_old = f64::NAN;
        let mut f = std::mem::take(&mut self.scratch.f);
        let mut dy = std::mem::take(&mut self.scratch.dy);
        let mut last = std::mem::take(&mut self.scratch.last_dy);
        let mut backtracks = 0;
        let mut result = (false, 0);
        let mut k = 0;
        while k < NEWTON_MAXITER + 2 * backtracks {
            let y = std::mem::take(&mut self.scratch.y_new);
            self.rhs(mode, t_new, &y, &mut f);
            self.scratch.y_new = y;
            self.stats.newton_iterations += 1;
            k += 1;
            result = (false, k);
            residual_into(&mut dy, c, &f, &self.scratch.psi, &self.scratch.corr);
            self.matrix.solve(&mut dy);
            if c != self.matrix.lu_c {
                // Factors of I - c' J for I - c J: scale the stiff part of the
                // correction back (CVODE's 2 / (1 + c / c')).
                let g = 2.0 / (1.0 + c / self.matrix.lu_c);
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
                    .scratch
                    .y_new
                    .iter_mut()
                    .zip(self.scratch.corr.iter_mut())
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
            for ((y, cr), &d) in self
                .scratch
                .y_new
                .iter_mut()
                .zip(self.scratch.corr.iter_mut())
                .zip(&dy)
            {
                *y += d;
                *cr += d;
            }
            // Keep the increment for a backtrack; the next residual
            // overwrites the other buffer.
            std::mem::swap(&mut dy, &mut last);
            if rate.is_finite() {
                self.matrix.rate_est = rate.max(0.3 * self.matrix.rate_est);
            }
            // On the first iteration the rate is the one carried over. With
            // the partial matrix the block's updates alternate between its
            // positions and velocities, so the ratio of two updates can
            // understate the contraction: it is taken as at least the
            // block's bound `c omega_max`.
            let r = if rate.is_finite() {
                rate
            } else {
                self.matrix.rate_est
            }
            .max(self.matrix.partial_floor(c));
            if dy_norm == 0.0 || (r < 1.0 && r / (1.0 - r) * dy_norm < self.newton_tol) {
                result = (true, k);
                break;
            }
            dy_norm_old = dy_norm;
        }
        self.scratch.f = f;
        self.scratch.dy = dy;
        self.scratch.last_dy = last;
        result
    }

    /// Full Newton on the corrector: the Jacobian re-evaluated and the matrix
    /// refactorised at every iterate, at most [`FULL_NEWTON_MAXITER`]
    /// iterations; converged once an increment is below the Newton
    /// tolerance. For the corrector near a kink of the right-hand side (the
    /// regularised port law near equal pressures), where the slope at the
    /// predictor is not the slope at the solution.
    ///
    /// Damped (Deuflhard's natural monotonicity test): an increment is taken
    /// whole only if the simplified increment at the new point (same factors)
    /// is smaller than it; otherwise it is halved, at most
    /// [`FULL_NEWTON_HALVINGS`] times. Far outside the port law's regularised
    /// zone the residual goes like `sign(x) sqrt|x|`, on which undamped Newton
    /// jumps from `x` to `-x` forever (seen at loose tolerances with ports as
    /// wide as the chamber: thousands of failed steps a shot).
    pub(super) fn newton_full(&mut self, mode: &S::Mode, t_new: f64, c: f64) -> (bool, usize) {
        self.scratch.y_new.copy_from_slice(&self.scratch.y_pred);
        self.scratch.corr.fill(0.0);
        let mut f = std::mem::take(&mut self.scratch.f);
        let mut dy = std::mem::take(&mut self.scratch.dy);
        // Residual at the current iterate, and the trial increment.
        let mut res = std::mem::take(&mut self.scratch.last_dy);
        let mut trial = std::mem::take(&mut self.scratch.tmp);
        let n = self.n;
        let mut result = (false, FULL_NEWTON_MAXITER);
        // The residual at the iterate `y` with correction `corr` into `res`.
        let residual =
            |core: &mut Self, f: &mut Vec<f64>, res: &mut [f64], y: &[f64], corr: &[f64]| {
                core.rhs(mode, t_new, y, f);
                core.stats.newton_iterations += 1;
                residual_into(res, c, f, &core.scratch.psi, corr);
            };
        {
            // At the predictor (the correction is zero).
            let (y, corr) = (
                std::mem::take(&mut self.scratch.y_new),
                std::mem::take(&mut self.scratch.corr),
            );
            residual(self, &mut f, &mut res, &y, &corr);
            (self.scratch.y_new, self.scratch.corr) = (y, corr);
        }
        for k in 0..FULL_NEWTON_MAXITER {
            if k > 0 {
                let y = std::mem::take(&mut self.scratch.y_new);
                self.eval_jacobian_at(mode, t_new, &y);
                self.scratch.y_new = y;
                if !self.refactor(c) {
                    result = (false, k + 1);
                    break;
                }
            }
            dy.copy_from_slice(&res);
            self.matrix.solve(&mut dy);
            let dy_norm = self.rms(&dy);
            if !dy_norm.is_finite() {
                result = (false, k + 1);
                break;
            }
            if dy_norm <= self.newton_tol {
                for ((y, cr), &d) in self
                    .scratch
                    .y_new
                    .iter_mut()
                    .zip(self.scratch.corr.iter_mut())
                    .zip(&dy)
                {
                    *y += d;
                    *cr += d;
                }
                result = (true, k + 1);
                break;
            }
            if k + 1 == FULL_NEWTON_MAXITER {
                break;
            }

            // The trial point y + lambda dy, halved until the simplified
            // increment there (these factors) is smaller than dy.
            let mut lambda = 1.0;
            let (y_t, rest) = trial.split_at_mut(n);
            let (corr_t, rest) = rest.split_at_mut(n);
            let simplified = &mut rest[..n];
            for halving in 0..=FULL_NEWTON_HALVINGS {
                for i in 0..n {
                    y_t[i] = self.scratch.y_new[i] + lambda * dy[i];
                    corr_t[i] = self.scratch.corr[i] + lambda * dy[i];
                }
                residual(self, &mut f, &mut res, y_t, corr_t);
                simplified.copy_from_slice(&res);
                self.matrix.solve(simplified);
                let s_norm = self.rms(simplified);
                if (s_norm.is_finite() && s_norm < dy_norm) || halving == FULL_NEWTON_HALVINGS {
                    break;
                }
                lambda *= 0.5;
            }
            self.scratch.y_new.copy_from_slice(y_t);
            self.scratch.corr.copy_from_slice(corr_t);
        }
        self.scratch.f = f;
        self.scratch.dy = dy;
        self.scratch.last_dy = res;
        self.scratch.tmp = trial;
        // A failed full Newton leaves the Jacobian of its last iterate.
        self.matrix.renew |= !result.0 && result.1 > 1;
        result
    }
}

/// The corrector residual `c f - psi - corr` into `out`.
#[inline(always)]
fn residual_into(out: &mut [f64], c: f64, f: &[f64], psi: &[f64], corr: &[f64]) {
    for (((o, &fi), &p), &d) in out.iter_mut().zip(f).zip(psi).zip(corr) {
        *o = c * fi - p - d;
    }
}
