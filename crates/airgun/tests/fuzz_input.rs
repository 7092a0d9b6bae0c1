//! Fuzzing the input layer with seeded proptest: arbitrary text as input
//! files, the presets with their numbers replaced by arbitrary values, and
//! arbitrary `--set` assignments. Nothing may panic; whatever is accepted must
//! fire a shot that ends with a result or an error.

use airgun::{fire, Setup, ShotSettings, GUN_PRESETS, PELLET_PRESETS};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// `AIRGUN_FUZZ_SCALE=N` multiplies the case counts (for long local campaigns).
fn scale() -> u32 {
    std::env::var("AIRGUN_FUZZ_SCALE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1)
}

fn runner(cases: u32, seed: u8) -> TestRunner {
    let config = Config {
        cases: cases * scale(),
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(
        config,
        TestRng::from_seed(RngAlgorithm::ChaCha, &[seed; 32]),
    )
}

/// Fire briefly if the element count is affordable; any outcome or error is
/// fine. Returns whether a shot was fired.
fn try_fire(s: &Setup) -> bool {
    if let Ok(m) = s.model() {
        if m.nodes() <= 200 {
            let settings = ShotSettings {
                t_end: 0.03,
                ..ShotSettings::default()
            };
            let _ = fire(&m, &settings);
            return true;
        }
    }
    false
}

#[test]
fn arbitrary_text_never_panics() {
    let mut r = runner(2000, 1);
    r.run(&(".{0,200}", ".{0,200}"), |(g, p)| {
        if let Ok(s) = Setup::from_text("gun", &g, "pellet", &p) {
            let _ = s.model();
        }
        Ok(())
    })
    .unwrap();
}

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| format!("{v:?}")),
        (-1e3..1e3f64).prop_map(|v| format!("{v}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("\"text\"".to_string()),
        Just("true".to_string()),
        (0i64..100).prop_map(|v| v.to_string()),
    ]
}

#[test]
fn presets_with_arbitrary_numbers_are_rejected_or_fired_cleanly() {
    let gun = GUN_PRESETS[0].1;
    let pellet = PELLET_PRESETS[2].1;
    // The lines of the form `key = number`, which the fuzzer rewrites.
    let numeric = |text: &str| -> Vec<usize> {
        text.lines()
            .enumerate()
            .filter(|(_, l)| {
                l.split_once('=').is_some_and(|(_, v)| {
                    v.split('#').next().unwrap().trim().parse::<f64>().is_ok()
                })
            })
            .map(|(i, _)| i)
            .collect()
    };
    let (gl, pl) = (numeric(gun), numeric(pellet));
    // Replace the number on `line` by `v`, or by the number times `scale` if `v` is empty.
    let edit = |text: &str, line: usize, v: &str, scale: f64| -> String {
        text.lines()
            .enumerate()
            .map(|(i, l)| {
                if i != line {
                    return l.to_string();
                }
                let (k, rest) = l.split_once('=').unwrap();
                let x: f64 = rest.split('#').next().unwrap().trim().parse().unwrap();
                let v = if v.is_empty() {
                    format!("{:?}", x * scale)
                } else {
                    v.to_string()
                };
                format!("{} = {v}", k.trim())
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    // Mostly plausible values (the preset's number scaled), sometimes arbitrary ones.
    let v = || prop_oneof![2 => Just(String::new()), 1 => value()];
    let mut r = runner(400, 2);
    let fired = std::sync::atomic::AtomicUsize::new(0);
    let case = (0..gl.len(), v(), 0.2..5.0f64, 0..pl.len(), v(), 0.2..5.0f64);
    r.run(&case, |(gi, gv, gs, pi, pv, ps)| {
        let g = edit(gun, gl[gi], &gv, gs);
        let p = edit(pellet, pl[pi], &pv, ps);
        if let Ok(s) = Setup::from_text("gun", &g, "pellet", &p) {
            if try_fire(&s) {
                fired.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        }
        Ok(())
    })
    .unwrap();
    let fired = fired.into_inner();
    eprintln!(
        "{fired} of {} edited presets were valid and fired",
        400 * scale()
    );
    assert!(
        fired >= 100 * scale() as usize,
        "the fuzzer fired only {fired} shots"
    );
}

#[test]
fn arbitrary_set_assignments_never_panic() {
    let keys = prop_oneof![
        Just("chamber.port_diameter_mm".to_string()),
        Just("spring.precompression_mm".to_string()),
        Just("model.elements".to_string()),
        Just("model.spring_model".to_string()),
        Just("barrel.breech_gap_mm".to_string()),
        Just("pellet.mass_g".to_string()),
        Just("air.gamma".to_string()),
        "[a-z._]{0,30}",
    ];
    let mut r = runner(600, 3);
    r.run(&(keys, prop_oneof![value(), ".{0,20}"]), |(k, v)| {
        let mut s = Setup::benchmark();
        if s.set(&format!("{k}={v}")).is_ok() {
            let _ = try_fire(&s);
        }
        Ok(())
    })
    .unwrap();
}
