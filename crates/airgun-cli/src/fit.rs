//! `airgun fit`: fit input keys to measured muzzle velocities.

use crate::FitArgs;
use airgun::solve::Formula;
use airgun::{Integrator, ShotSettings};
use airgun_fit::{data, fit, Fit, FitOptions, FitSettings, FreeSpec, Problem};
use anyhow::{bail, Context, Result};
use std::fmt::Write;

pub fn run(a: FitArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let mut specs = Vec::new();
    for f in &a.free {
        specs.push(FreeSpec::shared(f)?);
    }
    for f in &a.free_by {
        specs.push(FreeSpec::grouped(f)?);
    }
    if specs.is_empty() {
        bail!("nothing to fit: name at least one --free KEY or --free-by COLUMN:KEY");
    }
    for (name, v) in [("--rtol", a.rtol), ("--atol", a.atol)] {
        if !(v.is_finite() && v > 0.0 && v < 1.0) {
            bail!("{name} = {v} is out of range: must be in (0, 1)");
        }
    }
    if !(a.model_sd.is_finite() && a.model_sd >= 0.0) {
        bail!(
            "--model-sd = {} is out of range: must be >= 0 m/s",
            a.model_sd
        );
    }
    let rows = data::read(&a.data)?;
    let settings = FitSettings {
        shot: ShotSettings {
            integrator: Integrator::native(Formula::Ndf, a.rtol, a.atol),
            ..ShotSettings::default()
        },
        model_sd: a.model_sd,
        ..FitSettings::default()
    };
    let problem = Problem::new(rows, &specs, settings)?;
    let f = fit(
        &problem,
        FitOptions {
            cross_validate: !a.no_cv,
        },
    )?;
    let wall = start.elapsed().as_secs_f64();
    if let Some(path) = &a.plot {
        let points: Vec<airgun_plot::FitPoint> = f
            .rows
            .iter()
            .map(|r| airgun_plot::FitPoint {
                model: r.model,
                measured: r.measured,
                se: r.se,
                cv_model: r.cv_model,
            })
            .collect();
        let title = format!("{}: measured against fitted", a.data.display());
        airgun_plot::fit_figure(path, &title, &points)
            .with_context(|| format!("cannot write the plot {}", path.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json(&f, wall))?);
    } else {
        print!("{}", text(&f, wall));
    }
    if !f.solution.converged {
        bail!(
            "the fit did not converge ({}); the values above are where it stopped",
            f.solution.termination
        );
    }
    Ok(())
}

fn opt(v: Option<f64>) -> serde_json::Value {
    v.map_or(serde_json::Value::Null, |x| serde_json::json!(x))
}

