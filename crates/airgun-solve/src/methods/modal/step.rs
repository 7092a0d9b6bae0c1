//! One step of the modal scheme (see [`crate::modal`]): the rest of the
//! system by the two-stage Radau IIA collocation method (order 3, stage
//! order 2, L-stable, stiffly accurate; nodes `h/3` and `h`), the chain's
//! interior exactly in its modes ([`Modes`]) under the collocation
//! polynomial of the end's position (the quadratic through its values at
//! `0`, `h/3` and `h`), with a simplified Newton iteration on both stages of
//! the rest together in which the chain's last node is the affine function
//! of the end's stage positions that the modes give.

use super::modes::Modes;
use super::ModalSettings;
use crate::hybrid::{HybridSystem, LinearChain, Stats};
use crate::linalg::passive::PassiveLu;
use crate::methods::one_step::{take_back_half, Attempt, DenseBlock};

/// Collocation nodes of the two-stage Radau IIA method.
const C: [f64; 2] = [1.0 / 3.0, 1.0];
/// Its coefficients `a_ij`.
const A: [[f64; 2]; 2] = [[5.0 / 12.0, -1.0 / 12.0], [0.75, 0.25]];
/// `A^-1`: the stage derivatives from the stage increments.
const A_INV: [[f64; 2]; 2] = [[1.5, 0.5], [-4.5, 2.5]];
/// The error estimate `h (f_0 / 2 - 3 k_1 / 4 + k_2 / 4)` (the difference
/// from the order-2 formula `y_0 + h (3 k_1 - f_0) / 2`), filtered through
/// `(I - h J / 3)^-1`.
const E: [f64; 3] = [0.5, -0.75, 0.25];
const FILTER: f64 = 1.0 / 3.0;
/// Newton iterations before giving up.
const MAX_NEWTON: usize = 10;
/// Halvings of a Newton increment that did not contract, per step.
const NEWTON_BACKTRACKS: usize = 2;
/// The Jacobian is kept for the next step when Newton's contraction rate on
/// the step just accepted was at most this (RADAU5's rule, with its 0.001
/// raised: on the benchmark at 40 nodes and rtol 1e-7, 0.1 halves the
/// Jacobians and cuts the factorisations by 40% for 3% more Newton
/// iterations, and the criterion bench `shot40/modal` ran in 11.3-13.6 ms
/// against 15.5-18.2 ms refreshing every step), and with it the
/// factorisation while the step size repeats.
const THETA_REUSE: f64 = 0.1;

/// Work arrays and counters of the stepper.
pub(crate) struct ModalRadau<'a, S: HybridSystem> {
    pub sys: &'a S,
    pub stats: Stats,
    pub modes: Modes,
    pos: Vec<usize>,
    vel: Vec<usize>,
    /// State indices of the rest (everything but the chain), and the local
    /// indices of the driven end's position and velocity in it.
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
    /// The rest's Jacobian (dense, row-major) and its columns of the last
    /// node's position and velocity.
    jac: Vec<f64>,
    jl: Vec<[f64; 2]>,
    /// Factors of the two-stage Newton matrix and of the error filter; the
    /// components no equation reads (the ledger's quadratures) are split
    /// off exactly, so only the rest's coupled block is factorised.
    lu: PassiveLu,
    filter: PassiveLu,
    /// The full state the right-hand side is evaluated on, its derivative.
    yw: Vec<f64>,
    fw: Vec<f64>,
    /// The rest at the start of the step and its derivative there.
    y0: Vec<f64>,
    f0: Vec<f64>,
    /// Both stages (`[Y_1, Y_2]`), their right-hand sides, the Newton update.
    z: Vec<f64>,
    f: Vec<f64>,
    dz: Vec<f64>,
    /// The last Newton increment (for a backtrack).
    dz_last: Vec<f64>,
    err: Vec<f64>,
    /// The two-stage Newton matrix and the filter matrix, assembled.
    mat: Vec<f64>,
    fmat: Vec<f64>,
    /// The full state at the step's start (for a Jacobian refreshed there
    /// after Newton failed with a kept one).
    ystart: Vec<f64>,
    /// The Jacobian was evaluated at this step's start.
    jac_fresh: bool,
    /// The step size the factors are for (`None` after a new Jacobian).
    factored: Option<f64>,
    /// Newton's largest contraction rate on the last step taken.
    theta: f64,
    /// The last accepted step for the predictor: its size, start and first
    /// stage (`None` after a restart).
    prev: Option<(f64, Vec<f64>, Vec<f64>)>,
    /// Size of the last step taken.
    h_last: f64,
    /// The steps are trials of root location.
    pub locating: bool,
    /// This step's attempts follow a refused state
    /// ([`Attempt::refused`]): Newton does not stop after one update.
    strict: bool,
}

