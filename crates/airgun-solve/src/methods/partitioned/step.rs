//! One step of the partitioned Verlet / SDIRK2 scheme (see
//! [`crate::partitioned`]) with its modified-Newton solver.

use super::PartitionedSettings;
use crate::hybrid::{HybridSystem, Partition, Stats};
use crate::linalg::banded::DenseLu;
use crate::methods::one_step::{take_back_half, Attempt, DenseBlock};

/// Diagonal coefficient of the L-stable two-stage SDIRK of order 2.
const GAMMA: f64 = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
/// Newton iterations per stage before giving up.
const MAX_NEWTON: usize = 10;
/// Newton stops when the weighted update falls below this fraction of the
/// error tolerance.
const NEWTON_TOL: f64 = 0.03;
/// Halvings of a Newton increment that did not contract, per stage.
const NEWTON_BACKTRACKS: usize = 2;
/// Iterations of the full-Newton rescue.
const FULL_NEWTON_MAXITER: usize = 8;
/// Halvings of an increment in the full-Newton rescue.
const FULL_NEWTON_HALVINGS: usize = 4;

/// Where Newton starts for a stage.
#[derive(Clone, Copy)]
enum Guess {
    /// The last accepted step's final stage derivative (which satisfies
    /// that stage's equation, where the derivative at the start of the step
    /// carries the stiff components' Newton residual magnified by their
    /// eigenvalues), or after an event the derivative at the start.
    StartDerivative,
    /// The first stage's derivative.
    FirstStage,
}

/// Work arrays and counters of the stepper.
pub(crate) struct VerletSdirk<'a, S: HybridSystem> {
    pub sys: &'a S,
    pub stats: Stats,
    pos: Vec<usize>,
    vel: Vec<usize>,
    imp: Vec<usize>,
    mon_imp: Vec<usize>,
    mon_vel: Vec<usize>,
    atol: Vec<f64>,
    rtol: f64,
    /// `(value index, row, column)` of the Jacobian entries inside the implicit block.
    jsel: Vec<(usize, usize, usize)>,
    jvals: Vec<f64>,
    jac: Vec<f64>,
    jac_ok: bool,
    jac_current: bool,
    lu: Option<(f64, DenseLu)>,
    f0: Vec<f64>,
    f1: Vec<f64>,
    ys: Vec<f64>,
    g0: Vec<f64>,
    base: Vec<f64>,
    k1: Vec<f64>,
    k2: Vec<f64>,
    res: Vec<f64>,
    /// The previous step's last stage derivative, and whether it is valid.
    k_start: Vec<f64>,
    carried: bool,
    /// Root location's trial steps are being taken.
    locating: bool,
    /// The last Newton increment (for a backtrack).
    last: Vec<f64>,
    vh: Vec<f64>,
}

impl<'a, S: HybridSystem> VerletSdirk<'a, S> {
    pub fn new(sys: &'a S, part: &Partition, settings: &PartitionedSettings) -> Self {
        let dim = sys.dim();
        let (pos, vel): (Vec<usize>, Vec<usize>) = part.pairs.iter().copied().unzip();
        let pat = sys.jacobian_pattern();
        let excluded: Vec<usize> = pos.iter().chain(&vel).copied().collect();
        let block = DenseBlock::new(dim, &excluded, &pat);
        let (imp, jsel) = (block.set, block.entries);
        let watched = |i: &usize| settings.monitor_all || !part.unmonitored.contains(i);
        let mon_imp = (0..imp.len()).filter(|k| watched(&imp[*k])).collect();
        let mon_vel = (0..vel.len()).filter(|k| watched(&vel[*k])).collect();
        let m = imp.len();
        Self {
            sys,
            stats: Stats::default(),
            atol: sys.scales().iter().map(|s| s * settings.atol).collect(),
            rtol: settings.rtol,
            jsel,
            jvals: vec![0.0; pat.len()],
            jac: vec![0.0; m * m],
            jac_ok: false,
            jac_current: false,
            lu: None,
            f0: vec![0.0; dim],
            f1: vec![0.0; dim],
            ys: vec![0.0; dim],
            g0: vec![0.0; m],
            base: vec![0.0; m],
            k1: vec![0.0; m],
            k2: vec![0.0; m],
            res: vec![0.0; m],
            last: vec![0.0; m],
            k_start: vec![0.0; m],
            carried: false,
            locating: false,
            vh: vec![0.0; vel.len()],
            mon_imp,
            mon_vel,
            pos,
            vel,
            imp,
        }
    }

