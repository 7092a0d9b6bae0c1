//! Every input key, declared once: its name (with its unit), the model field
//! its range errors name, how its value converts to SI, and its default.
//! Decoding the files ([`decode`]), converting them, the range errors in
//! input units ([`crate::input::localise`]) and the check of the templates
//! all read [`GUN_KEYS`] and [`PELLET_KEYS`].

use crate::error::{Error, Result};
use crate::units::{GPA, GRAIN, GRAM, INCH, KGF, LBF, MM, POUND, PSI};
use airgun_model::{Air, Options, SpringModel};
use std::collections::BTreeMap;
use toml::{Table, Value};

/// What a key's value is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    /// A number in the key's unit; times `si` gives SI.
    Number {
        /// SI per input unit.
        si: f64,
    },
    /// A whole number.
    Integer,
    /// A list of numbers in the key's unit; times `si` gives SI.
    NumberList {
        /// SI per input unit.
        si: f64,
    },
    /// `true` or `false`.
    Bool,
    /// One of the listed strings.
    Choice(&'static [&'static str]),
    /// Free text.
    Text,
}

/// A key's default.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DefaultValue {
    /// The key must be given.
    Required,
    /// The key may be left out; the model then does without it.
    Optional,
    /// A number, in the key's unit.
    Number(f64),
    /// A whole number.
    Integer(i64),
    /// A flag.
    Bool(bool),
    /// A choice.
    Choice(&'static str),
}

/// One input key.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    /// Name in the file, `section.key` (pellet files have no sections).
    pub key: &'static str,
    /// The model field its range errors name (`""`: none).
    pub field: &'static str,
    /// Its value.
    pub kind: Kind,
    /// Its default.
    pub default: DefaultValue,
    /// The plausible range of a number key in its input unit, inclusive:
    /// generous bounds (from toy guns to magnums, with room beyond) outside
    /// of which a value is refused as a typo or a unit slip (a 1e300 kg
    /// piston). Values at or below zero are left to the model's own range
    /// checks. `None`: only the model's checks apply.
    pub plausible: Option<(f64, f64)>,
}

impl Key {
    /// This key with plausible range `lo..=hi` (input units).
    const fn within(self, lo: f64, hi: f64) -> Key {
        Key {
            plausible: Some((lo, hi)),
            ..self
        }
    }
}

const fn num(key: &'static str, field: &'static str, si: f64, default: DefaultValue) -> Key {
    Key {
        key,
        field,
        kind: Kind::Number { si },
        default,
        plausible: None,
    }
}

const fn list(key: &'static str, si: f64) -> Key {
    Key {
        key,
        field: "",
        kind: Kind::NumberList { si },
        default: DefaultValue::Optional,
        plausible: None,
    }
}

const fn text(key: &'static str) -> Key {
    Key {
        key,
        field: "",
        kind: Kind::Text,
        default: DefaultValue::Optional,
        plausible: None,
    }
}

use DefaultValue::{Optional, Required};

const AIR: Air = Air::REFERENCE;
const OPT: Options = Options::REFERENCE;

