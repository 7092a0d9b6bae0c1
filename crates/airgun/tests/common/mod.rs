//! Helpers shared by the integration tests.
#![allow(dead_code)]

use airgun::model::{EventKind, Mode, Model};
use airgun::solve::{euler, EulerSettings, Solution};
use airgun::{Hybrid, Setup};

/// The benchmark setup with `--set` style overrides applied.
pub fn setup_with(sets: &[&str]) -> Setup {
    let mut s = Setup::benchmark();
    for a in sets {
        s.set(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// The `--set` overrides that remove the benchmark's wire-spring geometry
/// (to give the spring as catalogue values or a force table instead).
pub const NO_WIRE_SPRING: [&str; 5] = [
    "spring.total_coils=none",
    "spring.outside_diameter_mm=none",
    "spring.wire_diameter_mm=none",
    "spring.shear_modulus_gpa=none",
    "spring.density_kg_m3=none",
];

/// Composite Simpson's rule for `int_a^b f` on `n` (even) panels.
pub fn simpson(f: impl Fn(f64) -> f64, (a, b): (f64, f64), n: usize) -> f64 {
    assert!(n % 2 == 0, "Simpson's rule needs an even panel count");
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| if i % 2 == 1 { 4.0 } else { 2.0 } * f(a + i as f64 * h))
        .sum();
    (f(a) + inner + f(b)) * h / 3.0
}

/// Model of the benchmark with overrides.
pub fn model_with(sets: &[&str]) -> Model {
    setup_with(sets).model().expect("valid model")
}

/// Integrate with Euler from a given state and mode, recording every state.
pub fn run(
    model: &Model,
    y0: &[f64],
    mode0: Mode,
    dt: f64,
    t_end: f64,
    mut each: impl FnMut(f64, &[f64], &Mode),
) -> Solution<Mode, EventKind> {
    let s = EulerSettings {
        dt,
        t_end,
        ..EulerSettings::default()
    };
    euler(&Hybrid(model), 0.0, y0, mode0, &s, |t, y, m| each(t, y, m)).expect("integration")
}
