//! Comparison 7: reconciliation with the paper. Every reading of the paper
//! that a careful implementer could make differently, alone and in
//! combinations, measured by how close the model comes to the paper's own
//! results when it uses the paper's own Table 4 coefficients; and, for single
//! quantities, the value that would make Table 4 reproduce Table 2.

use crate::data::{table2_rows, table6};
use crate::error::Result;
use airgun::{fire, Integrator, Setup, ShotSettings};
use airgun_fit::{chronograph_velocity, fit, FitOptions, FitSettings, FreeSpec, Problem};

/// A reading: a name, what it changes, and its `--set` assignments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reading {
    /// Short name.
    pub name: &'static str,
    /// What the alternative reading is.
    pub description: &'static str,
    /// Assignments on the gun and pellet files.
    pub sets: &'static [&'static str],
}

/// The readings tried, the reference first.
pub const READINGS: [Reading; 17] = [
    Reading {
        name: "reference",
        description: "MODEL-NOTES reference choices",
        sets: &[],
    },
    Reading {
        name: "channel-discharge",
        description: "channel gas at the port-discharge state (approximation 2; MODEL-NOTES 1)",
        sets: &["model.channel=\"discharge\""],
    },
    Reading {
        name: "channel-neglected",
        description:
            "transfer channel a flow path without volume (`model.channel = \"neglected\"`)",
        sets: &["model.channel=\"neglected\""],
    },
    Reading {
        name: "no-cavity-volume",
        description: "seal cavity not counted as dead volume (V_c = A_p (L - x_p) + V_channel)",
        sets: &["chamber.seal_cavity_depth_mm=0"],
    },
    Reading {
        name: "skirt-on-bore-area",
        description: "skirt friction on the bore's cross-section (pi D^2/4) instead of the \
                      skirt's lateral area (pi D delta_s, EQ 47): delta_s = D/4 = 1.125 mm",
        sets: &["pellet.skirt_depth_mm=1.125"],
    },
    Reading {
        name: "skirt-gauge",
        description: "skirt friction (EQ 47) on gauge instead of absolute breech pressure",
        sets: &["model.skirt_pressure=\"gauge\""],
    },
    Reading {
        name: "breech-ke",
        description: "kinetic energy of the gas behind the pellet (EQ 36-39; MODEL-NOTES 11)",
        sets: &["model.breech_kinetic_energy=true"],
    },
    Reading {
        name: "restitution-0.5",
        description: "piston impact with restitution 0.5 (MODEL-NOTES 9)",
        sets: &["model.restitution=0.5"],
    },
    Reading {
        name: "restitution-1",
        description: "elastic piston impact",
        sets: &["model.restitution=1.0"],
    },
    Reading {
        name: "no-spacers",
        description: "precompression without the 7.49 mm front spacer (MODEL-NOTES 3)",
        sets: &["spring.precompression_mm=45.215"],
    },
    Reading {
        name: "music-wire",
        description: "spring shear modulus 81.7 GPa (music wire) instead of 78.08 (MODEL-NOTES 2)",
        sets: &["spring.shear_modulus_gpa=81.7"],
    },
    Reading {
        name: "mass-corrected",
        description: "mass-corrected spring (EQ 2) instead of finite elements",
        sets: &["model.spring_model=\"mass-corrected\""],
    },
    Reading {
        name: "smooth-bore",
        description: "no rifling spin (twist not given; MODEL-NOTES 4)",
        sets: &["barrel.twist_m_per_turn=none"],
    },
    Reading {
        name: "no-seal-friction",
        description: "no piston seal friction (as if it acted only while cocking)",
        sets: &["piston.seal_friction_kgf=0"],
    },
    Reading {
        name: "no-elastic-friction",
        description: "no pellet elastic friction (skirt friction alone, EQ 47)",
        sets: &["pellet.elastic_friction_kgf=0"],
    },
    Reading {
        name: "no-breaking-force",
        description: "no shot-start force (the pellet moves at the first overpressure)",
        sets: &["pellet.breaking_force_kgf=0"],
    },
    Reading {
        name: "no-breech-gap",
        description: "no breech gap volume (a gap of 1 um)",
        sets: &["barrel.breech_gap_mm=0.001"],
    },
];

/// Triples are tried among this many of the best single readings (by
/// Table 2 RMS); every pair of readings is tried.
pub const TRIPLES_AMONG: usize = 6;

