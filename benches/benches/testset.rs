//! The stiff test set (`airgun-testset`): each problem with the native NDF
//! and BDF, diffsol's BDF and (feature `cvode`) CVODE at rtol 1e-6 and
//! 1e-9 with the test set's absolute tolerances. The full table, with
//! digits and work counters at every tolerance, is `paper/TESTSET.md`
//! (`just testset`).

use airgun_testset::{problems, solve, Method};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn testset(c: &mut Criterion) {
    let methods: Vec<Method> = Method::all()
        .into_iter()
        .filter(|m| matches!(m.name(), "ndf" | "native-bdf" | "bdf" | "cvode"))
        .collect();
    for p in problems::all() {
        let mut g = c.benchmark_group(format!("testset/{}", p.name));
        g.sample_size(10)
            .measurement_time(Duration::from_secs(2))
            .warm_up_time(Duration::from_millis(300));
        for &m in &methods {
            for rtol in [1e-6, 1e-9] {
                g.bench_with_input(BenchmarkId::new(m.name(), rtol), &rtol, |b, &rtol| {
                    b.iter(|| black_box(solve(&p, m, rtol).expect("solves").0[0]))
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, testset);
criterion_main!(benches);
