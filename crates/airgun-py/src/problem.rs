//! The model as an ODE for other people's solvers (SciPy, scikit-sundae,
//! JAX): the initial state, the right-hand side, the sparse Jacobian, the
//! root functions and the event handler of one gun and pellet, with the
//! hybrid mode (piston and pellet phases) kept in the object.

use crate::{input_error, InputError};
use airgun::model::{root, LedgerRow, Mode, Model};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Names of the root functions, by index (`airgun_model::root`).
const ROOT_NAMES: [&str; root::COUNT] = [
    "pellet_start",
    "pellet_stop",
    "muzzle",
    "wall",
    "reversal",
    "release",
];

/// A sparse matrix in CSC form: (data, row indices, column pointers).
type Csc<'py> = (
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyArray1<i64>>,
);

/// A gun and pellet as a hybrid ODE `dy/dt = f(mode, y)` with root
/// functions `g(mode, y)`: an event is a root going from positive to zero or
/// below; `on_root` edits the state and switches the mode.
#[pyclass(module = "airgun._airgun")]
pub struct Problem {
    model: Model,
    mode: Mode,
    /// Jacobian entries in CSC order: (column pointers, row indices).
    indptr: Vec<i64>,
    indices: Vec<i64>,
    /// For each entry of the model's pattern, its CSC slot (duplicates add).
    slot: Vec<usize>,
}

impl Problem {
    fn state<'a>(&self, y: &'a PyReadonlyArray1<'_, f64>) -> PyResult<&'a [f64]> {
        let s = y
            .as_slice()
            .map_err(|e| InputError::new_err(format!("y must be contiguous: {e}")))?;
        if s.len() != self.model.dim() {
            return Err(InputError::new_err(format!(
                "y has {} components, the model {}",
                s.len(),
                self.model.dim()
            )));
        }
        Ok(s)
    }
}

#[pymethods]
impl Problem {
    /// The model of a gun and a pellet with `KEY=VALUE` overrides.
    #[new]
    #[pyo3(signature = (gun, pellet, sets))]
    fn new(gun: &str, pellet: &str, sets: Vec<String>) -> PyResult<Self> {
        let mut setup = airgun::Setup::load(gun, pellet).map_err(input_error)?;
        for s in &sets {
            setup.set(s).map_err(input_error)?;
        }
        let model = setup.model().map_err(input_error)?;
        let y0 = model.initial_state();
        let mode = model.initial_mode(&y0);
        let pattern = model.jacobian_pattern();
        let n = model.dim();
        let mut order: Vec<(usize, usize)> = pattern.iter().map(|&(r, c)| (c, r)).collect();
        order.sort_unstable();
        order.dedup();
        let mut indptr = vec![0i64; n + 1];
        for &(c, _) in &order {
            indptr[c + 1] += 1;
        }
        for c in 0..n {
            indptr[c + 1] += indptr[c];
        }
        let indices = order.iter().map(|&(_, r)| r as i64).collect();
        let slot = pattern
            .iter()
            .map(|&(r, c)| order.binary_search(&(c, r)).expect("entry in the pattern"))
            .collect();
        Ok(Self {
            model,
            mode,
            indptr,
            indices,
            slot,
        })
    }

    /// Number of state components.
    #[getter]
    fn dim(&self) -> usize {
        self.model.dim()
    }

