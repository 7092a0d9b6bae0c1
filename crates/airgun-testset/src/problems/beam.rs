//! BEAM: an elastic, inextensible thin beam clamped at one end, pushed at
//! its free end by a force that acts until `t = pi` (Hairer and Wanner II,
//! IV.1 and IV.10), 40 angles and their rates: an undamped mechanical
//! chain, the test set's case of BDF orders 3-5 limited by stability near
//! the imaginary axis.
//!
//! The right-hand side is written once over a scalar type, so that the
//! exact Jacobian comes from forward-mode dual numbers (one pass per
//! column), not from a hand-derived formula: `theta'' = C^{-1}`-type terms
//! with a state-dependent tridiagonal solve make the analytic Jacobian dense
//! and long.

use crate::Problem;
use airgun_solve::{ndf, NdfSettings};
use std::ops::{Add, Div, Mul, Sub};
use std::sync::OnceLock;

/// Angles of the discretised beam.
const N: usize = 40;

/// What the right-hand side needs of a number.
trait Scalar:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    fn c(v: f64) -> Self;
    fn sin(self) -> Self;
    fn cos(self) -> Self;
}

impl Scalar for f64 {
    fn c(v: f64) -> Self {
        v
    }
    fn sin(self) -> Self {
        f64::sin(self)
    }
    fn cos(self) -> Self {
        f64::cos(self)
    }
}

/// A number with one directional derivative.
#[derive(Clone, Copy, Debug)]
struct Dual(f64, f64);

impl Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual(self.0 + o.0, self.1 + o.1)
    }
}
impl Sub for Dual {
    type Output = Dual;
    fn sub(self, o: Dual) -> Dual {
        Dual(self.0 - o.0, self.1 - o.1)
    }
}
impl Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual(self.0 * o.0, self.1 * o.0 + self.0 * o.1)
    }
}
impl Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual(self.0 / o.0, (self.1 * o.0 - self.0 * o.1) / (o.0 * o.0))
    }
}
impl Scalar for Dual {
    fn c(v: f64) -> Self {
        Dual(v, 0.0)
    }
    fn sin(self) -> Self {
        Dual(self.0.sin(), self.1 * self.0.cos())
    }
    fn cos(self) -> Self {
        Dual(self.0.cos(), -self.1 * self.0.sin())
    }
}

