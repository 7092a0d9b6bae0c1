//! Measured shots: the CSV format of `airgun fit --data` and of
//! `validation/data/table2.csv`.
//!
//! One row per configuration. Columns (units in the names, as in the gun
//! files; `#` starts a comment line; cells may be quoted):
//!
//! | column | meaning |
//! |---|---|
//! | `gun` | gun preset or path to a gun file (relative paths: first beside the data file) |
//! | `pellet` | pellet preset or path |
//! | `barrel_length_m` or `barrel_length_in` | optional, overrides the gun's `barrel.length_m` |
//! | `set` | optional `--set` overrides, `;`-separated (`chamber.port_diameter_mm=3.0; model.restitution=0.2`) |
//! | `label` | optional free text naming the row |
//! | `velocity_m_s` or `velocity_fps` | mean measured muzzle velocity |
//! | `se_m_s` or `se_fps` | its standard error (of the mean) |
//! | `sd_m_s` or `sd_fps` with `shots` | or the string's standard deviation and shot count |
//! | `string_m_s` or `string_fps` | or the individual shots, `;`-separated, instead of the four above |
//!
//! Each row gives its velocity one way only: a mean with its standard error,
//! a mean with SD and shot count, or a string (mean, SD, standard error and
//! extreme spread computed from it). Conversions from fps and inches use
//! [`airgun::units`].

use crate::error::{FitError, Result};
use airgun::units::{FPS, INCH};
use airgun::Setup;
use std::path::{Path, PathBuf};

/// Statistics of a chronograph string, m/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StringStats {
    /// Number of shots.
    pub shots: usize,
    /// Mean, m/s.
    pub mean: f64,
    /// Sample standard deviation (n - 1), m/s.
    pub sd: f64,
    /// Standard error of the mean, m/s.
    pub se: f64,
    /// Extreme spread (fastest minus slowest), m/s.
    pub extreme_spread: f64,
}

impl StringStats {
    /// The statistics of `shots` (m/s); `None` for fewer than two shots.
    pub fn of(shots: &[f64]) -> Option<Self> {
        let n = shots.len();
        if n < 2 {
            return None;
        }
        let mean = shots.iter().sum::<f64>() / n as f64;
        let var = shots.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let (lo, hi) = shots
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        Some(Self {
            shots: n,
            mean,
            sd: var.sqrt(),
            se: (var / n as f64).sqrt(),
            extreme_spread: hi - lo,
        })
    }
}

/// One measured configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredShot {
    /// The file the row is in (or what named the text).
    pub file: String,
    /// Line of the row in its file (1-based).
    pub line: u64,
    /// Gun preset or path, as written.
    pub gun: String,
    /// Pellet preset or path, as written.
    pub pellet: String,
    /// Barrel length, m, if the row overrides it.
    pub barrel_length: Option<f64>,
    /// `--set` overrides, in order.
    pub sets: Vec<String>,
    /// Free text naming the row.
    pub label: Option<String>,
    /// Mean measured muzzle velocity, m/s.
    pub velocity: f64,
    /// Standard error of the mean, m/s.
    pub standard_error: f64,
    /// The string's statistics, when the row gave the shots.
    pub string: Option<StringStats>,
    /// Where gun and pellet paths are resolved first (the data file's folder).
    pub base_dir: Option<PathBuf>,
}

/// Columns a data file may have.
pub const COLUMNS: [&str; 15] = [
    "gun",
    "pellet",
    "barrel_length_m",
    "barrel_length_in",
    "set",
    "label",
    "velocity_m_s",
    "velocity_fps",
    "se_m_s",
    "se_fps",
    "sd_m_s",
    "sd_fps",
    "shots",
    "string_m_s",
    "string_fps",
];

/// Columns that can group a `--free-by` parameter.
pub const GROUP_COLUMNS: [&str; 5] = ["gun", "pellet", "barrel_length_m", "set", "label"];

impl MeasuredShot {
    /// The setup this row describes: gun and pellet loaded, barrel length and
    /// `set` overrides applied.
    pub fn setup(&self) -> airgun::Result<Setup> {
        let resolve = |spec: &str| -> String {
            let looks_like_path = spec.contains('/') || spec.ends_with(".toml");
            match &self.base_dir {
                Some(dir) if looks_like_path && Path::new(spec).is_relative() => {
                    let p = dir.join(spec);
                    if p.exists() {
                        p.display().to_string()
                    } else {
                        spec.to_string()
                    }
                }
                _ => spec.to_string(),
            }
        };
        let mut s = Setup::load(&resolve(&self.gun), &resolve(&self.pellet))?;
        if let Some(l) = self.barrel_length {
            s.set_number("barrel.length_m", l)?;
        }
        for a in &self.sets {
            s.set(a)?;
        }
        Ok(s)
    }

