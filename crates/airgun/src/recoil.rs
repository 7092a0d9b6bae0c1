//! The gun's recoil during the shot (`airgun shot --gun-mass-kg`): its
//! velocity, displacement and acceleration from the momentum of the moving
//! parts ([`airgun_model::Model::momentum`]), free or held by a
//! spring-damper to ground (MODEL.md, "Momentum and recoil").

use crate::error::{Error, Result};
use crate::shot::Peak;
use crate::trace::Sample;
use airgun_model::Model;

/// The gun and how it is held. Build with [`Hold::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    /// Mass of the gun without its moving parts (stock, action, barrel,
    /// scope), kg.
    pub gun_mass: f64,
    /// Stiffness of the hold (shoulder and hands) to ground, N/m; 0: free.
    pub stiffness: f64,
    /// Damping of the hold, N s/m; 0: none.
    pub damping: f64,
}

impl Hold {
    /// A gun of `gun_mass` kg held with `stiffness` N/m and `damping` N s/m
    /// (both 0 for a free gun, the default of the command line).
    pub fn new(gun_mass: f64, stiffness: f64, damping: f64) -> Result<Self> {
        let check = |name: &str, v: f64, ok: bool, allowed: &str| {
            if v.is_finite() && ok {
                Ok(())
            } else {
                Err(Error::Invalid {
                    origin: "recoil".into(),
                    message: format!("{name} = {v} is out of range: must be {allowed}"),
                })
            }
        };
        check("gun mass (kg)", gun_mass, gun_mass > 0.0, "> 0")?;
        check("hold stiffness (N/m)", stiffness, stiffness >= 0.0, ">= 0")?;
        check("hold damping (N s/m)", damping, damping >= 0.0, ">= 0")?;
        Ok(Self {
            gun_mass,
            stiffness,
            damping,
        })
    }
}

/// The gun's motion at one sample (forward positive: recoil is negative).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GunState {
    /// Time, s.
    pub t: f64,
    /// Displacement, m.
    pub x: f64,
    /// Velocity, m/s.
    pub v: f64,
    /// Acceleration between events, m/s^2.
    pub a: f64,
}

/// The recoil of one shot.
#[derive(Clone, Debug, PartialEq)]
pub struct Recoil {
    /// The gun's motion at every trace sample.
    pub samples: Vec<GunState>,
    /// At the end of the shot (the muzzle exit when the pellet leaves).
    pub at_end: GunState,
    /// Largest recoil acceleration magnitude between events (its signed
    /// value), m/s^2.
    pub peak_acceleration: Peak,
    /// Impulses on the gun at events (the jump of the moving parts'
    /// momentum at a piston impact or bounce, reversed), estimated: (the
    /// sample after the event's time s, N s).
    pub impulses: Vec<(f64, f64)>,
    /// Momentum check of a free gun (zero with a hold): the largest
    /// difference, between events, of the gun's momentum from the moving
    /// parts' momentum and from integrating their force on the gun (the
    /// trapezoidal rule on the samples), relative to the largest momentum of
    /// the moving parts.
    pub momentum_error: f64,
}

/// The recoil of a shot sampled in `trace` (fired with a sample interval),
/// with its events at the times `events` (s). The trace holds the state
/// after each event, not before: the impulse of an event is the jump of the
/// moving parts' momentum over the sample interval that contains it, less
/// the trapezoidal integral of its rate there.
pub fn recoil(model: &Model, trace: &[Sample], events: &[f64], hold: &Hold) -> Result<Recoil> {
    if trace.len() < 2 {
        return Err(Error::Invalid {
            origin: "recoil".into(),
            message: "the shot has fewer than two samples: fire it with a sample interval".into(),
        });
    }
    let n = model.dim();
    let mut dy = vec![0.0; n];
    // Momentum, its rate and the total mass at every sample.
    let rows: Vec<(f64, f64, f64, f64)> = trace
        .iter()
        .map(|s| {
            model.rhs(&s.mode, s.t, &s.y, &mut dy);
            (
                s.t,
                model.momentum(&s.mode, &s.y),
                model.momentum_rate(&s.mode, &s.y, &dy),
                hold.gun_mass + model.moving_mass(&s.y),
            )
        })
        .collect();
    let (k, c) = (hold.stiffness, hold.damping);
    // w = (M + m) v_g + P: dw/dt = -k x - c v; integrated by the trapezoidal
    // rule between samples (implicit in (x, w) for the hold's terms).
    // The gun starts at rest: w = P(0).
    let (mut w, mut x) = (rows[0].1, 0.0);
    let mut samples = Vec::with_capacity(rows.len());
    let v_of = |w: f64, p: f64, m: f64| (w - p) / m;
    let acc = |p_rate: f64, x: f64, v: f64, m: f64| (-p_rate - k * x - c * v) / m;
    let v0 = v_of(w, rows[0].1, rows[0].3);
    samples.push(GunState {
        t: rows[0].0,
        x,
        v: v0,
        a: acc(rows[0].2, x, v0, rows[0].3),
    });
    // The free gun's velocity from the integrated force, for the check.
    let mut v_int = v0;
    let (mut worst, mut p_max): (f64, f64) = (0.0, 0.0);
    let mut impulses = Vec::new();
    for win in rows.windows(2) {
        let ((t0, p0, r0, m0), (t1, p1, r1, m1)) = (win[0], win[1]);
        let h = t1 - t0;
        let v_prev = v_of(w, p0, m0);
        let smooth = 0.5 * h * (r0 + r1);
        let across_event = events.iter().any(|&te| te > t0 && te <= t1);
        if across_event {
            // The jump of P over the interval beyond its smooth change is an
            // event's impulse on the gun; the check restarts after it.
            let jump = p1 - p0 - smooth;
            impulses.push((t1, -jump));
        } else {
            v_int -= smooth / m1;
        }
        if h > 0.0 {
            // Trapezoid in (x, w) with v = (w - P) / m: a 2 x 2 linear solve.
            // x1 = x0 + h/2 (v0 + (w1 - p1)/m1)
            // w1 = w0 - h/2 (k (x0 + x1) + c (v0 + (w1 - p1)/m1))
            let a12 = -0.5 * h / m1;
            let b1 = x + 0.5 * h * (v_prev - p1 / m1);
            let a21 = 0.5 * h * k;
            let a22 = 1.0 + 0.5 * h * c / m1;
            let b2 = w - 0.5 * h * (k * x + c * (v_prev - p1 / m1));
            let det = a22 - a12 * a21;
            x = (b1 * a22 - a12 * b2) / det;
            w = (b2 - a21 * b1) / det;
        }
        let v = v_of(w, p1, m1);
        if across_event {
            v_int = v;
        } else if k == 0.0 && c == 0.0 {
            worst = worst.max((v_int - v).abs() * m1);
        }
        p_max = p_max.max(p1.abs());
        samples.push(GunState {
            t: t1,
            x,
            v,
            a: acc(r1, x, v, m1),
        });
    }
    let mut peak = Peak::default();
    for s in &samples {
        if s.a.abs() > peak.value.abs() {
            peak = Peak {
                value: s.a,
                time: s.t,
            };
        }
    }
    Ok(Recoil {
        at_end: *samples.last().expect("two samples or more"),
        samples,
        peak_acceleration: peak,
        impulses,
        momentum_error: if p_max > 0.0 { worst / p_max } else { 0.0 },
    })
}
