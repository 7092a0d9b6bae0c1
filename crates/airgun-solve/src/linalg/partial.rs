//! An approximate Newton matrix that leaves out the couplings of a
//! non-stiff block ([`crate::NonStiffBlock`]) and of the sinks.
//!
//! With the state split into the block `c` and the rest `r`,
//! `A = I - c J = [A_cc A_cr; A_rc A_rr]` is replaced by the block lower
//! triangular `M = [D_cc 0; A_rc A_rr]`, `D_cc` the diagonal of `A_cc`: the
//! block is solved by its diagonal, the rest exactly given it. Modified Newton
//! with `M` converges to the same corrector as with `A` (its iteration matrix
//! `M^-1 (M - A)` holds only the block's off-diagonal couplings, scaled by
//! `c`), at a rate of about `c omega_max` when the block is an undamped chain
//! of highest frequency `omega_max`.
//!
//! The rest splits into its *core*, read by other rows (factorised
//! densely), and its *sinks*, read by no other row (the ledger
//! quadratures). The sinks' rows are kept to their diagonal as
//! well: nothing reads them, so the left-out entries only delay each sink's
//! Newton update by one iteration (that part of the iteration matrix is
//! nilpotent) and the converged corrector is the same. The solve costs one
//! multiplication per block or sink unknown plus a dense solve of the small
//! core.

use super::banded::DenseLu;
use std::ops::Range;

/// Where a value of `A` goes.
#[derive(Clone, Copy, Debug)]
enum Dest {
    /// Onto the diagonal of a block or sink unknown (position in `diag`).
    Diag(usize),
    /// Into the dense core (row-major position).
    Core(usize),
    /// Into a core row, in a block column (position in `lower`).
    Lower(usize),
    /// Left out.
    Drop,
}

/// `M` planned once from the pattern of `A`.
#[derive(Clone, Debug)]
pub(crate) struct PartialFactor {
    /// The unknowns solved by their diagonal: the block, then the sinks.
    diag_idx: Vec<usize>,
    /// `diag_idx` as runs of consecutive unknowns: (first position in
    /// `diag_idx`, range of unknowns).
    diag_runs: Vec<(usize, Range<usize>)>,
    core: Vec<usize>,
    /// Entries kept, as (entry, position) per destination: the diagonal of
    /// block and sinks, the dense core, the core's block columns.
    to_diag: Vec<(usize, usize)>,
    to_core: Vec<(usize, usize)>,
    to_lower: Vec<(usize, usize)>,
    /// Number of entries of the planned pattern.
    entries: usize,
    dense: Vec<f64>,
    /// Inverse of the dense core, row-major: a product per solve, whose rows
    /// are independent (the triangular solves of its LU factors are one
    /// chain of dependent operations, divisions included, and the core is
    /// solved about thirteen times per factorisation).
    core_inv: Vec<f64>,
    /// The core's LU factors (storage reused between factorisations).
    lu: DenseLu,
    /// Core-row entries in block columns: (core position, global column).
    lower: Vec<(usize, usize)>,
    lower_vals: Vec<f64>,
    /// Reciprocal diagonal of the `diag_idx` unknowns.
    diag: Vec<f64>,
    scratch: std::cell::RefCell<Vec<f64>>,
}

/// Runs of consecutive values in `idx`, each with its first position.
fn runs(idx: &[usize]) -> Vec<(usize, Range<usize>)> {
    let mut out: Vec<(usize, Range<usize>)> = Vec::new();
    for (k, &i) in idx.iter().enumerate() {
        match out.last_mut() {
            Some((_, r)) if r.end == i => r.end += 1,
            _ => out.push((k, i..i + 1)),
        }
    }
    out
}

/// The entries of `dest` that `pick` maps to a position, as (entry, position).
fn kept(dest: &[Dest], pick: impl Fn(Dest) -> Option<usize>) -> Vec<(usize, usize)> {
    dest.iter()
        .enumerate()
        .filter_map(|(e, &d)| pick(d).map(|p| (e, p)))
        .collect()
}