/// `d = f(t, y)`: `y = (theta_1..N, theta'_1..N)`. With `s_i, c_i` the sine
/// and cosine of `theta_i - theta_{i-1}`: the moments `v = N^4 G theta +
/// N^2 (F_y cos theta - F_x sin theta)` (`G` the second-difference matrix
/// with the clamped and free ends, `F_x = -F_y = -1.5 sin^2 t` until `t =
/// pi`, then 0); `w` solves `C w = D v + theta'^2` (`C` tridiagonal,
/// diagonal 1, 2, ..., 2, 3, off-diagonal `-c_i`; `D` the matching
/// skew matrix of the `s_i`); `theta'' = C v + D w`.
fn beam_rhs<T: Scalar>(t: f64, y: &[T], d: &mut [T]) {
    let nsq = (N * N) as f64;
    let n4 = nsq * nsq;
    let (th, om) = y.split_at(N);
    let zero = T::c(0.0);
    let mut sth = [zero; N];
    let mut cth = [zero; N];
    for i in 1..N {
        let diff = th[i] - th[i - 1];
        sth[i] = diff.sin();
        cth[i] = diff.cos();
    }
    let mut v = [zero; N];
    v[0] = (T::c(-3.0) * th[0] + th[1]) * T::c(n4);
    for i in 1..N - 1 {
        v[i] = (th[i - 1] - T::c(2.0) * th[i] + th[i + 1]) * T::c(n4);
    }
    v[N - 1] = (th[N - 2] - th[N - 1]) * T::c(n4);
    if t <= std::f64::consts::PI {
        let f = 1.5 * t.sin() * t.sin();
        let (fx, fy) = (-f, f);
        for i in 0..N {
            v[i] = v[i] + T::c(nsq) * (T::c(fy) * th[i].cos() - T::c(fx) * th[i].sin());
        }
    }
    let mut w = [zero; N];
    w[0] = sth[1] * v[1];
    for i in 1..N - 1 {
        w[i] = zero - sth[i] * v[i - 1] + sth[i + 1] * v[i + 1];
    }
    w[N - 1] = zero - sth[N - 1] * v[N - 2];
    for i in 0..N {
        w[i] = w[i] + om[i] * om[i];
    }
    // C w = rhs by elimination from the free end, then substitution.
    let mut alpha = [T::c(2.0); N];
    alpha[0] = T::c(1.0);
    alpha[N - 1] = T::c(3.0);
    let mut beta = [zero; N];
    for i in 1..N {
        beta[i - 1] = zero - cth[i];
    }
    for i in (0..N - 1).rev() {
        let q = beta[i] / alpha[i + 1];
        w[i] = w[i] - w[i + 1] * q;
        alpha[i] = alpha[i] - beta[i] * q;
    }
    w[0] = w[0] / alpha[0];
    for i in 1..N {
        w[i] = (w[i] - beta[i - 1] * w[i - 1]) / alpha[i];
    }
    let mut u = [zero; N];
    u[0] = v[0] - cth[1] * v[1] + sth[1] * w[1];
    for i in 1..N - 1 {
        u[i] = T::c(2.0) * v[i] - cth[i] * v[i - 1] - cth[i + 1] * v[i + 1] - sth[i] * w[i - 1]
            + sth[i + 1] * w[i + 1];
    }
    u[N - 1] = T::c(3.0) * v[N - 1] - cth[N - 1] * v[N - 2] - sth[N - 1] * w[N - 2];
    d[..N].copy_from_slice(om);
    d[N..2 * N].copy_from_slice(&u);
}

fn f(t: f64, y: &[f64], d: &mut [f64]) {
    beam_rhs(t, y, d)
}

/// The exact Jacobian by forward-mode dual numbers, one column a pass.
fn jac(t: f64, y: &[f64], j: &mut [f64]) {
    let n = 2 * N;
    let mut yd: Vec<Dual> = y.iter().map(|&v| Dual(v, 0.0)).collect();
    let mut dd = vec![Dual(0.0, 0.0); n];
    for c in 0..n {
        yd[c].1 = 1.0;
        beam_rhs(t, &yd, &mut dd);
        for r in 0..n {
            j[n * r + c] = dd[r].1;
        }
        yd[c].1 = 0.0;
    }
}

/// The reference at `t = 5`: the test set's published values were not
/// available to this repository, so it is computed here, once per process,
/// by the native NDF at rtol = atol = 1e-12. It is the NDF's own answer,
/// so BEAM's digits measure the other methods against it and the NDF's
/// convergence to it; CVODE and diffsol's BDF at 1e-10 agree with it to 7
/// digits (`paper/TESTSET.md`).
fn reference() -> Vec<f64> {
    static REF: OnceLock<Vec<f64>> = OnceLock::new();
    REF.get_or_init(|| {
        let p = problem(Vec::new());
        let s = NdfSettings {
            rtol: 1e-12,
            atol: 1e-12,
            t_end: 5.0,
            ..NdfSettings::default()
        };
        let sol = ndf(&p.ode(), 0.0, &p.y0, (), &s, |_, _, _| {});
        sol.expect("the BEAM reference run").y
    })
    .clone()
}

fn problem(reference: Vec<f64>) -> Problem {
    Problem {
        name: "BEAM",
        summary:
            "Elastic inextensible beam, clamped, forced until t = pi, 80 equations, t in [0, 5]",
        t0: 0.0,
        t_end: 5.0,
        y0: vec![0.0; 2 * N],
        reference,
        reference_source: "computed here: native NDF at rtol = atol = 1e-12 (the published \
                           values were not available)",
        atol_per_rtol: 1.0,
        sparsity: None,
        f,
        jac,
    }
}

/// BEAM with its reference solution (computed on first use, about a second).
pub fn beam() -> Problem {
    problem(reference())
}
