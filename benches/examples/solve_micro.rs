//! Time one bordered solve of `I - c J` for the 40-element benchmark (for
//! profiling the linear algebra): `cargo run --release -p airgun-benches
//! --example solve_micro`.

use airgun::solve::BorderedLu;
use airgun_benches::benchmark_model;
use std::time::Instant;

fn main() {
    let m = benchmark_model(40);
    let y = m.initial_state();
    let mode = m.initial_mode(&y);
    let pat = m.jacobian_pattern();
    let mut vals = vec![0.0; pat.len()];
    m.jacobian(&mode, 0.0, &y, &mut vals);
    let c = -1e-6;
    let mut entries = pat.clone();
    let mut scaled: Vec<f64> = vals.iter().map(|v| c * v).collect();
    entries.extend((0..m.dim()).map(|i| (i, i)));
    scaled.extend(std::iter::repeat_n(1.0, m.dim()));
    let lu = BorderedLu::from_triplets(m.dim(), &entries, &scaled).expect("factor");
    let mut b: Vec<f64> = (0..m.dim()).map(|i| (i as f64).sin()).collect();
    let reps = 200_000;
    let t = Instant::now();
    for _ in 0..reps {
        lu.solve_slice_in_place(&mut b);
        std::hint::black_box(&mut b);
    }
    println!(
        "dim {}, split {:?}: {:.1} ns per bordered solve",
        m.dim(),
        lu.split(),
        t.elapsed().as_secs_f64() / reps as f64 * 1e9
    );
}
