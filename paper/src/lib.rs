//! `paper/REPRODUCTION.md` and its figures: the benchmark firing cycle (the
//! paper's Figures 10-15) and its parametric studies (Figures 16-17 and the
//! piston-mass sensitivity), each beside the paper's stated values. Every
//! shot uses the skirt friction coefficients calibrated by the validation.

#![warn(missing_docs)]

mod error;
pub mod study;

use airgun::model::{EventKind, LedgerRow};
use airgun::sweep::{sweep, Axis, Point};
use airgun::{fire, Sample, Setup, Shot, ShotSettings};
use airgun_plot::{line_chart, Series};
use airgun_validation::{calibrate_all, VARIANTS};
pub use error::{PaperError, Result};
use std::fmt::Write;
use std::path::Path;

/// Everything the reproduction reports.
pub struct Reproduction {
    /// Calibrated skirt coefficients: (pellet mass g, coefficient).
    pub coefficients: Vec<(f64, f64)>,
    /// The benchmark shot (FE spring) and its trace.
    pub shot: Shot,
    /// The benchmark with the mass-corrected spring.
    pub mass_corrected: Shot,
    /// Muzzle energy against chamber diameter (mm) for the 0.547 and 0.670 g pellets.
    pub chamber: Vec<(f64, Vec<(f64, f64)>)>,
    /// Muzzle energy against port diameter (mm) for channel lengths (mm), 0.670 g pellet.
    pub port: Vec<(f64, Vec<(f64, f64)>)>,
    /// Muzzle energy against port diameter (mm) for the 0.547 g pellet, 23 mm channel.
    pub port_547: Vec<(f64, f64)>,
    /// Muzzle energy against channel length (mm), 0.670 g pellet.
    pub channel: Vec<(f64, f64)>,
    /// d(muzzle energy)/d(piston mass), J per g, 0.547 g pellet.
    pub piston_sensitivity: f64,
    /// Regime map: (precompression mm, pellet mass g, regime, muzzle energy J).
    pub regimes: Vec<(f64, f64, Regime, f64)>,
    /// Velocity against barrel length per pellet: (mass g, [(length m, velocity m/s)]).
    pub barrels: Vec<(f64, Vec<(f64, f64)>)>,
}

/// The three piston regimes of the paper's section 6.2, read off the events.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Regime {
    /// The piston turns back on the air cushion without touching the chamber end.
    SmoothBounce,
    /// The piston strikes the chamber end and leaves it before the pellet exits.
    BounceAfterCollision,
    /// The piston strikes the chamber end and stays there until the pellet exits.
    CollisionWithoutBounce,
    /// The pellet did not leave the barrel.
    NoShot,
}

impl Regime {
    /// Classify a shot from its event kinds (up to the muzzle exit).
    pub fn of(events: &[EventKind], exited: bool) -> Self {
        if !exited {
            return Regime::NoShot;
        }
        let hit = events
            .iter()
            .position(|e| matches!(e, EventKind::PistonImpact | EventKind::PistonBounce));
        match hit {
            None => Regime::SmoothBounce,
            Some(i) => {
                let left = events[i] == EventKind::PistonBounce
                    || events[i + 1..].contains(&EventKind::PistonRelease);
                if left {
                    Regime::BounceAfterCollision
                } else {
                    Regime::CollisionWithoutBounce
                }
            }
        }
    }
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Regime::SmoothBounce => "smooth bounce",
            Regime::BounceAfterCollision => "bounce after collision",
            Regime::CollisionWithoutBounce => "collision without bounce",
            Regime::NoShot => "no shot",
        }
    }
}

fn setup(pellet: &str, mu: f64) -> Result<Setup> {
    let mut s = Setup::load("rs2", pellet)?;
    s.set(&format!("pellet.skirt_friction={mu}"))?;
    Ok(s)
}

fn curve(points: &[Point]) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter_map(|p| {
            let x: f64 = p.values[0].parse().ok()?;
            let r = p.result.as_ref().ok()?;
            Some((
                x,
                if r.outcome == airgun::Outcome::MuzzleExit {
                    r.muzzle_energy
                } else {
                    0.0
                },
            ))
        })
        .collect()
}

fn sweep_curve(base: &Setup, axis: &str) -> Result<Vec<(f64, f64)>> {
    let axes = [Axis::range(axis)?];
    Ok(curve(&sweep(base, &axes, &ShotSettings::default(), || {})))
}

