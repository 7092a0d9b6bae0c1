//! Levenberg-Marquardt on a subset of the rows (the crate
//! `levenberg-marquardt`, a port of MINPACK's `lmder`), in the bound
//! parameters' internal coordinates.

use crate::error::Result;
use crate::problem::Problem;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::storage::Owned;
use nalgebra::{DMatrix, DVector, Dyn};

/// Weighted residual given to the optimiser for a trial point whose shot
/// fails, so that the step is rejected (weighted residuals of a fit are of
/// order 1-100).
const FAILED_RESIDUAL: f64 = 1e6;

/// Where a least-squares solve ended.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// Parameter values, in their keys' units.
    pub x: Vec<f64>,
    /// Sum of squared weighted residuals over the rows solved for.
    pub chi2: f64,
    /// Residual evaluations (each fires every row once).
    pub evaluations: usize,
    /// Why the optimiser stopped.
    pub termination: String,
    /// Whether that counts as converged.
    pub converged: bool,
}

struct Lm<'a> {
    problem: &'a Problem,
    rows: &'a [usize],
    q: DVector<f64>,
    residuals: DVector<f64>,
    error: std::sync::Mutex<Option<crate::error::FitError>>,
    /// Sensitivities at the start, used for the first Jacobian.
    known: std::sync::Mutex<Option<Vec<f64>>>,
}

impl Lm<'_> {
    fn x(&self) -> Vec<f64> {
        self.problem
            .parameters
            .iter()
            .zip(self.q.iter())
            .map(|(p, &q)| p.value(q))
            .collect()
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Lm<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, q: &DVector<f64>) {
        self.q.copy_from(q);
        let x = self.x();
        let v = self.problem.velocities(&x, self.rows);
        for (k, (&i, v)) in self.rows.iter().zip(v).enumerate() {
            let r = &self.problem.rows[i];
            self.residuals[k] = match v {
                Ok(v) => (v - r.velocity) / self.problem.sigma(i),
                Err(_) => FAILED_RESIDUAL,
            };
        }
    }

    fn params(&self) -> DVector<f64> {
        self.q.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.residuals.clone())
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let x = self.x();
        let n = x.len();
        let known = self.known.lock().expect("not poisoned").take();
        let sensitivities = match known {
            Some(s) => Ok(s),
            None => self.problem.sensitivities(&x, self.rows, 1.0),
        };
        match sensitivities {
            Ok(s) => Some(DMatrix::from_fn(self.rows.len(), n, |k, j| {
                s[k * n + j] / self.problem.sigma(self.rows[k])
                    * self.problem.parameters[j].dvalue(self.q[j])
            })),
            Err(e) => {
                *self.error.lock().expect("not poisoned") = Some(e);
                None
            }
        }
    }
}

/// Minimise the weighted squared residuals of `rows` over the parameters,
/// starting from `x0` (in the keys' units).
pub fn solve(problem: &Problem, rows: &[usize], x0: &[f64]) -> Result<Solution> {
    solve_from(problem, rows, x0, None, problem.settings.tolerance)
}

/// [`solve`] with the sensitivities at `x0` already known (row-major over
/// `rows`, as [`Problem::sensitivities`] gives them) and its own tolerance:
/// a refit from a nearby solution, as in cross-validation.
pub fn solve_from(
    problem: &Problem,
    rows: &[usize],
    x0: &[f64],
    known: Option<Vec<f64>>,
    tolerance: f64,
) -> Result<Solution> {
    let q0 = DVector::from_iterator(
        x0.len(),
        problem
            .parameters
            .iter()
            .zip(x0)
            .map(|(p, &v)| p.internal(v)),
    );
    let mut lm = Lm {
        problem,
        rows,
        q: q0.clone(),
        residuals: DVector::zeros(rows.len()),
        error: std::sync::Mutex::new(None),
        known: std::sync::Mutex::new(known),
    };
    lm.set_params(&q0);
    // The start must be computable: report its error rather than a failed fit.
    if let Some(k) = lm.residuals.iter().position(|&r| r == FAILED_RESIDUAL) {
        problem.velocity(rows[k], x0)?;
    }
    let (lm, report) = LevenbergMarquardt::new()
        .with_ftol(tolerance)
        .with_xtol(tolerance)
        .with_gtol(1e-9)
        .with_patience(problem.settings.patience.max(1))
        .minimize(lm);
    if let Some(e) = lm.error.lock().expect("not poisoned").take() {
        return Err(e);
    }
    let x = lm.x();
    Ok(Solution {
        chi2: lm.residuals.norm_squared(),
        x,
        evaluations: report.number_of_evaluations,
        converged: report.termination.was_successful(),
        termination: format!("{:?}", report.termination),
    })
}