/// The keys of a gun file.
#[rustfmt::skip]
pub const GUN_KEYS: &[Key] = &[
    text("name"),
    text("source"),
    num("spring.free_length_mm", "spring.free_length", MM, Optional).within(10.0, 3000.0),
    num("spring.precompression_mm", "spring.precompression", MM, Optional).within(0.0, 1000.0),
    num("spring.guide_friction_kgf", "spring.guide_friction", KGF, DefaultValue::Number(0.0)).within(0.0, 100.0),
    num("spring.total_coils", "spring.total_coils", 1.0, Optional).within(1.0, 500.0),
    num("spring.outside_diameter_mm", "spring.outside_diameter", MM, Optional).within(1.0, 300.0),
    num("spring.wire_diameter_mm", "spring.wire_diameter", MM, Optional).within(0.1, 30.0),
    num("spring.shear_modulus_gpa", "spring.shear_modulus", GPA, Optional).within(1.0, 300.0),
    num("spring.density_kg_m3", "spring.density", 1.0, Optional).within(100.0, 30000.0),
    num("spring.rate_n_per_m", "spring.rate", 1.0, Optional).within(1.0, 10000000.0),
    num("spring.mass_kg", "spring.mass", 1.0, Optional).within(1e-05, 50.0),
    num("spring.solid_length_mm", "spring.solid_length", MM, Optional).within(0.0, 3000.0),
    list("spring.table_compression_mm", MM),
    list("spring.table_compression_in", INCH),
    list("spring.table_force_n", 1.0),
    list("spring.table_force_kgf", KGF),
    list("spring.table_force_lbf", LBF),
    num("gas_ram.rod_diameter_mm", "gas_ram.rod_diameter", MM, Optional).within(1.0, 100.0),
    num("gas_ram.charge_pressure_bar", "", 1e5, Optional).within(0.01, 2000.0),
    num("gas_ram.swept_volume_cm3", "gas_ram.swept_volume", 1e-6, Optional).within(0.001, 10000.0),
    num("gas_ram.dead_volume_cm3", "gas_ram.dead_volume", 1e-6, Optional).within(0.001, 10000.0),
    num("gas_ram.exponent", "gas_ram.exponent", 1.0, Optional),
    num("piston.mass_kg", "piston.mass", 1.0, Required).within(0.001, 100.0),
    num("piston.seal_friction_kgf", "piston.seal_friction", KGF, Required).within(0.0, 1000.0),
    num("chamber.diameter_mm", "chamber.diameter", MM, Required).within(1.0, 500.0),
    num("chamber.stroke_mm", "chamber.stroke", MM, Required).within(1.0, 2000.0),
    num("chamber.seal_cavity_depth_mm", "chamber.seal_cavity_depth", MM, DefaultValue::Number(0.0)).within(0.0, 100.0),
    num("chamber.port_diameter_mm", "chamber.port_diameter", MM, Required).within(0.01, 500.0),
    num("chamber.port_length_mm", "chamber.port_length", MM, Required).within(0.0, 2000.0),
    num("chamber.discharge_coefficient", "chamber.discharge_coefficient", 1.0, DefaultValue::Number(1.0)),
    num("chamber.heat_transfer_w_m2k", "chamber.heat_transfer", 1.0, DefaultValue::Number(0.0)).within(0.0, 100000.0),
    num("barrel.bore_mm", "barrel.bore", MM, Required).within(0.5, 100.0),
    num("barrel.length_m", "barrel.length", 1.0, Required).within(0.001, 10.0),
    num("barrel.twist_m_per_turn", "", 1.0, Optional).within(0.01, 100.0),
    num("barrel.breech_gap_mm", "barrel.breech_gap", MM, Optional).within(0.0, 1000.0),
    num("barrel.dead_volume_mm3", "barrel.dead_volume", 1e-9, Optional).within(0.0, 100000000.0),
    num("air.pressure_pa", "air.pressure", 1.0, DefaultValue::Number(AIR.pressure)).within(1e-3, 1e8),
    num("air.temperature_k", "air.temperature", 1.0, DefaultValue::Number(AIR.temperature)).within(50.0, 2000.0),
    num("air.gas_constant_j_kgk", "air.gas_constant", 1.0, DefaultValue::Number(AIR.gas_constant)).within(50.0, 10000.0),
    num("air.gamma", "air.gamma", 1.0, DefaultValue::Number(AIR.gamma)),
    Key { key: "model.spring_model", field: "", kind: Kind::Choice(&["fe", "finite-element", "mass-corrected", "massless"]), default: DefaultValue::Choice("fe"), plausible: None },
    Key { key: "model.elements", field: "options.elements", kind: Kind::Integer, default: DefaultValue::Integer(SpringModel::REFERENCE_ELEMENTS as i64), plausible: None },
    Key { key: "model.channel", field: "", kind: Kind::Choice(&["lumped", "discharge", "neglected"]), default: DefaultValue::Choice("lumped"), plausible: None },
    num("model.restitution", "options.restitution", 1.0, DefaultValue::Number(OPT.restitution)),
    Key { key: "model.breech_kinetic_energy", field: "", kind: Kind::Bool, default: DefaultValue::Bool(OPT.breech_kinetic_energy), plausible: None },
    Key { key: "model.skirt_pressure", field: "", kind: Kind::Choice(&["absolute", "gauge"]), default: DefaultValue::Choice("absolute"), plausible: None },
    num("model.flow_regularisation", "options.flow_regularisation", 1.0, Optional),
    num("model.spring_friction_velocity_m_s", "options.spring_friction_velocity", 1.0, DefaultValue::Number(OPT.spring_friction_velocity)),
    Key { key: "model.vented_chamber", field: "", kind: Kind::Bool, default: DefaultValue::Bool(OPT.vented_chamber), plausible: None },
];

