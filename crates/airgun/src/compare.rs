//! Tune comparison (`airgun compare`): variants of a gun and pellet, each
//! the base request with its own gun, pellet and overrides, fired alike and
//! set side by side, with each variant's difference from the first.

use crate::error::{Error, Result};
use crate::request::Request;
use crate::shot::{Outcome, Shot};
use airgun_model::EventKind;

/// One variant: its label and what it fires.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Column heading.
    pub label: String,
    /// The shot request (the base's with this variant's changes).
    pub request: Request,
}

impl Variant {
    /// `[LABEL:] [gun=G] [pellet=P] [KEY=VALUE ...]` (whitespace-separated)
    /// on top of `base`: `gun=` and `pellet=` replace the base's gun and
    /// pellet (a preset or a file), every other `KEY=VALUE` is an override
    /// after the base's. Without a label the variant is named by its words
    /// (or `base`).
    pub fn parse(spec: &str, base: &Request) -> Result<Self> {
        let (label, words) = match spec.split_once(':') {
            // A colon inside the first word's value is not a label (a path).
            Some((l, rest)) if !l.contains('=') => (Some(l.trim().to_string()), rest),
            _ => (None, spec),
        };
        let mut request = base.clone();
        let mut shown = Vec::new();
        for w in words.split_whitespace() {
            let Some((k, v)) = w.split_once('=') else {
                return Err(Error::Invalid {
                    origin: format!("variant `{spec}`"),
                    message: format!(
                        "`{w}` is not KEY=VALUE (e.g. chamber.port_diameter_mm=3.0, gun=FILE, pellet=NAME)"
                    ),
                });
            };
            match k {
                "gun" => request.gun = v.to_string(),
                "pellet" => request.pellet = v.to_string(),
                _ => request.sets.push(w.to_string()),
            }
            shown.push(w);
        }
        let label = label.filter(|l| !l.is_empty()).unwrap_or_else(|| {
            if shown.is_empty() {
                "base".into()
            } else {
                shown.join(" ")
            }
        });
        Ok(Self { label, request })
    }
}

/// One row of the comparison: a quantity, its unit, and its value in each
/// variant (`None` where it does not apply: an event that did not happen,
/// a muzzle velocity of a pellet that stopped).
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// What the row is.
    pub quantity: String,
    /// Its unit.
    pub unit: &'static str,
    /// Per variant.
    pub values: Vec<Option<f64>>,
}

/// The comparison of `shots` (one per variant, in order): outcome-dependent
/// muzzle quantities, peaks and their times, the first time of every event
/// kind, the energy budget at the end and its closure.
pub fn table(shots: &[&Shot]) -> Vec<Row> {
    let mut rows = Vec::new();
    let mut row = |q: &str, unit: &'static str, f: &dyn Fn(&Shot) -> Option<f64>| {
        rows.push(Row {
            quantity: q.into(),
            unit,
            values: shots.iter().map(|s| f(s)).collect(),
        })
    };
    let exit = |s: &Shot| s.outcome == Outcome::MuzzleExit;
    row("muzzle velocity", "m/s", &|s| {
        exit(s).then_some(s.muzzle_velocity)
    });
    row("muzzle energy", "J", &|s| {
        exit(s).then_some(s.muzzle_energy)
    });
    row("end of shot", "ms", &|s| Some(s.exit_time * 1e3));
    row("pellet travel", "m", &|s| Some(s.pellet_travel));
    row("peak chamber pressure", "kPa", &|s| {
        Some(s.peaks.chamber_pressure.value / 1e3)
    });
    row("  at", "ms", &|s| Some(s.peaks.chamber_pressure.time * 1e3));
    row("peak breech pressure", "kPa", &|s| {
        Some(s.peaks.breech_pressure.value / 1e3)
    });
    row("  at", "ms", &|s| Some(s.peaks.breech_pressure.time * 1e3));
    row("peak chamber temperature", "K", &|s| {
        Some(s.peaks.chamber_temperature.value)
    });
    row("peak breech temperature", "K", &|s| {
        Some(s.peaks.breech_temperature.value)
    });
    row("peak port Mach", "", &|s| Some(s.peaks.port_mach.value));
    for kind in EventKind::ALL {
        if !shots
            .iter()
            .any(|s| s.events.iter().any(|e| e.kind == kind))
        {
            continue;
        }
        let name = format!("first {}", kind.as_str().replace('_', " "));
        row(&name, "ms", &|s| {
            s.events
                .iter()
                .find(|e| e.kind == kind)
                .map(|e| e.time * 1e3)
        });
    }
    if let Some(first) = shots.first() {
        for (k, r) in first.energy.rows.iter().enumerate() {
            let name = format!("energy {} {}", r.group, r.row.replace('_', " "));
            row(&name, "J", &|s| Some(s.energy.rows[k].end));
        }
    }
    row("closure", "J", &|s| Some(s.energy.closure));
    rows
}

/// The comparison as a text table: a column per variant, then for each
/// variant after the first its difference from the first.
pub fn text(labels: &[String], outcomes: &[&str], rows: &[Row]) -> String {
    let w = 14;
    let mut head = format!("{:<34}{:<6}", "", "");
    for l in labels {
        head += &format!("{:>w$}", truncate(l, w - 1));
    }
    for l in labels.iter().skip(1) {
        head += &format!("{:>w$}", truncate(&format!("{l} - A"), w - 1));
    }
    let mut out = head.trim_end().to_string() + "\n";
    let mut line = format!("{:<34}{:<6}", "outcome", "");
    for o in outcomes {
        line += &format!("{:>w$}", truncate(o, w - 1));
    }
    out += line.trim_end();
    out.push('\n');
    let fmt = |v: Option<f64>| match v {
        None => "-".to_string(),
        Some(0.0) => "0".to_string(),
        Some(x) if x.abs() >= 1e5 || x.abs() < 1e-3 => format!("{x:.4e}"),
        // Six significant digits.
        Some(x) => {
            let decimals = (5 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
            format!("{x:.decimals$}")
        }
    };
    for r in rows {
        let mut line = format!("{:<34}{:<6}", r.quantity, r.unit);
        for v in &r.values {
            line += &format!("{:>w$}", fmt(*v));
        }
        let a = r.values.first().copied().flatten();
        for v in r.values.iter().skip(1) {
            let d = match (v, a) {
                (Some(v), Some(a)) => Some(v - a),
                _ => None,
            };
            line += &format!("{:>w$}", fmt(d));
        }
        out += line.trim_end();
        out.push('\n');
    }
    out
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        s.chars().take(n - 1).collect::<String>() + "~"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_parse_labels_guns_and_overrides() {
        let base = Request::default();
        let v =
            Variant::parse("3 mm: chamber.port_diameter_mm=3.0 pellet=jsb-0.547", &base).unwrap();
        assert_eq!(v.label, "3 mm");
        assert_eq!(v.request.pellet, "jsb-0.547");
        assert_eq!(v.request.sets, ["chamber.port_diameter_mm=3.0"]);
        let v = Variant::parse("gun=pistol", &base).unwrap();
        assert_eq!(
            (v.label.as_str(), v.request.gun.as_str()),
            ("gun=pistol", "pistol")
        );
        assert_eq!(Variant::parse("", &base).unwrap().label, "base");
        assert!(Variant::parse("heavy: piston.mass_kg", &base).is_err());
    }
}
