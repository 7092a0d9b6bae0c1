//! The airgun model against the paper: the calibration protocol of Table 4
//! with predictions of Table 2, the energy budget of Table 6, the stated peaks
//! and timeline, spring models and the modelling options where the paper is
//! ambiguous. `airgun validate` (or `just validate`) writes `REPORT.md` and
//! its figures from this code.

#![warn(missing_docs)]

pub mod calibrate;
pub mod campaign;
mod campaign_report;
pub mod data;
mod error;
pub mod joint;
mod joint_report;
pub mod plot;
pub mod reconcile;
mod reconcile_report;
mod report;

pub use campaign_report::markdown as campaign_markdown;
pub use error::{Result, ValidationError};
pub use plot::write_figures;
pub use report::markdown;

use airgun::model::LedgerRow;
use airgun::{fire, Budget, Integrator, Outcome, Peaks, Setup, ShotSettings};
use calibrate::{calibrate, muzzle_velocity};
use data::Measurement;

/// The calibration barrel of the paper, m.
pub const CALIBRATION_BARREL: f64 = 0.3556;

/// Pellet presets in the order of the tables.
pub const PELLETS: [(&str, f64); 4] = [
    ("jsb-0.510", 0.510),
    ("jsb-0.547", 0.547),
    ("jsb-0.670", 0.670),
    ("jsb-0.870", 0.870),
];

/// A modelling variant: a name and `--set` assignments on the RS2 preset.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    /// Short name.
    pub name: &'static str,
    /// What it changes.
    pub description: &'static str,
    /// Assignments applied to the gun file.
    pub sets: &'static [&'static str],
}

/// The reference model and the options of comparison 5 (the last is the
/// reading comparison 7 finds closest to the paper's code).
pub const VARIANTS: [Variant; 6] = [
    Variant {
        name: "reference",
        description: "MODEL-NOTES reference choices",
        sets: &[],
    },
    Variant {
        name: "channel-discharge",
        description: "transfer channel at the port-discharge state (approximation 2)",
        sets: &["model.channel=\"discharge\""],
    },
    Variant {
        name: "skirt-gauge",
        description: "skirt friction on gauge instead of absolute breech pressure",
        sets: &["model.skirt_pressure=\"gauge\""],
    },
    Variant {
        name: "breech-ke",
        description: "kinetic energy of the gas behind the pellet (EQ 36-39)",
        sets: &["model.breech_kinetic_energy=true"],
    },
    Variant {
        name: "restitution-0.5",
        description: "piston restitution coefficient 0.5 instead of 0",
        sets: &["model.restitution=0.5"],
    },
    Variant {
        name: PAPER_READING,
        description:
            "channel volume neglected and precompression without the spacer (comparison 7)",
        sets: &[
            "model.channel=\"neglected\"",
            "spring.precompression_mm=45.215",
        ],
    },
];

/// Name of the variant that comparison 7 finds closest to the paper's code.
pub const PAPER_READING: &str = "paper-reading";

/// Model against measurement at one barrel length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Prediction {
    /// The measurement.
    pub measured: Measurement,
    /// Model muzzle velocity, m/s.
    pub predicted: f64,
}

impl Prediction {
    /// Predicted minus measured, m/s.
    pub fn residual(&self) -> f64 {
        self.predicted - self.measured.velocity
    }
    /// Residual in standard errors of the measurement.
    pub fn residual_se(&self) -> f64 {
        self.residual() / self.measured.standard_error
    }
}

/// One pellet calibrated on the long barrel and predicted on the others.
#[derive(Clone, Debug, PartialEq)]
pub struct PelletFit {
    /// Preset name.
    pub preset: &'static str,
    /// Mass, g.
    pub mass_g: f64,
    /// Table 4 coefficient.
    pub paper_coefficient: f64,
    /// Calibrated coefficient.
    pub coefficient: f64,
    /// Shots fired by the root find.
    pub evaluations: usize,
    /// All six barrel lengths, shortest first (the last is the calibration barrel).
    pub predictions: Vec<Prediction>,
}

