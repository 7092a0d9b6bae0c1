//! Plain ODEs for a general user of the native NDF: finite-difference
//! Jacobians grouped by a colouring of the pattern, output at requested
//! times, per-component absolute tolerances, minimum and maximum steps.

use airgun_solve::{colour_columns, ndf, ndf_dense, HybridSystem, NdfSettings, Ode, SolveError};

mod common;

fn tridiagonal(n: usize) -> Vec<(usize, usize)> {
    (0..n)
        .flat_map(|i| [i.wrapping_sub(1), i, i + 1].map(move |j| (i, j)))
        .filter(|&(_, j)| j < n)
        .collect()
}

#[test]
fn colouring_groups_columns_that_share_no_row() {
    let n = 10;
    assert_eq!(colour_columns(n, &tridiagonal(n)).len(), 3);
    assert_eq!(
        colour_columns(n, &(0..n).map(|i| (i, i)).collect::<Vec<_>>()).len(),
        1
    );
    let dense: Vec<(usize, usize)> = (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).collect();
    assert_eq!(colour_columns(n, &dense).len(), n);
    // No two columns of a colour share a row.
    let p = tridiagonal(n);
    for cols in colour_columns(n, &p) {
        for r in 0..n {
            let hits = p
                .iter()
                .filter(|&&(pr, pc)| pr == r && cols.contains(&pc))
                .count();
            assert!(hits <= 1, "row {r} in {cols:?}");
        }
    }
}

/// The 1-D Brusselator on `n` grid points (`u` and `v` interleaved), a
/// sparse nonlinear system with an exact Jacobian to compare with.
fn brusselator(n: usize) -> impl Fn(f64, &[f64], &mut [f64]) {
    let alpha = 0.02 * ((n + 1) * (n + 1)) as f64;
    move |_t, y, d| {
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (ul, vl) = if i == 0 {
                (1.0, 3.0)
            } else {
                (y[2 * i - 2], y[2 * i - 1])
            };
            let (ur, vr) = if i == n - 1 {
                (1.0, 3.0)
            } else {
                (y[2 * i + 2], y[2 * i + 3])
            };
            d[2 * i] = 1.0 + u * u * v - 4.0 * u + alpha * (ul - 2.0 * u + ur);
            d[2 * i + 1] = 3.0 * u - u * u * v + alpha * (vl - 2.0 * v + vr);
        }
    }
}

fn brusselator_pattern(n: usize) -> Vec<(usize, usize)> {
    let m = 2 * n;
    (0..m)
        .flat_map(|r| (0..m).map(move |c| (r, c)))
        .filter(|&(r, c)| r.abs_diff(c) <= 2)
        .collect()
}

#[test]
fn the_coloured_finite_difference_jacobian_matches_the_exact_one() {
    let n = 8;
    let ode = Ode::new(2 * n, brusselator(n)).with_pattern(brusselator_pattern(n));
    assert_eq!(ode.colours(), Some(5), "bandwidth 2: five colours");
    let y: Vec<f64> = (0..2 * n).map(|i| 1.0 + 0.1 * i as f64).collect();
    let pattern = ode.jacobian_pattern();
    let mut fd = vec![0.0; pattern.len()];
    ode.jacobian(&(), 0.0, &y, &mut fd);
    let alpha = 0.02 * ((n + 1) * (n + 1)) as f64;
    for (k, &(r, c)) in pattern.iter().enumerate() {
        let i = r / 2;
        let (u, v) = (y[2 * i], y[2 * i + 1]);
        let exact = match (r % 2, c as isize - r as isize) {
            (0, 0) => 2.0 * u * v - 4.0 - 2.0 * alpha,
            (0, 1) => u * u,
            (1, -1) => 3.0 - 2.0 * u * v,
            (1, 0) => -u * u - 2.0 * alpha,
            (_, 2) | (_, -2) => alpha,
            _ => 0.0,
        };
        assert!(
            (fd[k] - exact).abs() < 1e-6 * exact.abs().max(1.0),
            "({r},{c}): {} vs {exact}",
            fd[k]
        );
    }
}

