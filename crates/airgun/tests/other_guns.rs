//! Guns far from the benchmark, and the commented templates, run to a clear
//! result with a closed energy budget.

use airgun::{fire, Outcome, Setup, ShotSettings, GUN_TEMPLATE, PELLET_TEMPLATE};

fn check(gun: &str, pellet: &str, v_range: (f64, f64)) {
    let m = Setup::load(gun, pellet).unwrap().model().unwrap();
    let shot = fire(&m, &ShotSettings::default()).unwrap_or_else(|e| panic!("{gun}: {e}"));
    assert_eq!(shot.outcome, Outcome::MuzzleExit, "{gun}");
    let v = shot.muzzle_velocity;
    assert!(v > v_range.0 && v < v_range.1, "{gun}: {v} m/s");
    let e0 = shot.energy.start_total;
    assert!(
        shot.energy.closure.abs() < 1e-5 * e0,
        "{gun}: closure {} J",
        shot.energy.closure
    );
    assert!(shot.peaks.chamber_pressure.value.is_finite());
}

#[test]
fn a_foam_dart_blaster_with_a_catalogue_spring_and_a_smooth_bore() {
    check("foam-dart-blaster", "foam-dart", (10.0, 100.0));
}

#[test]
fn a_magnum_rifle_with_a_slug() {
    check("magnum-5.5", "slug-5.5", (100.0, 400.0));
}

#[test]
fn a_pistol_with_a_short_barrel() {
    check("pistol", "jsb-0.510", (50.0, 200.0));
}

#[test]
fn the_init_templates_are_valid_inputs() {
    let dir = std::env::temp_dir().join(format!("airgun-templates-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (g, p) = (dir.join("gun.toml"), dir.join("pellet.toml"));
    std::fs::write(&g, GUN_TEMPLATE).unwrap();
    std::fs::write(&p, PELLET_TEMPLATE).unwrap();
    check(g.to_str().unwrap(), p.to_str().unwrap(), (150.0, 300.0));
    std::fs::remove_dir_all(&dir).unwrap();
}
