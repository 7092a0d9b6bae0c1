//! The sweep table as CSV: one column per axis, then [`COLUMNS`]; a shard's
//! table starts with the columns `point` (the grid index) and `points` (the
//! grid's size), which [`super::merge`] removes.

use super::{Axis, Point};

/// Column names of [`csv`] after the axis keys.
pub const COLUMNS: [&str; 11] = [
    "outcome",
    "muzzle_velocity_m_s",
    "muzzle_energy_j",
    "exit_time_s",
    "peak_chamber_pressure_pa",
    "peak_breech_pressure_pa",
    "peak_chamber_temperature_k",
    "closure_j",
    "steps",
    "ok",
    "error",
];

/// The leading columns of a shard's table.
pub(crate) const INDEX_COLUMNS: [&str; 2] = ["point", "points"];

pub(crate) fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The header line (with its newline): the axis keys, then [`COLUMNS`];
/// `indexed` puts `point,points` first (a shard's table).
pub fn header(axes: &[Axis], indexed: bool) -> String {
    let mut out: Vec<String> = Vec::new();
    if indexed {
        out.extend(INDEX_COLUMNS.iter().map(|c| c.to_string()));
    }
    out.extend(axes.iter().map(|a| quote(&a.key)));
    out.extend(COLUMNS.iter().map(|c| c.to_string()));
    out.join(",") + "\n"
}

/// The rows of `points`, one line each; with `indexed = Some(total)` each row
/// starts with its grid index and the grid size `total`.
pub fn csv_rows(points: &[Point], indexed: Option<usize>) -> String {
    let mut text = String::new();
    for p in points {
        let mut row: Vec<String> = Vec::new();
        if let Some(total) = indexed {
            row.extend([p.index.to_string(), total.to_string()]);
        }
        row.extend(p.values.iter().map(|v| quote(v)));
        match &p.result {
            Ok(r) => {
                row.extend([
                    r.outcome.as_str().to_string(),
                    format!("{:.9e}", r.muzzle_velocity),
                    format!("{:.9e}", r.muzzle_energy),
                    format!("{:.9e}", r.exit_time),
                    format!("{:.9e}", r.peak_chamber_pressure),
                    format!("{:.9e}", r.peak_breech_pressure),
                    format!("{:.9e}", r.peak_chamber_temperature),
                    format!("{:.9e}", r.closure),
                    r.steps.to_string(),
                    "true".into(),
                    String::new(),
                ]);
            }
            Err(e) => {
                row.extend(std::iter::repeat_n(String::new(), COLUMNS.len() - 2));
                row.extend(["false".into(), quote(e)]);
            }
        }
        text += &(row.join(",") + "\n");
    }
    text
}

/// The sweep as CSV: [`header`] and [`csv_rows`], unindexed.
pub fn csv(axes: &[Axis], points: &[Point]) -> String {
    header(axes, false) + &csv_rows(points, None)
}

/// Split CSV text into records (lines, except for newlines inside quotes),
/// each without its line end.
pub(crate) fn records(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in text.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '\n' if !quoted => {
                out.push(text[start..i].trim_end_matches('\r'));
                start = i + 1;
            }
            _ => {}
        }
    }
    if start < text.len() {
        out.push(text[start..].trim_end_matches('\r'));
    }
    out
}
