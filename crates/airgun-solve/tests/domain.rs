//! The edge of what a method can do: states the system refuses are
//! rejected steps (or, for the fixed-step Euler, an error that names the
//! step that would stay in the domain), and the smallest step is relative to
//! the run's span, not to the final time.

use airgun_solve::{
    euler, ndf, EulerSettings, HybridSystem, Jump, NdfSettings, SolveError, StopReason,
};

mod common;

use common::{Osc, W};

/// `y' = -k y`, refused below zero (a gas mass, say): explicit Euler with
/// `h k > 1` steps across zero.
struct Decay(f64);

const K: f64 = 1e3;

impl HybridSystem for Decay {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        1
    }
    fn num_roots(&self) -> usize {
        0
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = -self.0 * y[0];
    }
    fn roots(&self, _: &(), _t: f64, _y: &[f64], _g: &mut [f64]) {}
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _t: f64,
        _y: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        Err("no roots".into())
    }
    fn check(&self, _: &(), _t: f64, y: &[f64]) -> Result<(), String> {
        if y[0] >= 0.0 {
            Ok(())
        } else {
            Err(format!("mass = {:e}", y[0]))
        }
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 0)]
    }
    fn jacobian(&self, _: &(), _t: f64, _y: &[f64], vals: &mut [f64]) {
        vals[0] = -self.0;
    }
}

#[test]
fn euler_leaving_the_domain_names_a_step_that_stays_in_it() {
    let s = EulerSettings {
        dt: 3e-3,
        t_end: 0.1,
        ..EulerSettings::default()
    };
    let err = euler(&Decay(K), 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, SolveError::FixedStepLeftDomain { .. }),
        "{msg}"
    );
    assert!(msg.contains("mass = "), "{msg}");
    assert_eq!(err.step_that_fits(), Some(7.5e-4));
    // 1 - h K >= 0 needs h <= 1e-3 s: halving 3e-3 s gives 7.5e-4 s.
    assert!(msg.contains("a step of 7.500e-4 s stays in it"), "{msg}");
    // With that step the run goes through.
    let s = EulerSettings { dt: 7.5e-4, ..s };
    let sol = euler(&Decay(K), 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
    assert_eq!(sol.stop, StopReason::TimeLimit);
    assert!(sol.y[0] >= 0.0);
}

#[test]
fn the_smallest_ndf_step_does_not_grow_with_the_final_time() {
    // A run to 1e11 s whose stiff part needs steps of about 1e-7 s at the
    // start: the floor used to be 1e-12 of t_end (0.1 s); now it is 10 ulps
    // of t and 1e-6 of the first step.
    let s = NdfSettings {
        rtol: 1e-6,
        atol: 1e-6,
        t_end: 1e11,
        h0: Some(1e-3),
        ..NdfSettings::default()
    };
    let sol = ndf(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, |_, _, _| {}).unwrap();
    assert_eq!(sol.stop, StopReason::Terminal("zero"));
    let exact = std::f64::consts::FRAC_PI_2 / W;
    assert!((sol.t - exact).abs() < 1e-4, "{} vs {exact}", sol.t);
}

#[test]
fn the_first_step_bound_is_relative_to_the_span() {
    // By default the first step is bounded by 2e-6 of the span (1e-7 s for
    // the 0.05 s shot), not by an absolute 1e-7 s: on a problem living on
    // 1e10 s the absolute bound cost the steps of growing from it.
    let run = |h0| {
        let s = NdfSettings {
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 1e11,
            h0,
            ..NdfSettings::default()
        };
        // `y' = -y / 1e10 s`: a problem whose time scale is its span.
        ndf(&Decay(1e-10), 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap()
    };
    let relative = run(None);
    let absolute = run(Some(1e-7));
    assert!((relative.y[0] - (-10.0f64).exp()).abs() < 1e-4);
    assert!(
        relative.stats.steps + 10 < absolute.stats.steps,
        "{} steps against {}",
        relative.stats.steps,
        absolute.stats.steps
    );
}
