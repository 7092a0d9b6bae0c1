//! The log-gas formulation (`Formulation::LogGas`, `airgun_solve::LogPositive`):
//! its right-hand side and Jacobian are the chain rule applied to the
//! model's, and its shots
//! converge to the same muzzle velocity as the model's own variables.

use airgun::solve::{HybridSystem, LogPositive};
use airgun::{fire, Formulation, Hybrid, Integrator, Setup, ShotSettings};
use approx::assert_relative_eq;

#[test]
fn the_log_gas_jacobian_is_the_chain_rule_of_the_models() {
    // The model's own Jacobian is checked against finite differences in
    // tests/jacobian.rs; here the wrapper's transform of it:
    // dF_i/dz_j = J_ij s_j / s_i - [i = j in P] f_i / y_i, s_k = y_k in P, else 1.
    let model = Setup::benchmark().model().unwrap();
    let sys = Hybrid(&model);
    let positive = sys.positive_components();
    let w = LogPositive::new(&sys, &positive);
    assert_eq!(w.positive(), &positive[..]);
    let shot = fire(
        &model,
        &ShotSettings {
            sample_interval: Some(1e-3),
            ..ShotSettings::default()
        },
    )
    .unwrap();
    assert!(shot.trace.len() >= 10);
    let n = model.dim();
    let pattern = w.jacobian_pattern();
    let is_log = |k: usize| positive.contains(&k);
    for s in &shot.trace {
        let y = &s.y;
        let mut z = vec![0.0; n];
        w.to_log(y, &mut z).unwrap();
        let mut back = vec![0.0; n];
        w.to_original(&z, &mut back);
        for (a, b) in back.iter().zip(y) {
            assert_relative_eq!(a, b, max_relative = 1e-14);
        }
        // The rhs: dz_i = f_i / y_i on P, f_i elsewhere.
        let (mut f, mut dz) = (vec![0.0; n], vec![0.0; n]);
        model.rhs(&s.mode, s.t, &back, &mut f);
        w.rhs(&s.mode, s.t, &z, &mut dz);
        for i in 0..n {
            let expect = if is_log(i) { f[i] / back[i] } else { f[i] };
            assert_relative_eq!(dz[i], expect, max_relative = 1e-12, epsilon = 1e-300);
        }
        let mut vals = vec![0.0; pattern.len()];
        w.jacobian(&s.mode, s.t, &z, &mut vals);
        let mut got = vec![0.0; n * n];
        for (&(r, c), v) in pattern.iter().zip(&vals) {
            got[r * n + c] += v;
        }
        let jy = model.jacobian_dense(&s.mode, s.t, &back);
        let sc = |k: usize| if is_log(k) { back[k] } else { 1.0 };
        for i in 0..n {
            for j in 0..n {
                let mut expect = jy[i * n + j] * sc(j) / sc(i);
                if i == j && is_log(i) {
                    expect -= f[i] / back[i];
                }
                let tol = 1e-10 * expect.abs().max(1e-300) + 1e-300;
                assert!(
                    (got[i * n + j] - expect).abs() <= tol.max(1e-12 * jy[i * n + j].abs()),
                    "entry ({i}, {j}) at t = {}: {} against {expect}",
                    s.t,
                    got[i * n + j]
                );
            }
        }
    }
}

#[test]
fn log_gas_shots_converge_to_the_same_muzzle_velocity() {
    let model = Setup::benchmark().model().unwrap();
    let tight = fire(
        &model,
        &ShotSettings {
            integrator: Integrator::ndf(1e-10),
            ..ShotSettings::default()
        },
    )
    .unwrap();
    for integrator in [Integrator::ndf(1e-9), Integrator::bdf(1e-9)] {
        let log = fire(
            &model,
            &ShotSettings {
                integrator,
                formulation: Formulation::LogGas,
                ..ShotSettings::default()
            },
        )
        .unwrap();
        assert_eq!(log.outcome, tight.outcome);
        assert_relative_eq!(
            log.muzzle_velocity,
            tight.muzzle_velocity,
            max_relative = 1e-7
        );
        // The observer and the final state are in the model's variables.
        assert_relative_eq!(
            log.final_state[model.layout().m_c()],
            tight.final_state[model.layout().m_c()],
            max_relative = 1e-4
        );
    }
}
