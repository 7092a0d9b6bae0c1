//! The interior of a uniform mass-spring chain in its normal modes, advanced
//! exactly under a cubic motion of its driven end.
//!
//! Interior nodes `i = 1..N` of mass `m`, elements of stiffness `k`, the base
//! `x_0 = 0` fixed and the end `x_{N+1} = u(t)` driven:
//! `m x_i'' = k (x_{i-1} - 2 x_i + x_{i+1})`. With the orthonormal sine
//! vectors `s_j(i) = sqrt(2 / (N + 1)) sin(pi i j / (N + 1))` (a discrete sine
//! transform of type I, computed for positions and velocities together by
//! one complex FFT of the odd extension, `rustfft`) and
//! `x_i = sum_j s_j(i) Q_j`, each mode is a driven
//! oscillator `Q_j'' + omega_j^2 Q_j = b_j u(t)`,
//! `omega_j = 2 sqrt(k / m) sin(pi j / (2 (N + 1)))`, `b_j = (k / m) s_j(N)`.
//! Over a span `s` with `u(r) = u_0 + u_1 r + u_2 r^2` the end's position,
//! the variation-of-constants formula
//! `Q(s) = cos(w s) Q_0 + sin(w s) / w P_0 + b sum_k u_k G_k(s)`,
//! `P(s) = -w sin(w s) Q_0 + cos(w s) P_0 + b sum_k u_k H_k(s)` with
//! `G_k(s) = int_0^s sin(w (s - r)) / w r^k dr`, `H_k = G_k'` is exact; the
//! integrals come in closed form, or as their power series where `w s` is
//! small and the closed forms cancel.

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlanner};
use std::sync::Arc;

/// Below this `omega s` the response integrals are summed as power series.
const SERIES_LIMIT: f64 = 2.0;
/// Terms of the power series (the 24th is below 1e-30 of the first at the limit).
const SERIES_TERMS: usize = 24;
/// Memory for the coefficients of the spans kept, bytes: a step uses two
/// spans (`h / 3` and `h`) on a ladder of sizes, root location and the last
/// step others, and a cache too small for them recomputes a few spans every
/// step (on the benchmark at 40 nodes, 32 spans missed 348 times in 666
/// steps).
const SPAN_CACHE_BYTES: usize = 16 << 20;
/// Spans kept at least, and at most.
const SPAN_CACHE: (usize, usize) = (32, 256);

/// Coefficients of every mode over one span.
struct Span {
    /// Length, s.
    s: f64,
    /// When it was last used ([`Modes::clock`]).
    used: u64,
    /// `cos(w s)`, `sin(w s) / w`, `w sin(w s)` of each mode.
    rot: Vec<[f64; 3]>,
    /// Response of `Q_j` and of `P_j` to the end motion's coefficients
    /// `(u_0, u_1, u_2)`, `b_j` included.
    resp: Vec<[f64; 6]>,
    /// Response of the last node's position and velocity to the same.
    end: [[f64; 3]; 2],
}

/// The modal state of the chain's interior with its transforms.
pub(crate) struct Modes {
    n: usize,
    omega: Vec<f64>,
    /// `s_j(N)`.
    last: Vec<f64>,
    /// `b_j`.
    b: Vec<f64>,
    q: Vec<f64>,
    p: Vec<f64>,
    saved: (Vec<f64>, Vec<f64>),
    /// Work vectors of [`Modes::store`].
    work: (Vec<f64>, Vec<f64>),
    /// FFT of length `2 (N + 1)`, its buffer and scratch space.
    fft: Arc<dyn Fft<f64>>,
    buf: Vec<Complex64>,
    scratch: Vec<Complex64>,
    /// Cached spans, at most `span_cache`, and the count of lookups.
    spans: Vec<Span>,
    span_cache: usize,
    clock: u64,
}

