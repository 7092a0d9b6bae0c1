//! The paper's calibration protocol: find the skirt friction coefficient that
//! reproduces a measured muzzle velocity, by a bracketed Brent root find.

use crate::error::{Result, ValidationError};
use airgun::{Integrator, Setup, ShotSettings};
use airgun_fit::chronograph_velocity;

/// Stop when the velocity matches to this, m/s (the smallest standard error
/// of Table 2 is 0.2 m/s; the default integrator is accurate to about 2e-4 m/s).
pub const VELOCITY_TOL: f64 = 1e-3;
/// Or when the bracket on the coefficient is this narrow.
pub const COEFFICIENT_TOL: f64 = 1e-9;
/// Upper end of the search for the coefficient.
pub const COEFFICIENT_MAX: f64 = 4.0;

/// Muzzle velocity of `setup` with skirt friction `mu` and barrel `length` (m);
/// zero if the pellet stops in the barrel.
pub fn muzzle_velocity(setup: &Setup, mu: f64, length: f64) -> Result<f64> {
    let mut s = setup.clone();
    s.set_number("pellet.skirt_friction", mu)?;
    s.set_number("barrel.length_m", length)?;
    let settings = ShotSettings {
        integrator: Integrator::default(),
        ..ShotSettings::default()
    };
    Ok(chronograph_velocity(&s, &settings)?)
}

/// Result of one calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibrated {
    /// The coefficient.
    pub coefficient: f64,
    /// Model velocity at it, m/s.
    pub velocity: f64,
    /// Shots fired.
    pub evaluations: usize,
}

/// Find `mu` with `v(mu) = target` (m/s) on the barrel of length `length` (m).
pub fn calibrate(setup: &Setup, target: f64, length: f64) -> Result<Calibrated> {
    let mut evals = 0;
    let mut f = |mu: f64| -> Result<f64> {
        evals += 1;
        Ok(muzzle_velocity(setup, mu, length)? - target)
    };
    let (mut a, mut fa) = (0.0, f(0.0)?);
    if fa < 0.0 {
        return Err(ValidationError::Unreachable {
            target,
            best: fa + target,
        });
    }
    let (mut b, mut fb) = (0.5, f(0.5)?);
    while fb > 0.0 {
        if b >= COEFFICIENT_MAX {
            return Err(ValidationError::Unreachable {
                target,
                best: fb + target,
            });
        }
        (a, fa) = (b, fb);
        b = (2.0 * b).min(COEFFICIENT_MAX);
        fb = f(b)?;
    }
    // Brent's method on [a, b] with f(a) >= 0 >= f(b).
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..100 {
        if fb.abs() <= VELOCITY_TOL {
            break;
        }
        if (fb > 0.0) == (fc > 0.0) {
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * COEFFICIENT_TOL;
        let m = 0.5 * (c - b);
        if m.abs() <= tol {
            break;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q) = if a == c {
                (2.0 * m * s, 1.0 - s)
            } else {
                let q = fa / fc;
                let r = fb / fc;
                (
                    s * (2.0 * m * q * (q - r) - (b - a) * (r - 1.0)),
                    (q - 1.0) * (r - 1.0) * (s - 1.0),
                )
            };
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = f(b)?;
    }
    Ok(Calibrated {
        coefficient: b,
        velocity: fb + target,
        evaluations: evals,
    })
}
