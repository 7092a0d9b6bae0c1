//! A gun and a pellet as TOML tables (from presets or files), with `--set`
//! overrides, turned into a validated [`Model`].

use crate::error::{Error, Result};
use crate::input::{self, localise};
use crate::keys::{self, GUN_ALIASES, GUN_KEYS, PELLET_ALIASES, PELLET_KEYS};
use airgun_model::Model;
use toml::{Table, Value};

/// Built-in gun presets: (name, TOML text).
pub const GUN_PRESETS: &[(&str, &str)] = &[
    ("rs2", include_str!("../presets/guns/rs2.toml")),
    ("pistol", include_str!("../presets/guns/pistol.toml")),
    (
        "magnum-5.5",
        include_str!("../presets/guns/magnum-5.5.toml"),
    ),
    (
        "foam-dart-blaster",
        include_str!("../presets/guns/foam-dart-blaster.toml"),
    ),
    ("gas-ram", include_str!("../presets/guns/gas-ram.toml")),
];

/// Built-in pellet presets: (name, TOML text).
pub const PELLET_PRESETS: &[(&str, &str)] = &[
    (
        "jsb-0.510",
        include_str!("../presets/pellets/jsb-0.510.toml"),
    ),
    (
        "jsb-0.547",
        include_str!("../presets/pellets/jsb-0.547.toml"),
    ),
    (
        "jsb-0.670",
        include_str!("../presets/pellets/jsb-0.670.toml"),
    ),
    (
        "jsb-0.870",
        include_str!("../presets/pellets/jsb-0.870.toml"),
    ),
    ("slug-5.5", include_str!("../presets/pellets/slug-5.5.toml")),
    (
        "foam-dart",
        include_str!("../presets/pellets/foam-dart.toml"),
    ),
];

/// Commented template of a gun file (`airgun init`).
pub const GUN_TEMPLATE: &str = include_str!("../templates/gun.toml");
/// Commented template of a pellet file (`airgun init`).
pub const PELLET_TEMPLATE: &str = include_str!("../templates/pellet.toml");

/// Where a table came from, for error messages.
#[derive(Clone, Debug)]
struct Source {
    origin: String,
    table: Table,
}

/// A gun and a pellet, editable before the model is built.
#[derive(Clone, Debug)]
pub struct Setup {
    gun: Source,
    pellet: Source,
}

fn parse(origin: &str, text: &str) -> Result<Table> {
    text.parse::<Table>().map_err(|e| Error::Parse {
        origin: origin.into(),
        message: e.to_string().trim_end().replace('\n', " "),
    })
}

/// The text of a preset or file, with the name errors give it.
fn read(kind: &'static str, presets: &[(&str, &str)], spec: &str) -> Result<(String, String)> {
    if let Some((name, text)) = presets.iter().find(|p| p.0 == spec) {
        return Ok((format!("{kind} preset `{name}`"), text.to_string()));
    }
    let looks_like_path = spec.contains('/') || spec.contains('\\') || spec.ends_with(".toml");
    if !looks_like_path {
        return Err(Error::UnknownPreset {
            kind,
            name: spec.into(),
            known: presets.iter().map(|p| p.0).collect::<Vec<_>>().join(", "),
        });
    }
    let text = std::fs::read_to_string(spec).map_err(|cause| Error::Io {
        path: spec.into(),
        cause,
    })?;
    Ok((spec.into(), text))
}

fn load(kind: &'static str, presets: &[(&str, &str)], spec: &str) -> Result<Source> {
    let (origin, text) = read(kind, presets, spec)?;
    Ok(Source {
        table: parse(&origin, &text)?,
        origin,
    })
}

impl Setup {
    /// Load a gun and a pellet, each a preset name or a path to a TOML file.
    pub fn load(gun: &str, pellet: &str) -> Result<Self> {
        Ok(Self {
            gun: load("gun", GUN_PRESETS, gun)?,
            pellet: load("pellet", PELLET_PRESETS, pellet)?,
        })
    }

    /// The texts [`Setup::load`] would parse, each `(origin, TOML text)`:
    /// gun and pellet, each a preset name or a path to a TOML file (read
    /// now). With [`Setup::from_text`] they make the same setup; a caller
    /// can key a cache of models on them.
    pub fn read(gun: &str, pellet: &str) -> Result<[(String, String); 2]> {
        Ok([
            read("gun", GUN_PRESETS, gun)?,
            read("pellet", PELLET_PRESETS, pellet)?,
        ])
    }

    /// A gun and a pellet from TOML text; `*_origin` names them in errors.
    pub fn from_text(
        gun_origin: &str,
        gun: &str,
        pellet_origin: &str,
        pellet: &str,
    ) -> Result<Self> {
        Ok(Self {
            gun: Source {
                table: parse(gun_origin, gun)?,
                origin: gun_origin.into(),
            },
            pellet: Source {
                table: parse(pellet_origin, pellet)?,
                origin: pellet_origin.into(),
            },
        })
    }

