//! Dense LU of a matrix some of whose unknowns no equation reads: the
//! Newton matrix `I - h (A (x) J)` of a collocation step, where `J` has
//! empty columns for the components nothing depends on (quadratures such as
//! an energy ledger). Such a column of the matrix is the unit vector, so the
//! system splits exactly into the square block of the other unknowns
//! (`active`), factorised, and the passive unknowns, which follow by one
//! product: with `M = [[M_aa, 0], [M_pa, I]]`,
//!
//! ```text
//! x_a = M_aa^-1 b_a,    x_p = b_p - M_pa x_a.
//! ```
//!
//! The cost is that of the active block alone, `O(n_a^3)` instead of
//! `O(n^3)`. This is the dense counterpart of the sinks of
//! [`super::bordered_factor`] (border unknowns whose column holds only the
//! diagonal), for the dense Newton matrices of the one-step schemes.

use super::banded::DenseLu;

/// LU factors of the active block and the rows that give the passive
/// unknowns.
#[derive(Clone, Debug, Default)]
pub struct PassiveLu {
    /// Indices of the active unknowns, then of the passive ones.
    active: Vec<usize>,
    passive: Vec<usize>,
    lu: DenseLu,
    /// `M_pa`, row-major (`passive.len() x active.len()`).
    coupling: Vec<f64>,
    block: Vec<f64>,
    work: Vec<f64>,
}

impl PassiveLu {
    /// A factorisation for `n x n` matrices whose columns at `passive` are
    /// the unit vectors (not checked: the caller knows its pattern).
    pub fn new(n: usize, passive: &[usize]) -> Self {
        let mut is_passive = vec![false; n];
        for &p in passive {
            is_passive[p] = true;
        }
        let active: Vec<usize> = (0..n).filter(|&i| !is_passive[i]).collect();
        let passive: Vec<usize> = (0..n).filter(|&i| is_passive[i]).collect();
        Self {
            coupling: vec![0.0; passive.len() * active.len()],
            block: vec![0.0; active.len() * active.len()],
            work: vec![0.0; active.len()],
            active,
            passive,
            lu: DenseLu::default(),
        }
    }

    /// Factorise the row-major `n x n` matrix `a`. Returns the column (in
    /// `0..n`) of a zero pivot.
    pub fn refactor(&mut self, a: &[f64]) -> Result<(), usize> {
        let na = self.active.len();
        let n = na + self.passive.len();
        for (k, &r) in self.active.iter().enumerate() {
            for (l, &c) in self.active.iter().enumerate() {
                self.block[k * na + l] = a[r * n + c];
            }
        }
        for (k, &r) in self.passive.iter().enumerate() {
            for (l, &c) in self.active.iter().enumerate() {
                self.coupling[k * na + l] = a[r * n + c];
            }
        }
        self.lu
            .refactor(na, &self.block)
            .map_err(|col| self.active[col])
    }

    /// Solve `M x = b` in place.
    pub fn solve(&mut self, b: &mut [f64]) {
        let na = self.active.len();
        for (w, &i) in self.work.iter_mut().zip(&self.active) {
            *w = b[i];
        }
        self.lu.solve(&mut self.work);
        for (&i, w) in self.active.iter().zip(&self.work) {
            b[i] = *w;
        }
        for (row, &p) in self.coupling.chunks_exact(na.max(1)).zip(&self.passive) {
            let s: f64 = row.iter().zip(&self.work).map(|(m, x)| m * x).sum();
            b[p] -= s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// Against the dense LU of the whole matrix, on a 5 x 5 system whose
    /// columns 1 and 4 are unit vectors.
    #[test]
    fn matches_the_full_factorisation() {
        let n = 5;
        let mut a = vec![
            4.0, 0.0, 1.0, -2.0, 0.0, //
            1.0, 1.0, 3.0, 0.5, 0.0, //
            -1.0, 0.0, 5.0, 1.0, 0.0, //
            2.0, 0.0, -1.0, 6.0, 0.0, //
            0.3, 0.0, 0.7, -0.2, 1.0,
        ];
        let b = [1.0, -2.0, 0.5, 3.0, 4.0];
        let mut split = PassiveLu::new(n, &[1, 4]);
        split.refactor(&a).unwrap();
        let mut x = b;
        split.solve(&mut x);
        let full = DenseLu::factor(n, a.clone()).unwrap();
        let mut y = b;
        full.solve(&mut y);
        for (x, y) in x.iter().zip(&y) {
            assert_relative_eq!(*x, *y, max_relative = 1e-14, epsilon = 1e-15);
        }
        // A zero pivot is reported in the matrix's own columns.
        a[2 * n + 2] = 0.0;
        a[2 * n] = 0.0;
        a[2 * n + 3] = 0.0;
        assert!(split.refactor(&a).is_err());
    }
}
