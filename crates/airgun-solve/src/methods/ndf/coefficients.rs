//! The coefficients of the variable-order NDF/BDF formulas: `gamma_k`,
//! `alpha_k = (1 - kappa_k) gamma_k` and the error constants, and the matrix
//! `R(order, factor)` of a step-size change.

#![allow(clippy::needless_range_loop)] // the formulas index their coefficient tables

use super::Formula;

/// Highest order.
pub(crate) const MAX_ORDER: usize = 5;
/// Klopfenstein-Shampine NDF coefficients (`ode15s`), order 0..=5.
const KAPPA_NDF: [f64; 6] = [0.0, -0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// `R(order, factor)` of the step-size change, `(order+1)^2`, row-major in a 6x6.
pub(super) fn compute_r(order: usize, factor: f64) -> [[f64; 6]; 6] {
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

/// The formula coefficients of orders 0 to [`MAX_ORDER`].
#[derive(Clone, Debug)]
pub(super) struct Coefficients {
    /// `alpha_k = (1 - kappa_k) gamma_k`.
    pub alpha: [f64; 6],
    /// `gamma_k = sum_{j <= k} 1 / j`.
    pub gamma: [f64; 6],
    /// Error constants `kappa_k gamma_k + 1 / (k + 1)`.
    pub error_const: [f64; 6],
}

impl Coefficients {
    /// NDF (`ode15s`'s `kappa`) or BDF (`kappa = 0`) coefficients.
    pub fn new(formula: Formula) -> Self {
        let mut gamma = [0.0; 6];
        for k in 1..=MAX_ORDER {
            gamma[k] = gamma[k - 1] + 1.0 / k as f64;
        }
        let kappa = match formula {
            Formula::Ndf => KAPPA_NDF,
            Formula::Bdf => [0.0; 6],
        };
        let mut alpha = [0.0; 6];
        let mut error_const = [0.0; 6];
        for k in 0..=MAX_ORDER {
            alpha[k] = (1.0 - kappa[k]) * gamma[k];
            error_const[k] = kappa[k] * gamma[k] + 1.0 / (k as f64 + 1.0);
        }
        Self {
            alpha,
            gamma,
            error_const,
        }
    }
}