/// The last node's position and velocity at the two nodes: the response
/// to the modes' state and the end held at `x_0`, and the responses to the
/// end's stage positions `(X_1, X_2)`.
struct Coupling {
    free: [[f64; 2]; 2],
    /// `d (x_N, v_N)(c_i h) / d X_l`: `[i][0 | 1][l]`.
    d: [[[f64; 2]; 2]; 2],
    /// `(u_0, u_1, u_2)` as `u_0 = x_0` plus these weights of `X_1, X_2`.
    w: [[f64; 2]; 3],
}

impl Coupling {
    /// The quadratic end motion through `x_0`, `X_1`, `X_2`.
    fn motion(&self, x0: f64, x: [f64; 2]) -> [f64; 3] {
        let d = [x[0] - x0, x[1] - x0];
        [
            x0,
            self.w[1][0] * d[0] + self.w[1][1] * d[1],
            self.w[2][0] * d[0] + self.w[2][1] * d[1],
        ]
    }
}

impl<'a, S: HybridSystem> ModalRadau<'a, S> {
    pub fn new(sys: &'a S, chain: &LinearChain, settings: &ModalSettings) -> Self {
        let dim = sys.dim();
        let n = chain.pos.len();
        let pat = sys.jacobian_pattern();
        let excluded: Vec<usize> = chain.pos.iter().chain(&chain.vel).copied().collect();
        let DenseBlock {
            set: rest,
            local,
            entries: jsel,
        } = DenseBlock::new(dim, &excluded, &pat);
        let last = (chain.pos[n - 1], chain.vel[n - 1]);
        let end = (
            local[chain.end.0].expect("the chain's end is outside the chain"),
            local[chain.end.1].expect("the chain's end is outside the chain"),
        );
        let jlast = pat
            .iter()
            .enumerate()
            .filter_map(|(k, &(r, c))| {
                let col = [last.0, last.1].iter().position(|&l| l == c)?;
                Some((k, local[r]?, col))
            })
            .collect();
        let m = rest.len();
        // The rest's components no equation reads: their columns of the
        // Newton matrix and of the filter are unit vectors.
        let mut read = vec![false; dim];
        for &(_, c) in &pat {
            read[c] = true;
        }
        let passive: Vec<usize> = (0..m).filter(|&k| !read[rest[k]]).collect();
        let stage_passive: Vec<usize> = (0..2)
            .flat_map(|i| passive.iter().map(move |&k| i * m + k))
            .collect();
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
            lu: PassiveLu::new(2 * m, &stage_passive),
            filter: PassiveLu::new(m, &passive),
            yw: vec![0.0; dim],
            fw: vec![0.0; dim],
            y0: vec![0.0; m],
            f0: vec![0.0; m],
            z: vec![0.0; 2 * m],
            f: vec![0.0; 2 * m],
            dz: vec![0.0; 2 * m],
            dz_last: vec![0.0; 2 * m],
            err: vec![0.0; m],
            mat: vec![0.0; 4 * m * m],
            fmat: vec![0.0; m * m],
            prev: None,
            ystart: vec![0.0; dim],
            jac_fresh: false,
            factored: None,
            theta: f64::INFINITY,
            h_last: f64::NAN,
            locating: false,
            strict: false,
            rest,
            end,
            last,
        }
    }

    /// Prepare a step from `(t, y)`: the modes of the chain (`reload`: from
    /// `y`, after a restart; else they are already there), the derivative of
    /// the rest and its Jacobian (after a restart, and when Newton contracted
    /// slowly on the last step, [`THETA_REUSE`]; a kept Jacobian with which
    /// Newton fails is refreshed at once, before the step is cut: keeping it
    /// until Newton failed, without that rule, took 25% more steps on the
    /// benchmark at 40 and 4096 elements and rtol 1e-7).
    pub fn start_step(&mut self, mode: &S::Mode, t: f64, y: &[f64], reload: bool) {
        let m = self.rest.len();
        if reload {
            self.modes.load(y, &self.pos, &self.vel);
            self.prev = None;
        } else {
            self.modes.save();
            // The step just accepted was the last one taken.
            let (mut a, mut b) = self
                .prev
                .take()
                .map_or((vec![0.0; m], vec![0.0; m]), |(_, a, b)| (a, b));
            a.copy_from_slice(&self.y0);
            b.copy_from_slice(&self.z[..m]);
            self.prev = Some((self.h_last, a, b));
        }
        self.ystart.copy_from_slice(y);
        self.yw.copy_from_slice(y);
        self.sys
            .rhs_outside_chain(mode, t, &self.ystart, &mut self.fw);
        self.stats.rhs_evals += 1;
        for (k, &i) in self.rest.iter().enumerate() {
            self.f0[k] = self.fw[i];
            self.y0[k] = y[i];
        }
        self.jac_fresh = false;
        self.strict = false;
        if reload || self.theta > THETA_REUSE {
            self.refresh_jacobian(mode, t);
        }
    }

    /// The Jacobian at the step's start (`ystart`).
    fn refresh_jacobian(&mut self, mode: &S::Mode, t: f64) {
        self.jac_fresh = true;
        self.factored = None;
        self.sys.jacobian(mode, t, &self.ystart, &mut self.jvals);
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
    }

    /// Weighted RMS norm of `v` (one or both stages) over the rest, weights
    /// from `y0`.
    fn norm(&self, v: &[f64]) -> f64 {
        let m = self.rest.len();
        let s: f64 = v
            .iter()
            .enumerate()
            .map(|(k, v)| {
                let w = v / (self.atol[k % m] + self.rtol * self.y0[k % m].abs());
                w * w
            })
            .sum();
        (s / v.len() as f64).sqrt()
    }

    /// The chain's reaction at both nodes for a step of `h` from an end at
    /// `x0`.
    fn coupling(&mut self, h: f64, x0: f64) -> Coupling {
        // u_1 = (9 d_1 - d_2) / (2 h), u_2 = (3 d_2 - 9 d_1) / (2 h^2), with
        // d_l = X_l - x_0.
        let w = [
            [0.0, 0.0],
            [4.5 / h, -0.5 / h],
            [-4.5 / (h * h), 1.5 / (h * h)],
        ];
        let mut free = [[0.0; 2]; 2];
        let mut d = [[[0.0; 2]; 2]; 2];
        for (i, c) in C.iter().enumerate() {
            let (fr, r) = self.modes.end_response(c * h);
            for q in 0..2 {
                free[i][q] = fr[q] + r[q][0] * x0;
                for l in 0..2 {
                    d[i][q][l] = r[q][1] * w[1][l] + r[q][2] * w[2][l];
                }
            }
        }
        Coupling { free, d, w }
    }

    /// Evaluate both stages' right-hand sides at `z` into `f`, with the last
    /// node from the modes' response to the end motion through them.
    fn stage_rhs(&mut self, mode: &S::Mode, t: f64, h: f64, cp: &Coupling) {
        let m = self.rest.len();
        let ex = self.end.0;
        let x = [self.z[ex], self.z[m + ex]];
        let x0 = self.y0[ex];
        let d = [x[0] - x0, x[1] - x0];
        for (i, c) in C.iter().enumerate() {
            for (k, &g) in self.rest.iter().enumerate() {
                self.yw[g] = self.z[i * m + k];
            }
            let at = |q: usize| cp.free[i][q] + cp.d[i][q][0] * d[0] + cp.d[i][q][1] * d[1];
            self.yw[self.last.0] = at(0);
            self.yw[self.last.1] = at(1);
            self.sys
                .rhs_outside_chain(mode, t + c * h, &self.yw, &mut self.fw);
            self.stats.rhs_evals += 1;
            for (k, &g) in self.rest.iter().enumerate() {
                self.f[i * m + k] = self.fw[g];
            }
        }
    }

    /// Factorise the Newton matrix `I - h (A (x) J_eff)` of both stages and
    /// the error filter for steps of `h` (recorded in `factored`).
    // Stage and row indices as in `a_ij`.
    #[allow(clippy::needless_range_loop)]
    fn factor(&mut self, h: f64, cp: &Coupling) -> bool {
        let m = self.rest.len();
        let mm = 2 * m;
        let ex = self.end.0;
        self.mat.fill(0.0);
        for i in 0..2 {
            for l in 0..2 {
                for r in 0..m {
                    let row =
                        &mut self.mat[(i * m + r) * mm + l * m..(i * m + r) * mm + (l + 1) * m];
                    // d F_j / d Y_l = delta_jl J + J_last d last(c_j h) / d X_l e_ex.
                    for j in 0..2 {
                        let a = h * A[i][j];
                        if j == l {
                            for (x, jv) in row.iter_mut().zip(&self.jac[r * m..(r + 1) * m]) {
                                *x -= a * jv;
                            }
                        }
                        let [jx, jv] = self.jl[r];
                        row[ex] -= a * (jx * cp.d[j][0][l] + jv * cp.d[j][1][l]);
                    }
                }
            }
        }
        for k in 0..mm {
            self.mat[k * mm + k] += 1.0;
        }
        self.stats.factorisations += 1;
        if self.lu.refactor(&self.mat).is_err() {
            self.factored = None;
            return false;
        }
        // The error filter I - h J_eff / 3 with the end's reaction at h.
        let fm = &mut self.fmat;
        for r in 0..m {
            for c in 0..m {
                fm[r * m + c] = -FILTER * h * self.jac[r * m + c];
            }
            let [jx, jv] = self.jl[r];
            fm[r * m + ex] -= FILTER * h * (jx * cp.d[1][0][1] + jv * cp.d[1][1][1]);
            fm[r * m + r] += 1.0;
        }
        let ok = self.filter.refactor(&self.fmat).is_ok();
        self.factored = ok.then_some(h);
        ok
    }

    /// Newton's starting stages: the last step's collocation polynomial
    /// (through its start, first stage and end) extrapolated to `c_i h`
    /// (`extrapolate`, and not after a restart), else an Euler step.
    fn predict(&mut self, h: f64, extrapolate: bool) {
        let m = self.rest.len();
        match self.prev.as_ref().filter(|_| extrapolate) {
            Some((hp, a, b)) => {
                for (i, c) in C.iter().enumerate() {
                    let tau = hp + c * h;
                    let l0 = (tau - hp / 3.0) * (tau - hp) * 3.0 / (hp * hp);
                    let l1 = -tau * (tau - hp) * 4.5 / (hp * hp);
                    let l2 = tau * (tau - hp / 3.0) * 1.5 / (hp * hp);
                    for k in 0..m {
                        self.z[i * m + k] = l0 * a[k] + l1 * b[k] + l2 * self.y0[k];
                    }
                }
            }
            None => {
                for (i, c) in C.iter().enumerate() {
                    for k in 0..m {
                        self.z[i * m + k] = self.y0[k] + c * h * self.f0[k];
                    }
                }
            }
        }
    }

    /// Simplified Newton iterations on both stages from `z`; on convergence,
    /// the largest contraction rate seen (0 if it converged at once).
    // Stage and row indices as in `a_ij`.
    #[allow(clippy::needless_range_loop)]
    fn newton(&mut self, mode: &S::Mode, t: f64, h: f64, cp: &Coupling) -> Option<f64> {
        let m = self.rest.len();
        let mut converged = None;
        let mut theta: f64 = 0.0;
        let mut dz_old = f64::NAN;
        let (mut it, mut backtracks) = (0, 0);
        while it < MAX_NEWTON + 2 * backtracks {
            it += 1;
            self.stats.newton_iterations += 1;
            self.stage_rhs(mode, t, h, cp);
            for i in 0..2 {
                for k in 0..m {
                    let af = h * (A[i][0] * self.f[k] + A[i][1] * self.f[m + k]);
                    self.dz[i * m + k] = self.y0[k] + af - self.z[i * m + k];
                }
            }
            if self.dz.iter().any(|r| !r.is_finite()) {
                break;
            }
            self.lu.solve(&mut self.dz);
            let dz = self.norm(&self.dz);
            if dz >= dz_old && backtracks < NEWTON_BACKTRACKS {
                backtracks += 1;
                take_back_half(&mut self.z, &mut self.dz_last);
                dz_old = f64::NAN;
                continue;
            }
            for (z, d) in self.z.iter_mut().zip(&self.dz) {
                *z += d;
            }
            std::mem::swap(&mut self.dz, &mut self.dz_last);
            let rate = dz / dz_old;
            if rate.is_finite() {
                theta = theta.max(rate);
            }
            if dz <= 1e-3 * self.newton_tol
                || (rate < 1.0 && rate / (1.0 - rate) * dz <= self.newton_tol)
                || (!self.strict && dz_old.is_nan() && dz <= 0.1 * self.newton_tol)
            {
                converged = Some(theta);
                break;
            }
            if rate > 0.9 {
                break;
            }
            dz_old = dz;
        }
        converged
    }
}

