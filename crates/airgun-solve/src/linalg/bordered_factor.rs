//! LU factors of a banded matrix with a small dense border, planned once
//! from a sparsity pattern and refactorised from values in pattern order.
//!
//! The state vector is split as `[s, b, q]`: `s` the leading `k` unknowns,
//! whose block `S` has bandwidths `kl`, `ku`; `b` the *core border*; `q` the
//! *sinks*, border unknowns whose column holds nothing but the diagonal (no
//! other equation depends on them, like the quadratures of an energy ledger).
//! With `A = [S C 0; R D 0; Rs Rb Dq]` (`Dq` diagonal):
//!
//! * `S` is factorised by banded LU with partial pivoting ([`BandLu`]);
//! * `C` is stored in low-rank form `C = P0 Q`, with `P0` either the unit
//!   vectors of the rows of `C` that hold entries or the columns of `C`,
//!   whichever are fewer, so `S^{-1} C = P Q` costs one banded solve per rank;
//! * the Schur complement `D - R P Q` is factorised by dense LU;
//! * the sinks follow by one substitution each.
//!
//! Per solve the work is one banded solve, the border terms and one dense
//! solve of the core border's size.

use super::banded::{BandLu, DenseLu};

/// Largest distance from the diagonal of an entry of the banded block.
pub const MAX_BAND: usize = 8;

/// Where a pattern entry goes.
#[derive(Clone, Copy, Debug)]
enum Slot {
    Band(usize, usize),
    R(usize),
    C(usize),
    D(usize),
    SinkRow(usize),
    SinkDiag(usize),
}

/// The banded-plus-border factorisation (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct BorderedFactor {
    n: usize,
    k: usize,
    kl: usize,
    ku: usize,
    /// Global indices of the core border unknowns.
    core: Vec<usize>,
    /// Global indices of the sinks.
    sinks: Vec<usize>,
    slots: Vec<Slot>,
    band: BandLu,
    /// `R`: (core row, column < k) and values.
    r_idx: Vec<(usize, usize)>,
    r_val: Vec<f64>,
    /// `C`: (row < k, core column) and values.
    c_idx: Vec<(usize, usize)>,
    c_val: Vec<f64>,
    /// Rows of `C` holding entries when the low-rank form is by rows, else empty.
    c_rows: Vec<usize>,
    /// Rank of the low-rank form.
    rank: usize,
    /// `P = S^{-1} P0`, `rank` columns of length `k`.
    p: Vec<f64>,
    /// `Q`, `rank x ncore`, row-major.
    q: Vec<f64>,
    /// Sink rows: (sink position, global column) and values.
    s_idx: Vec<(usize, usize)>,
    s_val: Vec<f64>,
    s_diag: Vec<f64>,
    /// Reciprocals of `s_diag`.
    s_inv: Vec<f64>,
    /// Row pointers of the (row-sorted) `R` and sink entries: row `r` owns
    /// `ptr[r]..ptr[r + 1]`; and their columns alone.
    r_ptr: Vec<usize>,
    r_col: Vec<usize>,
    s_ptr: Vec<usize>,
    s_col: Vec<usize>,
    d: Vec<f64>,
    schur: DenseLu,
}

