//! A spring given by a measured force-displacement table (a progressive or
//! a dual spring, a bathroom-scale measurement): force against compression
//! from the free length, interpolated by monotone piecewise-cubic Hermite
//! polynomials (Fritsch-Carlson slopes), so that the force keeps the
//! table's monotonicity, and with the stored energy the interpolant's exact
//! integral (MODEL.md, "Spring from a force table").

use crate::error::{ModelError, Result};
use crate::scalar::Scalar;

/// Force against compression, N against m, with the slopes and the energy
/// at the knots. Build with [`ForceTable::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct ForceTable {
    c: Vec<f64>,
    f: Vec<f64>,
    d: Vec<f64>,
    /// `E(c_k) = int_0^{c_k} F`, J.
    e: Vec<f64>,
}

impl ForceTable {
    /// A table of compressions `c` (m, from the free length, increasing,
    /// the first at least 0) and forces `f` (N, not decreasing, not
    /// negative). Errors name the row (1-based) that breaks a rule.
    pub fn new(c: Vec<f64>, f: Vec<f64>) -> Result<Self> {
        let bad = |m: String| Err(ModelError::Inconsistent(m));
        if c.len() != f.len() {
            return bad(format!(
                "the spring's force table has {} compressions and {} forces",
                c.len(),
                f.len()
            ));
        }
        if c.len() < 2 {
            return bad("the spring's force table needs at least two rows".into());
        }
        for (k, (&ck, &fk)) in c.iter().zip(&f).enumerate() {
            if !ck.is_finite() || !fk.is_finite() {
                return bad(format!(
                    "row {} of the spring's force table is not finite",
                    k + 1
                ));
            }
            if k == 0 && ck < 0.0 {
                return bad(format!(
                    "row 1 of the spring's force table has a negative compression {ck} m"
                ));
            }
            if fk < 0.0 {
                return bad(format!(
                    "row {} of the spring's force table has a negative force {fk} N",
                    k + 1
                ));
            }
            if k > 0 && ck <= c[k - 1] {
                return bad(format!(
                    "row {} of the spring's force table: compression {ck} m is not above the row before's {} m",
                    k + 1,
                    c[k - 1]
                ));
            }
            if k > 0 && fk < f[k - 1] {
                return bad(format!(
                    "row {} of the spring's force table: force {fk} N is below the row before's {} N \
                     (a spring's force grows with its compression)",
                    k + 1,
                    f[k - 1]
                ));
            }
        }
        let n = c.len();
        let secant: Vec<f64> = (0..n - 1)
            .map(|k| (f[k + 1] - f[k]) / (c[k + 1] - c[k]))
            .collect();
        // Fritsch-Carlson: harmonic-mean interior slopes, zero at a flat
        // neighbour; one-sided ends.
        let mut d = vec![0.0; n];
        d[0] = secant[0];
        d[n - 1] = secant[n - 2];
        for k in 1..n - 1 {
            let (a, b) = (secant[k - 1], secant[k]);
            d[k] = if a * b <= 0.0 {
                0.0
            } else {
                let (h0, h1) = (c[k] - c[k - 1], c[k + 1] - c[k]);
                let (w1, w2) = (2.0 * h1 + h0, h1 + 2.0 * h0);
                (w1 + w2) / (w1 / a + w2 / b)
            };
        }
        let mut t = Self {
            c,
            f,
            d,
            e: vec![0.0; n],
        };
        // The energy below the first row: the straight line of slope d_0
        // extrapolated down to zero compression.
        let mut e = t.below(t.c[0]).1;
        t.e[0] = e;
        for k in 0..n - 1 {
            e += t.segment(k, 1.0).1;
            t.e[k + 1] = e;
        }
        Ok(t)
    }

    /// The largest compression in the table, m.
    pub fn max_compression(&self) -> f64 {
        *self.c.last().expect("two rows or more")
    }

    /// The largest slope of the interpolant (at the knots, where a monotone
    /// cubic Hermite piece has its extreme slopes... bounded by 3 times the
    /// secant), N/m: for the bound on the spring's frequency.
    pub fn max_stiffness(&self) -> f64 {
        let secant = (0..self.c.len() - 1)
            .map(|k| (self.f[k + 1] - self.f[k]) / (self.c[k + 1] - self.c[k]))
            .fold(0.0, f64::max);
        self.d.iter().copied().fold(0.0, f64::max).max(1.5 * secant)
    }

