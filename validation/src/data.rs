//! The paper's tables, read from the files in `validation/data/`.

use serde::Deserialize;

/// One cell of Table 2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measurement {
    /// Barrel length, m.
    pub barrel_length: f64,
    /// Pellet mass, g (identifies the pellet).
    pub pellet_mass_g: f64,
    /// Mean measured muzzle velocity, m/s.
    pub velocity: f64,
    /// Standard error of the mean, m/s.
    pub standard_error: f64,
}

/// A row of Table 6.
#[derive(Clone, Debug, PartialEq)]
pub struct BudgetRow {
    /// Ledger group.
    pub group: String,
    /// Ledger row.
    pub row: String,
    /// Start, J.
    pub start: f64,
    /// Finish, J.
    pub finish: f64,
}

impl BudgetRow {
    /// The model's ledger row of this paper row.
    pub fn key(&self) -> airgun::model::LedgerRow {
        airgun::model::LedgerRow::from_names(&self.group, &self.row)
            .unwrap_or_else(|| panic!("table6.csv: unknown row {} {}", self.group, self.row))
    }
}

/// Results the paper states in its text.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StatedResults {
    /// Net energy change of Table 6, J.
    pub net_energy_change_j: f64,
    /// Peak chamber pressure, Pa.
    pub peak_chamber_pressure_pa: f64,
    /// Peak chamber temperature, K.
    pub peak_chamber_temperature_k: f64,
    /// Peak breech pressure, Pa.
    pub peak_breech_pressure_pa: f64,
    /// Peak breech temperature, K.
    pub peak_breech_temperature_k: f64,
    /// Firing cycle, lower end, s.
    pub firing_cycle_min_s: f64,
    /// Firing cycle, upper end, s.
    pub firing_cycle_max_s: f64,
    /// Port Mach number stays below this.
    pub port_mach_max_below: f64,
    /// Pellet travel at bounce below this fraction of the barrel.
    pub bounce_travel_fraction_below: f64,
    /// Pellet velocity at bounce, fraction of muzzle velocity.
    pub bounce_velocity_fraction: f64,
    /// FE minus mass-corrected muzzle energy, J.
    pub fe_minus_mass_corrected_energy_j: f64,
    /// FE minus mass-corrected muzzle velocity, m/s.
    pub fe_minus_mass_corrected_velocity_m_s: f64,
    /// Fraction of its energy the FE spring loses.
    pub fe_spring_energy_lost_fraction: f64,
    /// Fraction of its energy the mass-corrected spring loses.
    pub mass_corrected_spring_energy_lost_fraction: f64,
}

const TABLE2: &str = include_str!("../data/table2.csv");
const TABLE4: &str = include_str!("../data/table4.csv");
const TABLE6: &str = include_str!("../data/table6.csv");
const STATED: &str = include_str!("../data/model_results.toml");

/// Data rows of a CSV file with `#` comments and one header line.
fn rows(text: &str) -> impl Iterator<Item = Vec<&str>> {
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').map(str::trim).collect())
}

fn num(s: &str, file: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("{file}: `{s}` is not a number"))
}

/// Table 2, as measured rows in the format of `airgun fit --data`.
pub fn table2_rows() -> Vec<airgun_fit::MeasuredShot> {
    airgun_fit::data::parse("validation/data/table2.csv", TABLE2).expect("table2.csv parses")
}

/// Table 2.
pub fn table2() -> Vec<Measurement> {
    table2_rows()
        .iter()
        .map(|r| Measurement {
            barrel_length: r.barrel_length.expect("table2.csv gives every barrel"),
            pellet_mass_g: crate::PELLETS
                .iter()
                .find(|p| p.0 == r.pellet)
                .expect("table2.csv names the four JSB presets")
                .1,
            velocity: r.velocity,
            standard_error: r.standard_error,
        })
        .collect()
}

/// Table 4: (pellet mass in g, skirt friction coefficient).
pub fn table4() -> Vec<(f64, f64)> {
    rows(TABLE4)
        .map(|r| (num(r[0], "table4.csv"), num(r[1], "table4.csv")))
        .collect()
}

/// Table 6.
pub fn table6() -> Vec<BudgetRow> {
    rows(TABLE6)
        .map(|r| BudgetRow {
            group: r[0].into(),
            row: r[1].into(),
            start: num(r[2], "table6.csv"),
            finish: num(r[3], "table6.csv"),
        })
        .collect()
}

/// The stated model results.
pub fn stated() -> StatedResults {
    toml::from_str(STATED).expect("model_results.toml parses")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_have_the_papers_shape() {
        let t2 = table2();
        assert_eq!(t2.len(), 24);
        assert!(t2
            .iter()
            .all(|m| m.standard_error > 0.0 && m.velocity > 100.0));
        assert_eq!(table4().len(), 4);
        let t6 = table6();
        assert_eq!(t6.len(), 17);
        let start: f64 = t6.iter().map(|r| r.start).sum();
        let finish: f64 = t6.iter().map(|r| r.finish).sum();
        // Table 6 closes to rounding of its two-decimal entries.
        assert!((finish - start).abs() < 0.02, "{start} {finish}");
        assert!(stated().peak_chamber_pressure_pa > 2e7);
    }
}
