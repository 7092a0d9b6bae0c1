//! Banded LU factorisation with partial pivoting (the algorithm of LAPACK's
//! `gbtrf`/`gbtrs`), in column-band storage.

#![allow(clippy::needless_range_loop)] // index arithmetic mirrors the band layout

/// LU factors of a `k x k` band matrix with `kl` sub- and `ku` super-diagonals.
#[derive(Clone, Debug, Default)]
pub struct BandLu {
    k: usize,
    kl: usize,
    /// Upper bandwidth of U after pivoting: ku + kl.
    ku2: usize,
    /// Leading dimension: kl + ku2 + 1 values per column.
    ld: usize,
    ab: Vec<f64>,
    piv: Vec<usize>,
    /// Reciprocals of the pivots.
    inv: Vec<f64>,
}

impl BandLu {
    /// A zero band matrix of size `k` with the given bandwidths.
    pub fn new(k: usize, kl: usize, ku: usize) -> Self {
        let ku2 = ku + kl;
        let ld = kl + ku2 + 1;
        Self {
            k,
            kl,
            ku2,
            ld,
            // Four zero columns of padding for the fixed-bandwidth kernels.
            ab: vec![0.0; ld * (k + 4)],
            piv: vec![0; k],
            inv: vec![0.0; k],
        }
    }

    #[inline(always)]
    fn idx(&self, i: usize, j: usize) -> usize {
        (i + self.ku2 - j) + j * self.ld
    }

    /// Zero all entries.
    pub fn clear(&mut self) {
        self.ab.fill(0.0);
    }

