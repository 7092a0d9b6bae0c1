//! An approximate Newton matrix that leaves out the couplings of a
//! non-stiff block ([`NonStiffBlock`]).
//!
//! With the state split into the block `c` and the rest `r`,
//! `A = I - c J = [A_cc A_cr; A_rc A_rr]` is replaced by the block lower
//! triangular `M = [D_cc 0; A_rc A_rr]`, `D_cc` the diagonal of `A_cc`: the
//! block is solved by its diagonal, the rest exactly given it. Modified Newton
//! with `M` converges to the same corrector as with `A` (its iteration matrix
//! `M^-1 (M - A)` holds only the block's off-diagonal couplings, scaled by
//! `c`), at a rate of about `c omega_max` when the block is an undamped chain
//! of highest frequency `omega_max`; the solve costs one substitution per block
//! unknown plus a dense solve of the small rest.

use crate::banded::DenseLu;
use crate::bordered_factor::{dot_at, row_pointers};

/// State components whose couplings are not stiff at the steps an
/// integrator takes: apart from each component's own diagonal entry, the
/// Jacobian rows of the block have spectral radius at most `omega_max` (the
/// interior of a mass-spring chain, `omega_max` its highest natural angular
/// frequency; friction acting on each node's own velocity is diagonal and
/// allowed to be stiff). The bound is trusted: [`crate::ndf`] takes it as a
/// floor of Newton's contraction rate, and a bound far too low would let its
/// convergence test accept unconverged correctors.
#[derive(Clone, Debug, PartialEq)]
pub struct NonStiffBlock {
    /// Indices of the block's components.
    pub components: Vec<usize>,
    /// Bound on the spectral radius of the block's Jacobian, 1/s.
    pub omega_max: f64,
}

/// Where a value of `A` goes.
#[derive(Clone, Copy, Debug)]
enum Dest {
    /// Onto the diagonal of the block (position in `diag`).
    Diag(usize),
    /// Into the dense core of the rest (row-major position).
    Core(usize),
    /// Into a core row, in a block column (position in `lower`).
    Lower(usize),
    /// Into a sink row, off its diagonal (position in `sink_row`).
    SinkRow(usize),
    /// Onto a sink's diagonal (position in `sink_diag`).
    SinkDiag(usize),
    /// Left out.
    Drop,
}

/// `M` planned once from the pattern of `A`. The rest splits into its
/// *core*, read by other rows of the rest (factorised densely), and its
/// *sinks*, read by none (ledger quadratures), solved by one substitution
/// each after everything else.
#[derive(Clone, Debug)]
pub(crate) struct PartialFactor {
    block: Vec<usize>,
    /// The block as a range when its components are consecutive.
    block_range: Option<std::ops::Range<usize>>,
    core: Vec<usize>,
    sinks: Vec<usize>,
    dest: Vec<Dest>,
    dense: Vec<f64>,
    lu: Option<DenseLu>,
    /// Core-row entries in block columns: (core position, global column).
    lower: Vec<(usize, usize)>,
    lower_vals: Vec<f64>,
    /// Sink-row entries (sorted by sink): columns, values, row pointers.
    sink_col: Vec<usize>,
    sink_vals: Vec<f64>,
    sink_ptr: Vec<usize>,
    sink_diag: Vec<f64>,
    diag: Vec<f64>,
    scratch: std::cell::RefCell<Vec<f64>>,
}