impl Modes {
    /// `n >= 1` interior nodes, `k_over_m = k / m` (1/s^2).
    pub fn new(n: usize, k_over_m: f64) -> Self {
        let scale = (2.0 / (n as f64 + 1.0)).sqrt();
        let half = std::f64::consts::PI / (2.0 * (n as f64 + 1.0));
        let omega: Vec<f64> = (1..=n)
            .map(|j| 2.0 * k_over_m.sqrt() * (half * j as f64).sin())
            .collect();
        let last: Vec<f64> = (1..=n)
            .map(|j| scale * (2.0 * half * (n * j) as f64).sin())
            .collect();
        let b = last.iter().map(|s| k_over_m * s).collect();
        let fft = FftPlanner::new().plan_fft_forward(2 * (n + 1));
        Self {
            n,
            omega,
            last,
            b,
            q: vec![0.0; n],
            p: vec![0.0; n],
            saved: (vec![0.0; n], vec![0.0; n]),
            work: (vec![0.0; n], vec![0.0; n]),
            buf: vec![Complex64::new(0.0, 0.0); 2 * (n + 1)],
            scratch: vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()],
            fft,
            spans: Vec::new(),
            span_cache: (SPAN_CACHE_BYTES / (std::mem::size_of::<[f64; 9]>() * n))
                .clamp(SPAN_CACHE.0, SPAN_CACHE.1),
            clock: 0,
        }
    }

    /// The orthonormal sine transforms of `a` and `b` (each its own
    /// inverse), in place: the FFT of the odd extension of `a + i b`,
    /// `[0, c_1..c_N, 0, -c_N..-c_1]`, is `2 (DST(b) - i DST(a))` at
    /// `1..=N`.
    fn transform_pair(&mut self, a: &mut [f64], b: &mut [f64]) {
        let n = self.n;
        let buf = &mut self.buf;
        buf[0] = Complex64::new(0.0, 0.0);
        buf[n + 1] = Complex64::new(0.0, 0.0);
        for i in 0..n {
            let c = Complex64::new(a[i], b[i]);
            buf[i + 1] = c;
            buf[2 * n + 1 - i] = -c;
        }
        self.fft.process_with_scratch(buf, &mut self.scratch);
        let scale = 0.5 * (2.0 / (n as f64 + 1.0)).sqrt();
        for i in 0..n {
            let f = buf[i + 1];
            a[i] = -f.im * scale;
            b[i] = f.re * scale;
        }
    }

    /// Modal state from the physical positions `y[pos[i]]` and velocities
    /// `y[vel[i]]`; it becomes the saved state too.
    pub fn load(&mut self, y: &[f64], pos: &[usize], vel: &[usize]) {
        let (mut q, mut p) = (std::mem::take(&mut self.q), std::mem::take(&mut self.p));
        for (q, &i) in q.iter_mut().zip(pos) {
            *q = y[i];
        }
        for (p, &i) in p.iter_mut().zip(vel) {
            *p = y[i];
        }
        self.transform_pair(&mut q, &mut p);
        (self.q, self.p) = (q, p);
        self.save();
    }

    /// Physical positions and velocities of the current modal state into `y`.
    pub fn store(&mut self, y: &mut [f64], pos: &[usize], vel: &[usize]) {
        let (mut a, mut b) = (
            std::mem::take(&mut self.work.0),
            std::mem::take(&mut self.work.1),
        );
        a.copy_from_slice(&self.q);
        b.copy_from_slice(&self.p);
        self.transform_pair(&mut a, &mut b);
        for (&i, x) in pos.iter().zip(&a) {
            y[i] = *x;
        }
        for (&i, v) in vel.iter().zip(&b) {
            y[i] = *v;
        }
        self.work = (a, b);
    }

    /// Keep the current state as the start of the next step.
    pub fn save(&mut self) {
        self.saved.0.copy_from_slice(&self.q);
        self.saved.1.copy_from_slice(&self.p);
    }

    /// Back to the saved state.
    pub fn restore(&mut self) {
        self.q.copy_from_slice(&self.saved.0);
        self.p.copy_from_slice(&self.saved.1);
    }

    /// The index of the coefficients over a span of `s` s, computed if not
    /// cached (in place of the least recently used, once the cache is full).
    fn span(&mut self, s: f64) -> usize {
        self.clock += 1;
        if let Some(k) = self.spans.iter().position(|sp| sp.s == s) {
            self.spans[k].used = self.clock;
            return k;
        }
        let mut rot = Vec::with_capacity(self.n);
        let mut resp = Vec::with_capacity(self.n);
        let mut end = [[0.0; 3]; 2];
        for ((&w, &b), &l) in self.omega.iter().zip(&self.b).zip(&self.last) {
            let (sn, c) = (w * s).sin_cos();
            rot.push([c, sn / w, w * sn]);
            let (g, h) = integrals(w, s);
            let r = [b * g[0], b * g[1], b * g[2], b * h[0], b * h[1], b * h[2]];
            for k in 0..3 {
                end[0][k] += l * r[k];
                end[1][k] += l * r[3 + k];
            }
            resp.push(r);
        }
        let span = Span {
            s,
            used: self.clock,
            rot,
            resp,
            end,
        };
        if self.spans.len() < self.span_cache {
            self.spans.push(span);
            return self.spans.len() - 1;
        }
        let k = (0..self.spans.len())
            .min_by_key(|&k| self.spans[k].used)
            .expect("the span cache is not empty");
        self.spans[k] = span;
        k
    }

    /// Position and velocity of the last node after `s` s with the end
    /// held still at 0 (the free response), and their response to the end
    /// motion's coefficients `(u_0, u_1, u_2)`.
    pub fn end_response(&mut self, s: f64) -> ([f64; 2], [[f64; 3]; 2]) {
        let k = self.span(s);
        let sp = &self.spans[k];
        let (mut x, mut v) = (0.0, 0.0);
        for (((r, q), p), l) in sp.rot.iter().zip(&self.q).zip(&self.p).zip(&self.last) {
            x += l * (r[0] * q + r[1] * p);
            v += l * (r[0] * p - r[2] * q);
        }
        ([x, v], sp.end)
    }

    /// Advance every mode by `s` s under the end motion
    /// `u(r) = u_0 + u_1 r + u_2 r^2`.
    pub fn advance(&mut self, s: f64, u: [f64; 3]) {
        let k = self.span(s);
        let sp = &self.spans[k];
        for (((r, g), q), p) in sp
            .rot
            .iter()
            .zip(&sp.resp)
            .zip(&mut self.q)
            .zip(&mut self.p)
        {
            let fq = g[0] * u[0] + g[1] * u[1] + g[2] * u[2];
            let fp = g[3] * u[0] + g[4] * u[1] + g[5] * u[2];
            let (q0, p0) = (*q, *p);
            *q = r[0] * q0 + r[1] * p0 + fq;
            *p = r[0] * p0 - r[2] * q0 + fp;
        }
    }
}

