//! Section 6 of `REPORT.md`: the joint fit and its cross-validation.

use crate::joint::{extra_scatter, Joint, Trial, CANDIDATES, MAX_GUN_WIDE};
use airgun_fit::fit::{Fit, UNDETERMINED_RELATIVE_ERROR};
use std::fmt::Write;

fn se(v: Option<f64>) -> String {
    v.map_or("undetermined".into(), |s| format!("{s:.2e}"))
}

fn trial_row(o: &mut String, t: &Trial, current_chi2: f64) {
    let _ = writeln!(
        o,
        "| `{}` | {} | {:.4} | {}{} | {:.1} | {:.1} | {:.2} | {:.3} | {:.2} | {} |",
        t.candidate.key,
        t.candidate.why,
        t.value,
        se(t.std_error),
        if t.at_bound { " (at a bound)" } else { "" },
        t.chi2,
        current_chi2 - t.chi2,
        t.rms,
        t.worst_direction,
        t.max_correlation,
        if t.smooth { "yes" } else { "**no**" },
    );
}

fn cv_rows(o: &mut String, name: &str, f: &Fit, cv: &crate::joint::CrossValidation) {
    let tr: Vec<String> = cv.transfer.iter().map(|t| format!("{:.2}", t.2)).collect();
    let _ = writeln!(
        o,
        "| {name} | {} | {:.2} | {:.1} | {:.2} | {:.2} | {:.2} | {} |",
        f.parameters.len(),
        f.rms,
        f.chi2_per_dof().unwrap_or(f64::NAN),
        cv.loo,
        cv.lobo,
        cv.lopo,
        tr.join(" / "),
    );
}

