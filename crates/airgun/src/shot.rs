//! Firing a shot: the model as a hybrid system, the integrator choice, and the
//! result with timeline, peaks and the energy budget.

use crate::error::Result;
use airgun_model::{root, Ledger, Mode, Model, PelletMode};
use airgun_solve::{
    adaptive, euler, ndf, partitioned, AdaptiveSettings, EulerSettings, Formula, HybridSystem,
    Jump, LinearSolverKind, Method, NdfSettings, NonStiffBlock, Partition, PartitionedSettings,
    Stats, StopReason,
};
use serde::Serialize;

/// The model seen by the generic integrators.
pub struct Hybrid<'a>(pub &'a Model);

impl HybridSystem for Hybrid<'_> {
    type Mode = Mode;
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn num_roots(&self) -> usize {
        root::COUNT
    }
    fn rhs(&self, mode: &Mode, t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs(mode, t, y, dy)
    }
    fn rhs_implicit_part(&self, mode: &Mode, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs_non_mechanical(mode, y, dy)
    }
    fn roots(&self, mode: &Mode, _t: f64, y: &[f64], g: &mut [f64]) {
        self.0.roots(mode, y, g)
    }
    fn on_root(
        &self,
        mode: &Mode,
        which: usize,
        t: f64,
        y: &mut [f64],
    ) -> std::result::Result<Jump<Mode>, String> {
        let tr = self
            .0
            .apply_root(mode, which, t, y)
            .map_err(|e| e.to_string())?;
        Ok(Jump {
            mode: tr.mode,
            label: tr.kind.as_str(),
            terminal: tr.terminal,
        })
    }
    fn describe(&self, mode: &Mode, _t: f64, y: &[f64]) -> String {
        self.0.describe(mode, y)
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.0.jacobian_pattern()
    }
    fn jacobian(&self, mode: &Mode, t: f64, y: &[f64], vals: &mut [f64]) {
        self.0.jacobian(mode, t, y, vals)
    }
    fn scales(&self) -> Vec<f64> {
        self.0.scales()
    }
    /// Spring nodes and pellet explicit (velocity Verlet), gas and ledger
    /// implicit; the interior spring nodes are left out of the error norm;
    /// stability limit `2 / omega_max` of the chain.
    fn partition(&self) -> Option<Partition> {
        Some(Partition {
            pairs: self.0.mechanical_pairs(),
            unmonitored: self.0.spring_interior(),
            max_step: 2.0 / self.0.spring_omega_max(),
        })
    }
    /// The spring's interior nodes (the piston node stays in the Newton
    /// matrix: the gas acts on it), bounded by the chain's `omega_max`.
    fn non_stiff_block(&self) -> Option<NonStiffBlock> {
        let components = self.0.spring_interior();
        (!components.is_empty()).then(|| NonStiffBlock {
            components,
            omega_max: self.0.spring_omega_max(),
        })
    }
    fn check(&self, mode: &Mode, t: f64, y: &[f64]) -> std::result::Result<(), String> {
        self.0.check_state(mode, t, y).map_err(|e| match e {
            airgun_model::ModelError::InvalidState { what, .. } => what,
            other => other.to_string(),
        })
    }
}

/// Integrator and its settings.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    /// The paper's explicit Euler with a fixed step `dt` (s).
    Euler {
        /// Step, s.
        dt: f64,
    },
    /// An adaptive diffsol method with its tolerances and linear solver.
    Adaptive {
        /// Method.
        method: Method,
        /// Linear solver of the implicit methods.
        linear_solver: LinearSolverKind,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
    },
    /// The native NDF/BDF of [`airgun_solve::ndf`] (orders 1-5, banded-plus-border
    /// Newton solves on plain slices).
    Ndf {
        /// NDF (`ode15s`) or plain BDF coefficients.
        formula: Formula,
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
        /// Leave the spring interior out of the Newton matrix while the steps
        /// are short against its period ([`NdfSettings::non_stiff_rate`]);
        /// `false` keeps the full matrix (for comparisons). Default true.
        partial_newton: bool,
    },
    /// The partitioned scheme of [`airgun_solve::partitioned`]: velocity
    /// Verlet for the spring, piston and pellet, L-stable SDIRK2 for the gas
    /// and the ledger, error control blind to the spring's interior.
    Partitioned {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance in units of [`airgun_model::Model::scales`].
        atol: f64,
        /// Keep the spring interior in the error norm (for studies).
        monitor_spring: bool,
        /// Step cap as a fraction of the Verlet stability limit
        /// `2 / omega_max`, in (0, 1] (default
        /// [`PartitionedSettings::default`]'s 0.5).
        stability_safety: f64,
    },
}

