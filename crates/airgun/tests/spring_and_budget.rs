//! The RS2 spring against hand calculation and Table 6, and the Euler energy
//! budget closing linearly in the step.

mod common;

use airgun::model::LedgerRow;
use airgun::{fire, Integrator, Outcome, ShotSettings};
use approx::assert_abs_diff_eq;
use common::model_with;

#[test]
fn rs2_spring_rate_mass_and_energy_match_hand_calculation() {
    let m = model_with(&[]);
    let s = &m.gun().spring;
    // EQ 12-13 by hand: N_a = 43 - 2 = 41, R_s = (17.78 - 3.02)/2 = 7.38 mm,
    // D_w^4 = 8.31817e-11 m^4, R_s^3 = 4.01947e-7 m^3,
    // k_a = 78.08e9 * 8.31817e-11 / (64 * 41 * 4.01947e-7) = 6.49483 / 1.05471e-3 = 6157.9 N/m.
    assert_abs_diff_eq!(s.rate(), 6157.9, epsilon = 0.5);
    // EQ 16 summed over segments: pi^2 * (3.02e-3)^2 * 7850 * 7.38e-3 * 41 / 2 = 0.10690 kg.
    assert_abs_diff_eq!(s.mass(), 0.10690, epsilon = 1e-4);
    // Table 6: initial elastic energy 71.79 J (deflection 52.705 + 100 mm).
    let y0 = m.initial_state();
    let e = m.energies(&m.initial_mode(&y0), &y0);
    assert_abs_diff_eq!(e[LedgerRow::SpringElastic], 71.79, epsilon = 0.01);
    // The discretised spring stores the same energy as the continuous one.
    assert_abs_diff_eq!(
        e[LedgerRow::SpringElastic],
        s.cocked_energy(0.1),
        epsilon = 1e-9
    );
    // Table 6 start of the transfer channel: 0.05 J (A_d * 23 mm at p_a / (gamma - 1)).
    assert_abs_diff_eq!(e[LedgerRow::ChamberTransfer], 0.05, epsilon = 0.005);
}

fn closure(dt: f64) -> f64 {
    let m = model_with(&[]);
    let shot = fire(
        &m,
        &ShotSettings {
            integrator: Integrator::Euler { dt },
            t_end: 0.05,
            ..ShotSettings::default()
        },
    )
    .unwrap();
    assert_eq!(shot.outcome, Outcome::MuzzleExit);
    shot.energy.closure
}

#[test]
fn euler_budget_closure_shrinks_linearly_with_the_step() {
    let c1 = closure(8e-8);
    let c2 = closure(4e-8);
    let c3 = closure(2e-8);
    // First order: halving the step halves the closure.
    for (a, b) in [(c1, c2), (c2, c3)] {
        let ratio = a / b;
        assert!(
            (1.8..2.2).contains(&ratio),
            "closure ratio {ratio} ({a} J / {b} J)"
        );
    }
    // And at the default step it is below the paper's 0.0033 J.
    assert!(c3.abs() < 0.0033, "closure {c3} J");
}

/// A dry fire (chamber vented to the atmosphere) until just before the
/// impact: the atmosphere pushes on both piston faces, so the ledger has no
/// atmosphere work and the budget of spring, piston and seal friction closes.
#[test]
fn a_dry_fire_closes_the_budget() {
    let m = common::model_with(&["model.vented_chamber=true", "model.elements=16"]);
    let s = airgun::ShotSettings {
        integrator: airgun::Integrator::bdf(1e-10),
        t_end: 9.0e-3,
        ..airgun::ShotSettings::default()
    };
    let shot = airgun::fire(&m, &s).expect("shot");
    assert_eq!(shot.outcome, airgun::Outcome::PelletNeverStarted);
    assert!(shot.events.is_empty(), "{:?}", shot.events);
    assert!(shot.energy.end(LedgerRow::PistonOutflow).abs() < 1e-12);
    assert!(
        shot.energy.closure.abs() < 1e-6,
        "closure {} J",
        shot.energy.closure
    );
    // The spring gave up most of its energy to the piston.
    assert!(shot.energy.end(LedgerRow::PistonKinetic) > 30.0);
}
