//! Hybrid modes, root functions and state edits at events (MODEL.md choices 8-10, 12).
//!
//! Every root function is positive while its event has not happened and the
//! event fires when it reaches zero from above. Root functions of events that
//! cannot happen in the current mode are the constant 1.

use crate::error::{ModelError, Result};
use crate::model::Model;

/// Direction of piston motion, which fixes the sign of the seal friction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dir {
    /// Towards the chamber end (positive velocity).
    Forward,
    /// Away from the chamber end (negative velocity).
    Backward,
}

impl Dir {
    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Dir::Forward => 1.0,
            Dir::Backward => -1.0,
        }
    }
}

/// State of the piston node.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PistonMode {
    /// Moving; Coulomb seal friction opposes `Dir`.
    Moving(Dir),
    /// Held against the chamber end by the net force.
    AtWall,
    /// At rest away from the wall, held by static seal friction.
    Stuck,
}

/// State of the pellet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PelletMode {
    /// Held in the breech until `A_b (p_b - p_a)` reaches the breaking force.
    Seated,
    /// Travelling down the barrel.
    Moving,
}

/// Discrete state of the hybrid system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Mode {
    /// Piston.
    pub piston: PistonMode,
    /// Pellet.
    pub pellet: PelletMode,
}

/// What happened at an event.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EventKind {
    /// The pellet broke free and started to move.
    PelletStart,
    /// The pellet came to rest in the barrel (terminal).
    PelletStop,
    /// The pellet base reached the muzzle (terminal).
    MuzzleExit,
    /// The piston struck the chamber end and stays against it.
    PistonImpact,
    /// The piston struck the chamber end and rebounded (restitution > 0),
    /// or struck it while the net force already pulls it back.
    PistonBounce,
    /// The piston velocity changed sign.
    PistonReversal,
    /// The piston came to rest and is held by seal friction.
    PistonStick,
    /// The piston left the wall or broke free of static friction.
    PistonRelease,
}

impl EventKind {
    /// Every kind of event.
    pub const ALL: [EventKind; 8] = [
        EventKind::PelletStart,
        EventKind::PelletStop,
        EventKind::MuzzleExit,
        EventKind::PistonImpact,
        EventKind::PistonBounce,
        EventKind::PistonReversal,
        EventKind::PistonStick,
        EventKind::PistonRelease,
    ];

    /// The kind whose [`EventKind::as_str`] is `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }

    /// Stable snake_case name (used in JSON output).
    pub fn as_str(self) -> &'static str {
        match self {
            EventKind::PelletStart => "pellet_start",
            EventKind::PelletStop => "pellet_stop",
            EventKind::MuzzleExit => "muzzle_exit",
            EventKind::PistonImpact => "piston_impact",
            EventKind::PistonBounce => "piston_bounce",
            EventKind::PistonReversal => "piston_reversal",
            EventKind::PistonStick => "piston_stick",
            EventKind::PistonRelease => "piston_release",
        }
    }
}

impl std::fmt::Display for EventKind {
    /// The name of [`EventKind::as_str`].
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Result of handling a root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    /// The new mode.
    pub mode: Mode,
    /// What happened.
    pub kind: EventKind,
    /// Whether the shot ends here.
    pub terminal: bool,
}

/// Root function indices.
pub mod root {
    /// Pellet start: `max(F_break, G_n + G_s) - A_b (p_b - p_a)`.
    pub const PELLET_START: usize = 0;
    /// Pellet stop: `v_b`.
    pub const PELLET_STOP: usize = 1;
    /// Muzzle: `L_m - x_b`.
    pub const MUZZLE: usize = 2;
    /// Chamber end: `L - x_p`.
    pub const WALL: usize = 3;
    /// Velocity reversal: `sign(dir) v_n`.
    pub const REVERSAL: usize = 4;
    /// Release from wall or static friction.
    pub const RELEASE: usize = 5;
    /// Number of root functions.
    pub const COUNT: usize = 6;
}

