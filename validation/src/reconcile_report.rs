//! Section 7 of `REPORT.md`: the reconciliation with the paper.

use crate::data::{stated, table6};
use crate::reconcile::{Distance, Reconciliation, TRIPLES_AMONG};
use crate::Calibration;
use std::fmt::Write;

/// A reading reproduces Table 2 if its RMS with Table 4's coefficients is
/// within this of the measurement's own scatter about the best joint fit
/// (m/s; section 6 finds about 3.4-3.8 m/s).
pub const TABLE2_AGREEMENT: f64 = 4.0;
/// Peaks agree if within this fraction of the paper's stated values.
pub const PEAK_AGREEMENT: f64 = 0.05;

/// Velocity implied by Table 6's pellet kinetic energy, m/s.
fn table6_velocity() -> f64 {
    let ke = table6()
        .into_iter()
        .find(|r| r.group == "pellet" && r.row == "linear_ke")
        .expect("Table 6 has the pellet's kinetic energy")
        .finish;
    (2.0 * ke / 0.670e-3).sqrt()
}

fn header(o: &mut String) {
    let _ = write!(
        o,
        "| reading | Table 2 RMS (m/s) | bias (m/s) | benchmark (m/s) | Table 6 RMS (J) | worst Table 6 row (J) | chamber peak (kPa, K) | breech peak (kPa, K) | FE - mass-corrected (J) |\n\
         |---|---|---|---|---|---|---|---|---|\n"
    );
}

fn row(o: &mut String, d: &Distance) {
    let _ = writeln!(
        o,
        "| {} | {:.2} | {:+.2} | {:.2} | {:.2} | {} {} {:+.2} | {:.0}, {:.0} | {:.0}, {:.0} | {:+.2} |",
        d.name,
        d.table2_rms,
        d.table2_bias,
        d.velocity,
        d.table6_rms,
        d.table6_worst.0,
        d.table6_worst.1,
        d.table6_worst.2,
        d.peaks[0] / 1e3,
        d.peaks[1],
        d.peaks[2] / 1e3,
        d.peaks[3],
        d.fe_minus_mass_corrected,
    );
}

fn peaks_agree(d: &Distance) -> bool {
    let s = stated();
    let paper = [
        s.peak_chamber_pressure_pa,
        s.peak_chamber_temperature_k,
        s.peak_breech_pressure_pa,
        s.peak_breech_temperature_k,
    ];
    d.peaks
        .iter()
        .zip(paper)
        .all(|(m, p)| ((m - p) / p).abs() <= PEAK_AGREEMENT)
}

