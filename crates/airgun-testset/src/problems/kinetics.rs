//! Chemical kinetics: ROBER (Robertson), HIRES (high irradiance response)
//! and OREGO (the Oregonator).

use crate::Problem;

/// ROBER: `y1' = -0.04 y1 + 1e4 y2 y3`, `y2' = 0.04 y1 - 1e4 y2 y3 - 3e7
/// y2^2`, `y3' = 3e7 y2^2`, `y(0) = (1, 0, 0)`, to `t = 1e11`.
pub fn rober() -> Problem {
    fn f(_t: f64, y: &[f64], dy: &mut [f64]) {
        let (a, b, c) = (0.04 * y[0], 1e4 * y[1] * y[2], 3e7 * y[1] * y[1]);
        dy[0] = -a + b;
        dy[1] = a - b - c;
        dy[2] = c;
    }
    fn jac(_t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[
            -0.04,
            1e4 * y[2],
            1e4 * y[1],
            0.04,
            -1e4 * y[2] - 6e7 * y[1],
            -1e4 * y[1],
            0.0,
            6e7 * y[1],
            0.0,
        ]);
    }
    Problem {
        name: "ROBER",
        summary: "Robertson's chemical kinetics, 3 equations, t in [0, 1e11]",
        t0: 0.0,
        t_end: 1e11,
        y0: vec![1.0, 0.0, 0.0],
        reference: vec![
            0.2083340149701255e-7,
            0.8333360770334713e-13,
            0.999_999_979_166_505,
        ],
        reference_source: "rober.f: RADAU, Alphaserver DS20E, uround 1.01e-19",
        atol_per_rtol: 1e-4,
        sparsity: None,
        f,
        jac,
    }
}

/// HIRES rate constants `k1..k9` and the source term `oks`.
const K: [f64; 9] = [1.71, 0.43, 8.32, 0.69, 0.035, 8.32, 280.0, 0.69, 0.69];
const OKS: f64 = 0.0007;

/// HIRES: eight reactions of a plant's response to light, `t` in
/// `[0, 321.8122]`.
pub fn hires() -> Problem {
    fn f(_t: f64, y: &[f64], d: &mut [f64]) {
        let [k1, k2, k3, k4, k5, k6, k7, k8, k9] = K;
        d[0] = -k1 * y[0] + k2 * y[1] + k6 * y[2] + OKS;
        d[1] = k1 * y[0] - (k2 + k3) * y[1];
        d[2] = -(k6 + k1) * y[2] + k2 * y[3] + k5 * y[4];
        d[3] = k3 * y[1] + k1 * y[2] - (k4 + k2) * y[3];
        d[4] = -(k5 + k1) * y[4] + k2 * (y[5] + y[6]);
        d[5] = -k7 * y[5] * y[7] + k8 * y[3] + k1 * y[4] - k2 * y[5] + k8 * y[6];
        d[6] = k7 * y[5] * y[7] - (k2 + k8 + k9) * y[6];
        d[7] = -d[6];
    }
    fn jac(_t: f64, y: &[f64], j: &mut [f64]) {
        let [k1, k2, k3, k4, k5, k6, k7, k8, k9] = K;
        j.fill(0.0);
        let mut set = |r: usize, c: usize, v: f64| j[8 * r + c] = v;
        set(0, 0, -k1);
        set(0, 1, k2);
        set(0, 2, k6);
        set(1, 0, k1);
        set(1, 1, -(k2 + k3));
        set(2, 2, -(k6 + k1));
        set(2, 3, k2);
        set(2, 4, k5);
        set(3, 1, k3);
        set(3, 2, k1);
        set(3, 3, -(k4 + k2));
        set(4, 4, -(k5 + k1));
        set(4, 5, k2);
        set(4, 6, k2);
        set(5, 3, k8);
        set(5, 4, k1);
        set(5, 5, -k7 * y[7] - k2);
        set(5, 6, k8);
        set(5, 7, -k7 * y[5]);
        set(6, 5, k7 * y[7]);
        set(6, 6, -(k2 + k8 + k9));
        set(6, 7, k7 * y[5]);
        set(7, 5, -k7 * y[7]);
        set(7, 6, k2 + k8 + k9);
        set(7, 7, -k7 * y[5]);
    }
    Problem {
        name: "HIRES",
        summary: "High irradiance response of photomorphogenesis, 8 equations, t in [0, 321.8122]",
        t0: 0.0,
        t_end: 321.8122,
        y0: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0057],
        reference: vec![
            0.7371312573325668e-3,
            0.1442485726316185e-3,
            0.5888729740967575e-4,
            0.1175651343283149e-2,
            0.2386356198831331e-2,
            0.6238968252742796e-2,
            0.2849998395185769e-2,
            0.2850001604814231e-2,
        ],
        reference_source: "hires.f: RADAU5, Cray C90, uround 1.01e-19",
        atol_per_rtol: 1e-4,
        // The 25 entries of `jac` above.
        sparsity: Some(vec![
            (0, 0),
            (0, 1),
            (0, 2),
            (1, 0),
            (1, 1),
            (2, 2),
            (2, 3),
            (2, 4),
            (3, 1),
            (3, 2),
            (3, 3),
            (4, 4),
            (4, 5),
            (4, 6),
            (5, 3),
            (5, 4),
            (5, 5),
            (5, 6),
            (5, 7),
            (6, 5),
            (6, 6),
            (6, 7),
            (7, 5),
            (7, 6),
            (7, 7),
        ]),
        f,
        jac,
    }
}

/// OREGO: the Oregonator (Belousov-Zhabotinskii reaction), `y(0) = (1, 2,
/// 3)`, `t` in `[0, 360]`.
pub fn orego() -> Problem {
    const S: f64 = 77.27;
    const Q: f64 = 8.375e-6;
    const W: f64 = 0.161;
    fn f(_t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = S * (y[1] + y[0] * (1.0 - Q * y[0] - y[1]));
        d[1] = (y[2] - (1.0 + y[0]) * y[1]) / S;
        d[2] = W * (y[0] - y[2]);
    }
    fn jac(_t: f64, y: &[f64], j: &mut [f64]) {
        j.copy_from_slice(&[
            S * (1.0 - 2.0 * Q * y[0] - y[1]),
            S * (1.0 - y[0]),
            0.0,
            -y[1] / S,
            -(1.0 + y[0]) / S,
            1.0 / S,
            W,
            0.0,
            -W,
        ]);
    }
    Problem {
        name: "OREGO",
        summary: "The Oregonator, 3 equations, t in [0, 360]",
        t0: 0.0,
        t_end: 360.0,
        y0: vec![1.0, 2.0, 3.0],
        reference: vec![
            0.1000814870318523e1,
            0.1228178521549917e4,
            0.1320554942846706e3,
        ],
        reference_source: "orego.f: RADAU, Alphaserver DS20E, uround 1.01e-19, atol 1.1e-40",
        atol_per_rtol: 1.0,
        sparsity: None,
        f,
        jac,
    }
}