    /// The value of a grouping column ([`GROUP_COLUMNS`]) for this row.
    pub fn group_value(&self, column: &str) -> Option<String> {
        match column {
            "gun" => Some(self.gun.clone()),
            "pellet" => Some(self.pellet.clone()),
            "barrel_length_m" => self.barrel_length.map(|l| format!("{l}")),
            "set" => Some(self.sets.join("; ")),
            "label" => self.label.clone(),
            _ => None,
        }
    }

    /// A short name for tables: the label, or gun, pellet and barrel.
    pub fn name(&self) -> String {
        if let Some(l) = &self.label {
            return l.clone();
        }
        let mut n = format!("{} / {}", self.gun, self.pellet);
        if let Some(l) = self.barrel_length {
            n += &format!(" / {l} m");
        }
        if !self.sets.is_empty() {
            n += &format!(" / {}", self.sets.join("; "));
        }
        n
    }
}

/// Read a measurement file.
pub fn read(path: &Path) -> Result<Vec<MeasuredShot>> {
    let text = std::fs::read_to_string(path).map_err(|cause| FitError::Io {
        path: path.display().to_string(),
        cause,
    })?;
    let mut rows = parse(&path.display().to_string(), &text)?;
    let dir = path.parent().map(Path::to_path_buf);
    for r in &mut rows {
        r.base_dir = dir.clone();
    }
    Ok(rows)
}

/// Parse measurement CSV text; `origin` names it in errors.
pub fn parse(origin: &str, text: &str) -> Result<Vec<MeasuredShot>> {
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let header_err = |message: String| FitError::Header {
        path: origin.into(),
        message,
    };
    let headers = reader
        .headers()
        .map_err(|e| header_err(e.to_string()))?
        .clone();
    let names: Vec<String> = headers.iter().map(str::to_string).collect();
    for (i, n) in names.iter().enumerate() {
        if !COLUMNS.contains(&n.as_str()) {
            return Err(header_err(format!(
                "unknown column `{n}`; the columns are {}",
                COLUMNS.join(", ")
            )));
        }
        if names[..i].contains(n) {
            return Err(header_err(format!("column `{n}` appears twice")));
        }
    }
    for required in ["gun", "pellet"] {
        if !names.iter().any(|n| n == required) {
            return Err(header_err(format!("missing column `{required}`")));
        }
    }
    let pairs = [
        ("barrel_length_m", "barrel_length_in"),
        ("velocity_m_s", "velocity_fps"),
        ("se_m_s", "se_fps"),
        ("sd_m_s", "sd_fps"),
        ("string_m_s", "string_fps"),
    ];
    for (a, b) in pairs {
        if names.iter().any(|n| n == a) && names.iter().any(|n| n == b) {
            return Err(header_err(format!(
                "columns `{a}` and `{b}` give the same quantity; keep one"
            )));
        }
    }
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            FitError::Row {
                path: origin.into(),
                line,
                column: "row".into(),
                message: e.to_string(),
            }
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |name: &str| -> Option<&str> {
            names
                .iter()
                .position(|n| n == name)
                .and_then(|i| record.get(i))
                .filter(|v| !v.is_empty())
        };
        out.push(row(origin, line, &cell)?);
    }
    if out.is_empty() {
        return Err(FitError::Empty {
            path: origin.into(),
        });
    }
    Ok(out)
}

