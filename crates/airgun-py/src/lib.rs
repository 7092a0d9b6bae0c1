//! `airgun._airgun`, the extension module of the Python package `airgun`
//! (`crates/airgun-py/python/airgun`): shots, traces and sweeps through the
//! library crate `airgun`, and the model as an ODE (`Problem`).
//! The Python layer turns the plain values returned here into typed
//! results; every run releases the GIL.

mod cache;
mod convert;
mod problem;

use airgun::integrator::Options;
use airgun::solve::LinearSolverKind;
use airgun::sweep::{csv_rows, grid_size, header, sweep_range, Axis};
use airgun::{fire as fire_shot, Request};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    _airgun,
    AirgunError,
    PyException,
    "Base class of the errors of airgun."
);
create_exception!(
    _airgun,
    InputError,
    AirgunError,
    "Bad input: an unknown preset or key, a value out of range, an unreadable file."
);
create_exception!(
    _airgun,
    ShotError,
    AirgunError,
    "A shot that failed mid-integration, with the advice `airgun shot` gives."
);

/// Input errors as [`InputError`] with the library's message.
pub(crate) fn input_error(e: airgun::Error) -> PyErr {
    InputError::new_err(e.to_string())
}

/// What to fire: gun and pellet, overrides, the integrator and its options
/// (the keywords of `airgun.fire`), checked once.
#[pyclass(module = "airgun._airgun", frozen, name = "Request")]
pub struct PyRequest(Request);

#[pymethods]
impl PyRequest {
    #[new]
    #[pyo3(signature = (*, gun, pellet, sets, integrator, rtol, atol, dt, linear_solver, full_newton, t_end, log_gas))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        gun: String,
        pellet: String,
        sets: Vec<String>,
        integrator: String,
        rtol: f64,
        atol: f64,
        dt: f64,
        linear_solver: &str,
        full_newton: bool,
        t_end: f64,
        log_gas: bool,
    ) -> PyResult<Self> {
        let linear_solver = match linear_solver {
            "bordered" => LinearSolverKind::Bordered,
            "dense" => LinearSolverKind::Dense,
            "sparse" => LinearSolverKind::Sparse,
            other => {
                return Err(InputError::new_err(format!(
                    "linear_solver `{other}` is unknown: must be bordered, dense or sparse"
                )))
            }
        };
        Ok(Self(Request {
            gun,
            pellet,
            sets,
            integrator,
            options: Options {
                rtol,
                atol,
                dt,
                linear_solver,
                partial_newton: !full_newton,
            },
            t_end,
            formulation: if log_gas {
                airgun::Formulation::LogGas
            } else {
                airgun::Formulation::Conservative
            },
        }))
    }
}

/// Fire one shot. Returns the shot as the dict `airgun shot --json` prints
/// and, with `trace_interval`, the trace as (column names, NumPy columns).
#[pyfunction]
#[pyo3(signature = (request, trace_interval=None, trace_state=false))]
fn fire<'py>(
    py: Python<'py>,
    request: &PyRequest,
    trace_interval: Option<f64>,
    trace_state: bool,
) -> PyResult<(Bound<'py, PyAny>, Option<TraceColumns<'py>>)> {
    let req = &request.0;
    let built = cache::setup_and_model(req)?;
    let (setup, model) = (&built.0, &built.1);
    let settings = req.settings(trace_interval).map_err(input_error)?;
    let shot = py
        .detach(|| {
            fire_shot(model, &settings)
                .map_err(|e| format!("{}: {e}", airgun::failure_context(model, &settings)))
        })
        .map_err(ShotError::new_err)?;
    let value = airgun::report::shot_json(setup, model, &settings, &shot)
        .map_err(|e| AirgunError::new_err(e.to_string()))?;
    let trace = trace_interval.map(|_| {
        let (names, rows) = airgun::trace_table(model, &shot.trace, trace_state);
        let columns = (0..names.len())
            .map(|j| PyArray1::from_vec(py, rows.iter().map(|r| r[j]).collect()))
            .collect();
        (names, columns)
    });
    Ok((convert::to_py(py, &value)?, trace))
}

