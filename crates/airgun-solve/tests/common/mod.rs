//! The test system shared by the integrator tests: a harmonic oscillator
//! `x'' = -W^2 x` (an explicit pair for the partitioned scheme) next to a
//! stiff linear relaxation `g' = -LAMBDA (g - x)`, with a terminal event at
//! the first zero of `x`; a bouncing ball whose impacts restart the method;
//! the undamped oscillator `x'' = -x` as a plain ODE.
#![allow(dead_code)]

use airgun_solve::{HybridSystem, Jump, Ode, Partition};

pub const W: f64 = 3.0;
pub const LAMBDA: f64 = 1e7;

/// The oscillator with its relaxation.
pub struct Osc;

impl HybridSystem for Osc {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        3
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn rhs(&self, _: &(), _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -W * W * y[0];
        dy[2] = -LAMBDA * (y[2] - y[0]);
    }
    fn roots(&self, _: &(), _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _t: f64,
        _y: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        Ok(Jump {
            mode: (),
            event: "zero",
            terminal: true,
        })
    }
    fn check(&self, _: &(), _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 1), (1, 0), (2, 0), (2, 2)]
    }
    fn jacobian(&self, _: &(), _t: f64, _y: &[f64], vals: &mut [f64]) {
        vals.copy_from_slice(&[1.0, -W * W, LAMBDA, -LAMBDA]);
    }
    fn partition(&self) -> Option<Partition> {
        Some(Partition {
            pairs: vec![(0, 1)],
            unmonitored: vec![],
            max_step: 2.0 / W,
        })
    }
}

/// A ball dropped from height `H` under gravity `G`, bouncing with
/// restitution `E`; the third impact is terminal.
pub struct Ball;
pub const G: f64 = 9.81;
pub const H: f64 = 1.0;
pub const E: f64 = 0.6;

impl HybridSystem for Ball {
    type Mode = u8;
    type Event = &'static str;
    fn dim(&self) -> usize {
        2
    }
    fn num_roots(&self) -> usize {
        1
    }
    fn rhs(&self, _: &u8, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = -G;
    }
    fn roots(&self, _: &u8, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn on_root(
        &self,
        bounces: &u8,
        _: usize,
        _t: f64,
        y: &mut [f64],
    ) -> Result<Jump<u8, &'static str>, String> {
        y[0] = 0.0;
        y[1] *= -E;
        Ok(Jump {
            mode: bounces + 1,
            event: "impact",
            terminal: *bounces == 2,
        })
    }
    fn check(&self, _: &u8, _t: f64, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![(0, 1)]
    }
    fn jacobian(&self, _: &u8, _t: f64, _y: &[f64], vals: &mut [f64]) {
        vals[0] = 1.0;
    }
}

/// `x' = v`, `v' = -x`: from `(1, 0)` the solution is `(cos t, -sin t)`.
pub fn harmonic() -> Ode<'static> {
    Ode::new(2, |_t, y, d| {
        d[0] = y[1];
        d[1] = -y[0];
    })
}

/// `y' = 0` with no roots and no structure: for methods that need a
/// partition or a chain to refuse.
pub struct Bare;

impl HybridSystem for Bare {
    type Mode = ();
    type Event = &'static str;
    fn dim(&self) -> usize {
        1
    }
    fn num_roots(&self) -> usize {
        0
    }
    fn rhs(&self, _: &(), _: f64, _: &[f64], dy: &mut [f64]) {
        dy[0] = 0.0;
    }
    fn roots(&self, _: &(), _: f64, _: &[f64], _: &mut [f64]) {}
    fn on_root(
        &self,
        _: &(),
        _: usize,
        _: f64,
        _: &mut [f64],
    ) -> Result<Jump<(), &'static str>, String> {
        Err("no roots".into())
    }
    fn check(&self, _: &(), _: f64, _: &[f64]) -> Result<(), String> {
        Ok(())
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        vec![]
    }
    fn jacobian(&self, _: &(), _: f64, _: &[f64], _: &mut [f64]) {}
}
