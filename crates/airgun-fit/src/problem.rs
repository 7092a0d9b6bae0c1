//! The least-squares problem: measured rows, their setups, the free
//! parameters, and the model's muzzle velocities and their sensitivities.

use crate::data::MeasuredShot;
use crate::error::{FitError, Result};
use crate::free::{parameters, FreeSpec, Parameter};
use airgun::{fire, Integrator, Outcome, Setup, ShotSettings};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// How the fit fires its shots and differentiates them.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSettings {
    /// Integrator and time limit of every shot. Default: the native NDF at
    /// `rtol = atol = 1e-8` (muzzle velocity accurate to about 1e-7 relative,
    /// 2e-5 m/s on the benchmark, against standard errors of 0.2 m/s and more).
    pub shot: ShotSettings,
    /// Central-difference step, relative to `max(|value|, scale)` of each
    /// parameter (see [`Parameter::scale`]). Default 1e-3: the truncation
    /// error of the difference is O(step^2) and the integration error, at
    /// about 1e-7 relative in the velocity, enters the derivative divided by the
    /// step; the fit reports the measured difference between steps h and 2h.
    pub rel_step: f64,
    /// Levenberg-Marquardt's relative tolerances on the reduction of
    /// chi-squared and on the step (MINPACK's `ftol` and `xtol`). Default
    /// 1e-6: with chi-squared of order the number of rows or more, the fit
    /// stops within a small fraction of a standard error of its minimum.
    pub tolerance: f64,
    /// A model-error term, m/s, added in quadrature to every row's standard
    /// error in the weights: `sigma_i = sqrt(se_i^2 + model_sd^2)`. Default 0
    /// (weights from the measurements alone). When the rows scatter about the
    /// model by more than their standard errors (systematic differences
    /// between configurations), a value that brings chi-squared per degree
    /// of freedom to one weights the rows by what they really scatter.
    pub model_sd: f64,
    /// Most Levenberg-Marquardt residual evaluations per fit, per parameter
    /// plus one (MINPACK's `maxfev / (n + 1)`). Default 20.
    pub patience: usize,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            shot: ShotSettings {
                integrator: Integrator::ndf(1e-8),
                ..ShotSettings::default()
            },
            rel_step: 1e-3,
            tolerance: 1e-6,
            model_sd: 0.0,
            patience: 20,
        }
    }
}

/// Measurements, free parameters and how to fire: everything a fit needs.
#[derive(Debug)]
pub struct Problem {
    /// The measured rows.
    pub rows: Vec<MeasuredShot>,
    /// The free parameters.
    pub parameters: Vec<Parameter>,
    /// Settings.
    pub settings: FitSettings,
    setups: Vec<Setup>,
    /// `applies[i][j]`: parameter `j` acts on row `i` (derived once from the
    /// groups; the fit asks for every shot).
    applies: Vec<Vec<bool>>,
    shots: AtomicUsize,
}

/// The velocity a chronograph reads for `setup`: the muzzle velocity, or 0
/// when the pellet stays in the barrel.
pub fn chronograph_velocity(setup: &Setup, settings: &ShotSettings) -> airgun::Result<f64> {
    let shot = fire(&setup.model()?, settings)?;
    Ok(match shot.outcome {
        Outcome::MuzzleExit => shot.muzzle_velocity,
        _ => 0.0,
    })
}

impl Problem {
    /// Load every row's gun and pellet, make the parameters of `specs`, and
    /// fire every row once at the starting values, so that a bad row, key or
    /// value is an error naming its line and column before the fit starts.
    pub fn new(rows: Vec<MeasuredShot>, specs: &[FreeSpec], settings: FitSettings) -> Result<Self> {
        let origin = |r: &MeasuredShot, column: &str, e: airgun::Error| FitError::Row {
            path: r.file.clone(),
            line: r.line,
            column: column.into(),
            message: e.to_string(),
        };
        let mut setups = Vec::with_capacity(rows.len());
        for r in &rows {
            let s = r.setup().map_err(|e| {
                let column = match &e {
                    airgun::Error::UnknownPreset { kind, .. } => *kind,
                    airgun::Error::Io { .. } | airgun::Error::Parse { .. } if r.sets.is_empty() => {
                        "gun"
                    }
                    _ => "set",
                };
                origin(r, column, e)
            })?;
            setups.push(s);
        }
        let parameters = parameters(specs, &rows, |i, key| setups[i].number(key))?;
        if parameters.is_empty() {
            return Err(FitError::Spec {
                spec: "--free".into(),
                message: "no free parameter: name at least one with --free or --free-by".into(),
            });
        }
        let applies: Vec<Vec<bool>> = rows
            .iter()
            .map(|r| parameters.iter().map(|p| p.applies(r)).collect())
            .collect();
        for (j, p) in parameters.iter().enumerate() {
            if !applies.iter().any(|a| a[j]) {
                return Err(FitError::Spec {
                    spec: p.name(),
                    message: "applies to no row".into(),
                });
            }
        }
        let problem = Self {
            rows,
            parameters,
            settings,
            setups,
            applies,
            shots: AtomicUsize::new(0),
        };
        let x0 = problem.start();
        let all: Vec<usize> = (0..problem.rows.len()).collect();
        for (i, v) in all.iter().zip(problem.velocities(&x0, &all)) {
            v.map_err(|e| match e {
                FitError::Shot { cause: source, .. } => {
                    let r = &problem.rows[*i];
                    let column = if matches!(source, airgun::Error::Solve(_)) {
                        "row"
                    } else {
                        "set"
                    };
                    origin(r, column, source)
                }
                other => other,
            })?;
        }
        Ok(problem)
    }