    /// Add `v` at `(i, j)`; the entry must lie within the band.
    #[inline(always)]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j <= i + self.ku2 - self.kl && i <= j + self.kl);
        let p = self.idx(i, j);
        self.ab[p] += v;
    }

    /// Factorise in place. Returns the column of a zero pivot on failure.
    pub fn factor(&mut self) -> Result<(), usize> {
        let (k, kl, ku2, ld) = (self.k, self.kl, self.ku2, self.ld);
        for j in 0..k {
            let nsub = kl.min(k - 1 - j);
            let col = j * ld + ku2; // offset of the diagonal of column j
            let mut p = 0;
            let mut best = self.ab[col].abs();
            for (q, v) in self.ab[col + 1..=col + nsub].iter().enumerate() {
                if v.abs() > best {
                    best = v.abs();
                    p = q + 1;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return Err(j);
            }
            self.piv[j] = j + p;
            let ncols = ku2.min(k - 1 - j);
            if p != 0 {
                // Swap rows j and j + p in columns j..=j + ncols.
                for c in 0..=ncols {
                    let base = (j + c) * ld + ku2 - c;
                    self.ab.swap(base, base + p);
                }
            }
            let d = 1.0 / self.ab[col];
            self.inv[j] = d;
            for v in self.ab[col + 1..=col + nsub].iter_mut() {
                *v *= d;
            }
            for c in 1..=ncols {
                // Column j + c: rows j..=j + nsub start at offset ku2 - c.
                let base = (j + c) * ld + ku2 - c;
                let u = self.ab[base];
                if u != 0.0 {
                    let (left, right) = self.ab.split_at_mut(base + 1);
                    let l = &left[col + 1..=col + nsub];
                    for (x, &li) in right[..nsub].iter_mut().zip(l) {
                        *x -= li * u;
                    }
                }
            }
        }
        Ok(())
    }

    /// Solve `A x = b` in place with the factors.
    ///
    /// The bandwidths of an interleaved spring block (3 below, 1 above, so 4
    /// above after pivoting) have their own kernel, which keeps the
    /// elimination window in registers and does the row interchanges without
    /// branches; others take the general loop.
    pub fn solve(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.k);
        match (self.kl, self.ku2) {
            (3, 4) if self.k > 4 => self.solve_3_4(b),
            (1, 2) if self.k > 2 => self.solve_1_2(b),
            _ => self.solve_any(b),
        }
    }

    /// [`BandLu::solve`] for `kl = 3`, `ku2 = 4` (`ld = 8`), `k > 4`. The
    /// forward pass carries the 4 active entries in locals (the interchange
    /// is a select, not a branch); the back substitution runs by rows with
    /// the last 4 solution values in locals, reading `U` from the zero
    /// padding past the last column instead of testing the bounds.
    fn solve_3_4(&self, b: &mut [f64]) {
        let k = self.k;
        const LD: usize = 8;
        let ab = &self.ab[..(k + 4) * LD];
        let b = &mut b[..k];
        let (mut w0, mut w1, mut w2, mut w3) = (b[0], b[1], b[2], b[3]);
        for j in 0..k {
            let p = self.piv[j] - j;
            let t0 = w0;
            w0 = match p {
                1 => w1,
                2 => w2,
                3 => w3,
                _ => w0,
            };
            w1 = if p == 1 { t0 } else { w1 };
            w2 = if p == 2 { t0 } else { w2 };
            w3 = if p == 3 { t0 } else { w3 };
            let l = &ab[j * LD + 5..j * LD + 8];
            b[j] = w0;
            let next = if j + 4 < k { b[j + 4] } else { 0.0 };
            w1 -= l[0] * w0;
            w2 -= l[1] * w0;
            w3 -= l[2] * w0;
            (w0, w1, w2, w3) = (w1, w2, w3, next);
        }
        let (mut x1, mut x2, mut x3, mut x4) = (0.0, 0.0, 0.0, 0.0);
        for j in (0..k).rev() {
            let u = &ab[(j + 1) * LD..(j + 5) * LD];
            let s = u[3 * LD] * x4 + u[2 * LD + 1] * x3 + u[LD + 2] * x2;
            let xj = (b[j] - s - u[3] * x1) * self.inv[j];
            b[j] = xj;
            (x1, x2, x3, x4) = (xj, x1, x2, x3);
        }
    }

    /// [`BandLu::solve`] for `kl = 1`, `ku2 = 2` (`ld = 4`, tridiagonal with
    /// pivoting), `k > 2`, in the manner of [`BandLu::solve_3_4`].
    fn solve_1_2(&self, b: &mut [f64]) {
        let k = self.k;
        const LD: usize = 4;
        let ab = &self.ab[..(k + 2) * LD];
        let b = &mut b[..k];
        let (mut w0, mut w1) = (b[0], b[1]);
        for j in 0..k {
            let swap = self.piv[j] != j;
            let t0 = w0;
            w0 = if swap { w1 } else { w0 };
            w1 = if swap { t0 } else { w1 };
            b[j] = w0;
            let next = if j + 2 < k { b[j + 2] } else { 0.0 };
            w1 -= ab[j * LD + 3] * w0;
            (w0, w1) = (w1, next);
        }
        let (mut x1, mut x2) = (0.0, 0.0);
        for j in (0..k).rev() {
            let u = &ab[(j + 1) * LD..(j + 3) * LD];
            let xj = (b[j] - u[LD] * x2 - u[1] * x1) * self.inv[j];
            b[j] = xj;
            (x1, x2) = (xj, x1);
        }
    }

    /// [`BandLu::solve`] for any bandwidths.
    fn solve_any(&self, b: &mut [f64]) {
        let (k, kl, ku2, ld) = (self.k, self.kl, self.ku2, self.ld);
        for j in 0..k {
            let p = self.piv[j];
            if p != j {
                b.swap(j, p);
            }
            let bj = b[j];
            let nsub = kl.min(k - 1 - j);
            if bj != 0.0 && nsub > 0 {
                let col = j * ld + ku2;
                let l = &self.ab[col + 1..=col + nsub];
                for (x, &li) in b[j + 1..=j + nsub].iter_mut().zip(l) {
                    *x -= li * bj;
                }
            }
        }
        for j in (0..k).rev() {
            let col = j * ld + ku2;
            b[j] *= self.inv[j];
            let bj = b[j];
            let nsup = ku2.min(j);
            if bj != 0.0 && nsup > 0 {
                let u = &self.ab[col - nsup..col];
                for (x, &ui) in b[j - nsup..j].iter_mut().zip(u) {
                    *x -= ui * bj;
                }
            }
        }
    }

    /// Solve `A^T x = b` in place with the factors.
    pub fn solve_transpose(&self, b: &mut [f64]) {
        let (k, kl, ku2, ld) = (self.k, self.kl, self.ku2, self.ld);
        // U^T z = b
        for j in 0..k {
            let col = j * ld + ku2;
            let nsup = ku2.min(j);
            let u = &self.ab[col - nsup..col];
            let s: f64 = u.iter().zip(&b[j - nsup..j]).map(|(a, x)| a * x).sum();
            b[j] = (b[j] - s) * self.inv[j];
        }
        // L^T w = z, then undo the row interchanges.
        for j in (0..k).rev() {
            let col = j * ld + ku2;
            let nsub = kl.min(k - 1 - j);
            let l = &self.ab[col + 1..=col + nsub];
            let s: f64 = l.iter().zip(&b[j + 1..=j + nsub]).map(|(a, x)| a * x).sum();
            b[j] -= s;
            let p = self.piv[j];
            if p != j {
                b.swap(j, p);
            }
        }
    }
}

