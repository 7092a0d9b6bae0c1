//! Two integrators on the benchmark shot, fired by turns in one process, so
//! that a machine whose speed drifts between runs (this 2-core machine
//! changes by up to 1.7 x from minute to minute) slows both alike:
//! `cargo run --release -p airgun-benches --example ab_shot -- [pairs]
//! [rtol] [a] [b] [elements]` (defaults 500 pairs, rtol = atol = 1e-7, `ndf`
//! against `ndf-modal`, 40 elements; any `--integrator` names of the
//! catalogue). Prints the median whole-shot time (`fire`, as the criterion
//! benches time it) of each and the median of the per-pair ratio `b / a`.

use airgun::integrator::{self, Options};
use airgun::Integrator;
use airgun_benches::{benchmark_model, shoot};
use std::time::Instant;

fn build(name: &str, tol: f64) -> Integrator {
    let entry = integrator::entry(name).unwrap_or_else(|| panic!("unknown integrator {name}"));
    (entry.build)(&Options::at(tol))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut args = std::env::args().skip(1);
    let pairs: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(500);
    let tol: f64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1e-7);
    let a_name = args.next().unwrap_or_else(|| "ndf".into());
    let b_name = args.next().unwrap_or_else(|| "ndf-modal".into());
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(40);
    let m = benchmark_model(n);
    let (a, b) = (build(&a_name, tol), build(&b_name, tol));
    let time = |i: &Integrator| {
        let start = Instant::now();
        std::hint::black_box(shoot(&m, i).muzzle_velocity);
        start.elapsed().as_secs_f64()
    };
    // Warm up both.
    for _ in 0..pairs.min(20) {
        time(&a);
        time(&b);
    }
    let (mut ta, mut tb, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..pairs {
        // Alternate which goes first.
        let (x, y) = if k % 2 == 0 {
            (time(&a), time(&b))
        } else {
            let y = time(&b);
            (time(&a), y)
        };
        ta.push(x);
        tb.push(y);
        ratio.push(y / x);
    }
    let (sa, sb) = (shoot(&m, &a), shoot(&m, &b));
    println!(
        "n = {n}, rtol = atol = {tol:e}, {pairs} pairs: {a_name} {:.3} ms ({} steps, v = {:.9} m/s), \
         {b_name} {:.3} ms ({} steps, v = {:.9} m/s), median ratio {b_name} / {a_name} = {:.4}",
        median(ta) * 1e3,
        sa.stats.steps,
        sa.muzzle_velocity,
        median(tb) * 1e3,
        sb.stats.steps,
        sb.muzzle_velocity,
        median(ratio)
    );
}
