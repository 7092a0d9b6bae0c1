//! One step of the modal scheme (see [`crate::modal`]): the rest of the
//! system by the two-stage, L-stable, stiffly accurate SDIRK of order 2
//! (`gamma = 1 - 1/sqrt 2`, stages at `gamma h` and `h`), the chain's
//! interior exactly in its modes ([`Modes`]) under the cubic Hermite motion
//! of its end through the stage values, with a modified Newton iteration
//! on the rest in which the chain's last node is the affine function of the
//! end's stage values that the modes give.

use super::modes::Modes;
use super::ModalSettings;
use crate::hybrid::{HybridSystem, LinearChain, Stats};
use crate::linalg::banded::DenseLu;

/// Diagonal coefficient of the L-stable two-stage SDIRK of order 2.
pub(crate) const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
/// Newton iterations per stage before giving up.
const MAX_NEWTON: usize = 10;

/// Work arrays and counters of the stepper.
pub(crate) struct ModalSdirk<'a, S: HybridSystem> {
    pub sys: &'a S,
    pub stats: Stats,
    pub modes: Modes,
    pos: Vec<usize>,
    vel: Vec<usize>,
    /// State indices of the rest (everything but the chain), and the local
    /// indices of the driven end in it.
    rest: Vec<usize>,
    end: (usize, usize),
    /// The chain's last node.
    last: (usize, usize),
    atol: Vec<f64>,
    rtol: f64,
    newton_tol: f64,
    /// `(value index, row, column)` of the Jacobian entries inside the rest,
    /// and `(value index, row, 0 | 1)` of those in the last node's position
    /// or velocity column.
    jsel: Vec<(usize, usize, usize)>,
    jlast: Vec<(usize, usize, usize)>,
    jvals: Vec<f64>,
    jac: Vec<f64>,
    jl: Vec<[f64; 2]>,
    jac_current: bool,
    lu: DenseLu,
    /// The full state the right-hand side is evaluated on, its derivative.
    yw: Vec<f64>,
    fw: Vec<f64>,
    /// Derivative of the rest at the start of the step.
    f0: Vec<f64>,
    y0: Vec<f64>,
    base: Vec<f64>,
    k1: Vec<f64>,
    z: Vec<f64>,
    res: Vec<f64>,
    mat: Vec<f64>,
}

impl<'a, S: HybridSystem> ModalSdirk<'a, S> {
    pub fn new(sys: &'a S, chain: &LinearChain, settings: &ModalSettings) -> Self {
        let dim = sys.dim();
        let n = chain.pos.len();
        let mut in_chain = vec![false; dim];
        for &i in chain.pos.iter().chain(&chain.vel) {
            in_chain[i] = true;
        }
        let rest: Vec<usize> = (0..dim).filter(|&i| !in_chain[i]).collect();
        let mut local = vec![None; dim];
        for (k, &i) in rest.iter().enumerate() {
            local[i] = Some(k);
        }
        let last = (chain.pos[n - 1], chain.vel[n - 1]);
        let end = (
            local[chain.end.0].expect("the chain's end is outside the chain"),
            local[chain.end.1].expect("the chain's end is outside the chain"),
        );
        let pat = sys.jacobian_pattern();
        let jsel = pat
            .iter()
            .enumerate()
            .filter_map(|(k, &(r, c))| Some((k, local[r]?, local[c]?)))
            .collect();
        let jlast = pat
            .iter()
            .enumerate()
            .filter_map(|(k, &(r, c))| {
                let col = if c == last.0 {
                    0
                } else if c == last.1 {
                    1
                } else {
                    return None;
                };
                Some((k, local[r]?, col))
            })
            .collect();
        let m = rest.len();
        let scales = sys.scales();
        Self {
            sys,
            stats: Stats::default(),
            modes: Modes::new(n, chain.stiffness / chain.mass),
            pos: chain.pos.clone(),
            vel: chain.vel.clone(),
            atol: rest.iter().map(|&i| scales[i] * settings.atol).collect(),
            rtol: settings.rtol,
            newton_tol: settings.newton_tol,
            jsel,
            jlast,
            jvals: vec![0.0; pat.len()],
            jac: vec![0.0; m * m],
            jl: vec![[0.0; 2]; m],
            jac_current: false,
            lu: DenseLu::default(),
            yw: vec![0.0; dim],
            fw: vec![0.0; dim],
            f0: vec![0.0; m],
            y0: vec![0.0; m],
            base: vec![0.0; m],
            k1: vec![0.0; m],
            z: vec![0.0; m],
            res: vec![0.0; m],
            mat: vec![0.0; m * m],
            rest,
            end,
            last,
        }
    }

