//! Fire the 40-element benchmark shot repeatedly in one process, for
//! profilers: `cargo run --release -p airgun-benches --example profile_shot
//! -- [runs] [tol]` (defaults 500 runs, rtol = atol = 1e-5) prints the median
//! integration wall time.

use airgun::Integrator;
use airgun_benches::{benchmark_model, shoot};

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let tol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e-5);
    let m = benchmark_model(40);
    let integ = Integrator::bdf(tol);
    let mut t: Vec<f64> = (0..runs)
        .map(|_| shoot(&m, &integ).stats.wall_time_s)
        .collect();
    t.sort_by(f64::total_cmp);
    let s = shoot(&m, &integ);
    println!(
        "median {:.3} ms over {runs} runs; v = {:.6} m/s, closure {:+.3e} J, {} steps",
        t[runs / 2] * 1e3,
        s.muzzle_velocity,
        s.energy.closure,
        s.stats.steps
    );
}
