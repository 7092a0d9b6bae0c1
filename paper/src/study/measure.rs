//! Measurement helpers of the numerics study: the integrator catalogue, timed
//! runs with medians, least-squares order fits, Richardson extrapolation and
//! the grid convergence index.

use crate::Result;
use airgun::integrator::{self, Options};
use airgun::solve::LinearSolverKind;
use airgun::{fire, Integrator, Setup, Shot, ShotSettings};
pub use airgun_validation::median;

/// An integrator of the study: a catalogue entry
/// ([`airgun::integrator::CATALOGUE`]) with a linear solver, built from a
/// tolerance (`rtol = atol = tol`; for Euler the tolerance is the step in
/// seconds).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scheme {
    /// Short name (`bdf/bordered`, `tsit45`, `partitioned`, `euler`, ...).
    pub name: &'static str,
    /// The catalogue entry's name.
    pub method: &'static str,
    /// Linear solver (read by diffsol's implicit methods only).
    pub linear_solver: LinearSolverKind,
}

impl Scheme {
    /// The integrator at tolerance (or step) `tol`.
    pub fn make(&self, tol: f64) -> Integrator {
        let entry = integrator::entry(self.method).expect("a catalogue entry");
        (entry.build)(&Options::at(tol).with_linear_solver(self.linear_solver))
    }
}

const fn s(name: &'static str, method: &'static str, linear_solver: LinearSolverKind) -> Scheme {
    Scheme {
        name,
        method,
        linear_solver,
    }
}

/// diffsol's BDF with the bordered solver.
pub const BDF_BORDERED: Scheme = s("bdf/bordered", "bdf", LinearSolverKind::Bordered);
/// diffsol's BDF with faer's sparse LU.
pub const BDF_SPARSE: Scheme = s("bdf/sparse", "bdf", LinearSolverKind::Sparse);
/// diffsol's BDF with nalgebra's dense LU.
pub const BDF_DENSE: Scheme = s("bdf/dense", "bdf", LinearSolverKind::Dense);
/// diffsol's TR-BDF2 with the bordered solver.
pub const TRBDF2_BORDERED: Scheme = s("trbdf2/bordered", "trbdf2", LinearSolverKind::Bordered);
/// diffsol's ESDIRK34 with the bordered solver.
pub const ESDIRK34_BORDERED: Scheme =
    s("esdirk34/bordered", "esdirk34", LinearSolverKind::Bordered);
/// diffsol's Tsitouras 5(4) (explicit).
pub const TSIT45: Scheme = s("tsit45", "tsit45", LinearSolverKind::Dense);
/// The partitioned Verlet / SDIRK2 scheme.
pub const PARTITIONED: Scheme = s("partitioned", "partitioned", LinearSolverKind::Bordered);
/// The native NDF.
pub const NDF: Scheme = s("ndf", "ndf", LinearSolverKind::Bordered);
/// The modal scheme (the spring's interior exact in its modes, Radau IIA).
pub const MODAL: Scheme = s("modal", "modal", LinearSolverKind::Bordered);
/// The native NDF where its step resolves the spring's highest mode, the
/// modal scheme where it does not.
pub const NDF_MODAL: Scheme = s("ndf-modal", "ndf-modal", LinearSolverKind::Bordered);
/// The paper's explicit Euler (tolerance = step, s).
pub const EULER: Scheme = s("euler", "euler", LinearSolverKind::Bordered);

/// SUNDIALS CVODE's BDF on the bordered solver (feature `cvode`), at
/// CVODE's own defaults (`cvode-defaults`): the reference as an analyst
/// would run it.
#[cfg(feature = "cvode")]
pub const CVODE: Scheme = s("cvode", "cvode-defaults", LinearSolverKind::Bordered);

/// Every integrator and linear solver of the study.
pub const SCHEMES: &[Scheme] = &[
    BDF_BORDERED,
    BDF_SPARSE,
    BDF_DENSE,
    TRBDF2_BORDERED,
    ESDIRK34_BORDERED,
    TSIT45,
    PARTITIONED,
    NDF,
    MODAL,
    NDF_MODAL,
    EULER,
    #[cfg(feature = "cvode")]
    CVODE,
];

impl Scheme {
    /// Whether the scheme is one of diffsol's methods.
    pub fn is_diffsol(&self) -> bool {
        matches!(self.method, "bdf" | "trbdf2" | "esdirk34" | "tsit45")
    }
}

impl std::fmt::Display for Scheme {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name)
    }
}

/// The benchmark (RS2, 0.670 g, Table 4 coefficient) with `n` elements.
pub fn benchmark(n: usize) -> Result<Setup> {
    let mut s = Setup::benchmark();
    s.set(&format!("model.elements={n}"))?;
    Ok(s)
}

/// Upper bound on the highest spring-chain frequency of the benchmark with
/// `n` elements, rad/s ([`airgun::model::Model::spring_omega_max`]; NaN if
/// the model cannot be built).
pub fn omega_max(n: usize) -> f64 {
    benchmark(n)
        .and_then(|s| Ok(s.model()?.spring_omega_max()))
        .unwrap_or(f64::NAN)
}