impl<S: HybridSystem> Attempt<S> for ModalRadau<'_, S> {
    /// Take a step of `h` from the start set by [`ModalRadau::start_step`] at `t` into
    /// `out` (the chain's interior too), leaving the modes at its end.
    /// Returns the error norm, or `None` if Newton failed.
    // Stage and row indices as in `a_ij`.
    #[allow(clippy::needless_range_loop)]
    fn attempt(
        &mut self,
        mode: &S::Mode,
        t: f64,
        _: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Option<f64> {
        self.modes.restore();
        let m = self.rest.len();
        let cp = self.coupling(h, self.y0[self.end.0]);
        if self.factored != Some(h) && !self.factor(h, &cp) {
            return None;
        }
        self.h_last = h;
        // Newton from the extrapolated collocation polynomial; if that fails
        // with a kept Jacobian, once more with a fresh one; for the trial
        // steps of root location, which must not fail, once more from an
        // Euler step if that fails (the extrapolation is poor for steps much
        // shorter than the last).
        self.predict(h, true);
        let mut converged = self.newton(mode, t, h, &cp);
        if converged.is_none() && !self.jac_fresh {
            self.stats.newton_failures += 1;
            self.refresh_jacobian(mode, t);
            if !self.factor(h, &cp) {
                return None;
            }
            self.predict(h, true);
            converged = self.newton(mode, t, h, &cp);
        }
        if converged.is_none() && self.prev.is_some() && self.locating {
            self.stats.newton_failures += 1;
            self.predict(h, false);
            converged = self.newton(mode, t, h, &cp);
        }
        let Some(theta) = converged else {
            self.stats.newton_failures += 1;
            return None;
        };
        self.theta = theta;
        // Stage derivatives from the increments (k = A^-1 (Y - y0) / h), the
        // filtered error estimate.
        for k in 0..m {
            let d = [self.z[k] - self.y0[k], self.z[m + k] - self.y0[k]];
            let k1 = (A_INV[0][0] * d[0] + A_INV[0][1] * d[1]) / h;
            let k2 = (A_INV[1][0] * d[0] + A_INV[1][1] * d[1]) / h;
            self.err[k] = h * (E[0] * self.f0[k] + E[1] * k1 + E[2] * k2);
        }
        self.filter.solve(&mut self.err);
        // The chain under the final end motion, the state at the step's end.
        let ex = self.end.0;
        let u = cp.motion(self.y0[ex], [self.z[ex], self.z[m + ex]]);
        let err = self.norm(&self.err);
        self.modes.advance(h, u);
        // The rest and the chain are the whole state.
        for (k, &i) in self.rest.iter().enumerate() {
            out[i] = self.z[m + k];
        }
        self.modes.store(out, &self.pos, &self.vel);
        Some(err)
    }

    fn stats_mut(&mut self) -> &mut Stats {
        &mut self.stats
    }

    fn locating(&mut self, on: bool) {
        self.locating = on;
    }

    /// The retry after a refused state takes a Jacobian at the step's start
    /// (if it was kept) and does not let Newton stop on a first update
    /// below a tenth of its tolerance: a component far below its absolute tolerance (the chamber's
    /// gas with the piston at the wall, whose content is 1e-3 of its scale)
    /// can pass the first update's test with a negative value that one more
    /// iteration corrects. On campaign gun 222 at 40 elements and rtol 1e-2,
    /// without this, 1.55 million steps (3.1 million rejected, 127 s); with
    /// it, 15,713 steps (0.14 s).
    fn refused(&mut self, mode: &S::Mode, t: f64) {
        if !self.jac_fresh {
            self.refresh_jacobian(mode, t);
        }
        self.strict = true;
    }
}