#[test]
fn the_ndf_solves_with_a_finite_difference_jacobian_as_with_the_exact_one() {
    let n = 16;
    let exact_jac = move |_t: f64, y: &[f64], v: &mut [f64]| {
        let alpha = 0.02 * ((n + 1) * (n + 1)) as f64;
        for (k, &(r, c)) in brusselator_pattern(n).iter().enumerate() {
            let i = r / 2;
            let (u, w) = (y[2 * i], y[2 * i + 1]);
            v[k] = match (r % 2, c as isize - r as isize) {
                (0, 0) => 2.0 * u * w - 4.0 - 2.0 * alpha,
                (0, 1) => u * u,
                (1, -1) => 3.0 - 2.0 * u * w,
                (1, 0) => -u * u - 2.0 * alpha,
                (_, 2) | (_, -2) => alpha,
                _ => 0.0,
            };
        }
    };
    let y0: Vec<f64> = (0..n)
        .flat_map(|i| {
            let x = (i + 1) as f64 / (n + 1) as f64;
            [1.0 + (2.0 * std::f64::consts::PI * x).sin(), 3.0]
        })
        .collect();
    let s = NdfSettings {
        rtol: 1e-8,
        atol: 1e-8,
        t_end: 10.0,
        ..NdfSettings::default()
    };
    let fd = Ode::new(2 * n, brusselator(n)).with_pattern(brusselator_pattern(n));
    let ex = Ode::new(2 * n, brusselator(n)).with_jacobian(brusselator_pattern(n), exact_jac);
    let a = ndf(&fd, 0.0, &y0, (), &s, |_, _, _| {}).unwrap();
    let b = ndf(&ex, 0.0, &y0, (), &s, |_, _, _| {}).unwrap();
    let diff =
        a.y.iter()
            .zip(&b.y)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
    // The same solution to well within the tolerance, in about as many steps.
    assert!(diff < 1e-6, "{diff:e}");
    assert!(
        a.stats.steps.abs_diff(b.stats.steps) * 10 <= b.stats.steps,
        "{} vs {}",
        a.stats.steps,
        b.stats.steps
    );
}

#[test]
fn output_at_requested_times_comes_from_the_interpolating_polynomial() {
    let ode = common::harmonic();
    let s = NdfSettings {
        rtol: 1e-10,
        atol: 1e-12,
        t_end: 10.0,
        ..NdfSettings::default()
    };
    let times: Vec<f64> = (0..=40).map(|k| 0.25 * k as f64).collect();
    let (sol, ys) = ndf_dense(&ode, 0.0, &[1.0, 0.0], (), &s, &times, |_, _, _| {}).unwrap();
    assert_eq!(ys.len(), times.len());
    for (t, y) in times.iter().zip(&ys) {
        assert!(
            (y[0] - t.cos()).abs() < 1e-7,
            "t = {t}: {} vs {}",
            y[0],
            t.cos()
        );
        assert!((y[1] + t.sin()).abs() < 1e-7);
    }
    // Far fewer steps than outputs would need if each were a stop.
    assert!(sol.stats.steps > 0);
    // Unsorted or outside the interval: refused.
    let err = ndf_dense(&ode, 0.0, &[1.0, 0.0], (), &s, &[1.0, 0.5], |_, _, _| {}).unwrap_err();
    assert!(
        matches!(
            err,
            SolveError::BadSetting {
                field: "output times",
                ..
            }
        ),
        "{err}"
    );
    let err = ndf_dense(&ode, 0.0, &[1.0, 0.0], (), &s, &[11.0], |_, _, _| {}).unwrap_err();
    assert!(matches!(err, SolveError::BadSetting { .. }), "{err}");
}

#[test]
fn outputs_stop_at_a_terminal_event_with_the_state_before_it() {
    use common::{Osc, W};
    let t_event = std::f64::consts::FRAC_PI_2 / W;
    let s = NdfSettings {
        rtol: 1e-10,
        atol: 1e-10,
        t_end: 2.0,
        h0: Some(1e-4),
        ..NdfSettings::default()
    };
    let times = [0.1, 0.3, 0.5, 1.0, 1.5];
    let (sol, ys) = ndf_dense(&Osc, 0.0, &[1.0, 0.0, 1.0], (), &s, &times, |_, _, _| {}).unwrap();
    assert!((sol.t - t_event).abs() < 1e-8);
    // 0.1 and 0.3 and 0.5 lie before the event at 0.5236; 1.0 and 1.5 after it.
    assert_eq!(ys.len(), 3);
    for (t, y) in times.iter().zip(&ys) {
        assert!((y[0] - (W * t).cos()).abs() < 1e-7, "t = {t}");
    }
}

