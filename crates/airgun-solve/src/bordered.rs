//! A linear solver for banded matrices with a dense border: the structure of
//! a spring (block-tridiagonal in interleaved position/velocity ordering)
//! coupled to a few gas, pellet and quadrature states.
//!
//! `A = [S C; R D]` with `S` the leading `k x k` block of bandwidth at most
//! [`MAX_BAND`], `C`, `R` sparse couplings and `D` a dense border. `S` is
//! factorised by banded LU with partial pivoting, the Schur complement
//! `D - R S^{-1} C` by dense LU. The split `k` is found from the sparsity
//! pattern alone: for each bandwidth limit `w <= MAX_BAND`, the longest leading
//! block whose entries all lie within `w` of the diagonal; the limit with the
//! least work per solve wins. Cost per factorisation `O(k kl (kl + ku))` plus
//! one banded solve per nonzero column of `C`; per solve `O(k (kl + ku))` plus
//! the dense border.

use crate::banded::{BandLu, DenseLu};
use diffsol::{FaerContext, FaerSparseMat, FaerVec, LaError, Matrix, MatrixCommon, Vector};
use diffsol_la::{LinearOp, LinearSolver};
use std::cell::RefCell;

/// Largest distance from the diagonal of an entry of the banded block.
pub const MAX_BAND: usize = 8;

/// Structure of the matrix, fixed by its sparsity.
#[derive(Clone, Debug, Default)]
struct Layout {
    n: usize,
    k: usize,
    kl: usize,
    ku: usize,
    /// Border columns (global index) with a nonzero above the border.
    c_cols: Vec<usize>,
}

/// Banded-plus-border LU solver for [`FaerSparseMat`].
#[derive(Default)]
pub struct BorderedLu {
    layout: Layout,
    a: Option<FaerSparseMat<f64>>,
    band: BandLu,
    /// `S^{-1} C` for each column of `c_cols`, each of length `k`.
    x: Vec<Vec<f64>>,
    /// Entries of `R`: (border row, column < k, value).
    r: Vec<(usize, usize, f64)>,
    /// Entries of `C`: (row < k, index into `c_cols`, value).
    c: Vec<(usize, usize, f64)>,
    schur: Option<DenseLu>,
    failed: Option<String>,
    scratch: RefCell<Vec<f64>>,
}

impl BorderedLu {
    /// Size of the banded block and its bandwidths `(k, kl, ku)` (after `set_sparsity`).
    pub fn split(&self) -> (usize, usize, usize) {
        (self.layout.k, self.layout.kl, self.layout.ku)
    }

    /// Factorise the `n x n` matrix given by `(row, col)` entries and values
    /// (duplicates add up), outside diffsol.
    pub fn from_triplets(
        n: usize,
        entries: &[(usize, usize)],
        values: &[f64],
    ) -> Result<Self, String> {
        let idx: Vec<(usize, usize)> = {
            let mut v = entries.to_vec();
            v.extend((0..n).map(|i| (i, i)));
            v
        };
        let mut vals = values.to_vec();
        vals.resize(idx.len(), 0.0);
        let a = Mat::try_from_triplets(n, n, idx, vals, FaerContext::default())
            .map_err(|e| e.to_string())?;
        let mut s = Self::default();
        s.install(a);
        s.factor()?;
        Ok(s)
    }

    /// Solve `A x = b` in place with the factors of [`BorderedLu::from_triplets`].
    pub fn solve_slice_in_place(&self, b: &mut [f64]) {
        self.solve_slice(b)
    }

    fn install(&mut self, a: Mat) {
        let n = a.nrows();
        let entries: Vec<(usize, usize)> = {
            let m = &a.inner()[0];
            let (cp, ri) = (m.symbolic().col_ptr(), m.symbolic().row_idx());
            (0..n)
                .flat_map(|c| (cp[c]..cp[c + 1]).map(move |p| (ri[p], c)))
                .collect()
        };
        self.layout = Self::plan(n, &entries);
        let l = &self.layout;
        self.band = BandLu::new(l.k, l.kl, l.ku);
        self.x = vec![vec![0.0; l.k]; l.c_cols.len()];
        self.a = Some(a);
        self.failed = None;
    }

    /// The split for one bandwidth limit `w`.
    fn plan_for(n: usize, entries: &[(usize, usize)], w: usize) -> Layout {
        let mut k = n;
        for &(r, c) in entries {
            if r.abs_diff(c) > w {
                k = k.min(r.max(c));
            }
        }
        let (mut kl, mut ku) = (0, 0);
        let mut c_cols = Vec::new();
        for &(r, c) in entries {
            if r < k && c < k {
                if r > c {
                    kl = kl.max(r - c);
                } else {
                    ku = ku.max(c - r);
                }
            } else if r < k && c >= k {
                c_cols.push(c);
            }
        }
        c_cols.sort_unstable();
        c_cols.dedup();
        Layout {
            n,
            k,
            kl,
            ku,
            c_cols,
        }
    }