    /// The benchmark: RS2 with the 0.670 g JSB pellet.
    pub fn benchmark() -> Self {
        Self::load("rs2", "jsb-0.670").expect("built-in presets parse")
    }

    /// Apply `key=value`. Keys starting with `pellet.` edit the pellet file;
    /// all others (`spring.`, `piston.`, `chamber.`, `barrel.`, `air.`,
    /// `model.`, optionally prefixed by `gun.`) edit the gun file. The value is
    /// read as TOML (number, boolean, quoted or bare string); the value `none`
    /// removes an optional key (e.g. `barrel.twist_m_per_turn=none` for a
    /// smooth bore).
    pub fn set(&mut self, assignment: &str) -> Result<()> {
        let origin = format!("--set {assignment}");
        let (key, raw) = assignment.split_once('=').ok_or_else(|| Error::Invalid {
            origin: origin.clone(),
            message: "expected KEY=VALUE, e.g. chamber.port_diameter_mm=3.0".into(),
        })?;
        let key = key.trim();
        let raw = raw.trim();
        let value = match parse(&origin, &format!("v = {raw}")) {
            Ok(mut t) => t.remove("v").expect("key v"),
            Err(_) => Value::String(raw.to_string()),
        };
        self.put(key, &origin, (raw != "none").then_some(value))
    }

    /// Set the numeric input key `key` (in the unit its name states, as in the
    /// files) to `value`, without going through text: `set_number("pellet.skirt_friction", 0.17)`.
    pub fn set_number(&mut self, key: &str, value: f64) -> Result<()> {
        let origin = format!("--set {key}={value}");
        if !value.is_finite() {
            return Err(Error::Invalid {
                origin,
                message: "the value must be a finite number".into(),
            });
        }
        self.put(key, &origin, Some(Value::Float(value)))
    }

    /// The value of the numeric input key `key` (in the unit its name states),
    /// `None` if the file does not give it (an optional key left at its
    /// default) or gives something that is not a number.
    pub fn number(&self, key: &str) -> Option<f64> {
        let (table, path) = match key.strip_prefix("pellet.") {
            Some(rest) => (&self.pellet.table, rest),
            None => (&self.gun.table, key.strip_prefix("gun.").unwrap_or(key)),
        };
        let mut parts = path.split('.');
        let mut v = table.get(parts.next()?)?;
        for p in parts {
            v = v.as_table()?.get(p)?;
        }
        match v {
            Value::Float(f) => Some(*f),
            Value::Integer(i) => Some(*i as f64),
            _ => None,
        }
    }

    /// Insert `value` at `key` (creating sections), or remove the key for
    /// `None`; the same quantity under its other names (another unit, see
    /// [`keys::siblings`]) is removed, so that an override in any unit
    /// replaces the file's value.
    fn put(&mut self, key: &str, origin: &str, value: Option<Value>) -> Result<()> {
        let (table, path) = if let Some(rest) = key.strip_prefix("pellet.") {
            (&mut self.pellet.table, rest)
        } else {
            (&mut self.gun.table, key.strip_prefix("gun.").unwrap_or(key))
        };
        for other in keys::siblings(path) {
            if other == path {
                continue;
            }
            match other.split_once('.') {
                Some((section, k)) => {
                    if let Some(Value::Table(t)) = table.get_mut(section) {
                        t.remove(k);
                    }
                }
                None => {
                    table.remove(other);
                }
            }
        }
        let parts: Vec<&str> = path.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(Error::Invalid {
                origin: origin.into(),
                message: format!("malformed key `{key}`"),
            });
        }
        let mut t = table;
        for p in &parts[..parts.len() - 1] {
            let entry = t
                .entry(p.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            t = entry.as_table_mut().ok_or_else(|| Error::Invalid {
                origin: origin.into(),
                message: format!("`{p}` is a value, not a section"),
            })?;
        }
        let last = parts[parts.len() - 1].to_string();
        match value {
            Some(v) => t.insert(last, v),
            None => t.remove(&last),
        };
        Ok(())
    }

    /// Display names of gun and pellet.
    pub fn names(&self) -> (String, String) {
        let name = |s: &Source| {
            s.table
                .get("name")
                .and_then(|v| v.as_str())
                .unwrap_or(&s.origin)
                .to_string()
        };
        (name(&self.gun), name(&self.pellet))
    }

    /// Decode, convert to SI and validate.
    pub fn model(&self) -> Result<Model> {
        let gun = keys::decode(&self.gun.table, (GUN_KEYS, GUN_ALIASES), &self.gun.origin)?;
        let pellet = keys::decode(
            &self.pellet.table,
            (PELLET_KEYS, PELLET_ALIASES),
            &self.pellet.origin,
        )?;
        let (g, air, options) = input::gun(&gun)?;
        Model::new(g, input::pellet(&pellet), air, options)
            .map_err(|e| localise(e, &self.gun.origin, &self.pellet.origin))
    }
}
