//! Fire the 40-element benchmark shot repeatedly in one process, for
//! profilers: `cargo run --release -p airgun-benches --example profile_shot
//! -- [runs] [rtol] [bdf|ndf|partitioned] [atol]` (defaults 500 runs, rtol =
//! 1e-5, atol = rtol, diffsol's BDF) prints the median integration wall time.

use airgun::Integrator;
use airgun_benches::{benchmark_model, shoot};

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let tol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e-5);
    let m = benchmark_model(40);
    let which = args.next();
    let atol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(tol);
    let mut integ = match which.as_deref() {
        Some("ndf") => Integrator::ndf(tol),
        Some("partitioned") => Integrator::partitioned(tol),
        _ => Integrator::bdf(tol),
    };
    match &mut integ {
        Integrator::Ndf { atol: a, .. }
        | Integrator::Partitioned { atol: a, .. }
        | Integrator::Adaptive { atol: a, .. } => *a = atol,
        Integrator::Euler { .. } => {}
    }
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