/// Rebound speeds below this are treated as a plastic impact, m/s.
const MIN_REBOUND: f64 = 1e-4;

/// The pellet-stop and piston-reversal roots fire at a velocity of
/// `-STOP_MARGIN` in the direction of motion, m/s (far below any velocity
/// the integrators resolve; the edits set it to zero).
const STOP_MARGIN: f64 = 1e-9;

impl Model {
    /// Initial mode: pellet seated, piston released by the sear.
    pub fn initial_mode(&self, y: &[f64]) -> Mode {
        Mode {
            piston: self.settle_piston(y),
            pellet: PelletMode::Seated,
        }
    }

    /// Net force on the resting piston node without friction (positive forward), N.
    pub fn piston_net_force(&self, y: &[f64]) -> f64 {
        let l = self.layout;
        let c = &self.c;
        let x_prev = if l.n > 1 { y[l.x(l.n - 1)] } else { 0.0 };
        let held = Mode {
            piston: PistonMode::Stuck,
            pellet: PelletMode::Seated,
        };
        let b = self.border_at(&held, y);
        self.element_force(c.rest - (y[l.x(l.n)] - x_prev)) + self.ram_force(y[l.x(l.n)])
            - (b.p_c - c.p_a) * c.a_p
    }

    fn at_wall(&self, y: &[f64]) -> bool {
        // The tolerance is relative to the node position, not to the stroke:
        // `x_s0 + stroke - x_s0` is not the stroke in floating point when the
        // stroke is tiny against x_s0.
        let x_p = self.piston_travel(y[self.layout.x(self.layout.n)]);
        x_p >= self.c.stroke - 1e-12 * (self.c.stroke + self.c.x_s0.abs())
    }

    /// Mode of a piston at rest (Coulomb sticking, MODEL.md choices 9-10).
    fn settle_piston(&self, y: &[f64]) -> PistonMode {
        let f = self.piston_net_force(y);
        let s = self.c.seal;
        if self.at_wall(y) {
            if f + s >= 0.0 {
                PistonMode::AtWall
            } else {
                PistonMode::Moving(Dir::Backward)
            }
        } else if f.abs() <= s {
            PistonMode::Stuck
        } else if f > 0.0 {
            PistonMode::Moving(Dir::Forward)
        } else {
            PistonMode::Moving(Dir::Backward)
        }
    }

    /// Force the pressure must overcome to start the pellet, N: the breaking
    /// force (Table 3), and at least the sliding friction `G_n + G_s` it meets
    /// once moving (EQ 47, 50), so that a started pellet accelerates forwards
    /// and never backwards (MODEL.md choice 8).
    pub fn start_resistance(&self, p_b: f64) -> f64 {
        let c = &self.c;
        let p_skirt = if c.gauge_skirt {
            (p_b - c.p_a).max(0.0)
        } else {
            p_b
        };
        c.f_break.max(c.g_n + c.c_skirt * p_skirt)
    }

    /// Phase of the shot and its key quantities in SI units, for messages.
    pub fn describe(&self, mode: &Mode, y: &[f64]) -> String {
        let l = self.layout;
        let pellet = match mode.pellet {
            PelletMode::Seated => "before pellet release",
            PelletMode::Moving => "pellet moving",
        };
        let piston = match mode.piston {
            PistonMode::Moving(Dir::Forward) => "piston moving forward",
            PistonMode::Moving(Dir::Backward) => "piston moving back",
            PistonMode::AtWall => "piston against the chamber end",
            PistonMode::Stuck => "piston held by seal friction",
        };
        let finite = y.iter().all(|v| v.is_finite());
        let gas = if finite && y[l.m_c()] > 0.0 && y[l.m_b()] > 0.0 {
            let b = self.border_at(mode, y);
            format!(
                "p_c = {:.4e} Pa, T_c = {:.1} K, p_b = {:.4e} Pa, T_b = {:.1} K, ",
                b.p_c, b.t_c, b.p_b, b.t_b
            )
        } else {
            format!("m_c = {:e} kg, m_b = {:e} kg, ", y[l.m_c()], y[l.m_b()])
        };
        format!(
            "phase: {pellet}, {piston}; piston travel {:.6e} m at {:.4e} m/s, {gas}pellet travel {:.6e} m at {:.4e} m/s",
            self.piston_travel(y[l.x(l.n)]),
            y[l.v(l.n)],
            y[l.x_b()],
            y[l.v_b()]
        )
    }

