//! Shared setups of the benchmarks: the benchmark shot with a given element
//! count and the integrator settings the speed targets refer to.

use airgun::model::Model;
use airgun::solve::{LinearSolverKind, Method};
use airgun::{fire, Integrator, Setup, Shot, ShotSettings};

/// The benchmark shot (RS2, 0.670 g pellet, 0.3556 m barrel) with `n` elements.
pub fn benchmark_model(n: usize) -> Model {
    let mut s = Setup::benchmark();
    s.set(&format!("model.elements={n}")).expect("valid key");
    s.model().expect("valid model")
}

/// The best integrator at 1e-6 relative accuracy in muzzle velocity (40
/// elements): the native NDF at rtol = atol = 1e-7, the loosest decade that
/// reaches 1e-6 (its measured error: `paper/NUMERICS.md` section 2, written
/// by `just study`).
pub fn best_at_1e6() -> Integrator {
    Integrator::ndf(1e-7)
}

/// diffsol's BDF with the bordered solver at its loosest decade reaching
/// 1e-6, rtol = atol = 1e-7 (`paper/NUMERICS.md` section 2).
pub fn diffsol_bdf_at_1e6() -> Integrator {
    Integrator::adaptive(Method::Bdf, LinearSolverKind::Bordered, 1e-7, 1e-7)
}

/// The partitioned scheme at rtol = atol = 1e-6, the setting of its cost
/// growth in `paper/NUMERICS.md` section 5 (at 40 elements its error
/// scatters around 1e-6; the measured value is in section 2).
pub fn partitioned_at_1e6() -> Integrator {
    Integrator::partitioned(1e-6)
}

/// The modal scheme at rtol = atol = 1e-7, its fastest setting reaching
/// 1e-6 on the benchmark at 10,000 elements (`paper/NUMERICS.md` sections 2
/// and 5, run of 2026-12-24: 4.35e-8 relative there, 1.28e-8 at 40
/// elements; at 1e-6, 1.26e-7 and 2.5e-8, slower at both counts; at 1e-5,
/// 1.6e-6 at 10,000 elements, and at 40 elements 2.9e-7 in 5.1 ms against
/// 7.9 ms at 1e-7).
pub fn modal_at_1e6() -> Integrator {
    Integrator::Modal {
        rtol: 1e-7,
        atol: 1e-7,
    }
}

/// The NDF / modal composite at rtol = atol = 1e-7, the native NDF's
/// setting: at 40 elements it is the NDF throughout (its switching test
/// never calls for the modal scheme there), at 10,000 elements the modal
/// scheme after the first 50 steps (`paper/NUMERICS.md` section 5).
pub fn ndf_modal_at_1e6() -> Integrator {
    Integrator::NdfModal {
        rtol: 1e-7,
        atol: 1e-7,
    }
}

/// Euler at the step whose budget closure matches the paper's 0.0033 J, s.
pub const EULER_PAPER_DT: f64 = 2.4e-8;

/// The fastest adaptive run whose closure is at or below the paper's
/// 0.0033 J: the native NDF at rtol = atol = 1e-6. At 1e-5 it is slower:
/// its longer steps leave the range of the partial Newton matrix more often
/// (closures, errors and step counts: `paper/NUMERICS.md` section 2).
pub fn adaptive_at_paper_closure() -> Integrator {
    Integrator::ndf(1e-6)
}

/// diffsol's BDF at the paper's closure: rtol 1e-7, atol 1e-4.
pub fn diffsol_bdf_at_paper_closure() -> Integrator {
    Integrator::adaptive(Method::Bdf, LinearSolverKind::Bordered, 1e-7, 1e-4)
}

/// Fire one shot.
pub fn shoot(m: &Model, integrator: &Integrator) -> Shot {
    let s = ShotSettings {
        integrator: integrator.clone(),
        ..ShotSettings::default()
    };
    fire(m, &s).expect("shot")
}
