//! Solving a problem with one of the workspace's integrators at one
//! tolerance, timed: the rows of the test-set table.

use crate::Problem;
use airgun_solve::{
    adaptive, ndf, tsit45_ndf, AdaptiveSettings, Formula, LinearSolverKind, Method as Diffsol,
    NdfSettings, SolveError, Stats, SwitchingSettings,
};
use std::time::Instant;

/// The integrators the test set is run with (the implicit ones, the
/// problems being stiff, and Tsit45 switching to the NDF).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// The native NDF (the workspace's default).
    Ndf,
    /// The native NDF with its stability-limit detection
    /// ([`NdfSettings::stability_limit_detection`]).
    NdfStald,
    /// The native NDF with its tolerance proportionality
    /// ([`NdfSettings::tolerance_proportionality`]).
    NdfProp,
    /// The native NDF with its order capped at 2 (A-stable: for the
    /// undamped modes of BEAM, where orders 3-5 are limited by stability).
    NdfOrder2,
    /// The native BDF.
    NativeBdf,
    /// SUNDIALS CVODE's BDF (feature `cvode`).
    #[cfg(feature = "cvode")]
    Cvode,
    /// CVODE with its BDF stability-limit detection (`CVodeSetStabLimDet`).
    #[cfg(feature = "cvode")]
    CvodeStald,
    /// diffsol's BDF.
    Bdf,
    /// diffsol's ESDIRK34.
    Esdirk34,
    /// diffsol's TR-BDF2.
    TrBdf2,
    /// diffsol's Tsit45 switching to the native NDF where its step is held
    /// by stability ([`airgun_solve::tsit45_ndf`]).
    Tsit45Ndf,
}

impl Method {
    /// Every method, in the order of the tables.
    pub fn all() -> Vec<Method> {
        vec![
            Method::Ndf,
            Method::NdfStald,
            Method::NdfProp,
            Method::NdfOrder2,
            Method::NativeBdf,
            #[cfg(feature = "cvode")]
            Method::Cvode,
            #[cfg(feature = "cvode")]
            Method::CvodeStald,
            Method::Bdf,
            Method::Esdirk34,
            Method::TrBdf2,
            Method::Tsit45Ndf,
        ]
    }

    /// The name the command line and the tables use (the `--integrator`
    /// names of `airgun shot` where the method is one of them).
    pub fn name(self) -> &'static str {
        match self {
            Method::Ndf => "ndf",
            Method::NdfStald => "ndf-stald",
            Method::NdfProp => "ndf-prop",
            Method::NdfOrder2 => "ndf-order2",
            Method::NativeBdf => "native-bdf",
            #[cfg(feature = "cvode")]
            Method::Cvode => "cvode",
            #[cfg(feature = "cvode")]
            Method::CvodeStald => "cvode-stald",
            Method::Bdf => "bdf",
            Method::Esdirk34 => "esdirk34",
            Method::TrBdf2 => "trbdf2",
            Method::Tsit45Ndf => "tsit45-ndf",
        }
    }

    /// What the method is, in a line of the report's legend.
    pub fn summary(self) -> &'static str {
        match self {
            Method::Ndf => {
                "the native NDF with its default settings (the airgun's default integrator)"
            }
            Method::NdfStald => "the native NDF with its stability-limit detection",
            Method::NdfProp => {
                "the native NDF with tolerance proportionality (error test at `rtol (rtol / \
                 1e-9)^(1/5)`)"
            }
            Method::NdfOrder2 => "the native NDF with its order capped at 2 (A-stable)",
            Method::NativeBdf => "the native BDF (plain BDF formulas)",
            #[cfg(feature = "cvode")]
            Method::Cvode => "SUNDIALS CVODE's BDF with its default settings",
            #[cfg(feature = "cvode")]
            Method::CvodeStald => "CVODE with its stability-limit detection",
            Method::Bdf => "diffsol's BDF",
            Method::Esdirk34 => "diffsol's ESDIRK34",
            Method::TrBdf2 => "diffsol's TR-BDF2 (tolerance tightened below 1e-5)",
            Method::Tsit45Ndf => {
                "diffsol's Tsit45 switching to the native NDF where its step is held by \
                 stability, and back (LSODA-style)"
            }
        }
    }

    /// The method called `name`.
    pub fn by_name(name: &str) -> Option<Method> {
        Method::all().into_iter().find(|m| m.name() == name)
    }
}

