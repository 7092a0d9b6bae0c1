//! `airgun sweep`: parameter sweeps on all cores with a progress bar on a
//! terminal, whole or one shard of the grid; `airgun merge`: the shards
//! joined.

use crate::{build, MergeArgs, SweepArgs};
use airgun::sweep::{csv_rows, grid_size, header, sweep_range, Axis, Shard};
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
    let total = grid_size(&axes);
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let range = shard.map_or(0..total, |s| s.range(total));
    let n = range.len();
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
    let points = sweep_range(&setup, &axes, &settings, range, || bar.inc(1));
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
                        "point": p.index,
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
                    Err(e) => {
                        serde_json::json!({ "point": p.index, "values": values, "ok": false, "error": e })
                    }
                }
            })
            .collect();
        serde_json::to_string_pretty(&serde_json::json!({
            "points": pts,
            "grid_size": total,
            "failed": failed,
            "wall_time_s": wall,
        }))? + "\n"
    } else {
        let indexed = shard.map(|_| total);
        header(&axes, indexed.is_some()) + &csv_rows(&points, indexed)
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

pub fn merge(a: MergeArgs) -> Result<()> {
    let mut parts = Vec::new();
    for p in &a.parts {
        let text =
            std::fs::read_to_string(p).with_context(|| format!("cannot read {}", p.display()))?;
        parts.push((p.display().to_string(), text));
    }
    let merged = airgun::sweep::merge(&parts)?;
    let rows = merged.lines().count() - 1;
    match &a.out {
        Some(p) => {
            std::fs::write(p, merged).with_context(|| format!("cannot write {}", p.display()))?
        }
        None => print!("{merged}"),
    }
    eprintln!("{rows} points from {} parts", a.parts.len());
    Ok(())
}