    /// Prepare a step from `(t, y)`: the modes of the chain (`reload`: from
    /// `y`, after a restart; else they are already there), the derivative of
    /// the rest and the Jacobian.
    pub fn start_step(&mut self, mode: &S::Mode, t: f64, y: &[f64], reload: bool) {
        if reload {
            self.modes.load(y, &self.pos, &self.vel);
        } else {
            self.modes.save();
        }
        self.yw.copy_from_slice(y);
        self.sys.rhs(mode, t, &self.yw, &mut self.fw);
        self.stats.rhs_evals += 1;
        for (k, &i) in self.rest.iter().enumerate() {
            self.f0[k] = self.fw[i];
            self.y0[k] = y[i];
        }
        self.jac_current = false;
    }

    fn refresh_jacobian(&mut self, mode: &S::Mode, t: f64) {
        self.sys.jacobian(mode, t, &self.yw, &mut self.jvals);
        self.stats.jacobian_evals += 1;
        self.jac.fill(0.0);
        self.jl.fill([0.0; 2]);
        let m = self.rest.len();
        for &(k, r, c) in &self.jsel {
            self.jac[r * m + c] += self.jvals[k];
        }
        for &(k, r, c) in &self.jlast {
            self.jl[r][c] += self.jvals[k];
        }
        self.jac_current = true;
    }

    /// Weighted RMS norm of `v` over the rest, weights from `y0`.
    fn norm(&self, v: &[f64]) -> f64 {
        let s: f64 = v
            .iter()
            .zip(&self.y0)
            .zip(&self.atol)
            .map(|((v, y), a)| {
                let w = v / (a + self.rtol * y.abs());
                w * w
            })
            .sum();
        (s / v.len() as f64).sqrt()
    }

    /// Solve the stage `Y = base + gh F(t_s, Y)` with the chain's last node
    /// at `free + c (x_a, v_a, Y_end)`; `Y` in `z`, `F(Y)` in `res`.
    fn stage(
        &mut self,
        mode: &S::Mode,
        t_s: f64,
        gh: f64,
        (free, c): ([f64; 2], [[f64; 4]; 2]),
        start: [f64; 2],
    ) -> bool {
        let m = self.rest.len();
        let (ex, ev) = self.end;
        // Newton matrix I - gh (J_rr + J_r,last d last / d end).
        self.mat.fill(0.0);
        for r in 0..m {
            let row = &mut self.mat[r * m..(r + 1) * m];
            for (a, j) in row.iter_mut().zip(&self.jac[r * m..(r + 1) * m]) {
                *a = -gh * j;
            }
            let [jx, jv] = self.jl[r];
            row[ex] -= gh * (jx * c[0][2] + jv * c[1][2]);
            row[ev] -= gh * (jx * c[0][3] + jv * c[1][3]);
            row[r] += 1.0;
        }
        self.stats.factorisations += 1;
        if self.lu.refactor(m, &self.mat).is_err() {
            return false;
        }
        let mut rate_old = f64::NAN;
        let mut dz_old = f64::NAN;
        for _ in 0..MAX_NEWTON {
            self.stats.newton_iterations += 1;
            let (xe, ve) = (self.z[ex], self.z[ev]);
            let u = [start[0], start[1], xe, ve];
            let dot = |w: &[f64; 4]| w.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>();
            for (k, &i) in self.rest.iter().enumerate() {
                self.yw[i] = self.z[k];
            }
            self.yw[self.last.0] = free[0] + dot(&c[0]);
            self.yw[self.last.1] = free[1] + dot(&c[1]);
            self.sys.rhs(mode, t_s, &self.yw, &mut self.fw);
            self.stats.rhs_evals += 1;
            for (k, &i) in self.rest.iter().enumerate() {
                self.res[k] = self.base[k] + gh * self.fw[i] - self.z[k];
            }
            if self.res.iter().any(|r| !r.is_finite()) {
                break;
            }
            self.lu.solve(&mut self.res);
            let dz = self.norm(&self.res);
            for (z, d) in self.z.iter_mut().zip(&self.res) {
                *z += d;
            }
            let rate = dz / dz_old;
            if dz <= self.newton_tol * 1e-3
                || (rate < 1.0 && rate / (1.0 - rate) * dz <= self.newton_tol)
                || (dz_old.is_nan() && dz <= 0.1 * self.newton_tol)
            {
                // F at the converged stage, for the next stage and the error.
                for (k, &i) in self.rest.iter().enumerate() {
                    self.yw[i] = self.z[k];
                }
                let u = [start[0], start[1], self.z[ex], self.z[ev]];
                let dot = |w: &[f64; 4]| w.iter().zip(&u).map(|(a, b)| a * b).sum::<f64>();
                self.yw[self.last.0] = free[0] + dot(&c[0]);
                self.yw[self.last.1] = free[1] + dot(&c[1]);
                return true;
            }
            if rate > 0.9 && rate_old > 0.9 {
                break;
            }
            rate_old = rate;
            dz_old = dz;
        }
        self.stats.newton_failures += 1;
        false
    }

