//! Step-size control and root location by re-stepping, shared by the
//! workspace's one-step implicit methods ([`crate::partitioned`],
//! [`crate::modal`]).

use crate::error::{SolveError, SolveResult};
use crate::hybrid::{locate_root, min_step, underflow_message, HybridSystem, Stats};
use crate::REFUSED_STEP_FACTOR;

/// One attempt of a one-step method.
pub(crate) trait Attempt<S: HybridSystem> {
    /// A step of `h` from `(t, y)` (prepared by the method) into `out`: its
    /// error norm (1 = the tolerance), or `None` if Newton failed.
    fn attempt(
        &mut self,
        mode: &S::Mode,
        t: f64,
        y: &[f64],
        h: f64,
        out: &mut [f64],
    ) -> Option<f64>;
    /// The method's counters.
    fn stats_mut(&mut self) -> &mut Stats;
    /// The system refused the state of the last attempt from `(t, y)`: the
    /// retry should not trust what the refused attempt did (a kept
    /// Jacobian, a first Newton update small in the error norm). Default:
    /// nothing.
    fn refused(&mut self, _mode: &S::Mode, _t: f64) {}
    /// Root location's trial steps begin (`true`) or end. Default: nothing.
    fn locating(&mut self, _on: bool) {}
}

/// Take back half of the last Newton increment `last` from the iterate `x`
/// (and halve `last`), instead of a step that did not contract: near equal
/// port pressures the residual goes like `sign(x) sqrt|x|`, on which whole
/// steps jump from `x` to `-x` while the half step lands on the root (as the
/// NDF's backtrack).
pub(crate) fn take_back_half(x: &mut [f64], last: &mut [f64]) {
    for (x, l) in x.iter_mut().zip(last.iter_mut()) {
        *l *= 0.5;
        *x -= *l;
    }
}

/// The components a one-step method solves for in its dense Newton
/// system: every index of `0..dim` outside `excluded` (`set`), each
/// index's position in it (`local`), and the Jacobian pattern's entries
/// inside it as `(value index, row, column)` in local indices (`entries`).
pub(crate) struct DenseBlock {
    pub set: Vec<usize>,
    pub local: Vec<Option<usize>>,
    pub entries: Vec<(usize, usize, usize)>,
}

impl DenseBlock {
    pub fn new(dim: usize, excluded: &[usize], pattern: &[(usize, usize)]) -> Self {
        let mut out = vec![false; dim];
        for &i in excluded {
            out[i] = true;
        }
        let set: Vec<usize> = (0..dim).filter(|&i| !out[i]).collect();
        let mut local = vec![None; dim];
        for (k, &i) in set.iter().enumerate() {
            local[i] = Some(k);
        }
        let entries = pattern
            .iter()
            .enumerate()
            .filter_map(|(k, &(r, c))| Some((k, local[r]?, local[c]?)))
            .collect();
        Self {
            set,
            local,
            entries,
        }
    }
}

/// The step-size controller: growth `0.9 err^-p` within `[0.2, 4]` after an
/// accepted step, shrinking within `[0.1, 0.5]` after an error-test
/// failure, by 1/4 after a Newton failure (and slow regrowth, 1.25 per step,
/// past that size) and by [`REFUSED_STEP_FACTOR`] when the system refuses
/// the state (and tells the method, [`Attempt::refused`]).
#[derive(Clone, Debug)]
pub(crate) struct Control {
    /// Size of the next attempt, s.
    pub h: f64,
    /// Step cap, s.
    pub h_max: f64,
    /// After a Newton failure the step may regrow only slowly past this.
    pub h_newton: f64,
    /// Size of the last accepted step, s.
    pub h_last: f64,
    /// The run's first step, s (with the time, it sets the smallest step).
    pub h_first: f64,
    /// Exponent `p` of the error norm.
    pub exponent: f64,
    /// Rounding of every step size chosen (the identity, or a ladder).
    pub round: fn(f64) -> f64,
    /// A step that would leave less than `(stretch - 1) h` to the final
    /// time is stretched to it.
    pub stretch: f64,
}

impl Control {
    /// A controller for steps capped at `h_max`, before its first step
    /// ([`Control::start`]).
    pub fn new(h_max: f64, exponent: f64, round: fn(f64) -> f64, stretch: f64) -> Self {
        Self {
            h: 0.0,
            h_max,
            h_newton: f64::INFINITY,
            h_last: 0.0,
            h_first: 0.0,
            exponent,
            round,
            stretch,
        }
    }