/// Single quantities freed to make Table 4 reproduce Table 2: (key, bounds).
pub const WHAT_WOULD_DIFFER: [(&str, f64, f64); 6] = [
    ("chamber.seal_cavity_depth_mm", 0.0, 2.0),
    ("chamber.port_length_mm", 0.0, 60.0),
    ("spring.shear_modulus_gpa", 60.0, 120.0),
    ("spring.precompression_mm", 20.0, 90.0),
    ("chamber.discharge_coefficient", 0.2, 3.0),
    ("piston.seal_friction_kgf", 0.0, 20.0),
];

/// How one reading (or combination) compares with the paper.
#[derive(Clone, Debug, PartialEq)]
pub struct Distance {
    /// Reading names joined by `+`.
    pub name: String,
    /// What it is.
    pub description: String,
    /// RMS of model minus Table 2 over the 24 cells with Table 4's coefficients, m/s.
    pub table2_rms: f64,
    /// Mean of model minus Table 2 (the bias), m/s.
    pub table2_bias: f64,
    /// Benchmark muzzle velocity with Table 4's 0.323, m/s.
    pub velocity: f64,
    /// RMS over Table 6's 17 rows of model finish minus paper finish, J.
    pub table6_rms: f64,
    /// The largest finish difference: (group, row, J).
    pub table6_worst: (String, String, f64),
    /// Every Table 6 row's finish difference, J, in Table 6's order.
    pub table6_diffs: Vec<f64>,
    /// Peak chamber pressure, Pa; temperature, K; breech pressure, Pa; temperature, K.
    pub peaks: [f64; 4],
    /// FE minus mass-corrected muzzle energy of the benchmark, J (paper: about -1).
    pub fe_minus_mass_corrected: f64,
    /// The spring's initial elastic energy, J (Table 6: 71.79).
    pub spring_start: f64,
}

/// A single quantity fitted so that Table 4 reproduces Table 2.
#[derive(Clone, Debug, PartialEq)]
pub struct Needed {
    /// Input key.
    pub key: &'static str,
    /// Its reference value.
    pub reference: f64,
    /// The value that fits Table 2 best with Table 4's coefficients.
    pub value: f64,
    /// Its standard error (measurement errors alone), `None` if undetermined.
    pub std_error: Option<f64>,
    /// Table 2 RMS there, m/s.
    pub rms: f64,
    /// Whether the velocity is smooth at that value (see `Fit::smooth`).
    pub smooth: bool,
}

/// Comparison 7.
#[derive(Clone, Debug, PartialEq)]
pub struct Reconciliation {
    /// Each reading alone, the reference first.
    pub distances: Vec<Distance>,
    /// The combinations (pairs, and triples of the best singles), best
    /// Table 2 RMS first.
    pub combined: Vec<Distance>,
    /// Number of single readings (with the reference).
    pub singles: usize,
    /// Readings and combinations tried.
    pub tried: usize,
    /// Combinations whose shots failed: (name, error).
    pub failed: Vec<(String, String)>,
    /// Single quantities fitted with Table 4's coefficients.
    pub needed: Vec<Needed>,
}

/// The keys a reading sets.
fn keys(r: &Reading) -> Vec<&'static str> {
    r.sets
        .iter()
        .map(|a| a.split('=').next().expect("KEY=VALUE"))
        .collect()
}

/// Readings that together leave the chamber no dead volume at the end of
/// the stroke, which the model does not cover (the gas would have to vanish).
pub const EXCLUSIVE: [(&str, &str); 1] = [("channel-neglected", "no-cavity-volume")];

/// Whether readings set disjoint keys (so that they combine) and are not a
/// pair of [`EXCLUSIVE`].
fn compatible(rs: &[&Reading]) -> bool {
    let has = |n: &str| rs.iter().any(|r| r.name == n);
    if EXCLUSIVE.iter().any(|(a, b)| has(a) && has(b)) {
        return false;
    }
    let all: Vec<&str> = rs.iter().flat_map(|r| keys(r)).collect();
    let mut uniq = all.clone();
    uniq.sort_unstable();
    uniq.dedup();
    uniq.len() == all.len()
}

fn settings() -> ShotSettings {
    ShotSettings {
        integrator: Integrator::default(),
        ..ShotSettings::default()
    }
}

