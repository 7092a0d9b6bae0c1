//! Human-readable and JSON reports of a shot.

use airgun::model::{LedgerRow, Model};
use airgun::recoil::{Hold, Recoil};
use airgun::report::spring_name;
use airgun::units::{to_fps, to_ft_lbf, to_grains, to_inches, to_psi, KPA};
use airgun::{Outcome, Setup, Shot, ShotSettings, GUN_PRESETS, PELLET_PRESETS};
use std::fmt::Write;

fn integrator_name(s: &ShotSettings) -> String {
    s.integrator.describe()
}

/// The text report.
pub fn text(
    setup: &Setup,
    model: &Model,
    settings: &ShotSettings,
    shot: &Shot,
    imperial: bool,
) -> String {
    if imperial {
        return text_imperial(setup, model, settings, shot);
    }
    let (gun, pellet) = setup.names();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{gun}, {pellet}, barrel {:.4} m",
        model.gun().barrel.length
    );
    let _ = writeln!(
        o,
        "spring: {}; integrator: {}",
        spring_name(model),
        integrator_name(settings)
    );
    let _ = writeln!(o);
    match shot.outcome {
        Outcome::MuzzleExit => {
            let _ = writeln!(
                o,
                "muzzle velocity  {:9.2} m/s   {:8.1} ft/s",
                shot.muzzle_velocity,
                to_fps(shot.muzzle_velocity)
            );
            let _ = writeln!(
                o,
                "muzzle energy    {:9.3} J     {:8.2} ft-lbf",
                shot.muzzle_energy,
                to_ft_lbf(shot.muzzle_energy)
            );
            let _ = writeln!(o, "exit time        {:9.4} ms", shot.exit_time * 1e3);
        }
        Outcome::PelletStopped => {
            let _ = writeln!(
                o,
                "the pellet stopped in the barrel after {:.4} m at t = {:.4} ms",
                shot.pellet_travel,
                shot.exit_time * 1e3
            );
        }
        Outcome::PelletNeverStarted => {
            let _ = writeln!(
                o,
                "the pellet never left the breech within {:.1} ms (breaking force not reached)",
                shot.exit_time * 1e3
            );
        }
        Outcome::TimeLimit => {
            let _ = writeln!(
                o,
                "time limit {:.1} ms reached with the pellet {:.4} m down the barrel at {:.2} m/s",
                shot.exit_time * 1e3,
                shot.pellet_travel,
                shot.muzzle_velocity
            );
        }
    }
    let _ = writeln!(o, "\nevents");
    for e in &shot.events {
        let _ = writeln!(
            o,
            "  {:9.4} ms  {}",
            e.time * 1e3,
            e.kind.as_str().replace('_', " ")
        );
    }
    let p = &shot.peaks;
    let _ = writeln!(o, "\npeaks                 pressure           temperature");
    let _ = writeln!(
        o,
        "  chamber   {:10.0} kPa at {:.4} ms   {:6.0} K at {:.4} ms",
        p.chamber_pressure.value / KPA,
        p.chamber_pressure.time * 1e3,
        p.chamber_temperature.value,
        p.chamber_temperature.time * 1e3
    );
    let _ = writeln!(
        o,
        "  breech    {:10.0} kPa at {:.4} ms   {:6.0} K at {:.4} ms",
        p.breech_pressure.value / KPA,
        p.breech_pressure.time * 1e3,
        p.breech_temperature.value,
        p.breech_temperature.time * 1e3
    );
    let _ = writeln!(o, "  port Mach {:10.3}", p.port_mach.value);
    let b = &shot.energy;
    let e0 = b.row(LedgerRow::SpringElastic).start;
    let _ = writeln!(
        o,
        "\nenergy budget (J)        start     finish       diff   fraction"
    );
    let mut last = "";
    let groups: Vec<&str> = {
        let mut g: Vec<&str> = b.rows.iter().map(|r| r.group).collect();
        g.dedup();
        g
    };
    for gname in groups {
        let mut group = (0.0, 0.0);
        for r in b.rows.iter().filter(|r| r.group == gname) {
            let label = if r.group != last { r.group } else { "" };
            last = r.group;
            let d = r.end - r.start;
            let _ = writeln!(
                o,
                "  {label:8} {:13} {:9.4} {:9.4} {:9.4} {:8.1}%",
                r.row.replace('_', " "),
                r.start,
                r.end,
                d,
                100.0 * d / e0
            );
            group.0 += r.start;
            group.1 += r.end;
        }
        let d = group.1 - group.0;
        let _ = writeln!(
            o,
            "  {:8} {:13} {:9.4} {:9.4} {:9.4} {:8.1}%",
            "",
            "total",
            group.0,
            group.1,
            d,
            100.0 * d / e0
        );
    }
    let _ = writeln!(
        o,
        "  net energy change (closure) {:+.6} J  ({:+.2e} of the initial spring energy)",
        b.closure,
        b.closure / e0
    );
    let s = &shot.stats;
    let _ = writeln!(
        o,
        "\n{} steps, {} rhs evaluations, {:.3} s wall time",
        s.steps, s.rhs_evals, s.wall_time_s
    );
    o
}