/// `problem` solved by `method` at `rtol` (and the test set's `atol =
/// atol_per_rtol * rtol`): the state at `t_end` and the work counters.
pub fn solve(
    problem: &Problem,
    method: Method,
    rtol: f64,
) -> Result<(Vec<f64>, Stats), SolveError> {
    let atol = problem.atol_per_rtol * rtol;
    let (t0, y0, t_end) = (problem.t0, problem.y0.as_slice(), problem.t_end);
    let sys = problem.ode();
    let sol = match method {
        Method::Ndf
        | Method::NdfStald
        | Method::NdfProp
        | Method::NdfOrder2
        | Method::NativeBdf => {
            let s = NdfSettings {
                formula: if method == Method::NativeBdf {
                    Formula::Bdf
                } else {
                    Formula::Ndf
                },
                max_order: if method == Method::NdfOrder2 { 2 } else { 5 },
                stability_limit_detection: method == Method::NdfStald,
                tolerance_proportionality: method == Method::NdfProp,
                rtol,
                atol,
                t_end,
                ..NdfSettings::default()
            };
            ndf(&sys, t0, y0, (), &s, |_, _, _| {})?
        }
        #[cfg(feature = "cvode")]
        Method::Cvode | Method::CvodeStald => {
            let s = airgun_solve::CvodeSettings {
                rtol,
                atol,
                t_end,
                stability_limit_detection: method == Method::CvodeStald,
                ..airgun_solve::CvodeSettings::default()
            };
            airgun_solve::cvode(&sys, t0, y0, (), &s, |_, _, _| {})?
        }
        Method::Bdf | Method::Esdirk34 | Method::TrBdf2 => {
            let s = AdaptiveSettings {
                method: match method {
                    Method::Bdf => Diffsol::Bdf,
                    Method::Esdirk34 => Diffsol::Esdirk34,
                    _ => Diffsol::TrBdf2,
                },
                linear_solver: LinearSolverKind::Dense,
                rtol,
                atol,
                t_end,
                ..AdaptiveSettings::default()
            };
            adaptive(&sys, t0, y0, (), &s, |_, _, _| {})?
        }
        Method::Tsit45Ndf => {
            let s = SwitchingSettings {
                rtol,
                atol,
                t_end,
                ..SwitchingSettings::default()
            };
            tsit45_ndf(&sys, t0, y0, (), &s, |_, _, _| {})?
        }
    };
    Ok((sol.y, sol.stats))
}

/// One cell of the table.
#[derive(Clone, Debug)]
pub struct Run {
    /// The problem's name.
    pub problem: &'static str,
    /// The method.
    pub method: Method,
    /// Relative tolerance.
    pub rtol: f64,
    /// Mixed-error significant correct digits at `t_end`
    /// ([`Problem::mixed_digits`]), or the failure.
    pub outcome: Result<f64, String>,
    /// Work counters of the last run.
    pub stats: Stats,
    /// Median wall time over the repeats, s.
    pub time_s: f64,
}

/// Solve `repeats` times (at least once) and keep the median time.
pub fn measure(problem: &Problem, method: Method, rtol: f64, repeats: usize) -> Run {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let r = solve(problem, method, rtol);
        times.push(start.elapsed().as_secs_f64());
        let failed = r.is_err();
        last = Some(r);
        if failed {
            break;
        }
    }
    times.sort_by(|a, b| a.total_cmp(b));
    let time_s = times[times.len() / 2];
    let (outcome, stats) = match last.expect("at least one run") {
        Ok((y, stats)) => (Ok(problem.mixed_digits(&y)), stats),
        Err(e) => (Err(e.to_string()), Stats::default()),
    };
    Run {
        problem: problem.name,
        method,
        rtol,
        outcome,
        stats,
        time_s,
    }
}