    /// The Jacobian no longer describes the state (after an event).
    pub fn jacobian_stale(&mut self) {
        self.jac_ok = false;
    }

    /// Prepare a step from `(t, y)`: the derivative there.
    pub fn start_step(&mut self, mode: &S::Mode, t: f64, y: &[f64]) {
        self.sys.rhs(mode, t, y, &mut self.f0);
        self.stats.rhs_evals += 1;
        self.jac_current = false;
    }

    /// The step ending at the new start was accepted: its last stage
    /// derivative starts the next step's Newton iterations.
    pub fn carry_last_stage(&mut self) {
        self.k_start.copy_from_slice(&self.k2);
        self.carried = true;
    }

    /// After an event: the next step starts Newton from the derivative.
    pub fn drop_last_stage(&mut self) {
        self.carried = false;
    }

    fn refresh_jacobian(&mut self, mode: &S::Mode, t: f64, y: &[f64]) {
        self.sys.jacobian(mode, t, y, &mut self.jvals);
        self.stats.jacobian_evals += 1;
        self.jac.fill(0.0);
        let m = self.imp.len();
        for &(k, r, c) in &self.jsel {
            self.jac[r * m + c] += self.jvals[k];
        }
        self.jac_ok = true;
        self.jac_current = true;
        self.lu = None;
    }

    /// Factorise `I - gamma h J` unless the current factors are for `gh`.
    fn factor(&mut self, gh: f64) -> bool {
        if matches!(self.lu, Some((g, _)) if g == gh) {
            return true;
        }
        let m = self.imp.len();
        let mut a: Vec<f64> = self.jac.iter().map(|v| -gh * v).collect();
        for i in 0..m {
            a[i * m + i] += 1.0;
        }
        self.stats.factorisations += 1;
        match DenseLu::factor(m, a) {
            Ok(lu) => {
                self.lu = Some((gh, lu));
                true
            }
            Err(_) => false,
        }
    }

    /// Newton's starting value for a stage.
    fn guess(&self, k: &mut [f64], from: Guess) {
        match from {
            Guess::StartDerivative if self.carried => k.copy_from_slice(&self.k_start),
            Guess::StartDerivative => {
                for (k, &i) in k.iter_mut().zip(&self.imp) {
                    *k = self.f0[i];
                }
            }
            Guess::FirstStage => k.copy_from_slice(&self.k1),
        }
    }

    /// Solve a stage from `from` by modified Newton; if that fails with a
    /// Jacobian from an earlier step, once more with a fresh one; then by
    /// damped full Newton ([`VerletSdirk::stage_full`]).
    #[allow(clippy::too_many_arguments)]
    fn solve_stage(
        &mut self,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        c: f64,
        h: f64,
        k: &mut [f64],
        from: Guess,
    ) -> bool {
        self.guess(k, from);
        if self.stage(mode, t, y, c, h, k) {
            return true;
        }
        if !self.jac_current {
            self.refresh_jacobian(mode, t, y);
            self.guess(k, from);
            if self.stage(mode, t, y, c, h, k) {
                return true;
            }
        }
        self.stage_full(mode, t, y, c, h, k, from)
    }

    /// The stage state's mechanical part: positions on the drift line at
    /// `c h`, velocities at the half step. Every component is a pair member
    /// or implicit, so no full copy is needed.
    fn place_mechanics(&mut self, y: &[f64], c: f64, h: f64) {
        let ys = &mut self.ys[..];
        for ((&p, &v), &vh) in self.pos.iter().zip(&self.vel).zip(&self.vh) {
            ys[p] = y[p] + c * h * vh;
            ys[v] = vh;
        }
    }

    /// The stage state's implicit part, `base + gamma h k`.
    fn place_implicit(&mut self, gh: f64, k: &[f64]) {
        for (q, &i) in self.imp.iter().enumerate() {
            self.ys[i] = self.base[q] + gh * k[q];
        }
    }

