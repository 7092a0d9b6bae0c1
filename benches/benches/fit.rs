//! `airgun fit` against its targets (issue 16): all 24 cells of Table 2 with
//! six free parameters (one skirt friction coefficient per pellet, the
//! breaking force and the piston seal friction), with and without the
//! leave-one-out refits, and a one-parameter fit to one 10-shot chronograph
//! string. `cargo bench -p airgun-benches --bench fit` (about three minutes:
//! ten samples of fits of 1-15 s).

use airgun_fit::{data, fit, FitOptions, FitSettings, FreeSpec, Problem};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn table2_problem() -> Problem {
    let rows = data::parse(
        "table2.csv",
        include_str!("../../validation/data/table2.csv"),
    )
    .expect("Table 2 parses");
    let specs = [
        FreeSpec::grouped("pellet:pellet.skirt_friction").unwrap(),
        FreeSpec::shared("pellet.breaking_force_kgf=0:20").unwrap(),
        FreeSpec::shared("piston.seal_friction_kgf=0:20").unwrap(),
    ];
    Problem::new(rows, &specs, FitSettings::default()).expect("the problem builds")
}

fn string_problem() -> Problem {
    let rows = data::parse(
        "string.csv",
        "gun,pellet,string_fps\n\
         rs2,jsb-0.670,806;809;805;807;810;804;808;806;807;809\n",
    )
    .expect("the string parses");
    let specs = [FreeSpec::shared("pellet.skirt_friction=0:1").unwrap()];
    Problem::new(rows, &specs, FitSettings::default()).expect("the problem builds")
}

fn fits(c: &mut Criterion) {
    let mut g = c.benchmark_group("fit");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("string10_1param", |b| {
        b.iter(|| {
            let p = string_problem();
            black_box(
                fit(
                    &p,
                    FitOptions {
                        cross_validate: false,
                    },
                )
                .unwrap(),
            )
        })
    });
    g.measurement_time(Duration::from_secs(30));
    g.bench_function("table2_6params", |b| {
        b.iter(|| {
            let p = table2_problem();
            black_box(
                fit(
                    &p,
                    FitOptions {
                        cross_validate: false,
                    },
                )
                .unwrap(),
            )
        })
    });
    g.measurement_time(Duration::from_secs(120));
    g.bench_function("table2_6params_with_loo", |b| {
        b.iter(|| {
            let p = table2_problem();
            black_box(fit(&p, FitOptions::default()).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, fits);
criterion_main!(benches);
