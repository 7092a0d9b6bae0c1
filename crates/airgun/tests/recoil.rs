//! Recoil: the gun's momentum from the moving parts' momentum and from
//! integrating their force on it agree (a free gun), the hold's spring and
//! damper act as they should, and bad holds are refused.

use airgun::recoil::{recoil, Hold};
use airgun::{fire, Setup, ShotSettings};
use approx::assert_relative_eq;

fn shot(sample: f64) -> (airgun::model::Model, airgun::Shot) {
    let model = Setup::benchmark().model().unwrap();
    let s = ShotSettings {
        sample_interval: Some(sample),
        ..ShotSettings::default()
    };
    let shot = fire(&model, &s).unwrap();
    (model, shot)
}

#[test]
fn a_free_gun_conserves_momentum_to_integration_accuracy() {
    let (model, shot) = shot(1e-9);
    let events: Vec<f64> = shot.events.iter().map(|e| e.time).collect();
    let r = recoil(
        &model,
        &shot.trace,
        &events,
        &Hold::new(3.5, 0.0, 0.0).unwrap(),
    )
    .unwrap();
    assert!(r.momentum_error < 1e-3, "{:e}", r.momentum_error);
    // Total momentum: gun plus moving parts (in the ground frame) is zero.
    let last = shot.trace.last().unwrap();
    let p = model.momentum(&last.mode, &last.y);
    let m = model.moving_mass(&last.y);
    assert_relative_eq!(
        r.at_end.v * (3.5 + m) + p,
        0.0,
        epsilon = 1e-12 * p.abs().max(1.0)
    );
    assert_eq!(r.samples.len(), shot.trace.len());
    // The piston's forward run pushes the gun back; the impact reverses it.
    let impact = shot
        .events
        .iter()
        .find(|e| e.kind.as_str() == "piston_bounce")
        .unwrap()
        .time;
    let before = r.samples.iter().rev().find(|s| s.t < impact).unwrap();
    assert!(before.v < 0.0 && before.x < 0.0, "{before:?}");
    let (t, j) = r.impulses.iter().copied().fold((0.0f64, 0.0f64), |a, b| {
        if b.1.abs() > a.1.abs() {
            b
        } else {
            a
        }
    });
    assert_relative_eq!(t, impact, max_relative = 1e-12);
    assert!(j > 0.0, "the impact's impulse pushes the gun forward: {j}");
    // The impulse is the jump of the gun's momentum there.
    let after = r.samples.iter().find(|s| s.t >= impact).unwrap();
    let m = 3.5 + model.moving_mass(&last.y);
    assert_relative_eq!(j, m * (after.v - before.v), max_relative = 0.05);
}

#[test]
fn a_held_gun_moves_less_and_hold_values_are_checked() {
    let (model, shot) = shot(1e-7);
    let events: Vec<f64> = shot.events.iter().map(|e| e.time).collect();
    let free = recoil(
        &model,
        &shot.trace,
        &events,
        &Hold::new(3.5, 0.0, 0.0).unwrap(),
    )
    .unwrap();
    let held = recoil(
        &model,
        &shot.trace,
        &events,
        &Hold::new(3.5, 2e6, 0.0).unwrap(),
    )
    .unwrap();
    let damped = recoil(
        &model,
        &shot.trace,
        &events,
        &Hold::new(3.5, 0.0, 2e3).unwrap(),
    )
    .unwrap();
    let max_x =
        |r: &airgun::recoil::Recoil| r.samples.iter().map(|s| s.x.abs()).fold(0.0, f64::max);
    assert!(
        max_x(&held) < 0.5 * max_x(&free),
        "{} {}",
        max_x(&held),
        max_x(&free)
    );
    assert!(max_x(&damped) < max_x(&free));
    // Heavier guns recoil less, in proportion to their total mass.
    let heavy = recoil(
        &model,
        &shot.trace,
        &events,
        &Hold::new(7.0, 0.0, 0.0).unwrap(),
    )
    .unwrap();
    let m = model.moving_mass(&shot.trace[0].y);
    assert_relative_eq!(
        heavy.at_end.v * (7.0 + m),
        free.at_end.v * (3.5 + m),
        max_relative = 1e-9
    );
    for (g, k, c) in [(0.0, 0.0, 0.0), (3.5, -1.0, 0.0), (3.5, 0.0, f64::NAN)] {
        assert!(Hold::new(g, k, c).is_err());
    }
}