/// Location and value of the maximum, refined by a parabola through the best
/// point and its neighbours.
pub fn optimum(c: &[(f64, f64)]) -> (f64, f64) {
    let i = (0..c.len())
        .max_by(|&a, &b| c[a].1.total_cmp(&c[b].1))
        .expect("points");
    if i == 0 || i + 1 == c.len() {
        return c[i];
    }
    let (x0, y0) = c[i - 1];
    let (x1, y1) = c[i];
    let (x2, y2) = c[i + 1];
    let d = (x0 - x1) * (x0 - x2) * (x1 - x2);
    let a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / d;
    let b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / d;
    if a >= 0.0 {
        return c[i];
    }
    let c0 = y1 - a * x1 * x1 - b * x1;
    let xv = -b / (2.0 * a);
    (xv, c0 - b * b / (4.0 * a))
}

/// Run every study.
pub fn run() -> Result<Reproduction> {
    let cal = calibrate_all(&VARIANTS[0])?;
    let coefficients: Vec<(f64, f64)> =
        cal.fits.iter().map(|f| (f.mass_g, f.coefficient)).collect();
    let mu = |m: f64| coefficients.iter().find(|c| c.0 == m).expect("pellet").1;
    let s670 = setup("jsb-0.670", mu(0.670))?;
    let s547 = setup("jsb-0.547", mu(0.547))?;
    let traced = ShotSettings {
        sample_interval: Some(2e-6),
        ..ShotSettings::default()
    };
    let shot = fire(&s670.model()?, &traced)?;
    let mut mc = s670.clone();
    mc.set("model.spring_model=\"mass-corrected\"")?;
    let mass_corrected = fire(&mc.model()?, &traced)?;
    let chamber = vec![
        (0.547, sweep_curve(&s547, "chamber.diameter_mm=20:30:21")?),
        (0.670, sweep_curve(&s670, "chamber.diameter_mm=20:30:21")?),
    ];
    let mut port = Vec::new();
    for len in [0.0, 11.5, 23.0, 46.0] {
        let mut s = s670.clone();
        s.set(&format!("chamber.port_length_mm={len}"))?;
        port.push((len, sweep_curve(&s, "chamber.port_diameter_mm=1.5:6:31")?));
    }
    let port_547 = sweep_curve(&s547, "chamber.port_diameter_mm=1.5:6:31")?;
    let channel = sweep_curve(&s670, "chamber.port_length_mm=0:46:24")?;
    let energy_at = |g: f64| -> Result<f64> {
        let mut s = s547.clone();
        s.set(&format!("piston.mass_kg={}", 0.298 + g * 1e-3))?;
        Ok(fire(&s.model()?, &ShotSettings::default())?.muzzle_energy)
    };
    let piston_sensitivity = (energy_at(5.0)? - energy_at(-5.0)?) / 10.0;
    // Regime map over spring precompression and pellet mass (0.670 g pellet otherwise).
    let axes = [
        Axis::range("spring.precompression_mm=0:55:12")?,
        Axis::range("pellet.mass_g=0.3:1.5:13")?,
    ];
    let regimes = sweep(&s670, &axes, &ShotSettings::default(), || {})
        .into_iter()
        .filter_map(|p| {
            let r = p.result.ok()?;
            let exited = r.outcome == airgun::Outcome::MuzzleExit;
            Some((
                p.values[0].parse().ok()?,
                p.values[1].parse().ok()?,
                Regime::of(&r.events, exited),
                if exited { r.muzzle_energy } else { 0.0 },
            ))
        })
        .collect();
    let mut barrels = Vec::new();
    for (preset, mass) in airgun_validation::PELLETS {
        let s = setup(preset, mu(mass))?;
        let axes = [Axis::range("barrel.length_m=0.1:2.0:39")?];
        let c = sweep(&s, &axes, &ShotSettings::default(), || {})
            .iter()
            .filter_map(|p| {
                let r = p.result.as_ref().ok()?;
                let v = if r.outcome == airgun::Outcome::MuzzleExit {
                    r.muzzle_velocity
                } else {
                    0.0
                };
                Some((p.values[0].parse().ok()?, v))
            })
            .collect();
        barrels.push((mass, c));
    }
    Ok(Reproduction {
        coefficients,
        shot,
        mass_corrected,
        chamber,
        port,
        port_547,
        channel,
        piston_sensitivity,
        regimes,
        barrels,
    })
}

