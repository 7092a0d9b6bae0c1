//! CVODE (feature `cvode`) through the event loop, on the closed-form
//! systems of the native NDF's tests: the oscillator's terminal event and
//! the bouncing ball's restarts, located by CVODE's own root finder.
#![cfg(feature = "cvode")]

use airgun_solve::{
    cvode, integrate_dense, CvodeSettings, CvodeStepper, Limits, SolveError, StopReason,
};

mod common;

use common::{harmonic, Ball, Osc, E, G, H, LAMBDA, W};

fn settings(tol: f64, t_end: f64) -> CvodeSettings {
    CvodeSettings {
        rtol: tol,
        atol: tol,
        t_end,
        ..CvodeSettings::default()
    }
}

#[test]
fn the_event_time_and_state_match_the_closed_form() {
    let exact_t = std::f64::consts::FRAC_PI_2 / W;
    let mut errors = Vec::new();
    for tol in [1e-5, 1e-7, 1e-9] {
        let sol = cvode(
            &Osc,
            0.0,
            &[1.0, 0.0, 1.0],
            (),
            &settings(tol, 10.0),
            |_, _, _| {},
        )
        .unwrap();
        assert_eq!(sol.stop, StopReason::Terminal("zero"));
        let err_t = (sol.t - exact_t).abs();
        assert!(err_t < 100.0 * tol, "tol {tol}: time error {err_t:e}");
        assert!((sol.y[1] + W).abs() < 300.0 * tol);
        assert!((sol.y[2] - sol.y[0]).abs() < 2.0 * W / LAMBDA + 10.0 * tol);
        assert!(
            sol.stats.jacobian_evals > 0 && sol.stats.factorisations >= sol.stats.jacobian_evals
        );
        assert!(sol.stats.newton_iterations >= sol.stats.steps);
        errors.push(err_t);
    }
    assert!(errors[2] < 0.1 * errors[0], "{errors:?}");
}

#[test]
fn a_bouncing_ball_restarts_after_each_impact_at_the_closed_form_times() {
    let t1 = (2.0 * H / G).sqrt();
    let v1 = G * t1;
    let exact = [t1, t1 + 2.0 * E * v1 / G, t1 + 2.0 * E * v1 / G * (1.0 + E)];
    let sol = cvode(
        &Ball,
        0.0,
        &[H, 0.0],
        0,
        &settings(1e-9, 10.0),
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(sol.stop, StopReason::Terminal("impact"));
    assert_eq!(sol.events.len(), 3);
    for (e, t) in sol.events.iter().zip(exact) {
        assert!((e.t - t).abs() < 1e-7, "impact at {} vs {t}", e.t);
    }
}

#[test]
fn bad_settings_are_refused_and_a_time_limit_is_reached() {
    let bad = CvodeSettings {
        max_order: 6,
        ..CvodeSettings::default()
    };
    let err = cvode(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &bad, |_, _, _| {}).unwrap_err();
    assert!(
        matches!(
            err,
            SolveError::BadSetting {
                field: "max_order",
                ..
            }
        ),
        "{err}"
    );
    for (field, bad) in [
        (
            "newton_coefficient",
            CvodeSettings {
                newton_coefficient: 1.0,
                ..CvodeSettings::default()
            },
        ),
        (
            "first_step_growth",
            CvodeSettings {
                first_step_growth: 0.5,
                ..CvodeSettings::default()
            },
        ),
    ] {
        let err = cvode(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &bad, |_, _, _| {}).unwrap_err();
        assert!(
            matches!(err, SolveError::BadSetting { field: f, .. } if f == field),
            "{err}"
        );
    }
    // The gun's stricter Newton and first-step growth run the same problem.
    let strict = CvodeSettings {
        newton_coefficient: 1e-3,
        newton_matrix_every_step: true,
        first_step_growth: 100.0,
        ..settings(1e-8, 0.3)
    };
    let sol = cvode(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &strict, |_, _, _| {}).unwrap();
    assert_eq!(sol.stop, StopReason::TimeLimit);
    assert!(
        sol.stats.jacobian_evals >= sol.stats.steps,
        "{:?}",
        sol.stats
    );
    // Stopping before the event: the stop time is honoured exactly.
    let sol = cvode(
        &Osc,
        0.0,
        &[1.0, 0.0, 1.0],
        (),
        &settings(1e-8, 0.3),
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(sol.stop, StopReason::TimeLimit);
    assert_eq!(sol.t, 0.3);
    assert!((sol.y[0] - (W * 0.3).cos()).abs() < 1e-6);
}

#[test]
fn output_at_requested_times_comes_from_cvodes_interpolant() {
    let ode = harmonic();
    let s = CvodeSettings {
        rtol: 1e-10,
        atol: 1e-12,
        t_end: 10.0,
        ..CvodeSettings::default()
    };
    let mut stepper = CvodeStepper::new(&ode, (), &s).unwrap();
    let limits = Limits {
        t_end: 10.0,
        max_steps: 100_000,
    };
    let times: Vec<f64> = (0..=40).map(|k| 0.25 * k as f64).collect();
    let (_, ys) = integrate_dense(
        &ode,
        &mut stepper,
        (0.0, &[1.0, 0.0], ()),
        &limits,
        &times,
        |_, _, _| {},
    )
    .unwrap();
    assert_eq!(ys.len(), times.len());
    for (t, y) in times.iter().zip(&ys) {
        assert!(
            (y[0] - t.cos()).abs() < 1e-7,
            "t = {t}: {} vs {}",
            y[0],
            t.cos()
        );
    }
}

/// The error-weight callback of `block_as_one_component` computes CVODE's
/// own weights where the system has no non-stiff block (factors 1): the
/// same steps and the same answer, to the last bit.
#[test]
fn block_weights_without_a_block_are_cvodes_own() {
    let plain = settings(1e-8, 0.3);
    let weighted = CvodeSettings {
        block_as_one_component: true,
        ..plain.clone()
    };
    let run = |s: &CvodeSettings| cvode(&Osc, 0.0, &[1.0, 0.0, 1.0], (), s, |_, _, _| {}).unwrap();
    let (a, b) = (run(&plain), run(&weighted));
    assert_eq!(a.stats.steps, b.stats.steps);
    assert_eq!(a.stats.rhs_evals, b.stats.rhs_evals);
    assert_eq!(a.y, b.y);
}
