//! A positivity-preserving formulation of any [`HybridSystem`]: components
//! that must stay positive (gas masses and energies) are integrated as their
//! logarithms, `z_i = ln y_i`, so no step, Newton iterate or interpolated
//! state can make them negative, and their error is controlled relative to
//! their size however small they get (an absolute tolerance, in the
//! original variables, stops seeing a gas that has nearly all left).
//!
//! With `P` the transformed components and `y_i = exp(z_i)` for `i` in `P`:
//!
//! ```text
//! dz_i/dt = f_i(y) / y_i                                  (i in P)
//! d(dz_i/dt)/dz_j = (df_i/dy_j) s_j / s_i - [i = j] f_i / y_i,
//!     s_k = y_k for k in P, 1 otherwise
//! ```
//!
//! Roots, events, checks and descriptions see the original state. The
//! absolute tolerance of a transformed component is in units of its
//! logarithm (scale 1): `atol` is then a relative error of `y_i`.

use super::structure::{NonStiffBlock, Partition};
use super::system::{HybridSystem, Jump};
use std::cell::RefCell;

/// `inner` with the components listed in `positive` integrated as
/// logarithms (see the module documentation). States passed to and from it
/// are in the transformed variables: [`LogPositive::to_log`] and
/// [`LogPositive::to_original`] convert.
pub struct LogPositive<'a, S: HybridSystem> {
    inner: &'a S,
    /// Whether each component is transformed.
    is_log: Vec<bool>,
    /// The reference value of each component, `y_i = ref_i exp(z_i)` (the
    /// inner scale: `z` is near zero where the component is near its
    /// typical size, so a relative tolerance on `z` stays meaningful).
    reference: Vec<f64>,
    positive: Vec<usize>,
    /// Pattern: the inner pattern, then diagonal entries it lacks.
    pattern: Vec<(usize, usize)>,
    inner_nnz: usize,
    /// For each transformed component (in `positive` order), the slot of its
    /// diagonal entry in `pattern`.
    diagonal: Vec<usize>,
    /// Scratch: the original state, the inner rhs, the inner Jacobian.
    scratch: RefCell<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

impl<'a, S: HybridSystem> LogPositive<'a, S> {
    /// Transform the components `positive` of `inner` (each must be positive
    /// in every state the run will pass through; components not positive in
    /// `y0` should be left out).
    pub fn new(inner: &'a S, positive: &[usize]) -> Self {
        let n = inner.dim();
        let mut is_log = vec![false; n];
        for &i in positive {
            is_log[i] = true;
        }
        let mut pattern = inner.jacobian_pattern();
        let inner_nnz = pattern.len();
        let diagonal = positive
            .iter()
            .map(|&i| match pattern.iter().position(|&e| e == (i, i)) {
                Some(k) => k,
                None => {
                    pattern.push((i, i));
                    pattern.len() - 1
                }
            })
            .collect();
        Self {
            inner,
            is_log,
            reference: inner.scales(),
            positive: positive.to_vec(),
            pattern,
            inner_nnz,
            diagonal,
            scratch: RefCell::new((vec![0.0; n], vec![0.0; n], vec![0.0; inner_nnz])),
        }
    }

    /// The transformed components.
    pub fn positive(&self) -> &[usize] {
        &self.positive
    }

    /// Original variables to transformed ones; `Err` names a component that
    /// is not positive.
    pub fn to_log(&self, y: &[f64], z: &mut [f64]) -> Result<(), String> {
        for (i, (&yi, zi)) in y.iter().zip(z.iter_mut()).enumerate() {
            *zi = if self.is_log[i] {
                if yi.is_nan() || yi <= 0.0 {
                    return Err(format!(
                        "component {i} = {yi:e} must stay positive (it is integrated as its logarithm)"
                    ));
                }
                (yi / self.reference[i]).ln()
            } else {
                yi
            };
        }
        Ok(())
    }

    /// Transformed variables to original ones.
    pub fn to_original(&self, z: &[f64], y: &mut [f64]) {
        for (i, (&zi, yi)) in z.iter().zip(y.iter_mut()).enumerate() {
            *yi = if self.is_log[i] {
                self.reference[i] * zi.exp()
            } else {
                zi
            };
        }
    }

