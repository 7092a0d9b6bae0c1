//! The native NDF/BDF integrator on systems with closed-form solutions:
//! a harmonic oscillator next to a stiff relaxation (terminal event at the
//! first zero), and a bouncing ball (non-terminal events that edit the
//! state, so the method restarts).

use airgun_solve::{ndf, Formula, HybridSystem, Jump, NdfSettings, Solution, StopReason};

mod common;

use common::{Ball, Osc, E, G, H, LAMBDA, W};

fn settings(formula: Formula, tol: f64, t_end: f64) -> NdfSettings {
    NdfSettings {
        formula,
        rtol: tol,
        atol: tol,
        t_end,
        h0: Some(1e-4),
        ..NdfSettings::default()
    }
}

#[test]
fn the_event_time_and_state_match_the_closed_form_for_both_formulas() {
    let exact_t = std::f64::consts::FRAC_PI_2 / W;
    for formula in [Formula::Ndf, Formula::Bdf] {
        let mut errors = Vec::new();
        for tol in [1e-5, 1e-7, 1e-9] {
            let s = settings(formula, tol, 10.0);
            let sol = ndf(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, |_, _, _| {}).unwrap();
            assert_eq!(sol.stop, StopReason::Terminal("zero"));
            let err_t = (sol.t - exact_t).abs();
            let err_v = (sol.y[1] + W).abs();
            assert!(
                err_t < 100.0 * tol,
                "{formula:?} tol {tol}: time error {err_t:e}"
            );
            assert!(
                err_v < 300.0 * tol,
                "{formula:?} tol {tol}: velocity error {err_v:e}"
            );
            // The relaxed component follows x within x'/lambda.
            assert!((sol.y[2] - sol.y[0]).abs() < 2.0 * W / LAMBDA + 10.0 * tol);
            errors.push(err_t);
        }
        // Tightening the tolerance by 100 must buy at least a factor 10.
        assert!(
            errors[1] < 0.1 * errors[0] && errors[2] < 0.1 * errors[1],
            "{formula:?}: {errors:?}"
        );
    }
}

#[test]
fn a_bouncing_ball_restarts_after_each_impact_at_the_closed_form_times() {
    let t1 = (2.0 * H / G).sqrt();
    let v1 = G * t1;
    let exact = [t1, t1 + 2.0 * E * v1 / G, t1 + 2.0 * E * v1 / G * (1.0 + E)];
    let s = settings(Formula::Ndf, 1e-9, 10.0);
    let sol: Solution<u8, &'static str> = ndf(&Ball, 0.0, &[H, 0.0], 0, &s, |_, _, _| {}).unwrap();
    assert_eq!(sol.stop, StopReason::Terminal("impact"));
    assert_eq!(sol.events.len(), 3);
    for (e, t) in sol.events.iter().zip(exact) {
        // The order-1 steps after each restart are the only inexact ones
        // for a quadratic (measured: 1.5e-9 s at the second impact).
        assert!((e.t - t).abs() < 2e-8, "impact at {} vs {t}", e.t);
    }
    assert!(sol.stats.steps > 0 && sol.stats.factorisations > 0 && sol.stats.root_evals > 3);
}

#[test]
fn bad_settings_are_refused_with_the_field_and_range() {
    let d = NdfSettings::default;
    let cases = [
        (NdfSettings { rtol: 0.0, ..d() }, "rtol"),
        (
            NdfSettings {
                atol: f64::NAN,
                ..d()
            },
            "atol",
        ),
        (
            NdfSettings {
                max_order: 0,
                ..d()
            },
            "max_order",
        ),
        (
            NdfSettings {
                max_order: 6,
                ..d()
            },
            "max_order",
        ),
        (
            NdfSettings {
                newton_tol: 1.0,
                ..d()
            },
            "newton_tol",
        ),
        (
            NdfSettings {
                non_stiff_rate: -0.1,
                ..d()
            },
            "non_stiff_rate",
        ),
        (
            NdfSettings {
                non_stiff_rate: 1.0,
                ..d()
            },
            "non_stiff_rate",
        ),
        (
            NdfSettings {
                h0: Some(1.0),
                t_end: 0.5,
                ..d()
            },
            "h0",
        ),
    ];
    for (s, field) in cases {
        let e = ndf(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, |_, _, _| {}).unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with(field) && msg.contains("must be"), "{msg}");
    }
}

/// A ball whose impact handler puts it back a hair above the floor with no
/// rebound: under gravity it crosses the floor again at once, forever.
struct Sticky;

impl HybridSystem for Sticky {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        2
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -G;
    }
    fn roots(&self, _: &(), _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _t: f64,
        y: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        y[0] = 1e-300;
        y[1] = 0.0;
        Ok(Jump {
            mode: (),
            event: "impact",
            terminal: false,
        })
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 1)]
    }
    fn jacobian(&self, _: &(), _t: f64, _y: &[f64], vals: &mut [f64]) {
        vals[0] = 1.0;
    }
}

#[test]
fn chattering_events_end_the_run_with_a_message() {
    let s = settings(Formula::Ndf, 1e-6, 1.0);
    let e = ndf(&Sticky, 0.0, &[0.1, 0.0], (), &s, |_, _, _| {}).unwrap_err();
    assert!(e.to_string().contains("chatter"), "{e}");
}
