//! Is the spring chain's step set by stability? The native NDF with its
//! highest order capped at 5, 4, 3 and 2 and with its stability-limit
//! detection (`NdfSettings::stability_limit_detection`), and (feature `cvode`) CVODE with
//! and without its stability-limit detection and capped at order 2, on the
//! benchmark shot at
//! several element counts, at rtol = atol = TOL (with the port law's width a
//! shot at TOL uses, `airgun::flow_regularisation_for`): steps, time and the
//! muzzle-velocity error against the NDF at 1e-10 with the same elements.
//!
//! `cargo run --release -p airgun-benches --features cvode --example
//! stability_limit -- [TOL] [N...]` (default 1e-8 and 256 1024 4096).

use airgun::solve::{ndf, NdfSettings, SolveResult, Stats};
use airgun::Hybrid;
use airgun_benches::benchmark_model;
use std::time::Instant;

/// Muzzle velocity (the pellet's velocity at the terminal event) or the
/// failure, steps and wall time.
type Outcome = (Result<f64, String>, u64, f64);

/// Run `f` on `sys`.
fn run(
    f: impl Fn(&Hybrid, &[f64], airgun::model::Mode) -> SolveResult<(Vec<f64>, Stats)>,
    sys: &Hybrid,
) -> Outcome {
    let y0 = sys.0.initial_state();
    let mode = sys.0.initial_mode(&y0);
    let start = Instant::now();
    let r = f(sys, &y0, mode);
    let t = start.elapsed().as_secs_f64();
    match r {
        Ok((y, st)) => (Ok(y[sys.0.layout().v_b()]), st.steps, t),
        Err(e) => (Err(e.to_string()), 0, t),
    }
}

fn native(
    order: usize,
    tol: f64,
    stald: bool,
) -> impl Fn(&Hybrid, &[f64], airgun::model::Mode) -> SolveResult<(Vec<f64>, Stats)> {
    move |sys, y0, mode| {
        let s = NdfSettings {
            rtol: tol,
            atol: tol,
            max_order: order,
            stability_limit_detection: stald,
            ..NdfSettings::default()
        };
        ndf(sys, 0.0, y0, mode, &s, |_, _, _| {}).map(|s| (s.y, s.stats))
    }
}

#[cfg(feature = "cvode")]
fn cvode(
    stald: bool,
    tol: f64,
    max_order: usize,
) -> impl Fn(&Hybrid, &[f64], airgun::model::Mode) -> SolveResult<(Vec<f64>, Stats)> {
    move |sys, y0, mode| {
        let s = airgun::solve::CvodeSettings {
            rtol: tol,
            atol: tol,
            stability_limit_detection: stald,
            max_order,
            ..airgun::solve::CvodeSettings::default()
        };
        airgun::solve::cvode(sys, 0.0, y0, mode, &s, |_, _, _| {}).map(|s| (s.y, s.stats))
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let tol: f64 = args.first().and_then(|a| a.parse().ok()).unwrap_or(1e-8);
    let counts: Vec<usize> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|a| a.parse().expect("element counts"))
            .collect()
    } else {
        vec![256, 1024, 4096]
    };
    println!("| n | integrator | steps | error | wall (s) |");
    println!("|---|---|---|---|---|");
    for n in counts {
        let m = benchmark_model(n);
        let (reference, _, _) = run(native(5, 1e-10, false), &Hybrid(&m));
        let widened = m
            .with_flow_regularisation(airgun::flow_regularisation_for(tol))
            .expect("a width in range");
        let sys = Hybrid(&widened);
        let reference = reference.expect("the reference shot fires");
        let mut variants: Vec<(String, Outcome)> = Vec::new();
        for order in [5, 4, 3, 2] {
            variants.push((
                format!("ndf, orders <= {order}"),
                run(native(order, tol, false), &sys),
            ));
        }
        variants.push((
            "ndf, stald, orders <= 5".to_string(),
            run(native(5, tol, true), &sys),
        ));
        #[cfg(feature = "cvode")]
        for (stald, order) in [(false, 5), (true, 5), (false, 2)] {
            let name = format!(
                "cvode{}, orders <= {order}",
                if stald { ", stald" } else { "" }
            );
            variants.push((name, run(cvode(stald, tol, order), &sys)));
        }
        for (name, (v, steps, t)) in variants {
            let err = match v {
                Ok(v) => format!("{:.1e}", ((v - reference) / reference).abs()),
                Err(e) => format!("failed: {}", e.lines().next().unwrap_or("")),
            };
            println!("| {n} | {name} | {steps} | {err} | {t:.2} |");
        }
    }
}
