//! The border block: piston node, chamber gas, breech gas and pellet.
//!
//! Written once, generic over [`Scalar`], so that the right-hand side uses it
//! with `f64` and the Jacobian with dual numbers (exact derivatives).

use crate::events::{Mode, PelletMode, PistonMode};
use crate::model::Model;
use crate::params::ChannelApprox;
use crate::port::PortFlow;
use crate::scalar::Scalar;
use std::f64::consts::PI;

/// Number of border inputs: x_{n-1}, x_n, v_n, m_c, U_c, m_b, E_b, x_b, v_b.
pub const NB_IN: usize = 9;
/// Number of border outputs (see [`Border::rates`]).
pub const NB_OUT: usize = 12;

/// Everything the border equations produce.
#[derive(Clone, Copy, Debug)]
pub struct Border<S> {
    /// Piston-node acceleration dv_n/dt, m/s^2 (EQ 10 with EQ 31).
    pub a_n: S,
    /// Chamber mass rate dm_c/dt, kg/s (EQ 26).
    pub dm_c: S,
    /// Chamber energy rate dU_c/dt, W (EQ 28).
    pub du_c: S,
    /// Breech mass rate dm_b/dt, kg/s (EQ 32).
    pub dm_b: S,
    /// Breech energy rate dE_b/dt, W (EQ 34).
    pub de_b: S,
    /// Pellet acceleration dv_b/dt, m/s^2 (EQ 50 with EQ 52 solved together).
    pub a_b: S,
    /// Seal-friction power, W.
    pub q_seal: S,
    /// Minus the atmospheric power on the piston back, W.
    pub q_atm: S,
    /// Chamber heat-loss rate (EQ 30), W.
    pub q_heat_c: S,
    /// Barrel heat-loss rate (EQ 40), W.
    pub q_heat_b: S,
    /// Power of the pellet nose on the air ahead, p_n A_b v_b, W.
    pub q_muzzle: S,
    /// Pellet friction power G v_b, W.
    pub q_pfric: S,
    /// Chamber pressure p_c, Pa.
    pub p_c: S,
    /// Chamber temperature T_c, K.
    pub t_c: S,
    /// Breech pressure p_b, Pa.
    pub p_b: S,
    /// Breech temperature T_b, K.
    pub t_b: S,
    /// Nose pressure p_n (EQ 52), Pa.
    pub p_n: S,
    /// Kinetic energy of the gas behind the pellet (EQ 39), J.
    pub ke_b: S,
    /// Internal energy of the breech gas, J.
    pub u_b: S,
    /// Internal energy of the gas in the swept chamber and seal cavity, J.
    pub thermal_chamber: S,
    /// Internal energy of the gas in the transfer channel, J.
    pub thermal_channel: S,
    /// Port flow.
    pub flow: PortFlow<S>,
}

impl<S: Scalar> Border<S> {
    /// The rates in the fixed order used by the Jacobian.
    pub fn rates(&self) -> [S; NB_OUT] {
        [
            self.a_n,
            self.dm_c,
            self.du_c,
            self.dm_b,
            self.de_b,
            self.a_b,
            self.q_seal,
            self.q_atm,
            self.q_heat_c,
            self.q_heat_b,
            self.q_muzzle,
            self.q_pfric,
        ]
    }
}

impl Model {
    /// Smoothed Coulomb force of guide friction on one node, N.
    #[inline(always)]
    pub(crate) fn guide_force<S: Scalar>(&self, v: S) -> S {
        let c = &self.c;
        if c.guide_node == 0.0 {
            return S::cst(0.0);
        }
        v * c.guide_node / (v * v + c.fric_w * c.fric_w).sqrt()
    }

    /// Gas volume of the chamber ahead of the piston (seal cavity included,
    /// channel excluded), m^3, at piston-node position `x_n`:
    /// `(L + delta - x_p) A_p`, `x_p = x_n - x_s0`.
    #[inline(always)]
    fn swept_volume<S: Scalar>(&self, x_n: S) -> S {
        let c = &self.c;
        (-(x_n - c.x_s0) + (c.stroke + c.delta)) * c.a_p
    }

    /// Volume behind the pellet, m^3, at pellet travel `x_b`: `x_b A_b + V_dead`.
    #[inline(always)]
    fn breech_volume<S: Scalar>(&self, x_b: S) -> S {
        let c = &self.c;
        x_b * c.a_b + c.v_dead
    }

    /// Breech pressure (Pa) and temperature (K) of internal energy `u_b` (J)
    /// and mass `m_b` (kg) in volume `vol_b` (m^3): `p = (gamma - 1) U / V`,
    /// `T = U / (m c_v)`.
    #[inline(always)]
    fn breech_gas<S: Scalar>(&self, u_b: S, m_b: S, vol_b: S) -> (S, S) {
        let c = &self.c;
        (u_b * c.gm1 / vol_b, u_b / (m_b * c.cv))
    }

