//! The `airgun` binary: benchmark output, JSON shape and exit codes.

use std::process::Command;

fn airgun(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_airgun"))
        .args(args)
        .output()
        .expect("run airgun")
}

#[test]
fn json_shot_has_the_documented_fields() {
    let out = airgun(&["shot", "--json", "--elements", "10"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let mv = v["muzzle_velocity"].as_f64().unwrap();
    assert!(mv > 150.0 && mv < 300.0, "muzzle velocity {mv}");
    assert!(v["exit_time"].as_f64().unwrap() > 0.0);
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.first().unwrap()["kind"], "pellet_start");
    assert_eq!(events.last().unwrap()["kind"], "muzzle_exit");
    assert!(events.iter().all(|e| e["time"].as_f64().is_some()));
    assert!(v["peaks"]["chamber_pressure"]["value"].as_f64().unwrap() > 1e7);
    assert!(v["peaks"]["breech_temperature"]["value"].as_f64().unwrap() > 1000.0);
    let rows = v["energy"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 17);
    assert!(v["energy"]["closure"].as_f64().unwrap().abs() < 0.05);
    assert!(v["stats"]["steps"].as_u64().unwrap() > 100);
    assert!(v["stats"]["jacobian_evals"].as_u64().unwrap() > 0);
    assert!(v["stats"]["wall_time_s"].as_f64().is_some());
}

#[test]
fn a_switching_integrator_reports_its_share_of_stiff_steps() {
    let out = airgun(&["shot", "--integrator", "tsit45-ndf", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let (steps, stiff) = (&v["stats"]["steps"], &v["stats"]["stiff_steps"]);
    let (steps, stiff) = (steps.as_u64().unwrap(), stiff.as_u64().unwrap());
    assert!(stiff > 0 && stiff < steps, "{stiff} of {steps}");
    assert!(v["stats"]["switches"].as_u64().unwrap() >= 1);
    let text = airgun(&["shot", "--integrator", "tsit45-ndf"]);
    let s = String::from_utf8(text.stdout).unwrap();
    assert!(
        s.contains(&format!("{stiff} of the steps by the native NDF")),
        "{s}"
    );
    // Every other method leaves them 0 and says nothing.
    let plain = String::from_utf8(airgun(&["shot"]).stdout).unwrap();
    assert!(!plain.contains("native NDF ("), "{plain}");
}

#[test]
fn text_shot_reports_velocity_timeline_peaks_and_budget() {
    let out = airgun(&["shot", "--barrel-length", "0.2032"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "muzzle velocity",
        "ft/s",
        "ft-lbf",
        "pellet start",
        "chamber",
        "closure",
        "barrel 0.2032 m",
    ] {
        assert!(s.contains(needle), "missing `{needle}` in\n{s}");
    }
}

#[test]
fn bad_input_exits_non_zero_with_a_clear_message() {
    for (args, needle) in [
        (
            vec!["shot", "--set", "chamber.port_diameter_mm=30"],
            "chamber.port_diameter_mm = 30",
        ),
        (vec!["shot", "--set", "nonsense"], "expected KEY=VALUE"),
        (vec!["shot", "--gun", "nope"], "unknown gun preset"),
        (vec!["shot", "--integrator", "euler", "--dt=-1"], "dt = -1"),
        (vec!["shot", "--rtol=-1"], "rtol = -1"),
        (vec!["sweep"], "nothing to sweep"),
        (
            vec!["sweep", "--range", "chamber.port_diameter_mm=1:2"],
            "START:STOP:COUNT",
        ),
        (
            vec!["shot", "--integrator", "euler", "--dt", "1e-5"],
            "(with --dt 1e-6 it fires: muzzle velocity",
        ),
        (vec!["shot", "--elements", "0"], "model.elements = 0"),
        (
            vec!["shot", "--pellet", "/nonexistent/p.toml"],
            "cannot read",
        ),
        (
            vec!["campaign", "--small", "--tolerances", "2"],
            "--tolerances: 2 is not a tolerance",
        ),
        (
            vec!["campaign", "--small", "--step-limit", "0"],
            "--step-limit: 0 steps",
        ),
    ] {
        let out = airgun(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks `{needle}`: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn a_pellet_that_never_starts_ends_cleanly() {
    let out = airgun(&[
        "shot",
        "--json",
        "--dt",
        "1e-7",
        "--t-end",
        "0.02",
        "--set",
        "pellet.breaking_force_kgf=1000",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "pellet_never_started");
}

#[test]
fn a_pellet_that_stops_in_the_barrel_ends_cleanly() {
    let out = airgun(&[
        "shot",
        "--json",
        "--dt",
        "1e-7",
        "--barrel-length",
        "2",
        "--elements",
        "5",
        "--set",
        "pellet.elastic_friction_kgf=1.5",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["outcome"], "pellet_stopped");
    assert_eq!(
        v["events"].as_array().unwrap().last().unwrap()["kind"],
        "pellet_stop"
    );
}

#[test]
fn traces_are_written_as_csv_and_json_with_stable_columns() {
    let dir = std::env::temp_dir().join(format!("airgun-trace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("t.csv");
    let out = airgun(&[
        "shot",
        "--elements",
        "3",
        "--trace",
        csv.to_str().unwrap(),
        "--trace-state",
    ]);
    assert!(out.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    for col in [
        "t_s",
        "chamber_pressure_pa",
        "port_mach",
        "energy_pellet_linear_ke_j",
        "x_3_m",
        "q_impact_j",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    assert!(text
        .lines()
        .skip(1)
        .all(|l| l.split(',').count() == header.len()));
    let json = dir.join("t.json");
    let out = airgun(&["shot", "--elements", "3", "--trace", json.to_str().unwrap()]);
    assert!(out.status.success());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let last = v.as_array().unwrap().last().unwrap();
    assert!(last["pellet_travel_m"].as_f64().unwrap() > 0.35);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn init_writes_templates_that_fire_and_refuses_to_overwrite() {
    let dir = std::env::temp_dir().join(format!("airgun-init-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (g, p) = (dir.join("gun.toml"), dir.join("pellet.toml"));
    let (gs, ps) = (g.to_str().unwrap(), p.to_str().unwrap());
    assert!(airgun(&["init", "--gun", gs, "--pellet", ps])
        .status
        .success());
    let again = airgun(&["init", "--gun", gs, "--pellet", ps]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("use --force"));
    let shot = airgun(&["shot", "--gun", gs, "--pellet", ps, "--json"]);
    assert!(shot.status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sweep_json_names_outcomes_as_shot_json_does() {
    let out = airgun(&[
        "sweep",
        "--json",
        "--elements",
        "8",
        "--range",
        "barrel.length_m=0.2:0.3:2",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("\"muzzle_exit\""), "{text}");
    assert!(!text.contains("MuzzleExit"), "{text}");
}

/// `--full-newton` keeps the spring in every Newton matrix of the NDF: the
/// same shot to well within the tolerance's accuracy (both within 1e-6 of the
/// converged 213.16916 m/s; measured 4.7e-7 and 2.7e-7), in a different
/// number of Newton iterations, and the description says which.
#[test]
fn full_newton_gives_the_same_benchmark_shot() {
    let shot = |extra: &[&str]| {
        let mut args = vec!["shot", "--json"];
        args.extend_from_slice(extra);
        let out = airgun(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("one JSON object")
    };
    let (partial, full) = (shot(&[]), shot(&["--full-newton"]));
    let converged = 213.1691575;
    for v in [&partial, &full] {
        let mv = v["muzzle_velocity"].as_f64().unwrap();
        assert!(((mv - converged) / converged).abs() < 1e-6, "{mv}");
    }
    assert_ne!(
        partial["stats"]["newton_iterations"],
        full["stats"]["newton_iterations"]
    );
    assert!(full["integrator"]
        .as_str()
        .unwrap()
        .ends_with("full Newton matrix"));
    assert!(!partial["integrator"].as_str().unwrap().contains("full"));
}

#[test]
fn imperial_report_and_bench_unit_keys_agree_with_si() {
    let si = airgun(&["shot", "--json", "--elements", "10"]);
    let bench = airgun(&[
        "shot",
        "--json",
        "--elements",
        "10",
        "--set",
        "barrel.length_in=14",
        "--set",
        "pellet.mass_gr=10.3397",
    ]);
    assert!(
        bench.status.success(),
        "{}",
        String::from_utf8_lossy(&bench.stderr)
    );
    let v = |o: &std::process::Output| -> f64 {
        let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        j["muzzle_velocity"].as_f64().unwrap()
    };
    // 14 in is the 0.3556 m barrel; 10.3397 gr is 0.67000 g to 5 digits.
    assert!((v(&si) / v(&bench) - 1.0).abs() < 1e-4);
    let out = airgun(&["shot", "--elements", "10", "--units", "imperial"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    for needle in [
        "10.34 gr",
        "barrel 14.00 in",
        "ft/s",
        "ft-lbf",
        "psi at",
        "energy budget (ft-lbf)",
    ] {
        assert!(text.contains(needle), "{needle} missing from\n{text}");
    }
    let twice = airgun(&[
        "shot",
        "--set",
        "barrel.length_in=14",
        "--set",
        "barrel.length_m=0.3",
    ]);
    // The later override replaces the earlier one (the same quantity).
    assert!(
        twice.status.success(),
        "{}",
        String::from_utf8_lossy(&twice.stderr)
    );
}

#[test]
fn compare_writes_its_table_and_figures_for_three_variants() {
    let dir = std::env::temp_dir().join(format!("airgun-compare-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = airgun(&[
        "compare",
        "--elements",
        "10",
        "3.0 mm: chamber.port_diameter_mm=3.0",
        "3.4 mm: chamber.port_diameter_mm=3.4",
        "4.0 mm: chamber.port_diameter_mm=4.0 pellet=jsb-0.547",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let head = text.lines().next().unwrap();
    for col in ["3.0 mm", "3.4 mm", "4.0 mm", "3.4 mm - A", "4.0 mm - A"] {
        assert!(head.contains(col), "{col} missing from {head}");
    }
    // The velocity row: three values and two differences that are their
    // differences from the first.
    let row: Vec<f64> = text
        .lines()
        .find(|l| l.starts_with("muzzle velocity"))
        .unwrap()
        .split_whitespace()
        .skip(3)
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(row.len(), 5);
    assert!((row[3] - (row[1] - row[0])).abs() < 1e-3 * row[0].abs());
    // A wider port is slower here; the lighter pellet of the third faster.
    assert!(row[0] > row[1] && row[2] > row[1], "{row:?}");
    let md = std::fs::read_to_string(dir.join("compare.md")).unwrap();
    assert!(md.contains("pellet `jsb-0.547`") && md.contains("muzzle velocity"));
    for stem in [
        "compare-chamber-pressure",
        "compare-pellet-velocity",
        "compare-gas-energy",
    ] {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{stem}.{ext}"));
            let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
            assert!(len > 1000, "{} is {len} bytes", p.display());
        }
    }
    let one = airgun(&["compare", "only one"]);
    assert!(!one.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn recoil_is_reported_in_text_json_trace_and_figures() {
    let dir = std::env::temp_dir().join(format!("airgun-recoil-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let trace = dir.join("cycle.csv");
    let stem = dir.join("recoil");
    let out = airgun(&[
        "shot",
        "--elements",
        "10",
        "--gun-mass-kg",
        "3.5",
        "--trace",
        trace.to_str().unwrap(),
        "--trace-interval",
        "1e-6",
        "--recoil-figure",
        stem.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("recoil (gun 3.5 kg, free"), "{text}");
    assert!(
        text.contains("impulse +") && text.contains("momentum check"),
        "{text}"
    );
    let csv = std::fs::read_to_string(&trace).unwrap();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .ends_with("gun_displacement_m,gun_velocity_m_s,gun_acceleration_m_s2"));
    for f in [
        "recoil-velocity.svg",
        "recoil-velocity.png",
        "recoil-displacement.svg",
    ] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
    let json = airgun(&["shot", "--json", "--elements", "10", "--gun-mass-kg", "3.5"]);
    let v: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let err = v["recoil"]["momentum_error"].as_f64().unwrap();
    assert!(err < 1e-3, "momentum check {err}");
    assert!(v["recoil"]["end"]["velocity"].as_f64().unwrap().is_finite());
    let bad = airgun(&["shot", "--gun-mass-kg=-1"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("gun mass (kg) = -1 is out of range"));
    let _ = std::fs::remove_dir_all(&dir);
}
