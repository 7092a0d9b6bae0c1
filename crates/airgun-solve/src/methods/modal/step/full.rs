//! Full Newton on both stages of the modal step: the rescue when the
//! simplified iteration, with a Jacobian fresh at the step's start, does not
//! converge.
//!
//! Near equal port pressures the port law's residual goes like
//! `sign(x) sqrt|x|`, whose slope at the step's start is not its slope at
//! the solution: on the benchmark at 40 elements and rtol 1e-5, before the
//! pellet moves, the breech gas mass of the second stage kept increments of
//! 0.03 to 0.2 of its tolerance at contraction rates of 0.9 to 1.0, and 78
//! of the shot's 80 rejected steps were such Newton failures, each cutting
//! the step by 4 with a slow regrowth. Here each stage's column block of
//! the Newton matrix takes the Jacobian at that stage's iterate, refreshed
//! at every iteration, and each increment is damped by Deuflhard's natural
//! monotonicity test (taken whole only if the simplified increment at the
//! new point, with the same factors, is smaller), as the native NDF's
//! `newton_full`.

use super::{Coupling, ModalRadau, A, C};
use crate::hybrid::HybridSystem;

/// Iterations of the rescue.
const MAX_ITER: usize = 8;
/// Halvings of one increment.
const HALVINGS: usize = 4;

impl<S: HybridSystem> ModalRadau<'_, S> {
    /// The residual `y0 + h (A (x) I) f(Z) - Z` of the stages `z` into
    /// `full_work[..2m]` (the stage right-hand sides into `f`).
    // Stage indices as in `a_ij`.
    #[allow(clippy::needless_range_loop)]
    fn full_residual(&mut self, mode: &S::Mode, t: f64, h: f64, cp: &Coupling) {
        let m = self.rest.len();
        self.stats.newton_iterations += 1;
        self.stage_rhs(mode, t, h, cp);
        for i in 0..2 {
            for k in 0..m {
                let af = h * (A[i][0] * self.f[k] + A[i][1] * self.f[m + k]);
                self.full_work[i * m + k] = self.y0[k] + af - self.z[i * m + k];
            }
        }
    }

    /// Each stage's Jacobian of the rest at its iterate into `jac_stages`
    /// (the chain's last node from the modes' response, as the stage's
    /// right-hand side sees it); `false` if the system refuses a stage.
    fn stage_jacobians(&mut self, mode: &S::Mode, t: f64, h: f64, cp: &Coupling) -> bool {
        let m = self.rest.len();
        let ex = self.end.0;
        let x0 = self.y0[ex];
        let d = [self.z[ex] - x0, self.z[m + ex] - x0];
        for (i, c) in C.iter().enumerate() {
            for (k, &g) in self.rest.iter().enumerate() {
                self.yw[g] = self.z[i * m + k];
            }
            let at = |q: usize| cp.free[i][q] + cp.d[i][q][0] * d[0] + cp.d[i][q][1] * d[1];
            self.yw[self.last.0] = at(0);
            self.yw[self.last.1] = at(1);
            if self.sys.check(mode, t + c * h, &self.yw).is_err() {
                return false;
            }
            self.sys
                .jacobian(mode, t + c * h, &self.yw, &mut self.jvals);
            self.stats.jacobian_evals += 1;
            let jac = &mut self.jac_stages[i * m * m..(i + 1) * m * m];
            jac.fill(0.0);
            for &(k, r, col) in &self.jsel {
                jac[r * m + col] += self.jvals[k];
            }
        }
        true
    }

    /// Full Newton from the stages in `z`; `true` once an increment is below
    /// the Newton tolerance. Leaves `lu` holding other factors than those of
    /// `factored` (the caller clears it).
    pub(super) fn newton_full(&mut self, mode: &S::Mode, t: f64, h: f64, cp: &Coupling) -> bool {
        let mm = 2 * self.rest.len();
        self.full_residual(mode, t, h, cp);
        for k in 0..MAX_ITER {
            if !self.stage_jacobians(mode, t, h, cp) {
                return false;
            }
            self.assemble(h, cp, true);
            self.stats.factorisations += 1;
            if self.lu.refactor(&self.mat).is_err() {
                return false;
            }
            self.dz.copy_from_slice(&self.full_work[..mm]);
            self.lu.solve(&mut self.dz);
            let dz = self.norm(&self.dz);
            if !dz.is_finite() {
                return false;
            }
            if dz <= self.newton_tol {
                for (z, d) in self.z.iter_mut().zip(&self.dz) {
                    *z += d;
                }
                return true;
            }
            if k + 1 == MAX_ITER {
                break;
            }
            // The trial point z + lambda dz, halved until the simplified
            // increment there is smaller than dz.
            self.full_work[mm..2 * mm].copy_from_slice(&self.z);
            let mut lambda = 1.0;
            for halving in 0..=HALVINGS {
                for i in 0..mm {
                    self.z[i] = self.full_work[mm + i] + lambda * self.dz[i];
                }
                self.full_residual(mode, t, h, cp);
                self.full_work.copy_within(..mm, 2 * mm);
                let mut simplified = std::mem::take(&mut self.full_work);
                self.lu.solve(&mut simplified[2 * mm..3 * mm]);
                let s = self.norm(&simplified[2 * mm..3 * mm]);
                self.full_work = simplified;
                if (s.is_finite() && s < dz) || halving == HALVINGS {
                    break;
                }
                lambda *= 0.5;
            }
        }
        false
    }
}
