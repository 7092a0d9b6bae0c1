//! The fit against data the model itself generated: noise-free data give
//! back the parameters, noisy data give standard errors that match the
//! spread of refits, and a parameter the data cannot see is reported as such.

use airgun_fit::{data, fit, FitOptions, FitSettings, FreeSpec, MeasuredShot, Problem};

const CONFIGS: &str = "gun,pellet,barrel_length_m,velocity_m_s,se_m_s\n\
    rs2,jsb-0.547,0.1270,200,0.5\n\
    rs2,jsb-0.547,0.3556,200,0.5\n\
    rs2,jsb-0.870,0.1270,200,0.5\n\
    rs2,jsb-0.870,0.3556,200,0.5\n";

fn rows(text: &str) -> Vec<MeasuredShot> {
    data::parse("synthetic.csv", text).unwrap()
}

/// The rows with their velocities replaced by the model's at `x`, plus `noise[i]`.
fn synthetic(
    rows: Vec<MeasuredShot>,
    specs: &[FreeSpec],
    x: &[f64],
    noise: &[f64],
) -> Vec<MeasuredShot> {
    let p = Problem::new(rows, specs, FitSettings::default()).unwrap();
    let mut out = p.rows.clone();
    for (i, r) in out.iter_mut().enumerate() {
        r.velocity = p.velocity(i, x).unwrap() + noise.get(i).copied().unwrap_or(0.0);
    }
    out
}

#[test]
fn noise_free_data_give_back_the_parameters() {
    let specs = [
        FreeSpec::shared("pellet.breaking_force_kgf=0:10").unwrap(),
        FreeSpec::grouped("pellet:pellet.skirt_friction").unwrap(),
    ];
    // Parameter order: the shared key first, then one per pellet.
    let truth = [3.0, 0.20, 0.15];
    let rows = synthetic(rows(CONFIGS), &specs, &truth, &[]);
    let p = Problem::new(rows, &specs, FitSettings::default()).unwrap();
    // The presets start far away (1.8 kgf; 0.343 and 0.305).
    assert!((p.start()[1] - 0.343).abs() < 1e-12);
    let f = fit(
        &p,
        FitOptions {
            cross_validate: false,
        },
    )
    .unwrap();
    assert!(f.solution.converged, "{}", f.solution.termination);
    for (q, t) in f.parameters.iter().zip(truth) {
        let se = q.std_error.expect("determined");
        // Recovered to well within a standard error (the data are exact up to
        // the integration error, about 1e-7 relative).
        assert!(
            (q.value - t).abs() < 0.05 * se + 1e-6 * t,
            "{} = {} against {t} (se {se})",
            q.name,
            q.value
        );
    }
    assert!(f.rms < 1e-3, "rms {}", f.rms);
    assert!(f.undetermined.is_empty());
    assert_eq!(f.dof, 1);
}

/// SplitMix64 and Box-Muller: a seeded standard normal stream.
struct Normal(u64);
impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