impl PartialFactor {
    /// Plan for an `n x n` matrix with entries at `pattern` (which must hold
    /// the diagonal) and the block `components`.
    pub fn plan(n: usize, pattern: &[(usize, usize)], components: &[usize]) -> Self {
        let mut in_block = vec![false; n];
        for &i in components {
            in_block[i] = true;
        }
        // An unknown of the rest read off the diagonal by any row: core.
        // Read by none: a sink.
        let mut read = vec![false; n];
        for &(r, c) in pattern {
            if r != c && !in_block[c] {
                read[c] = true;
            }
        }
        let core: Vec<usize> = (0..n).filter(|&i| !in_block[i] && read[i]).collect();
        let mut diag_idx = components.to_vec();
        diag_idx.extend((0..n).filter(|&i| !in_block[i] && !read[i]));
        let (mut cpos, mut dpos) = (vec![usize::MAX; n], vec![usize::MAX; n]);
        for (k, &i) in core.iter().enumerate() {
            cpos[i] = k;
        }
        for (k, &i) in diag_idx.iter().enumerate() {
            dpos[i] = k;
        }
        let nc = core.len();
        let mut lower = Vec::new();
        let dest: Vec<Dest> = pattern
            .iter()
            .map(|&(r, c)| {
                if dpos[r] != usize::MAX {
                    // Block and sink rows: the diagonal only.
                    if r == c {
                        Dest::Diag(dpos[r])
                    } else {
                        Dest::Drop
                    }
                } else if in_block[c] {
                    lower.push((cpos[r], c));
                    Dest::Lower(lower.len() - 1)
                } else {
                    Dest::Core(cpos[r] * nc + cpos[c])
                }
            })
            .collect();
        Self {
            diag_runs: runs(&diag_idx),
            diag: vec![0.0; diag_idx.len()],
            diag_idx,
            dense: vec![0.0; nc * nc],
            core_inv: vec![0.0; nc * nc],
            lu: DenseLu::default(),
            lower_vals: vec![0.0; lower.len()],
            lower,
            scratch: std::cell::RefCell::new(vec![0.0; nc]),
            core,
            to_diag: kept(&dest, |d| match d {
                Dest::Diag(p) => Some(p),
                _ => None,
            }),
            to_core: kept(&dest, |d| match d {
                Dest::Core(p) => Some(p),
                _ => None,
            }),
            to_lower: kept(&dest, |d| match d {
                Dest::Lower(p) => Some(p),
                _ => None,
            }),
            entries: dest.len(),
        }
    }

    /// Factorise from `values`, one per entry of the planned pattern
    /// (repeated entries add up).
    pub fn factor(&mut self, values: &[f64]) -> Result<(), String> {
        assert_eq!(values.len(), self.entries, "one value per entry");
        self.diag.fill(0.0);
        self.dense.fill(0.0);
        self.lower_vals.fill(0.0);
        for &(e, p) in &self.to_diag {
            self.diag[p] += values[e];
        }
        for &(e, p) in &self.to_core {
            self.dense[p] += values[e];
        }
        for &(e, p) in &self.to_lower {
            self.lower_vals[p] += values[e];
        }
        if let Some(k) = self.diag.iter().position(|d| *d == 0.0 || !d.is_finite()) {
            return Err(format!("zero pivot at unknown {}", self.diag_idx[k]));
        }
        for d in self.diag.iter_mut() {
            *d = 1.0 / *d;
        }
        let core = &self.core;
        self.lu
            .refactor(core.len(), &self.dense)
            .map_err(|j| format!("zero pivot at unknown {}", core[j]))?;
        self.lu.inverse_into(&mut self.core_inv);
        Ok(())
    }