impl Integrator {
    /// BDF with the bordered linear solver at `rtol = atol = tol`.
    pub fn bdf(tol: f64) -> Self {
        Integrator::Adaptive {
            method: Method::Bdf,
            linear_solver: LinearSolverKind::Bordered,
            rtol: tol,
            atol: tol,
        }
    }

    /// The native NDF at `rtol = atol = tol`.
    pub fn ndf(tol: f64) -> Self {
        Integrator::Ndf {
            formula: Formula::Ndf,
            rtol: tol,
            atol: tol,
            partial_newton: true,
        }
    }

    /// The partitioned scheme at `rtol = atol = tol` with its default error
    /// norm and step cap.
    pub fn partitioned(tol: f64) -> Self {
        Integrator::Partitioned {
            rtol: tol,
            atol: tol,
            monitor_spring: false,
            stability_safety: PartitionedSettings::default().stability_safety,
        }
    }

    /// A short human-readable description.
    pub fn describe(&self) -> String {
        match self {
            Integrator::Euler { dt } => format!("explicit Euler, dt = {dt:e} s"),
            Integrator::Ndf {
                formula,
                rtol,
                atol,
                partial_newton,
            } => format!(
                "native {}, rtol = {rtol:e}, atol = {atol:e}{}",
                match formula {
                    Formula::Ndf => "NDF",
                    Formula::Bdf => "BDF",
                },
                if *partial_newton {
                    ""
                } else {
                    ", full Newton matrix"
                }
            ),
            Integrator::Partitioned {
                rtol,
                atol,
                monitor_spring,
                stability_safety,
            } => format!(
                "partitioned Verlet/SDIRK2, rtol = {rtol:e}, atol = {atol:e}, step cap {stability_safety} x 2/omega_max{}",
                if *monitor_spring {
                    ", spring interior monitored"
                } else {
                    ""
                }
            ),
            Integrator::Adaptive {
                method,
                linear_solver,
                rtol,
                atol,
            } => {
                let ls = if method.is_implicit() {
                    format!(", {linear_solver:?} linear solver").to_lowercase()
                } else {
                    String::new()
                };
                format!("{method:?}, rtol = {rtol:e}, atol = {atol:e}{ls}")
            }
        }
    }
}

/// Default Euler step, s: the benchmark muzzle velocity is converged to
/// better than 0.1% with it (see the README for the measurement).
pub const DEFAULT_EULER_DT: f64 = 2e-8;

/// Default relative tolerance: with [`DEFAULT_ATOL`] the benchmark muzzle
/// velocity is within 1e-6 of its converged value (native NDF: 4.7e-7
/// relative; diffsol's BDF: 3.7e-7).
pub const DEFAULT_RTOL: f64 = 1e-7;
/// Default absolute tolerance, in units of [`airgun_model::Model::scales`].
pub const DEFAULT_ATOL: f64 = 1e-7;

impl Default for Integrator {
    /// The native NDF ([`Integrator::ndf`]) at [`DEFAULT_RTOL`] and
    /// [`DEFAULT_ATOL`]: the fastest integrator at 1e-6 accuracy on the
    /// 40-element benchmark (`paper/NUMERICS.md`).
    fn default() -> Self {
        Integrator::Ndf {
            formula: Formula::Ndf,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            partial_newton: true,
        }
    }
}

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
    fn update(&mut self, v: f64, t: f64) {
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
    /// Event label (`pellet_start`, `piston_impact`, ...).
    pub kind: String,
    /// Time, s.
    pub time: f64,
}

