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

/// The units of the text report: SI (m/s, J, kPa, m) with fps and ft-lbf
/// beside the headline numbers, or the bench's (fps, ft-lbf, psi, grains,
/// inches) with SI beside them. Times are in ms and temperatures in K in both.
struct Units {
    imperial: bool,
}

impl Units {
    /// A length (pellet travel).
    fn length(&self, m: f64) -> String {
        if self.imperial {
            format!("{:.3} in", to_inches(m))
        } else {
            format!("{m:.4} m")
        }
    }

    /// A speed (of a pellet still in the barrel).
    fn speed(&self, v: f64) -> String {
        if self.imperial {
            format!("{:.1} ft/s", to_fps(v))
        } else {
            format!("{v:.2} m/s")
        }
    }

    /// A pressure and its unit.
    fn pressure(&self, p: f64) -> (f64, &'static str) {
        if self.imperial {
            (to_psi(p), "psi")
        } else {
            (p / KPA, "kPa")
        }
    }

    /// An energy in the budget's unit.
    fn energy(&self, e: f64) -> f64 {
        if self.imperial {
            to_ft_lbf(e)
        } else {
            e
        }
    }

    fn energy_unit(&self) -> &'static str {
        if self.imperial {
            "ft-lbf"
        } else {
            "J"
        }
    }
}

/// The text report, in SI or, with `imperial`, in the bench's units.
pub fn text(
    setup: &Setup,
    model: &Model,
    settings: &ShotSettings,
    shot: &Shot,
    imperial: bool,
) -> String {
    let u = Units { imperial };
    let (gun, pellet) = setup.names();
    let mut o = String::new();
    let barrel = model.gun().barrel.length;
    let _ = if imperial {
        writeln!(
            o,
            "{gun}, {pellet} ({:.2} gr), barrel {:.2} in",
            to_grains(model.pellet().mass),
            to_inches(barrel)
        )
    } else {
        writeln!(o, "{gun}, {pellet}, barrel {barrel:.4} m")
    };
    let _ = writeln!(
        o,
        "spring: {}; integrator: {}",
        spring_name(model),
        integrator_name(settings)
    );
    if shot.flow_regularisation != airgun::model::DEFAULT_FLOW_REGULARISATION {
        let _ = writeln!(
            o,
            "port law regularised over a relative pressure difference of {:.0e}{}",
            shot.flow_regularisation,
            if model.options().flow_regularisation.is_none() {
                " (a tenth of rtol, at most 1e-3; --set model.flow_regularisation=1e-6 pins it)"
            } else {
                ""
            }
        );
    }
    let _ = writeln!(o);
    let (v, e) = (shot.muzzle_velocity, shot.muzzle_energy);
    match shot.outcome {
        Outcome::MuzzleExit if imperial => {
            let _ = writeln!(o, "muzzle velocity  {:9.1} ft/s  {v:8.2} m/s", to_fps(v));
            let _ = writeln!(o, "muzzle energy    {:9.2} ft-lbf {e:7.3} J", to_ft_lbf(e));
            let _ = writeln!(o, "exit time        {:9.4} ms", shot.exit_time * 1e3);
        }
        Outcome::MuzzleExit => {
            let _ = writeln!(o, "muzzle velocity  {v:9.2} m/s   {:8.1} ft/s", to_fps(v));
            let _ = writeln!(
                o,
                "muzzle energy    {e:9.3} J     {:8.2} ft-lbf",
                to_ft_lbf(e)
            );
            let _ = writeln!(o, "exit time        {:9.4} ms", shot.exit_time * 1e3);
        }
        Outcome::PelletStopped => {
            let _ = writeln!(
                o,
                "the pellet stopped in the barrel after {} at t = {:.4} ms",
                u.length(shot.pellet_travel),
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
                "time limit {:.1} ms reached with the pellet {} down the barrel at {}",
                shot.exit_time * 1e3,
                u.length(shot.pellet_travel),
                u.speed(v)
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
        let (value, unit) = u.pressure(pr.value);
        let _ = writeln!(
            o,
            "  {name:9} {value:10.0} {unit} at {:.4} ms   {:6.0} K at {:.4} ms",
            pr.time * 1e3,
            te.value,
            te.time * 1e3
        );
    }
    let _ = writeln!(o, "  port Mach {:10.3}", p.port_mach.value);
    budget(&mut o, &shot.energy, &u);
    let s = &shot.stats;
    let _ = writeln!(
        o,
        "\n{} steps, {} rhs evaluations, {:.3} s wall time",
        s.steps, s.rhs_evals, s.wall_time_s
    );
    if s.projections > 0 {
        let _ = writeln!(
            o,
            "{} step ends with a nearly empty gas volume projected to a trace of gas (MODEL.md choice 18)",
            s.projections
        );
    }
    if s.switches > 0 {
        let _ = writeln!(
            o,
            "{} of the steps by the native NDF ({} change{} of method: to the NDF where the explicit step was held by stability, back where it was not)",
            s.stiff_steps,
            s.switches,
            if s.switches == 1 { "" } else { "s" }
        );
    }
    o
}

/// The energy budget: every row (start, end, change, change as a fraction
/// of the initial spring energy); in SI with each group's total.
fn budget(o: &mut String, b: &airgun::Budget, u: &Units) {
    let e0 = b.row(LedgerRow::SpringElastic).start;
    let head = format!("energy budget ({})", u.energy_unit());
    let _ = writeln!(o, "\n{head:<25}start     finish       diff   fraction");
    let line = |o: &mut String, label: &str, row: &str, start: f64, end: f64| {
        let d = end - start;
        let _ = writeln!(
            o,
            "  {label:8} {row:13} {:9.4} {:9.4} {:9.4} {:8.1}%",
            u.energy(start),
            u.energy(end),
            u.energy(d),
            100.0 * d / e0
        );
    };
    let mut groups: Vec<&str> = b.rows.iter().map(|r| r.group).collect();
    groups.dedup();
    for gname in groups {
        let mut total = (0.0, 0.0);
        let mut label = gname;
        for r in b.rows.iter().filter(|r| r.group == gname) {
            line(o, label, &r.row.replace('_', " "), r.start, r.end);
            label = "";
            total = (total.0 + r.start, total.1 + r.end);
        }
        if !u.imperial {
            line(o, "", "total", total.0, total.1);
        }
    }
    let _ = writeln!(
        o,
        "  net energy change (closure) {:+.6} {}  ({:+.2e} of the initial spring energy)",
        u.energy(b.closure),
        u.energy_unit(),
        b.closure / e0
    );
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
    use airgun_plot::{line_figure, Chart};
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
        let chart = Chart::over_time(title, y_label, &series);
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
