//! `airgun compare`: variants fired alike, the side-by-side table, and the
//! overlaid firing cycles as figures.

use crate::{request, CompareArgs};
use airgun::compare::{table, text, Variant};
use airgun::{fire, trace_table, Shot};
use airgun_plot::{line_figure, Chart, Series};
use anyhow::{Context, Result};

/// The figures: file stem, title, y label, the trace columns summed into
/// the curve, and the factor to the y unit.
const FIGURES: [(&str, &str, &str, &[&str], f64); 7] = [
    (
        "compare-chamber-pressure",
        "Chamber pressure",
        "pressure (MPa)",
        &["chamber_pressure_pa"],
        1e-6,
    ),
    (
        "compare-breech-pressure",
        "Breech pressure",
        "pressure (MPa)",
        &["breech_pressure_pa"],
        1e-6,
    ),
    (
        "compare-piston-velocity",
        "Piston velocity",
        "velocity (m/s)",
        &["piston_velocity_m_s"],
        1.0,
    ),
    (
        "compare-pellet-velocity",
        "Pellet velocity",
        "velocity (m/s)",
        &["pellet_velocity_m_s"],
        1.0,
    ),
    (
        "compare-spring-energy",
        "Spring energy (elastic + kinetic)",
        "energy (J)",
        &["energy_spring_elastic_j", "energy_spring_kinetic_j"],
        1.0,
    ),
    (
        "compare-gas-energy",
        "Gas thermal energy (chamber + breech)",
        "energy (J)",
        &["energy_chamber_thermal_j", "energy_breech_thermal_j"],
        1.0,
    ),
    (
        "compare-pellet-energy",
        "Pellet kinetic energy",
        "energy (J)",
        &["energy_pellet_linear_ke_j"],
        1.0,
    ),
];

pub fn run(a: CompareArgs) -> Result<()> {
    let base = request(&a.common);
    let variants: Vec<Variant> = a
        .variants
        .iter()
        .map(|v| Variant::parse(v, &base))
        .collect::<airgun::Result<_>>()?;
    let sample = a.out.as_ref().map(|_| a.trace_interval);
    let mut shots: Vec<(Shot, airgun::model::Model)> = Vec::new();
    for v in &variants {
        let setup = v
            .request
            .setup()
            .with_context(|| format!("variant `{}`", v.label))?;
        let model = setup
            .model()
            .with_context(|| format!("variant `{}`", v.label))?;
        let settings = v.request.settings(sample)?;
        let shot = fire(&model, &settings).map_err(|e| {
            anyhow::Error::new(e).context(format!(
                "variant `{}`: {}",
                v.label,
                airgun::failure_context(&model, &settings)
            ))
        })?;
        shots.push((shot, model));
    }
    let refs: Vec<&Shot> = shots.iter().map(|s| &s.0).collect();
    let rows = table(&refs);
    let labels: Vec<String> = variants.iter().map(|v| v.label.clone()).collect();
    let outcomes: Vec<&str> = refs.iter().map(|s| s.outcome.as_str()).collect();
    let report = text(&labels, &outcomes, &rows);
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let md = format!(
            "# Tune comparison\n\nWritten by `airgun compare` ({}); A is the first variant.\n\n{}\n```text\n{report}```\n",
            integrator_line(&a),
            variants
                .iter()
                .enumerate()
                .map(|(i, v)| format!(
                    "* {} `{}`: gun `{}`, pellet `{}`{}\n",
                    (b'A' + i as u8) as char,
                    v.label,
                    v.request.gun,
                    v.request.pellet,
                    if v.request.sets.is_empty() {
                        String::new()
                    } else {
                        format!(", `--set {}`", v.request.sets.join(" --set "))
                    }
                ))
                .collect::<String>()
        );
        let path = dir.join("compare.md");
        std::fs::write(&path, md).with_context(|| format!("cannot write {}", path.display()))?;
        for (stem, title, y_label, columns, factor) in FIGURES {
            let series: Vec<Series> = shots
                .iter()
                .zip(&labels)
                .enumerate()
                .map(|(i, ((shot, model), label))| {
                    let (names, data) = trace_table(model, &shot.trace, false);
                    let t = names.iter().position(|n| n == "t_s").expect("time column");
                    let cols: Vec<usize> = columns
                        .iter()
                        .map(|c| names.iter().position(|n| n == c).expect("trace column"))
                        .collect();
                    let pts = data
                        .iter()
                        .map(|r| (r[t] * 1e3, factor * cols.iter().map(|&c| r[c]).sum::<f64>()))
                        .collect();
                    (label.clone(), i, pts)
                })
                .collect();
            let chart = Chart::over_time(title, y_label, &series);
            line_figure(&dir.join(stem), &chart)?;
        }
    }
    if a.json {
        let out = serde_json::json!({
            "variants": variants.iter().zip(&shots).map(|(v, (shot, _))| serde_json::json!({
                "label": v.label,
                "gun": v.request.gun,
                "pellet": v.request.pellet,
                "set": v.request.sets,
                "shot": shot,
            })).collect::<Vec<_>>(),
            "rows": rows.iter().map(|r| serde_json::json!({
                "quantity": r.quantity,
                "unit": r.unit,
                "values": r.values,
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print!("{report}");
        if let Some(dir) = &a.out {
            eprintln!(
                "compare.md and {} figures (SVG and PNG) written to {}",
                FIGURES.len(),
                dir.display()
            );
        }
    }
    Ok(())
}

fn integrator_line(a: &CompareArgs) -> String {
    format!(
        "`--integrator {} --rtol {:e} --atol {:e}`",
        a.common.integrator, a.common.rtol, a.common.atol
    )
}
