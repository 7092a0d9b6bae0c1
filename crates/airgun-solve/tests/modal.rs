//! The modal integrator against the closed form of a released chain with a
//! heavy end mass, with a stiff relaxation watching the end and a terminal
//! event at the end's first zero crossing.

use airgun_solve::{
    modal, ndf, ndf_modal, HybridSystem, Jump, LinearChain, ModalSettings, NdfModalSettings,
    NdfSettings, SolveError, StopReason, SwitchTest,
};
use approx::assert_relative_eq;

mod common;

use common::Bare;
use nalgebra::{DMatrix, DVector, SymmetricEigen};

/// Interior nodes.
const N: usize = 24;
const MASS: f64 = 1e-3;
const K: f64 = 2e4;
/// End mass (kg): 40 times the interior node mass.
const M_END: f64 = 0.04;
/// Rate of the stiff relaxation `g' = -LAMBDA (g - x_end)`, 1/s.
const LAMBDA: f64 = 1e6;
/// Initial end displacement, m (the chain uniformly stretched to it).
const X0: f64 = 1.0;

/// `[x_1..x_N, v_1..v_N, x_e, v_e, g]`.
struct Chain;

impl HybridSystem for Chain {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        2 * N + 3
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        let x = |i: usize| match i {
            0 => 0.0,
            i if i <= N => y[i - 1],
            _ => y[2 * N],
        };
        for i in 1..=N {
            dy[i - 1] = y[N + i - 1];
            dy[N + i - 1] = K / MASS * (x(i - 1) - 2.0 * x(i) + x(i + 1));
        }
        dy[2 * N] = y[2 * N + 1];
        dy[2 * N + 1] = K / M_END * (y[N - 1] - y[2 * N]);
        dy[2 * N + 2] = -LAMBDA * (y[2 * N + 2] - y[2 * N]);
    }
    fn roots(&self, _: &(), _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[2 * N];
    }
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _: f64,
        _: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        Ok(Jump {
            mode: (),
            event: "end at zero",
            terminal: true,
        })
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let mut p = Vec::new();
        for i in 0..N {
            p.push((i, N + i));
            if i > 0 {
                p.push((N + i, i - 1));
            }
            p.push((N + i, i));
            if i + 1 < N {
                p.push((N + i, i + 1));
            }
        }
        p.push((2 * N - 1, 2 * N));
        p.extend([(2 * N, 2 * N + 1), (2 * N + 1, N - 1), (2 * N + 1, 2 * N)]);
        p.extend([(2 * N + 2, 2 * N), (2 * N + 2, 2 * N + 2)]);
        p
    }
    fn jacobian(&self, _: &(), _t: f64, _y: &[f64], vals: &mut [f64]) {
        let (kk, ke) = (K / MASS, K / M_END);
        let mut v = Vec::new();
        for i in 0..N {
            v.push(1.0);
            if i > 0 {
                v.push(kk);
            }
            v.push(-2.0 * kk);
            if i + 1 < N {
                v.push(kk);
            }
        }
        v.push(kk);
        v.extend([1.0, ke, -ke, LAMBDA, -LAMBDA]);
        vals.copy_from_slice(&v);
    }
    fn linear_chain(&self) -> Option<LinearChain> {
        Some(LinearChain {
            pos: (0..N).collect(),
            vel: (N..2 * N).collect(),
            mass: MASS,
            stiffness: K,
            end: (2 * N, 2 * N + 1),
        })
    }
}

fn initial() -> Vec<f64> {
    let mut y = vec![0.0; 2 * N + 3];
    for i in 1..=N {
        y[i - 1] = X0 * i as f64 / (N + 1) as f64;
    }
    y[2 * N] = X0;
    y[2 * N + 2] = X0;
    y
}

/// Positions of nodes `1..=N+1` (the end last) at `t`, from the modes of
/// the mass-weighted stiffness matrix.
fn exact(t: f64) -> Vec<f64> {
    let n = N + 1;
    let mass: Vec<f64> = (0..n).map(|i| if i < N { MASS } else { M_END }).collect();
    let a = DMatrix::from_fn(n, n, |i, j| {
        let kij = match (i, j) {
            (i, j) if i == j && i < N => 2.0 * K,
            (i, j) if i == j => K,
            (i, j) if i.abs_diff(j) == 1 => -K,
            _ => 0.0,
        };
        kij / (mass[i] * mass[j]).sqrt()
    });
    let eig = SymmetricEigen::new(a);
    let x0 = initial();
    let z0 = DVector::from_fn(n, |i, _| {
        let x = if i < N { x0[i] } else { x0[2 * N] };
        x * mass[i].sqrt()
    });
    let c = eig.eigenvectors.transpose() * z0;
    let z = &eig.eigenvectors
        * DVector::from_fn(n, |j, _| c[j] * (eig.eigenvalues[j].sqrt() * t).cos());
    (0..n).map(|i| z[i] / mass[i].sqrt()).collect()
}

fn run(tol: f64, t_end: f64) -> airgun_solve::Solution<(), &'static str> {
    let s = ModalSettings {
        rtol: tol,
        atol: tol,
        t_end,
        ..ModalSettings::default()
    };
    modal(&Chain, 0.0, &initial(), (), &s, |_, _, _| {}).expect("the modal scheme runs")
}