impl PelletFit {
    /// RMS residual over the five predicted (not calibrated) lengths, m/s.
    pub fn rms(&self) -> f64 {
        rms(self.predicted().map(|p| p.residual()))
    }
    /// The predictions on the five barrels the coefficient was not fitted to.
    pub fn predicted(&self) -> impl Iterator<Item = &Prediction> {
        self.predictions
            .iter()
            .filter(|p| p.measured.barrel_length != CALIBRATION_BARREL)
    }
}

fn rms(v: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = v.fold((0.0, 0usize), |(s, n), x| (s + x * x, n + 1));
    (s / n.max(1) as f64).sqrt()
}

/// Comparison 1 for one variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The variant.
    pub variant: Variant,
    /// One fit per pellet.
    pub fits: Vec<PelletFit>,
}

impl Calibration {
    /// RMS residual over all predicted (pellet, barrel) pairs, m/s.
    pub fn rms(&self) -> f64 {
        rms(self
            .fits
            .iter()
            .flat_map(|f| f.predicted().map(|p| p.residual())))
    }
}

/// The RS2 with a pellet preset and a variant's assignments.
pub fn setup(pellet: &str, variant: &Variant) -> Result<Setup> {
    let mut s = Setup::load("rs2", pellet)?;
    for a in variant.sets {
        s.set(a)?;
    }
    Ok(s)
}

/// The paper's protocol for one variant: calibrate each pellet on the
/// 0.3556 m barrel, then predict the other five lengths.
pub fn calibrate_all(variant: &Variant) -> Result<Calibration> {
    let table = data::table2();
    let paper = data::table4();
    let mut fits = Vec::new();
    for (preset, mass) in PELLETS {
        let s = setup(preset, variant)?;
        let mut cells: Vec<Measurement> = table
            .iter()
            .copied()
            .filter(|m| m.pellet_mass_g == mass)
            .collect();
        cells.sort_by(|a, b| a.barrel_length.total_cmp(&b.barrel_length));
        let long = cells
            .iter()
            .find(|m| m.barrel_length == CALIBRATION_BARREL)
            .expect("table 2");
        let cal = calibrate(&s, long.velocity, CALIBRATION_BARREL)?;
        let mut predictions = Vec::new();
        for m in cells {
            let predicted = if m.barrel_length == CALIBRATION_BARREL {
                cal.velocity
            } else {
                muzzle_velocity(&s, cal.coefficient, m.barrel_length)?
            };
            predictions.push(Prediction {
                measured: m,
                predicted,
            });
        }
        fits.push(PelletFit {
            preset,
            mass_g: mass,
            paper_coefficient: paper.iter().find(|p| p.0 == mass).expect("table 4").1,
            coefficient: cal.coefficient,
            evaluations: cal.evaluations,
            predictions,
        });
    }
    Ok(Calibration {
        variant: variant.clone(),
        fits,
    })
}

/// The benchmark shot (0.670 g pellet, calibration barrel) of one spring model.
#[derive(Clone, Debug)]
pub struct BenchmarkShot {
    /// Spring model name.
    pub spring: &'static str,
    /// Muzzle velocity, m/s.
    pub velocity: f64,
    /// Muzzle energy, J.
    pub energy: f64,
    /// Exit time, s.
    pub exit_time: f64,
    /// Peaks.
    pub peaks: Peaks,
    /// Energy budget.
    pub budget: Budget,
    /// Events as (kind, time s, pellet travel m, pellet velocity m/s).
    pub events: Vec<(airgun::model::EventKind, f64, f64, f64)>,
}

impl BenchmarkShot {
    /// Fraction of its initial elastic energy the spring gives up.
    pub fn elastic_lost(&self) -> f64 {
        self.budget.fraction_lost(LedgerRow::SpringElastic)
    }
    /// Fraction of its initial energy (elastic and kinetic) the spring gives up.
    pub fn total_lost(&self) -> f64 {
        let sum = |f: fn(&airgun::EnergyRow) -> f64| -> f64 {
            self.budget
                .rows
                .iter()
                .filter(|r| r.group == "spring" && r.row != "guide")
                .map(f)
                .sum()
        };
        1.0 - sum(|r| r.end) / sum(|r| r.start)
    }
}

