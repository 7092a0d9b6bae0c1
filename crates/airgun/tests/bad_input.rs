//! Invalid input gives an error naming the key, its value and the accepted
//! range, in the units of the input file.

mod common;

use airgun::Setup;

fn error_of(sets: &[&str]) -> String {
    let mut s = Setup::benchmark();
    for a in sets {
        if let Err(e) = s.set(a) {
            return e.to_string();
        }
    }
    match s.model() {
        Ok(_) => panic!("{sets:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

fn expect(sets: &[&str], needles: &[&str]) {
    let msg = error_of(sets);
    for n in needles {
        assert!(msg.contains(n), "error for {sets:?} lacks `{n}`: {msg}");
    }
}

#[test]
fn zero_and_negative_sizes_and_masses_are_rejected() {
    expect(
        &["piston.mass_kg=0"],
        &["gun preset `rs2`", "piston.mass_kg = 0", "must be > 0"],
    );
    expect(
        &["pellet.mass_g=-0.5"],
        &["pellet preset `jsb-0.670`", "mass_g = -0.5", "> 0"],
    );
    expect(
        &["chamber.diameter_mm=0"],
        &["chamber.diameter_mm = 0", "> 0"],
    );
    expect(
        &["chamber.stroke_mm=-1"],
        &["chamber.stroke_mm = -1", "> 0"],
    );
    expect(
        &["spring.wire_diameter_mm=0"],
        &["spring.wire_diameter_mm = 0", "> 0"],
    );
    expect(&["barrel.bore_mm=0"], &["barrel.bore_mm = 0", "> 0"]);
    expect(&["barrel.length_m=0"], &["barrel.length_m = 0", "> 0"]);
    expect(
        &["barrel.breech_gap_mm=0"],
        &["barrel.breech_gap_mm = 0", "> 0"],
    );
    expect(
        &["pellet.skirt_friction=-0.1"],
        &["skirt_friction = -0.1", ">= 0"],
    );
    expect(&["air.gamma=1.0"], &["air.gamma = 1", "> 1"]);
    expect(&["model.elements=0"], &["model.elements = 0", ">= 1"]);
    expect(
        &["chamber.discharge_coefficient=1.5"],
        &["discharge_coefficient = 1.5", "<= 1"],
    );
}

#[test]
fn port_wider_than_the_chamber_is_rejected() {
    expect(
        &["chamber.port_diameter_mm=30"],
        &["chamber.port_diameter_mm = 30", "<= 25"],
    );
}

#[test]
fn precompression_beyond_free_length_is_rejected() {
    expect(
        &["spring.precompression_mm=300"],
        &["spring.precompression_mm = 300", "< 285.75"],
    );
}

#[test]
fn cocked_spring_shorter_than_solid_length_is_rejected() {
    // 285.75 - 60 - 100 = 125.75 mm < 43 * 3.02 = 129.86 mm.
    expect(
        &["spring.precompression_mm=60"],
        &["solid length", "0.12986", "precompression"],
    );
}

#[test]
fn unknown_keys_and_wrong_types_are_rejected() {
    expect(
        &["chamber.port_diamter_mm=3"],
        &["unknown field `port_diamter_mm`", "port_diameter_mm"],
    );
    expect(&["pellet.colour=\"red\""], &["unknown field `colour`"]);
    expect(&["piston.mass_kg=heavy"], &["piston", "mass_kg"]);
    expect(
        &["model.channel=\"both\""],
        &["model.channel", "\"lumped\", \"discharge\""],
    );
    expect(
        &["spring.rate_n_per_m=6000"],
        &["both rate_n_per_m and wire geometry"],
    );
}

#[test]
fn malformed_files_and_unknown_presets_are_rejected() {
    let dir = std::env::temp_dir().join(format!("airgun-bad-input-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("broken.toml");
    std::fs::write(&bad, "[spring\nfree_length_mm = 1\n").unwrap();
    let err = Setup::load(bad.to_str().unwrap(), "jsb-0.670")
        .unwrap_err()
        .to_string();
    assert!(err.contains("broken.toml"), "{err}");
    let err = Setup::load("rs3", "jsb-0.670").unwrap_err().to_string();
    assert!(
        err.contains("unknown gun preset `rs3`") && err.contains("rs2"),
        "{err}"
    );
    let err = Setup::load(dir.join("missing.toml").to_str().unwrap(), "jsb-0.670").unwrap_err();
    assert!(err.to_string().contains("cannot read"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_catalogue_spring_is_accepted_and_matches_the_wire_spring() {
    let wire = Setup::benchmark().model().unwrap();
    let mut s = Setup::benchmark();
    for kv in common::NO_WIRE_SPRING {
        s.set(kv).unwrap();
    }
    s.set(&format!("spring.rate_n_per_m={}", wire.gun().spring.rate()))
        .unwrap();
    s.set(&format!("spring.mass_kg={}", wire.gun().spring.mass()))
        .unwrap();
    let cat = s.model().unwrap();
    assert_eq!(cat.gun().spring.rate(), wire.gun().spring.rate());
    assert_eq!(cat.gun().spring.mass(), wire.gun().spring.mass());
}
