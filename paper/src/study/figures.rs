//! Figures of the study (SVG and PNG, `paper/figures/numerics-*`).

use super::measure::Scheme;
use super::sections::Study;
use crate::Result;
use airgun_plot::{chart, Axis, Chart, Series};
use std::path::Path;

fn colour(name: &str) -> usize {
    match name {
        "bdf/bordered" => 0,
        "bdf/sparse" => 6,
        "bdf/dense" => 7,
        "trbdf2/bordered" => 2,
        "esdirk34/bordered" => 3,
        "tsit45" => 4,
        "partitioned" => 1,
        "ndf" => 8,
        "cvode" => 9,
        _ => 5,
    }
}

/// Write every figure of the study into `dir`.
pub fn write_figures(s: &Study, dir: &Path) -> Result<()> {
    let c = &s.config;
    let r = s.reference(c.base_n);
    let e = &s.euler;
    let series =
        |name: &str, col: usize, pts: Vec<(f64, f64)>| -> Series { (name.into(), col, pts) };
    chart(
        &dir.join("numerics-euler-step"),
        &Chart {
            title: &format!("Explicit Euler, n = {}: error against the step", c.base_n),
            x_label: "step dt (s)",
            y_label: "relative error; closure (J)",
            x_axis: Axis::Log,
            y_axis: Axis::Log,
            series: &[
                series(
                    "muzzle velocity",
                    0,
                    e.iter()
                        .map(|p| (p.dt, (p.v - r.muzzle_velocity).abs() / r.muzzle_velocity))
                        .collect(),
                ),
                series(
                    "exit time",
                    2,
                    e.iter()
                        .map(|p| (p.dt, (p.exit - r.exit_time).abs() / r.exit_time))
                        .collect(),
                ),
                series(
                    "|budget closure| (J)",
                    1,
                    e.iter().map(|p| (p.dt, p.closure.abs())).collect(),
                ),
            ],
        },
    )?;
    let mut tol_series: Vec<Series> = c
        .tolerances
        .iter()
        .map(|(name, _)| {
            let pts = s
                .runs_of(c.base_n, *name)
                .iter()
                .map(|r| (r.tol, s.error(r)))
                .collect();
            series(name.name, colour(name.name), pts)
        })
        .collect();
    let all: Vec<f64> = c
        .tolerances
        .iter()
        .flat_map(|p| p.1.iter().copied())
        .collect();
    tol_series.push(series(
        "achieved = requested",
        5,
        vec![
            (
                all.iter().copied().fold(1.0, f64::min),
                all.iter().copied().fold(1.0, f64::min),
            ),
            (1e-3, 1e-3),
        ],
    ));
    chart(
        &dir.join("numerics-tolerance"),
        &Chart {
            title: &format!(
                "Achieved muzzle-velocity error against requested tolerance, n = {}",
                c.base_n
            ),
            x_label: "rtol = atol",
            y_label: "relative error in muzzle velocity",
            x_axis: Axis::Log,
            y_axis: Axis::Log,
            series: &tol_series,
        },
    )?;
    let rich = s.element_richardson();
    let el = &s.elements;
    chart(
        &dir.join("numerics-elements"),
        &Chart {
            title: "Convergence in the element count",
            x_label: "elements n",
            y_label: "relative difference",
            x_axis: Axis::Log,
            y_axis: Axis::Log,
            series: &[
                series(
                    "|v(n) - v extrapolated| / v",
                    0,
                    el.iter()
                        .map(|p| (p.n as f64, (p.v - rich.limit).abs() / rich.limit))
                        .collect(),
                ),
                series(
                    "rms (piston velocity - finest) / 10 m/s",
                    1,
                    el.iter()
                        .take(el.len() - 1)
                        .map(|p| (p.n as f64, p.piston_history_diff / 10.0))
                        .collect(),
                ),
            ],
        },
    )?;
    for n in s.wp_counts() {
        let mut names: Vec<Scheme> = s
            .runs
            .iter()
            .filter(|r| r.n == n)
            .map(|r| r.scheme)
            .collect();
        names.dedup();
        let mut err_series = Vec::new();
        let mut clo_series = Vec::new();
        for sch in names {
            let runs = s.runs_of(n, sch);
            let name = sch.name;
            let ok = runs.iter().filter(|r| r.shot.is_ok());
            err_series.push(series(
                name,
                colour(name),
                ok.clone().map(|r| (r.time, s.error(r))).collect(),
            ));
            clo_series.push(series(
                name,
                colour(name),
                ok.map(|r| {
                    (
                        r.time,
                        r.shot.as_ref().map_or(f64::NAN, |x| x.energy.closure.abs()),
                    )
                })
                .collect(),
            ));
        }
        if n == c.base_n {
            let eu = |f: &dyn Fn(&super::sections::EulerPoint) -> f64| {
                s.euler.iter().map(|p| (p.time, f(p))).collect()
            };
            err_series.push(series(
                "euler",
                5,
                eu(&|p| (p.v - r.muzzle_velocity).abs() / r.muzzle_velocity),
            ));
            clo_series.push(series("euler", 5, eu(&|p| p.closure.abs())));
        }
        chart(
            &dir.join(format!("numerics-work-precision-n{n}")),
            &Chart {
                title: &format!("Work-precision, n = {n}: muzzle velocity"),
                x_label: "median wall time (s)",
                y_label: "relative error in muzzle velocity",
                x_axis: Axis::Log,
                y_axis: Axis::Log,
                series: &err_series,
            },
        )?;
        chart(
            &dir.join(format!("numerics-closure-precision-n{n}")),
            &Chart {
                title: &format!("Work-precision, n = {n}: energy budget closure"),
                x_label: "median wall time (s)",
                y_label: "|closure| (J)",
                x_axis: Axis::Log,
                y_axis: Axis::Log,
                series: &clo_series,
            },
        )?;
    }
    let mut cost_t = Vec::new();
    let mut cost_s = Vec::new();
    for sch in &c.cost_schemes {
        let name = sch.name;
        let runs: Vec<_> = s
            .cost
            .iter()
            .filter(|r| r.scheme == *sch && r.shot.is_ok())
            .collect();
        cost_t.push(series(
            name,
            colour(name),
            runs.iter().map(|r| (r.n as f64, r.time)).collect(),
        ));
        cost_s.push(series(
            name,
            colour(name),
            runs.iter()
                .map(|r| {
                    (
                        r.n as f64,
                        r.shot.as_ref().map_or(f64::NAN, |x| x.stats.steps as f64),
                    )
                })
                .collect(),
        ));
    }
    for (stem, title, y, ser) in [
        (
            "numerics-cost-time",
            "Cost growth: wall time at fixed accuracy",
            "median wall time (s)",
            &cost_t,
        ),
        (
            "numerics-cost-steps",
            "Cost growth: accepted steps at fixed accuracy",
            "accepted steps",
            &cost_s,
        ),
    ] {
        chart(
            &dir.join(stem),
            &Chart {
                title,
                x_label: "elements n",
                y_label: y,
                x_axis: Axis::Log,
                y_axis: Axis::Log,
                series: ser,
            },
        )?;
    }
    let drift: Vec<Series> = s
        .drift
        .iter()
        .map(|d| {
            series(
                d.scheme,
                colour(d.scheme),
                d.residual
                    .iter()
                    .map(|&(t, r)| (t * 1e3, r.abs()))
                    .collect(),
            )
        })
        .collect();
    chart(
        &dir.join("numerics-energy-drift"),
        &Chart {
            title: &format!("Energy budget residual along the shot, n = {}", c.base_n),
            x_label: "time (ms)",
            y_label: "|ledger total - initial total| (J)",
            x_axis: Axis::Linear,
            y_axis: Axis::Log,
            series: &drift,
        },
    )?;
    let ev: Vec<Series> = c
        .tolerances
        .iter()
        .map(|(name, _)| {
            let pts = s
                .runs_of(c.base_n, *name)
                .iter()
                .filter_map(|run| {
                    let sh = run.shot.as_ref().ok()?;
                    let worst = sh
                        .events
                        .iter()
                        .zip(&r.events)
                        .map(|(a, b)| (a.time - b.time).abs())
                        .fold(0.0, f64::max);
                    Some((run.tol, worst))
                })
                .collect();
            series(name.name, colour(name.name), pts)
        })
        .collect();
    chart(
        &dir.join("numerics-event-times"),
        &Chart {
            title: &format!(
                "Largest event-time error against tolerance, n = {}",
                c.base_n
            ),
            x_label: "rtol = atol",
            y_label: "max |t_event - t_reference| (s)",
            x_axis: Axis::Log,
            y_axis: Axis::Log,
            series: &ev,
        },
    )?;
    Ok(())
}