/// Every node, the end and the stiff follower at a fixed time: the error
/// follows the tolerance.
#[test]
fn released_chain_matches_its_modes() {
    let t_end = 2e-3;
    let want = exact(t_end);
    let mut errors = Vec::new();
    for tol in [1e-6, 1e-8, 1e-10] {
        let sol = run(tol, t_end);
        assert_eq!(sol.stop, StopReason::TimeLimit);
        let err = (0..N)
            .map(|i| (sol.y[i] - want[i]).abs())
            .chain([(sol.y[2 * N] - want[N]).abs()])
            .fold(0.0, f64::max);
        assert_relative_eq!(sol.y[2 * N + 2], sol.y[2 * N], epsilon = 1e-4);
        errors.push(err);
    }
    assert!(errors[0] < 1e-4, "{errors:?}");
    assert!(errors[2] < 1e-8, "{errors:?}");
    assert!(errors[1] < 0.05 * errors[0], "{errors:?}");
}

/// The end's first zero crossing, a terminal event, against the closed form.
#[test]
fn end_crossing_time_matches_the_closed_form() {
    // Bracket the first zero of the exact end position, then bisect.
    let (mut a, mut b) = (0.0, 0.0);
    let mut t = 0.0;
    while exact(t)[N] > 0.0 {
        a = t;
        t += 1e-5;
        b = t;
    }
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if exact(m)[N] > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    let sol = run(1e-9, 1.0);
    assert_eq!(sol.stop, StopReason::Terminal("end at zero"));
    assert_relative_eq!(sol.t, a, max_relative = 1e-6);
}

/// A system without a linear chain is refused with the reason.
#[test]
fn refuses_a_system_without_a_chain() {
    let err = modal(
        &Bare,
        0.0,
        &[1.0],
        (),
        &ModalSettings::default(),
        |_, _, _| {},
    )
    .expect_err("no chain");
    assert!(
        matches!(
            err,
            SolveError::BadSetting {
                field: "integrator",
                ..
            }
        ),
        "{err}"
    );
}

/// The chain's highest frequency is the largest eigenvalue of its
/// fixed-fixed stiffness matrix over the node mass (the end held).
#[test]
fn omega_max_is_the_chains_highest_eigenfrequency() {
    let a = DMatrix::from_fn(N, N, |i, j| match i.abs_diff(j) {
        0 => 2.0 * K / MASS,
        1 => -K / MASS,
        _ => 0.0,
    });
    let top = SymmetricEigen::new(a).eigenvalues.max().sqrt();
    let chain = Chain.linear_chain().expect("a chain");
    assert_relative_eq!(chain.omega_max(), top, max_relative = 1e-12);
}

fn run_switched(
    tol: f64,
    t_end: f64,
    test: SwitchTest,
) -> airgun_solve::Solution<(), &'static str> {
    let s = NdfModalSettings {
        rtol: tol,
        atol: tol,
        t_end,
        test,
        ..NdfModalSettings::default()
    };
    ndf_modal(&Chain, 0.0, &initial(), (), &s, |_, _, _| {}).expect("the switched scheme runs")
}

/// The NDF / modal composite on the released chain: with a test that
/// never switches it is the NDF step for step; with one that switches at
/// every check it runs mostly modal; both match the closed form.
#[test]
fn ndf_modal_is_the_ndf_until_it_switches_and_matches_the_modes() {
    let t_end = 2e-3;
    let want = exact(t_end);
    let never = SwitchTest {
        to_stiff: f64::MAX,
        ..NdfModalSettings::TEST
    };
    let sol = run_switched(1e-8, t_end, never);
    let ndf_alone = ndf(
        &Chain,
        0.0,
        &initial(),
        (),
        &NdfSettings {
            rtol: 1e-8,
            atol: 1e-8,
            t_end,
            ..NdfSettings::default()
        },
        |_, _, _| {},
    )
    .expect("the NDF runs");
    assert_eq!(sol.stats.switches, 0);
    assert_eq!(sol.stats.steps, ndf_alone.stats.steps);
    assert_eq!(sol.y, ndf_alone.y);
    let always = SwitchTest {
        to_stiff: f64::MIN_POSITIVE,
        to_non_stiff: 0.0,
        ..NdfModalSettings::TEST
    };
    let switched = run_switched(1e-8, t_end, always);
    assert_eq!(switched.stats.switches, 1);
    assert!(
        switched.stats.stiff_steps > switched.stats.steps / 2,
        "{:?}",
        switched.stats
    );
    for s in [&sol, &switched] {
        assert_eq!(s.stop, StopReason::TimeLimit);
        let err = (0..N)
            .map(|i| (s.y[i] - want[i]).abs())
            .chain([(s.y[2 * N] - want[N]).abs()])
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "{err:e} after {:?}", s.stats);
    }
}

/// A negative threshold is refused by name; the thresholds' order is free
/// (they apply to two different methods' steps).
#[test]
fn ndf_modal_checks_its_test() {
    let bad = SwitchTest {
        to_non_stiff: -1.0,
        ..NdfModalSettings::TEST
    };
    let s = NdfModalSettings {
        test: bad,
        ..NdfModalSettings::default()
    };
    let err = ndf_modal(&Chain, 0.0, &initial(), (), &s, |_, _, _| {}).expect_err("refused");
    assert!(err.to_string().contains("to_non_stiff"), "{err}");
    NdfModalSettings::default()
        .validate()
        .expect("the default test, back above forth");
    assert!(NdfModalSettings::TEST.validate().is_err());
    let err = ndf_modal(
        &Bare,
        0.0,
        &[1.0],
        (),
        &NdfModalSettings::default(),
        |_, _, _| {},
    )
    .expect_err("no chain");
    assert!(err.to_string().contains("linear chain"), "{err}");
}
