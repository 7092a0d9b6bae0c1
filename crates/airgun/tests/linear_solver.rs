//! The bordered banded LU against dense Gaussian elimination on the Newton
//! matrices `I - c J` of real shots, for several element counts.

mod common;

use airgun::solve::BorderedLu;
use common::{model_with, run};

/// Dense Gaussian elimination with partial pivoting (row-major), for reference.
fn dense_solve(n: usize, mut a: Vec<f64>, mut b: Vec<f64>) -> Vec<f64> {
    for j in 0..n {
        let p = (j..n)
            .max_by(|&x, &y| a[x * n + j].abs().total_cmp(&a[y * n + j].abs()))
            .unwrap();
        for c in 0..n {
            a.swap(j * n + c, p * n + c);
        }
        b.swap(j, p);
        for i in j + 1..n {
            let l = a[i * n + j] / a[j * n + j];
            for c in j..n {
                a[i * n + c] -= l * a[j * n + c];
            }
            b[i] -= l * b[j];
        }
    }
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|c| a[i * n + c] * b[c]).sum();
        b[i] = (b[i] - s) / a[i * n + i];
    }
    b
}

#[test]
fn bordered_lu_matches_dense_elimination_on_newton_matrices() {
    for elements in [1usize, 2, 7, 40] {
        let m = model_with(&[
            &format!("model.elements={elements}"),
            "spring.guide_friction_kgf=0.3",
        ]);
        let n = m.dim();
        let pattern = m.jacobian_pattern();
        let y0 = m.initial_state();
        let mut states = Vec::new();
        let mut k = 0usize;
        run(&m, &y0, m.initial_mode(&y0), 4e-8, 0.05, |_, y, mode| {
            k += 1;
            if k % 40_000 == 1 {
                states.push((*mode, y.to_vec()));
            }
        });
        assert!(states.len() >= 5);
        let mut vals = vec![0.0; pattern.len()];
        for (mode, y) in &states {
            m.jacobian(mode, 0.0, y, &mut vals);
            for c in [1e-7, 1e-5, 1e-3, 10.0] {
                // A = I - c J
                let mut entries = pattern.clone();
                let mut v: Vec<f64> = vals.iter().map(|x| -c * x).collect();
                entries.extend((0..n).map(|i| (i, i)));
                v.extend(std::iter::repeat_n(1.0, n));
                let mut dense = vec![0.0; n * n];
                for (&(r, col), &x) in entries.iter().zip(&v) {
                    dense[r * n + col] += x;
                }
                let b: Vec<f64> = (0..n)
                    .map(|i| ((i * 7919) % 101) as f64 / 50.0 - 1.0)
                    .collect();
                let lu = BorderedLu::from_triplets(n, &entries, &v).expect("factorises");
                // Every node position and the pellet travel are eliminated
                // (x' = v rows) at least; the full matrix is used only when c > 1.
                let (eliminated, full) = lu.reduction();
                assert!(
                    eliminated > elements,
                    "n={elements}: {eliminated} eliminated"
                );
                assert_eq!(full, c > 1.0, "n={elements} c={c}");
                // The transposed solve against the transposed dense matrix.
                let mut xt = b.clone();
                lu.solve_transpose_slice_in_place(&mut xt);
                let dense_t: Vec<f64> = (0..n * n).map(|p| dense[(p % n) * n + p / n]).collect();
                let reference_t = dense_solve(n, dense_t, b.clone());
                let scale_t = reference_t.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let diff_t = xt
                    .iter()
                    .zip(&reference_t)
                    .fold(0.0f64, |m, (a, r)| m.max((a - r).abs()));
                // (Forward errors are compared where the matrix is well
                // conditioned, c <= 1e-3; at c = 10 only backward errors.)
                assert!(
                    c > 1.0 || diff_t <= 1e-8 * scale_t.max(1e-300),
                    "n={elements} c={c}: transposed |x - x_ref| = {diff_t:e}"
                );
                let res_t = (0..n)
                    .map(|i| ((0..n).map(|j| dense[j * n + i] * xt[j]).sum::<f64>() - b[i]).abs())
                    .fold(0.0, f64::max);
                let norm_at = (0..n)
                    .map(|i| (0..n).map(|j| dense[j * n + i].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                let norm_xt = xt.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let norm_b0 = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let backward_t = res_t / (norm_at * norm_xt + norm_b0);
                assert!(
                    backward_t < 1e-13,
                    "n={elements} c={c}: transposed backward error {backward_t:e}"
                );
                let mut x = b.clone();
                lu.solve_slice_in_place(&mut x);
                let reference = dense_solve(n, dense.clone(), b.clone());
                // Normwise backward error ||A x - b|| / (||A|| ||x|| + ||b||), infinity norms.
                let norm_a = (0..n)
                    .map(|i| (0..n).map(|j| dense[i * n + j].abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                let norm_x = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let norm_b = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                let res = (0..n)
                    .map(|i| ((0..n).map(|j| dense[i * n + j] * x[j]).sum::<f64>() - b[i]).abs())
                    .fold(0.0, f64::max);
                let backward = res / (norm_a * norm_x + norm_b);
                assert!(
                    backward < 1e-13,
                    "n={elements} c={c}: backward error {backward:e}, split {:?}",
                    lu.split()
                );
                // And the solutions agree with the reference to the conditioning.
                let diff = x
                    .iter()
                    .zip(&reference)
                    .fold(0.0f64, |m, (a, r)| m.max((a - r).abs()));
                assert!(
                    c > 1.0 || diff <= 1e-8 * norm_x.max(1e-300),
                    "n={elements} c={c}: |x - x_ref| = {diff:e}"
                );
            }
        }
    }
}
