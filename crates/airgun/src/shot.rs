//! What a shot produces: how it ended, the muzzle quantities, the timeline,
//! the peaks, the energy budget and the work counters.

use crate::trace::Sample;
use airgun_model::{EventKind, Ledger, LedgerRow};
use airgun_solve::Stats;
use serde::{Serialize, Serializer};

/// How the shot ended (serialised in snake_case, as [`Outcome::as_str`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The pellet left the muzzle.
    MuzzleExit,
    /// The pellet stopped inside the barrel.
    PelletStopped,
    /// The time limit was reached with the pellet still seated.
    PelletNeverStarted,
    /// The time limit was reached with the pellet still in the barrel.
    TimeLimit,
}

impl Outcome {
    /// The snake_case name used in JSON and CSV output.
    pub fn as_str(&self) -> &'static str {
        match self {
            Outcome::MuzzleExit => "muzzle_exit",
            Outcome::PelletStopped => "pellet_stopped",
            Outcome::PelletNeverStarted => "pellet_never_started",
            Outcome::TimeLimit => "time_limit",
        }
    }
}

/// A peak value and when it happened.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Peak {
    /// Value (Pa, K or dimensionless).
    pub value: f64,
    /// Time, s.
    pub time: f64,
}

impl Peak {
    pub(crate) fn update(&mut self, v: f64, t: f64) {
        if v > self.value {
            *self = Peak { value: v, time: t };
        }
    }
}

/// Peak values over the shot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Peaks {
    /// Chamber pressure, Pa.
    pub chamber_pressure: Peak,
    /// Chamber temperature, K.
    pub chamber_temperature: Peak,
    /// Breech pressure, Pa.
    pub breech_pressure: Peak,
    /// Breech temperature, K.
    pub breech_temperature: Peak,
    /// Largest port Mach number (absolute value).
    pub port_mach: Peak,
}

/// One event on the timeline.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EventRecord {
    /// What happened (serialised as [`EventKind::as_str`]: `pellet_start`,
    /// `piston_impact`, ...).
    #[serde(serialize_with = "event_name")]
    pub kind: EventKind,
    /// Time, s.
    pub time: f64,
}

/// One row of the energy budget, J.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyRow {
    /// Which row.
    #[serde(skip)]
    pub key: LedgerRow,
    /// Component (spring, piston, chamber, breech, muzzle, pellet).
    pub group: &'static str,
    /// Row name.
    pub row: &'static str,
    /// At t = 0, J.
    pub start: f64,
    /// At the end of the shot, J.
    pub end: f64,
}

/// The energy budget in the form of Table 6.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Budget {
    /// Rows in the order of Table 6 (of [`LedgerRow::ALL`]).
    pub rows: Vec<EnergyRow>,
    /// Sum of all rows at the start, J.
    pub start_total: f64,
    /// Sum of all rows at the end, J.
    pub end_total: f64,
    /// Closure: end total minus start total, J.
    pub closure: f64,
}

impl Budget {
    pub(crate) fn new(a: &Ledger, b: &Ledger) -> Self {
        let rows = LedgerRow::ALL
            .into_iter()
            .map(|key| EnergyRow {
                key,
                group: key.group().name(),
                row: key.name(),
                start: a[key],
                end: b[key],
            })
            .collect();
        Self {
            rows,
            start_total: a.total(),
            end_total: b.total(),
            closure: b.total() - a.total(),
        }
    }

    /// One row.
    pub fn row(&self, key: LedgerRow) -> &EnergyRow {
        &self.rows[key as usize]
    }

    /// Value of one row at the end, J.
    pub fn end(&self, key: LedgerRow) -> f64 {
        self.row(key).end
    }

    /// Fraction of its start value one row has given up by the end,
    /// `1 - end / start`.
    pub fn fraction_lost(&self, key: LedgerRow) -> f64 {
        let r = self.row(key);
        1.0 - r.end / r.start
    }
}

/// Work counters (serialisable copy of the solver's).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct ShotStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jacobian_evals: u64,
    /// Factorisations.
    pub factorisations: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Newton failures.
    pub newton_failures: u64,
    /// Refused step ends moved back into the domain instead of being
    /// retried smaller (a nearly empty gas volume left with a trace).
    pub projections: u64,
    /// Steps taken by the stiff method of a switching integrator
    /// (`tsit45-ndf`); 0 for the others.
    pub stiff_steps: u64,
    /// Changes of method of a switching integrator, in either direction.
    pub switches: u64,
    /// Wall time of the integration, s.
    pub wall_time_s: f64,
}

impl From<&Stats> for ShotStats {
    fn from(s: &Stats) -> Self {
        Self {
            steps: s.steps,
            rejected_steps: s.rejected_steps,
            rhs_evals: s.rhs_evals,
            jacobian_evals: s.jacobian_evals,
            factorisations: s.factorisations,
            newton_iterations: s.newton_iterations,
            newton_failures: s.newton_failures,
            projections: s.projections,
            stiff_steps: s.stiff_steps,
            switches: s.switches,
            wall_time_s: s.wall_time_s,
        }
    }
}

/// Everything a shot produces.
#[derive(Clone, Debug, Serialize)]
pub struct Shot {
    /// How it ended.
    pub outcome: Outcome,
    /// Pellet velocity at the end (the muzzle velocity on a muzzle exit), m/s.
    pub muzzle_velocity: f64,
    /// Pellet kinetic energy (linear) at the end, J.
    pub muzzle_energy: f64,
    /// Time of the end of the shot, s.
    pub exit_time: f64,
    /// Pellet travel at the end, m.
    pub pellet_travel: f64,
    /// Piston travel from the cocked position at the end, m.
    pub piston_travel: f64,
    /// Events in order.
    pub events: Vec<EventRecord>,
    /// Peaks.
    pub peaks: Peaks,
    /// Energy budget.
    pub energy: Budget,
    /// Work counters.
    pub stats: ShotStats,
    /// The port law's regularisation width the shot used, dimensionless
    /// (pinned by the model, or [`crate::flow_regularisation_for`] the
    /// tolerance).
    pub flow_regularisation: f64,
    /// Samples of the firing cycle (empty unless requested).
    #[serde(skip)]
    pub trace: Vec<Sample>,
    /// Final state vector (layout of [`airgun_model::Layout`]).
    #[serde(skip)]
    pub final_state: Vec<f64>,
}

fn event_name<S: Serializer>(kind: &EventKind, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(kind.as_str())
}
