//! Elimination of two-entry rows before the banded-plus-border
//! factorisation.
//!
//! A row `i` of `A` whose only entries are its diagonal `a_ii` and one
//! `a_ip` in the column of an unknown `p` that stays (the Newton rows of
//! `x' = v` in a second-order system: `x_i - c v_i = b_i`) gives
//! `x_i = (b_i - a_ip x_p) / a_ii`. Substituting it everywhere leaves the
//! *reduced* matrix over the remaining unknowns,
//!
//! `A_red[r][p] = A[r][p] - A[r][i] a_ip / a_ii`,
//!
//! right-hand side `b_red[r] = b[r] - A[r][i] b_i / a_ii`, which for an
//! interleaved spring is tridiagonal in the velocities: a quarter of the
//! banded work of the full system. The reduction is used while every
//! eliminated row is diagonally dominant (`|a_ii| >= |a_ip|`, i.e. `c <= 1`
//! in time units for `x' = v`); otherwise the factorisation falls back to
//! the full matrix. Both paths are [`BorderedFactor`]s planned once.

use super::bordered_factor::{by_row, BorderedFactor};

/// Where a value of `A` goes in the reduced matrix.
#[derive(Clone, Copy, Debug)]
enum Target {
    /// An eliminated row's diagonal (index into `elim`).
    Diag(usize),
    /// An eliminated row's off-diagonal entry.
    Off(usize),
    /// An entry between kept unknowns: slot in the reduced values.
    Kept(usize),
    /// An entry of a kept row in an eliminated column (index into `xcol`);
    /// it also lands, scaled, in the reduced slot of the partner column.
    XCol(usize),
}

/// One eliminated unknown.
#[derive(Clone, Debug)]
struct Elim {
    /// Global index of the eliminated unknown and of its partner, and the
    /// partner's index in the reduced system.
    i: usize,
    p: usize,
    pk: usize,
    a_ii: f64,
    a_ip: f64,
}

/// `A` factorised through the reduced system when it can be.
#[derive(Clone, Debug, Default)]
pub struct ReducedFactor {
    n: usize,
    elim: Vec<Elim>,
    /// Global index of each kept unknown, in reduced order.
    keep: Vec<usize>,
    targets: Vec<Target>,
    /// Entries of kept rows in eliminated columns: (reduced row, elim index,
    /// reduced slot of the partner column) and their values.
    xcol: Vec<(usize, usize, usize)>,
    xval: Vec<f64>,
    /// `xval / a_ii` of the eliminated column (for the right-hand side).
    xw: Vec<f64>,
    /// Reduced row and global eliminated column of each entry of `xcol`.
    x_row: Vec<usize>,
    x_global: Vec<usize>,
    /// Per eliminated unknown: global index, reduced index of the partner,
    /// `1 / a_ii` and `a_ip / a_ii`.
    back: Vec<(usize, usize, f64, f64)>,
    red_vals: Vec<f64>,
    red: BorderedFactor,
    full: BorderedFactor,
    use_full: bool,
    scratch: std::cell::RefCell<Vec<f64>>,
}

