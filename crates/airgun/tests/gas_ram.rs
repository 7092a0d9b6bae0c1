//! The gas ram: its force against stroke is the closed-form polytropic one,
//! its stored energy the closed-form integral, a gas-ram shot's budget
//! closes at tight tolerance, and incomplete or inconsistent rams are refused.

mod common;

use airgun::{fire, Integrator, Setup, ShotSettings};
use approx::assert_relative_eq;
use common::simpson;
use std::f64::consts::PI;

const P_A: f64 = 101_325.0;
// The preset: 12 mm rod, 35 bar gauge at full extension, 12 + 12 cm3.
const A_R: f64 = PI * 0.25 * 0.012 * 0.012;
const P_R: f64 = 35e5 + P_A;
const V_D: f64 = 12e-6;
const V_E: f64 = 24e-6;

fn ram_force(s: f64, n: f64) -> f64 {
    (P_R * (V_E / (V_D + A_R * s)).powf(n) - P_A) * A_R
}

#[test]
fn the_force_against_stroke_is_the_closed_form_adiabatic_one() {
    let model = Setup::load("gas-ram", "jsb-0.670")
        .unwrap()
        .model()
        .unwrap();
    assert_eq!(model.nodes(), 1);
    let y0 = model.initial_state();
    let l = model.layout();
    let x0 = y0[l.x(l.n)];
    for s in [0.0, 0.02, 0.05, 0.1] {
        let mut y = y0.clone();
        y[l.x(l.n)] = x0 + s;
        let mode = model.initial_mode(&y0);
        let [p_c, ..] = model.gas_state_at(&mode, &y);
        let chamber = (p_c - P_A) * PI * 0.25 * 0.025 * 0.025;
        assert_relative_eq!(
            model.piston_net_force(&y) + chamber,
            ram_force(s, 1.4),
            max_relative = 1e-12
        );
    }
    // The stored energy at full cock: int_0^L F ds in closed form.
    let v1 = V_D + A_R * 0.1;
    let e = P_R * V_E.powf(1.4) * (v1.powf(-0.4) - V_D.powf(-0.4)) / -0.4 - P_A * (v1 - V_D);
    let shot = fire(&model, &ShotSettings::default()).unwrap();
    let start = shot.energy.rows[0].start;
    assert_relative_eq!(start, e, max_relative = 1e-12);
    // Simpson's rule on the force agrees with it.
    let simpson = simpson(|s| ram_force(s, 1.4), (0.0, 0.1), 2000);
    assert_relative_eq!(start, simpson, max_relative = 1e-9);
}

#[test]
fn a_gas_ram_shot_closes_its_budget_at_tight_tolerance() {
    for exponent in ["1.4", "1.0"] {
        let mut setup = Setup::load("gas-ram", "jsb-0.670").unwrap();
        setup.set(&format!("gas_ram.exponent={exponent}")).unwrap();
        let model = setup.model().unwrap();
        let s = ShotSettings {
            integrator: Integrator::ndf(1e-10),
            ..ShotSettings::default()
        };
        let shot = fire(&model, &s).unwrap();
        assert_eq!(shot.outcome, airgun::Outcome::MuzzleExit);
        let e0 = shot.energy.rows[0].start;
        assert!(
            shot.energy.closure.abs() < 1e-7 * e0,
            "exponent {exponent}: closure {} of {e0} J",
            shot.energy.closure
        );
        // The same shot with diffsol's BDF agrees.
        let b = fire(
            &model,
            &ShotSettings {
                integrator: Integrator::bdf(1e-10),
                ..ShotSettings::default()
            },
        )
        .unwrap();
        assert_relative_eq!(b.muzzle_velocity, shot.muzzle_velocity, max_relative = 1e-7);
    }
}

#[test]
fn incomplete_or_inconsistent_rams_are_refused() {
    let mut s = Setup::load("gas-ram", "jsb-0.670").unwrap();
    s.set("gas_ram.dead_volume_cm3=none").unwrap();
    let e = s.model().unwrap_err().to_string();
    assert!(e.contains("`gas_ram.dead_volume_cm3` is missing"), "{e}");
    let mut s = Setup::load("gas-ram", "jsb-0.670").unwrap();
    s.set("gas_ram.swept_volume_cm3=5").unwrap();
    let e = s.model().unwrap_err().to_string();
    assert!(
        e.contains("swept volume") && e.contains("piston stroke"),
        "{e}"
    );
    let mut s = Setup::load("gas-ram", "jsb-0.670").unwrap();
    for k in [
        "rod_diameter_mm",
        "charge_pressure_bar",
        "swept_volume_cm3",
        "dead_volume_cm3",
        "exponent",
    ] {
        s.set(&format!("gas_ram.{k}=none")).unwrap();
    }
    let e = s.model().unwrap_err().to_string();
    assert!(
        e.contains("needs a [spring]") && e.contains("[gas_ram]"),
        "{e}"
    );
    // A coil spring and a ram together: their stored energies add.
    let mut both = Setup::benchmark();
    for kv in [
        "gas_ram.rod_diameter_mm=12",
        "gas_ram.charge_pressure_bar=5",
        "gas_ram.swept_volume_cm3=12",
        "gas_ram.dead_volume_cm3=12",
    ] {
        both.set(kv).unwrap();
    }
    let with = fire(&both.model().unwrap(), &ShotSettings::default()).unwrap();
    let without = fire(
        &Setup::benchmark().model().unwrap(),
        &ShotSettings::default(),
    )
    .unwrap();
    let ram_only = with.energy.rows[0].start - without.energy.rows[0].start;
    let v1 = V_D + A_R * 0.1;
    let p5 = 5e5 + P_A;
    let e = p5 * V_E.powf(1.4) * (v1.powf(-0.4) - V_D.powf(-0.4)) / -0.4 - P_A * (v1 - V_D);
    assert_relative_eq!(ram_only, e, max_relative = 1e-9);
    assert!(with.energy.closure.abs() < 1e-5 * with.energy.rows[0].start);
}