/// LU with partial pivoting of the row-major `n x n` matrix `a` in place
/// (unit lower factor below the diagonal), the interchanges in `piv`.
/// Returns the column of a zero pivot. Inlined, so that callers passing a
/// constant `n` get a copy unrolled for it.
#[inline(always)]
fn lu_in_place(n: usize, a: &mut [f64], piv: &mut [usize]) -> Result<(), usize> {
    let (a, piv) = (&mut a[..n * n], &mut piv[..n]);
    for j in 0..n {
        let mut p = j;
        for i in j + 1..n {
            if a[i * n + j].abs() > a[p * n + j].abs() {
                p = i;
            }
        }
        let d = a[p * n + j];
        if d == 0.0 || !d.is_finite() {
            return Err(j);
        }
        piv[j] = p;
        if p != j {
            for c in 0..n {
                a.swap(j * n + c, p * n + c);
            }
        }
        for i in j + 1..n {
            let l = a[i * n + j] / d;
            a[i * n + j] = l;
            for c in j + 1..n {
                a[i * n + c] -= l * a[j * n + c];
            }
        }
    }
    Ok(())
}

/// Dense LU with partial pivoting for the small Schur complement (row-major).
#[derive(Clone, Debug, Default)]
pub struct DenseLu {
    n: usize,
    a: Vec<f64>,
    piv: Vec<usize>,
}

impl DenseLu {
    /// Factorise the row-major `n x n` matrix `a`. Returns the column of a zero pivot.
    pub fn factor(n: usize, a: Vec<f64>) -> Result<Self, usize> {
        let mut lu = Self {
            n,
            a,
            piv: vec![0; n],
        };
        lu.factor_in_place()?;
        Ok(lu)
    }

    /// Factorise the row-major `n x n` matrix `a` into `self`, reusing its
    /// storage. Returns the column of a zero pivot.
    pub fn refactor(&mut self, n: usize, a: &[f64]) -> Result<(), usize> {
        self.n = n;
        self.a.clear();
        self.a.extend_from_slice(&a[..n * n]);
        self.piv.resize(n, 0);
        self.factor_in_place()
    }

    fn factor_in_place(&mut self) -> Result<(), usize> {
        let n = self.n;
        let (a, piv) = (&mut self.a[..n * n], &mut self.piv[..n]);
        // Small sizes (the partial Newton matrix's core, factorised every
        // few steps) with the size a constant for the compiler: unrolled,
        // without index checks.
        match n {
            2 => lu_in_place(2, a, piv),
            3 => lu_in_place(3, a, piv),
            4 => lu_in_place(4, a, piv),
            5 => lu_in_place(5, a, piv),
            6 => lu_in_place(6, a, piv),
            7 => lu_in_place(7, a, piv),
            8 => lu_in_place(8, a, piv),
            9 => lu_in_place(9, a, piv),
            10 => lu_in_place(10, a, piv),
            _ => lu_in_place(n, a, piv),
        }
    }

    /// Solve `A x = b` in place.
    pub fn solve(&self, b: &mut [f64]) {
        let n = self.n;
        if n == 0 {
            return;
        }
        let b = &mut b[..n];
        for (j, &p) in self.piv.iter().enumerate() {
            b.swap(j, p);
        }
        // Rows as slices (no index checks in the inner loops); the sums in
        // the same order as the textbook loops.
        for (i, row) in self.a.chunks_exact(n).enumerate().skip(1) {
            let (done, rest) = b.split_at_mut(i);
            rest[0] = row[..i]
                .iter()
                .zip(done.iter())
                .fold(rest[0], |s, (l, x)| s - l * x);
        }
        for (i, row) in self.a.chunks_exact(n).enumerate().rev() {
            let (head, done) = b.split_at_mut(i + 1);
            let s = row[i + 1..]
                .iter()
                .zip(done.iter())
                .fold(head[i], |s, (u, x)| s - u * x);
            head[i] = s / row[i];
        }
    }

    /// The inverse, written row-major into `inv` (`n x n`): the `n` unit
    /// vectors solved together, row by row (the columns are independent, so
    /// the substitutions run side by side instead of as one dependency chain
    /// per right-hand side).
    pub fn inverse_into(&self, inv: &mut [f64]) {
        let n = self.n;
        let x = &mut inv[..n * n];
        x.fill(0.0);
        // P I: the identity with the factorisation's row interchanges.
        for j in 0..n {
            x[j * n + j] = 1.0;
        }
        for (j, &p) in self.piv.iter().enumerate() {
            if p != j {
                for c in 0..n {
                    x.swap(j * n + c, p * n + c);
                }
            }
        }
        // L y = P I (unit lower), then U x = y.
        for i in 1..n {
            let (done, rest) = x.split_at_mut(i * n);
            let row = &mut rest[..n];
            for (c, &l) in self.a[i * n..i * n + i].iter().enumerate() {
                let src = &done[c * n..(c + 1) * n];
                row.iter_mut().zip(src).for_each(|(r, &s)| *r -= l * s);
            }
        }
        for i in (0..n).rev() {
            let (head, done) = x.split_at_mut((i + 1) * n);
            let row = &mut head[i * n..];
            for (k, &u) in self.a[i * n + i + 1..(i + 1) * n].iter().enumerate() {
                let src = &done[k * n..(k + 1) * n];
                row.iter_mut().zip(src).for_each(|(r, &s)| *r -= u * s);
            }
            let d = 1.0 / self.a[i * n + i];
            row.iter_mut().for_each(|r| *r *= d);
        }
    }