impl PartialFactor {
    /// Plan for an `n x n` matrix with entries at `pattern` (which must hold
    /// the diagonal) and the block `components`.
    pub fn plan(n: usize, pattern: &[(usize, usize)], components: &[usize]) -> Self {
        let mut in_block = vec![None; n];
        for (k, &i) in components.iter().enumerate() {
            in_block[i] = Some(k);
        }
        // A column of the rest read off the diagonal by a row of the rest.
        let mut read = vec![false; n];
        for &(r, c) in pattern {
            if r != c && in_block[r].is_none() && in_block[c].is_none() {
                read[c] = true;
            }
        }
        let is_rest = |i: usize| in_block[i].is_none();
        let core: Vec<usize> = (0..n).filter(|&i| is_rest(i) && read[i]).collect();
        let sinks: Vec<usize> = (0..n).filter(|&i| is_rest(i) && !read[i]).collect();
        let (mut cpos, mut spos) = (vec![usize::MAX; n], vec![usize::MAX; n]);
        for (k, &i) in core.iter().enumerate() {
            cpos[i] = k;
        }
        for (k, &i) in sinks.iter().enumerate() {
            spos[i] = k;
        }
        let nc = core.len();
        let mut lower = Vec::new();
        let mut sink_entries: Vec<(usize, usize, usize)> = Vec::new(); // (sink, col, entry)
        let mut dest: Vec<Dest> = pattern
            .iter()
            .enumerate()
            .map(|(e, &(r, c))| {
                if let Some(k) = in_block[r] {
                    return if r == c { Dest::Diag(k) } else { Dest::Drop };
                }
                if spos[r] != usize::MAX {
                    if r == c {
                        return Dest::SinkDiag(spos[r]);
                    }
                    sink_entries.push((spos[r], c, e));
                    return Dest::Drop; // placed below, once sorted
                }
                if in_block[c].is_some() {
                    lower.push((cpos[r], c));
                    Dest::Lower(lower.len() - 1)
                } else {
                    Dest::Core(cpos[r] * nc + cpos[c])
                }
            })
            .collect();
        sink_entries.sort_by_key(|&(sp, _, _)| sp);
        for (p, &(_, _, e)) in sink_entries.iter().enumerate() {
            dest[e] = Dest::SinkRow(p);
        }
        let by_sink: Vec<(usize, usize)> = sink_entries.iter().map(|&(sp, c, _)| (sp, c)).collect();
        let (sink_ptr, sink_col) = row_pointers(&by_sink, sinks.len());
        Self {
            block_range: match components {
                [first, .., last] if components.windows(2).all(|w| w[1] == w[0] + 1) => {
                    Some(*first..*last + 1)
                }
                _ => None,
            },
            block: components.to_vec(),
            dense: vec![0.0; nc * nc],
            lu: None,
            lower_vals: vec![0.0; lower.len()],
            lower,
            sink_col,
            sink_vals: vec![0.0; sink_entries.len()],
            sink_ptr,
            sink_diag: vec![0.0; sinks.len()],
            diag: vec![0.0; components.len()],
            scratch: std::cell::RefCell::new(vec![0.0; nc]),
            core,
            sinks,
            dest,
        }
    }

    /// Factorise from `values`, one per entry of the planned pattern
    /// (repeated entries add up).
    pub fn factor(&mut self, values: &[f64]) -> Result<(), String> {
        assert_eq!(values.len(), self.dest.len(), "one value per entry");
        self.diag.fill(0.0);
        self.dense.fill(0.0);
        self.lower_vals.fill(0.0);
        self.sink_vals.fill(0.0);
        self.sink_diag.fill(0.0);
        self.lu = None;
        for (d, &v) in self.dest.iter().zip(values) {
            match *d {
                Dest::Diag(p) => self.diag[p] += v,
                Dest::Core(p) => self.dense[p] += v,
                Dest::Lower(p) => self.lower_vals[p] += v,
                Dest::SinkRow(p) => self.sink_vals[p] += v,
                Dest::SinkDiag(p) => self.sink_diag[p] += v,
                Dest::Drop => {}
            }
        }
        let bad = |d: &f64| *d == 0.0 || !d.is_finite();
        if let Some(k) = self.diag.iter().position(bad) {
            return Err(format!("zero pivot at unknown {}", self.block[k]));
        }
        if let Some(k) = self.sink_diag.iter().position(bad) {
            return Err(format!("zero pivot at unknown {}", self.sinks[k]));
        }
        for d in self.diag.iter_mut().chain(self.sink_diag.iter_mut()) {
            *d = 1.0 / *d;
        }
        let lu = DenseLu::factor(self.core.len(), self.dense.clone())
            .map_err(|j| format!("zero pivot at unknown {}", self.core[j]))?;
        self.lu = Some(lu);
        Ok(())
    }

    /// Solve `M x = b` in place (after a successful [`PartialFactor::factor`]).
    pub fn solve(&self, b: &mut [f64]) {
        match self.block_range.clone() {
            Some(r) => b[r]
                .iter_mut()
                .zip(&self.diag)
                .for_each(|(x, &inv)| *x *= inv),
            None => {
                for (&i, &inv) in self.block.iter().zip(&self.diag) {
                    b[i] *= inv;
                }
            }
        }
        let mut z = self.scratch.borrow_mut();
        for (z, &g) in z.iter_mut().zip(&self.core) {
            *z = b[g];
        }
        for (&(r, c), &v) in self.lower.iter().zip(&self.lower_vals) {
            z[r] -= v * b[c];
        }
        if let Some(lu) = &self.lu {
            lu.solve(&mut z);
        }
        for (&g, &v) in self.core.iter().zip(z.iter()) {
            b[g] = v;
        }
        for (k, &g) in self.sinks.iter().enumerate() {
            let (lo, hi) = (self.sink_ptr[k], self.sink_ptr[k + 1]);
            let s = dot_at(&self.sink_vals[lo..hi], &self.sink_col[lo..hi], b);
            b[g] = (b[g] - s) * self.sink_diag[k];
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
}
