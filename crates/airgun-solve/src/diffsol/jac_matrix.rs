//! Writing a Jacobian given as (pattern, values) into diffsol's matrix types.

use ::diffsol::matrix::sparsity::MatrixSparsity;
use ::diffsol::{FaerSparseMat, Matrix, MatrixCommon, NalgebraMat};

/// A diffsol matrix that can be filled from a fixed sparsity pattern.
pub trait JacMatrix: Matrix<T = f64> {
    /// Sparsity for `pattern` (`None` for dense storage).
    fn sparsity_of(n: usize, pattern: &[(usize, usize)]) -> Option<Self::Sparsity>;
    /// Storage slot of every pattern entry in a matrix built with that sparsity.
    fn slots(&self, pattern: &[(usize, usize)]) -> Vec<usize>;
    /// Overwrite the matrix: zero, then add `vals[k]` at `slots[k]`.
    fn write(&mut self, slots: &[usize], vals: &[f64]);
}

impl JacMatrix for NalgebraMat<f64> {
    fn sparsity_of(_n: usize, _pattern: &[(usize, usize)]) -> Option<Self::Sparsity> {
        None
    }
    fn slots(&self, pattern: &[(usize, usize)]) -> Vec<usize> {
        let nr = self.nrows();
        pattern.iter().map(|&(r, c)| r + c * nr).collect()
    }
    fn write(&mut self, slots: &[usize], vals: &[f64]) {
        let data = self.inner_mut().as_mut_slice();
        data.fill(0.0);
        for (&s, &v) in slots.iter().zip(vals) {
            data[s] += v;
        }
    }
}

impl JacMatrix for FaerSparseMat<f64> {
    fn sparsity_of(n: usize, pattern: &[(usize, usize)]) -> Option<Self::Sparsity> {
        let mut idx = pattern.to_vec();
        // Keep the diagonal structurally present: the Newton matrix I - h J needs it.
        idx.extend((0..n).map(|i| (i, i)));
        idx.sort_unstable();
        idx.dedup();
        Some(
            <Self::Sparsity as MatrixSparsity<Self>>::try_from_indices(n, n, idx)
                .expect("valid sparsity pattern"),
        )
    }
    fn slots(&self, pattern: &[(usize, usize)]) -> Vec<usize> {
        let m = &self.inner()[0];
        let col_ptr = m.symbolic().col_ptr();
        let row_idx = m.symbolic().row_idx();
        pattern
            .iter()
            .map(|&(r, c)| {
                let (a, b) = (col_ptr[c], col_ptr[c + 1]);
                a + row_idx[a..b]
                    .binary_search(&r)
                    .expect("entry in the sparsity pattern")
            })
            .collect()
    }
    fn write(&mut self, slots: &[usize], vals: &[f64]) {
        let data = self.inner_mut()[0].val_mut();
        data.fill(0.0);
        for (&s, &v) in slots.iter().zip(vals) {
            data[s] += v;
        }
    }
}
