//! Which component sets the test set's digits: the signed mixed error
//! `(y_i - ref_i) / (atol/rtol + |ref_i|)` of every component of one problem
//! at `t_end`, for one method at tolerances 1e-4 to 1e-10.
//!
//! `cargo run --release -p airgun-testset --example components -- ROBER ndf`
//! (add `--features cvode` for `cvode`).
use airgun_testset::{problems, solve, Method};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map(String::as_str).unwrap_or("ROBER");
    let method = Method::by_name(args.get(2).map(String::as_str).unwrap_or("ndf")).expect("method");
    let p = problems::by_name(name).expect("problem");
    for k in 4..=10 {
        let rtol = 10f64.powi(-k);
        match solve(&p, method, rtol) {
            Ok((y, st)) => {
                let e: Vec<String> = y
                    .iter()
                    .zip(&p.reference)
                    .map(|(a, r)| format!("{:9.2e}", (a - r) / (p.atol_per_rtol + r.abs())))
                    .collect();
                println!(
                    "1e-{k:<2} {:5.2} steps {:6} | {}",
                    p.mixed_digits(&y),
                    st.steps,
                    e.join(" ")
                );
            }
            Err(e) => println!("1e-{k} failed {e}"),
        }
    }
}