impl BorderedFactor {
    /// Plan the split for an `n x n` matrix with entries at `(row, col)`
    /// (repeats allowed; the diagonal is added to the pattern if missing).
    pub fn plan(n: usize, pattern: &[(usize, usize)]) -> Self {
        let mut with_diag: Vec<(usize, usize)> = pattern.to_vec();
        with_diag.extend((0..n).map(|i| (i, i)));
        let (k, kl, ku) = (1..=MAX_BAND)
            .map(|w| split_for(n, &with_diag, w))
            .min_by_key(|&(k, kl, ku)| solve_cost(n, k, kl, ku, &with_diag))
            .expect("at least one candidate");
        // Sinks: border columns with no off-diagonal entry.
        let mut has_off = vec![false; n];
        for &(r, c) in pattern {
            if r != c {
                has_off[c] = true;
            }
        }
        let sinks: Vec<usize> = (k..n).filter(|&j| !has_off[j]).collect();
        let core: Vec<usize> = (k..n).filter(|&j| has_off[j]).collect();
        let mut pos = vec![usize::MAX; n];
        for (i, &j) in core.iter().enumerate() {
            pos[j] = i;
        }
        let mut spos = vec![usize::MAX; n];
        for (i, &j) in sinks.iter().enumerate() {
            spos[j] = i;
        }
        let nc = core.len();
        let mut f = Self {
            n,
            k,
            kl,
            ku,
            band: BandLu::new(k, kl, ku),
            s_diag: vec![0.0; sinks.len()],
            d: vec![0.0; nc * nc],
            ..Self::default()
        };
        for &(r, c) in pattern {
            let slot = match (r < k, c < k) {
                _ if spos[r] != usize::MAX && r == c => Slot::SinkDiag(spos[r]),
                _ if spos[r] != usize::MAX => {
                    f.s_idx.push((spos[r], c));
                    Slot::SinkRow(f.s_idx.len() - 1)
                }
                (true, true) => Slot::Band(r, c),
                (false, true) => {
                    f.r_idx.push((pos[r], c));
                    Slot::R(f.r_idx.len() - 1)
                }
                (true, false) => {
                    f.c_idx.push((r, pos[c]));
                    Slot::C(f.c_idx.len() - 1)
                }
                (false, false) => Slot::D(pos[r] * nc + pos[c]),
            };
            f.slots.push(slot);
        }
        // Sort the R and sink-row entries by row, so that the solves sum each
        // row in a register instead of chaining updates through memory.
        let (r_perm, s_perm) = (by_row(&mut f.r_idx), by_row(&mut f.s_idx));
        for slot in f.slots.iter_mut() {
            match slot {
                Slot::R(p) => *p = r_perm[*p],
                Slot::SinkRow(p) => *p = s_perm[*p],
                _ => {}
            }
        }
        (f.r_ptr, f.r_col) = row_pointers(&f.r_idx, nc);
        (f.s_ptr, f.s_col) = row_pointers(&f.s_idx, f.s_diag.len());
        f.s_inv = vec![0.0; f.s_diag.len()];
        f.r_val = vec![0.0; f.r_idx.len()];
        f.c_val = vec![0.0; f.c_idx.len()];
        f.s_val = vec![0.0; f.s_idx.len()];
        let mut rows: Vec<usize> = f.c_idx.iter().map(|&(r, _)| r).collect();
        rows.sort_unstable();
        rows.dedup();
        let mut cols: Vec<usize> = f.c_idx.iter().map(|&(_, c)| c).collect();
        cols.sort_unstable();
        cols.dedup();
        if rows.len() <= cols.len() {
            f.rank = rows.len();
            f.c_rows = rows;
        } else {
            // By columns: P0 = C restricted to all core columns (rank ncore).
            f.rank = nc;
        }
        f.p = vec![0.0; f.rank * k];
        f.q = vec![0.0; f.rank * nc];
        f.sinks = sinks;
        f.core = core;
        f
    }

    /// Size of the banded block and its bandwidths `(k, kl, ku)`.
    pub fn split(&self) -> (usize, usize, usize) {
        (self.k, self.kl, self.ku)
    }

    /// Sizes of the core border and of the sinks.
    pub fn border_sizes(&self) -> (usize, usize) {
        (self.core.len(), self.sinks.len())
    }