    fn with_original<R>(&self, z: &[f64], f: impl FnOnce(&[f64]) -> R) -> R {
        let mut s = self.scratch.borrow_mut();
        self.to_original(z, &mut s.0);
        f(&s.0)
    }

    fn transform_rhs(&self, z: &[f64], dy: &mut [f64]) {
        for &i in &self.positive {
            dy[i] /= self.reference[i] * z[i].exp();
        }
    }
}

impl<S: HybridSystem> HybridSystem for LogPositive<'_, S> {
    type Mode = S::Mode;
    type Event = S::Event;

    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn num_roots(&self) -> usize {
        self.inner.num_roots()
    }
    /// `dz_i/dt = f_i(y) / y_i` for the transformed components.
    fn rhs(&self, mode: &S::Mode, t: f64, z: &[f64], dz: &mut [f64]) {
        self.with_original(z, |y| self.inner.rhs(mode, t, y, dz));
        self.transform_rhs(z, dz);
    }
    fn rhs_implicit_part(&self, mode: &S::Mode, t: f64, z: &[f64], dz: &mut [f64]) {
        self.with_original(z, |y| self.inner.rhs_implicit_part(mode, t, y, dz));
        self.transform_rhs(z, dz);
    }
    fn roots(&self, mode: &S::Mode, t: f64, z: &[f64], g: &mut [f64]) {
        self.with_original(z, |y| self.inner.roots(mode, t, y, g))
    }
    fn on_root(
        &self,
        mode: &S::Mode,
        which: usize,
        t: f64,
        z: &mut [f64],
    ) -> Result<Jump<S::Mode, S::Event>, String> {
        let mut y = vec![0.0; z.len()];
        self.to_original(z, &mut y);
        let jump = self.inner.on_root(mode, which, t, &mut y)?;
        self.to_log(&y, z)
            .map_err(|e| format!("after the event of root {which}: {e}"))?;
        Ok(jump)
    }
    fn check(&self, mode: &S::Mode, t: f64, z: &[f64]) -> Result<(), String> {
        if let Some(&i) = self.positive.iter().find(|&&i| !z[i].is_finite()) {
            return Err(format!(
                "the logarithm of component {i} is {} (it must stay finite)",
                z[i]
            ));
        }
        self.with_original(z, |y| self.inner.check(mode, t, y))
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.pattern.clone()
    }
    /// `(df_i/dy_j) s_j / s_i`, minus `f_i / y_i` on the diagonal of the
    /// transformed components.
    fn jacobian(&self, mode: &S::Mode, t: f64, z: &[f64], vals: &mut [f64]) {
        let mut guard = self.scratch.borrow_mut();
        let (y, f, inner) = &mut *guard;
        self.to_original(z, y);
        self.inner.jacobian(mode, t, y, inner);
        let s = |k: usize| if self.is_log[k] { y[k] } else { 1.0 };
        for (k, &(r, c)) in self.pattern[..self.inner_nnz].iter().enumerate() {
            vals[k] = inner[k] * s(c) / s(r);
        }
        vals[self.inner_nnz..].fill(0.0);
        self.inner.rhs(mode, t, y, f);
        for (&i, &slot) in self.positive.iter().zip(&self.diagonal) {
            vals[slot] -= f[i] / y[i];
        }
    }
    fn describe(&self, mode: &S::Mode, t: f64, z: &[f64]) -> String {
        self.with_original(z, |y| self.inner.describe(mode, t, y))
    }
    /// The inner scales, with 1 for the transformed components (their
    /// absolute tolerance is relative in the original variables).
    fn scales(&self) -> Vec<f64> {
        let mut s = self.inner.scales();
        for &i in &self.positive {
            s[i] = 1.0;
        }
        s
    }
    fn partition(&self) -> Option<Partition> {
        self.inner.partition()
    }
    fn non_stiff_block(&self) -> Option<NonStiffBlock> {
        self.inner.non_stiff_block()
    }
    fn positive_components(&self) -> Vec<usize> {
        Vec::new()
    }
}