    /// The stage's weighted residual solve at `k` into `self.res`: the
    /// Newton increment with the current factors, and its norm.
    fn increment(&mut self, mode: &S::Mode, ts: f64, gh: f64, k: &[f64]) -> f64 {
        self.place_implicit(gh, k);
        self.sys.rhs_implicit_part(mode, ts, &self.ys, &mut self.f1);
        self.stats.rhs_evals += 1;
        self.stats.newton_iterations += 1;
        for (q, &i) in self.imp.iter().enumerate() {
            self.res[q] = self.f1[i] - k[q];
        }
        if let Some((_, lu)) = &self.lu {
            lu.solve(&mut self.res);
        }
        let mut d: f64 = 0.0;
        for (q, &i) in self.imp.iter().enumerate() {
            let w = self.atol[i] + self.rtol * self.base[q].abs();
            d = d.max((gh * self.res[q]).abs() / w);
        }
        d
    }

    /// The rescue when modified Newton fails with a fresh Jacobian: full
    /// Newton (the Jacobian at every iterate), damped by Deuflhard's natural
    /// monotonicity test (an increment is taken whole only if the simplified
    /// increment at the new point is smaller; otherwise halved, at most
    /// [`FULL_NEWTON_HALVINGS`] times), as the NDF's. The stage's slope at
    /// the start of the step is not its slope at the solution near a kink of
    /// the right-hand side (the port law near equal pressures).
    #[allow(clippy::too_many_arguments)]
    fn stage_full(
        &mut self,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        c: f64,
        h: f64,
        k: &mut [f64],
        from: Guess,
    ) -> bool {
        let (gh, ts) = (GAMMA * h, t + c * h);
        self.place_mechanics(y, c, h);
        self.guess(k, from);
        let mut trial = vec![0.0; k.len()];
        for _ in 0..FULL_NEWTON_MAXITER {
            self.place_implicit(gh, k);
            let ys = std::mem::take(&mut self.ys);
            self.refresh_jacobian(mode, ts, &ys);
            self.ys = ys;
            if !self.factor(gh) {
                break;
            }
            let d = self.increment(mode, ts, gh, k);
            if !d.is_finite() {
                break;
            }
            if d <= NEWTON_TOL {
                for (k, r) in k.iter_mut().zip(&self.res) {
                    *k += r;
                }
                self.place_implicit(gh, k);
                return true;
            }
            // The full increment, kept while the trials overwrite `res`.
            std::mem::swap(&mut self.last, &mut self.res);
            let mut lambda = 1.0;
            let mut taken = false;
            for _ in 0..=FULL_NEWTON_HALVINGS {
                for ((t, k), s) in trial.iter_mut().zip(k.iter()).zip(&self.last) {
                    *t = k + lambda * s;
                }
                let d_bar = self.increment(mode, ts, gh, &trial);
                if d_bar.is_finite() && d_bar <= (1.0 - 0.5 * lambda) * d {
                    k.copy_from_slice(&trial);
                    taken = true;
                    break;
                }
                lambda *= 0.5;
            }
            if !taken {
                break;
            }
        }
        self.stats.newton_failures += 1;
        false
    }

    /// Solve stage `k = f(t + c h, mech(c h), base + gamma h k)` by modified
    /// Newton, leaving the stage state in `self.ys`.
    fn stage(&mut self, mode: &S::Mode, t: f64, y: &[f64], c: f64, h: f64, k: &mut [f64]) -> bool {
        let gh = GAMMA * h;
        if !self.factor(gh) {
            return false;
        }
        self.place_mechanics(y, c, h);
        let ts = t + c * h;
        let mut prev = f64::NAN;
        let (mut it, mut backtracks) = (0, 0);
        while it < MAX_NEWTON + 2 * backtracks {
            it += 1;
            let d = self.increment(mode, ts, gh, k);
            if !d.is_finite() {
                break;
            }
            if d >= prev && backtracks < NEWTON_BACKTRACKS {
                backtracks += 1;
                take_back_half(k, &mut self.last);
                prev = f64::NAN;
                continue;
            }
            for (k, r) in k.iter_mut().zip(&self.res) {
                *k += r;
            }
            std::mem::swap(&mut self.last, &mut self.res);
            // Converged when the remaining error, estimated from the
            // contraction rate as `rate / (1 - rate) d`, is below the
            // tolerance (Hairer and Wanner's test); a first update must be
            // ten times smaller, having no rate yet.
            let rate = d / prev;
            if d <= 1e-3 * NEWTON_TOL
                || (rate < 1.0 && rate / (1.0 - rate) * d <= NEWTON_TOL)
                || (prev.is_nan() && d <= 0.1 * NEWTON_TOL)
            {
                self.place_implicit(gh, k);
                return true;
            }
            if rate > 0.9 {
                break;
            }
            prev = d;
        }
        self.stats.newton_failures += 1;
        false
    }
}

