//! Helpers shared by the linear-algebra unit tests.

/// A seeded pseudo-random number in [-1, 1) (xorshift).
pub(crate) fn rng(state: &mut u64) -> f64 {
    *state ^= *state << 13;
    *state ^= *state >> 7;
    *state ^= *state << 17;
    (*state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

/// `A x` and `A^T x` for a matrix given as a pattern of `(row, col)` with
/// values (repeated entries add up).
pub(crate) fn products(
    n: usize,
    pat: &[(usize, usize)],
    val: &[f64],
    x: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let (mut ax, mut atx) = (vec![0.0; n], vec![0.0; n]);
    for (&(r, c), &v) in pat.iter().zip(val) {
        ax[r] += v * x[c];
        atx[c] += v * x[r];
    }
    (ax, atx)
}

/// Every `got[i]` within `tol` of `want[i]`, else a panic naming `what` and `i`.
pub(crate) fn assert_close(got: &[f64], want: &[f64], tol: f64, what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() < tol, "{what} {i}: {g} vs {w}");
    }
}
