//! [`BorderedLu`]: the banded-plus-border factorisation
//! ([`crate::BorderedFactor`]) after the elimination of two-entry rows
//! ([`ReducedFactor`]) as a diffsol linear solver on faer sparse matrices:
//! the structure of a spring (block-tridiagonal in interleaved
//! position/velocity ordering) coupled to a few gas and pellet states and to
//! quadratures nothing depends on.
//!
//! The split is found from the sparsity pattern alone (see
//! [`crate::BorderedFactor`]); cost per factorisation `O(k kl (kl + ku))` plus one
//! banded solve per rank of the coupling `C`, per solve `O(k (kl + ku))` plus
//! the dense core border.

use crate::linalg::reduced::ReducedFactor;
use ::diffsol::{FaerContext, FaerSparseMat, FaerVec, LaError, Matrix, MatrixCommon, Vector};
use diffsol_la::{LinearOp, LinearSolver};

/// Banded-plus-border LU solver for [`FaerSparseMat`].
#[derive(Default)]
pub struct BorderedLu {
    f: ReducedFactor,
    a: Option<FaerSparseMat<f64>>,
    failed: Option<String>,
}

impl BorderedLu {
    /// Size of the banded block of the reduced system and its bandwidths
    /// `(k, kl, ku)` (after `set_sparsity`).
    pub fn split(&self) -> (usize, usize, usize) {
        self.f.split()
    }

    /// Factorise the `n x n` matrix given by `(row, col)` entries and values
    /// (duplicates add up), outside diffsol.
    pub fn from_triplets(
        n: usize,
        entries: &[(usize, usize)],
        values: &[f64],
    ) -> Result<Self, String> {
        let mut f = ReducedFactor::plan(n, entries);
        f.factor(values)?;
        Ok(Self {
            f,
            a: None,
            failed: None,
        })
    }

    /// Number of unknowns eliminated before the banded factorisation, and
    /// whether the last factorisation fell back to the full matrix.
    pub fn reduction(&self) -> (usize, bool) {
        (self.f.eliminated(), self.f.used_full())
    }

    /// Solve `A x = b` in place with the factors of [`BorderedLu::from_triplets`].
    pub fn solve_slice_in_place(&self, b: &mut [f64]) {
        self.f.solve(b)
    }

    /// Solve `A^T x = b` in place with the factors of [`BorderedLu::from_triplets`].
    pub fn solve_transpose_slice_in_place(&self, b: &mut [f64]) {
        self.f.solve_transpose(b)
    }

    fn pattern(a: &Mat) -> Vec<(usize, usize)> {
        let m = &a.inner()[0];
        let (cp, ri) = (m.symbolic().col_ptr(), m.symbolic().row_idx());
        (0..a.ncols())
            .flat_map(|c| (cp[c]..cp[c + 1]).map(move |p| (ri[p], c)))
            .collect()
    }

    fn refactor(&mut self) {
        let a = self.a.as_ref().expect("set_sparsity first");
        self.failed = self.f.factor(a.inner()[0].val()).err();
    }
}

type Mat = FaerSparseMat<f64>;

impl LinearSolver<Mat> for BorderedLu {
    fn set_sparsity<C: LinearOp<T = f64, V = FaerVec<f64>, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        let a = Mat::new_from_sparsity(op.nrows(), op.ncols(), op.sparsity(), *op.context());
        self.f = ReducedFactor::plan(a.nrows(), &Self::pattern(&a));
        self.a = Some(a);
        self.failed = None;
    }

    fn set_linearisation<C: LinearOp<T = f64, V = FaerVec<f64>, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        op.matrix_inplace(self.a.as_mut().expect("set_sparsity first"));
        self.refactor();
    }

    fn solve_in_place(&self, b: &mut FaerVec<f64>) -> Result<(), LaError> {
        if let Some(e) = &self.failed {
            return Err(LaError::Other(format!("bordered LU: {e}")));
        }
        b.for_each_batch_host([], |b, [], _| self.f.solve(b));
        Ok(())
    }

    fn solve_transpose_in_place(&self, b: &mut FaerVec<f64>) -> Result<(), LaError> {
        if let Some(e) = &self.failed {
            return Err(LaError::Other(format!("bordered LU: {e}")));
        }
        b.for_each_batch_host([], |b, [], _| self.f.solve_transpose(b));
        Ok(())
    }
}