    /// Work of one solve with a layout (multiply-adds), used to choose it.
    fn solve_cost(l: &Layout, entries: &[(usize, usize)]) -> usize {
        let nb = l.n - l.k;
        let r_nnz = entries
            .iter()
            .filter(|&&(r, c)| r >= l.k && c < l.k)
            .count();
        l.k * (2 * l.kl + l.ku + 1) + nb * nb + r_nnz + l.c_cols.len() * l.k
    }

    /// Choose the bandwidth limit (at most [`MAX_BAND`]) that minimises the solve work.
    fn plan(n: usize, entries: &[(usize, usize)]) -> Layout {
        (1..=MAX_BAND)
            .map(|w| Self::plan_for(n, entries, w))
            .min_by_key(|l| Self::solve_cost(l, entries))
            .expect("at least one candidate")
    }

    fn factor(&mut self) -> Result<(), String> {
        let a = self.a.as_ref().expect("sparsity set");
        let m = &a.inner()[0];
        let (n, k) = (self.layout.n, self.layout.k);
        let nb = n - k;
        let col_ptr = m.symbolic().col_ptr();
        let row_idx = m.symbolic().row_idx();
        let val = m.val();
        self.band.clear();
        self.r.clear();
        self.c.clear();
        let mut d = vec![0.0; nb * nb];
        for col in 0..n {
            for p in col_ptr[col]..col_ptr[col + 1] {
                let (row, v) = (row_idx[p], val[p]);
                match (row < k, col < k) {
                    (true, true) => self.band.add(row, col, v),
                    (false, true) => self.r.push((row - k, col, v)),
                    (true, false) => {
                        let q = self
                            .layout
                            .c_cols
                            .binary_search(&col)
                            .expect("planned column");
                        self.c.push((row, q, v));
                    }
                    (false, false) => d[(row - k) * nb + (col - k)] += v,
                }
            }
        }
        if k > 0 {
            self.band
                .factor()
                .map_err(|j| format!("zero pivot in the banded block at {j}"))?;
        }
        for xq in self.x.iter_mut() {
            xq.fill(0.0);
        }
        for &(row, q, v) in &self.c {
            self.x[q][row] += v;
        }
        for xq in self.x.iter_mut() {
            self.band.solve(xq);
        }
        for &(rb, col, v) in &self.r {
            for (q, &cc) in self.layout.c_cols.iter().enumerate() {
                d[rb * nb + (cc - k)] -= v * self.x[q][col];
            }
        }
        self.schur = if nb > 0 {
            Some(DenseLu::factor(nb, d).map_err(|j| format!("singular Schur complement at {j}"))?)
        } else {
            None
        };
        Ok(())
    }

    fn solve_slice(&self, b: &mut [f64]) {
        let (n, k) = (self.layout.n, self.layout.k);
        let (bs, bb) = b.split_at_mut(k);
        if k > 0 {
            self.band.solve(bs);
        }
        if let Some(s) = &self.schur {
            for &(rb, col, v) in &self.r {
                bb[rb] -= v * bs[col];
            }
            s.solve(bb);
            for (q, &cc) in self.layout.c_cols.iter().enumerate() {
                let y = bb[cc - k];
                if y != 0.0 {
                    for (z, x) in bs.iter_mut().zip(&self.x[q]) {
                        *z -= x * y;
                    }
                }
            }
        }
        debug_assert_eq!(b.len(), n);
    }

    fn solve_transpose_slice(&self, b: &mut [f64]) {
        let k = self.layout.k;
        let (bs, bb) = b.split_at_mut(k);
        let mut z = self.scratch.borrow_mut();
        z.clear();
        z.extend_from_slice(bs);
        if k > 0 {
            self.band.solve_transpose(&mut z);
        }
        if let Some(s) = &self.schur {
            for &(row, q, v) in &self.c {
                bb[self.layout.c_cols[q] - k] -= v * z[row];
            }
            s.solve_transpose(bb);
            for &(rb, col, v) in &self.r {
                bs[col] -= v * bb[rb];
            }
        }
        if k > 0 {
            self.band.solve_transpose(bs);
        }
    }
}

type Mat = FaerSparseMat<f64>;

impl LinearSolver<Mat> for BorderedLu {
    fn set_sparsity<C: LinearOp<T = f64, V = FaerVec<f64>, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        let a = Mat::new_from_sparsity(op.nrows(), op.ncols(), op.sparsity(), *op.context());
        self.install(a);
    }

    fn set_linearisation<C: LinearOp<T = f64, V = FaerVec<f64>, M = Mat, C = FaerContext>>(
        &mut self,
        op: &C,
    ) {
        op.matrix_inplace(self.a.as_mut().expect("set_sparsity first"));
        self.failed = self.factor().err();
    }

    fn solve_in_place(&self, b: &mut FaerVec<f64>) -> Result<(), LaError> {
        if let Some(e) = &self.failed {
            return Err(LaError::Other(format!("bordered LU: {e}")));
        }
        b.for_each_batch_host([], |b, [], _| self.solve_slice(b));
        Ok(())
    }

    fn solve_transpose_in_place(&self, b: &mut FaerVec<f64>) -> Result<(), LaError> {
        if let Some(e) = &self.failed {
            return Err(LaError::Other(format!("bordered LU: {e}")));
        }
        b.for_each_batch_host([], |b, [], _| self.solve_transpose_slice(b));
        Ok(())
    }
}
