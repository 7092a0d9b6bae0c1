//! The history of the NDF step: the backward differences `D`, rescaled on a
//! step-size change, and the interpolating polynomial they define.

use super::super::coefficients::compute_r;
use super::NdfCore;
use crate::hybrid::HybridSystem;

impl<S: HybridSystem> NdfCore<'_, S> {
    /// Rescale the differences for a step-size change by `factor` (the
    /// order and step-size selection then wait `order + 1` steps).
    #[inline(always)]
    pub(super) fn change_d(&mut self, factor: f64) {
        self.rescale_d(factor);
        self.n_equal_steps = 0;
    }

    /// Rescale the differences for a step-size change by `factor`, counting
    /// the step as equal to the last (for the rounding of `t + h`).
    #[inline(always)]
    pub(super) fn rescale_d(&mut self, factor: f64) {
        let (n, order) = (self.n, self.order);
        let r = compute_r(order, factor);
        let u = compute_r(order, 1.0);
        let mut ru = [[0.0; 6]; 6];
        for i in 0..=order {
            for j in 0..=order {
                ru[i][j] = (0..=order).map(|m| r[i][m] * u[m][j]).sum();
            }
        }
        self.scratch.tmp[..(order + 1) * n].fill(0.0);
        for j in 1..=order {
            let out = &mut self.scratch.tmp[j * n..(j + 1) * n];
            for i in 1..=order {
                let w = ru[i][j];
                for (o, &x) in out.iter_mut().zip(&self.d[i * n..(i + 1) * n]) {
                    *o += w * x;
                }
            }
        }
        self.d[n..(order + 1) * n].copy_from_slice(&self.scratch.tmp[n..(order + 1) * n]);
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
}