/// The keys of a pellet file.
#[rustfmt::skip]
pub const PELLET_KEYS: &[Key] = &[
    text("name"),
    text("source"),
    num("mass_g", "pellet.mass", GRAM, Required).within(0.001, 1000.0),
    num("moment_of_inertia_kg_m2", "pellet.inertia", 1.0, Required).within(1e-15, 0.001),
    num("breaking_force_kgf", "pellet.breaking_force", KGF, Required).within(0.0, 1000.0),
    num("elastic_friction_kgf", "pellet.elastic_friction", KGF, Required).within(0.0, 1000.0),
    num("skirt_depth_mm", "pellet.skirt_depth", MM, Required).within(0.0, 100.0),
    num("skirt_friction", "pellet.skirt_friction", 1.0, Required),
    num("rifling_friction", "pellet.rifling_friction", 1.0, Optional),
];

/// An input key in another unit: the bench's units (grains, inches, lbf,
/// lbf/in, psi) and a few metric ones beside the SI and metric keys of
/// [`GUN_KEYS`] and [`PELLET_KEYS`]. A file gives at most one key of a pair;
/// the value is converted to the key it stands for at decoding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Alias {
    /// Its name in the file, `section.key`.
    pub key: &'static str,
    /// The key of [`GUN_KEYS`] or [`PELLET_KEYS`] it stands for.
    pub of: &'static str,
    /// SI per unit of this key (the key it stands for converts with its own).
    pub si: f64,
}

const fn alias(key: &'static str, of: &'static str, si: f64) -> Alias {
    Alias { key, of, si }
}

/// The keys of a gun file in other units.
#[rustfmt::skip]
pub const GUN_ALIASES: &[Alias] = &[
    alias("spring.free_length_in", "spring.free_length_mm", INCH),
    alias("spring.precompression_in", "spring.precompression_mm", INCH),
    alias("spring.guide_friction_lbf", "spring.guide_friction_kgf", LBF),
    alias("spring.outside_diameter_in", "spring.outside_diameter_mm", INCH),
    alias("spring.wire_diameter_in", "spring.wire_diameter_mm", INCH),
    alias("spring.rate_lbf_per_in", "spring.rate_n_per_m", LBF / INCH),
    alias("spring.mass_g", "spring.mass_kg", GRAM),
    alias("spring.mass_lb", "spring.mass_kg", POUND),
    alias("spring.solid_length_in", "spring.solid_length_mm", INCH),
    alias("piston.mass_g", "piston.mass_kg", GRAM),
    alias("piston.mass_lb", "piston.mass_kg", POUND),
    alias("piston.seal_friction_lbf", "piston.seal_friction_kgf", LBF),
    alias("chamber.diameter_in", "chamber.diameter_mm", INCH),
    alias("chamber.stroke_in", "chamber.stroke_mm", INCH),
    alias("chamber.seal_cavity_depth_in", "chamber.seal_cavity_depth_mm", INCH),
    alias("chamber.port_diameter_in", "chamber.port_diameter_mm", INCH),
    alias("chamber.port_length_in", "chamber.port_length_mm", INCH),
    alias("barrel.bore_in", "barrel.bore_mm", INCH),
    alias("barrel.length_in", "barrel.length_m", INCH),
    alias("barrel.length_mm", "barrel.length_m", MM),
    alias("barrel.twist_in_per_turn", "barrel.twist_m_per_turn", INCH),
    alias("barrel.breech_gap_in", "barrel.breech_gap_mm", INCH),
    alias("air.pressure_psi", "air.pressure_pa", PSI),
    alias("gas_ram.rod_diameter_in", "gas_ram.rod_diameter_mm", INCH),
    alias("gas_ram.charge_pressure_psi", "gas_ram.charge_pressure_bar", PSI),
];