/// `G_k(s)` and `H_k(s)`, `k = 0..2`, of a mode of angular frequency `w`.
fn integrals(w: f64, s: f64) -> ([f64; 3], [f64; 3]) {
    let ws = w * s;
    let (mut g, mut h) = ([0.0; 3], [0.0; 3]);
    if ws < SERIES_LIMIT {
        // G_k = k! sum_m (-1)^m w^2m s^(2m+k+2) / (2m+k+2)!, H_k likewise
        // with s^(2m+k+1) / (2m+k+1)!.
        let z = ws * ws;
        for k in 0..3 {
            let kf = k as f64;
            let mut tg = s.powi(k as i32 + 2) / ((kf + 1.0) * (kf + 2.0));
            let mut th = s.powi(k as i32 + 1) / (kf + 1.0);
            for m in 0..SERIES_TERMS {
                g[k] += tg;
                h[k] += th;
                if tg.abs() <= 1e-17 * g[k].abs() && th.abs() <= 1e-17 * h[k].abs() {
                    break;
                }
                let a = 2.0 * m as f64 + kf;
                tg *= -z / ((a + 3.0) * (a + 4.0));
                th *= -z / ((a + 2.0) * (a + 3.0));
            }
        }
    } else {
        let (sn, c) = ws.sin_cos();
        let (w2, w3) = (w * w, w * w * w);
        let w4 = w2 * w2;
        g = [
            (1.0 - c) / w2,
            s / w2 - sn / w3,
            s * s / w2 - 2.0 * (1.0 - c) / w4,
        ];
        h = [sn / w, (1.0 - c) / w2, 2.0 * s / w2 - 2.0 * sn / w3];
    }
    (g, h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The chain's physical equations with a quadratic end motion, by
    /// classical Runge-Kutta with a tiny step.
    fn reference(n: usize, kk: f64, x: &mut [f64], v: &mut [f64], s: f64, u: [f64; 3]) {
        let end = |t: f64| u[0] + u[1] * t + u[2] * t * t;
        let acc = |t: f64, x: &[f64], a: &mut [f64]| {
            for i in 0..n {
                let left = if i == 0 { 0.0 } else { x[i - 1] };
                let right = if i + 1 == n { end(t) } else { x[i + 1] };
                a[i] = kk * (left - 2.0 * x[i] + right);
            }
        };
        let steps = 20_000;
        let h = s / steps as f64;
        let mut a = vec![vec![0.0; n]; 4];
        let mut b = vec![vec![0.0; n]; 4];
        let mut xt = vec![0.0; n];
        for k in 0..steps {
            let t = k as f64 * h;
            acc(t, x, &mut a[0]);
            b[0].copy_from_slice(v);
            for st in 1..4 {
                let c = if st == 3 { 1.0 } else { 0.5 };
                for i in 0..n {
                    xt[i] = x[i] + c * h * b[st - 1][i];
                }
                let vt: Vec<f64> = (0..n).map(|i| v[i] + c * h * a[st - 1][i]).collect();
                acc(t + c * h, &xt, &mut a[st]);
                b[st] = vt;
            }
            for i in 0..n {
                x[i] += h / 6.0 * (b[0][i] + 2.0 * b[1][i] + 2.0 * b[2][i] + b[3][i]);
                v[i] += h / 6.0 * (a[0][i] + 2.0 * a[1][i] + 2.0 * a[2][i] + a[3][i]);
            }
        }
    }

    /// Over spans from far below to far above the modes' periods (series
    /// and closed forms), the modal advance matches the physical chain.
    #[test]
    fn advance_matches_the_physical_chain() {
        let (n, kk) = (7, 4.0e6);
        let pos: Vec<usize> = (0..n).collect();
        let vel: Vec<usize> = (n..2 * n).collect();
        for s in [1e-5, 3e-4, 4e-3] {
            let mut modes = Modes::new(n, kk);
            let mut y: Vec<f64> = (0..2 * n).map(|i| 0.01 * (i as f64 * 0.7).sin()).collect();
            let (mut x, mut v) = (y[..n].to_vec(), y[n..].to_vec());
            let u = [0.02, -3.0, 4.0e3];
            modes.load(&y, &pos, &vel);
            let ([fx, fv], c) = modes.end_response(s);
            modes.advance(s, u);
            modes.store(&mut y, &pos, &vel);
            reference(n, kk, &mut x, &mut v, s, u);
            for i in 0..n {
                assert_relative_eq!(y[i], x[i], epsilon = 1e-11, max_relative = 1e-9);
                assert_relative_eq!(y[n + i], v[i], epsilon = 1e-8, max_relative = 1e-9);
            }
            let dot = |w: &[f64; 3]| w.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>();
            assert_relative_eq!(
                fx + dot(&c[0]),
                x[n - 1],
                epsilon = 1e-11,
                max_relative = 1e-9
            );
            assert_relative_eq!(
                fv + dot(&c[1]),
                v[n - 1],
                epsilon = 1e-8,
                max_relative = 1e-9
            );
        }
    }

    /// Series and closed forms agree where they meet.
    #[test]
    fn series_and_closed_forms_meet() {
        let s = 1e-3;
        let w = SERIES_LIMIT / s;
        let (g1, h1) = integrals(w * (1.0 - 1e-12), s);
        let (g2, h2) = integrals(w * (1.0 + 1e-12), s);
        for k in 0..3 {
            assert_relative_eq!(g1[k], g2[k], max_relative = 1e-10);
            assert_relative_eq!(h1[k], h2[k], max_relative = 1e-10);
        }
    }

    /// The transform is its own inverse.
    #[test]
    fn transform_round_trip() {
        let n = 33;
        let mut modes = Modes::new(n, 1.0);
        let pos: Vec<usize> = (0..n).map(|i| 2 * i).collect();
        let vel: Vec<usize> = (0..n).map(|i| 2 * i + 1).collect();
        let y: Vec<f64> = (0..2 * n).map(|i| (i as f64).cos()).collect();
        let mut out = vec![0.0; 2 * n];
        modes.load(&y, &pos, &vel);
        modes.store(&mut out, &pos, &vel);
        for (a, b) in y.iter().zip(&out) {
            assert_relative_eq!(a, b, epsilon = 1e-13);
        }
    }
}