    /// Take a step of `h` from `(t, y)` (whose modes are the saved ones) into
    /// `out` (the chain's interior too), leaving the modes at its end.
    /// Returns the error norm, or `None` if Newton failed.
    pub fn step(&mut self, mode: &S::Mode, t: f64, y: &[f64], h: f64, out: &mut [f64]) -> Option<f64> {
        if !self.jac_current {
            self.yw.copy_from_slice(y);
            self.refresh_jacobian(mode, t);
        }
        self.modes.restore();
        let (ex, ev) = self.end;
        let gh = GAMMA * h;
        // Stage 1 at gamma h: Y1 = y0 + gh F(Y1).
        let resp = self.modes.end_response(gh);
        self.base.copy_from_slice(&self.y0);
        for ((z, y), f) in self.z.iter_mut().zip(&self.y0).zip(&self.f0) {
            *z = y + gh * f;
        }
        let start = [self.y0[ex], self.y0[ev]];
        if !self.stage(mode, t + gh, gh, resp, start) {
            return None;
        }
        let y1 = [self.z[ex], self.z[ev]];
        self.modes.advance(gh, [start[0], start[1], y1[0], y1[1]]);
        // k1 = F(Y1) = (Y1 - y0) / gh; stage 2 at h:
        // Y2 = y0 + (1 - gamma) h k1 + gh F(Y2).
        for (((k1, z), y), b) in self.k1.iter_mut().zip(&self.z).zip(&self.y0).zip(self.base.iter_mut()) {
            *k1 = (z - y) / gh;
            *b = y + (1.0 - GAMMA) * h * *k1;
        }
        let s2 = h - gh;
        let resp = self.modes.end_response(s2);
        for ((z, b), k1) in self.z.iter_mut().zip(&self.base).zip(&self.k1) {
            *z = b + gh * k1;
        }
        if !self.stage(mode, t + h, gh, resp, y1) {
            return None;
        }
        self.modes.advance(s2, [y1[0], y1[1], self.z[ex], self.z[ev]]);
        // Error: (1 - gamma) h (k1 - k2), k2 = (Y2 - base) / gh.
        for (((r, z), b), k1) in self.res.iter_mut().zip(&self.z).zip(&self.base).zip(&self.k1) {
            *r = (1.0 - GAMMA) * h * (k1 - (z - b) / gh);
        }
        // Filtered through the last Newton matrix, (I - gamma h J)^-1, so that
        // the stiff components' transients do not count as error (as
        // Hairer and Wanner's RADAU5 does).
        self.lu.solve(&mut self.res);
        let err = self.norm(&self.res);
        out.copy_from_slice(&self.yw);
        for (k, &i) in self.rest.iter().enumerate() {
            out[i] = self.z[k];
        }
        self.modes.store(out, &self.pos, &self.vel);
        Some(err)
    }
}
