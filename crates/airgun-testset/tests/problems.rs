//! The test-set problems: exact Jacobians against central differences,
//! and the native NDF at tight tolerance against the published reference
//! solutions (which checks the transcription of every problem).

use airgun_testset::{least_squares_slope, problems, solve, Method};

#[test]
fn every_jacobian_matches_central_differences() {
    for p in problems::all() {
        // At the initial state and at a state off it (every component
        // moved, so products of components are exercised).
        let y1: Vec<f64> =
            p.y0.iter()
                .enumerate()
                .map(|(i, v)| v + 1e-3 * (1.0 + i as f64 * 0.1))
                .collect();
        for y in [&p.y0, &y1] {
            let e = p.jacobian_error(0.5 * p.t_end.min(1.0), y);
            assert!(e < 1e-7, "{}: {e:e}", p.name);
        }
    }
}

#[test]
fn the_native_ndf_reproduces_every_reference_solution() {
    for p in problems::all() {
        let (y, stats) =
            solve(&p, Method::Ndf, 1e-10).unwrap_or_else(|e| panic!("{}: {e}", p.name));
        let d = p.mixed_digits(&y);
        // OREGO, with its sharp transitions, amplifies the local errors the
        // most (measured: 7.56 digits at 1e-10; the others 8.5 to 10).
        assert!(
            d > 7.0,
            "{}: {d:.2} digits in {} steps, y = {y:?}",
            p.name,
            stats.steps
        );
    }
}

#[test]
fn digits_follow_the_tolerance_for_the_native_ndf() {
    for p in problems::all() {
        let d: Vec<f64> = [1e-4, 1e-7]
            .iter()
            .map(|&t| p.mixed_digits(&solve(&p, Method::Ndf, t).expect("solves").0))
            .collect();
        assert!(d[1] > d[0] + 1.5 && d[0] > 1.0, "{}: {d:?}", p.name);
    }
}

#[test]
fn the_stability_limit_detection_frees_beam_from_its_stability_limit_at_loose_tolerance() {
    // BEAM's undamped modes hold the NDF at orders 3-5 to a step set by
    // stability (measured: 48,043 steps at 1e-4, 1.30 digits); at order 2
    // (A-stable) 196 steps. The detection tries order 2 when the step
    // stagnates and keeps it (measured: 319 steps, 2.03 digits).
    let beam = problems::all()
        .into_iter()
        .find(|p| p.name == "BEAM")
        .expect("BEAM is in the set");
    let (y, stats) = solve(&beam, Method::NdfStald, 1e-4).expect("solves");
    let d = beam.mixed_digits(&y);
    assert!(
        stats.steps < 2000 && d > 1.5,
        "{} steps, {d:.2} digits",
        stats.steps
    );
}

#[test]
fn with_tolerance_proportionality_the_digits_gain_a_decade_per_decade() {
    // Plain per-step error control at order 5 gives a global error of
    // tol^(5/6): measured 0.73 (ROBER) and 0.79 (OREGO) digits a decade
    // from 1e-4 to 1e-10; with the power 6/5 on the tolerance (anchored at
    // 1e-9), 0.92 / 1.17 / 0.97 / 1.14 / 0.94 / 1.21 on ROBER, HIRES,
    // OREGO, VDPOL, POLLU and BEAM.
    let tolerances = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10];
    for p in problems::all() {
        let points: Vec<(f64, f64)> = tolerances
            .iter()
            .map(|&t| {
                let (y, _) = solve(&p, Method::NdfProp, t).expect("solves");
                (-t.log10(), p.mixed_digits(&y))
            })
            .collect();
        let slope = least_squares_slope(&points).expect("seven points");
        assert!(slope >= 0.9, "{}: {slope:.2} from {points:?}", p.name);
    }
}

/// Below the test set's tolerances: VDPOL at rtol 1e-11 failed with a
/// step-size underflow at the turn t = 1.614 (steps of 1e-14 s at t = 1.6,
/// where `t + h` rounds by up to 1% of the step and `|f|` is 1.3e11: the
/// error norm stayed at 1 to 9 whatever the step). Rescaling the history to
/// the step `t + h` rounds to where the mismatch is over 1e-4 of the step
/// solved it, in 26,004 steps of which 6412 were rejected: in the fast
/// transitions the mismatch, 1e-7 of a step of 1e-9 s, still counted 1 to
/// 10 in the error norm. The NDF now rescales where the mismatch's effect
/// in the error norm is over 1e-3: 7797 steps, 22 rejected.
#[test]
fn the_native_ndf_solves_vdpol_below_the_test_set_tolerances() {
    let p = problems::by_name("vdpol").expect("VDPOL");
    let (y, stats) = solve(&p, Method::Ndf, 1e-11).unwrap_or_else(|e| panic!("{e}"));
    let d = p.mixed_digits(&y);
    assert!(d > 9.0, "{d:.2} digits in {} steps", stats.steps);
    assert!(
        stats.steps < 10_000 && stats.rejected_steps < 100,
        "{} steps, {} rejected",
        stats.steps,
        stats.rejected_steps
    );
}

/// With tolerance proportionality the native NDF takes no more steps than
/// CVODE on any problem at any tolerance of the set (measured: at most 0.97
/// of CVODE's, BEAM at 1e-7 and VDPOL at 1e-10), with as many digits on
/// average (0.04 fewer over the 42 cells; the anchor of the map was set so,
/// `PROPORTIONALITY_ANCHOR`).
#[cfg(feature = "cvode")]
#[test]
fn with_tolerance_proportionality_the_ndf_takes_no_more_steps_than_cvode() {
    let mut digit_gap = Vec::new();
    for p in problems::all() {
        for k in 4..=10 {
            let t = 10f64.powi(-k);
            let (y, ndf) = solve(&p, Method::NdfProp, t).expect("the NDF solves it");
            let (yc, cvode) = solve(&p, Method::Cvode, t).expect("CVODE solves it");
            assert!(
                ndf.steps <= cvode.steps,
                "{} at {t:e}: {} steps against CVODE's {}",
                p.name,
                ndf.steps,
                cvode.steps
            );
            digit_gap.push(p.mixed_digits(&y) - p.mixed_digits(&yc));
        }
    }
    let mean = digit_gap.iter().sum::<f64>() / digit_gap.len() as f64;
    assert!(mean.abs() < 0.25, "mean digits against CVODE's: {mean:+.2}");
}
