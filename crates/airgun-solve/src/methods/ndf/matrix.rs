//! The Newton matrix `I - c J` of the NDF step and its policy: the
//! Jacobian's values, the full factors ([`ReducedFactor`]) or the partial
//! ones that leave a non-stiff block's couplings out ([`PartialFactor`]),
//! and when each is renewed.

use crate::hybrid::NonStiffBlock;
use crate::linalg::partial::PartialFactor;
use crate::linalg::reduced::ReducedFactor;

/// Refactorise when `c = h / alpha` has moved by more than this fraction ...
const LU_C_CHANGE: f64 = 0.3;
/// ... or after this many steps (CVODE: 20) ...
const LU_MAX_AGE: usize = 20;
/// ... and re-evaluate the Jacobian first once it is this many steps old (CVODE: 50).
pub(super) const JAC_MAX_AGE: usize = 50;

/// The Newton matrix with its factors and ages.
pub(super) struct NewtonMatrix {
    n: usize,
    /// The Jacobian's values in the system's pattern order.
    pub jv: Vec<f64>,
    /// The Jacobian was evaluated in the current step.
    pub jac_current: bool,
    /// The stored Jacobian must be evaluated again before the next
    /// factorisation: it failed to factorise (a non-finite value, from a
    /// state outside the domain) or full Newton left it at a rejected
    /// iterate.
    pub renew: bool,
    /// Newton contraction rate carried between corrector solves (CVODE's
    /// `crate`), reset to 1 with each new matrix.
    pub rate_est: f64,
    /// Accepted steps since the Jacobian and since the factorisation.
    pub jac_age: usize,
    pub lu_age: usize,
    /// The full Newton matrix's factors, planned when first needed (with a
    /// partial matrix they may never be).
    lu: Option<ReducedFactor>,
    /// The Newton matrix's pattern (the system's, then the diagonal).
    pattern: Vec<(usize, usize)>,
    /// The Newton matrix without the non-stiff block's couplings, with the
    /// block's `omega_max`; used while `c omega_max <= partial_rate`.
    partial: Option<(PartialFactor, f64)>,
    partial_rate: f64,
    /// The current factors are the partial ones.
    pub use_partial: bool,
    /// Factorise the full matrix for the rest of this step (the partial one
    /// did not converge).
    pub force_full: bool,
    /// The `c` of the current factors (NaN: none valid).
    pub lu_c: f64,
    /// Values of `I - c J` in the pattern order.
    vals: Vec<f64>,
}

impl NewtonMatrix {
    /// The matrix of an `n`-component system with Jacobian pattern
    /// `pattern`; partial factors for `block` while `c omega_max <=
    /// partial_rate` (0 disables them).
    pub fn new(
        n: usize,
        mut pattern: Vec<(usize, usize)>,
        block: Option<NonStiffBlock>,
        partial_rate: f64,
    ) -> Self {
        let np = pattern.len();
        pattern.extend((0..n).map(|i| (i, i)));
        let partial = block
            .filter(|b| partial_rate > 0.0 && !b.components.is_empty())
            .map(|b| (PartialFactor::plan(n, &pattern, &b.components), b.omega_max));
        let mut vals = vec![0.0; np + n];
        vals[np..].fill(1.0);
        Self {
            n,
            jv: vec![0.0; np],
            jac_current: false,
            renew: false,
            rate_est: 1.0,
            jac_age: 0,
            lu_age: 0,
            lu: None,
            partial,
            pattern,
            partial_rate,
            use_partial: false,
            force_full: false,
            lu_c: f64::NAN,
            vals,
        }
    }

    /// Whether the factors must be renewed for `c`: none valid, `c` moved by
    /// more than [`LU_C_CHANGE`], or older than [`LU_MAX_AGE`] steps.
    #[inline(always)]
    pub fn stale(&self, c: f64) -> bool {
        !(self.lu_c.is_finite()
            && (c / self.lu_c - 1.0).abs() <= LU_C_CHANGE
            && self.lu_age < LU_MAX_AGE)
    }

    pub fn refactor(&mut self, c: f64) -> bool {
        let np = self.jv.len();
        for (v, &j) in self.vals[..np].iter_mut().zip(&self.jv) {
            *v = -c * j;
        }
        self.lu_age = 0;
        self.rate_est = 1.0;
        let rate = self.partial_rate;
        let force_full = self.force_full;
        let ok = match self.partial.as_mut() {
            Some((pf, omega)) if !force_full && c * *omega <= rate => {
                self.use_partial = true;
                pf.factor(&self.vals).is_ok()
            }
            _ => {
                self.use_partial = false;
                let (n, pattern) = (self.n, &self.pattern);
                self.lu
                    .get_or_insert_with(|| ReducedFactor::plan(n, pattern))
                    .factor(&self.vals)
                    .is_ok()
            }
        };
        self.lu_c = if ok { c } else { f64::NAN };
        self.renew |= !ok;
        ok
    }

    /// The contraction rate the partial matrix is known to have at `c`
    /// (0 with the full matrix).
    pub fn partial_floor(&self, c: f64) -> f64 {
        match &self.partial {
            Some((_, omega)) if self.use_partial => c * omega,
            _ => 0.0,
        }
    }

    /// Solve with the current factors.
    #[inline(always)]
    pub fn solve(&self, b: &mut [f64]) {
        match &self.partial {
            Some((pf, _)) if self.use_partial => pf.solve(b),
            _ => self
                .lu
                .as_ref()
                .expect("full factors exist once used")
                .solve(b),
        }
    }
}