/// Write section 7.
pub fn reconcile_section(o: &mut String, r: &Reconciliation, calibrations: &[Calibration]) {
    let paper_reading = calibrations
        .iter()
        .find(|c| c.variant.name == crate::PAPER_READING);
    let s = stated();
    let _ = write!(
        o,
        "\n## 7. Reconciliation with the paper\n\n\
         Why do the paper's Table 4 coefficients reproduce its measurements and its Table 6 in the \
         paper's code but not here? Each reading below is one a careful implementer could make \
         differently; every one is fired with the presets' Table 4 coefficients, unrecalibrated. \
         The distance to the paper is measured by the Table 2 RMS and mean (bias) over all 24 \
         cells, the benchmark velocity (Table 6's pellet kinetic energy implies {:.1} m/s; the \
         measurement is 246 m/s), the RMS over Table 6's 17 finish values and its worst row, the \
         peaks (paper: chamber {:.0} kPa and {:.0} K, breech {:.0} kPa and {:.0} K), and the FE \
         minus mass-corrected muzzle energy (paper: about {:+.0} J). {} readings and combinations \
         were tried: each reading alone, every pair that sets different keys, and every triple \
         of the {TRIPLES_AMONG} best single readings.\n\n\
         Single readings:\n\n",
        table6_velocity(),
        s.peak_chamber_pressure_pa / 1e3,
        s.peak_chamber_temperature_k,
        s.peak_breech_pressure_pa / 1e3,
        s.peak_breech_temperature_k,
        s.fe_minus_mass_corrected_energy_j,
        r.tried,
    );
    header(o);
    for d in &r.distances {
        row(o, d);
    }
    let _ = writeln!(o, "\nWhat each reading changes:\n");
    for d in &r.distances[1..] {
        let _ = writeln!(o, "* **{}**: {}", d.name, d.description);
    }
    let _ = write!(o, "\nThe ten closest combinations by Table 2 RMS:\n\n");
    header(o);
    for d in r.combined.iter().take(10) {
        row(o, d);
    }
    for (name, e) in &r.failed {
        let _ = writeln!(
            o,
            "\nNot measured: **{name}**, whose shot the integrator could not finish ({}).",
            e.split(": step size").next().unwrap_or(e)
        );
    }
    let reference = &r.distances[0];
    let best = &r.combined[0];
    let _ = write!(
        o,
        "\nTable 6 row by row (finish values, J) for the reference and the closest combination:\n\n\
         | component | row | paper | reference | {} |\n|---|---|---|---|---|\n",
        best.name
    );
    for (k, p) in table6().iter().enumerate() {
        let _ = writeln!(
            o,
            "| {} | {} | {:.2} | {:.2} | {:.2} |",
            p.group,
            p.row.replace('_', " "),
            p.finish,
            p.finish + reference.table6_diffs[k],
            p.finish + best.table6_diffs[k],
        );
    }
    let _ = write!(
        o,
        "\nWhat a single quantity would have to be for Table 4's coefficients to reproduce \
         Table 2 (each fitted alone over the 24 cells by `airgun fit`):\n\n\
         | key | reference | needed | std error | Table 2 RMS (m/s) | smooth |\n|---|---|---|---|---|---|\n"
    );
    for n in &r.needed {
        let _ = writeln!(
            o,
            "| `{}` | {} | {:.4} | {} | {:.2} | {} |",
            n.key,
            n.reference,
            n.value,
            n.std_error
                .map_or("undetermined".into(), |s| format!("{s:.2e}")),
            n.rms,
            if n.smooth { "yes" } else { "**no**" },
        );
    }
    let reproduces = best.table2_rms <= TABLE2_AGREEMENT;
    let find = |name: &str| r.combined.iter().find(|d| d.name == name);
    let impact_row = table6()
        .iter()
        .position(|p| p.group == "piston" && p.row == "impact")
        .expect("Table 6 books the impact");
    let paper_impact = table6()[impact_row].finish;
    let _ = write!(o, "\n**Conclusion.** ");
    if reproduces {
        let _ = write!(
            o,
            "With the readings **{}** the paper's own Table 4 coefficients reproduce Table 2 \
             (RMS {:.2} m/s, bias {:+.2} m/s, against {:.2} and {:+.2} m/s for the reference \
             choices) and the benchmark velocity ({:.2} m/s), and the FE spring gives {:+.2} J \
             against the mass-corrected one (paper about {:+.0} J; reference {:+.2} J). This is \
             the closest reading of the paper's code among those tried, judged by Table 2. ",
            best.name,
            best.table2_rms,
            best.table2_bias,
            reference.table2_rms,
            reference.table2_bias,
            best.velocity,
            best.fe_minus_mass_corrected,
            s.fe_minus_mass_corrected_energy_j,
            reference.fe_minus_mass_corrected,
        );
        if let (Some(a), Some(b)) = (
            find("channel-neglected + no-spacers"),
            find("no-cavity-volume + no-spacers"),
        ) {
            let _ = write!(
                o,
                "The change has two halves that pull opposite ways: less dead volume at the end \
                 of the stroke (the channel or the seal cavity not counted: {:.2} and {:.2} m/s \
                 with the other half) passes more of the compression's energy to the pellet, and a \
                 weaker spring (the spacer not in the precompression: {:.2} J of initial elastic \
                 energy against Table 6's {:.2} J) supplies less; either half alone leaves Table 2 \
                 {:.2} m/s (channel neglected) or {:.2} m/s (no spacer) away. ",
                a.table2_rms,
                b.table2_rms,
                a.spring_start,
                table6()[0].start,
                r.distances
                    .iter()
                    .find(|d| d.name == "channel-neglected")
                    .map_or(f64::NAN, |d| d.table2_rms),
                r.distances
                    .iter()
                    .find(|d| d.name == "no-spacers")
                    .map_or(f64::NAN, |d| d.table2_rms),
            );
        }
    } else {
        let _ = write!(
            o,
            "No reading or combination tried brings Table 2 with Table 4's coefficients within \
             {TABLE2_AGREEMENT} m/s (the closest: **{}**, {:.2} m/s). ",
            best.name, best.table2_rms
        );
    }
    if let Some(c) = paper_reading {
        let rows: Vec<String> = c
            .fits
            .iter()
            .map(|f| {
                format!(
                    "{:.4} for {:.3} g (Table 4: {:.3}, {:+.1}%)",
                    f.coefficient,
                    f.mass_g,
                    f.paper_coefficient,
                    100.0 * (f.coefficient / f.paper_coefficient - 1.0)
                )
            })
            .collect();
        let _ = write!(
            o,
            "Calibrated by the paper's own protocol (section 5, variant `{}`: {}), the skirt \
             friction coefficients come out as {}, and the other barrels are predicted with an \
             RMS of {:.2} m/s (reference: {:.2}). ",
            c.variant.name,
            c.variant.description,
            rows.join("; "),
            c.rms(),
            calibrations[0].rms(),
        );
    }
    if peaks_agree(best) && best.table6_rms < 1.0 {
        let _ = writeln!(o, "It also matches the peaks and Table 6.");
    } else {
        let _ = writeln!(
            o,
            "It does not reproduce the rest of the paper's results, so none of the tried \
             readings is the paper's code as a whole: the peaks are {:.0} kPa and {:.0} kPa \
             (chamber, breech; paper {:.0} and {:.0}), Table 6 is still {:.2} J RMS away (the \
             reference: {:.2} J), and its worst row is {} {} ({:+.2} J: the piston {} the \
             chamber end, where the paper books {:.2} J of impact), and its spring starts with \
             {:.2} J where Table 6 (and the reference) have {:.2} J. What would reproduce Table 2, \
             the initial spring energy, the peaks and the impact together is not among these \
             readings.",
            best.peaks[0] / 1e3,
            best.peaks[2] / 1e3,
            s.peak_chamber_pressure_pa / 1e3,
            s.peak_breech_pressure_pa / 1e3,
            best.table6_rms,
            reference.table6_rms,
            best.table6_worst.0,
            best.table6_worst.1,
            best.table6_worst.2,
            if best.table6_diffs[impact_row] + paper_impact < 0.01 {
                "never reaches"
            } else {
                "barely reaches"
            },
            paper_impact,
            best.spring_start,
            table6()[0].start,
        );
    }
}