/// A trace: column names and one NumPy array per column.
type TraceColumns<'py> = (Vec<String>, Vec<Bound<'py, PyArray1<f64>>>);

/// Fire grid points `start..stop` (clipped to the grid; all by default) of
/// the axes `[(key, [values])]` on `threads` threads (0: all cores) and
/// return the CSV `airgun sweep` writes (with `indexed`, the shard table of
/// `airgun sweep --shard`: the columns point and points first) and the
/// number of failed points.
#[pyfunction]
#[pyo3(signature = (request, axes, start=0, stop=None, indexed=false, threads=0, with_header=true))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    request: &PyRequest,
    axes: Vec<(String, Vec<String>)>,
    start: usize,
    stop: Option<usize>,
    indexed: bool,
    threads: usize,
    with_header: bool,
) -> PyResult<(String, usize)> {
    let req = &request.0;
    let setup = req.setup().map_err(input_error)?;
    let settings = req.settings(None).map_err(input_error)?;
    let axes: Vec<Axis> = axes
        .into_iter()
        .map(|(key, values)| {
            if values.is_empty() {
                Err(InputError::new_err(format!(
                    "sweep axis `{key}` has no values"
                )))
            } else {
                Ok(Axis { key, values })
            }
        })
        .collect::<PyResult<_>>()?;
    if axes.is_empty() {
        return Err(InputError::new_err(
            "nothing to sweep: give at least one axis",
        ));
    }
    let total = grid_size(&axes);
    let range = start..stop.unwrap_or(total);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| AirgunError::new_err(e.to_string()))?;
    let points = py.detach(|| pool.install(|| sweep_range(&setup, &axes, &settings, range, || {})));
    let failed = points.iter().filter(|p| p.result.is_err()).count();
    let indexed = indexed.then_some(total);
    let mut text = if with_header {
        header(&axes, indexed.is_some())
    } else {
        String::new()
    };
    text += &csv_rows(&points, indexed);
    Ok((text, failed))
}

/// The number of points of the grid of `axes` (lengths of the value lists).
#[pyfunction]
fn grid_points(axes: Vec<(String, Vec<String>)>) -> usize {
    axes.iter().map(|(_, v)| v.len()).product()
}

/// The values of `KEY=START:STOP:COUNT` exactly as `airgun sweep --range`
/// makes them (text, one per point).
#[pyfunction]
fn range_values(start: f64, stop: f64, count: usize) -> PyResult<Vec<String>> {
    Axis::range(&format!("range={start:e}:{stop:e}:{count}"))
        .map(|a| a.values)
        .map_err(input_error)
}

/// Merge shard tables `[(origin, text)]` (as `airgun merge`).
#[pyfunction]
fn merge(parts: Vec<(String, String)>) -> PyResult<String> {
    airgun::sweep::merge(&parts).map_err(input_error)
}

/// Names of the built-in gun and pellet presets and of the integrators.
#[pyfunction]
fn catalogue() -> (Vec<&'static str>, Vec<&'static str>, Vec<&'static str>) {
    (
        airgun::GUN_PRESETS.iter().map(|p| p.0).collect(),
        airgun::PELLET_PRESETS.iter().map(|p| p.0).collect(),
        airgun::integrator::CATALOGUE
            .iter()
            .map(|e| e.name)
            .collect(),
    )
}

#[pymodule]
fn _airgun(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AirgunError", py.get_type::<AirgunError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ShotError", py.get_type::<ShotError>())?;
    m.add("DEFAULT_RTOL", airgun::DEFAULT_RTOL)?;
    m.add("DEFAULT_ATOL", airgun::DEFAULT_ATOL)?;
    m.add("DEFAULT_EULER_DT", airgun::DEFAULT_EULER_DT)?;
    m.add("DEFAULT_T_END", Request::default().t_end)?;
    m.add_function(wrap_pyfunction!(fire, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(grid_points, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(range_values, m)?)?;
    m.add_function(wrap_pyfunction!(catalogue, m)?)?;
    m.add_class::<problem::Problem>()?;
    m.add_class::<PyRequest>()?;
    Ok(())
}
