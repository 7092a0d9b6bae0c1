//! A complete fit: the solve, standard errors and correlations from the
//! sensitivities at the solution, what the data cannot determine, residuals,
//! and leave-one-out cross-validation.

use crate::error::Result;
use crate::problem::Problem;
use crate::solve::{solve, solve_from, Solution};
use nalgebra::DMatrix;
use rayon::prelude::*;

/// A direction in parameter space whose relative standard error exceeds
/// this (a change of the combination by more than 100% of its scale fits the
/// data within one standard error) is reported as undetermined.
pub const UNDETERMINED_RELATIVE_ERROR: f64 = 1.0;

/// Levenberg-Marquardt's tolerances for the refits of cross-validation,
/// which start at the full fit's solution with its sensitivities. As tight as
/// the fit's own default: at 1e-4 a refit along a weakly determined direction
/// could stop where it started (its trust region shrinks below the tolerance
/// before a step is accepted), which would report the fit's own residual as
/// a prediction.
pub const CV_TOLERANCE: f64 = 1e-6;

/// Sensitivities from difference steps h and 2h that differ by more than
/// this (relative) mark the velocity as not smooth near the solution.
pub const SMOOTHNESS_LIMIT: f64 = 1e-2;

/// A fitted parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct FittedParameter {
    /// `key` or `key[column=value]`.
    pub name: String,
    /// Input key.
    pub key: String,
    /// Group `(column, value)`, `None` for a shared value.
    pub group: Option<(String, String)>,
    /// Starting value.
    pub start: f64,
    /// Fitted value, in the key's unit.
    pub value: f64,
    /// Standard error from the weights (`(J^T W J)^-1`, `W` the inverse
    /// squares of the rows' standard errors, with the model-error term if
    /// one is set); `None` when the data cannot determine the parameter.
    pub std_error: Option<f64>,
    /// Within 1e-6 of the bound's width of a bound.
    pub at_bound: bool,
}

/// A combination of parameters: `sum_j weight_j dx_j / scale_j`.
#[derive(Clone, Debug, PartialEq)]
pub struct Direction {
    /// `(parameter name, weight)`, weights of unit norm.
    pub weights: Vec<(String, f64)>,
    /// Standard error of the combination (in units of the scales).
    pub relative_std_error: f64,
}

/// Model against measurement for one row.
#[derive(Clone, Debug, PartialEq)]
pub struct RowFit {
    /// Line in the data file.
    pub line: u64,
    /// Row name.
    pub name: String,
    /// Measured velocity, m/s.
    pub measured: f64,
    /// Its standard error, m/s.
    pub se: f64,
    /// The standard deviation it is weighted with (the standard error and
    /// the model-error term in quadrature), m/s.
    pub sigma: f64,
    /// Model velocity at the fit, m/s.
    pub model: f64,
    /// Model minus measured, m/s.
    pub residual: f64,
    /// Model velocity of a fit without this row, m/s (`None` where that fit
    /// leaves a parameter without data, or cross-validation was not run).
    pub cv_model: Option<f64>,
}

/// The result of `airgun fit`.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// Fitted parameters.
    pub parameters: Vec<FittedParameter>,
    /// Correlation matrix (`None` entries for undetermined parameters).
    pub correlation: Vec<Vec<Option<f64>>>,
    /// Singular values of the weighted sensitivities scaled by the
    /// parameters' scales, largest first.
    pub singular_values: Vec<f64>,
    /// Combinations the data determine, best first.
    pub determined: Vec<Direction>,
    /// Combinations the data cannot determine.
    pub undetermined: Vec<Direction>,
    /// Rows.
    pub rows: Vec<RowFit>,
    /// RMS of the residuals, m/s.
    pub rms: f64,
    /// Sum of squared weighted residuals.
    pub chi2: f64,
    /// Degrees of freedom, rows minus parameters.
    pub dof: usize,
    /// Leave-one-out cross-validation RMS over the rows that have one, m/s.
    pub cv_rms: Option<f64>,
    /// Largest relative difference of a sensitivity between difference steps
    /// h and 2h at the solution: the differentiation's truncation and
    /// integration error.
    pub sensitivity_error: f64,
    /// The solve.
    pub solution: Solution,
    /// Shots fired, including cross-validation.
    pub shots: usize,
}

impl Fit {
    /// Whether the velocity is smooth near the solution: the sensitivities
    /// from steps h and 2h agree within [`SMOOTHNESS_LIMIT`]. Where they do
    /// not, the minimum sits on a kink (for example the parameters at which
    /// the piston just touches the chamber end instead of turning on the air
    /// cushion), the optimiser stops on its step tolerance, and the standard
    /// errors and refits near it are unreliable.
    pub fn smooth(&self) -> bool {
        self.sensitivity_error <= SMOOTHNESS_LIMIT
    }

    /// Chi-squared per degree of freedom (`None` with no degree of freedom).
    pub fn chi2_per_dof(&self) -> Option<f64> {
        (self.dof > 0).then(|| self.chi2 / self.dof as f64)
    }
}

/// What to compute besides the solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FitOptions {
    /// Run leave-one-out cross-validation (one refit per row). Default true.
    pub cross_validate: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            cross_validate: true,
        }
    }
}

/// Whether every parameter applies to at least one of `rows`.
pub fn covers(problem: &Problem, rows: &[usize]) -> bool {
    (0..problem.parameters.len()).all(|j| rows.iter().any(|&i| problem.applies(i, j)))
}