    /// Solve `M x = b` in place (after a successful [`PartialFactor::factor`]).
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64]) {
        for (k, r) in &self.diag_runs {
            let inv = &self.diag[*k..*k + r.len()];
            b[r.clone()].iter_mut().zip(inv).for_each(|(x, &d)| *x *= d);
        }
        let mut z = self.scratch.borrow_mut();
        for (z, &g) in z.iter_mut().zip(&self.core) {
            *z = b[g];
        }
        for (&(r, c), &v) in self.lower.iter().zip(&self.lower_vals) {
            z[r] -= v * b[c];
        }
        let nc = self.core.len();
        if nc > 0 {
            for (&g, row) in self.core.iter().zip(self.core_inv.chunks_exact(nc)) {
                b[g] = row.iter().zip(z.iter()).map(|(a, x)| a * x).sum();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{assert_close, products};

    /// On a matrix whose block has no couplings but its diagonal, `M = A`:
    /// the solve is exact.
    #[test]
    fn exact_when_the_block_is_diagonal() {
        // Unknowns 0..4; block {1, 3} with diagonal entries only in its rows.
        let pattern = [
            (0, 0),
            (0, 2),
            (0, 1),
            (1, 1),
            (2, 0),
            (2, 2),
            (2, 3),
            (3, 3),
        ];
        let values = [4.0, 1.0, -2.0, 2.0, 0.5, 3.0, 1.5, -5.0];
        let mut f = PartialFactor::plan(4, &pattern, &[1, 3]);
        f.factor(&values).unwrap();
        let x = [1.0, -2.0, 0.5, 3.0];
        let (mut b, _) = products(4, &pattern, &values, &x);
        f.solve(&mut b);
        assert_close(&b, &x, 1e-13, "solve");
    }

    /// Entries of the block's rows off their diagonal are left out: the
    /// solve is that of the block lower triangular part.
    #[test]
    fn block_rows_lose_their_couplings() {
        let pattern = [(0, 0), (0, 1), (1, 1), (1, 0)];
        let values = [2.0, 1.0, 4.0, 8.0];
        let mut f = PartialFactor::plan(2, &pattern, &[1]);
        f.factor(&values).unwrap();
        // M = [2 1; 0 4]: x1 = b1 / 4, x0 = (b0 - x1) / 2.
        let mut b = [3.0, 8.0];
        f.solve(&mut b);
        assert!(
            (b[1] - 2.0).abs() < 1e-15 && (b[0] - 0.5).abs() < 1e-15,
            "{b:?}"
        );
    }

    /// Sinks (read by no other row) keep only their diagonal: one solve
    /// gives them from the old values of what they read, and iterating
    /// `x += M^-1 (b - A x)` reaches the exact solution of `A x = b` one
    /// iteration after the rest (here the rest is exact: two iterations).
    #[test]
    fn sinks_lag_one_iteration_and_converge_exactly() {
        // Unknowns 0..5: core {0, 1} (reading each other), block {2} (no
        // couplings), sinks {3, 4} reading the core and the block.
        let pattern = [
            (0, 0),
            (0, 1),
            (1, 0),
            (1, 1),
            (2, 2),
            (3, 0),
            (3, 2),
            (3, 3),
            (4, 1),
            (4, 4),
            (1, 2),
        ];
        let values = [3.0, 1.0, -1.0, 2.0, 5.0, 0.7, -1.3, 1.5, 2.2, -4.0, 0.4];
        let mut f = PartialFactor::plan(5, &pattern, &[2]);
        assert_eq!(f.core, [0, 1]);
        assert_eq!(f.diag_idx, [2, 3, 4]);
        f.factor(&values).unwrap();
        let want = [1.0, -2.0, 0.5, 3.0, -0.25];
        let (b, _) = products(5, &pattern, &values, &want);
        let mut x = vec![0.0; 5];
        for it in 0..2 {
            let (ax, _) = products(5, &pattern, &values, &x);
            let mut r: Vec<f64> = b.iter().zip(&ax).map(|(b, a)| b - a).collect();
            f.solve(&mut r);
            x.iter_mut().zip(&r).for_each(|(x, d)| *x += d);
            if it == 0 {
                // The core and the block are exact after one solve ...
                assert_close(&x[..3], &want[..3], 1e-13, "first iterate");
                // ... the sinks are not (they saw x = 0).
                assert!((x[3] - want[3]).abs() > 1e-3 && (x[4] - want[4]).abs() > 1e-3);
            }
        }
        assert_close(&x, &want, 1e-13, "second iterate");
    }
}
