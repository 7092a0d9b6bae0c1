//! Fire the 40-element benchmark shot repeatedly in one process, for
//! profilers: `cargo run --release -p airgun-benches --example profile_shot
//! -- [runs] [rtol] [integrator] [atol]` (defaults 500 runs, rtol = 1e-5,
//! atol = rtol, diffsol's BDF; any `--integrator` name of the catalogue)
//! prints the median integration wall time
//! and that of the whole shot (`fire`, as the criterion benches time it).

use airgun::integrator::{self, Options};
use airgun_benches::{benchmark_model, shoot};

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let tol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e-5);
    let m = benchmark_model(40);
    let which = args.next();
    let atol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(tol);
    let options = Options {
        rtol: tol,
        atol,
        ..Options::default()
    };
    let name = which.as_deref().unwrap_or("bdf");
    let entry = integrator::entry(name).unwrap_or_else(|| panic!("unknown integrator {name}"));
    let integ = (entry.build)(&options);
    let mut whole = Vec::with_capacity(runs);
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let start = std::time::Instant::now();
            let s = shoot(&m, &integ).stats.wall_time_s;
            whole.push(start.elapsed().as_secs_f64());
            s
        })
        .collect();
    t.sort_by(f64::total_cmp);
    whole.sort_by(f64::total_cmp);
    let s = shoot(&m, &integ);
    println!(
        "median {:.3} ms (min {:.3}; whole shot {:.3}, min {:.3}) over {runs} runs; v = {:.6} m/s, closure {:+.3e} J, {} steps",
        t[runs / 2] * 1e3,
        t[0] * 1e3,
        whole[runs / 2] * 1e3,
        whole[0] * 1e3,
        s.muzzle_velocity,
        s.energy.closure,
        s.stats.steps
    );
}