    /// Evaluate the root functions (`g.len() == root::COUNT`).
    pub fn roots(&self, mode: &Mode, y: &[f64], g: &mut [f64]) {
        let l = self.layout;
        let c = &self.c;
        g.fill(1.0);
        match mode.pellet {
            PelletMode::Seated => {
                let p_b = self.breech_pressure_at(mode, y);
                g[root::PELLET_START] = self.start_resistance(p_b) - c.a_b * (p_b - c.p_a);
            }
            PelletMode::Moving => {
                // Offset by STOP_MARGIN so that the root is positive when the
                // pellet starts (v_b = 0): a state error that sends the
                // pellet backwards at once still stops it, where a root
                // starting at exactly zero would never be seen to cross.
                g[root::PELLET_STOP] = y[l.v_b()] + STOP_MARGIN;
                g[root::MUZZLE] = c.l_m - y[l.x_b()];
            }
        }
        match mode.piston {
            PistonMode::Moving(dir) => {
                // The reversal root is offset by a margin, as the pellet
                // stop: a piston released from the wall (or from sticking)
                // starts with it at exactly zero, and a state error that
                // sends it the other way at once would otherwise never cross
                // it (the campaign found pistons 16 mm through the chamber
                // end). The wall root has none: past the end the chamber
                // volume is negative where the seal cavity is empty.
                g[root::WALL] = c.stroke - self.piston_travel(y[l.x(l.n)]);
                g[root::REVERSAL] = dir.sign() * y[l.v(l.n)] + STOP_MARGIN;
            }
            PistonMode::AtWall => g[root::RELEASE] = self.piston_net_force(y) + c.seal,
            PistonMode::Stuck => g[root::RELEASE] = c.seal - self.piston_net_force(y).abs(),
        }
    }

