//! The energy ledger in the form of the paper's Table 6.
//!
//! Stored energies are functions of the state; losses and exchanges with the
//! surroundings are the quadratures integrated alongside the state, so the sum
//! of all rows is conserved by the exact solution and its change (the
//! closure) measures the integration error.

use crate::events::Mode;
use crate::layout::Quad;
use crate::model::Model;

/// Every row of Table 6, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ledger {
    /// Spring elastic energy `sum k (Delta - (x_i - x_{i-1}))^2 / 2`.
    pub spring_elastic: f64,
    /// Kinetic energy of the spring (its share of the piston node included).
    pub spring_kinetic: f64,
    /// Work of guide friction.
    pub spring_guide: f64,
    /// Piston kinetic energy `M_p v_n^2 / 2`.
    pub piston_kinetic: f64,
    /// Kinetic energy destroyed in impacts.
    pub piston_impact: f64,
    /// Work of seal friction.
    pub piston_friction: f64,
    /// Minus the work of the atmosphere on the piston back (Table 6 "Outflow").
    pub piston_outflow: f64,
    /// Internal energy of the swept chamber and seal cavity.
    pub chamber_thermal: f64,
    /// Internal energy of the transfer channel.
    pub chamber_transfer: f64,
    /// Heat lost through the chamber walls.
    pub chamber_heat_loss: f64,
    /// Internal energy of the gas behind the pellet.
    pub breech_thermal: f64,
    /// Kinetic energy of the gas behind the pellet (EQ 39; zero unless enabled).
    pub breech_kinetic: f64,
    /// Heat lost through the barrel walls.
    pub breech_heat_loss: f64,
    /// Work of the pellet nose on the air column ahead of it (Table 6 "Muzzle outflow").
    pub muzzle_outflow: f64,
    /// Pellet translational kinetic energy.
    pub pellet_linear: f64,
    /// Pellet rotational kinetic energy `I_b omega^2 / 2`, `omega = 2 pi T_R v_b` (EQ 44).
    pub pellet_rotational: f64,
    /// Work of pellet friction.
    pub pellet_friction: f64,
}

impl Ledger {
    /// Rows as `(group, row, value)` in the order of Table 6.
    pub fn rows(&self) -> [(&'static str, &'static str, f64); 17] {
        [
            ("spring", "elastic", self.spring_elastic),
            ("spring", "kinetic", self.spring_kinetic),
            ("spring", "guide", self.spring_guide),
            ("piston", "kinetic", self.piston_kinetic),
            ("piston", "impact", self.piston_impact),
            ("piston", "friction", self.piston_friction),
            ("piston", "outflow", self.piston_outflow),
            ("chamber", "thermal", self.chamber_thermal),
            ("chamber", "transfer", self.chamber_transfer),
            ("chamber", "heat_loss", self.chamber_heat_loss),
            ("breech", "thermal", self.breech_thermal),
            ("breech", "kinetic", self.breech_kinetic),
            ("breech", "heat_loss", self.breech_heat_loss),
            ("muzzle", "outflow", self.muzzle_outflow),
            ("pellet", "linear_ke", self.pellet_linear),
            ("pellet", "rotational_ke", self.pellet_rotational),
            ("pellet", "friction", self.pellet_friction),
        ]
    }

    /// Sum of all rows, J.
    pub fn total(&self) -> f64 {
        self.rows().iter().map(|r| r.2).sum()
    }

    /// Sum of the rows of one group, J.
    pub fn group_total(&self, group: &str) -> f64 {
        self.rows()
            .iter()
            .filter(|r| r.0 == group)
            .map(|r| r.2)
            .sum()
    }
}

impl Model {
    /// The energy ledger of state `y` in mode `mode`.
    pub fn energies(&self, mode: &Mode, y: &[f64]) -> Ledger {
        let l = self.layout;
        let c = &self.c;
        let n = l.n;
        let mut elastic = 0.0;
        let mut kinetic = 0.0;
        let mut x_left = 0.0;
        for i in 1..=n {
            let d = c.rest - (y[l.x(i)] - x_left);
            elastic += 0.5 * c.k_seg * d * d;
            x_left = y[l.x(i)];
            if i < n {
                kinetic += 0.5 * c.m_int * y[l.v(i)].powi(2);
            }
        }
        let v_n = y[l.v(n)];
        let mp = self.gun.piston.mass;
        kinetic += 0.5 * (c.m_last - mp) * v_n * v_n;
        let b = self.border_at(mode, y);
        let v_b = y[l.v_b()];
        let q = |k: Quad| y[l.q(k)];
        Ledger {
            spring_elastic: elastic,
            spring_kinetic: kinetic,
            spring_guide: q(Quad::Guide),
            piston_kinetic: 0.5 * mp * v_n * v_n,
            piston_impact: q(Quad::Impact),
            piston_friction: q(Quad::Seal),
            piston_outflow: q(Quad::Atmosphere),
            chamber_thermal: b.thermal_chamber,
            chamber_transfer: b.thermal_channel,
            chamber_heat_loss: q(Quad::ChamberHeat),
            breech_thermal: b.u_b,
            breech_kinetic: b.ke_b,
            breech_heat_loss: q(Quad::BreechHeat),
            muzzle_outflow: q(Quad::Muzzle),
            pellet_linear: 0.5 * c.m_b * v_b * v_b,
            pellet_rotational: 0.5 * c.m_rot * v_b * v_b,
            pellet_friction: q(Quad::PelletFriction),
        }
    }
}