    /// Factorise from `values`, one per entry of the planned pattern, in its
    /// order (repeated entries add up). Diagonal entries absent from the
    /// pattern are zero. Fails with a description on a zero pivot.
    pub fn factor(&mut self, values: &[f64]) -> Result<(), String> {
        assert_eq!(values.len(), self.slots.len(), "one value per entry");
        let k = self.k;
        let nc = self.core.len();
        self.band.clear();
        self.r_val.fill(0.0);
        self.c_val.fill(0.0);
        self.s_val.fill(0.0);
        self.s_diag.fill(0.0);
        self.d.fill(0.0);
        for (slot, &v) in self.slots.iter().zip(values) {
            match *slot {
                Slot::Band(i, j) => self.band.add(i, j, v),
                Slot::R(p) => self.r_val[p] += v,
                Slot::C(p) => self.c_val[p] += v,
                Slot::D(p) => self.d[p] += v,
                Slot::SinkRow(p) => self.s_val[p] += v,
                Slot::SinkDiag(p) => self.s_diag[p] += v,
            }
        }
        if let Some(i) = self.s_diag.iter().position(|&d| d == 0.0 || !d.is_finite()) {
            return Err(format!("zero pivot at unknown {}", self.sinks[i]));
        }
        for (inv, &d) in self.s_inv.iter_mut().zip(&self.s_diag) {
            *inv = 1.0 / d;
        }
        if k > 0 {
            self.band
                .factor()
                .map_err(|j| format!("zero pivot in the banded block at {j}"))?;
        }
        // P0 and Q.
        self.p.fill(0.0);
        self.q.fill(0.0);
        if self.c_rows.len() == self.rank && !self.c_rows.is_empty() {
            for (t, &row) in self.c_rows.iter().enumerate() {
                self.p[t * k + row] = 1.0;
            }
            for (&(row, col), &v) in self.c_idx.iter().zip(&self.c_val) {
                let t = self.c_rows.binary_search(&row).expect("planned row");
                self.q[t * nc + col] += v;
            }
        } else if self.rank > 0 {
            for (&(row, col), &v) in self.c_idx.iter().zip(&self.c_val) {
                self.p[col * k + row] += v;
            }
            for t in 0..nc {
                self.q[t * nc + t] = 1.0;
            }
        }
        for t in 0..self.rank {
            self.band.solve(&mut self.p[t * k..(t + 1) * k]);
        }
        // D -= (R P) Q.
        let mut rp = vec![0.0; nc * self.rank];
        for (&(rb, col), &v) in self.r_idx.iter().zip(&self.r_val) {
            for t in 0..self.rank {
                rp[rb * self.rank + t] += v * self.p[t * k + col];
            }
        }
        for i in 0..nc {
            for t in 0..self.rank {
                let a = rp[i * self.rank + t];
                if a != 0.0 {
                    for j in 0..nc {
                        self.d[i * nc + j] -= a * self.q[t * nc + j];
                    }
                }
            }
        }
        // The Schur block is factorised in a copy so that `d` keeps its size
        // for the next factorisation whether or not this one succeeds.
        self.schur = DenseLu::factor(nc, self.d.clone())
            .map_err(|j| format!("singular Schur complement at {j}"))?;
        Ok(())
    }

    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        let k = self.k;
        let nc = self.core.len();
        let (bs, rest) = b.split_at_mut(k);
        if k > 0 {
            self.band.solve(bs);
        }
        if nc > 0 {
            let mut bb = [0.0; 32];
            let mut heap;
            let bb: &mut [f64] = if nc <= 32 {
                &mut bb[..nc]
            } else {
                heap = vec![0.0; nc];
                &mut heap
            };
            for (i, &g) in self.core.iter().enumerate() {
                bb[i] = rest[g - k];
            }
            for (rb, x) in bb.iter_mut().enumerate() {
                let (lo, hi) = (self.r_ptr[rb], self.r_ptr[rb + 1]);
                *x -= dot_at(&self.r_val[lo..hi], &self.r_col[lo..hi], bs);
            }
            self.schur.solve(bb);
            for t in 0..self.rank {
                let z: f64 = self.q[t * nc..(t + 1) * nc]
                    .iter()
                    .zip(bb.iter())
                    .map(|(a, x)| a * x)
                    .sum();
                if z != 0.0 {
                    for (x, p) in bs.iter_mut().zip(&self.p[t * k..(t + 1) * k]) {
                        *x -= p * z;
                    }
                }
            }
            for (i, &g) in self.core.iter().enumerate() {
                rest[g - k] = bb[i];
            }
        }
        // Sinks: their rows read no sink, so each is one substitution.
        for (i, &g) in self.sinks.iter().enumerate() {
            let (lo, hi) = (self.s_ptr[i], self.s_ptr[i + 1]);
            let s = dot_at(&self.s_val[lo..hi], &self.s_col[lo..hi], b);
            b[g] = (b[g] - s) * self.s_inv[i];
        }
    }

    /// Solve `A^T x = b` in place.
    pub fn solve_transpose(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        let k = self.k;
        let nc = self.core.len();
        // A^T = [M^T Rsink^T; 0 Dq]: sinks first, then M^T.
        for (i, &g) in self.sinks.iter().enumerate() {
            b[g] /= self.s_diag[i];
        }
        for (&(sp, col), &v) in self.s_idx.iter().zip(&self.s_val) {
            b[col] -= v * b[self.sinks[sp]];
        }
        let mut bb: Vec<f64> = self.core.iter().map(|&g| b[g]).collect();
        let (bs, rest) = b.split_at_mut(k);
        let mut z = bs.to_vec();
        if k > 0 {
            self.band.solve_transpose(&mut z);
        }
        for (&(row, col), &v) in self.c_idx.iter().zip(&self.c_val) {
            bb[col] -= v * z[row];
        }
        if nc > 0 {
            self.schur.solve_transpose(&mut bb);
        }
        for (&(rb, col), &v) in self.r_idx.iter().zip(&self.r_val) {
            bs[col] -= v * bb[rb];
        }
        if k > 0 {
            self.band.solve_transpose(bs);
        }
        for (i, &g) in self.core.iter().enumerate() {
            rest[g - k] = bb[i];
        }
    }
}

