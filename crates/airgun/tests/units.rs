//! Input keys in the bench's units (grains, inches, lbf, lbf/in, psi):
//! the same gun and pellet given in them fire the same shot, a quantity
//! given twice is refused, and an override in another unit replaces the
//! file's value.

use airgun::keys::{Kind, GUN_ALIASES, GUN_KEYS, PELLET_ALIASES, PELLET_KEYS};
use airgun::{fire, Setup, ShotSettings, GUN_PRESETS, PELLET_PRESETS};
use approx::assert_relative_eq;
use toml::{Table, Value};

fn preset(list: &[(&str, &'static str)], name: &str) -> &'static str {
    list.iter().find(|p| p.0 == name).unwrap().1
}

/// `text` with every key that has an alias in another unit (the first
/// listed) rewritten in that unit.
fn in_bench_units(
    text: &str,
    keys: &[airgun::keys::Key],
    aliases: &[airgun::keys::Alias],
) -> (String, usize) {
    let mut table: Table = text.parse().unwrap();
    let mut moved = 0;
    for k in keys {
        let Some(a) = aliases.iter().find(|a| a.of == k.key) else {
            continue;
        };
        let Kind::Number { si } = k.kind else {
            continue;
        };
        let (section, field) = k
            .key
            .split_once('.')
            .map_or((None, k.key), |(s, f)| (Some(s), f));
        let t = match section {
            Some(s) => match table.get_mut(s) {
                Some(Value::Table(t)) => t,
                _ => continue,
            },
            None => &mut table,
        };
        let Some(v) = t.remove(field) else { continue };
        let x = v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
        let new = a.key.rsplit_once('.').map_or(a.key, |p| p.1);
        t.insert(new.to_string(), Value::Float(x * si / a.si));
        moved += 1;
    }
    (toml::to_string(&table).unwrap(), moved)
}

#[test]
fn the_benchmark_in_bench_units_fires_the_same_shot() {
    let (gun, ng) = in_bench_units(preset(GUN_PRESETS, "rs2"), GUN_KEYS, GUN_ALIASES);
    let (pellet, np) = in_bench_units(
        preset(PELLET_PRESETS, "jsb-0.670"),
        PELLET_KEYS,
        PELLET_ALIASES,
    );
    assert!(
        ng >= 10 && np >= 3,
        "only {ng} gun and {np} pellet keys converted"
    );
    assert!(
        gun.contains("free_length_in") && pellet.contains("mass_gr"),
        "{gun}\n{pellet}"
    );
    let imperial = Setup::from_text("imperial gun", &gun, "imperial pellet", &pellet).unwrap();
    let si = Setup::benchmark();
    let s = ShotSettings::default();
    let a = fire(&si.model().unwrap(), &s).unwrap();
    let b = fire(&imperial.model().unwrap(), &s).unwrap();
    assert_eq!(a.outcome, b.outcome);
    assert_eq!(a.events.len(), b.events.len());
    // The values went through a unit and back: the same to rounding.
    assert_relative_eq!(a.muzzle_velocity, b.muzzle_velocity, max_relative = 1e-9);
    assert_relative_eq!(a.exit_time, b.exit_time, max_relative = 1e-9);
    assert_relative_eq!(
        a.peaks.chamber_pressure.value,
        b.peaks.chamber_pressure.value,
        max_relative = 1e-9
    );
}

#[test]
fn a_quantity_in_two_units_is_refused_and_an_override_replaces_it() {
    let text = format!("{}\nmass_gr = 10.0\n", preset(PELLET_PRESETS, "jsb-0.670"));
    let s = Setup::from_text("g", preset(GUN_PRESETS, "rs2"), "two-units.toml", &text).unwrap();
    let e = s.model().unwrap_err().to_string();
    assert!(
        e.contains("`mass_gr` and `mass_g` give the same quantity in two units"),
        "{e}"
    );
    // An override in grains replaces the file's grams.
    let mut s = Setup::benchmark();
    s.set("pellet.mass_gr=10.0").unwrap();
    let m = s.model().unwrap();
    assert_relative_eq!(
        m.pellet().mass,
        10.0 * airgun::units::GRAIN,
        max_relative = 1e-15
    );
    // And back.
    s.set("pellet.mass_g=0.5").unwrap();
    assert_relative_eq!(
        s.model().unwrap().pellet().mass,
        0.5e-3,
        max_relative = 1e-15
    );
    // Range errors are refused in either unit.
    let mut s = Setup::benchmark();
    s.set("chamber.port_diameter_in=20").unwrap();
    assert!(s.model().is_err());
}
