//! Accuracy of the integrators on the benchmark shot: agreement at tight
//! tolerance, Euler's convergence, energy closure, independence of the port
//! regularisation width, and identical answers from every linear solver.

mod common;

use airgun::model::Model;
use airgun::solve::{LinearSolverKind, Method};
use airgun::{fire, Integrator, Outcome, Shot, ShotSettings};
use common::model_with;

fn shot(m: &Model, integrator: Integrator) -> Shot {
    let s = ShotSettings {
        integrator,
        ..ShotSettings::default()
    };
    let shot = fire(m, &s).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(shot.outcome, Outcome::MuzzleExit);
    shot
}

fn adaptive(method: Method, tol: f64) -> Integrator {
    Integrator::adaptive(method, LinearSolverKind::Bordered, tol, tol)
}

/// The same events in the same order, at times within `tol` s.
fn assert_same_events(a: &Shot, b: &Shot, tol: f64) {
    let kinds = |s: &Shot| s.events.iter().map(|e| e.kind).collect::<Vec<_>>();
    assert_eq!(kinds(a), kinds(b));
    for (x, y) in a.events.iter().zip(&b.events) {
        assert!(
            (x.time - y.time).abs() < tol,
            "{}: {} vs {}",
            x.kind,
            x.time,
            y.time
        );
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn adaptive_integrators_agree_at_tight_tolerance_and_close_the_budget() {
    let m = model_with(&[]);
    let runs = [
        (Method::Bdf, 1e-10),
        (Method::Esdirk34, 1e-10),
        (Method::TrBdf2, 1e-9),
        (Method::Tsit45, 1e-9),
    ];
    let shots: Vec<(Method, Shot)> = runs
        .iter()
        .map(|&(me, tol)| (me, shot(&m, adaptive(me, tol))))
        .collect();
    for (ma, a) in &shots {
        for (mb, b) in &shots {
            let r = rel(a.muzzle_velocity, b.muzzle_velocity);
            assert!(
                r < 1e-6,
                "{ma:?} {} vs {mb:?} {}: {r:e}",
                a.muzzle_velocity,
                b.muzzle_velocity
            );
        }
        if ma.is_implicit() {
            assert!(
                a.energy.closure.abs() < 1e-6,
                "{ma:?} closure {} J",
                a.energy.closure
            );
        }
    }
}

#[test]
fn euler_converges_to_the_adaptive_value_by_richardson_extrapolation() {
    let m = model_with(&[]);
    let reference = shot(&m, adaptive(Method::Bdf, 1e-10)).muzzle_velocity;
    let v1 = shot(&m, Integrator::Euler { dt: 2e-8 }).muzzle_velocity;
    let v2 = shot(&m, Integrator::Euler { dt: 1e-8 }).muzzle_velocity;
    assert!(
        rel(v2, reference) < rel(v1, reference),
        "Euler error does not shrink"
    );
    // First order: the extrapolated value 2 v(h/2) - v(h) is far closer than either.
    let richardson = 2.0 * v2 - v1;
    assert!(
        rel(richardson, reference) < 2e-6,
        "Richardson {richardson} vs {reference}"
    );
    assert!(rel(richardson, reference) < 0.2 * rel(v2, reference));
}

#[test]
fn muzzle_velocity_does_not_depend_on_a_small_regularisation_width() {
    let widths = [1e-3, 1e-4, 1e-5, 1e-6, 1e-7];
    let v: Vec<f64> = widths
        .iter()
        .map(|d| {
            let m = model_with(&[&format!("model.flow_regularisation={d}")]);
            shot(&m, adaptive(Method::Bdf, 1e-10)).muzzle_velocity
        })
        .collect();
    let diffs: Vec<f64> = v.windows(2).map(|w| rel(w[0], w[1])).collect();
    for d in diffs.windows(2) {
        assert!(d[1] < 0.5 * d[0], "differences do not shrink: {diffs:?}");
    }
    assert!(*diffs.last().unwrap() < 1e-7, "{diffs:?}");
}

#[test]
fn the_bordered_solver_gives_the_same_answers_as_dense_and_sparse_lu() {
    let m = model_with(&[]);
    // Rounding differences between the factorisations steer the step-size
    // controller slightly differently, so whole shots agree to the integration
    // error; at tight tolerance that is 1e-9 (measured: about 5e-11).
    let run = |linear_solver| {
        shot(
            &m,
            Integrator::adaptive(Method::Bdf, linear_solver, 1e-10, 1e-10),
        )
    };
    let dense = run(LinearSolverKind::Dense);
    for ls in [LinearSolverKind::Sparse, LinearSolverKind::Bordered] {
        let s = run(ls);
        assert!(
            rel(s.muzzle_velocity, dense.muzzle_velocity) < 1e-9,
            "{ls:?}"
        );
        assert!(
            (s.energy.closure - dense.energy.closure).abs() < 1e-7,
            "{ls:?}"
        );
        let kinds = |s: &Shot| s.events.iter().map(|e| e.kind).collect::<Vec<_>>();
        assert_eq!(kinds(&s), kinds(&dense));
    }
}

#[test]
fn the_default_integrator_is_converged_to_one_part_in_a_million() {
    let m = model_with(&[]);
    let reference = shot(&m, adaptive(Method::Bdf, 1e-11)).muzzle_velocity;
    let default = shot(&m, Integrator::default());
    assert!(rel(default.muzzle_velocity, reference) < 1e-6);
    assert!(
        default.stats.steps > 0
            && default.stats.jacobian_evals > 0
            && default.stats.factorisations > 0
    );
}

#[test]
fn the_partitioned_integrator_matches_bdf_and_closes_the_budget() {
    let m = model_with(&[]);
    let reference = shot(&m, adaptive(Method::Bdf, 1e-10));
    let p = shot(&m, Integrator::partitioned(1e-8));
    // Measured: 4e-8 relative and 1.1e-7 J.
    assert!(
        rel(p.muzzle_velocity, reference.muzzle_velocity) < 1e-6,
        "{} vs {}",
        p.muzzle_velocity,
        reference.muzzle_velocity
    );
    assert!(
        p.energy.closure.abs() < 1e-6,
        "closure {} J",
        p.energy.closure
    );
    assert_same_events(&p, &reference, 1e-9);
}

#[test]
fn the_modal_integrator_matches_the_ndf_and_closes_the_budget() {
    let m = model_with(&[]);
    let reference = shot(&m, Integrator::ndf(1e-11));
    let modal = |tol: f64| Integrator::Modal {
        rtol: tol,
        atol: tol,
    };
    // Measured: 1.4e-10 relative and -1.5e-7 J at 1e-8; 3.0e-8 at 1e-6.
    let tight = shot(&m, modal(1e-8));
    assert!(
        rel(tight.muzzle_velocity, reference.muzzle_velocity) < 2e-8,
        "{} vs {}",
        tight.muzzle_velocity,
        reference.muzzle_velocity
    );
    assert!(
        tight.energy.closure.abs() < 2e-6,
        "closure {} J",
        tight.energy.closure
    );
    assert_same_events(&tight, &reference, 1e-8);
    let loose = shot(&m, modal(1e-6));
    assert!(rel(loose.muzzle_velocity, reference.muzzle_velocity) < 2e-7);
    // Its steps do not grow with the element count (measured at rtol = atol
    // = 1e-6: 1,660 at 40 elements, 1,674 at 400).
    let fine = shot(&model_with(&["model.elements=400"]), modal(1e-6));
    let ratio = fine.stats.steps as f64 / loose.stats.steps as f64;
    assert!(
        (0.9..1.1).contains(&ratio),
        "{} vs {} steps",
        fine.stats.steps,
        loose.stats.steps
    );
}

#[test]
fn the_modal_integrators_fall_back_to_the_ndf_without_a_linear_chain() {
    let m = model_with(&["spring.guide_friction_kgf=0.3"]);
    let ndf = shot(&m, Integrator::ndf(1e-7));
    for integrator in [
        Integrator::Modal {
            rtol: 1e-7,
            atol: 1e-7,
        },
        Integrator::NdfModal {
            rtol: 1e-7,
            atol: 1e-7,
        },
    ] {
        let chain = shot(&m, integrator);
        assert_eq!(chain.muzzle_velocity, ndf.muzzle_velocity);
        assert_eq!(chain.stats.steps, ndf.stats.steps);
    }
}

#[test]
fn the_ndf_modal_composite_is_the_ndf_at_40_elements_and_modal_at_1000() {
    let both = Integrator::NdfModal {
        rtol: 1e-7,
        atol: 1e-7,
    };
    // 40 elements: the NDF's step resolves the spring, no trial of the
    // modal scheme, the NDF's shot to the bit.
    let m = model_with(&[]);
    let (a, ndf) = (shot(&m, both.clone()), shot(&m, Integrator::ndf(1e-7)));
    assert_eq!(a.stats.switches, 0);
    assert_eq!(a.stats.steps, ndf.stats.steps);
    assert_eq!(a.muzzle_velocity, ndf.muzzle_velocity);
    // 1000 elements: the modal scheme for nearly all of the shot, and the
    // answer of the modal scheme at a tight tolerance (measured: 1 switch,
    // 1,390 of 1,440 steps modal, 5.0e-8 relative, closure -2.3e-7 of E0;
    // the NDF alone takes 12,024 steps).
    let fine = model_with(&["model.elements=1000"]);
    let a = shot(&fine, both);
    let reference = shot(
        &fine,
        Integrator::Modal {
            rtol: 1e-10,
            atol: 1e-10,
        },
    );
    assert_eq!(a.stats.switches, 1, "{:?}", a.stats);
    assert!(
        a.stats.stiff_steps * 10 > a.stats.steps * 9,
        "{:?}",
        a.stats
    );
    let r = rel(a.muzzle_velocity, reference.muzzle_velocity);
    assert!(
        r < 1e-7,
        "{} vs {}",
        a.muzzle_velocity,
        reference.muzzle_velocity
    );
    let e0 = a.energy.start_total;
    assert!(
        a.energy.closure.abs() < 1e-6 * e0,
        "closure {} J",
        a.energy.closure
    );
    assert_same_events(&a, &reference, 1e-7);
}

#[test]
fn the_native_ndf_and_bdf_match_diffsol_close_the_budget_and_survive_loose_tolerances() {
    use airgun::solve::Formula;
    let m = model_with(&[]);
    let reference = shot(&m, adaptive(Method::Bdf, 1e-10));
    for formula in [Formula::Ndf, Formula::Bdf] {
        let native = |tol: f64| Integrator::native(formula, tol, tol);
        let tight = shot(&m, native(1e-10));
        // Measured (NDF): 2.6e-11 relative, closure -1.8e-7 J.
        let r = rel(tight.muzzle_velocity, reference.muzzle_velocity);
        assert!(r < 1e-8, "{formula:?}: {r:e}");
        assert!(
            tight.energy.closure.abs() < 1e-6,
            "{formula:?}: closure {} J",
            tight.energy.closure
        );
        assert_same_events(&tight, &reference, 1e-9);
        // The error follows the tolerance.
        let errs: Vec<f64> = [1e-6, 1e-8]
            .iter()
            .map(|&t| {
                rel(
                    shot(&m, native(t)).muzzle_velocity,
                    reference.muzzle_velocity,
                )
            })
            .collect();
        assert!(
            errs[1] < 0.1 * errs[0] && errs[0] < 1e-4,
            "{formula:?}: {errs:?}"
        );
    }
    // Loose tolerances: 1e-4 still finishes near the answer; at 1e-3 the
    // shot either finishes or fails with a message (never a panic).
    let loose = shot(&m, Integrator::ndf(1e-4));
    assert!(rel(loose.muzzle_velocity, reference.muzzle_velocity) < 1e-3);
    let s = ShotSettings {
        integrator: Integrator::ndf(1e-3),
        ..ShotSettings::default()
    };
    if let Err(e) = fire(&m, &s) {
        assert!(e.to_string().contains("step size"), "{e}");
    }
}

#[test]
fn a_loose_tolerance_gives_a_loose_answer_not_a_failure() {
    // Before, every diffsol implicit method stopped at rtol = atol = 1e-3
    // with "the system rejected the state ... breech gas mass = -3.7e-9 kg":
    // a refused state is now a rejected step (measured: BDF 215.0 m/s,
    // ESDIRK34 213.4 m/s, partitioned 213.2 m/s against 213.17 m/s).
    let m = model_with(&[]);
    let reference = shot(&m, Integrator::ndf(1e-9)).muzzle_velocity;
    for integrator in [
        Integrator::adaptive(Method::Bdf, LinearSolverKind::Bordered, 1e-3, 1e-3),
        Integrator::adaptive(Method::Esdirk34, LinearSolverKind::Bordered, 1e-3, 1e-3),
        Integrator::partitioned(1e-3),
    ] {
        let s = shot(&m, integrator.clone());
        assert!(
            rel(s.muzzle_velocity, reference) < 0.02,
            "{}: {} vs {reference}",
            integrator.describe(),
            s.muzzle_velocity
        );
    }
}

/// The gun's CVODE (`--integrator cvode`) at rtol = atol = `tol`.
#[cfg(feature = "cvode")]
fn gun_cvode(tol: f64) -> Integrator {
    Integrator::Cvode {
        rtol: tol,
        atol: tol,
        defaults: false,
    }
}

/// SUNDIALS CVODE (feature `cvode`): its own root finding gives the same
/// events, and its answer converges to the native NDF's tight reference.
#[cfg(feature = "cvode")]
#[test]
fn cvode_matches_the_native_ndf_and_follows_its_tolerance() {
    let m = model_with(&[]);
    let reference = shot(&m, Integrator::ndf(1e-11));
    let cvode = |tol: f64| shot(&m, gun_cvode(tol));
    let tight = cvode(1e-10);
    // Measured: 6.3e-10 relative, closure 6.2e-8 J.
    let r = rel(tight.muzzle_velocity, reference.muzzle_velocity);
    assert!(r < 1e-8, "{r:e}");
    assert!(
        tight.energy.closure.abs() < 1e-6,
        "closure {} J",
        tight.energy.closure
    );
    assert_same_events(&tight, &reference, 1e-8);
    let errs: Vec<f64> = [1e-5, 1e-7, 1e-9]
        .iter()
        .map(|&t| rel(cvode(t).muzzle_velocity, reference.muzzle_velocity))
        .collect();
    assert!(errs[2] < 0.01 * errs[0] && errs[0] < 1e-4, "{errs:?}");
    // Loose: an answer, not a failure (measured 213.37 m/s at 1e-3).
    assert!(rel(cvode(1e-3).muzzle_velocity, reference.muzzle_velocity) < 0.02);
}

/// CVODE on a 400-element spring: with the spring's interior held as a whole
/// to one component's tolerance (the gun's `cvode`), the energy its highest
/// modes take at the stability limit of orders 3 and 4 stays within the
/// tolerance. Measured at rtol = atol = 1e-5: closure 6.0e-6 of the initial
/// energy in 8925 steps, muzzle velocity 3e-8 from the reference; with
/// CVODE's plain weights (and otherwise the same settings) +2.4e-3 in 7877
/// steps.
#[cfg(feature = "cvode")]
#[test]
fn cvode_keeps_the_spring_modes_energy_within_the_tolerance() {
    let m = model_with(&["model.elements=400"]);
    let s = shot(&m, gun_cvode(1e-5));
    let closure = s.energy.closure / s.energy.start_total;
    assert!(closure.abs() < 1e-4, "closure {closure:e} of E0");
    let reference = shot(&m, Integrator::ndf(1e-9));
    let r = rel(s.muzzle_velocity, reference.muzzle_velocity);
    assert!(r < 1e-5, "{r:e}");
}