    /// Chamber pressure, temperature and the internal energies of swept volume
    /// and channel (section 5.0, both approximations).
    fn chamber_state<S: Scalar>(&self, m_c: S, u_c: S, v_main: S, p_b: S, t_b: S) -> [S; 4] {
        let c = &self.c;
        let r = c.port.gas_constant;
        if c.vented {
            let p = S::cst(c.p_a);
            return [p, S::cst(c.t_a), u_c * 0.0, u_c * 0.0];
        }
        match c.channel {
            // The neglected channel is the lumped one with no volume.
            ChannelApprox::Lumped | ChannelApprox::Neglected => {
                let vol = v_main + c.v_ch;
                let p = u_c * c.gm1 / vol;
                let t = u_c / (m_c * c.cv);
                [p, t, p * v_main / c.gm1, p * (c.v_ch / c.gm1)]
            }
            ChannelApprox::Discharge => {
                let e = u_c * c.gm1;
                let cr = c.port.critical_ratio;
                let gamma = c.gm1 + 1.0;
                let p_fwd = (e - p_b * c.v_ch) / v_main;
                let (p, p_d, t) = if p_fwd.re() >= p_b.re() {
                    let (p, p_d) = if p_b.re() >= cr * p_fwd.re() {
                        (p_fwd, p_b)
                    } else {
                        let p = e / (v_main + cr * c.v_ch);
                        (p, p * cr)
                    };
                    let t = p * (v_main + (p_d / p).powf(1.0 / gamma) * c.v_ch) / (m_c * r);
                    (p, p_d, t)
                } else {
                    let p_sub = e / (v_main + c.v_ch);
                    let (p, p_d) = if p_sub.re() >= cr * p_b.re() {
                        (p_sub, p_sub)
                    } else {
                        ((e - p_b * (cr * c.v_ch)) / v_main, p_b * cr)
                    };
                    let t_d = t_b * (p_d / p_b).powf(c.gm1 / gamma);
                    let m_ch = p_d * c.v_ch / (t_d * r);
                    (p, p_d, p * v_main / ((m_c - m_ch) * r))
                };
                [p, t, p * v_main / c.gm1, p_d * (c.v_ch / c.gm1)]
            }
        }
    }

    /// Evaluate the border equations for inputs
    /// `z = [x_{n-1}, x_n, v_n, m_c, U_c, m_b, E_b, x_b, v_b]` in mode `mode`.
    pub fn border<S: Scalar>(&self, mode: &Mode, z: &[S; NB_IN]) -> Border<S> {
        let c = &self.c;
        let [x_prev, x_n, v_n, m_c, u_c, m_b, e_b, x_b, v_b] = *z;
        let zero = S::cst(0.0);
        let x_p = x_n - c.x_s0;
        let v_main = self.swept_volume(x_n);
        let vol_b = self.breech_volume(x_b);
        let breech = |u_b: S| self.breech_gas(u_b, m_b, vol_b);
        let flow_of = |p_b: S, t_b: S| {
            let ch = self.chamber_state(m_c, u_c, v_main, p_b, t_b);
            let flow = if c.vented {
                c.port.flow(p_b, t_b, p_b, t_b, 0.0)
            } else {
                c.port.flow(ch[0], ch[1], p_b, t_b, c.cv * (c.gm1 + 1.0))
            };
            (ch, flow)
        };
        let (mut p_b, mut t_b) = breech(e_b);
        let (mut ch, mut flow) = flow_of(p_b, t_b);
        let mut u_b = e_b;
        let mut ke_b = zero;
        if c.breech_ke {
            // EQ 37-39 with v_0 from the flow at U_b = E_b (explicit lag).
            let rho_b = m_b / vol_b;
            let v0 = flow.mass_flow / (rho_b * c.a_b);
            let x0 = c.v_dead / c.a_b;
            ke_b =
                rho_b * c.a_b * ((v_b * v_b + v0 * (v_b + v0)) * x_b / 6.0 + v0 * v0 * (0.5 * x0));
            u_b = e_b - ke_b;
            (p_b, t_b) = breech(u_b);
            (ch, flow) = flow_of(p_b, t_b);
        }
        let [p_c, t_c, thermal_chamber, thermal_channel] = ch;

        // Piston node (EQ 10, EQ 31), seal friction opposing the motion.
        let (a_n, q_seal, q_atm) = match mode.piston {
            PistonMode::Moving(dir) => {
                let s = dir.sign();
                let f_spring = self.element_force(-(x_n - x_prev) + c.rest) + self.ram_force(x_n);
                let f = f_spring - self.guide_force(v_n) - (p_c - c.p_a) * c.a_p - c.seal * s;
                // Vented, the atmosphere pushes on both faces: no net work.
                let q_atm = if c.vented {
                    zero
                } else {
                    v_n * (-c.p_a * c.a_p)
                };
                (f / c.m_last, v_n * (c.seal * s), q_atm)
            }
            PistonMode::AtWall | PistonMode::Stuck => (zero, zero, zero),
        };
        let v_pist = match mode.piston {
            PistonMode::Moving(_) => v_n,
            _ => zero,
        };

        // Chamber (EQ 26, EQ 28, EQ 30) in conservative form.
        let pi_dp = PI * c.d_p;
        let q_heat_c = if c.mu_h == 0.0 || c.vented {
            zero
        } else {
            ((-x_p + c.stroke) * pi_dp + c.a_p) * (t_c - c.t_a) * c.mu_h
        };
        let (dm_c, du_c) = if c.vented {
            (zero, zero)
        } else {
            (
                -flow.mass_flow,
                p_c * v_pist * c.a_p - flow.energy_flow - q_heat_c,
            )
        };

        // Pellet (EQ 45-53).
        let (a_b, p_n, q_muzzle, q_pfric, v_pel) = match mode.pellet {
            PelletMode::Seated => (zero, S::cst(c.p_a), zero, zero, zero),
            PelletMode::Moving => {
                let p_skirt = if c.gauge_skirt {
                    if p_b.re() > c.p_a {
                        p_b - c.p_a
                    } else {
                        zero
                    }
                } else {
                    p_b
                };
                let g_ns = p_skirt * c.c_skirt + c.g_n;
                let slug = (-x_b + c.l_m) * (c.rho_a * c.a_b);
                let a = ((p_b - c.p_a) * c.a_b - g_ns) / (slug + c.m_eff);
                let p_n = (-x_b + c.l_m) * a * c.rho_a + c.p_a;
                let g = g_ns + a * c.c_rifling;
                (a, p_n, p_n * v_b * c.a_b, g * v_b, v_b)
            }
        };

        // Breech (EQ 32, EQ 34, EQ 40).
        let q_heat_b = if c.mu_h == 0.0 {
            zero
        } else {
            x_b * (t_b - c.t_a) * (c.mu_h * PI * c.d_b)
        };
        let dm_b = flow.mass_flow;
        let de_b = flow.energy_flow - p_b * v_pel * c.a_b - q_heat_b;

        Border {
            a_n,
            dm_c,
            du_c,
            dm_b,
            de_b,
            a_b,
            q_seal,
            q_atm,
            q_heat_c,
            q_heat_b,
            q_muzzle,
            q_pfric,
            p_c,
            t_c,
            p_b,
            t_b,
            p_n,
            ke_b,
            u_b,
            thermal_chamber,
            thermal_channel,
            flow,
        }
    }

