//! Comparison 1 of the validation (four calibrations and the 20 predictions
//! of Table 2; target under 2 s) and a 1,000-point sweep (target under 10 s).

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

/// A 1,000-point sweep of the benchmark shot over the port diameter; target: under 10 s.
fn sweep1000(c: &mut Criterion) {
    use airgun::sweep::{sweep, Axis};
    let base = airgun::Setup::benchmark();
    let axes = [Axis::range("chamber.port_diameter_mm=2:4:1000").expect("axis")];
    let settings = airgun::ShotSettings::default();
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    g.bench_function("benchmark_1000_points", |b| {
        b.iter(|| black_box(sweep(&base, &axes, &settings, || {}).len()))
    });
    g.finish();
}

criterion_group!(benches, comparison1, sweep1000);
criterion_main!(benches);
