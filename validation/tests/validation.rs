//! The validation itself is checked: calibration recovers a coefficient, the
//! prediction RMS does not regress, and the committed report is exactly what
//! the code generates.

use airgun_validation::calibrate::{calibrate, muzzle_velocity, VELOCITY_TOL};
use airgun_validation::{markdown, run, setup, VARIANTS};

#[test]
fn calibration_recovers_a_known_coefficient() {
    let s = setup("jsb-0.670", &VARIANTS[0]).unwrap();
    for (mu, length) in [(0.25, 0.3556), (0.08, 0.2032)] {
        let target = muzzle_velocity(&s, mu, length).unwrap();
        let c = calibrate(&s, target, length).unwrap();
        assert!((c.velocity - target).abs() <= VELOCITY_TOL, "{c:?}");
        // dv/dmu is about -200 m/s per unit coefficient here, so the velocity
        // tolerance bounds the coefficient error by about 5e-6.
        assert!(
            (c.coefficient - mu).abs() < 2e-5,
            "recovered {} for {mu}",
            c.coefficient
        );
    }
}

#[test]
fn an_unreachable_velocity_is_an_error_not_a_hang() {
    let s = setup("jsb-0.670", &VARIANTS[0]).unwrap();
    let e = calibrate(&s, 400.0, 0.3556).unwrap_err().to_string();
    assert!(e.contains("400"), "{e}");
}

#[test]
fn prediction_rms_stays_within_its_measured_bound_and_the_report_is_reproducible() {
    let v = run().unwrap();
    // Measured on this machine: 5.00 m/s overall (per pellet 4.23, 3.97, 2.29, 7.81).
    let rms = v.calibrations[0].rms();
    assert!(rms < 5.2, "overall prediction RMS regressed to {rms} m/s");
    for f in &v.calibrations[0].fits {
        assert!(f.coefficient > 0.0 && f.coefficient < f.paper_coefficient);
    }
    let generated = markdown(&v);
    let committed = include_str!("../REPORT.md");
    assert!(
        generated == committed,
        "validation/REPORT.md differs from what the code generates: run `just validate`"
    );
}
