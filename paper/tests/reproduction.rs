//! The committed reproduction report is exactly what the code generates, and
//! its optimum finder is right on a known parabola.

use airgun_paper::{markdown, optimum, run};

#[test]
fn optimum_of_a_sampled_parabola() {
    let c: Vec<(f64, f64)> = (0..11)
        .map(|i| {
            let x = 1.0 + 0.3 * i as f64;
            (x, 5.0 - 2.0 * (x - 2.37).powi(2))
        })
        .collect();
    let (x, y) = optimum(&c);
    assert!((x - 2.37).abs() < 1e-9 && (y - 5.0).abs() < 1e-9, "{x} {y}");
}

#[test]
fn the_committed_report_is_what_the_code_generates() {
    let r = run().unwrap();
    assert!(r.shot.muzzle_velocity > 245.9 && r.shot.muzzle_velocity < 246.1);
    let generated = markdown(&r);
    assert!(
        generated == include_str!("../REPRODUCTION.md"),
        "paper/REPRODUCTION.md differs from what the code generates: run `just paper`"
    );
}

#[test]
fn regimes_are_read_off_the_events() {
    use airgun_paper::Regime;
    let ev = |k: &[&str]| k.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert_eq!(
        Regime::of(
            &ev(&["pellet_start", "piston_reversal", "muzzle_exit"]),
            true
        ),
        Regime::SmoothBounce
    );
    assert_eq!(
        Regime::of(&ev(&["pellet_start", "piston_bounce", "muzzle_exit"]), true),
        Regime::BounceAfterCollision
    );
    assert_eq!(
        Regime::of(
            &ev(&[
                "pellet_start",
                "piston_impact",
                "piston_release",
                "muzzle_exit"
            ]),
            true
        ),
        Regime::BounceAfterCollision
    );
    assert_eq!(
        Regime::of(&ev(&["pellet_start", "piston_impact", "muzzle_exit"]), true),
        Regime::CollisionWithoutBounce
    );
    assert_eq!(
        Regime::of(&ev(&["pellet_start", "pellet_stop"]), false),
        Regime::NoShot
    );
}
