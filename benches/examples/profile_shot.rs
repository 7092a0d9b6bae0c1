//! Fire the 40-element benchmark shot repeatedly in one process, for
//! profilers: `cargo run --release -p airgun-benches --example profile_shot
//! -- [runs] [tol] [bdf|ndf|partitioned]` (defaults 500 runs, rtol = atol =
//! 1e-5, diffsol's BDF) prints the median integration wall time.

use airgun::Integrator;
use airgun_benches::{benchmark_model, shoot};

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let tol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e-5);
    let m = benchmark_model(40);
    let integ = match args.next().as_deref() {
        Some("ndf") => Integrator::ndf(tol),
        Some("partitioned") => Integrator::partitioned(tol),
        _ => Integrator::bdf(tol),
    };
    let mut t: Vec<f64> = (0..runs)
        .map(|_| shoot(&m, &integ).stats.wall_time_s)
        .collect();
    t.sort_by(f64::total_cmp);
    let s = shoot(&m, &integ);
    println!(
        "median {:.3} ms (min {:.3}) over {runs} runs; v = {:.6} m/s, closure {:+.3e} J, {} steps",
        t[runs / 2] * 1e3,
        t[0] * 1e3,
        s.muzzle_velocity,
        s.energy.closure,
        s.stats.steps
    );
}