    /// Solve `A^T x = b` in place.
    pub fn solve_transpose(&self, b: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let mut s = b[i];
            for c in 0..i {
                s -= self.a[c * n + i] * b[c];
            }
            b[i] = s / self.a[i * n + i];
        }
        for i in (0..n).rev() {
            let mut s = b[i];
            for c in i + 1..n {
                s -= self.a[c * n + i] * b[c];
            }
            b[i] = s;
        }
        for j in (0..n).rev() {
            b.swap(j, self.piv[j]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_util::{assert_close, rng};

    fn dense_band(k: usize, kl: usize, ku: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        let mut a = vec![0.0; k * k];
        for i in 0..k {
            for j in i.saturating_sub(kl)..=(i + ku).min(k - 1) {
                // Small diagonal so that pivoting is exercised.
                a[i * k + j] = rng(&mut s) + if i == j { 0.01 } else { 0.0 };
            }
        }
        a
    }

    #[test]
    fn band_lu_solves_and_transposes_against_dense_products() {
        for &(k, kl, ku) in &[
            (1, 0, 0),
            (7, 3, 1),
            (40, 2, 5),
            (33, 9, 9),
            (80, 3, 1),
            (17, 3, 1),
            (30, 1, 1),
        ] {
            let a = dense_band(k, kl, ku, 0x9e37_79b9 + k as u64);
            let mut lu = BandLu::new(k, kl, ku);
            for i in 0..k {
                for j in 0..k {
                    if a[i * k + j] != 0.0 {
                        lu.add(i, j, a[i * k + j]);
                    }
                }
            }
            lu.factor().unwrap();
            let x: Vec<f64> = (0..k).map(|i| (i as f64 * 0.37).sin() + 0.5).collect();
            let mut b: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| a[i * k + j] * x[j]).sum())
                .collect();
            lu.solve(&mut b);
            let mut bt: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| a[j * k + i] * x[j]).sum())
                .collect();
            lu.solve_transpose(&mut bt);
            assert_close(&b, &x, 1e-9, &format!("k={k} solve"));
            assert_close(&bt, &x, 1e-9, &format!("k={k} transpose"));
            let d = DenseLu::factor(k, a.clone()).unwrap();
            let mut b: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| a[i * k + j] * x[j]).sum())
                .collect();
            d.solve(&mut b);
            let mut bt: Vec<f64> = (0..k)
                .map(|i| (0..k).map(|j| a[j * k + i] * x[j]).sum())
                .collect();
            d.solve_transpose(&mut bt);
            for i in 0..k {
                assert!((b[i] - x[i]).abs() < 1e-9 && (bt[i] - x[i]).abs() < 1e-9);
            }
        }
    }

    /// The inverse times the matrix is the identity, for the unrolled sizes
    /// and beyond, with pivoting exercised (small diagonal).
    #[test]
    fn dense_inverse_is_the_inverse() {
        for k in 1..=12 {
            let a = dense_band(k, k, k, 0x51ed_270b + k as u64);
            let lu = DenseLu::factor(k, a.clone()).unwrap();
            let mut inv = vec![f64::NAN; k * k];
            lu.inverse_into(&mut inv);
            for i in 0..k {
                let row: Vec<f64> = (0..k)
                    .map(|j| (0..k).map(|m| inv[i * k + m] * a[m * k + j]).sum())
                    .collect();
                let unit: Vec<f64> = (0..k).map(|j| f64::from(u8::from(i == j))).collect();
                assert_close(&row, &unit, 1e-9, &format!("k={k} row {i} of inv A"));
            }
        }
    }

    #[test]
    fn singular_matrices_are_reported() {
        let mut lu = BandLu::new(3, 1, 1);
        lu.add(0, 0, 1.0);
        lu.add(1, 1, 1.0);
        assert_eq!(lu.factor(), Err(2));
        assert!(DenseLu::factor(2, vec![1.0, 2.0, 2.0, 4.0]).is_err());
    }
}
