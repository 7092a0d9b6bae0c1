//! Comparison 1 of the validation (four calibrations and the 20 predictions
//! of Table 2); target: under 2 s.

use airgun_validation::{calibrate_all, VARIANTS};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;

fn comparison1(c: &mut Criterion) {
    let mut g = c.benchmark_group("validation");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("calibrate_and_predict", |b| {
        b.iter(|| black_box(calibrate_all(&VARIANTS[0]).expect("calibration").rms()))
    });
    g.finish();
}

criterion_group!(benches, comparison1);
criterion_main!(benches);