#[test]
fn standard_errors_match_the_spread_of_refits_over_noise_draws() {
    let specs = [FreeSpec::shared("pellet.skirt_friction=0:1").unwrap()];
    let text = "gun,pellet,barrel_length_m,velocity_m_s,se_m_s\n\
        rs2,jsb-0.670,0.1270,200,1.0\n\
        rs2,jsb-0.670,0.2540,200,1.0\n\
        rs2,jsb-0.670,0.3556,200,1.0\n";
    let truth = [0.2];
    let exact = synthetic(rows(text), &specs, &truth, &[]);
    let mut rng = Normal(20261215);
    let draws = 60;
    let mut values = Vec::new();
    let mut ses = Vec::new();
    for _ in 0..draws {
        let mut noisy = exact.clone();
        for r in &mut noisy {
            r.velocity += r.standard_error * rng.sample();
        }
        let p = Problem::new(noisy, &specs, FitSettings::default()).unwrap();
        let f = fit(
            &p,
            FitOptions {
                cross_validate: false,
            },
        )
        .unwrap();
        values.push(f.parameters[0].value);
        ses.push(f.parameters[0].std_error.unwrap());
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let spread = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let se = ses.iter().sum::<f64>() / n;
    // With 60 draws the sample SD is itself uncertain by about 1/sqrt(2 * 59)
    // = 9%; 30% is more than three of those.
    let ratio = spread / se;
    assert!(
        (0.7..1.3).contains(&ratio),
        "spread {spread} against reported se {se}"
    );
    // Unbiased within three standard errors of the mean of the draws.
    assert!((mean - truth[0]).abs() < 3.0 * se / n.sqrt(), "mean {mean}");
}

#[test]
fn a_combination_the_data_cannot_see_is_reported_undetermined() {
    // Two measurements of one configuration cannot separate two parameters.
    let text = "gun,pellet,velocity_m_s,se_m_s\n\
        rs2,jsb-0.670,230,0.5\n\
        rs2,jsb-0.670,231,0.5\n";
    let specs = [
        FreeSpec::shared("pellet.skirt_friction=0:1").unwrap(),
        FreeSpec::shared("pellet.breaking_force_kgf=0:10").unwrap(),
    ];
    let p = Problem::new(rows(text), &specs, FitSettings::default()).unwrap();
    let f = fit(
        &p,
        FitOptions {
            cross_validate: true,
        },
    )
    .unwrap();
    assert_eq!(f.undetermined.len(), 1, "{:?}", f.singular_values);
    assert_eq!(f.determined.len(), 1);
    assert!(f.parameters.iter().all(|q| q.std_error.is_none()));
    // Both rows are fitted to their mean.
    assert!(
        (f.rows[0].model - 230.5).abs() < 1e-3,
        "{}",
        f.rows[0].model
    );
    // Leaving either row out leaves every parameter some data.
    assert!(f.cv_rms.is_some());
}

#[test]
fn fewer_rows_than_parameters_leave_a_combination_undetermined() {
    let text = "gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-0.670,240,0.5\n";
    let specs = [
        FreeSpec::shared("pellet.skirt_friction=0:1").unwrap(),
        FreeSpec::shared("pellet.breaking_force_kgf=0:10").unwrap(),
    ];
    let p = Problem::new(rows(text), &specs, FitSettings::default()).unwrap();
    let f = fit(&p, FitOptions::default()).unwrap();
    assert_eq!(f.singular_values.len(), 2);
    assert_eq!(f.undetermined.len(), 1);
    assert!(f.parameters.iter().all(|q| q.std_error.is_none()));
    assert!(f.cv_rms.is_none(), "one row cannot be left out");
    assert!((f.rows[0].model - 240.0).abs() < 1e-3);
}

#[test]
fn a_model_error_term_enters_the_weights_in_quadrature() {
    let text = "gun,pellet,barrel_length_m,velocity_m_s,se_m_s\n\
        rs2,jsb-0.670,0.2032,236,0.3\n\
        rs2,jsb-0.670,0.3556,244,0.4\n";
    let specs = [FreeSpec::shared("pellet.skirt_friction=0:1").unwrap()];
    let plain = Problem::new(rows(text), &specs, FitSettings::default()).unwrap();
    let settings = FitSettings {
        model_sd: 2.0,
        ..FitSettings::default()
    };
    let weighted = Problem::new(rows(text), &specs, settings).unwrap();
    let (a, b) = (
        fit(
            &plain,
            FitOptions {
                cross_validate: false,
            },
        )
        .unwrap(),
        fit(
            &weighted,
            FitOptions {
                cross_validate: false,
            },
        )
        .unwrap(),
    );
    for (r, se) in b.rows.iter().zip([0.3f64, 0.4]) {
        assert!((r.sigma - se.hypot(2.0)).abs() < 1e-12);
    }
    let chi2: f64 = b.rows.iter().map(|r| (r.residual / r.sigma).powi(2)).sum();
    assert!((b.chi2 - chi2).abs() < 1e-9 * chi2.max(1.0));
    // Nearly equal weights move the fit towards the noisier row's side, and
    // the larger sigma widens the standard error.
    assert!(b.parameters[0].std_error.unwrap() > 3.0 * a.parameters[0].std_error.unwrap());
}

#[test]
fn bad_keys_presets_and_values_name_their_row() {
    let cases = [
        ("rs2,jsb-9.999,,246,0.2", "line 2, column `pellet`"),
        ("nogun,jsb-0.670,,246,0.2", "line 2, column `gun`"),
        (
            "rs2,jsb-0.670,chamber.port_colour=3,246,0.2",
            "line 2, column `set`",
        ),
        (
            "rs2,jsb-0.670,chamber.port_diameter_mm=-3,246,0.2",
            "line 2, column `set`",
        ),
    ];
    let specs = [FreeSpec::shared("pellet.skirt_friction").unwrap()];
    for (row, expected) in cases {
        let text = format!("gun,pellet,set,velocity_m_s,se_m_s\n{row}\n");
        let e = Problem::new(rows(&text), &specs, FitSettings::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(expected), "expected `{expected}` in: {e}");
    }
    let e = Problem::new(
        rows("gun,pellet,velocity_m_s,se_m_s\nrs2,jsb-0.670,246,0.2\n"),
        &[FreeSpec::shared("barrel.dead_volume_mm3").unwrap()],
        FitSettings::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("no value to start from"), "{e}");
}
