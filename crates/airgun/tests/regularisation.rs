//! The port law's regularisation width follows the tolerance when the model
//! leaves it open (`airgun::flow_regularisation_for`, MODEL.md choice 7):
//! what it costs in accuracy, what it buys in steps, and that a given width
//! is kept.

mod common;

use airgun::solve::{LinearSolverKind, Method};
use airgun::{fire, flow_regularisation_for, Integrator, Outcome, ShotSettings};
use approx::assert_relative_eq;
use common::setup_with;

/// Campaign gun 167 (slow campaign, 40 elements): a 39.66 mm port in a
/// 39.68 mm chamber and a pellet that never starts, so the gas sloshes
/// between chamber and breech near equal pressures for the whole 50 ms.
const GUN_167: &str = "chamber.diameter_mm=39.68185704811641 chamber.stroke_mm=85.28944649243653 chamber.seal_cavity_depth_mm=0.3063118484240879 chamber.port_diameter_mm=39.66475419866885 chamber.port_length_mm=35.991781866183615 chamber.heat_transfer_w_m2k=0 piston.mass_kg=0.18629688942077105 piston.seal_friction_kgf=4.385576493502114 spring.precompression_mm=77.09559848930977 spring.total_coils=28 spring.wire_diameter_mm=2.6566211482990356 spring.outside_diameter_mm=36.36735926637475 spring.free_length_mm=263.66770252143544 barrel.bore_mm=4.5 barrel.length_m=0.23329844873416353 barrel.breech_gap_mm=0.4122525748450727 pellet.mass_g=0.13767302517271532 pellet.moment_of_inertia_kg_m2=0.00000000027878787597474857 pellet.breaking_force_kgf=0.6504056712618899 pellet.elastic_friction_kgf=0.49260632252956105 pellet.skirt_depth_mm=2.2228450662751884 pellet.skirt_friction=0.22054874790374776 barrel.twist_m_per_turn=0.2463902484751686 model.elements=40";

fn fire_with(sets: &[&str], integrator: Integrator) -> airgun::Shot {
    let model = setup_with(sets).model().expect("a valid gun");
    let settings = ShotSettings {
        integrator,
        max_steps: Some(200_000),
        ..ShotSettings::default()
    };
    fire(&model, &settings).expect("fires")
}

#[test]
fn the_width_is_a_tenth_of_rtol_between_the_default_and_1e_3() {
    assert_eq!(flow_regularisation_for(1e-7), 1e-6);
    assert_eq!(flow_regularisation_for(1e-5), 1e-6);
    assert_relative_eq!(flow_regularisation_for(1e-3), 1e-4, max_relative = 1e-12);
    assert_eq!(flow_regularisation_for(0.5), 1e-3);
    let widths: Vec<f64> = [1e-9, 1e-6, 1e-4, 1e-3, 1e-2, 1e-1]
        .iter()
        .map(|&r| flow_regularisation_for(r))
        .collect();
    assert!(widths.windows(2).all(|w| w[0] <= w[1]), "{widths:?}");
}

/// Left open, the width follows the tolerance; given, it is kept; Euler
/// (no tolerance) uses the default.
#[test]
fn an_open_width_follows_the_tolerance_and_a_given_one_is_kept() {
    let open = fire_with(&[], Integrator::ndf(1e-3));
    assert_relative_eq!(open.flow_regularisation, 1e-4, max_relative = 1e-12);
    let pinned = fire_with(&["model.flow_regularisation=1e-6"], Integrator::ndf(1e-3));
    assert_eq!(pinned.flow_regularisation, 1e-6);
    let tight = fire_with(&[], Integrator::ndf(1e-7));
    assert_eq!(tight.flow_regularisation, 1e-6);
    let settings = ShotSettings {
        integrator: Integrator::Euler { dt: 1e-7 },
        t_end: 1e-3,
        ..ShotSettings::default()
    };
    let model = setup_with(&[]).model().expect("the benchmark");
    let euler = fire(&model, &settings).expect("fires");
    assert_eq!(euler.flow_regularisation, 1e-6);
}

/// The widths used at rtol 1e-3 and 1e-2 (1e-4 and 1e-3), each fired at
/// 1e-10 against the default width: the benchmark's muzzle velocity moves
/// by a hundredth of that rtol or less (measured 2.0e-6 and 3.5e-5).
#[test]
fn the_widened_law_moves_the_benchmark_by_a_hundredth_of_the_tolerance() {
    let at = |d: f64| {
        fire_with(
            &[&format!("model.flow_regularisation={d}")],
            Integrator::ndf(1e-10),
        )
        .muzzle_velocity
    };
    let reference = at(1e-6);
    for rtol in [1e-3, 1e-2] {
        let v = at(flow_regularisation_for(rtol));
        assert_relative_eq!(v, reference, max_relative = 0.01 * rtol);
    }
}

/// diffsol's TR-BDF2 at rtol 1e-3 with the default width took 1,055,288
/// steps (23 s) on gun 167; with the width that follows the tolerance, 391.
#[test]
fn trbdf2_at_a_loose_tolerance_crosses_equal_port_pressures_cheaply() {
    let sets: Vec<&str> = GUN_167.split(' ').collect();
    let trbdf2 = Integrator::adaptive(Method::TrBdf2, LinearSolverKind::Bordered, 1e-3, 1e-3);
    let shot = fire_with(&sets, trbdf2);
    assert_eq!(shot.outcome, Outcome::PelletNeverStarted);
    assert!(shot.stats.steps < 10_000, "{} steps", shot.stats.steps);
}
