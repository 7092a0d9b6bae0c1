//! Vector kernels of the NDF step (`step`), written so that the
//! compiler vectorises them (one pass over the components, independent
//! partial sums) while doing the same operations as the textbook loops.

use super::coefficients::MAX_ORDER;

/// The predictor `y = sum_{j <= K} D_j` and `psi = sum_{1 <= j <= K} g_j D_j`
/// (row-major differences `d`, `n = y.len()` components) in one pass: each
/// component read once from each row and written once, the sums in the
/// order of `j` (as row-by-row accumulation would do them).
#[inline(always)]
pub(crate) fn predict<const K: usize>(
    d: &[f64],
    g: &[f64; MAX_ORDER + 1],
    y: &mut [f64],
    psi: &mut [f64],
) {
    let n = y.len();
    let psi = &mut psi[..n];
    let row = |j: usize| &d[j.min(K) * n..j.min(K) * n + n];
    let (r0, r1, r2, r3, r4, r5) = (row(0), row(1), row(2), row(3), row(4), row(5));
    for i in 0..n {
        let mut p = r0[i];
        let mut s = 0.0;
        for (j, r) in [r1, r2, r3, r4, r5].iter().enumerate().take(K) {
            p += r[i];
            s += g[j + 1] * r[i];
        }
        y[i] = p;
        psi[i] = s;
    }
}

/// Weighted max norm `max |v_i w_i|` of `v` with weights `w`.
#[inline(always)]
pub(crate) fn wmax(v: &[f64], w: &[f64]) -> f64 {
    v.iter()
        .zip(&w[..v.len()])
        .fold(0.0, |m: f64, (a, b)| m.max((a * b).abs()))
}

/// Weighted RMS norm `sqrt(mean((v_i w_i)^2))` of `v` with weights `w`,
/// summed in eight interleaved partial sums: independent additions that
/// vector units run side by side, instead of one chain of dependent ones.
#[inline(always)]
pub(crate) fn wrms(v: &[f64], w: &[f64]) -> f64 {
    let n = v.len();
    let w = &w[..n];
    let split = n - n % 8;
    let mut acc = [0.0; 8];
    for (a, b) in v[..split].chunks_exact(8).zip(w[..split].chunks_exact(8)) {
        for k in 0..8 {
            let x = a[k] * b[k];
            acc[k] += x * x;
        }
    }
    let mut s = (acc[0] + acc[4]) + (acc[1] + acc[5]) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
    for (a, b) in v[split..].iter().zip(&w[split..]) {
        let x = a * b;
        s += x * x;
    }
    (s / n as f64).sqrt()
}