    /// The parameters' starting values.
    pub fn start(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.start).collect()
    }

    /// The weight's standard deviation of row `i`, m/s: its standard error
    /// with [`FitSettings::model_sd`] added in quadrature.
    pub fn sigma(&self, i: usize) -> f64 {
        self.rows[i].standard_error.hypot(self.settings.model_sd)
    }

    /// Whether parameter `j` applies to row `i`.
    pub fn applies(&self, i: usize, j: usize) -> bool {
        self.applies[i][j]
    }

    /// Model velocity of row `i` at parameter values `x`, m/s.
    pub fn velocity(&self, i: usize, x: &[f64]) -> Result<f64> {
        let mut s = self.setups[i].clone();
        let name = |x: &[f64]| -> String {
            self.parameters
                .iter()
                .zip(x)
                .enumerate()
                .filter(|(j, _)| self.applies(i, *j))
                .map(|(_, (p, v))| format!("{}={v}", p.key))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let shot_err = |cause| FitError::Shot {
            origin: format!(
                "line {} ({}) at {}",
                self.rows[i].line,
                self.rows[i].name(),
                name(x)
            ),
            cause,
        };
        for (j, (p, v)) in self.parameters.iter().zip(x).enumerate() {
            if self.applies(i, j) {
                s.set_number(&p.key, *v).map_err(shot_err)?;
            }
        }
        self.shots.fetch_add(1, Ordering::Relaxed);
        chronograph_velocity(&s, &self.settings.shot).map_err(shot_err)
    }

    /// Shots fired so far.
    pub fn shots(&self) -> usize {
        self.shots.load(Ordering::Relaxed)
    }

    /// Model velocities of `rows` at `x`, in parallel, in the order of `rows`.
    pub fn velocities(&self, x: &[f64], rows: &[usize]) -> Vec<Result<f64>> {
        rows.par_iter().map(|&i| self.velocity(i, x)).collect()
    }

    /// Sensitivities `d v_i / d x_j` for `rows` (row-major, `rows.len() x
    /// parameters`) by central differences with step `scale_step x
    /// rel_step x max(|x_j|, scale_j)` (one-sided where a bound or the model's
    /// range is in the way); entries of parameters that do not apply to a row
    /// are zero without a shot.
    pub fn sensitivities(&self, x: &[f64], rows: &[usize], scale_step: f64) -> Result<Vec<f64>> {
        let n = self.parameters.len();
        let tasks: Vec<(usize, usize)> = rows
            .iter()
            .enumerate()
            .flat_map(|(k, &i)| {
                (0..n)
                    .filter(move |&j| self.applies(i, j))
                    .map(move |j| (k, j))
            })
            .collect();
        let values: Vec<Result<f64>> = tasks
            .par_iter()
            .map(|&(k, j)| {
                let i = rows[k];
                let p = &self.parameters[j];
                let h = scale_step * self.settings.rel_step * x[j].abs().max(p.scale());
                let at = |v: f64| -> Option<Result<f64>> {
                    if let Some((lo, hi)) = p.bounds {
                        if v < lo || v > hi {
                            return None;
                        }
                    }
                    let mut y = x.to_vec();
                    y[j] = v;
                    Some(self.velocity(i, &y))
                };
                match (at(x[j] + h), at(x[j] - h)) {
                    (Some(Ok(a)), Some(Ok(b))) => Ok((a - b) / (2.0 * h)),
                    (Some(Ok(a)), _) => Ok((a - self.velocity(i, x)?) / h),
                    (_, Some(Ok(b))) => Ok((self.velocity(i, x)? - b) / h),
                    (Some(Err(e)), _) | (None, Some(Err(e))) => Err(e),
                    (None, None) => Err(FitError::Spec {
                        spec: p.name(),
                        message: "bounds narrower than the difference step".into(),
                    }),
                }
            })
            .collect();
        let mut out = vec![0.0; rows.len() * n];
        for ((k, j), v) in tasks.into_iter().zip(values) {
            out[k * n + j] = v?;
        }
        Ok(out)
    }
}
