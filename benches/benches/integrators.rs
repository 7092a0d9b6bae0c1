//! Speed of the integrators on the benchmark shot.
//!
//! * `shot40`: the benchmark with 40 elements, each integrator at settings that
//!   give 1e-6 relative accuracy in muzzle velocity (target: best under 1 ms).
//! * `paper_closure`: Euler, the best adaptive integrator (native NDF) and
//!   diffsol's BDF at the energy closure the paper reports (0.0033 J), side by
//!   side (target: 100x).
//! * `elements`: cost per shot from 10 to 10,000 elements for each
//!   integrator and linear solver where affordable (the 10,000-element case
//!   runs the partitioned scheme, the native NDF, the modal scheme and the
//!   NDF / modal composite; every integrator up to
//!   10,000 is in the study, `paper/NUMERICS.md` section 5).

use airgun::solve::{LinearSolverKind as L, Method as M};
use airgun::Integrator;
use airgun_benches::*;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn shot40(c: &mut Criterion) {
    let m = benchmark_model(40);
    let mut g = c.benchmark_group("shot40");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    let cases = [
        ("ndf", best_at_1e6()),
        ("modal", modal_at_1e6()),
        ("ndf_modal", ndf_modal_at_1e6()),
        ("bdf_bordered", diffsol_bdf_at_1e6()),
        (
            "bdf_sparse",
            Integrator::adaptive(M::Bdf, L::Sparse, 1e-8, 1e-6),
        ),
        (
            "bdf_dense",
            Integrator::adaptive(M::Bdf, L::Dense, 1e-8, 1e-6),
        ),
        (
            "esdirk34_bordered",
            Integrator::adaptive(M::Esdirk34, L::Bordered, 1e-9, 1e-7),
        ),
        (
            "trbdf2_bordered",
            Integrator::adaptive(M::TrBdf2, L::Bordered, 1e-10, 1e-9),
        ),
        (
            "tsit45",
            Integrator::adaptive(M::Tsit45, L::Dense, 1e-7, 1e-6),
        ),
        // Tsit45 switching to the NDF where stiff, at the NDF's default
        // tolerance (its error there: 3.3e-7).
        (
            "tsit45_ndf",
            Integrator::Switching {
                rtol: 1e-7,
                atol: 1e-7,
            },
        ),
        // SUNDIALS CVODE at the native NDF's default tolerance (its error
        // there: 3.3e-7 against 1e-6 for the others' settings here).
        #[cfg(feature = "cvode")]
        (
            "cvode",
            Integrator::Cvode {
                rtol: 1e-7,
                atol: 1e-7,
                defaults: false,
            },
        ),
    ];
    for (name, integ) in cases {
        g.bench_function(name, |b| {
            b.iter(|| black_box(shoot(&m, &integ).muzzle_velocity))
        });
    }
    g.finish();
}

fn paper_closure(c: &mut Criterion) {
    let m = benchmark_model(40);
    let mut g = c.benchmark_group("paper_closure");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    let euler = Integrator::Euler { dt: EULER_PAPER_DT };
    g.bench_function("euler", |b| {
        b.iter(|| black_box(shoot(&m, &euler).energy.closure))
    });
    let best = adaptive_at_paper_closure();
    g.bench_function("ndf", |b| {
        b.iter(|| black_box(shoot(&m, &best).energy.closure))
    });
    let bdf = diffsol_bdf_at_paper_closure();
    g.bench_function("bdf_bordered", |b| {
        b.iter(|| black_box(shoot(&m, &bdf).energy.closure))
    });
    g.finish();
}

fn elements(c: &mut Criterion) {
    let mut g = c.benchmark_group("elements");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [10usize, 40, 160, 640, 2560] {
        let m = benchmark_model(n);
        let mut cases: Vec<(&str, Integrator)> = vec![
            ("ndf", best_at_1e6()),
            ("modal", modal_at_1e6()),
            ("ndf_modal", ndf_modal_at_1e6()),
            ("bdf_bordered", diffsol_bdf_at_1e6()),
            ("partitioned", partitioned_at_1e6()),
        ];
        if n <= 640 {
            cases.push((
                "bdf_sparse",
                Integrator::adaptive(M::Bdf, L::Sparse, 1e-8, 1e-6),
            ));
            cases.push((
                "esdirk34_bordered",
                Integrator::adaptive(M::Esdirk34, L::Bordered, 1e-8, 1e-6),
            ));
            cases.push((
                "tsit45",
                Integrator::adaptive(M::Tsit45, L::Dense, 1e-8, 1e-6),
            ));
        }
        if n <= 160 {
            cases.push((
                "bdf_dense",
                Integrator::adaptive(M::Bdf, L::Dense, 1e-8, 1e-6),
            ));
            cases.push((
                "trbdf2_bordered",
                Integrator::adaptive(M::TrBdf2, L::Bordered, 1e-8, 1e-6),
            ));
        }
        if n <= 40 {
            cases.push(("euler_2e-8", Integrator::Euler { dt: 2e-8 }));
        }
        #[cfg(feature = "cvode")]
        cases.push((
            "cvode",
            Integrator::Cvode {
                rtol: 1e-7,
                atol: 1e-7,
                defaults: false,
            },
        ));
        for (name, integ) in cases {
            g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
                b.iter(|| black_box(shoot(&m, &integ).muzzle_velocity))
            });
        }
    }
    g.finish();
}

/// 10,000 elements: the partitioned scheme and the native NDF (about 50 s
/// a shot; diffsol's methods there are in `paper/NUMERICS.md` section 5).
fn elements_10k(c: &mut Criterion) {
    let mut g = c.benchmark_group("elements");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(1));
    let m = benchmark_model(10_000);
    for (name, integ) in [
        ("partitioned", partitioned_at_1e6()),
        ("ndf", best_at_1e6()),
        ("modal", modal_at_1e6()),
        ("ndf_modal", ndf_modal_at_1e6()),
    ] {
        g.bench_with_input(BenchmarkId::new(name, 10_000), &10_000, |b, _| {
            b.iter(|| black_box(shoot(&m, &integ).muzzle_velocity))
        });
    }
    g.finish();
}

criterion_group!(benches, shot40, paper_closure, elements, elements_10k);
criterion_main!(benches);