/// The keys of a pellet file in other units.
#[rustfmt::skip]
pub const PELLET_ALIASES: &[Alias] = &[
    alias("mass_gr", "mass_g", GRAIN),
    alias("breaking_force_lbf", "breaking_force_kgf", LBF),
    alias("elastic_friction_lbf", "elastic_friction_kgf", LBF),
    alias("skirt_depth_in", "skirt_depth_mm", INCH),
];

/// Every name of the quantity of input key `key` (a key or an alias, with
/// or without the `pellet.`/`gun.` prefix of `--set`): the key of
/// [`GUN_KEYS`]/[`PELLET_KEYS`] and its aliases, as file keys.
pub fn siblings(key: &str) -> Vec<&'static str> {
    let bare = key
        .strip_prefix("pellet.")
        .or_else(|| key.strip_prefix("gun."))
        .unwrap_or(key);
    let of = GUN_ALIASES
        .iter()
        .chain(PELLET_ALIASES)
        .find(|a| a.key == bare)
        .map_or(bare, |a| a.of);
    let Some(k) = GUN_KEYS.iter().chain(PELLET_KEYS).find(|k| k.key == of) else {
        return Vec::new();
    };
    std::iter::once(k.key)
        .chain(
            GUN_ALIASES
                .iter()
                .chain(PELLET_ALIASES)
                .filter(|a| a.of == k.key)
                .map(|a| a.key),
        )
        .collect()
}

/// The key (of either file) whose range errors name model field `field`.
pub fn by_field(field: &str) -> Option<&'static Key> {
    GUN_KEYS
        .iter()
        .chain(PELLET_KEYS)
        .find(|k| !k.field.is_empty() && k.field == field)
}

/// A decoded file: every key with its value, defaults filled in.
#[derive(Clone, Debug)]
pub struct Values {
    origin: String,
    values: BTreeMap<&'static str, Value>,
}

impl Values {
    /// Number `key` in SI (its default if not given); `None` for an optional
    /// key left out.
    pub fn si(&self, key: &str) -> Option<f64> {
        let k = find(key);
        let Kind::Number { si } = k.kind else {
            panic!("{key} is not a number key")
        };
        self.values.get(key).map(|v| number(v) * si)
    }

    /// Number-list `key` in SI; `None` if not given.
    pub fn list_si(&self, key: &str) -> Option<Vec<f64>> {
        let k = find(key);
        let Kind::NumberList { si } = k.kind else {
            panic!("{key} is not a number-list key")
        };
        self.values
            .get(key)
            .and_then(Value::as_array)
            .map(|a| a.iter().map(|v| number(v) * si).collect())
    }

    /// Number `key` in its input unit.
    pub fn raw(&self, key: &str) -> Option<f64> {
        self.values.get(key).map(number)
    }

    /// Whole number `key`.
    pub fn integer(&self, key: &str) -> i64 {
        match self.values.get(key) {
            Some(Value::Integer(i)) => *i,
            other => panic!("{key}: not an integer ({other:?})"),
        }
    }

    /// Flag `key`.
    pub fn flag(&self, key: &str) -> bool {
        self.values
            .get(key)
            .and_then(Value::as_bool)
            .unwrap_or(false)
    }

    /// Choice or text `key`.
    pub fn text(&self, key: &str) -> Option<&str> {
        self.values.get(key).and_then(Value::as_str)
    }

    /// Where the file came from.
    pub fn origin(&self) -> &str {
        &self.origin
    }
}

fn find(key: &str) -> &'static Key {
    GUN_KEYS
        .iter()
        .chain(PELLET_KEYS)
        .find(|k| k.key == key)
        .unwrap_or_else(|| panic!("{key} is not an input key"))
}