/// The text report in the bench's units: fps, ft-lbf, psi, grains and
/// inches (times in ms, temperatures in K), SI beside the headline numbers.
fn text_imperial(setup: &Setup, model: &Model, settings: &ShotSettings, shot: &Shot) -> String {
    let (gun, pellet) = setup.names();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "{gun}, {pellet} ({:.2} gr), barrel {:.2} in",
        to_grains(model.pellet().mass),
        to_inches(model.gun().barrel.length)
    );
    let _ = writeln!(
        o,
        "spring: {}; integrator: {}",
        spring_name(model),
        integrator_name(settings)
    );
    let _ = writeln!(o);
    match shot.outcome {
        Outcome::MuzzleExit => {
            let _ = writeln!(
                o,
                "muzzle velocity  {:9.1} ft/s  {:8.2} m/s",
                to_fps(shot.muzzle_velocity),
                shot.muzzle_velocity
            );
            let _ = writeln!(
                o,
                "muzzle energy    {:9.2} ft-lbf {:7.3} J",
                to_ft_lbf(shot.muzzle_energy),
                shot.muzzle_energy
            );
            let _ = writeln!(o, "exit time        {:9.4} ms", shot.exit_time * 1e3);
        }
        Outcome::PelletStopped => {
            let _ = writeln!(
                o,
                "the pellet stopped in the barrel after {:.3} in at t = {:.4} ms",
                to_inches(shot.pellet_travel),
                shot.exit_time * 1e3
            );
        }
        Outcome::PelletNeverStarted => {
            let _ = writeln!(
                o,
                "the pellet never left the breech within {:.1} ms (breaking force not reached)",
                shot.exit_time * 1e3
            );
        }
        Outcome::TimeLimit => {
            let _ = writeln!(
                o,
                "time limit {:.1} ms reached with the pellet {:.3} in down the barrel at {:.1} ft/s",
                shot.exit_time * 1e3,
                to_inches(shot.pellet_travel),
                to_fps(shot.muzzle_velocity)
            );
        }
    }
    let _ = writeln!(o, "\nevents");
    for e in &shot.events {
        let _ = writeln!(
            o,
            "  {:9.4} ms  {}",
            e.time * 1e3,
            e.kind.as_str().replace('_', " ")
        );
    }
    let p = &shot.peaks;
    let _ = writeln!(o, "\npeaks                 pressure           temperature");
    for (name, pr, te) in [
        ("chamber", p.chamber_pressure, p.chamber_temperature),
        ("breech", p.breech_pressure, p.breech_temperature),
    ] {
        let _ = writeln!(
            o,
            "  {name:9} {:10.0} psi at {:.4} ms   {:6.0} K at {:.4} ms",
            to_psi(pr.value),
            pr.time * 1e3,
            te.value,
            te.time * 1e3
        );
    }
    let _ = writeln!(o, "  port Mach {:10.3}", p.port_mach.value);
    let b = &shot.energy;
    let e0 = b.row(LedgerRow::SpringElastic).start;
    let _ = writeln!(
        o,
        "\nenergy budget (ft-lbf)   start     finish       diff   fraction"
    );
    let mut last = "";
    for r in &b.rows {
        let label = if r.group != last { r.group } else { "" };
        last = r.group;
        let d = r.end - r.start;
        let _ = writeln!(
            o,
            "  {label:8} {:13} {:9.4} {:9.4} {:9.4} {:8.1}%",
            r.row.replace('_', " "),
            to_ft_lbf(r.start),
            to_ft_lbf(r.end),
            to_ft_lbf(d),
            100.0 * d / e0
        );
    }
    let _ = writeln!(
        o,
        "  net energy change (closure) {:+.6} ft-lbf  ({:+.2e} of the initial spring energy)",
        to_ft_lbf(b.closure),
        b.closure / e0
    );
    let s = &shot.stats;
    let _ = writeln!(
        o,
        "\n{} steps, {} rhs evaluations, {:.3} s wall time",
        s.steps, s.rhs_evals, s.wall_time_s
    );
    o
}