    /// Below the first row (force, energy from zero compression to `x`):
    /// the line `F(c_0) + d_0 (x - c_0)`.
    fn below(&self, x: f64) -> (f64, f64) {
        let (c0, f0, d0) = (self.c[0], self.f[0], self.d[0]);
        let force = f0 + d0 * (x - c0);
        // int_0^x of the line.
        let line = |z: f64| (f0 - d0 * c0) * z + 0.5 * d0 * z * z;
        (force, line(x))
    }

    /// On segment `k` at fraction `t` of it: (force, energy from c_k).
    fn segment(&self, k: usize, t: f64) -> (f64, f64) {
        let h = self.c[k + 1] - self.c[k];
        let (f0, f1, d0, d1) = (self.f[k], self.f[k + 1], h * self.d[k], h * self.d[k + 1]);
        let (t2, t3, t4) = (t * t, t * t * t, t * t * t * t);
        let force = f0 * (2.0 * t3 - 3.0 * t2 + 1.0)
            + d0 * (t3 - 2.0 * t2 + t)
            + f1 * (-2.0 * t3 + 3.0 * t2)
            + d1 * (t3 - t2);
        let energy = h
            * (f0 * (0.5 * t4 - t3 + t)
                + d0 * (0.25 * t4 - 2.0 * t3 / 3.0 + 0.5 * t2)
                + f1 * (-0.5 * t4 + t3)
                + d1 * (0.25 * t4 - t3 / 3.0));
        (force, energy)
    }

    fn locate(&self, x: f64) -> usize {
        match self.c.partition_point(|&ck| ck <= x) {
            0 => 0,
            p => (p - 1).min(self.c.len() - 2),
        }
    }

    /// Force at compression `x` (m), N: the interpolant inside the table,
    /// straight lines with the end slopes outside it (generic in the
    /// scalar, for the Jacobian).
    pub fn force<S: Scalar>(&self, x: S) -> S {
        let xr = x.re();
        let n = self.c.len();
        if xr < self.c[0] {
            return (x - self.c[0]) * self.d[0] + self.f[0];
        }
        if xr > self.c[n - 1] {
            return (x - self.c[n - 1]) * self.d[n - 1] + self.f[n - 1];
        }
        let k = self.locate(xr);
        let h = self.c[k + 1] - self.c[k];
        let t = (x - self.c[k]) * (1.0 / h);
        let (f0, f1, d0, d1) = (self.f[k], self.f[k + 1], h * self.d[k], h * self.d[k + 1]);
        let t2 = t * t;
        let t3 = t2 * t;
        t3 * (2.0 * f0 + d0 - 2.0 * f1 + d1)
            + t2 * (-3.0 * f0 - 2.0 * d0 + 3.0 * f1 - d1)
            + t * d0
            + f0
    }

    /// Slope `dF/dx` at compression `x`, N/m.
    pub fn stiffness(&self, x: f64) -> f64 {
        let n = self.c.len();
        if x < self.c[0] {
            return self.d[0];
        }
        if x > self.c[n - 1] {
            return self.d[n - 1];
        }
        let k = self.locate(x);
        let h = self.c[k + 1] - self.c[k];
        let t = (x - self.c[k]) / h;
        let (f0, f1, d0, d1) = (self.f[k], self.f[k + 1], h * self.d[k], h * self.d[k + 1]);
        (3.0 * t * t * (2.0 * f0 + d0 - 2.0 * f1 + d1)
            + 2.0 * t * (-3.0 * f0 - 2.0 * d0 + 3.0 * f1 - d1)
            + d0)
            / h
    }

    /// Stored energy `int_0^x F`, J, exact for the interpolant.
    pub fn energy(&self, x: f64) -> f64 {
        let n = self.c.len();
        if x < self.c[0] {
            return self.below(x).1;
        }
        if x > self.c[n - 1] {
            let dx = x - self.c[n - 1];
            return self.e[n - 1] + self.f[n - 1] * dx + 0.5 * self.d[n - 1] * dx * dx;
        }
        let k = self.locate(x);
        let t = (x - self.c[k]) / (self.c[k + 1] - self.c[k]);
        self.e[k] + self.segment(k, t).1
    }
}