    /// The run's first step: `h`, capped and rounded.
    pub fn start(&mut self, h: f64) {
        self.h = (self.round)(h.min(self.h_max));
        self.h_first = self.h;
    }

    /// Bound the next attempt.
    pub fn limit(&mut self, h: f64) {
        self.h = self.h.min((self.round)(h));
    }

    /// Take one step from `(t, y)` with `method`, retrying as the error
    /// test, Newton and the system's state check demand, into `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn step<S: HybridSystem, A: Attempt<S>>(
        &mut self,
        method: &mut A,
        sys: &S,
        mode: &S::Mode,
        (t, y): (f64, &[f64]),
        t_end: f64,
        out: &mut [f64],
    ) -> SolveResult<f64> {
        let p = self.exponent;
        loop {
            let h_try = if t + self.stretch * self.h >= t_end {
                t_end - t
            } else {
                self.h
            };
            let attempt = method.attempt(mode, t, y, h_try, out);
            let refused = match attempt {
                Some(e) if e <= 1.0 => sys.check(mode, t + h_try, out).err(),
                _ => None,
            };
            let err = match (attempt, refused) {
                (Some(e), None) if e <= 1.0 => e,
                (other, refused) => {
                    method.stats_mut().rejected_steps += 1;
                    if refused.is_some() {
                        method.refused(mode, t);
                    }
                    let f = match (other, &refused) {
                        (_, Some(_)) => REFUSED_STEP_FACTOR,
                        (None, None) => 0.25,
                        (Some(e), None) => (0.9 / root(e, p)).clamp(0.1, 0.5),
                    };
                    let why = match (other, refused) {
                        (_, Some(what)) => {
                            format!("the state at t = {:.6e} s was refused: {what}", t + h_try)
                        }
                        (None, None) => "Newton did not converge".into(),
                        (Some(e), None) => format!("the error test failed (error norm {e:.3e})"),
                    };
                    self.h = (self.round)(h_try * f);
                    if other.is_none() {
                        self.h_newton = self.h;
                    }
                    if self.h < min_step(t, self.h_first) {
                        return Err(SolveError::Integrator {
                            t,
                            steps: method.stats_mut().steps,
                            what: underflow_message(self.h, t, self.h_first, Some(&why)),
                            context: sys.describe(mode, t, y),
                        });
                    }
                    continue;
                }
            };
            method.stats_mut().steps += 1;
            let grow = (0.9 / root(err.max(1e-10), p)).clamp(0.2, 4.0);
            self.h = (self.round)((h_try * grow).min(self.h_max).min(self.h_newton));
            self.h_newton *= 1.25;
            self.h_last = h_try;
            return Ok(t + h_try);
        }
    }
}

/// `e^p` (a square root for `p = 1/2`).
fn root(e: f64, p: f64) -> f64 {
    if p == 0.5 {
        e.sqrt()
    } else {
        e.powf(p)
    }
}

/// The first root inside the last step from `(t, y)`, by [`locate_root`] on
/// the fraction of the step, re-taking the step each time, to a bracket of
/// 1e-10; the state there in `out`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate_by_restepping<S: HybridSystem, A: Attempt<S>>(
    method: &mut A,
    sys: &S,
    mode: &S::Mode,
    (t, y): (f64, &[f64]),
    h: f64,
    g_a: &[f64],
    g_b: &[f64],
    out: &mut [f64],
) -> SolveResult<(usize, f64)> {
    let fail = |method: &mut A, theta: f64| SolveError::Integrator {
        t: t + theta * h,
        steps: method.stats_mut().steps,
        what: "the step to a root failed (Newton did not converge)".into(),
        context: sys.describe(mode, t, y),
    };
    method.locating(true);
    let found = locate_root(g_a, g_b, (0.0, 1.0), 1e-10, 60, |theta, g| {
        if method.attempt(mode, t, y, theta * h, out).is_none() {
            return Err(fail(method, theta));
        }
        sys.roots(mode, t + theta * h, out, g);
        method.stats_mut().root_evals += 1;
        Ok(())
    })
    .and_then(
        |(which, hi)| match method.attempt(mode, t, y, hi * h, out) {
            Some(_) => Ok((which, t + hi * h)),
            None => Err(fail(method, hi)),
        },
    );
    method.locating(false);
    found
}
