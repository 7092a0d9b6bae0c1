//! An estimate of the spectral radius of `df/dy`, the largest `|lambda|`
//! that bounds an explicit method's stable step (`h |lambda|` within the
//! method's stability region), by power iteration on the system's analytic
//! Jacobian with a final two-dimensional Ritz step: the dominant
//! eigenvalues of the airgun's gas are a complex pair, on which the plain
//! power iteration's growth factor oscillates (by a factor of 3 between
//! estimates on the benchmark at rtol 1e-3).

use crate::hybrid::HybridSystem;

/// Power iterations of one estimate (the vector of the last estimate is
/// the start of the next, so they refine it as the run goes on), before the
/// two products of the Ritz step.
pub const RADIUS_ITERATIONS: usize = 12;

/// Power iteration on `D^-1 (df/dy) D`, `D` the system's component scales
/// ([`HybridSystem::scales`]; the eigenvalues are those of `df/dy`, the
/// scaling only keeps the iterates' components comparable).
#[derive(Clone, Debug)]
pub struct SpectralRadius {
    pattern: Vec<(usize, usize)>,
    vals: Vec<f64>,
    scales: Vec<f64>,
    v: Vec<f64>,
    w: Vec<f64>,
    u: Vec<f64>,
    /// Jacobian evaluations made by the estimates.
    pub jacobian_evals: u64,
}

impl SpectralRadius {
    /// An estimator for `sys`.
    pub fn new<S: HybridSystem>(sys: &S) -> Self {
        let n = sys.dim();
        let pattern = sys.jacobian_pattern();
        Self {
            vals: vec![0.0; pattern.len()],
            pattern,
            scales: sys.scales(),
            v: start_vector(n),
            w: vec![0.0; n],
            u: vec![0.0; n],
            jacobian_evals: 0,
        }
    }

    /// The estimate of the largest `|lambda|` of `df/dy` at `(mode, t, y)`,
    /// 1/s (a lower bound once the iteration has converged on the dominant
    /// eigenvalues; not finite if the Jacobian is not).
    pub fn estimate<S: HybridSystem>(&mut self, sys: &S, mode: &S::Mode, t: f64, y: &[f64]) -> f64 {
        sys.jacobian(mode, t, y, &mut self.vals);
        self.jacobian_evals += 1;
        for (val, &(r, c)) in self.vals.iter_mut().zip(&self.pattern) {
            *val *= self.scales[c] / self.scales[r];
        }
        let mut n0 = norm(&self.v);
        if !(n0.is_finite() && n0 > 0.0) {
            // A previous estimate left a vector of no use: start afresh.
            self.v = start_vector(self.v.len());
            n0 = norm(&self.v);
        }
        self.v.iter_mut().for_each(|a| *a /= n0);
        for _ in 0..RADIUS_ITERATIONS {
            let g = product(&self.vals, &self.pattern, &self.v, &mut self.w);
            if !(g.is_finite() && g > 0.0) {
                // A nilpotent or zero Jacobian (no stiffness), or one that
                // is not finite.
                return g;
            }
            for (v, w) in self.v.iter_mut().zip(&self.w) {
                *v = w / g;
            }
        }
        self.ritz()
    }

    /// The largest modulus of the eigenvalues of `A` restricted to `span{v,
    /// A v}` (`v` normalised): `A^2 v = c1 A v + c0 v` in the least-squares
    /// sense gives `lambda^2 = c1 lambda + c0`, exact for a dominant real
    /// eigenvalue or complex pair once the iteration has converged. Where
    /// `v` and `A v` are parallel (one dominant real eigenvalue), `|A v|`.
    fn ritz(&mut self) -> f64 {
        let g = product(&self.vals, &self.pattern, &self.v, &mut self.w);
        product(&self.vals, &self.pattern, &self.w, &mut self.u);
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let (v, w, u) = (&self.v, &self.w, &self.u);
        let (vv, vw, ww) = (dot(v, v), dot(v, w), dot(w, w));
        let (vu, wu) = (dot(v, u), dot(w, u));
        let det = vv * ww - vw * vw;
        // The next estimate starts from `A v`, normalised.
        for (v, w) in self.v.iter_mut().zip(&self.w) {
            *v = w / g;
        }
        // (Also where the products are not finite.)
        let parallel = det.partial_cmp(&(1e-8 * vv * ww)) != Some(std::cmp::Ordering::Greater);
        if parallel {
            return g;
        }
        let c0 = (ww * vu - vw * wu) / det;
        let c1 = (vv * wu - vw * vu) / det;
        let disc = c1 * c1 + 4.0 * c0;
        if disc >= 0.0 {
            (c1.abs() + disc.sqrt()) / 2.0
        } else {
            // Complex roots: |lambda|^2 is their product, -c0.
            (-c0).sqrt()
        }
    }
}