/// Sort entries whose first field is a row by row (stable); returns the new
/// position of each old one.
pub(crate) fn by_row<T: Copy>(idx: &mut Vec<(usize, T)>) -> Vec<usize> {
    let mut order: Vec<usize> = (0..idx.len()).collect();
    order.sort_by_key(|&p| idx[p].0);
    let mut new_pos = vec![0; idx.len()];
    for (new, &old) in order.iter().enumerate() {
        new_pos[old] = new;
    }
    *idx = order.iter().map(|&p| idx[p]).collect();
    new_pos
}

/// Row pointers (`rows + 1` of them) and columns of entries sorted by row.
pub(crate) fn row_pointers(idx: &[(usize, usize)], rows: usize) -> (Vec<usize>, Vec<usize>) {
    let mut ptr = vec![0; rows + 1];
    for &(r, _) in idx {
        ptr[r + 1] += 1;
    }
    for r in 0..rows {
        ptr[r + 1] += ptr[r];
    }
    (ptr, idx.iter().map(|&(_, c)| c).collect())
}

/// `sum_j val_j x[col_j]`.
#[inline]
pub(crate) fn dot_at(val: &[f64], col: &[usize], x: &[f64]) -> f64 {
    val.iter().zip(col).map(|(v, &c)| v * x[c]).sum()
}

/// The split `(k, kl, ku)` for one bandwidth limit `w`: the longest leading
/// block whose entries all lie within `w` of the diagonal.
fn split_for(n: usize, entries: &[(usize, usize)], w: usize) -> (usize, usize, usize) {
    let mut k = n;
    for &(r, c) in entries {
        if r.abs_diff(c) > w {
            k = k.min(r.max(c));
        }
    }
    let (mut kl, mut ku) = (0, 0);
    for &(r, c) in entries {
        if r < k && c < k {
            if r > c {
                kl = kl.max(r - c);
            } else {
                ku = ku.max(c - r);
            }
        }
    }
    (k, kl, ku)
}