fn json(f: &Fit, wall: f64) -> serde_json::Value {
    let direction = |d: &airgun_fit::Direction| {
        serde_json::json!({
            "weights": d.weights.iter().map(|(n, w)| serde_json::json!({"parameter": n, "weight": w})).collect::<Vec<_>>(),
            "relative_std_error": d.relative_std_error,
        })
    };
    serde_json::json!({
        "parameters": f.parameters.iter().map(|p| serde_json::json!({
            "key": p.key,
            "group": p.group.as_ref().map(|(c, v)| serde_json::json!({"column": c, "value": v})),
            "name": p.name,
            "start": p.start,
            "value": p.value,
            "std_error": opt(p.std_error),
            "std_error_scaled": opt(p.std_error.zip(f.chi2_per_dof()).map(|(s, c)| s * c.sqrt())),
            "determined": p.std_error.is_some(),
            "at_bound": p.at_bound,
        })).collect::<Vec<_>>(),
        "correlation": f.correlation.iter().map(|r| r.iter().map(|&c| opt(c)).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "singular_values": f.singular_values,
        "determined": f.determined.iter().map(direction).collect::<Vec<_>>(),
        "undetermined": f.undetermined.iter().map(direction).collect::<Vec<_>>(),
        "rows": f.rows.iter().map(|r| serde_json::json!({
            "line": r.line,
            "name": r.name,
            "measured": r.measured,
            "se": r.se,
            "sigma": r.sigma,
            "model": r.model,
            "residual": r.residual,
            "cv_model": opt(r.cv_model),
            "cv_residual": opt(r.cv_model.map(|v| v - r.measured)),
        })).collect::<Vec<_>>(),
        "rms": f.rms,
        "chi2": f.chi2,
        "dof": f.dof,
        "chi2_per_dof": opt(f.chi2_per_dof()),
        "cv_rms": opt(f.cv_rms),
        "sensitivity_error": f.sensitivity_error,
        "smooth": f.smooth(),
        "converged": f.solution.converged,
        "termination": f.solution.termination,
        "evaluations": f.solution.evaluations,
        "shots": f.shots,
        "wall_time_s": wall,
    })
}

fn text(f: &Fit, wall: f64) -> String {
    let mut o = String::new();
    let w = f
        .parameters
        .iter()
        .map(|p| p.name.len())
        .max()
        .unwrap_or(9)
        .max(9);
    let _ = writeln!(
        o,
        "fit of {} rows, {} parameters: {} ({} evaluations, {} shots, {wall:.2} s)\n",
        f.rows.len(),
        f.parameters.len(),
        if f.solution.converged {
            "converged"
        } else {
            "NOT converged"
        },
        f.solution.evaluations,
        f.shots
    );
    let _ = writeln!(
        o,
        "{:w$}  {:>12}  {:>12}  {:>12}",
        "parameter", "start", "value", "std error"
    );
    for p in &f.parameters {
        let se = p
            .std_error
            .map_or("undetermined".into(), |s| format!("{s:.4e}"));
        let _ = writeln!(
            o,
            "{:w$}  {:>12.6}  {:>12.6}  {:>12}{}",
            p.name,
            p.start,
            p.value,
            se,
            if p.at_bound { "  (at a bound)" } else { "" }
        );
    }
    if f.parameters.len() > 1 {
        let _ = writeln!(o, "\ncorrelation");
        for (p, row) in f.parameters.iter().zip(&f.correlation) {
            let cells: Vec<String> = row
                .iter()
                .map(|c| c.map_or("     -".into(), |c| format!("{c:+6.3}")))
                .collect();
            let _ = writeln!(o, "  {:w$}  {}", p.name, cells.join(" "));
        }
    }
    // The combinations matter only when some are undetermined: then both
    // lists say what the data do and do not fix.
    let sections = if f.undetermined.is_empty() {
        vec![]
    } else {
        vec![
            ("undetermined combinations", &f.undetermined),
            ("determined combinations", &f.determined),
        ]
    };
    for (title, dirs) in sections {
        let _ = writeln!(
            o,
            "\n{title} (weights of relative changes dx/scale; relative std error)"
        );
        for d in dirs {
            let terms: Vec<String> = d
                .weights
                .iter()
                .filter(|(_, w)| w.abs() > 0.05)
                .map(|(n, w)| format!("{w:+.3} {n}"))
                .collect();
            let _ = writeln!(
                o,
                "  {}   +/- {:.3e}",
                terms.join(" "),
                d.relative_std_error
            );
        }
    }
    let _ = writeln!(
        o,
        "\n{:>5}  {:<36} {:>9} {:>6} {:>9} {:>9} {:>8} {:>9}",
        "line", "row", "measured", "se", "model", "residual", "(se)", "cv resid"
    );
    for r in &f.rows {
        let _ = writeln!(
            o,
            "{:>5}  {:<36} {:>9.2} {:>6.2} {:>9.2} {:>+9.2} {:>+8.1} {:>9}",
            r.line,
            r.name,
            r.measured,
            r.se,
            r.model,
            r.residual,
            r.residual / r.se,
            r.cv_model
                .map_or("-".into(), |v| format!("{:+.2}", v - r.measured))
        );
    }
    let _ = write!(o, "\nrms {:.3} m/s", f.rms);
    if f.rows.iter().any(|r| r.sigma > r.se) {
        let _ = write!(
            o,
            " (weights with the model-error term: sigma = sqrt(se^2 + model_sd^2))"
        );
    }
    if let Some(c) = f.chi2_per_dof() {
        let _ = write!(o, ", chi2/dof {c:.3} ({} dof)", f.dof);
        if c > 1.0 {
            let _ = write!(
                o,
                "; std errors above are from the measurements' errors alone, x{:.2} if the misfit is the model's",
                c.sqrt()
            );
        }
    }
    let _ = writeln!(o);
    match f.cv_rms {
        Some(cv) => {
            let _ = writeln!(o, "leave-one-out cross-validation rms {cv:.3} m/s");
        }
        None => {
            let _ = writeln!(o, "no leave-one-out cross-validation (--no-cv, or no row can be left out without leaving a parameter without data)");
        }
    }
    let _ = writeln!(
        o,
        "sensitivities by central differences: steps h and 2h differ by at most {:.1e} (relative)",
        f.sensitivity_error
    );
    if !f.smooth() {
        let _ = writeln!(
            o,
            "warning: the velocity is not smooth near this solution (the two difference steps \
             disagree by more than {:.0}%): the minimum sits on a kink, such as the parameters at \
             which the piston just touches the chamber end; standard errors and cross-validated \
             predictions near it are unreliable",
            100.0 * airgun_fit::fit::SMOOTHNESS_LIMIT
        );
    }
    o
}