/// Fit every row of `problem`.
pub fn fit(problem: &Problem, options: FitOptions) -> Result<Fit> {
    let all: Vec<usize> = (0..problem.rows.len()).collect();
    let solution = solve(problem, &all, &problem.start())?;
    let x = &solution.x;
    let n = x.len();
    let m = all.len();
    let s1 = problem.sensitivities(x, &all, 1.0)?;
    let s2 = problem.sensitivities(x, &all, 2.0)?;
    let sensitivity_error = s1
        .iter()
        .zip(&s2)
        .filter(|(a, _)| **a != 0.0)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    let scales: Vec<f64> = problem
        .parameters
        .iter()
        .zip(x)
        .map(|(p, v)| v.abs().max(p.scale()))
        .collect();
    // Weighted sensitivities with columns in units of the scales, padded
    // with zero rows to at least n rows so that the SVD has n directions
    // (with fewer rows than parameters the rest are undetermined).
    let js = DMatrix::from_fn(m.max(n), n, |i, j| {
        if i < m {
            s1[i * n + j] / problem.sigma(i) * scales[j]
        } else {
            0.0
        }
    });
    let svd = js.svd(false, true);
    let vt = svd.v_t.expect("v_t computed");
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let smax = svd.singular_values.max();
    let names: Vec<String> = problem.parameters.iter().map(|p| p.name()).collect();
    let mut determined = Vec::new();
    let mut undetermined = Vec::new();
    let mut cov = DMatrix::<f64>::zeros(n, n);
    let mut free_of_undetermined = vec![true; n];
    for &k in &order {
        let s = svd.singular_values[k];
        let dir = Direction {
            weights: (0..n).map(|j| (names[j].clone(), vt[(k, j)])).collect(),
            relative_std_error: if s > 0.0 { 1.0 / s } else { f64::INFINITY },
        };
        if s > 1e-10 * smax && 1.0 / s <= UNDETERMINED_RELATIVE_ERROR {
            for a in 0..n {
                for b in 0..n {
                    cov[(a, b)] += vt[(k, a)] * vt[(k, b)] / (s * s);
                }
            }
            determined.push(dir);
        } else {
            for (j, f) in free_of_undetermined.iter_mut().enumerate() {
                if vt[(k, j)].abs() > 0.05 {
                    *f = false;
                }
            }
            undetermined.push(dir);
        }
    }
    let se: Vec<Option<f64>> = (0..n)
        .map(|j| free_of_undetermined[j].then(|| cov[(j, j)].sqrt() * scales[j]))
        .collect();
    let correlation = (0..n)
        .map(|a| {
            (0..n)
                .map(|b| {
                    (free_of_undetermined[a] && free_of_undetermined[b])
                        .then(|| cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt())
                })
                .collect()
        })
        .collect();
    let parameters = problem
        .parameters
        .iter()
        .zip(x)
        .zip(&se)
        .map(|((p, &value), &std_error)| FittedParameter {
            name: p.name(),
            key: p.key.clone(),
            group: p.group.clone(),
            start: p.start,
            value,
            std_error,
            at_bound: p
                .bounds
                .is_some_and(|(lo, hi)| (value - lo).min(hi - value) <= 1e-6 * (hi - lo)),
        })
        .collect();
    let model: Vec<f64> = problem
        .velocities(x, &all)
        .into_iter()
        .collect::<Result<_>>()?;
    let cv: Vec<Option<f64>> = if options.cross_validate && m > 1 {
        all.par_iter()
            .map(|&i| -> Result<Option<f64>> {
                let rest: Vec<usize> = all.iter().copied().filter(|&k| k != i).collect();
                if !covers(problem, &rest) {
                    return Ok(None);
                }
                let known: Vec<f64> = rest
                    .iter()
                    .flat_map(|&k| s1[k * n..(k + 1) * n].iter().copied())
                    .collect();
                let s = solve_from(problem, &rest, x, Some(known), CV_TOLERANCE)?;
                Ok(Some(problem.velocity(i, &s.x)?))
            })
            .collect::<Result<_>>()?
    } else {
        vec![None; m]
    };
    let rows: Vec<RowFit> = all
        .iter()
        .map(|&i| {
            let r = &problem.rows[i];
            RowFit {
                line: r.line,
                name: r.name(),
                measured: r.velocity,
                se: r.standard_error,
                sigma: problem.sigma(i),
                model: model[i],
                residual: model[i] - r.velocity,
                cv_model: cv[i],
            }
        })
        .collect();
    let rms = (rows.iter().map(|r| r.residual.powi(2)).sum::<f64>() / m as f64).sqrt();
    let chi2 = rows.iter().map(|r| (r.residual / r.sigma).powi(2)).sum();
    let cv_res: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.cv_model.map(|v| v - r.measured))
        .collect();
    let cv_rms = (!cv_res.is_empty())
        .then(|| (cv_res.iter().map(|r| r * r).sum::<f64>() / cv_res.len() as f64).sqrt());
    Ok(Fit {
        parameters,
        correlation,
        singular_values: order.iter().map(|&k| svd.singular_values[k]).collect(),
        determined,
        undetermined,
        rows,
        rms,
        chi2,
        dof: m.saturating_sub(n),
        cv_rms,
        sensitivity_error,
        solution,
        shots: problem.shots(),
    })
}

/// A refit of `rows` from a nearby solution `x0` at the cross-validation
/// tolerance ([`CV_TOLERANCE`]): for leave-group-out studies built on a fit.
pub fn refit(problem: &Problem, rows: &[usize], x0: &[f64]) -> Result<Solution> {
    solve_from(problem, rows, x0, None, CV_TOLERANCE)
}
