//! The first problem of the Bari stiff test set (Mazzia and Magherini):
//! ROBER, Robertson's chemical kinetics, to t = 1e11, as a plain ODE (one
//! mode, no roots) for the native NDF, against the test set's published
//! reference solution. A start on issue 19's stiff test set.

use airgun_solve::{ndf, HybridSystem, Jump, NdfSettings, StopReason};

/// `y1' = -0.04 y1 + 1e4 y2 y3`, `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7 y2^2`,
/// `y3' = 3e7 y2^2`, y(0) = (1, 0, 0).
struct Rober;

/// The test set's reference solution at t = 1e11.
const REFERENCE: [f64; 3] = [
    0.2083340149701255e-7,
    0.8333360770334713e-13,
    0.999_999_979_166_505,
];

impl HybridSystem for Rober {
    type Mode = ();
    type Event = ();
    fn dim(&self) -> usize {
        3
    }
    fn num_roots(&self) -> usize {
        0
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        let (a, b) = (0.04 * y[0], 1e4 * y[1] * y[2]);
        let c = 3e7 * y[1] * y[1];
        dy[0] = -a + b;
        dy[1] = a - b - c;
        dy[2] = c;
    }
    fn roots(&self, _: &(), _t: f64, _y: &[f64], _g: &mut [f64]) {}
    fn on_root(&self, _: &(), _: usize, _t: f64, _y: &mut [f64]) -> Result<Jump<(), ()>, String> {
        Err("ROBER has no roots".into())
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        (0..3).flat_map(|r| (0..3).map(move |c| (r, c))).collect()
    }
    /// The exact Jacobian, row by row.
    fn jacobian(&self, _: &(), _t: f64, y: &[f64], v: &mut [f64]) {
        let (y2, y3) = (y[1], y[2]);
        v.copy_from_slice(&[
            -0.04,
            1e4 * y3,
            1e4 * y2,
            0.04,
            -1e4 * y3 - 6e7 * y2,
            -1e4 * y2,
            0.0,
            6e7 * y2,
            0.0,
        ]);
    }
    /// y2 peaks at 3.6e-5: its absolute tolerance is 1e-4 of the others'
    /// (the test set's choice for ROBER).
    fn scales(&self) -> Vec<f64> {
        vec![1.0, 1e-4, 1.0]
    }
}

#[test]
fn the_exact_jacobian_matches_finite_differences() {
    let y = [0.7, 2e-5, 0.3];
    let mut v = vec![0.0; 9];
    Rober.jacobian(&(), 0.0, &y, &mut v);
    let (mut fp, mut fm) = ([0.0; 3], [0.0; 3]);
    for j in 0..3 {
        let h = 1e-7 * y[j].abs().max(1e-9);
        let (mut yp, mut ym) = (y, y);
        yp[j] += h;
        ym[j] -= h;
        Rober.rhs(&(), 0.0, &yp, &mut fp);
        Rober.rhs(&(), 0.0, &ym, &mut fm);
        for i in 0..3 {
            let fd = (fp[i] - fm[i]) / (2.0 * h);
            assert!(
                (fd - v[3 * i + j]).abs() <= 1e-6 * v[3 * i + j].abs().max(1.0),
                "({i},{j})"
            );
        }
    }
}

/// Significant correct digits in the mixed error
/// `max_i |y_i - ref_i| / (1 + |ref_i|)`.
fn mixed_digits(y: &[f64]) -> f64 {
    let err = (0..3)
        .map(|i| (y[i] - REFERENCE[i]).abs() / (1.0 + REFERENCE[i].abs()))
        .fold(0.0, f64::max);
    -err.log10()
}

/// With `atol = 1e-4 rtol` (y2 at 1e-4 of that) the native NDF solves ROBER
/// to 1e11 at every tolerance from 1e-4 to 1e-10 with at least as many
/// mixed-error digits as the tolerance's. (With `atol = rtol = 1e-4` it does
/// not: y2 goes negative and y1 grows to -5e7; issue 19.)
#[test]
fn the_native_ndf_solves_rober_to_1e11_at_every_tolerance() {
    for k in 4..=10 {
        let tol = 10f64.powi(-k);
        let s = NdfSettings {
            rtol: tol,
            atol: 1e-4 * tol,
            t_end: 1e11,
            ..NdfSettings::default()
        };
        let sol = ndf(&Rober, 0.0, &[1.0, 0.0, 0.0], (), &s, |_, _, _| {}).expect("solves");
        assert_eq!(sol.stop, StopReason::TimeLimit);
        let d = mixed_digits(&sol.y);
        assert!(
            d >= k as f64,
            "rtol 1e-{k}: {d:.2} digits, {} steps, y = {:?}",
            sol.stats.steps,
            sol.y
        );
    }
}
