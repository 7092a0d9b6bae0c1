//! `airgun sweep`: parameter sweeps on all cores with a progress bar on a terminal.

use crate::{build, SweepArgs};
use airgun::sweep::{csv, sweep, Axis};
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::IsTerminal;

pub fn run(a: SweepArgs) -> Result<()> {
    let mut axes = Vec::new();
    for r in &a.ranges {
        axes.push(Axis::range(r)?);
    }
    for l in &a.lists {
        axes.push(Axis::list(l)?);
    }
    if axes.is_empty() {
        bail!("nothing to sweep: give at least one --range KEY=START:STOP:COUNT or --values KEY=V1,V2");
    }
    let (setup, settings) = build(&a.common, None)?;
    // Fail early on a key that does not exist, before firing anything.
    for ax in &axes {
        let mut s = setup.clone();
        s.set(&format!("{}={}", ax.key, ax.values[0]))?;
        if let Err(e) = s.model() {
            if matches!(e, airgun::Error::Parse { .. }) {
                return Err(e).context(format!("sweep axis `{}`", ax.key));
            }
        }
    }
    let n: usize = axes.iter().map(|a| a.values.len()).product();
    let bar = ProgressBar::new(n as u64);
    if std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} shots, {elapsed} elapsed, eta {eta}",
            )
            .expect("valid template"),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    let start = std::time::Instant::now();
    let points = sweep(&setup, &axes, &settings, || bar.inc(1));
    bar.finish_and_clear();
    let wall = start.elapsed().as_secs_f64();
    let failed = points.iter().filter(|p| p.result.is_err()).count();
    let text = if a.json {
        let pts: Vec<serde_json::Value> = points
            .iter()
            .map(|p| {
                let values: serde_json::Map<String, serde_json::Value> = axes
                    .iter()
                    .zip(&p.values)
                    .map(|(ax, v)| (ax.key.clone(), serde_json::Value::String(v.clone())))
                    .collect();
                match &p.result {
                    Ok(r) => serde_json::json!({
                        "values": values,
                        "ok": true,
                        "outcome": r.outcome.as_str(),
                        "muzzle_velocity": r.muzzle_velocity,
                        "muzzle_energy": r.muzzle_energy,
                        "exit_time": r.exit_time,
                        "peak_chamber_pressure": r.peak_chamber_pressure,
                        "peak_breech_pressure": r.peak_breech_pressure,
                        "peak_chamber_temperature": r.peak_chamber_temperature,
                        "closure": r.closure,
                        "steps": r.steps,
                    }),
                    Err(e) => serde_json::json!({ "values": values, "ok": false, "error": e }),
                }
            })
            .collect();
        serde_json::to_string_pretty(&serde_json::json!({
            "points": pts,
            "failed": failed,
            "wall_time_s": wall,
        }))? + "\n"
    } else {
        csv(&axes, &points)
    };
    match &a.out {
        Some(p) => {
            std::fs::write(p, text).with_context(|| format!("cannot write {}", p.display()))?
        }
        None => print!("{text}"),
    }
    eprintln!("{n} shots ({failed} failed) in {wall:.2} s");
    Ok(())
}