/// One row of the energy budget, J.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnergyRow {
    /// Component (spring, piston, chamber, breech, muzzle, pellet).
    pub group: String,
    /// Row name.
    pub row: String,
    /// At t = 0, J.
    pub start: f64,
    /// At the end of the shot, J.
    pub end: f64,
}

/// The energy budget in the form of Table 6.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Budget {
    /// Rows in the order of Table 6.
    pub rows: Vec<EnergyRow>,
    /// Sum of all rows at the start, J.
    pub start_total: f64,
    /// Sum of all rows at the end, J.
    pub end_total: f64,
    /// Closure: end total minus start total, J.
    pub closure: f64,
}

impl Budget {
    fn new(a: &Ledger, b: &Ledger) -> Self {
        let rows = a
            .rows()
            .iter()
            .zip(b.rows())
            .map(|(s, e)| EnergyRow {
                group: s.0.into(),
                row: s.1.into(),
                start: s.2,
                end: e.2,
            })
            .collect();
        Self {
            rows,
            start_total: a.total(),
            end_total: b.total(),
            closure: b.total() - a.total(),
        }
    }

    /// Value of one row at the end, J.
    pub fn end(&self, group: &str, row: &str) -> f64 {
        self.rows
            .iter()
            .find(|r| r.group == group && r.row == row)
            .map_or(f64::NAN, |r| r.end)
    }

    /// Fraction of its start value one row has given up by the end,
    /// `1 - end / start` (NaN for an unknown row).
    pub fn fraction_lost(&self, group: &str, row: &str) -> f64 {
        self.rows
            .iter()
            .find(|r| r.group == group && r.row == row)
            .map_or(f64::NAN, |r| 1.0 - r.end / r.start)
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
    /// Samples of the firing cycle (empty unless requested).
    #[serde(skip)]
    pub trace: Vec<Sample>,
    /// Final state vector (layout of [`airgun_model::Layout`]).
    #[serde(skip)]
    pub final_state: Vec<f64>,
}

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
    fn of(model: &Model, t: f64, y: &[f64], mode: &Mode, b: &airgun_model::Border<f64>) -> Self {
        let l = model.layout;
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

/// Shot settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ShotSettings {
    /// Integrator.
    pub integrator: Integrator,
    /// Time limit, s. Default 0.05 (the firing cycle lasts about 10 ms).
    pub t_end: f64,
    /// Record a [`Sample`] at most this often, s (and at every mode change);
    /// `None` records nothing. Default `None`.
    pub sample_interval: Option<f64>,
}

impl Default for ShotSettings {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            t_end: 0.05,
            sample_interval: None,
        }
    }
}

