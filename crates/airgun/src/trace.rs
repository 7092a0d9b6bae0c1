//! Samples of the firing cycle and their tables: CSV and JSON for
//! `airgun shot --trace`.

use airgun_model::{Mode, Model};
use serde::Serialize;

/// One sample of the firing cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Sample {
    /// Hybrid mode at the sample.
    #[serde(skip)]
    pub mode: Mode,
    /// Full state vector (layout of [`airgun_model::Layout`]).
    #[serde(skip)]
    pub y: Vec<f64>,
    /// Time, s.
    pub t: f64,
    /// Piston travel from the cocked position, m.
    pub piston_travel: f64,
    /// Piston velocity, m/s.
    pub piston_velocity: f64,
    /// Pellet travel, m.
    pub pellet_travel: f64,
    /// Pellet velocity, m/s.
    pub pellet_velocity: f64,
    /// Chamber pressure, Pa.
    pub chamber_pressure: f64,
    /// Chamber temperature, K.
    pub chamber_temperature: f64,
    /// Breech pressure, Pa.
    pub breech_pressure: f64,
    /// Breech temperature, K.
    pub breech_temperature: f64,
    /// Signed port Mach number (negative: flow back into the chamber).
    pub port_mach: f64,
}

impl Sample {
    pub(crate) fn of(
        model: &Model,
        t: f64,
        y: &[f64],
        mode: &Mode,
        b: &airgun_model::Border<f64>,
    ) -> Self {
        let l = model.layout();
        Sample {
            mode: *mode,
            y: y.to_vec(),
            t,
            piston_travel: model.piston_travel(y[l.x(l.n)]),
            piston_velocity: y[l.v(l.n)],
            pellet_travel: y[l.x_b()],
            pellet_velocity: y[l.v_b()],
            chamber_pressure: b.p_c,
            chamber_temperature: b.t_c,
            breech_pressure: b.p_b,
            breech_temperature: b.t_b,
            port_mach: b.flow.mach,
        }
    }

    /// Column names of [`Sample::values`], with units.
    pub const HEADER: [&'static str; 10] = [
        "t_s",
        "piston_travel_m",
        "piston_velocity_m_s",
        "pellet_travel_m",
        "pellet_velocity_m_s",
        "chamber_pressure_pa",
        "chamber_temperature_k",
        "breech_pressure_pa",
        "breech_temperature_k",
        "port_mach",
    ];
    /// The values in the order of [`Sample::HEADER`].
    pub fn values(&self) -> [f64; 10] {
        [
            self.t,
            self.piston_travel,
            self.piston_velocity,
            self.pellet_travel,
            self.pellet_velocity,
            self.chamber_pressure,
            self.chamber_temperature,
            self.breech_pressure,
            self.breech_temperature,
            self.port_mach,
        ]
    }
}

/// A trace as a table: column names and one row of values per sample. The
/// columns are those of [`Sample::HEADER`], then one per energy-ledger row
/// (`energy_<group>_<row>_j`), then, if `with_state`, one per state component
/// (names from [`airgun_model::Model::state_names`]).
pub fn trace_table(
    model: &Model,
    trace: &[Sample],
    with_state: bool,
) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header: Vec<String> = Sample::HEADER.iter().map(|h| h.to_string()).collect();
    header.extend(
        airgun_model::LedgerRow::ALL
            .iter()
            .map(|r| format!("energy_{}_{}_j", r.group().name(), r.name())),
    );
    if with_state {
        header.extend(model.state_names());
    }
    let data = trace
        .iter()
        .map(|s| {
            let mut row = s.values().to_vec();
            row.extend(model.energies(&s.mode, &s.y).rows().map(|(_, v)| v));
            if with_state {
                row.extend_from_slice(&s.y);
            }
            row
        })
        .collect();
    (header, data)
}

/// A trace as CSV with the columns of [`trace_table`].
pub fn trace_csv(model: &Model, trace: &[Sample], with_state: bool) -> String {
    let (header, data) = trace_table(model, trace, with_state);
    table_csv(&header, &data)
}

/// A table (of [`trace_table`], possibly with columns added) as CSV, every
/// value with ten significant digits.
pub fn table_csv(header: &[String], data: &[Vec<f64>]) -> String {
    let mut out = header.join(",") + "\n";
    for row in data {
        let r: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        out += &(r.join(",") + "\n");
    }
    out
}

/// A trace as JSON: an array of objects keyed by the columns of
/// [`trace_table`].
pub fn trace_json(model: &Model, trace: &[Sample], with_state: bool) -> String {
    let (header, data) = trace_table(model, trace, with_state);
    table_json(&header, &data)
}

/// A table (of [`trace_table`], possibly with columns added) as a JSON
/// array of objects keyed by the column names.
pub fn table_json(header: &[String], data: &[Vec<f64>]) -> String {
    let rows: Vec<serde_json::Map<String, serde_json::Value>> = data
        .iter()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.iter().map(|&v| serde_json::json!(v)))
                .collect()
        })
        .collect();
    serde_json::to_string_pretty(&rows).expect("numbers serialise") + "\n"
}
