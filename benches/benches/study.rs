//! Every integrator at 40 and at 4096 elements (the benches of the numerics
//! study, `paper/NUMERICS.md`): one fixed setting per integrator, the same at
//! both counts, so the ratio of the two medians is the cost growth. The
//! accuracy each setting reaches at each count is measured in section 5 of
//! the study. Explicit Euler runs at 40 elements only: at a step it can
//! afford it is unstable on the 4096-element spring (section 5).
//!
//! The settings are those of section 5 of the study (each reaches 1e-6 in
//! muzzle velocity at 40 elements), except TR-BDF2 at 1e-6 (it needs 1e-9,
//! 80 s a shot at 4096 elements). `cargo bench -p airgun-benches --bench
//! study` (the 4096-element group takes about ten minutes: ten samples of
//! shots of 1-25 s).

use airgun::solve::{LinearSolverKind as L, Method as M};
use airgun::Integrator;
use airgun_benches::*;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn cases() -> Vec<(&'static str, Integrator)> {
    vec![
        (
            "bdf_bordered",
            Integrator::adaptive(M::Bdf, L::Bordered, 1e-7, 1e-7),
        ),
        (
            "trbdf2_bordered",
            Integrator::adaptive(M::TrBdf2, L::Bordered, 1e-6, 1e-6),
        ),
        (
            "esdirk34_bordered",
            Integrator::adaptive(M::Esdirk34, L::Bordered, 1e-7, 1e-7),
        ),
        (
            "tsit45",
            Integrator::adaptive(M::Tsit45, L::Dense, 1e-7, 1e-7),
        ),
        ("partitioned", Integrator::partitioned(1e-6)),
        ("ndf", Integrator::ndf(1e-7)),
    ]
}

fn study(c: &mut Criterion) {
    let mut g = c.benchmark_group("study");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(2));
    for n in [40usize, 4096] {
        let m = benchmark_model(n);
        let mut all = cases();
        if n == 40 {
            all.push(("euler_2e-8", Integrator::Euler { dt: 2e-8 }));
        }
        for (name, integ) in all {
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| black_box(shoot(&m, &integ).muzzle_velocity))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, study);
criterion_main!(benches);
