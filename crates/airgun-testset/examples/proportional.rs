//! An experiment on the native NDF's tolerance proportionality: the test
//! set's digits per decade when the tolerance handed to the NDF is mapped as
//! `tol_int = pivot (tol / pivot)^e` (tolerances 1e-4 to 1e-10, as in
//! `paper/TESTSET.md`). With error-per-step control an order-`q` method's
//! global error goes like `tol^(q / (q + 1))`, so `e = 6/5` would undo it
//! at order 5.
//!
//! `cargo run --release -p airgun-testset --example proportional -- E PIVOT`
//! (defaults 1 and 1e-7: the NDF as it is).
use airgun_testset::{problems, solve, Method};

fn slope(xs: &[f64], ys: &[f64]) -> f64 {
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let e: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let pivot: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1e-7);
    for p in problems::all() {
        let (mut xs, mut ys, mut steps) = (vec![], vec![], 0);
        let mut line = String::new();
        for k in 4..=10 {
            let tol = 10f64.powi(-k);
            let ti = pivot * (tol / pivot).powf(e);
            let (y, st) = solve(&p, Method::Ndf, ti).expect("solved");
            let d = p.mixed_digits(&y);
            xs.push(k as f64);
            ys.push(d);
            steps += st.steps;
            line += &format!(" {d:5.2}");
        }
        println!(
            "{:6} {:.2}/dec steps {:7} |{}",
            p.name,
            slope(&xs, &ys),
            steps,
            line
        );
    }
}