    /// The initial state (the gun cocked, the pellet seated), in SI units.
    #[getter]
    fn y0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.initial_state())
    }

    /// Names of the state components (with units), in order.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        self.model.state_names()
    }

    /// Typical magnitude of each component: absolute tolerances are in
    /// these units (`atol * scales` is the workspace's absolute tolerance).
    #[getter]
    fn scales<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.model.scales())
    }

    /// Names of the root functions, by index.
    #[getter]
    fn root_names(&self) -> Vec<&'static str> {
        ROOT_NAMES.to_vec()
    }

    /// The current hybrid mode (piston and pellet phases), as text.
    #[getter]
    fn mode(&self) -> String {
        format!("{:?}", self.mode)
    }

    /// Back to the initial mode.
    fn reset(&mut self) {
        let y0 = self.model.initial_state();
        self.mode = self.model.initial_mode(&y0);
    }

    /// dy/dt at (t, y) in the current mode.
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let y = self.state(&y)?;
        let mut dy = vec![0.0; y.len()];
        self.model.rhs(&self.mode, t, y, &mut dy);
        Ok(PyArray1::from_vec(py, dy))
    }

    /// The analytic Jacobian df/dy at (t, y) in the current mode, in CSC
    /// form: (data, indices, indptr), for `scipy.sparse.csc_array`.
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Csc<'py>> {
        let y = self.state(&y)?;
        let mut vals = vec![0.0; self.slot.len()];
        self.model.jacobian(&self.mode, t, y, &mut vals);
        let mut data = vec![0.0; self.indices.len()];
        for (k, v) in vals.into_iter().enumerate() {
            data[self.slot[k]] += v;
        }
        Ok((
            PyArray1::from_vec(py, data),
            PyArray1::from_slice(py, &self.indices),
            PyArray1::from_slice(py, &self.indptr),
        ))
    }

    /// The Jacobian's structure (every entry any mode can fill), in CSC
    /// form: (indices, indptr).
    fn jacobian_pattern<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>) {
        (
            PyArray1::from_slice(py, &self.indices),
            PyArray1::from_slice(py, &self.indptr),
        )
    }

    /// The root functions at (t, y) in the current mode: an event happens
    /// where one goes from positive to zero or below.
    fn roots<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let _ = t;
        let y = self.state(&y)?;
        let mut g = vec![0.0; root::COUNT];
        self.model.roots(&self.mode, y, &mut g);
        Ok(PyArray1::from_vec(py, g))
    }

    /// Apply event `which` at (t, y): returns the edited state, the event's
    /// name (as in `airgun shot --json`) and whether the shot ends there;
    /// the mode switches.
    fn on_root<'py>(
        &mut self,
        py: Python<'py>,
        which: usize,
        t: f64,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, &'static str, bool)> {
        if which >= root::COUNT {
            return Err(InputError::new_err(format!(
                "root {which} does not exist: there are {}",
                root::COUNT
            )));
        }
        let mut y = self.state(&y)?.to_vec();
        let tr = self
            .model
            .apply_root(&self.mode, which, t, &mut y)
            .map_err(|e| crate::ShotError::new_err(format!("at t = {t:e} s: {e}")))?;
        self.mode = tr.mode;
        Ok((PyArray1::from_vec(py, y), tr.kind.as_str(), tr.terminal))
    }

    /// Why the model cannot represent (t, y) in the current mode (a negative
    /// gas mass, a pellet behind its seat), or None.
    fn check(&self, t: f64, y: PyReadonlyArray1<'_, f64>) -> PyResult<Option<String>> {
        let y = self.state(&y)?;
        Ok(self
            .model
            .check_state(&self.mode, t, y)
            .err()
            .map(|e| e.to_string()))
    }

    /// The energy ledger at y in the current mode: `{group_row: J}` (the
    /// rows of the shot's `energy` budget).
    fn energies<'py>(
        &self,
        py: Python<'py>,
        y: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let y = self.state(&y)?;
        let ledger = self.model.energies(&self.mode, y);
        let d = PyDict::new(py);
        for row in LedgerRow::ALL {
            d.set_item(
                format!("{}_{}", row.group().name(), row.name()),
                ledger[row],
            )?;
        }
        Ok(d)
    }

    /// The phase and state at (t, y), as in error messages.
    fn describe(&self, y: PyReadonlyArray1<'_, f64>) -> PyResult<String> {
        let y = self.state(&y)?;
        Ok(self.model.describe(&self.mode, y))
    }
}