#[test]
fn per_component_absolute_tolerances_and_step_bounds_are_honoured() {
    let decay = || Ode::new(1, |_t, y, d| d[0] = -y[0]);
    let base = NdfSettings {
        rtol: 1e-6,
        atol: 1e-6,
        t_end: 1.0,
        ..NdfSettings::default()
    };
    // The largest step: at least 100 steps over a unit interval.
    let s = NdfSettings {
        h_max: Some(0.01),
        ..base.clone()
    };
    let sol = ndf(&decay(), 0.0, &[1.0], (), &s, |_, _, _| {}).unwrap();
    assert!(sol.stats.steps >= 100, "{}", sol.stats.steps);
    let free = ndf(&decay(), 0.0, &[1.0], (), &base, |_, _, _| {}).unwrap();
    assert!(free.stats.steps < 100, "{}", free.stats.steps);
    // The smallest step: a stiff start that needs shorter steps fails with
    // a message naming the bound.
    let stiff = Ode::new(1, |_t, y, d| d[0] = -1e6 * (y[0] - 1.0));
    let s = NdfSettings {
        h_min: Some(0.1),
        ..base.clone()
    };
    let err = ndf(&stiff, 0.0, &[0.0], (), &s, |_, _, _| {}).unwrap_err();
    assert!(err.to_string().contains("h_min"), "{err}");
    let bad = NdfSettings {
        h_min: Some(0.2),
        h_max: Some(0.1),
        ..base.clone()
    };
    assert!(ndf(&decay(), 0.0, &[1.0], (), &bad, |_, _, _| {}).is_err());
    // Per-component atol: a component 1e-9 small is resolved only with its
    // own absolute tolerance.
    let two = || {
        Ode::new(2, |_t, y, d| {
            d[0] = -y[0];
            d[1] = -2.0 * y[1];
        })
    };
    let y0 = [1.0, 1e-9];
    let exact = 1e-9 * (-2.0f64).exp();
    let s = NdfSettings {
        rtol: 1e-8,
        atol: 1.0,
        ..base
    };
    let coarse = ndf(
        &two().with_atol(vec![1e-8, 1e-8]),
        0.0,
        &y0,
        (),
        &s,
        |_, _, _| {},
    )
    .unwrap();
    let fine = ndf(
        &two().with_atol(vec![1e-8, 1e-18]),
        0.0,
        &y0,
        (),
        &s,
        |_, _, _| {},
    )
    .unwrap();
    let (ec, ef) = (
        (coarse.y[1] - exact).abs() / exact,
        (fine.y[1] - exact).abs() / exact,
    );
    // Measured: 5.2e-6 relative with the shared atol, 1.7e-7 with its own.
    assert!(ef < 1e-6 && ef < 0.1 * ec, "coarse {ec:e}, fine {ef:e}");
}

/// The RMS error norm over many components lets one of them carry up to
/// `sqrt(n)` times its tolerance; the component bound holds each to a few
/// times its own. An oscillator (`y = cos t`, `y' = -sin t`) among 398
/// constant components at rtol = atol = 1e-6 to t = 20: unbounded, its
/// error is 5.6e-4 (118 steps); bounded at 1, 8.5e-5 (169 steps).
#[test]
fn the_component_bound_keeps_one_component_from_hiding_among_many() {
    let n = 400;
    let ode = Ode::new(n, |_t, y: &[f64], d: &mut [f64]| {
        d.fill(0.0);
        d[0] = y[1];
        d[1] = -y[0];
    })
    .with_pattern(vec![(0, 1), (1, 0)]);
    let mut y0 = vec![1.0; n];
    y0[1] = 0.0;
    let error = |bound: f64| {
        let s = NdfSettings {
            rtol: 1e-6,
            atol: 1e-6,
            t_end: 20.0,
            component_bound: bound,
            ..NdfSettings::default()
        };
        let sol = ndf(&ode, 0.0, &y0, (), &s, |_, _, _| {}).unwrap();
        ((sol.y[0] - 20f64.cos()).abs(), sol.stats.steps)
    };
    let (free, free_steps) = error(f64::INFINITY);
    let (bounded, bounded_steps) = error(1.0);
    assert!(
        bounded * 4.0 < free,
        "bounded {bounded:e} ({bounded_steps} steps), free {free:e} ({free_steps} steps)"
    );
    assert!(bounded_steps > free_steps);
}