/// Euler's step whose budget closure matches the paper's 0.0033 J, s.
pub const EULER_PAPER_DT: f64 = 2.4e-8;

/// One measured point: the shot of the first run and the median wall time
/// of all runs.
#[derive(Clone, Debug)]
pub struct Run {
    /// Scheme name.
    pub scheme: Scheme,
    /// Element count.
    pub n: usize,
    /// Tolerance (or Euler step, s).
    pub tol: f64,
    /// The shot (first run), or the error message.
    pub shot: std::result::Result<Shot, String>,
    /// Median integration wall time, s (NaN on failure).
    pub time: f64,
    /// Number of runs behind the median.
    pub repeats: usize,
}

/// Shots faster than this are repeated until their runs add up to it, s.
pub const FAST_TOTAL: f64 = 0.25;
/// Most runs of one point.
pub const FAST_MAX: usize = 100;

/// Fire `scheme` at `tol` on `setup` `repeats` times (once only if the first
/// run takes longer than `slow` seconds; more often if it is shorter than
/// [`FAST_TOTAL`]) and keep the median wall time.
pub fn measure(
    setup: &Setup,
    n: usize,
    scheme: Scheme,
    tol: f64,
    repeats: usize,
    slow: f64,
    sample_interval: Option<f64>,
) -> Result<Run> {
    let model = setup.model()?;
    let settings = ShotSettings {
        integrator: scheme.make(tol),
        sample_interval,
        ..ShotSettings::default()
    };
    let first = fire(&model, &settings).map_err(|e| e.to_string());
    let mut times = Vec::new();
    if let Ok(s) = &first {
        let t0 = s.stats.wall_time_s;
        times.push(t0);
        if t0 < slow {
            // Short shots are noisy: repeat them until the repeats add up to
            // FAST_TOTAL seconds (at most FAST_MAX runs), and drop the cold
            // first run once there are enough others.
            let runs = repeats.max(((FAST_TOTAL / t0).ceil() as usize).min(FAST_MAX));
            for _ in 1..runs {
                if let Ok(s) = fire(&model, &settings) {
                    times.push(s.stats.wall_time_s);
                }
            }
            if times.len() >= 5 {
                times.remove(0);
            }
        }
    }
    Ok(Run {
        scheme,
        n,
        tol,
        time: median(&mut times),
        repeats: times.len(),
        shot: first,
    })
}

/// Least-squares fit `log y = c + p log x` over the points with `y > 0`:
/// returns `(p, c)` (NaN if fewer than two points).
pub fn loglog_fit(points: &[(f64, f64)]) -> (f64, f64) {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    if p.len() < 2 {
        return (f64::NAN, f64::NAN);
    }
    let k = p.len() as f64;
    let (sx, sy) = p.iter().fold((0.0, 0.0), |a, q| (a.0 + q.0, a.1 + q.1));
    let (mx, my) = (sx / k, sy / k);
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

/// Richardson extrapolation and Roache's grid convergence index from three
/// solutions on grids refined by the constant ratio `r` (`f1` finest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Richardson {
    /// Observed order `ln((f3 - f2) / (f2 - f1)) / ln r`.
    pub order: f64,
    /// Extrapolated value `f1 + (f1 - f2) / (r^p - 1)`.
    pub limit: f64,
    /// GCI of the finest grid, relative, with safety factor 1.25.
    pub gci: f64,
}

impl Richardson {
    /// From the three finest solutions.
    pub fn of(f1: f64, f2: f64, f3: f64, r: f64) -> Self {
        let order = ((f3 - f2) / (f2 - f1)).abs().ln() / r.ln();
        let d = r.powf(order) - 1.0;
        Richardson {
            order,
            limit: f1 + (f1 - f2) / d,
            gci: 1.25 * ((f1 - f2) / f1).abs() / d,
        }
    }
}

/// Relative difference `|a - b| / |b|`.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn loglog_fit_recovers_a_power_law() {
        let pts: Vec<(f64, f64)> = (1..8)
            .map(|k| (k as f64, 3.0 * (k as f64).powf(1.7)))
            .collect();
        let (p, c) = loglog_fit(&pts);
        assert_relative_eq!(p, 1.7, epsilon = 1e-12);
        assert_relative_eq!(c.exp(), 3.0, epsilon = 1e-12);
    }

    #[test]
    fn richardson_is_exact_for_a_pure_power_error() {
        // f(h) = 2 + 5 h^1.5 on h = 1, 1/2, 1/4.
        let f = |h: f64| 2.0 + 5.0 * h.powf(1.5);
        let r = Richardson::of(f(0.25), f(0.5), f(1.0), 2.0);
        assert_relative_eq!(r.order, 1.5, epsilon = 1e-12);
        assert_relative_eq!(r.limit, 2.0, epsilon = 1e-12);
        let expected_gci = 1.25 * ((f(0.25) - f(0.5)) / f(0.25)).abs() / (2f64.powf(1.5) - 1.0);
        assert_relative_eq!(r.gci, expected_gci, epsilon = 1e-12);
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }
}
