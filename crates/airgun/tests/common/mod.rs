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
