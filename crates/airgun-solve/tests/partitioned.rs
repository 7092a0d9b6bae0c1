//! The partitioned integrator on a system with a closed-form solution: a
//! harmonic oscillator `x'' = -w^2 x` (explicit pair) next to a stiff linear
//! relaxation `g' = -lambda (g - x)` (implicit set), with a terminal event at
//! the first zero of `x`.

use airgun_solve::{partitioned, PartitionedSettings, StopReason};

mod common;

use common::{Bare, Osc, LAMBDA, W};

fn run(tol: f64) -> airgun_solve::Solution<(), &'static str> {
    let s = PartitionedSettings {
        rtol: tol,
        atol: tol,
        t_end: 10.0,
        h0: Some(1e-4),
        ..PartitionedSettings::default()
    };
    partitioned(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, |_, _, _| {}).unwrap()
}

#[test]
fn the_event_time_and_state_match_the_closed_form() {
    let exact_t = std::f64::consts::FRAC_PI_2 / W;
    let mut errors = Vec::new();
    for tol in [1e-4, 1e-6, 1e-8] {
        let sol = run(tol);
        assert_eq!(sol.stop, StopReason::Terminal("zero"));
        let err_t = (sol.t - exact_t).abs();
        // At the zero the velocity is -W and the relaxed g follows x within
        // x'/lambda.
        let err_v = (sol.y[1] + W).abs();
        assert!(err_t < 30.0 * tol, "tol {tol}: event time error {err_t:e}");
        assert!(err_v < 100.0 * tol, "tol {tol}: velocity error {err_v:e}");
        assert!((sol.y[2] - sol.y[0]).abs() < 2.0 * W / LAMBDA + 10.0 * tol);
        errors.push(err_t);
    }
    // Tightening the tolerance by 100 must buy at least a factor 10.
    assert!(
        errors[1] < 0.1 * errors[0] && errors[2] < 0.1 * errors[1],
        "{errors:?}"
    );
}

#[test]
fn a_system_without_a_partition_is_refused_with_a_message() {
    let e = partitioned(
        &Bare,
        0.0,
        &[0.0],
        (),
        &PartitionedSettings::default(),
        |_, _, _| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("partition"), "{e}");
}

#[test]
fn bad_settings_are_refused_with_the_field_and_range() {
    let cases = [
        (
            PartitionedSettings {
                rtol: 0.0,
                ..PartitionedSettings::default()
            },
            "rtol",
        ),
        (
            PartitionedSettings {
                atol: f64::NAN,
                ..PartitionedSettings::default()
            },
            "atol",
        ),
        (
            PartitionedSettings {
                stability_safety: 1.5,
                ..PartitionedSettings::default()
            },
            "stability_safety",
        ),
        (
            PartitionedSettings {
                h0: Some(1.0),
                t_end: 0.5,
                ..PartitionedSettings::default()
            },
            "h0",
        ),
    ];
    for (s, field) in cases {
        let e = partitioned(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, |_, _, _| {}).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with(field) && msg.contains("must be"), "{msg}");
    }
}
