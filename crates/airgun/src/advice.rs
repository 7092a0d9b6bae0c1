//! What to tell the user when a shot fails: the changes that would make it
//! fire, each tried before it is advised (`airgun shot` and the Python
//! package give the same message).

use crate::fire::{fire, ShotSettings};
use crate::integrator::Integrator;
use crate::shot::{Outcome, Shot};
use airgun_model::Model;

/// The context a failed shot's error is reported in: `the shot failed with
/// INTEGRATOR (ADVICE)`, the advice from [`advice`]. The command line prints
/// it before the error, separated by `: `.
pub fn failure_context(model: &Model, failed: &ShotSettings) -> String {
    format!(
        "the shot failed with {} ({})",
        failed.integrator.describe(),
        advice(model, failed)
    )
}

/// What would make a failed shot fire, tried before it is advised: the same
/// integrator at the default tolerances (if looser), for an explicit method
/// Tsit45 switching to the NDF where the gun is stiff (`tsit45-ndf`), the
/// default integrator (native NDF) at the default tolerances, and the
/// partitioned scheme.
pub fn advice(model: &Model, failed: &ShotSettings) -> String {
    let (rtol, atol) = (crate::DEFAULT_RTOL, crate::DEFAULT_ATOL);
    let fires = |integrator: Integrator| {
        let s = ShotSettings {
            integrator,
            ..failed.clone()
        };
        fire(model, &s).ok()
    };
    let said = |shot: &Shot| match shot.outcome {
        Outcome::MuzzleExit => format!("muzzle velocity {:.2} m/s", shot.muzzle_velocity),
        _ => "the shot completes".to_string(),
    };
    match &failed.integrator {
        Integrator::Euler { dt } => {
            for smaller in [dt / 10.0, crate::DEFAULT_EULER_DT] {
                // Three significant digits, trailing zeros dropped.
                let short = format!("{smaller:.2e}")
                    .replace(".00e", "e")
                    .replace("0e", "e");
                if smaller < *dt {
                    if let Some(shot) = fires(Integrator::Euler { dt: smaller }) {
                        return format!("with --dt {short} it fires: {}", said(&shot));
                    }
                }
            }
        }
        // An explicit adaptive method that failed ran into its step limit
        // (Tsit45 hands a stiff gun to the NDF at its limit, so one that
        // fails was not held by stability there, or failed otherwise); on a
        // stiff gun tighter tolerances only add steps (Tsit45 on
        // campaign gun 0 at 40 elements: 0.4 million steps at 1e-3, 3.5 million
        // at 1e-5, against the NDF's 289; the breech energy's Jacobian
        // eigenvalue is -1.8e10 /s at t = 4 ms), so they are not tried; the
        // implicit methods below are, after the reason.
        Integrator::Adaptive { method, .. } if !method.is_implicit() => {}
        other => {
            if let Some((r, a)) = other.tolerances() {
                if r > rtol || a > atol {
                    if let Some(shot) = fires(other.with_tolerances(rtol, atol)) {
                        return format!(
                            "at the default tolerances --rtol {rtol:e} --atol {atol:e} it fires: {}",
                            said(&shot)
                        );
                    }
                }
            }
        }
    }
    let why = match &failed.integrator {
        Integrator::Adaptive { method, .. } if !method.is_implicit() => format!(
            "{method:?} is explicit (on a stiff gun its steps are held by stability, and \
             tighter tolerances only add steps); "
        ),
        _ => String::new(),
    };
    // For an explicit method, first the same method switching to the NDF
    // where the gun is stiff.
    let switching =
        matches!(&failed.integrator, Integrator::Adaptive { method, .. } if !method.is_implicit())
            .then_some((
                "--integrator tsit45-ndf",
                Integrator::Switching { rtol, atol },
            ));
    for (flag, integrator) in switching.into_iter().chain([
        ("--integrator ndf", Integrator::ndf(rtol)),
        ("--integrator partitioned", Integrator::partitioned(rtol)),
    ]) {
        if integrator.describe() == failed.integrator.describe() {
            continue;
        }
        if let Some(shot) = fires(integrator) {
            return format!(
                "{why}with {flag} at --rtol {rtol:e} --atol {atol:e} it fires: {}",
                said(&shot)
            );
        }
    }
    format!(
        "{why}neither tighter tolerances nor the native NDF or the partitioned scheme fire this \
         gun; please report it with its input files"
    )
}