fn row<'a>(
    origin: &str,
    line: u64,
    cell: &dyn Fn(&str) -> Option<&'a str>,
) -> Result<MeasuredShot> {
    let err = |column: &str, message: String| FitError::Row {
        path: origin.into(),
        line,
        column: column.into(),
        message,
    };
    let number = |column: &str, scale: f64| -> Result<Option<f64>> {
        cell(column)
            .map(|v| {
                v.parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .map(|x| x * scale)
                    .ok_or_else(|| err(column, format!("`{v}` is not a finite number")))
            })
            .transpose()
    };
    // The first of a pair of columns (SI, then the other unit) that has a value.
    let either = |si: &'static str,
                  other: &'static str,
                  scale: f64|
     -> Result<Option<(f64, &'static str)>> {
        Ok(match number(si, 1.0)? {
            Some(v) => Some((v, si)),
            None => number(other, scale)?.map(|v| (v, other)),
        })
    };
    let gun = cell("gun").ok_or_else(|| err("gun", "empty: name a gun preset or file".into()))?;
    let pellet = cell("pellet")
        .ok_or_else(|| err("pellet", "empty: name a pellet preset or file".into()))?;
    let barrel_length = match either("barrel_length_m", "barrel_length_in", INCH)? {
        Some((l, c)) if l <= 0.0 => return Err(err(c, format!("{l} m must be > 0"))),
        other => other.map(|(l, _)| l),
    };
    let sets: Vec<String> = cell("set")
        .map(|s| {
            s.split(';')
                .map(str::trim)
                .filter(|a| !a.is_empty())
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default();
    if let Some(bad) = sets.iter().find(|a| !a.contains('=')) {
        return Err(err("set", format!("`{bad}` is not KEY=VALUE")));
    }
    let velocity = either("velocity_m_s", "velocity_fps", FPS)?;
    let se = either("se_m_s", "se_fps", FPS)?;
    let sd = either("sd_m_s", "sd_fps", FPS)?;
    let shots = cell("shots");
    let string_col = ["string_m_s", "string_fps"]
        .into_iter()
        .find(|c| cell(c).is_some());
    let (velocity, standard_error, string) = match (string_col, velocity) {
        (Some(c), Some((_, vc))) => {
            return Err(err(
                c,
                format!("the row gives both a string and `{vc}`; give one"),
            ))
        }
        (Some(c), None) => {
            if let Some((_, uc)) = se.or(sd) {
                return Err(err(
                    uc,
                    format!("the row gives a string (`{c}`), from which the spread is computed; leave `{uc}` empty"),
                ));
            }
            let scale = if c == "string_fps" { FPS } else { 1.0 };
            let mut vs = Vec::new();
            for v in cell(c).expect("found").split(';').map(str::trim) {
                if v.is_empty() {
                    continue;
                }
                match v.parse::<f64>() {
                    Ok(x) if x.is_finite() && x > 0.0 => vs.push(x * scale),
                    _ => return Err(err(c, format!("`{v}` is not a positive velocity"))),
                }
            }
            let stats = StringStats::of(&vs).ok_or_else(|| {
                err(
                    c,
                    "a string needs at least two shots to give a spread".into(),
                )
            })?;
            if stats.sd <= 0.0 {
                return Err(err(
                    c,
                    "every shot of the string is the same, so it gives no spread; \
                     give the chronograph's resolution as se_m_s with velocity_m_s instead"
                        .into(),
                ));
            }
            (stats.mean, stats.se, Some(stats))
        }
        (None, None) => {
            return Err(err(
                "velocity_m_s",
                "no velocity: give velocity_m_s (or velocity_fps), or string_m_s (or string_fps)"
                    .into(),
            ))
        }
        (None, Some((v, vc))) => {
            if v <= 0.0 {
                return Err(err(vc, format!("{v} m/s must be > 0")));
            }
            let se =
                match (se, sd) {
                    (Some(_), Some((_, sc))) => {
                        return Err(err(
                            sc,
                            "the row gives both a standard error and an SD; give one".into(),
                        ))
                    }
                    (Some((s, c)), None) => {
                        if s <= 0.0 {
                            return Err(err(c, format!("standard error {s} m/s must be > 0")));
                        }
                        s
                    }
                    (None, Some((s, c))) => {
                        if s <= 0.0 {
                            return Err(err(c, format!("standard deviation {s} m/s must be > 0")));
                        }
                        let n = shots.ok_or_else(|| {
                            err(
                                "shots",
                                format!("`{c}` needs the number of shots it was measured over"),
                            )
                        })?;
                        let n: usize =
                            n.parse().ok().filter(|&n: &usize| n >= 2).ok_or_else(|| {
                                err("shots", format!("`{n}` is not a whole number >= 2"))
                            })?;
                        s / (n as f64).sqrt()
                    }
                    (None, None) => return Err(err(
                        "se_m_s",
                        "no uncertainty: give se_m_s (or se_fps), or sd_m_s (or sd_fps) with shots"
                            .into(),
                    )),
                };
            (v, se, None)
        }
    };
    Ok(MeasuredShot {
        file: origin.into(),
        line,
        gun: gun.into(),
        pellet: pellet.into(),
        barrel_length,
        sets,
        label: cell("label").map(str::to_string),
        velocity,
        standard_error,
        string,
        base_dir: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn err(text: &str) -> String {
        parse("shots.csv", text).unwrap_err().to_string()
    }

    #[test]
    fn means_sds_strings_and_fps_are_read_in_si() {
        let rows = parse(
            "shots.csv",
            "# a comment\n\
             gun,pellet,barrel_length_in,set,label,velocity_fps,se_fps,sd_m_s,shots,string_m_s\n\
             rs2,jsb-0.670,14,,\"long, 14 in\",807,1,,,\n\
             rs2,jsb-0.670,,\"chamber.port_diameter_mm=3.0; model.restitution=0.2\",,800,,2.0,16,\n\
             rs2,jsb-0.547,,,,,,,,240;242;244\n",
        )
        .unwrap();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[0].line, 3);
        assert_relative_eq!(rows[0].barrel_length.unwrap(), 0.3556, epsilon = 1e-12);
        assert_relative_eq!(rows[0].velocity, 807.0 * 0.3048, epsilon = 1e-9);
        assert_relative_eq!(rows[0].standard_error, 0.3048, epsilon = 1e-12);
        assert_eq!(rows[0].label.as_deref(), Some("long, 14 in"));
        assert_eq!(
            rows[1].sets,
            ["chamber.port_diameter_mm=3.0", "model.restitution=0.2"]
        );
        // A row without its own velocity column value takes the SD form.
        assert!(err("gun,pellet,sd_m_s,shots\nrs2,jsb-0.670,2.0,16\n").contains("no velocity"));
        let s = rows[2].string.unwrap();
        assert_eq!(s.shots, 3);
        assert_relative_eq!(s.mean, 242.0, epsilon = 1e-12);
        assert_relative_eq!(s.sd, 2.0, epsilon = 1e-12);
        assert_relative_eq!(s.se, 2.0 / 3f64.sqrt(), epsilon = 1e-12);
        assert_relative_eq!(s.extreme_spread, 4.0, epsilon = 1e-12);
        assert_relative_eq!(rows[2].standard_error, s.se, epsilon = 1e-15);
    }

    #[test]
    fn the_readme_example_parses() {
        let readme = include_str!("../../../README.md");
        let block = readme
            .split("```csv\n")
            .nth(1)
            .and_then(|b| b.split("```").next())
            .expect("README has a csv block");
        let rows = parse("README.md", block).unwrap();
        assert_eq!(rows.len(), 3);
        assert_relative_eq!(rows[1].barrel_length.unwrap(), 0.2032, epsilon = 1e-12);
        assert_eq!(rows[1].sets.len(), 2);
        assert_eq!(rows[2].string.unwrap().shots, 4);
    }

    #[test]
    fn the_sd_form_divides_by_the_root_of_the_shots() {
        let rows = parse(
            "shots.csv",
            "gun,pellet,velocity_m_s,sd_m_s,shots\nrs2,jsb-0.670,246,2.0,16\n",
        )
        .unwrap();
        assert_relative_eq!(rows[0].standard_error, 0.5, epsilon = 1e-15);
    }

    #[test]
    fn bad_rows_name_file_line_and_column() {
        let cases = [
            (
                "pellet,velocity_m_s,se_m_s\njsb-0.670,246,0.2\n",
                "missing column `gun`",
            ),
            (
                "gun,pellet,speed\nrs2,jsb-0.670,246\n",
                "unknown column `speed`",
            ),
            (
                "gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-0.670,fast,0.2\n",
                "line 2, column `velocity_m_s`: `fast` is not a finite number",
            ),
            (
                "gun,pellet,velocity_m_s,sd_m_s,shots\nrs2,jsb-0.670,246,-1,10\n",
                "line 2, column `sd_m_s`: standard deviation -1 m/s must be > 0",
            ),
            (
                "gun,pellet,velocity_m_s,sd_m_s\nrs2,jsb-0.670,246,1\n",
                "column `shots`",
            ),
            (
                "gun,pellet,velocity_m_s,sd_m_s,shots\nrs2,jsb-0.670,246,1,1\n",
                "not a whole number >= 2",
            ),
            (
                "gun,pellet,velocity_m_s\nrs2,jsb-0.670,246\n",
                "column `se_m_s`: no uncertainty",
            ),
            (
                "gun,pellet,string_fps,se_fps\nrs2,jsb-0.670,800;805,1\n",
                "column `se_fps`",
            ),
            (
                "gun,pellet,string_fps\nrs2,jsb-0.670,800\n",
                "at least two shots",
            ),
            (
                "gun,pellet,velocity_m_s,velocity_fps,se_m_s\nrs2,jsb-0.670,246,,0.2\n",
                "give the same quantity",
            ),
            (
                "gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-0.670,246,0.2,9\n",
                "line 2",
            ),
            (
                "gun,pellet,velocity_m_s,se_m_s\n# nothing\n",
                "no measurements",
            ),
            (
                "gun,pellet,velocity_m_s,se_m_s,set\nrs2,jsb-0.670,246,0.2,model.restitution\n",
                "column `set`: `model.restitution` is not KEY=VALUE",
            ),
        ];
        for (text, expected) in cases {
            let e = err(text);
            assert!(e.starts_with("shots.csv"), "{e}");
            assert!(e.contains(expected), "expected `{expected}` in: {e}");
        }
    }
}