impl<S: HybridSystem> VerletSdirk<'_, S> {
    /// Take one step of size `h` from `(t, y)` (after [`VerletSdirk::start_step`]
    /// at that point) into `out`. Returns the weighted error estimate, or
    /// `None` if Newton failed.
    fn try_step(
        &mut self,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Option<f64> {
        let f0 = &self.f0[..];
        for (vh, &v) in self.vh.iter_mut().zip(&self.vel) {
            *vh = y[v] + 0.5 * h * f0[v];
        }
        for (k, &i) in self.imp.iter().enumerate() {
            self.g0[k] = y[i];
        }
        if !self.jac_ok {
            self.refresh_jacobian(mode, t, y);
        }
        // Stage 1 at t + gamma h, from the derivative at the start.
        self.base.copy_from_slice(&self.g0);
        let mut k1 = std::mem::take(&mut self.k1);
        let ok = self.solve_stage(mode, t, y, GAMMA, h, &mut k1, Guess::StartDerivative);
        self.k1 = k1;
        if !ok {
            return None;
        }
        // Stage 2 at t + h, from the first stage.
        for k in 0..self.imp.len() {
            self.base[k] = self.g0[k] + (1.0 - GAMMA) * h * self.k1[k];
        }
        let mut k2 = std::mem::take(&mut self.k2);
        let ok = self.solve_stage(mode, t, y, 1.0, h, &mut k2, Guess::FirstStage);
        self.k2 = k2;
        if !ok {
            return None;
        }
        // Final kick with the velocity extrapolated to the end of the step.
        out.copy_from_slice(&self.ys);
        for (&vh, &v) in self.vh.iter().zip(&self.vel) {
            out[v] = 2.0 * vh - y[v];
        }
        self.sys.rhs(mode, t + h, out, &mut self.f1);
        self.stats.rhs_evals += 1;
        let f1 = &self.f1[..];
        for (&vh, &v) in self.vh.iter().zip(&self.vel) {
            out[v] = vh + 0.5 * h * f1[v];
        }
        let w = |i: usize, out: &[f64]| self.atol[i] + self.rtol * y[i].abs().max(out[i].abs());
        let mut err: f64 = 0.0;
        // The implicit set's estimate, filtered by `(I - gamma h J)^-1` so
        // that its stiff components (where `h (k1 - k2)` magnifies the Newton
        // residual by `h |lambda|`) are damped as the method damps them
        // (the device of Hairer and Wanner's RADAU5).
        for (q, r) in self.res.iter_mut().enumerate() {
            *r = (1.0 - GAMMA) * h * (self.k1[q] - self.k2[q]);
        }
        if let Some((_, lu)) = &self.lu {
            lu.solve(&mut self.res);
        }
        for &k in &self.mon_imp {
            let i = self.imp[k];
            let e = self.res[k];
            err = err.max(e.abs() / w(i, out));
        }
        for &j in &self.mon_vel {
            let v = self.vel[j];
            let e = 0.5 * h * (self.f1[v] - self.f0[v]);
            err = err.max(e.abs() / w(v, out));
        }
        err.is_finite().then_some(err)
    }
}

impl<S: HybridSystem> Attempt<S> for VerletSdirk<'_, S> {
    /// [`VerletSdirk::try_step`]; a trial step of root location whose
    /// Newton iterations fail from the carried stage derivative is retried
    /// from the derivative at the start (its size differs from the step's
    /// that carried it).
    fn attempt(
        &mut self,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Option<f64> {
        let first = self.try_step(mode, t, y, h, out);
        if first.is_some() || !(self.locating && self.carried) {
            return first;
        }
        self.carried = false;
        let second = self.try_step(mode, t, y, h, out);
        self.carried = true;
        second
    }

    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }

    fn locating(&mut self, on: bool) {
        self.locating = on;
    }
}