fn number(v: &Value) -> f64 {
    match v {
        Value::Float(f) => *f,
        Value::Integer(i) => *i as f64,
        _ => f64::NAN,
    }
}

/// Decode `table` against `keys` and their `aliases` (keys in other units,
/// converted): unknown keys, values of the wrong kind, one quantity given
/// twice and missing required keys are errors naming the key; defaults are
/// filled in.
pub fn decode(
    table: &Table,
    (keys, aliases): (&'static [Key], &'static [Alias]),
    origin: &str,
) -> Result<Values> {
    let bad = |message: String| Error::Parse {
        origin: origin.into(),
        message,
    };
    let mut values = BTreeMap::new();
    let mut given: Vec<(String, &Value)> = Vec::new();
    for (name, v) in table {
        match v {
            Value::Table(section)
                if keys.iter().any(|k| k.key.starts_with(&format!("{name}."))) =>
            {
                for (sub, w) in section {
                    given.push((format!("{name}.{sub}"), w));
                }
            }
            _ => given.push((name.clone(), v)),
        }
    }
    // Keys in other units stand for their key, converted; one name per
    // quantity.
    let mut converted: Vec<(String, Value)> = Vec::new();
    for (name, v) in &given {
        let Some(a) = aliases.iter().find(|a| a.key == *name) else {
            continue;
        };
        let Kind::Number { si } = find(a.of).kind else {
            unreachable!("aliases stand for number keys")
        };
        if let Some(other) = given
            .iter()
            .map(|g| g.0.as_str())
            .find(|g| *g != name && siblings(a.of).contains(g))
        {
            return Err(Error::Invalid {
                origin: origin.into(),
                message: format!(
                    "`{name}` and `{other}` give the same quantity in two units: give exactly one"
                ),
            });
        }
        let x = match v {
            Value::Float(f) => *f,
            Value::Integer(i) => *i as f64,
            other => return Err(bad(format!("`{name}` = {other} must be a number"))),
        };
        converted.push((a.of.to_string(), Value::Float(x * a.si / si)));
    }
    let given: Vec<(String, &Value)> = given
        .into_iter()
        .filter(|(n, _)| !aliases.iter().any(|a| a.key == n))
        .chain(converted.iter().map(|(n, v)| (n.clone(), v)))
        .collect();
    for (name, v) in given {
        let Some(k) = keys.iter().find(|k| k.key == name) else {
            let (section, field) = name.rsplit_once('.').unwrap_or(("", &name));
            let expected: Vec<String> = keys
                .iter()
                .map(|k| k.key)
                .chain(aliases.iter().map(|a| a.key))
                .filter(|k| k.rsplit_once('.').map_or("", |p| p.0) == section)
                .map(|k| format!("`{}`", k.rsplit_once('.').map_or(k, |p| p.1)))
                .collect();
            let place = if section.is_empty() {
                String::new()
            } else {
                format!(" in `{section}`")
            };
            return Err(bad(format!(
                "unknown field `{field}`{place}, expected one of {}",
                expected.join(", ")
            )));
        };
        let ok = match k.kind {
            Kind::Number { .. } => matches!(v, Value::Float(_) | Value::Integer(_)),
            Kind::Integer => matches!(v, Value::Integer(_)),
            Kind::NumberList { .. } => v.as_array().is_some_and(|a| {
                a.iter()
                    .all(|x| matches!(x, Value::Float(_) | Value::Integer(_)))
            }),
            Kind::Bool => matches!(v, Value::Boolean(_)),
            Kind::Choice(_) | Kind::Text => matches!(v, Value::String(_)),
        };
        if let (Kind::Choice(allowed), Value::String(text)) = (k.kind, v) {
            if !allowed.contains(&text.as_str()) {
                return Err(Error::Invalid {
                    origin: origin.into(),
                    message: format!(
                        "{name} = \"{text}\" is not one of \"{}\"",
                        allowed.join("\", \"")
                    ),
                });
            }
        }
        if !ok {
            let wanted = match k.kind {
                Kind::Number { .. } => "a number".to_string(),
                Kind::Integer => "a whole number".to_string(),
                Kind::NumberList { .. } => "a list of numbers, e.g. [0, 10.5, 21]".to_string(),
                Kind::Bool => "true or false".to_string(),
                Kind::Choice(c) => format!("one of \"{}\"", c.join("\", \"")),
                Kind::Text => "a quoted string".to_string(),
            };
            return Err(bad(format!("`{name}` = {v} must be {wanted}")));
        }
        if let (Some((lo, hi)), Kind::Number { .. }) = (k.plausible, k.kind) {
            let x = number(v);
            let show = |x: f64| {
                if x != 0.0 && !(1e-3..1e6).contains(&x.abs()) {
                    format!("{x:e}")
                } else {
                    format!("{x}")
                }
            };
            // Zero, negative and non-finite values are left to the model's
            // range checks, whose messages say what the field must be.
            if x > 0.0 && x.is_finite() && !(lo..=hi).contains(&x) {
                return Err(Error::Invalid {
                    origin: origin.into(),
                    message: format!(
                        "{name} = {} is outside the plausible range {} to {} of an airgun \
                         (refused as a likely typo or unit slip; the key's unit is in its name)",
                        show(x),
                        show(lo),
                        show(hi)
                    ),
                });
            }
        }
        values.insert(k.key, v.clone());
    }
    for k in keys {
        if values.contains_key(k.key) {
            continue;
        }
        let v = match k.default {
            DefaultValue::Required => return Err(bad(format!("missing field `{}`", k.key))),
            DefaultValue::Optional => continue,
            DefaultValue::Number(x) => Value::Float(x),
            DefaultValue::Integer(i) => Value::Integer(i),
            DefaultValue::Bool(b) => Value::Boolean(b),
            DefaultValue::Choice(c) => Value::String(c.into()),
        };
        values.insert(k.key, v);
    }
    Ok(Values {
        origin: origin.into(),
        values,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `key = value` lines of a template, commented out or not, as
    /// `section.key` (top-level keys bare).
    fn template_keys(text: &str) -> Vec<String> {
        let mut section = String::new();
        let mut keys = Vec::new();
        for line in text.lines() {
            let l = line.trim_start_matches('#').trim();
            if let Some(s) = l.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
                section = s.to_string();
            } else if let Some((k, _)) = l.split_once(" = ") {
                let k = k.trim();
                if !k.is_empty()
                    && k.chars()
                        .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
                {
                    keys.push(if section.is_empty() {
                        k.to_string()
                    } else {
                        format!("{section}.{k}")
                    });
                }
            }
        }
        keys
    }

    #[test]
    fn the_templates_show_every_key_and_only_known_keys() {
        for (template, table, aliases) in [
            (crate::GUN_TEMPLATE, GUN_KEYS, GUN_ALIASES),
            (crate::PELLET_TEMPLATE, PELLET_KEYS, PELLET_ALIASES),
        ] {
            let shown = template_keys(template);
            for k in table {
                assert!(shown.iter().any(|s| s == k.key), "template lacks {}", k.key);
            }
            for s in &shown {
                assert!(
                    table.iter().any(|k| k.key == s) || aliases.iter().any(|a| a.key == s),
                    "template shows unknown key {s}"
                );
            }
        }
    }

    #[test]
    fn every_alias_stands_for_a_number_key_and_has_its_siblings() {
        for a in GUN_ALIASES.iter().chain(PELLET_ALIASES) {
            assert!(matches!(find(a.of).kind, Kind::Number { .. }), "{}", a.key);
            let sib = siblings(a.key);
            assert_eq!(sib[0], a.of);
            assert!(sib.contains(&a.key));
            assert_eq!(siblings(a.of), sib);
        }
        assert_eq!(siblings("pellet.mass_gr"), ["mass_g", "mass_gr"]);
        assert!(siblings("no.such_key").is_empty());
    }

    #[test]
    fn every_range_field_names_one_key() {
        for k in GUN_KEYS.iter().chain(PELLET_KEYS) {
            if !k.field.is_empty() {
                assert_eq!(by_field(k.field).map(|f| f.key), Some(k.key));
            }
        }
    }
}
