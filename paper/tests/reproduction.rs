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
    let ev = |k: &[&str]| {
        k.iter()
            .map(|s| airgun::model::EventKind::from_name(s).expect("a known event"))
            .collect::<Vec<_>>()
    };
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

/// The smallest study runs every section and writes the report, the data and
/// the figures; its numbers are consistent with what it says.
#[test]
fn the_smoke_study_writes_every_output_and_its_fits_are_sane() {
    use airgun_paper::study::{self, StudyConfig};
    let s = study::run(&StudyConfig::smoke(), |_| {}).expect("study");
    let dir = std::env::temp_dir().join(format!("airgun-study-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let md = study::markdown(&s);
    study::write_data(&s, &dir.join("data")).unwrap();
    study::write_figures(&s, &dir.join("figures")).unwrap();
    for section in [
        "## 1.",
        "## 2.",
        "## 3.",
        "## 4.",
        "## 5.",
        "## 6.",
        "## 7.",
        "partitioned integrator",
    ] {
        assert!(md.contains(section), "missing {section}");
    }
    for f in [
        "euler",
        "runs",
        "elements",
        "cost",
        "drift",
        "restarts",
        "surge",
        "euler_growth",
        "dry_fire",
        "stability_safety",
    ] {
        let text = std::fs::read_to_string(dir.join("data").join(format!("{f}.csv"))).unwrap();
        assert!(text.lines().count() > 1, "{f}.csv is empty");
    }
    for f in [
        "numerics-euler-step",
        "numerics-tolerance",
        "numerics-elements",
        "numerics-energy-drift",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.join("figures").join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{}",
                p.display()
            );
        }
    }
    // Euler is first order in its budget closure (exactly, see the model tests).
    let (_, _, closure_order) = s.euler_orders();
    assert!(
        (closure_order - 1.0).abs() < 0.05,
        "closure order {closure_order}"
    );
    // Every timed run is a median of at least one successful run.
    assert!(s
        .runs
        .iter()
        .all(|r| r.shot.is_err() || (r.repeats >= 1 && r.time > 0.0)));
    std::fs::remove_dir_all(&dir).ok();
}