/// Fire one shot.
pub fn fire(model: &Model, settings: &ShotSettings) -> Result<Shot> {
    let y0 = model.initial_state();
    let mode0 = model.initial_mode(&y0);
    let start_ledger = model.energies(&mode0, &y0);
    let mut peaks = Peaks::default();
    let mut trace = Vec::new();
    let mut next_sample = 0.0;
    let mut last_mode = mode0;
    // Largest pressure ratio across the port so far.
    let mut port_ratio = 0.0;
    let observe = |t: f64, y: &[f64], m: &Mode| {
        if let Some(dt) = settings.sample_interval {
            if t >= next_sample || *m != last_mode {
                next_sample = t + dt;
                last_mode = *m;
                trace.push(Sample::of(model, t, y, m, &model.border_at(m, y)));
            }
        }
        let [p_c, t_c, p_b, t_b] = model.gas_state_at(m, y);
        peaks.chamber_pressure.update(p_c, t);
        peaks.chamber_temperature.update(t_c, t);
        peaks.breech_pressure.update(p_b, t);
        peaks.breech_temperature.update(t_b, t);
        // The port Mach number rises with the pressure ratio alone: it can
        // only peak where the ratio does.
        let ratio = p_c.max(p_b) / p_c.min(p_b);
        if ratio > port_ratio {
            port_ratio = ratio;
            peaks.port_mach.update(model.port_mach(p_c, p_b), t);
        }
    };
    let sys = Hybrid(model);
    let sol = match settings.integrator {
        Integrator::Euler { dt } => {
            let s = EulerSettings {
                dt,
                t_end: settings.t_end,
                ..EulerSettings::default()
            };
            euler(&sys, 0.0, &y0, mode0, &s, observe)?
        }
        Integrator::Adaptive {
            method,
            linear_solver,
            rtol,
            atol,
        } => {
            let s = AdaptiveSettings {
                method,
                linear_solver,
                rtol,
                atol,
                t_end: settings.t_end,
                ..AdaptiveSettings::default()
            };
            adaptive(&sys, 0.0, &y0, mode0, &s, observe)?
        }
        Integrator::Ndf {
            formula,
            rtol,
            atol,
            partial_newton,
        } => {
            let d = NdfSettings::default();
            let s = NdfSettings {
                formula,
                rtol,
                atol,
                t_end: settings.t_end,
                non_stiff_rate: if partial_newton {
                    d.non_stiff_rate
                } else {
                    0.0
                },
                ..d
            };
            ndf(&sys, 0.0, &y0, mode0, &s, observe)?
        }
        Integrator::Partitioned {
            rtol,
            atol,
            monitor_spring,
            stability_safety,
        } => {
            let s = PartitionedSettings {
                rtol,
                atol,
                t_end: settings.t_end,
                monitor_all: monitor_spring,
                stability_safety,
                ..PartitionedSettings::default()
            };
            partitioned(&sys, 0.0, &y0, mode0, &s, observe)?
        }
    };
    let outcome = match sol.stop {
        StopReason::Terminal("muzzle_exit") => Outcome::MuzzleExit,
        StopReason::Terminal(_) => Outcome::PelletStopped,
        StopReason::TimeLimit if sol.mode.pellet == PelletMode::Seated => {
            Outcome::PelletNeverStarted
        }
        StopReason::TimeLimit => Outcome::TimeLimit,
    };
    if settings.sample_interval.is_some() && trace.last().is_none_or(|s| s.t < sol.t) {
        let b = model.border_at(&sol.mode, &sol.y);
        trace.push(Sample::of(model, sol.t, &sol.y, &sol.mode, &b));
    }
    let l = model.layout;
    let end_ledger = model.energies(&sol.mode, &sol.y);
    let v = sol.y[l.v_b()];
    Ok(Shot {
        outcome,
        muzzle_velocity: v,
        muzzle_energy: 0.5 * model.pellet.mass * v * v,
        exit_time: sol.t,
        pellet_travel: sol.y[l.x_b()],
        piston_travel: model.piston_travel(sol.y[l.x(l.n)]),
        events: sol
            .events
            .iter()
            .map(|e| EventRecord {
                kind: e.label.into(),
                time: e.t,
            })
            .collect(),
        peaks,
        energy: Budget::new(&start_ledger, &end_ledger),
        stats: ShotStats::from(&sol.stats),
        trace,
        final_state: sol.y,
    })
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
    let rows = airgun_model::Ledger::default().rows();
    header.extend(rows.iter().map(|(g, r, _)| format!("energy_{g}_{r}_j")));
    if with_state {
        header.extend(model.state_names());
    }
    let data = trace
        .iter()
        .map(|s| {
            let mut row = s.values().to_vec();
            row.extend(model.energies(&s.mode, &s.y).rows().iter().map(|r| r.2));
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
    let mut out = header.join(",") + "\n";
    for row in data {
        let r: Vec<String> = row.iter().map(|v| format!("{v:.9e}")).collect();
        out += &(r.join(",") + "\n");
    }
    out
}
