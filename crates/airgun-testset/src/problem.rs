//! One problem of the test set as a plain ODE `y' = f(t, y)`: one mode, no
//! roots, every state accepted, with its exact Jacobian, the test set's
//! reference solution at the end of its interval and its tolerance
//! convention.

use airgun_solve::Ode;

/// A right-hand side `f(t, y, dy)`.
pub type Rhs = fn(f64, &[f64], &mut [f64]);
/// A Jacobian `df/dy (t, y)`, written row by row into a dense `n x n` array.
pub type DenseJacobian = fn(f64, &[f64], &mut [f64]);

/// A test problem (see the module documentation).
#[derive(Clone, Debug)]
pub struct Problem {
    /// The test set's name (`ROBER`, `HIRES`, ...).
    pub name: &'static str,
    /// What it models, and its size.
    pub summary: &'static str,
    /// Initial time.
    pub t0: f64,
    /// End of the interval, where the reference solution is given.
    pub t_end: f64,
    /// Initial state.
    pub y0: Vec<f64>,
    /// The reference solution at `t_end`.
    pub reference: Vec<f64>,
    /// Where the reference comes from.
    pub reference_source: &'static str,
    /// The test set's convention: `atol = atol_per_rtol * rtol`, and the
    /// mixed error of component `i` is `|y_i - ref_i| / (atol_per_rtol +
    /// |ref_i|)`.
    pub atol_per_rtol: f64,
    /// The Jacobian's structural sparsity pattern (`(row, col)` pairs),
    /// `None` for dense: the integrators factorise the Newton matrix on it.
    pub sparsity: Option<Vec<(usize, usize)>>,
    pub(crate) f: Rhs,
    pub(crate) jac: DenseJacobian,
}

impl Problem {
    /// Number of equations.
    pub fn dim(&self) -> usize {
        self.y0.len()
    }

    /// The right-hand side at `(t, y)`.
    pub fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        (self.f)(t, y, dy)
    }

    /// The exact Jacobian at `(t, y)`, dense, row by row.
    pub fn dense_jacobian(&self, t: f64, y: &[f64]) -> Vec<f64> {
        let n = self.dim();
        let mut j = vec![0.0; n * n];
        (self.jac)(t, y, &mut j);
        j
    }

    /// Mixed-error significant correct digits of `y` at `t_end`, the test
    /// set's `mescd`: `-log10 max_i |y_i - ref_i| / (atol/rtol + |ref_i|)`.
    pub fn mixed_digits(&self, y: &[f64]) -> f64 {
        let err = y
            .iter()
            .zip(&self.reference)
            .map(|(a, r)| (a - r).abs() / (self.atol_per_rtol + r.abs()))
            .fold(0.0, f64::max);
        -err.log10()
    }

    /// The largest difference between the exact Jacobian and central
    /// differences of the right-hand side at `(t, y)`, relative to
    /// `max(1, |J|_max)` (entries outside [`Problem::sparsity`] count as
    /// the exact value zero).
    pub fn jacobian_error(&self, t: f64, y: &[f64]) -> f64 {
        let n = self.dim();
        let mut j = self.dense_jacobian(t, y);
        if let Some(p) = &self.sparsity {
            let mut inside = vec![false; n * n];
            for &(r, c) in p {
                inside[n * r + c] = true;
            }
            for (v, keep) in j.iter_mut().zip(inside) {
                if !keep {
                    *v = 0.0;
                }
            }
        }
        let scale = j.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let (mut fp, mut fm) = (vec![0.0; n], vec![0.0; n]);
        let mut worst = 0.0f64;
        for c in 0..n {
            let h = 1e-6 * y[c].abs().max(1e-3);
            let (mut yp, mut ym) = (y.to_vec(), y.to_vec());
            yp[c] += h;
            ym[c] -= h;
            self.rhs(t, &yp, &mut fp);
            self.rhs(t, &ym, &mut fm);
            for r in 0..n {
                let fd = (fp[r] - fm[r]) / (2.0 * h);
                worst = worst.max((fd - j[r * n + c]).abs() / scale);
            }
        }
        worst
    }
}

impl Problem {
    /// The problem as a plain ODE for the workspace's integrators
    /// ([`airgun_solve::Ode`]): the exact Jacobian on
    /// [`Problem::sparsity`] (dense without it), unit scales (absolute
    /// tolerances are given directly).
    pub fn ode(&self) -> Ode<'_> {
        let n = self.dim();
        let pattern: Vec<(usize, usize)> = match &self.sparsity {
            Some(p) => p.clone(),
            None => (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).collect(),
        };
        let gather = self.sparsity.clone();
        Ode::new(n, self.f).with_jacobian(pattern, move |t, y, vals| match &gather {
            None => (self.jac)(t, y, vals),
            Some(p) => {
                let j = self.dense_jacobian(t, y);
                for (v, &(r, c)) in vals.iter_mut().zip(p) {
                    *v = j[n * r + c];
                }
            }
        })
    }
}
