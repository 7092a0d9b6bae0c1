//! [`Ode`]: a plain ODE `y' = f(t, y)` (one mode, no roots, every state
//! accepted) for users of the integrators outside the airgun model, with an
//! analytic Jacobian or a finite-difference one whose columns are grouped
//! by a colouring of the sparsity pattern, and per-component absolute
//! tolerances.

use super::system::{HybridSystem, Jump};

/// A right-hand side `f(t, y, dy)`.
pub type OdeFn<'a> = Box<dyn Fn(f64, &[f64], &mut [f64]) + 'a>;

enum Jacobian<'a> {
    /// The user's values in the pattern's order.
    Analytic(OdeFn<'a>),
    /// Forward differences, one right-hand side per colour: columns of the
    /// same colour share no row of the pattern, so one perturbation gives
    /// all of them.
    Differences { colours: Vec<Vec<usize>> },
}

/// A plain ODE as a [`HybridSystem`] (see the module documentation).
///
/// ```
/// use airgun_solve::{ndf, NdfSettings, Ode};
/// // y' = -y, y(0) = 1: the finite-difference Jacobian of a diagonal pattern.
/// let ode = Ode::new(1, |_t, y, dy| dy[0] = -y[0]).with_pattern(vec![(0, 0)]);
/// let s = NdfSettings { rtol: 1e-8, atol: 1e-10, t_end: 1.0, ..NdfSettings::default() };
/// let sol = ndf(&ode, 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
/// assert!((sol.y[0] - (-1.0f64).exp()).abs() < 1e-7);
/// ```
pub struct Ode<'a> {
    n: usize,
    f: OdeFn<'a>,
    pattern: Vec<(usize, usize)>,
    jacobian: Jacobian<'a>,
    scales: Vec<f64>,
}

/// Greedy colouring of the columns of `pattern` (an `n x n` sparsity
/// pattern): each column gets the first colour none of whose columns shares
/// a row with it. Returns the columns of each colour.
pub fn colour_columns(n: usize, pattern: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut rows_of = vec![Vec::new(); n];
    for &(r, c) in pattern {
        rows_of[c].push(r);
    }
    // For each colour, the rows its columns already occupy.
    let mut used: Vec<Vec<bool>> = Vec::new();
    let mut colours: Vec<Vec<usize>> = Vec::new();
    for (c, rows) in rows_of.iter().enumerate() {
        let k = (0..colours.len())
            .find(|&k| rows.iter().all(|&r| !used[k][r]))
            .unwrap_or_else(|| {
                used.push(vec![false; n]);
                colours.push(Vec::new());
                colours.len() - 1
            });
        for &r in rows {
            used[k][r] = true;
        }
        colours[k].push(c);
    }
    colours
}

impl<'a> Ode<'a> {
    /// An `n`-dimensional ODE with right-hand side `f`: a dense pattern, the
    /// Jacobian by finite differences (`n` right-hand sides each), unit
    /// absolute-tolerance scales.
    pub fn new(n: usize, f: impl Fn(f64, &[f64], &mut [f64]) + 'a) -> Self {
        let pattern: Vec<(usize, usize)> =
            (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).collect();
        Self {
            n,
            f: Box::new(f),
            jacobian: Jacobian::Differences {
                colours: colour_columns(n, &pattern),
            },
            pattern,
            scales: vec![1.0; n],
        }
    }

    /// The Jacobian's sparsity pattern (`(row, col)` pairs; entries outside
    /// it are taken as zero): finite differences then need one right-hand
    /// side per colour of the pattern's columns ([`colour_columns`]), and
    /// the Newton matrix is factorised by the banded-plus-border solver.
    pub fn with_pattern(mut self, pattern: Vec<(usize, usize)>) -> Self {
        if let Jacobian::Differences { colours } = &mut self.jacobian {
            *colours = colour_columns(self.n, &pattern);
        }
        self.pattern = pattern;
        self
    }

    /// The exact Jacobian: `jac(t, y, vals)` writes `df/dy` in the order of
    /// `pattern`.
    pub fn with_jacobian(
        mut self,
        pattern: Vec<(usize, usize)>,
        jac: impl Fn(f64, &[f64], &mut [f64]) + 'a,
    ) -> Self {
        self.pattern = pattern;
        self.jacobian = Jacobian::Analytic(Box::new(jac));
        self
    }

    /// Per-component absolute tolerances: the integrator's `atol` is then
    /// multiplied by `atol_i` for component `i` (set the settings' `atol`
    /// to 1 to give them directly).
    pub fn with_atol(mut self, atol: Vec<f64>) -> Self {
        assert_eq!(atol.len(), self.n, "one absolute tolerance per component");
        self.scales = atol;
        self
    }

    /// Right-hand sides per finite-difference Jacobian (`None` with an
    /// analytic one).
    pub fn colours(&self) -> Option<usize> {
        match &self.jacobian {
            Jacobian::Differences { colours } => Some(colours.len()),
            Jacobian::Analytic(_) => None,
        }
    }
}

impl HybridSystem for Ode<'_> {
    type Mode = ();
    type Event = ();
    fn dim(&self) -> usize {
        self.n
    }
    fn num_roots(&self) -> usize {
        0
    }
    fn rhs(&self, _: &(), t: f64, y: &[f64], dy: &mut [f64]) {
        (self.f)(t, y, dy)
    }
    fn roots(&self, _: &(), _t: f64, _y: &[f64], _g: &mut [f64]) {}
    fn on_root(
        &self,
        _: &(),
        which: usize,
        _t: f64,
        _y: &mut [f64],
    ) -> Result<Jump<(), ()>, String> {
        Err(format!("a plain ODE has no root functions (root {which})"))
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.pattern.clone()
    }
    /// The analytic Jacobian, or forward differences with the step
    /// `sqrt(eps) max(|y_j|, atol scale_j)` per column.
    fn jacobian(&self, _: &(), t: f64, y: &[f64], vals: &mut [f64]) {
        let colours = match &self.jacobian {
            Jacobian::Analytic(jac) => return jac(t, y, vals),
            Jacobian::Differences { colours } => colours,
        };
        let n = self.n;
        let (mut f0, mut f1, mut yp) = (vec![0.0; n], vec![0.0; n], y.to_vec());
        let mut h = vec![0.0; n];
        (self.f)(t, y, &mut f0);
        // Which colour each column has, to read the entries back.
        let mut colour_of = vec![0; n];
        for (k, cols) in colours.iter().enumerate() {
            for &c in cols {
                colour_of[c] = k;
            }
        }
        for (k, cols) in colours.iter().enumerate() {
            for &c in cols {
                h[c] = f64::EPSILON.sqrt() * y[c].abs().max(self.scales[c]);
                yp[c] = y[c] + h[c];
                // The step actually taken (rounding).
                h[c] = yp[c] - y[c];
            }
            (self.f)(t, &yp, &mut f1);
            for (v, &(r, c)) in vals.iter_mut().zip(&self.pattern) {
                if colour_of[c] == k {
                    *v = (f1[r] - f0[r]) / h[c];
                }
            }
            for &c in cols {
                yp[c] = y[c];
            }
        }
    }
    fn scales(&self) -> Vec<f64> {
        self.scales.clone()
    }
}