fn distance(readings: &[&Reading]) -> Result<Distance> {
    let sets: Vec<&str> = readings
        .iter()
        .flat_map(|r| r.sets.iter().copied())
        .collect();
    let apply = |mut s: Setup| -> Result<Setup> {
        for a in &sets {
            s.set(a)?;
        }
        Ok(s)
    };
    let mut residuals = Vec::new();
    for r in table2_rows() {
        // The presets carry Table 4's coefficients.
        let s = apply(r.setup()?)?;
        residuals.push(chronograph_velocity(&s, &settings())? - r.velocity);
    }
    let n = residuals.len() as f64;
    let bench = apply(Setup::benchmark())?;
    let shot = fire(&bench.model()?, &settings())?;
    let mut diffs = Vec::new();
    let mut worst = (String::new(), String::new(), 0.0_f64);
    for p in table6() {
        let m = shot
            .energy
            .rows
            .iter()
            .find(|r| r.group == p.group && r.row == p.row)
            .expect("every Table 6 row is a ledger row");
        let d = m.end - p.finish;
        if d.abs() > worst.2.abs() {
            worst = (p.group.clone(), p.row.replace('_', " "), d);
        }
        diffs.push(d);
    }
    let mut mc = bench.clone();
    mc.set("model.spring_model=\"mass-corrected\"")?;
    let mc_shot = fire(&mc.model()?, &settings())?;
    let mut fe = bench;
    fe.set("model.spring_model=\"fe\"")?;
    let fe_shot = fire(&fe.model()?, &settings())?;
    Ok(Distance {
        name: readings
            .iter()
            .map(|r| r.name)
            .collect::<Vec<_>>()
            .join(" + "),
        description: readings
            .iter()
            .map(|r| r.description)
            .collect::<Vec<_>>()
            .join("; "),
        table2_rms: (residuals.iter().map(|r| r * r).sum::<f64>() / n).sqrt(),
        table2_bias: residuals.iter().sum::<f64>() / n,
        velocity: shot.muzzle_velocity,
        table6_rms: (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt(),
        table6_worst: worst,
        table6_diffs: diffs,
        peaks: [
            shot.peaks.chamber_pressure.value,
            shot.peaks.chamber_temperature.value,
            shot.peaks.breech_pressure.value,
            shot.peaks.breech_temperature.value,
        ],
        fe_minus_mass_corrected: fe_shot.muzzle_energy - mc_shot.muzzle_energy,
        spring_start: shot.energy.rows[0].start,
    })
}

fn needed(key: &'static str, lo: f64, hi: f64) -> Result<Needed> {
    let spec = FreeSpec::shared(&format!("{key}={lo}:{hi}"))?;
    let p = Problem::new(table2_rows(), &[spec], FitSettings::default())?;
    let reference = Setup::benchmark().number(key).unwrap_or(f64::NAN);
    let f = fit(
        &p,
        FitOptions {
            cross_validate: false,
        },
    )?;
    let q = &f.parameters[0];
    Ok(Needed {
        key,
        reference,
        value: q.value,
        std_error: q.std_error,
        rms: f.rms,
        smooth: f.smooth(),
    })
}

/// Run comparison 7.
pub fn reconcile() -> Result<Reconciliation> {
    let distances = READINGS
        .iter()
        .map(|r| distance(&[r]))
        .collect::<Result<Vec<_>>>()?;
    let others: Vec<&Reading> = READINGS[1..].iter().collect();
    let mut combos: Vec<Vec<&Reading>> = Vec::new();
    for (i, a) in others.iter().enumerate() {
        for b in &others[i + 1..] {
            combos.push(vec![*a, *b]);
        }
    }
    let mut best: Vec<usize> = (1..READINGS.len()).collect();
    best.sort_by(|&a, &b| distances[a].table2_rms.total_cmp(&distances[b].table2_rms));
    best.truncate(TRIPLES_AMONG);
    best.sort_unstable();
    for (i, &a) in best.iter().enumerate() {
        for (j, &b) in best.iter().enumerate().skip(i + 1) {
            for &c in &best[j + 1..] {
                combos.push(vec![&READINGS[a], &READINGS[b], &READINGS[c]]);
            }
        }
    }
    combos.retain(|c| compatible(c));
    let mut combined = Vec::new();
    let mut failed = Vec::new();
    for c in &combos {
        match distance(c) {
            Ok(d) => combined.push(d),
            // A shot the integrator cannot finish (issue 15's failure class)
            // is reported, not hidden and not fatal.
            Err(e) => failed.push((
                c.iter().map(|r| r.name).collect::<Vec<_>>().join(" + "),
                e.to_string(),
            )),
        }
    }
    combined.sort_by(|a, b| a.table2_rms.total_cmp(&b.table2_rms));
    let needed = WHAT_WOULD_DIFFER
        .iter()
        .map(|&(k, lo, hi)| needed(k, lo, hi))
        .collect::<Result<Vec<_>>>()?;
    Ok(Reconciliation {
        singles: READINGS.len(),
        tried: distances.len() + combined.len() + failed.len(),
        failed,
        combined,
        distances,
        needed,
    })
}