    /// Gather the border inputs from a state vector.
    pub(crate) fn border_inputs(&self, y: &[f64]) -> [f64; NB_IN] {
        let l = self.layout;
        let x_prev = if l.n > 1 { y[l.x(l.n - 1)] } else { 0.0 };
        [
            x_prev,
            y[l.x(l.n)],
            y[l.v(l.n)],
            y[l.m_c()],
            y[l.u_c()],
            y[l.m_b()],
            y[l.e_b()],
            y[l.x_b()],
            y[l.v_b()],
        ]
    }

    /// Chamber and breech pressure and temperature `[p_c (Pa), T_c (K), p_b
    /// (Pa), T_b (K)]` at a state vector, as in [`Model::border_at`] but
    /// without the port flow where the gas state does not need it (only the
    /// breech kinetic-energy option, EQ 37-39, makes it depend on the flow).
    pub fn gas_state_at(&self, mode: &Mode, y: &[f64]) -> [f64; 4] {
        let c = &self.c;
        if c.breech_ke {
            let b = self.border_at(mode, y);
            return [b.p_c, b.t_c, b.p_b, b.t_b];
        }
        let [_, x_n, _, m_c, u_c, m_b, e_b, x_b, _] = self.border_inputs(y);
        let v_main = self.swept_volume(x_n);
        let (p_b, t_b) = self.breech_gas(e_b, m_b, self.breech_volume(x_b));
        let [p_c, t_c, _, _] = self.chamber_state(m_c, u_c, v_main, p_b, t_b);
        [p_c, t_c, p_b, t_b]
    }

    /// Breech pressure `p_b` (Pa) at a state vector, as in
    /// [`Model::border_at`] (the same operations, the same value) but without
    /// the chamber and the port flow unless the breech kinetic-energy option
    /// needs them.
    pub fn breech_pressure_at(&self, mode: &Mode, y: &[f64]) -> f64 {
        if self.c.breech_ke {
            return self.border_at(mode, y).p_b;
        }
        let l = self.layout;
        let vol_b = self.breech_volume(y[l.x_b()]);
        self.breech_gas(y[l.e_b()], y[l.m_b()], vol_b).0
    }

    /// Unsigned port Mach number (EQ 20) at chamber and breech pressures
    /// `p_c`, `p_b` (Pa), as [`Model::gas_state_at`] gives them; 0 with the
    /// chamber vented.
    pub fn port_mach(&self, p_c: f64, p_b: f64) -> f64 {
        if self.c.vented {
            0.0
        } else {
            self.c.port.mach_number(p_c, p_b)
        }
    }

    /// Border evaluated at a state vector with `f64`.
    pub fn border_at(&self, mode: &Mode, y: &[f64]) -> Border<f64> {
        self.border(mode, &self.border_inputs(y))
    }
}