fn series(trace: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<(f64, f64)> {
    trace.iter().map(|s| (s.t * 1e3, f(s))).collect()
}

fn markers(shot: &Shot) -> Vec<(f64, String)> {
    shot.events
        .iter()
        .map(|e| (e.time * 1e3, e.kind.as_str().replace('_', " ")))
        .collect()
}

/// Write every figure into `dir`.
pub fn write_figures(r: &Reproduction, dir: &Path) -> Result<()> {
    let tr = &r.shot.trace;
    let mk = markers(&r.shot);
    let fig = |name: &str| dir.join(format!("{name}.svg"));
    line_chart(
        &fig("pressure"),
        "Chamber and breech pressure (0.670 g, 0.3556 m)",
        "time (ms)",
        "pressure (MPa)",
        &[
            (
                "chamber".into(),
                0,
                series(tr, |s| s.chamber_pressure / 1e6),
            ),
            ("breech".into(), 1, series(tr, |s| s.breech_pressure / 1e6)),
        ],
        &mk,
    )?;
    line_chart(
        &fig("temperature"),
        "Chamber and breech temperature",
        "time (ms)",
        "temperature (K)",
        &[
            ("chamber".into(), 0, series(tr, |s| s.chamber_temperature)),
            ("breech".into(), 1, series(tr, |s| s.breech_temperature)),
        ],
        &mk,
    )?;
    line_chart(
        &fig("port-mach"),
        "Signed transfer-port Mach number (negative: back into the chamber)",
        "time (ms)",
        "Mach number",
        &[("port".into(), 0, series(tr, |s| s.port_mach))],
        &mk,
    )?;
    line_chart(
        &fig("velocities"),
        "Piston and pellet velocity",
        "time (ms)",
        "velocity (m/s)",
        &[
            (
                "piston x 10".into(),
                0,
                series(tr, |s| 10.0 * s.piston_velocity),
            ),
            ("pellet".into(), 1, series(tr, |s| s.pellet_velocity)),
        ],
        &mk,
    )?;
    line_chart(
        &fig("piston-fe-vs-mass-corrected"),
        "Piston velocity: finite-element against mass-corrected spring",
        "time (ms)",
        "piston velocity (m/s)",
        &[
            (
                "finite elements (40)".into(),
                0,
                series(tr, |s| s.piston_velocity),
            ),
            (
                "mass-corrected".into(),
                1,
                series(&r.mass_corrected.trace, |s| s.piston_velocity),
            ),
        ],
        &mk,
    )?;
    let model = setup("jsb-0.670", r.coefficients[2].1)?.model()?;
    let store = |f: fn(&airgun::model::Ledger) -> f64| -> Vec<(f64, f64)> {
        tr.iter()
            .map(|s| (s.t * 1e3, f(&model.energies(&s.mode, &s.y))))
            .collect()
    };
    line_chart(
        &fig("energy"),
        "Energy in each store (J)",
        "time (ms)",
        "energy (J)",
        &[
            (
                "spring elastic".into(),
                0,
                store(|e| e[LedgerRow::SpringElastic]),
            ),
            (
                "spring + piston kinetic".into(),
                1,
                store(|e| e[LedgerRow::SpringKinetic] + e[LedgerRow::PistonKinetic]),
            ),
            (
                "chamber thermal".into(),
                2,
                store(|e| e[LedgerRow::ChamberThermal] + e[LedgerRow::ChamberTransfer]),
            ),
            (
                "breech thermal".into(),
                3,
                store(|e| e[LedgerRow::BreechThermal]),
            ),
            (
                "pellet kinetic".into(),
                4,
                store(|e| e[LedgerRow::PelletLinear] + e[LedgerRow::PelletRotational]),
            ),
            (
                "pellet friction".into(),
                5,
                store(|e| e[LedgerRow::PelletFriction]),
            ),
        ],
        &mk,
    )?;
    let ch: Vec<Series> = r
        .chamber
        .iter()
        .enumerate()
        .map(|(i, (m, c))| (format!("{m:.3} g"), i, c.clone()))
        .collect();
    line_chart(
        &fig("chamber-diameter"),
        "Muzzle energy against chamber diameter",
        "chamber diameter (mm)",
        "muzzle energy (J)",
        &ch,
        &[],
    )?;
    let mut po: Vec<Series> = r
        .port
        .iter()
        .enumerate()
        .map(|(i, (l, c))| (format!("0.670 g, channel {l} mm"), i, c.clone()))
        .collect();
    po.push(("0.547 g, channel 23 mm".into(), 4, r.port_547.clone()));
    line_chart(
        &fig("port-diameter"),
        "Muzzle energy against transfer-port diameter",
        "port diameter (mm)",
        "muzzle energy (J)",
        &po,
        &[],
    )?;
    let bl: Vec<Series> = r
        .barrels
        .iter()
        .enumerate()
        .map(|(i, (m, c))| (format!("{m:.3} g"), i, c.clone()))
        .collect();
    line_chart(
        &fig("barrel-length"),
        "Muzzle velocity against barrel length",
        "barrel length (m)",
        "muzzle velocity (m/s)",
        &bl,
        &[],
    )?;
    airgun_plot::regime_map(
        &fig("regimes"),
        &r.regimes
            .iter()
            .map(|(x, y, g, e)| (*x, *y, *g as usize, g.name(), *e))
            .collect::<Vec<_>>(),
    )?;
    line_chart(
        &fig("channel-length"),
        "Muzzle energy against transfer-channel length (0.670 g)",
        "channel length (mm)",
        "muzzle energy (J)",
        &[("0.670 g, port 3.4 mm".into(), 0, r.channel.clone())],
        &[],
    )?;
    Ok(())
}

/// Least-squares slope of `y` against `x`.
fn slope(c: &[(f64, f64)]) -> f64 {
    let n = c.len() as f64;
    let (sx, sy) = c.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let num: f64 = c.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let den: f64 = c.iter().map(|p| (p.0 - mx).powi(2)).sum();
    num / den
}

fn pct(model: f64, paper: f64) -> f64 {
    100.0 * (model / paper - 1.0)
}

/// Pellet velocity at the first piston contact or reversal over the muzzle velocity.
fn bounce_fraction(s: &Shot) -> f64 {
    let t = s
        .events
        .iter()
        .find(|e| {
            matches!(
                e.kind.as_str(),
                "piston_bounce" | "piston_impact" | "piston_reversal"
            )
        })
        .map_or(s.exit_time, |e| e.time);
    let v = s
        .trace
        .iter()
        .rev()
        .find(|x| x.t <= t)
        .map_or(0.0, |x| x.pellet_velocity);
    v / s.muzzle_velocity
}

/// Fraction of its initial elastic energy the spring gives up.
fn elastic_lost(s: &Shot) -> f64 {
    s.energy.fraction_lost(LedgerRow::SpringElastic)
}

/// The report as Markdown.
pub fn markdown(r: &Reproduction) -> String {
    let mut o = String::from(
        "# Reproducing Tavella's results\n\n\
         Generated by `just paper` (`airgun paper`) from the code in `paper/`; do not edit by \
         hand. Every shot is the RS2 with the 40-element spring and the default integrator, \
         with the skirt friction coefficients calibrated by `just validate`:",
    );
    for (m, c) in &r.coefficients {
        let _ = write!(o, " {m:.3} g: {c:.4};");
    }
    let s = &r.shot;
    let p = &s.peaks;
    let _ = write!(
        o,
        "\n\n## Firing cycle of the benchmark shot (Figures 10-15)\n\n\
         0.670 g pellet, 0.3556 m barrel: muzzle velocity {:.2} m/s, exit at {:.3} ms. \
         Vertical lines mark the events.\n\n\
         | quantity | paper | model | difference |\n|---|---|---|---|\n\
         | peak chamber pressure (kPa) | 29248 | {:.0} | {:+.1}% |\n\
         | peak chamber temperature (K) | 1452 | {:.0} | {:+.1}% |\n\
         | peak breech pressure (kPa) | 27298 | {:.0} | {:+.1}% |\n\
         | peak breech temperature (K) | 1506 | {:.0} | {:+.1}% |\n\
         | largest port Mach number | below 1 | {:.3} | |\n\
         | firing cycle (ms) | 8 to 10 | {:.2} | |\n\
         | pellet velocity at piston bounce / muzzle velocity | about 0.5 | {:.2} | |\n\
         | spring elastic energy given up, FE / mass-corrected | 78% / 85% | {:.1}% / {:.1}% | |\n\n\
         ![pressure](figures/pressure.svg)\n\n![temperature](figures/temperature.svg)\n\n\
         ![port Mach](figures/port-mach.svg)\n\n![velocities](figures/velocities.svg)\n\n\
         ![FE against mass-corrected](figures/piston-fe-vs-mass-corrected.svg)\n\n\
         ![energy](figures/energy.svg)\n",
        s.muzzle_velocity,
        s.exit_time * 1e3,
        p.chamber_pressure.value / 1e3,
        pct(p.chamber_pressure.value / 1e3, 29248.0),
        p.chamber_temperature.value,
        pct(p.chamber_temperature.value, 1452.0),
        p.breech_pressure.value / 1e3,
        pct(p.breech_pressure.value / 1e3, 27298.0),
        p.breech_temperature.value,
        pct(p.breech_temperature.value, 1506.0),
        p.port_mach.value,
        s.exit_time * 1e3,
        bounce_fraction(s),
        100.0 * elastic_lost(s),
        100.0 * elastic_lost(&r.mass_corrected)
    );
    let _ = writeln!(
        o,
        "\nFE against mass-corrected spring: muzzle energy {:.3} J against {:.3} J \
         (paper: the FE spring gives about 1 J less).",
        s.muzzle_energy, r.mass_corrected.muzzle_energy
    );
    let _ = writeln!(
        o,
        "\n## Parametric studies (Figures 16-17)\n\n\
         ![chamber diameter](figures/chamber-diameter.svg)\n\n\
         ![port diameter](figures/port-diameter.svg)\n\n\
         ![channel length](figures/channel-length.svg)\n\n\
         | study | paper | model |\n|---|---|---|"
    );
    for (m, c) in &r.chamber {
        let (x, y) = optimum(c);
        let _ = writeln!(
            o,
            "| optimal chamber diameter, {m:.3} g | slightly above 24 mm | {x:.2} mm ({y:.2} J) |"
        );
    }
    for (l, c) in &r.port {
        let (x, y) = optimum(c);
        let paper = match *l as i64 {
            0 => "equals the bore (4.5 mm)",
            23 => "about 3 mm",
            _ => "",
        };
        let _ = writeln!(
            o,
            "| optimal port diameter, 0.670 g, channel {l} mm | {paper} | {x:.2} mm ({y:.2} J) |"
        );
    }
    let (x, y) = optimum(&r.port_547);
    let _ = writeln!(o, "| optimal port diameter, 0.547 g, channel 23 mm | slightly below the 0.670 g optimum | {x:.2} mm ({y:.2} J) |");
    let _ = writeln!(
        o,
        "| muzzle energy against channel length, 0.670 g | almost linear, falling | slope {:.4} J/mm |",
        slope(&r.channel)
    );
    let _ = writeln!(
        o,
        "| sensitivity to piston mass, 0.547 g | about +0.047 J per g | {:+.4} J per g |",
        r.piston_sensitivity
    );
    let _ = writeln!(
        o,
        "\n## Beyond the paper\n\n### Piston regimes\n\n\
         Which of the paper's three regimes occurs (read off the events: a reversal \
         without contact, a contact the piston leaves before the pellet exits, or a contact \
         it keeps), over spring precompression (up to the RS2 spring's solid length) and \
         pellet mass, with the muzzle energy (J) in each cell and as contour lines (at round \
         values, here every 5 J).\n\n![regimes](figures/regimes.svg)\n\n| regime | cells |\n|---|---|"
    );
    for g in [
        Regime::SmoothBounce,
        Regime::BounceAfterCollision,
        Regime::CollisionWithoutBounce,
        Regime::NoShot,
    ] {
        let n = r.regimes.iter().filter(|c| c.2 == g).count();
        let _ = writeln!(o, "| {} | {n} |", g.name());
    }
    let _ = writeln!(
        o,
        "\nBest spring precompression for each pellet mass on this grid (the designer's \
         preload question; the grid ends at the largest precompression the RS2 spring allows) \
         and the regime there:\n\n\
         | pellet mass (g) | best precompression (mm) | muzzle energy (J) | regime there |\n|---|---|---|---|"
    );
    let mut masses: Vec<f64> = r.regimes.iter().map(|c| c.1).collect();
    masses.sort_by(f64::total_cmp);
    masses.dedup();
    for m in masses {
        if let Some(best) = r
            .regimes
            .iter()
            .filter(|c| c.1 == m)
            .max_by(|a, b| a.3.total_cmp(&b.3))
        {
            let _ = writeln!(
                o,
                "| {m:.2} | {:.1} | {:.2} | {} |",
                best.0,
                best.3,
                best.2.name()
            );
        }
    }
    let _ = writeln!(
        o,
        "\n### Optimal barrel length\n\n![barrel length](figures/barrel-length.svg)\n\n\
         | pellet (g) | barrel length of peak velocity (m) | peak velocity (m/s) | velocity on the grid point nearest 0.3556 m (m/s) |\n|---|---|---|---|"
    );
    for (m, c) in &r.barrels {
        let (x, y) = optimum(c);
        let at = c
            .iter()
            .min_by(|a, b| (a.0 - 0.3556).abs().total_cmp(&(b.0 - 0.3556).abs()))
            .map_or(0.0, |p| p.1);
        let _ = writeln!(o, "| {m:.3} | {x:.3} | {y:.2} | {at:.2} |");
    }
    o
}