    /// Handle root `which` at time `t`: edit the state (clamped to the safe side
    /// of the root) and return the new mode.
    pub fn apply_root(
        &self,
        mode: &Mode,
        which: usize,
        t: f64,
        y: &mut [f64],
    ) -> Result<Transition> {
        let l = self.layout;
        let c = &self.c;
        let mut m = *mode;
        let (kind, terminal) = match which {
            root::PELLET_START => {
                m.pellet = PelletMode::Moving;
                (EventKind::PelletStart, false)
            }
            root::PELLET_STOP => {
                y[l.v_b()] = 0.0;
                (EventKind::PelletStop, true)
            }
            root::MUZZLE => {
                y[l.x_b()] = c.l_m;
                (EventKind::MuzzleExit, true)
            }
            root::WALL => {
                let v = y[l.v(l.n)];
                y[l.x(l.n)] = c.x_s0 + c.stroke;
                let v_after = -c.restitution * v;
                y[l.q(crate::layout::Quad::Impact)] += 0.5 * c.m_last * (v * v - v_after * v_after);
                if v_after.abs() > MIN_REBOUND {
                    y[l.v(l.n)] = v_after;
                    m.piston = PistonMode::Moving(Dir::Backward);
                    (EventKind::PistonBounce, false)
                } else {
                    y[l.v(l.n)] = 0.0;
                    m.piston = self.settle_piston(y);
                    let kind = if m.piston == PistonMode::AtWall {
                        EventKind::PistonImpact
                    } else {
                        EventKind::PistonBounce
                    };
                    (kind, false)
                }
            }
            root::REVERSAL => {
                y[l.v(l.n)] = 0.0;
                m.piston = self.settle_piston(y);
                let kind = match m.piston {
                    PistonMode::Stuck => EventKind::PistonStick,
                    PistonMode::AtWall => EventKind::PistonImpact,
                    PistonMode::Moving(_) => EventKind::PistonReversal,
                };
                (kind, false)
            }
            root::RELEASE => {
                // A piston at rest starts from rest, and not past the end:
                // whatever velocity (and position) the integrator let drift
                // in the rest mode is removed. Else a piston released
                // backward with a forward drift starts with both its
                // reversal and wall roots below zero, and neither fires
                // (campaign gun 162 at 1e-2 with diffsol's BDF: 8e-3 m/s
                // forward at the release, 0.9 mm into the seal cavity
                // afterwards), and one released forward from sticking a
                // hair past the end runs through it (gun 1276).
                y[l.v(l.n)] = 0.0;
                if mode.piston == PistonMode::AtWall || self.piston_travel(y[l.x(l.n)]) > c.stroke {
                    y[l.x(l.n)] = c.x_s0 + c.stroke;
                }
                let dir = match mode.piston {
                    PistonMode::AtWall => Dir::Backward,
                    _ if self.piston_net_force(y) > 0.0 => Dir::Forward,
                    _ => Dir::Backward,
                };
                // Pushed forward against the end, the wall holds it (its
                // root would start at zero and never be seen to cross).
                m.piston = if dir == Dir::Forward && self.at_wall(y) {
                    PistonMode::AtWall
                } else {
                    PistonMode::Moving(dir)
                };
                (EventKind::PistonRelease, false)
            }
            _ => {
                return Err(ModelError::InvalidState {
                    t,
                    what: format!("unknown root index {which}"),
                })
            }
        };
        Ok(Transition {
            mode: m,
            kind,
            terminal,
        })
    }

    /// Check that a state is physically meaningful: finite, positive gas
    /// masses and energies, a chamber volume left (so pressures and
    /// temperatures are positive). Cheap: called after every step.
    pub fn check_state(&self, mode: &Mode, t: f64, y: &[f64]) -> Result<()> {
        let l = self.layout;
        let c = &self.c;
        // An OR over all components first (vectorises; no early exit), the
        // position only when something is wrong.
        if y.iter().fold(false, |bad, v| bad | !v.is_finite()) {
            let i = y.iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(ModelError::InvalidState {
                t,
                what: format!("state component {i} is {}", y[i]),
            });
        }
        let bad = |what: &str, v: f64| {
            Err(ModelError::InvalidState {
                t,
                what: format!("{what} = {v:e}"),
            })
        };
        let checks = [
            ("chamber gas mass (kg)", y[l.m_c()]),
            ("chamber gas energy (J)", y[l.u_c()]),
            ("breech gas mass (kg)", y[l.m_b()]),
            ("breech gas energy (J)", y[l.e_b()]),
        ];
        for (what, v) in checks {
            if v <= 0.0 {
                return bad(what, v);
            }
        }
        let x_p = self.piston_travel(y[l.x(l.n)]);
        let v_c = c.a_p * (c.stroke + c.delta - x_p) + c.v_ch;
        if v_c <= 0.0 {
            return bad("chamber volume (m^3)", v_c);
        }
        if c.breech_ke || c.channel == crate::params::ChannelApprox::Discharge {
            // These options derive U_b and T_c less directly: check them.
            let b = self.border_at(mode, y);
            if !(b.u_b > 0.0 && b.t_c > 0.0) {
                return bad(
                    "breech internal energy (J) / chamber temperature (K)",
                    b.u_b.min(b.t_c),
                );
            }
        }
        Ok(())
    }
}
