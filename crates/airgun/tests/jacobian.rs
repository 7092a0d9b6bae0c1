//! Every analytic Jacobian entry against central finite differences, at states
//! taken along real shots in every mode the shot passes through, for every
//! model option that changes the equations.

mod common;

use airgun::model::{LedgerRow, Mode, Model};
use common::{model_with, run};

/// Snapshots (mode, state) along a shot, a few per mode.
fn snapshots(m: &Model) -> Vec<(Mode, Vec<f64>)> {
    let y0 = m.initial_state();
    let mode0 = m.initial_mode(&y0);
    let mut out: Vec<(Mode, Vec<f64>)> = Vec::new();
    let mut count = 0usize;
    let mut last_mode = None;
    run(m, &y0, mode0, 4e-8, 0.05, |_, y, mode| {
        count += 1;
        if last_mode != Some(*mode) {
            last_mode = Some(*mode);
            count = 0;
        }
        // A state shortly after each mode change, then every 20k steps.
        if count == 50 || count % 20_000 == 10_000 {
            out.push((*mode, y.to_vec()));
        }
    });
    out
}

fn check(m: &Model, label: &str) {
    let n = m.dim();
    let pat = m.jacobian_pattern();
    let snaps = snapshots(m);
    assert!(snaps.len() >= 6, "{label}: only {} snapshots", snaps.len());
    let mut modes: Vec<Mode> = snaps.iter().map(|s| s.0).collect();
    modes.dedup();
    assert!(modes.len() >= 3, "{label}: shot visited only {modes:?}");
    let mut fs = vec![vec![0.0; n]; 4];
    let mut worst: f64 = 0.0;
    for (mode, y) in &snaps {
        let jac = m.jacobian_dense(mode, 0.0, y);
        // Every nonzero of the dense Jacobian must lie in the pattern.
        let mut in_pattern = vec![false; n * n];
        for &(r, c) in &pat {
            in_pattern[r * n + c] = true;
        }
        for j in 0..n {
            // Fourth-order central differences at four step sizes: states in
            // the regularised zone of the port law have a large curvature on the
            // scale of the regularisation width, where only small steps resolve
            // the slope. An entry passes if any step size agrees.
            let fd_at = |rel: f64, fs: &mut Vec<Vec<f64>>| {
                let h = rel * y[j].abs().max(1e-9);
                let mut yp = y.clone();
                for (k, off) in [2.0, 1.0, -1.0, -2.0].into_iter().enumerate() {
                    yp[j] = y[j] + off * h;
                    m.rhs(mode, 0.0, &yp, &mut fs[k]);
                }
                (0..n)
                    .map(|i| (8.0 * (fs[1][i] - fs[2][i]) - (fs[0][i] - fs[3][i])) / (12.0 * h))
                    .collect::<Vec<f64>>()
            };
            // 1e-10: states within a few pascals of equal pressures across
            // the port sit inside the port law's regularised zone, whose
            // curvature only the smallest steps resolve.
            let fds: Vec<Vec<f64>> = [1e-6, 1e-7, 1e-8, 1e-10]
                .iter()
                .map(|&r| fd_at(r, &mut fs))
                .collect();
            for i in 0..n {
                let an = jac[i * n + j];
                // Scale: the largest entry of the row times its column's natural size.
                let row_scale = (0..n)
                    .map(|k| (jac[i * n + k] * y[k].abs().max(1e-9)).abs())
                    .fold(0.0, f64::max);
                let e = fds
                    .iter()
                    .map(|fd| {
                        let fd = fd[i];
                        if fd != 0.0 && !in_pattern[i * n + j] {
                            panic!("{label}: entry ({i}, {j}) = {fd} missing from the pattern in {mode:?}");
                        }
                        let err = (fd - an).abs() * y[j].abs().max(1e-9) / (row_scale + 1e-300);
                        let rel = (fd - an).abs() / an.abs().max(fd.abs()).max(1e-300);
                        err.min(rel)
                    })
                    .fold(f64::INFINITY, f64::min);
                if e > 1e-6 {
                    panic!(
                        "{label}: d f_{i} / d y_{j} analytic {an:e} vs FD {:e} in {mode:?}",
                        fds[0][i]
                    );
                }
                worst = worst.max(e);
            }
        }
    }
    assert!(worst < 1e-6, "{label}: worst {worst}");
}

