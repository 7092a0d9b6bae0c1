//! An experiment on the native NDF's tolerance proportionality: the test
//! set's digits per decade when the tolerance handed to the NDF is mapped as
//! `tol_int = pivot (tol / pivot)^e` (tolerances 1e-4 to 1e-10, as in
//! `paper/TESTSET.md`). With error-per-step control an order-`q` method's
//! global error goes like `tol^(q / (q + 1))`, so `e = 6/5` would undo it
//! at order 5.
//!
//! `cargo run --release -p airgun-testset --example proportional -- E PIVOT`
//! (defaults 1 and 1e-7: the NDF as it is).
use airgun_testset::{least_squares_slope, problems, solve, Method};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let e: f64 = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(1.0);
    let pivot: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1e-7);
    for p in problems::all() {
        let (mut pts, mut steps) = (vec![], 0);
        let mut line = String::new();
        for k in 4..=10 {
            let tol = 10f64.powi(-k);
            let ti = pivot * (tol / pivot).powf(e);
            let (y, st) = solve(&p, Method::Ndf, ti).expect("solved");
            let d = p.mixed_digits(&y);
            pts.push((k as f64, d));
            steps += st.steps;
            line += &format!(" {d:5.2}");
        }
        println!(
            "{:6} {:.2}/dec steps {:7} |{}",
            p.name,
            least_squares_slope(&pts).expect("seven tolerances"),
            steps,
            line
        );
    }
}