/// The spring-stress lines of the text report (wire springs), with a
/// warning when the spring would take a set.
pub fn stress_text(model: &Model) -> String {
    let Some(st) = airgun::report::spring_stress(model) else {
        return String::new();
    };
    let mpa = |p: f64| p / 1e6;
    let mut o = format!(
        "\nspring stress at full cock {:.0} MPa (force {:.0} N, Wahl factor {:.3}, index {:.2}); \
         music wire of this diameter: S_ut {:.0} MPa, limits {:.0} MPa (45%) and {:.0} MPa set-removed (65%)\n",
        mpa(st.stress),
        st.force,
        st.wahl_factor,
        st.index,
        mpa(st.tensile_strength),
        mpa(st.limit),
        mpa(st.limit_set_removed)
    );
    if st.stress > st.limit_set_removed {
        o += "warning: the spring is stressed beyond the set-removed limit: it will take a set (shorten) in its first shots\n";
    } else if st.stress > st.limit {
        o += "warning: the spring is stressed beyond 45% of S_ut: it takes a set unless it was set-removed\n";
    }
    o
}

/// The impulses worth reporting: at least a thousandth of the largest.
fn major_impulses(r: &Recoil) -> Vec<(f64, f64)> {
    let max = r.impulses.iter().map(|i| i.1.abs()).fold(0.0, f64::max);
    r.impulses
        .iter()
        .copied()
        .filter(|i| i.1.abs() >= 1e-3 * max && max > 0.0)
        .collect()
}

/// The recoil section of the text report.
pub fn recoil_text(r: &Recoil, h: &Hold) -> String {
    let mut o = String::new();
    let held = if h.stiffness == 0.0 && h.damping == 0.0 {
        "free".to_string()
    } else {
        format!("held by {} N/m and {} N s/m", h.stiffness, h.damping)
    };
    let _ = writeln!(
        o,
        "\nrecoil (gun {} kg, {held}; forward positive)",
        h.gun_mass
    );
    let e = &r.at_end;
    let _ = writeln!(
        o,
        "  at the end     {:+9.4} m/s   {:+8.3} mm at {:.4} ms",
        e.v,
        e.x * 1e3,
        e.t * 1e3
    );
    let (xmin, tmin) = r
        .samples
        .iter()
        .map(|s| (s.x, s.t))
        .fold((0.0, 0.0), |a, b| if b.0 < a.0 { b } else { a });
    let _ = writeln!(
        o,
        "  furthest back  {:+8.3} mm at {:.4} ms",
        xmin * 1e3,
        tmin * 1e3
    );
    let _ = writeln!(
        o,
        "  peak acceleration {:+.1} m/s^2 at {:.4} ms (between events)",
        r.peak_acceleration.value,
        r.peak_acceleration.time * 1e3
    );
    for (t, j) in major_impulses(r) {
        let _ = writeln!(o, "  impulse {:+.4} N s at {:.4} ms", j, t * 1e3);
    }
    if h.stiffness == 0.0 && h.damping == 0.0 {
        let _ = writeln!(
            o,
            "  momentum check {:.1e} (gun momentum from the parts' momentum against their integrated force)",
            r.momentum_error
        );
    }
    o
}

/// The recoil as JSON (SI).
pub fn recoil_json(r: &Recoil, h: &Hold) -> serde_json::Value {
    serde_json::json!({
        "gun_mass_kg": h.gun_mass,
        "hold_stiffness_n_per_m": h.stiffness,
        "hold_damping_n_s_per_m": h.damping,
        "end": {"time": r.at_end.t, "velocity": r.at_end.v, "displacement": r.at_end.x},
        "peak_acceleration": {"value": r.peak_acceleration.value, "time": r.peak_acceleration.time},
        "impulses": major_impulses(r).iter().map(|(t, j)| serde_json::json!({"time": t, "impulse": j})).collect::<Vec<_>>(),
        "momentum_error": r.momentum_error,
    })
}

/// The gun's velocity and displacement against time, SVG and PNG.
pub fn recoil_figures(stem: &std::path::Path, r: &Recoil) -> anyhow::Result<()> {
    use airgun_plot::{line_figure, Axis, Chart};
    let name = stem
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    for (suffix, title, y_label, f) in [
        (
            "velocity",
            "Gun velocity",
            "velocity (m/s)",
            (|s: &airgun::recoil::GunState| s.v) as fn(&airgun::recoil::GunState) -> f64,
        ),
        (
            "displacement",
            "Gun displacement",
            "displacement (mm)",
            |s| s.x * 1e3,
        ),
    ] {
        let series = vec![(
            "gun".to_string(),
            0,
            r.samples.iter().map(|s| (s.t * 1e3, f(s))).collect(),
        )];
        let chart = Chart {
            title,
            x_label: "time (ms)",
            y_label,
            x_axis: Axis::Linear,
            y_axis: Axis::Linear,
            series: &series,
        };
        line_figure(&stem.with_file_name(format!("{name}-{suffix}")), &chart)?;
    }
    Ok(())
}

/// List the presets.
pub fn presets() {
    println!("guns:");
    for (name, _) in GUN_PRESETS {
        println!("  {name}");
    }
    println!("pellets:");
    for (name, _) in PELLET_PRESETS {
        println!("  {name}");
    }
}