impl ReducedFactor {
    /// Plan for an `n x n` matrix with entries at `(row, col)` (the diagonal
    /// must be among them for the rows to be eliminated).
    pub fn plan(n: usize, pattern: &[(usize, usize)]) -> Self {
        let mut row_entries = vec![Vec::new(); n];
        for &(r, c) in pattern {
            row_entries[r].push(c);
        }
        // Candidates: rows with exactly the diagonal and one other column.
        let mut partner = vec![usize::MAX; n];
        for (r, cols) in row_entries.iter_mut().enumerate() {
            cols.sort_unstable();
            cols.dedup();
            if cols.len() == 2 && cols.contains(&r) {
                partner[r] = if cols[0] == r { cols[1] } else { cols[0] };
            }
        }
        // The partner must stay: drop candidates whose partner is one.
        let mut eliminated = vec![false; n];
        for r in 0..n {
            let p = partner[r];
            if p != usize::MAX && !eliminated[p] && partner[p] == usize::MAX {
                eliminated[r] = true;
            }
        }
        let keep: Vec<usize> = (0..n).filter(|&i| !eliminated[i]).collect();
        let mut pos = vec![usize::MAX; n];
        for (k, &g) in keep.iter().enumerate() {
            pos[g] = k;
        }
        let mut elim_of = vec![usize::MAX; n];
        let mut elim = Vec::new();
        for i in (0..n).filter(|&i| eliminated[i]) {
            elim_of[i] = elim.len();
            elim.push(Elim {
                i,
                p: partner[i],
                pk: pos[partner[i]],
                a_ii: 0.0,
                a_ip: 0.0,
            });
        }
        // Reduced pattern: kept-kept entries, and the partner column of
        // every eliminated column entry of a kept row.
        let mut red_pattern: Vec<(usize, usize)> = Vec::new();
        let mut slot_of = std::collections::HashMap::new();
        let mut slot = |r: usize, c: usize, red_pattern: &mut Vec<(usize, usize)>| {
            *slot_of.entry((r, c)).or_insert_with(|| {
                red_pattern.push((r, c));
                red_pattern.len() - 1
            })
        };
        let mut targets = Vec::with_capacity(pattern.len());
        let mut xcol = Vec::new();
        for &(r, c) in pattern {
            let t = if eliminated[r] {
                if c == r {
                    Target::Diag(elim_of[r])
                } else {
                    Target::Off(elim_of[r])
                }
            } else if eliminated[c] {
                let e = elim_of[c];
                let s = slot(pos[r], pos[elim[e].p], &mut red_pattern);
                xcol.push((pos[r], e, s));
                Target::XCol(xcol.len() - 1)
            } else {
                Target::Kept(slot(pos[r], pos[c], &mut red_pattern))
            };
            targets.push(t);
        }
        // Sort the eliminated-column entries by row (memory order in `solve`).
        let mut by_r: Vec<(usize, (usize, usize))> =
            xcol.iter().map(|&(r, e, s)| (r, (e, s))).collect();
        let new_pos = by_row(&mut by_r);
        let xcol: Vec<(usize, usize, usize)> = by_r.iter().map(|&(r, (e, s))| (r, e, s)).collect();
        for t in targets.iter_mut() {
            if let Target::XCol(x) = t {
                *x = new_pos[*x];
            }
        }
        let x_global: Vec<usize> = xcol.iter().map(|&(_, e, _)| elim[e].i).collect();
        let x_row: Vec<usize> = xcol.iter().map(|&(r, _, _)| r).collect();
        let red = BorderedFactor::plan(keep.len(), &red_pattern);
        let full = BorderedFactor::plan(n, pattern);
        Self {
            n,
            red_vals: vec![0.0; red_pattern.len()],
            xval: vec![0.0; xcol.len()],
            xw: vec![0.0; xcol.len()],
            back: Vec::new(),
            elim,
            keep,
            targets,
            xcol,
            x_global,
            x_row,
            red,
            full,
            use_full: false,
            scratch: Default::default(),
        }
    }

    /// Number of eliminated unknowns.
    pub fn eliminated(&self) -> usize {
        self.elim.len()
    }

    /// Split `(k, kl, ku)` of the banded block of the reduced system.
    pub fn split(&self) -> (usize, usize, usize) {
        self.red.split()
    }

    /// Whether the last factorisation went through the full matrix.
    pub fn used_full(&self) -> bool {
        self.use_full
    }