/// Write section 6.
pub fn joint_section(o: &mut String, j: &Joint, protocol_rms: f64) {
    let base_dof = j.base.chi2_per_dof().unwrap_or(f64::NAN);
    let _ = write!(
        o,
        "\n## 6. Joint fit of Table 2 with cross-validation\n\n\
         All 24 cells fitted at once by weighted least squares (`airgun fit`, Levenberg-Marquardt, \
         weights 1/SE^2 of Table 2): one skirt friction coefficient per pellet, plus gun-wide \
         parameters chosen by forward selection from {} candidates. A round tries every remaining \
         candidate (each fit started from the current solution and the candidate's preset value; \
         a shared pellet key starts every pellet at the first pellet's value, so its fit can end \
         above the current chi-squared, in another local minimum) and adds the one with the \
         lowest chi-squared if it passes the partial F test at 95% (the drop in chi-squared over \
         the larger fit's chi-squared per degree of freedom above F(1, dof), about 4.4: the cells \
         scatter far beyond their standard errors, so the misfit sets the scale), is determined \
         (every direction of the scaled sensitivities with a relative standard error below \
         {UNDETERMINED_RELATIVE_ERROR}), is not on a bound, and the velocity is smooth at its \
         solution (sensitivities from difference steps h and 2h agree within {:.0}%; where they do \
         not, the minimum sits on a kink such as the parameters at which the piston just touches \
         the chamber end instead of turning on the air cushion); at most {MAX_GUN_WIDE} are added. \
         Standard errors are from Table 2's errors alone; the worst direction is the largest \
         relative standard error over the singular directions of the scaled sensitivities, and \
         the correlation is the candidate's largest with another parameter.\n",
        CANDIDATES.len(),
        100.0 * airgun_fit::fit::SMOOTHNESS_LIMIT
    );
    let mut chi2 = j.base.chi2;
    for (k, round) in j.rounds.iter().enumerate() {
        let _ = write!(
            o,
            "\nRound {} (current chi-squared {chi2:.1}):\n\n\
             | candidate | what | fitted value | std error | chi-squared | drop | RMS (m/s) | worst direction | max correlation | smooth |\n\
             |---|---|---|---|---|---|---|---|---|---|\n",
            k + 1
        );
        for t in round {
            trial_row(o, t, chi2);
        }
        if let Some(c) = j.chosen.get(k) {
            let t = round.iter().find(|t| t.candidate == *c).expect("tried");
            let _ = writeln!(o, "\nAdded: `{}`.", c.key);
            chi2 = t.chi2;
        } else {
            let _ = writeln!(o, "\nNo candidate passes; the selection stops.");
        }
    }
    let chosen: Vec<String> = j.chosen.iter().map(|c| format!("`{}`", c.key)).collect();
    let _ = write!(
        o,
        "\nThe joint fit ({}; figure: measured against fitted, open circles the leave-one-out \
         predictions):\n\n\
         ![joint fit](figures/joint-fit.svg)\n\n\
         | parameter | Table 4 / preset | fitted | std error | std error x sqrt(chi2/dof) |\n\
         |---|---|---|---|---|\n",
        if chosen.is_empty() {
            "friction coefficients only".to_string()
        } else {
            format!("friction coefficients and {}", chosen.join(", "))
        }
    );
    let scale = j.fit.chi2_per_dof().unwrap_or(1.0).sqrt();
    for (p, preset) in j.fit.parameters.iter().zip(&j.presets) {
        let _ = writeln!(
            o,
            "| `{}` | {:.4} | {:.4} | {} | {} |",
            p.name,
            preset,
            p.value,
            se(p.std_error),
            se(p.std_error.map(|s| s * scale)),
        );
    }
    let names: Vec<String> = j.fit.parameters.iter().map(|p| p.name.clone()).collect();
    let _ = write!(
        o,
        "\nCorrelation matrix (rows and columns in the order above):\n\n| |{}\n|---|{}\n",
        (1..=names.len())
            .map(|k| format!(" {k} |"))
            .collect::<String>(),
        "---|".repeat(names.len())
    );
    for (k, row) in j.fit.correlation.iter().enumerate() {
        let cells: String = row
            .iter()
            .map(|c| c.map_or(" - |".into(), |c| format!(" {c:+.2} |")))
            .collect();
        let _ = writeln!(o, "| {} |{cells}", k + 1);
    }
    let sv: Vec<String> = j
        .fit
        .singular_values
        .iter()
        .map(|s| format!("{s:.3e}"))
        .collect();
    let _ = writeln!(
        o,
        "\nSingular values of the scaled weighted sensitivities: {}.",
        sv.join(", ")
    );
    let _ = write!(
        o,
        "\nCross-validation (RMS of model minus measurement over the cells each fit did not see, \
         m/s). Leave-one-out refits without each cell; leave-one-barrel-out without the four \
         cells of a barrel length; leave-one-pellet-out without a pellet's six cells, whose \
         friction coefficient is then taken from a straight line in pellet mass through the \
         other pellets' fitted coefficients; the transfer checks fit two pellets (0.510 and \
         0.870 g, predicting 0.547 and 0.670 g by interpolation; 0.510 and 0.547 g, predicting \
         0.670 and 0.870 g by extrapolation) the same way.\n\n\
         | free parameters | count | fit RMS | chi2/dof | leave one out | leave one barrel out | leave one pellet out | transfer (interpolated / extrapolated) |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    cv_rows(o, "friction coefficients only", &j.base, &j.base_cv);
    let with = if j.chosen.is_empty() {
        "friction coefficients only".to_string()
    } else {
        let name = format!("with {}", chosen.join(", "));
        cv_rows(o, &name, &j.fit, &j.cv);
        name
    };
    let (sd, fw, cvw) = &j.weighted;
    cv_rows(
        o,
        &format!("{with}, weights with a {sd:.2} m/s model-error term"),
        fw,
        cvw,
    );
    let sb = extra_scatter(&j.base);
    let sj = extra_scatter(&j.fit);
    let _ = writeln!(
        o,
        "\nThe residuals scatter far beyond Table 2's standard errors: chi-squared per degree of \
         freedom is {base_dof:.0} for the friction coefficients alone and {:.0} for the joint fit. \
         Weighted with an extra cell-to-cell scatter of {sb:.2} m/s (friction only) or {sj:.2} m/s \
         (joint fit) added in quadrature to each standard error, chi-squared equals its degrees \
         of freedom: the cells differ from any of these fits by systematic amounts of that size \
         (the standard errors count only the shot-to-shot spread within a cell), which sets the \
         floor a cross-validated prediction can reach with these parameters. Weighting the rows \
         by that scatter (`airgun fit --model-sd`, the last row of the table) stops the fit from \
         trusting the cells with the smallest standard errors most. The paper's protocol \
         (section 1) predicted its 20 cells with an RMS of {:.2} m/s without cross-validation.",
        j.fit.chi2_per_dof().unwrap_or(f64::NAN),
        protocol_rms,
    );
    let _ = write!(
        o,
        "\nCells of the joint fit:\n\n\
         | barrel (m) | pellet | measured (m/s) | SE | model (m/s) | residual (m/s) | residual (SE) | leave-one-out prediction (m/s) |\n\
         |---|---|---|---|---|---|---|---|\n"
    );
    let mut order: Vec<usize> = (0..j.fit.rows.len()).collect();
    let key = |i: usize| {
        let r = &j.problem_rows[i];
        (
            r.pellet.clone(),
            (r.barrel_length.unwrap_or(0.0) * 1e6) as i64,
        )
    };
    order.sort_by_key(|&i| key(i));
    for i in order {
        let (r, m) = (&j.fit.rows[i], &j.problem_rows[i]);
        let _ = writeln!(
            o,
            "| {:.4} | {} | {:.0} | {} | {:.2} | {:+.2} | {:+.1} | {} |",
            m.barrel_length.unwrap_or(f64::NAN),
            m.pellet,
            r.measured,
            r.se,
            r.model,
            r.residual,
            r.residual / r.se,
            r.cv_model.map_or("-".into(), |v| format!("{v:.2}")),
        );
    }
}
