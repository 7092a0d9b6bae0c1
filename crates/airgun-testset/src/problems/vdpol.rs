//! VDPOL: the van der Pol oscillator in the test set's stiff scaling.

use crate::Problem;

/// The stiffness parameter `eps` of `y2' = ((1 - y1^2) y2 - y1) / eps`.
const EPS: f64 = 1e-6;

/// VDPOL: `y1' = y2`, `y2' = ((1 - y1^2) y2 - y1) / eps`, `eps = 1e-6`,
/// `y(0) = (2, 0)`, `t` in `[0, 2]` (about one relaxation period).
pub fn vdpol() -> Problem {
    fn f(_t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = ((1.0 - y[0] * y[0]) * y[1] - y[0]) / EPS;
    }
    fn jac(_t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[
            0.0,
            1.0,
            (-2.0 * y[0] * y[1] - 1.0) / EPS,
            (1.0 - y[0] * y[0]) / EPS,
        ]);
    }
    Problem {
        name: "VDPOL",
        summary: "Van der Pol, eps = 1e-6, 2 equations, t in [0, 2]",
        t0: 0.0,
        t_end: 2.0,
        y0: vec![2.0, 0.0],
        reference: vec![0.1706167732170483e1, -0.8928097010247975],
        reference_source: "vdpol.f: RADAU, Alphaserver DS20E, uround 1.01e-19",
        atol_per_rtol: 1.0,
        sparsity: None,
        f,
        jac,
    }
}
