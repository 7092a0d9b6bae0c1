//! Closed-form solutions the model must reproduce.

mod common;

use airgun::model::{EventKind, LedgerRow, Mode, PelletMode};
use approx::assert_relative_eq;
use common::{model_with, run};

/// Piston on the spring with the chamber vented: simple harmonic motion
/// `x(t) = h' - D cos(w t)`, `w = sqrt(k / M)`, with seal friction shifting the
/// equilibrium by `F / k`; the piston reaches the chamber end at
/// `t* = acos(1 - L / D) / w` with speed `D w sin(w t*)`.
fn harmonic(spring: &str, friction_kgf: f64) {
    let m = model_with(&[
        &format!("model.spring_model=\"{spring}\""),
        "model.vented_chamber=true",
        &format!("piston.seal_friction_kgf={friction_kgf}"),
    ]);
    let s = &m.gun().spring;
    let k = s.rate();
    let mass = m.piston_node_mass();
    let expect_mass = if spring == "massless" {
        0.298
    } else {
        0.298 + s.mass() / 3.0
    };
    assert_relative_eq!(mass, expect_mass, max_relative = 1e-12);
    let w = (k / mass).sqrt();
    let f = friction_kgf * 9.80665;
    let d = s.precompression + 0.1 - f / k;
    let t_star = (1.0 - 0.1 / d).acos() / w;
    let v_star = d * w * (w * t_star).sin();

    let y0 = m.initial_state();
    let mode0 = m.initial_mode(&y0);
    let mut v_before = 0.0;
    let l = m.layout();
    let sol = run(&m, &y0, mode0, 2e-8, 0.02, |_, y, _| {
        if y[l.v(1)] > 0.0 {
            v_before = y[l.v(1)];
        }
    });
    let impact = sol
        .events
        .iter()
        .find(|e| e.kind == EventKind::PistonImpact)
        .expect("impact");
    assert_relative_eq!(impact.t, t_star, max_relative = 1e-5);
    assert_relative_eq!(v_before, v_star, max_relative = 1e-4);
    // Plastic impact: the kinetic energy of the piston went to the impact row.
    let e = m.energies(&sol.mode, &sol.y);
    assert_relative_eq!(
        e[LedgerRow::PistonImpact],
        0.5 * mass * v_star * v_star,
        max_relative = 1e-4
    );
    assert_eq!(sol.mode.pellet, PelletMode::Seated);
}

#[test]
fn harmonic_piston_massless_spring() {
    harmonic("massless", 0.0);
}

#[test]
fn harmonic_piston_mass_corrected_spring_with_seal_friction() {
    harmonic("mass-corrected", 2.041);
}

/// Port closed (C_d = 0): the chamber gas is compressed adiabatically,
/// `p V^gamma` stays constant.
#[test]
fn sealed_chamber_is_adiabatic() {
    let m = model_with(&[
        "chamber.discharge_coefficient=0",
        "model.spring_model=\"massless\"",
        "piston.seal_friction_kgf=0",
    ]);
    let l = m.layout();
    let g = m.air().gamma;
    let a_p = m.gun().chamber.area();
    let vol = |y: &[f64]| {
        let x_p = m.piston_travel(y[l.x(1)]);
        a_p * (0.1 + 0.53e-3 - x_p) + m.gun().chamber.channel_volume()
    };
    let y0 = m.initial_state();
    let mode0 = m.initial_mode(&y0);
    let inv0 = m.air().pressure * vol(&y0).powf(g);
    let mut worst: f64 = 0.0;
    let mut p_max: f64 = 0.0;
    run(&m, &y0, mode0, 1e-8, 0.012, |_, y, mode| {
        let p = m.border_at(mode, y).p_c;
        p_max = p_max.max(p);
        worst = worst.max((p * vol(y).powf(g) / inv0 - 1.0).abs());
    });
    // The piston bounces on the gas cushion well above 10 bar.
    assert!(p_max > 1e6, "peak pressure {p_max}");
    assert!(worst < 3e-4, "p V^gamma drifted by {worst}");
}

/// A single gas volume (dead space, port closed) drives a frictionless pellet
/// in a smooth bore with a negligible atmosphere:
/// `m v^2 / 2 = p0 V0 / (gamma - 1) (1 - (V0 / V)^(gamma - 1)) - G_n x`.
#[test]
fn single_volume_drives_pellet_as_adiabatic_expansion() {
    let m = model_with(&[
        "chamber.discharge_coefficient=0",
        "air.pressure_pa=1.0",
        "barrel.twist_m_per_turn=none",
        "barrel.breech_gap_mm=none",
        "barrel.dead_volume_mm3=1000",
        "pellet.skirt_friction=0",
        "pellet.elastic_friction_kgf=0.1",
        "barrel.length_m=0.5",
    ]);
    let l = m.layout();
    let (g, r, t0) = (m.air().gamma, m.air().gas_constant, 293.15);
    let v0 = m.gun().barrel.dead_volume();
    let p0 = 5.0e6;
    let mut y0 = m.initial_state();
    y0[l.m_b()] = p0 * v0 / (r * t0);
    y0[l.e_b()] = p0 * v0 / (g - 1.0);
    let mode0 = Mode {
        pellet: PelletMode::Moving,
        ..m.initial_mode(&y0)
    };
    let a_b = m.gun().barrel.area();
    let gn = 0.1 * 9.80665;
    let mut worst: f64 = 0.0;
    let sol = run(&m, &y0, mode0, 2e-8, 0.05, |_, y, _| {
        let x = y[l.x_b()];
        let v = y[l.v_b()];
        if x > 0.01 {
            let vol = v0 + a_b * x;
            let e = p0 * v0 / (g - 1.0) * (1.0 - (v0 / vol).powf(g - 1.0)) - gn * x - 1.0 * a_b * x;
            let exact = (2.0 * e / m.pellet().mass).sqrt();
            worst = worst.max((v / exact - 1.0).abs());
        }
    });
    assert!(sol.events.iter().any(|e| e.kind == EventKind::MuzzleExit));
    assert!(
        worst < 1e-4,
        "velocity deviates from the closed form by {worst}"
    );
}
