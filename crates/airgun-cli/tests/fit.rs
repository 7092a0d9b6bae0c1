//! `airgun fit`: a chronograph string fitted, its JSON and plot, and bad
//! data refused with a message and a non-zero exit.

use std::process::Command;

fn airgun(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_airgun"))
        .args(args)
        .output()
        .expect("run airgun")
}

fn temp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("airgun-fit-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_string_and_two_barrels_fit_with_the_documented_json() {
    let data = temp(
        "strings.csv",
        "gun,pellet,barrel_length_m,string_fps,label\n\
         rs2,jsb-0.670,0.3556,806;809;805;807;810;804;808;806;807;809,\"14 in, 10 shots\"\n\
         rs2,jsb-0.670,0.2032,766;770;768;769;767;771;765;768;769;767,8 in\n",
    );
    let plot = data.with_file_name("fit.svg");
    let out = airgun(&[
        "fit",
        "--data",
        data.to_str().unwrap(),
        "--free",
        "pellet.skirt_friction=0:1",
        "--plot",
        plot.to_str().unwrap(),
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    let p = &v["parameters"][0];
    assert_eq!(p["key"], "pellet.skirt_friction");
    assert!(p["group"].is_null());
    let mu = p["value"].as_f64().unwrap();
    assert!(mu > 0.1 && mu < 0.25, "skirt friction {mu}");
    assert!(p["std_error"].as_f64().unwrap() > 0.0);
    assert_eq!(v["correlation"][0][0].as_f64().unwrap(), 1.0);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for r in rows {
        for k in ["measured", "se", "model", "residual"] {
            assert!(r[k].as_f64().is_some(), "{k} in {r}");
        }
    }
    // 807.1 fps mean, SD sqrt(32.9 / 9) = 1.912 fps over 10 shots.
    let se = rows[0]["se"].as_f64().unwrap();
    assert!(
        (se - (32.9f64 / 9.0).sqrt() * 0.3048 / 10f64.sqrt()).abs() < 1e-9,
        "se {se}"
    );
    for k in ["rms", "chi2_per_dof", "cv_rms", "wall_time_s"] {
        assert!(v[k].as_f64().is_some(), "{k}");
    }
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.contains("<svg") && svg.contains("measured"));
}

#[test]
fn bad_data_exit_non_zero_naming_row_and_column() {
    let cases = [
        (
            "gun,pellet,velocity_m_s,sd_m_s,shots\nrs2,jsb-0.670,246,-2,10\n",
            "line 2, column `sd_m_s`",
        ),
        (
            "gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-9,246,0.2\n",
            "unknown pellet preset `jsb-9`",
        ),
        (
            "gun,pellet,set,velocity_m_s,se_m_s\nrs2,jsb-0.670,chamber.nope=1,246,0.2\n",
            "column `set`",
        ),
        (
            "gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-0.670,abc,0.2\n",
            "`abc` is not a finite number",
        ),
    ];
    for (i, (text, needle)) in cases.into_iter().enumerate() {
        let data = temp(&format!("bad{i}.csv"), text);
        let out = airgun(&[
            "fit",
            "--data",
            data.to_str().unwrap(),
            "--free",
            "pellet.skirt_friction",
        ]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "expected `{needle}` in: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let out = airgun(&[
        "fit",
        "--data",
        "/nonexistent/shots.csv",
        "--free",
        "pellet.skirt_friction",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cannot read /nonexistent/shots.csv"), "{err}");
    let out = airgun(&["fit", "--data", "validation/data/table2.csv"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("nothing to fit"));
}