#[test]
fn jacobian_matches_finite_differences_benchmark() {
    check(&model_with(&["model.elements=6"]), "fe-6");
}

#[test]
fn jacobian_matches_finite_differences_lumped_springs() {
    check(
        &model_with(&["model.spring_model=\"mass-corrected\""]),
        "mass-corrected",
    );
    check(
        &model_with(&["model.spring_model=\"massless\""]),
        "massless",
    );
}

#[test]
fn jacobian_matches_finite_differences_gas_ram() {
    let ram = airgun::Setup::load("gas-ram", "jsb-0.670")
        .unwrap()
        .model()
        .unwrap();
    check(&ram, "gas ram");
    // A coil spring and a ram together (its shot passes a state 2 Pa from
    // equal pressures across the port).
    check(
        &model_with(&[
            "model.elements=4",
            "gas_ram.rod_diameter_mm=12",
            "gas_ram.charge_pressure_bar=5",
            "gas_ram.swept_volume_cm3=12",
            "gas_ram.dead_volume_cm3=12",
        ]),
        "coil and ram",
    );
}

#[test]
fn jacobian_matches_finite_differences_force_table_spring() {
    // A progressive table (each element's law F(n delta)) at 4 elements and
    // lumped; the wire keys removed.
    let mut sets = common::NO_WIRE_SPRING.to_vec();
    sets.extend([
        "spring.mass_kg=0.107",
        "spring.table_compression_mm=[0, 40, 80, 120, 160, 200]",
        "spring.table_force_n=[0, 200, 430, 700, 1010, 1360]",
        "model.elements=4",
    ]);
    check(&model_with(&sets), "force table, 4 elements");
    sets.push("model.spring_model=\"mass-corrected\"");
    check(&model_with(&sets), "force table, mass-corrected");
}

#[test]
fn jacobian_matches_finite_differences_all_options_on() {
    check(
        &model_with(&[
            "model.elements=4",
            "model.channel=\"discharge\"",
            "model.breech_kinetic_energy=true",
            "model.skirt_pressure=\"gauge\"",
            "model.restitution=0.3",
            "chamber.heat_transfer_w_m2k=500",
            "spring.guide_friction_kgf=0.5",
        ]),
        "all options",
    );
}

/// The partial right-hand side used in the partitioned integrator's Newton
/// iterations equals the full one on every non-mechanical component, in
/// every mode the shot visits, with guide friction on.
#[test]
fn the_non_mechanical_rhs_matches_the_full_rhs() {
    let m = common::model_with(&["spring.guide_friction_kgf=0.5", "model.elements=12"]);
    let s = airgun::ShotSettings {
        sample_interval: Some(2e-4),
        ..airgun::ShotSettings::default()
    };
    let shot = airgun::fire(&m, &s).expect("shot");
    let mechanical: Vec<usize> = m
        .mechanical_pairs()
        .iter()
        .flat_map(|&(x, v)| [x, v])
        .collect();
    let d = m.dim();
    let mut modes = std::collections::HashSet::new();
    for sample in &shot.trace {
        let mut full = vec![0.0; d];
        m.rhs(&sample.mode, sample.t, &sample.y, &mut full);
        let mut part = vec![f64::NAN; d];
        m.rhs_non_mechanical(&sample.mode, &sample.y, &mut part);
        for i in (0..d).filter(|i| !mechanical.contains(i)) {
            assert_eq!(part[i], full[i], "component {i} at t = {}", sample.t);
        }
        for &i in &mechanical {
            assert!(part[i].is_nan(), "component {i} was written");
        }
        modes.insert(format!("{:?}", sample.mode));
    }
    assert!(modes.len() >= 3, "visited {modes:?}");
    // Guide friction was on and did work.
    assert!(shot.energy.end(LedgerRow::SpringGuide) > 0.0);
}