/// Fire the benchmark with skirt friction `mu` and a spring model.
pub fn benchmark_shot(mu: f64, spring: &'static str) -> Result<BenchmarkShot> {
    let mut s = Setup::load("rs2", "jsb-0.670")?;
    s.set(&format!("pellet.skirt_friction={mu}"))?;
    s.set(&format!("model.spring_model=\"{spring}\""))?;
    let model = s.model()?;
    let settings = ShotSettings {
        integrator: Integrator::default(),
        sample_interval: Some(1.0),
        ..ShotSettings::default()
    };
    let shot = fire(&model, &settings)?;
    assert_eq!(
        shot.outcome,
        Outcome::MuzzleExit,
        "the benchmark pellet leaves the barrel"
    );
    let events = shot
        .events
        .iter()
        .map(|e| {
            let s = shot
                .trace
                .iter()
                .rev()
                .find(|s| s.t <= e.time)
                .expect("the trace starts at t = 0");
            debug_assert!(s.t == e.time, "the trace has a sample at every event");
            (e.kind, e.time, s.pellet_travel, s.pellet_velocity)
        })
        .collect();
    Ok(BenchmarkShot {
        spring,
        velocity: shot.muzzle_velocity,
        energy: shot.muzzle_energy,
        exit_time: shot.exit_time,
        peaks: shot.peaks,
        budget: shot.energy,
        events,
    })
}

/// Everything in the report.
#[derive(Clone, Debug)]
pub struct Validation {
    /// Comparison 1 and 5: one calibration per variant, the reference first.
    pub calibrations: Vec<Calibration>,
    /// RMS of predictions with the paper's Table 4 coefficients, all 24 cells, m/s.
    pub table4_rms: f64,
    /// Comparisons 2-4: the benchmark with the calibrated 0.670 g coefficient
    /// for the FE, mass-corrected and massless springs.
    pub springs: Vec<BenchmarkShot>,
    /// The benchmark with the paper's Table 4 coefficient (FE spring).
    pub with_table4: BenchmarkShot,
    /// Model curves for the figure: (pellet mass g, [(barrel m, velocity m/s)]).
    pub curves: Vec<(f64, Vec<(f64, f64)>)>,
    /// Comparison 6: the joint fit of Table 2 and its cross-validation.
    pub joint: joint::Joint,
    /// Comparison 7: the reconciliation with the paper's own results.
    pub reconciliation: reconcile::Reconciliation,
}

/// Barrel lengths of the model curves in the figure, m.
pub fn curve_lengths() -> Vec<f64> {
    (0..=12).map(|i| 0.09 + 0.025 * i as f64).collect()
}

/// Run every comparison.
pub fn run() -> Result<Validation> {
    let calibrations = VARIANTS
        .iter()
        .map(calibrate_all)
        .collect::<Result<Vec<_>>>()?;
    let reference = &calibrations[0];
    let mut residuals = Vec::new();
    for m in data::table2() {
        let (preset, _) = PELLETS
            .iter()
            .find(|p| p.1 == m.pellet_mass_g)
            .expect("pellet");
        let mu = data::table4()
            .iter()
            .find(|p| p.0 == m.pellet_mass_g)
            .expect("table 4")
            .1;
        let v = muzzle_velocity(&setup(preset, &VARIANTS[0])?, mu, m.barrel_length)?;
        residuals.push(v - m.velocity);
    }
    let mu670 = reference
        .fits
        .iter()
        .find(|f| f.mass_g == 0.670)
        .expect("0.670 g")
        .coefficient;
    let springs = ["fe", "mass-corrected", "massless"]
        .into_iter()
        .map(|s| benchmark_shot(mu670, s))
        .collect::<Result<Vec<_>>>()?;
    let with_table4 = benchmark_shot(0.323, "fe")?;
    let mut curves = Vec::new();
    for f in &reference.fits {
        let s = setup(f.preset, &VARIANTS[0])?;
        let pts = curve_lengths()
            .into_iter()
            .map(|l| Ok((l, muzzle_velocity(&s, f.coefficient, l)?)))
            .collect::<Result<Vec<_>>>()?;
        curves.push((f.mass_g, pts));
    }
    Ok(Validation {
        calibrations,
        table4_rms: rms(residuals.into_iter()),
        springs,
        with_table4,
        curves,
        joint: joint::joint()?,
        reconciliation: reconcile::reconcile()?,
    })
}

/// Median (NaN for an empty slice; sorts `v`).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}
