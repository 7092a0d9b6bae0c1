//! The NDF's partial Newton matrix (the non-stiff block's couplings left
//! out, `NdfSettings::non_stiff_rate`): a chain of two masses (the block)
//! between a wall and a third mass that drives a stiff relaxation `p` and is
//! pushed back by it. The partial matrix must give the full matrix's answer
//! (it changes how Newton converges, not what to).

use airgun_solve::{ndf, HybridSystem, Jump, NdfSettings, NonStiffBlock};

/// Relaxation rate, 1/s.
const LAMBDA: f64 = 1e6;

/// `[x1, v1, x2, v2, x3, v3, p]`; `omega` is what the system claims as the
/// block's frequency bound.
struct Chain {
    omega: f64,
    /// Segment stiffness over mass, 1/s^2.
    k: f64,
}

impl HybridSystem for Chain {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        7
    }
    fn num_roots(&self) -> usize {
        0
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        let (x1, x2, x3, p) = (y[0], y[2], y[4], y[6]);
        let k = self.k;
        dy[0] = y[1];
        dy[1] = k * (x2 - 2.0 * x1);
        dy[2] = y[3];
        dy[3] = k * (x1 - 2.0 * x2 + x3);
        dy[4] = y[5];
        dy[5] = k * (x2 - x3) - p;
        dy[6] = -LAMBDA * (p - 10.0 * x3);
    }
    fn roots(&self, _: &(), _t: f64, _y: &[f64], _g: &mut [f64]) {}
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _t: f64,
        _y: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        Err("no roots".into())
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![
            (0, 1),
            (1, 0),
            (1, 2),
            (2, 3),
            (3, 0),
            (3, 2),
            (3, 4),
            (4, 5),
            (5, 2),
            (5, 4),
            (5, 6),
            (6, 4),
            (6, 6),
        ]
    }
    fn jacobian(&self, _: &(), _t: f64, _y: &[f64], vals: &mut [f64]) {
        let k = self.k;
        vals.copy_from_slice(&[
            1.0,
            -2.0 * k,
            k,
            1.0,
            k,
            -2.0 * k,
            k,
            1.0,
            k,
            -k,
            -1.0,
            10.0 * LAMBDA,
            -LAMBDA,
        ]);
    }
    fn non_stiff_block(&self) -> Option<NonStiffBlock> {
        Some(NonStiffBlock {
            components: vec![0, 1, 2, 3],
            omega_max: self.omega,
        })
    }
}

fn run(sys: &Chain, tol: f64, non_stiff_rate: f64, t_end: f64) -> (Vec<f64>, u64, u64) {
    let s = NdfSettings {
        rtol: tol,
        atol: tol,
        t_end,
        h0: Some(1e-5),
        non_stiff_rate,
        ..NdfSettings::default()
    };
    let y0 = [0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let sol = ndf(sys, 0.0, &y0, (), &s, |_, _, _| {}).unwrap();
    (sol.y, sol.stats.newton_iterations, sol.stats.factorisations)
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn the_partial_matrix_converges_to_the_full_matrix_solution() {
    // Chains at up to 40 and 4000 rad/s (sqrt(4 k)) over about ten periods
    // of their lowest mode; the second is stiff enough for the tolerance's
    // steps that it mixes partial and full matrices.
    for (k, t_end) in [(400.0_f64, 0.5), (4e6, 0.005)] {
        let chain = Chain {
            omega: (4.0 * k).sqrt(),
            k,
        };
        let (reference, _, _) = run(&chain, 1e-11, 0.0, t_end);
        let mut errors = Vec::new();
        for tol in [1e-6, 1e-8] {
            let (full, it_full, _) = run(&chain, tol, 0.0, t_end);
            let (part, it_part, _) = run(&chain, tol, 0.25, t_end);
            assert_ne!(
                it_full, it_part,
                "k {k}, tol {tol}: the partial matrix was not used"
            );
            let (e_full, e_part) = (max_diff(&full, &reference), max_diff(&part, &reference));
            assert!(
                e_part < 3.0 * e_full + tol,
                "k {k}, tol {tol}: partial error {e_part:e} against full {e_full:e}"
            );
            errors.push(e_part);
        }
        assert!(errors[1] < 0.1 * errors[0], "k {k}: {errors:?}");
    }
}