/// `out = A x` for `A` in coordinate form; returns `|out|`.
fn product(vals: &[f64], pattern: &[(usize, usize)], x: &[f64], out: &mut [f64]) -> f64 {
    out.iter_mut().for_each(|a| *a = 0.0);
    for (val, &(r, c)) in vals.iter().zip(pattern) {
        out[r] += val * x[c];
    }
    norm(out)
}

fn norm(x: &[f64]) -> f64 {
    x.iter().map(|a| a * a).sum::<f64>().sqrt()
}

/// The first iterate: every component present (the golden-ratio sequence,
/// signs alternating), deterministic.
fn start_vector(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let x = 0.5 + (i as f64 * 0.618_033_988_75).fract();
            if i % 2 == 0 {
                x
            } else {
                -x
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hybrid::Ode;
    use approx::assert_relative_eq;

    #[test]
    fn the_radius_of_a_diagonal_system_is_its_largest_rate() {
        // y' = diag(-1, -50, -1000) y.
        let rates = [-1.0, -50.0, -1000.0];
        let ode = Ode::new(3, move |_, y, dy| {
            for i in 0..3 {
                dy[i] = rates[i] * y[i];
            }
        })
        .with_pattern(vec![(0, 0), (1, 1), (2, 2)]);
        let mut r = SpectralRadius::new(&ode);
        // The first estimate after 12 iterations: the dominant ratio 1/20
        // has shrunk the rest to 20^-8 of it.
        assert_relative_eq!(
            r.estimate(&ode, &(), 0.0, &[1.0; 3]),
            1000.0,
            max_relative = 1e-6
        );
    }

    #[test]
    fn the_radius_of_an_undamped_oscillator_is_its_frequency() {
        // x'' = -w^2 x as a first-order system: eigenvalues +-i w, whose
        // single-iteration growth factors oscillate about w.
        let w = 300.0;
        let ode = Ode::new(2, move |_, y, dy| {
            dy[0] = y[1];
            dy[1] = -w * w * y[0];
        })
        .with_pattern(vec![(0, 1), (1, 0)]);
        let mut r = SpectralRadius::new(&ode);
        let est = r.estimate(&ode, &(), 0.0, &[1.0, 0.0]);
        // (The finite-difference Jacobian is good to about 1e-8.)
        assert_relative_eq!(est, w, max_relative = 1e-6);
        assert_eq!(r.jacobian_evals, 1);
    }

    #[test]
    fn the_radius_of_a_damped_complex_pair_is_its_modulus() {
        // Eigenvalues -100 +- 1000 i beside a real -200: the single
        // iteration's growth factor oscillates, the Ritz step does not.
        let ode = Ode::new(3, |_, y, dy| {
            dy[0] = -100.0 * y[0] + 1000.0 * y[1];
            dy[1] = -1000.0 * y[0] - 100.0 * y[1];
            dy[2] = -200.0 * y[2];
        })
        .with_pattern(vec![(0, 0), (0, 1), (1, 0), (1, 1), (2, 2)]);
        let mut r = SpectralRadius::new(&ode);
        let modulus = (100f64.powi(2) + 1000f64.powi(2)).sqrt();
        for _ in 0..3 {
            let est = r.estimate(&ode, &(), 0.0, &[1.0; 3]);
            assert_relative_eq!(est, modulus, max_relative = 1e-6);
        }
    }
}