    /// Factorise from `values`, one per entry of the planned pattern.
    pub fn factor(&mut self, values: &[f64]) -> Result<(), String> {
        assert_eq!(values.len(), self.targets.len(), "one value per entry");
        for e in self.elim.iter_mut() {
            e.a_ii = 0.0;
            e.a_ip = 0.0;
        }
        self.red_vals.fill(0.0);
        self.xval.fill(0.0);
        for (t, &v) in self.targets.iter().zip(values) {
            match *t {
                Target::Diag(e) => self.elim[e].a_ii += v,
                Target::Off(e) => self.elim[e].a_ip += v,
                Target::Kept(s) => self.red_vals[s] += v,
                Target::XCol(x) => self.xval[x] += v,
            }
        }
        self.use_full = self
            .elim
            .iter()
            .any(|e| !(e.a_ii.abs() >= e.a_ip.abs() && e.a_ii != 0.0 && e.a_ii.is_finite()));
        if self.use_full {
            return self.full.factor(values);
        }
        self.back.clear();
        self.back.extend(
            self.elim
                .iter()
                .map(|e| (e.i, e.pk, 1.0 / e.a_ii, e.a_ip / e.a_ii)),
        );
        for ((&(_, e, s), &v), w) in self.xcol.iter().zip(&self.xval).zip(self.xw.iter_mut()) {
            let (_, _, inv, ratio) = self.back[e];
            self.red_vals[s] -= v * ratio;
            *w = v * inv;
        }
        self.red.factor(&self.red_vals)
    }

    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        if self.use_full {
            return self.full.solve(b);
        }
        let mut z = self.scratch.borrow_mut();
        z.clear();
        z.extend(self.keep.iter().map(|&g| b[g]));
        for (&r, (&w, &i)) in self.x_row.iter().zip(self.xw.iter().zip(&self.x_global)) {
            z[r] -= w * b[i];
        }
        self.red.solve(&mut z);
        for &(i, pk, inv, ratio) in &self.back {
            b[i] = b[i] * inv - ratio * z[pk];
        }
        for (&g, &v) in self.keep.iter().zip(z.iter()) {
            b[g] = v;
        }
    }

    /// Solve `A^T x = b` in place.
    pub fn solve_transpose(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        if self.use_full {
            return self.full.solve_transpose(b);
        }
        // Kept unknowns first: (A_red)^T y_k = b_k - A_ek^T A_ee^{-1} b_e.
        let mut z: Vec<f64> = self.keep.iter().map(|&g| b[g]).collect();
        for el in &self.elim {
            z[el.pk] -= el.a_ip * b[el.i] / el.a_ii;
        }
        self.red.solve_transpose(&mut z);
        // Then y_e = (b_e - A_ke^T y_k) / a_ii.
        for (&(r, e, _), &v) in self.xcol.iter().zip(&self.xval) {
            b[self.elim[e].i] -= v * z[r];
        }
        for el in &self.elim {
            b[el.i] /= el.a_ii;
        }
        for (&g, &v) in self.keep.iter().zip(&z) {
            b[g] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{assert_close, products};

    /// `I - c J` for a chain `x_i' = v_i`, `v_i' = x_{i-1} - 2 x_i + x_{i+1}
    /// - v_i + b` (interleaved), a border unknown `b' = -b + x_n + v_1` and
    /// a sink `q' = v_1^2`-like row, as (pattern, values).
    fn newton_matrix(nodes: usize, c: f64) -> (usize, Vec<(usize, usize)>, Vec<f64>) {
        let n = 2 * nodes + 2;
        let (b, q) = (2 * nodes, 2 * nodes + 1);
        let mut jac: Vec<((usize, usize), f64)> = Vec::new();
        for i in 0..nodes {
            let (x, v) = (2 * i, 2 * i + 1);
            jac.push(((x, v), 1.0));
            jac.push(((v, x), -2.0e4 * (1.0 + 0.1 * i as f64)));
            if i > 0 {
                jac.push(((v, x - 2), 1.0e4));
            }
            if i + 1 < nodes {
                jac.push(((v, x + 2), 1.0e4));
            }
            jac.push(((v, v), -3.0));
            jac.push(((v, b), 0.5));
            jac.push(((q, v), 0.25 + i as f64));
        }
        jac.extend([((b, b), -7.0), ((b, 2 * nodes - 2), 2.0), ((b, 1), 1.5)]);
        let mut pattern: Vec<(usize, usize)> = jac.iter().map(|e| e.0).collect();
        let mut values: Vec<f64> = jac.iter().map(|e| -c * e.1).collect();
        pattern.extend((0..n).map(|i| (i, i)));
        values.extend(std::iter::repeat_n(1.0, n));
        (n, pattern, values)
    }

    #[test]
    fn reduced_and_full_paths_solve_and_transpose_against_products() {
        for (c, full) in [(1e-4, false), (0.5, false), (3.0, true)] {
            let (n, pat, val) = newton_matrix(12, c);
            let mut f = ReducedFactor::plan(n, &pat);
            assert_eq!(f.eliminated(), 12, "every position row");
            f.factor(&val).unwrap();
            assert_eq!(f.used_full(), full, "c = {c}");
            let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).sin() + 0.2).collect();
            let (mut ax, mut atx) = products(n, &pat, &val, &x);
            f.solve(&mut ax);
            f.solve_transpose(&mut atx);
            assert_close(&ax, &x, 1e-9, &format!("c = {c}, solve"));
            assert_close(&atx, &x, 1e-9, &format!("c = {c}, transpose"));
        }
    }
}