/// Work of one solve with a split (multiply-adds), used to choose it.
fn solve_cost(n: usize, k: usize, kl: usize, ku: usize, entries: &[(usize, usize)]) -> usize {
    let nb = n - k;
    let border = entries.iter().filter(|&&(r, c)| r >= k || c >= k).count();
    k * (2 * kl + ku + 1) + nb * nb + border + nb.min(k) * k
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{assert_close, products, rng};

    /// A tridiagonal-by-pairs leading block of `k`, a core border of 3 and
    /// 2 sinks; `c_rows` rows of the leading block couple to the border.
    fn system(k: usize, c_rows: &[usize], seed: u64) -> (usize, Vec<(usize, usize)>, Vec<f64>) {
        let n = k + 5;
        let mut s = seed;
        let mut pat = Vec::new();
        for i in 0..k {
            for j in i.saturating_sub(3)..=(i + 1).min(k - 1) {
                pat.push((i, j));
            }
        }
        for &r in c_rows {
            for c in k..k + 3 {
                pat.push((r, c));
            }
        }
        for r in k..k + 3 {
            pat.extend([(r, 0), (r, k - 1), (r, k - 2)]);
            pat.extend((k..k + 3).map(|c| (r, c)));
        }
        for r in k + 3..n {
            pat.push((r, r));
            pat.extend((0..k).step_by(5).map(|c| (r, c)));
            pat.push((r, k));
        }
        // A repeated entry adds up.
        pat.push((0, 0));
        let val: Vec<f64> = pat
            .iter()
            .map(|&(r, c)| rng(&mut s) + if r == c { 3.0 } else { 0.0 })
            .collect();
        (n, pat, val)
    }

    #[test]
    fn solves_and_transposed_solves_match_products_in_both_low_rank_forms() {
        // One coupled row (rank 1 by rows) and five (rank 3 by columns).
        for (rows, rank) in [(vec![39usize], 1usize), (vec![30, 33, 36, 38, 39], 3)] {
            let (n, pat, val) = system(40, &rows, 0x2545_f491);
            let mut f = BorderedFactor::plan(n, &pat);
            assert_eq!(f.split(), (40, 3, 1));
            assert_eq!(f.border_sizes(), (3, 2));
            assert_eq!(f.rank, rank);
            f.factor(&val).unwrap();
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.7).cos()).collect();
            let (mut ax, mut atx) = products(n, &pat, &val, &x);
            f.solve(&mut ax);
            f.solve_transpose(&mut atx);
            assert_close(&ax, &x, 1e-10, "solve");
            assert_close(&atx, &x, 1e-10, "transpose");
        }
    }

    #[test]
    fn a_failed_factorisation_leaves_the_solver_reusable() {
        let (n, pat, val) = system(40, &[39], 11);
        let mut f = BorderedFactor::plan(n, &pat);
        // A singular Schur complement: zero the rows of the core border.
        let zero: Vec<f64> = pat
            .iter()
            .zip(&val)
            .map(|(&(r, _), &v)| if (40..43).contains(&r) { 0.0 } else { v })
            .collect();
        let e = f.factor(&zero).unwrap_err();
        assert!(e.contains("Schur"), "{e}");
        f.factor(&val).unwrap();
        let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
        let (mut ax, _) = products(n, &pat, &val, &x);
        f.solve(&mut ax);
        assert!(ax.iter().zip(&x).all(|(a, b)| (a - b).abs() < 1e-10));
    }

    #[test]
    fn a_zero_sink_pivot_is_reported_with_its_unknown() {
        let (n, pat, mut val) = system(40, &[39], 7);
        let mut f = BorderedFactor::plan(n, &pat);
        for (p, &(r, c)) in pat.iter().enumerate() {
            if r == c && r == n - 1 {
                val[p] = 0.0;
            }
        }
        let e = f.factor(&val).unwrap_err();
        assert!(e.contains(&format!("unknown {}", n - 1)), "{e}");
    }
}
