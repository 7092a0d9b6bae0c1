//! Linear momentum of the moving parts along the bore axis, relative to the
//! gun, and its rate: what the gun's recoil is computed from (MODEL.md,
//! "Momentum and recoil"; reference choice 15).

use crate::events::Mode;
use crate::model::Model;

impl Model {
    /// Momentum of the moving parts relative to the gun, kg m/s (forward
    /// positive):
    ///
    /// ```text
    /// P = sum_{i<n} m v_i + M v_n + m_b v_b + (m_c v_n + m_g v_b) / 2
    /// ```
    ///
    /// with `m` the interior node mass and `M` the piston node mass (EQ 16-18;
    /// for the lumped springs `M` carries the spring's kinetic-energy share,
    /// so its momentum is that of the lumped model), `m_b v_b` the pellet,
    /// and the chamber gas (`m_c`) and breech gas (`m_g`) with velocity
    /// profiles linear from rest at the fixed end to the moving face (the
    /// profile of EQ 36-39).
    pub fn momentum(&self, _mode: &Mode, y: &[f64]) -> f64 {
        let l = self.layout;
        let c = &self.c;
        let n = l.n;
        let interior: f64 = (1..n).map(|i| y[l.v(i)]).sum::<f64>() * c.m_int;
        let v_n = y[l.v(n)];
        let v_b = y[l.v_b()];
        interior + c.m_last * v_n + c.m_b * v_b + 0.5 * (y[l.m_c()] * v_n + y[l.m_b()] * v_b)
    }

    /// `dP/dt` of [`Model::momentum`] given the state's rates `dy`
    /// ([`Model::rhs`] at `y`), N: the force the moving parts exert on the
    /// gun is its negative.
    pub fn momentum_rate(&self, _mode: &Mode, y: &[f64], dy: &[f64]) -> f64 {
        let l = self.layout;
        let c = &self.c;
        let n = l.n;
        let interior: f64 = (1..n).map(|i| dy[l.v(i)]).sum::<f64>() * c.m_int;
        let (v_n, a_n) = (y[l.v(n)], dy[l.v(n)]);
        let (v_b, a_b) = (y[l.v_b()], dy[l.v_b()]);
        interior
            + c.m_last * a_n
            + c.m_b * a_b
            + 0.5 * (dy[l.m_c()] * v_n + y[l.m_c()] * a_n + dy[l.m_b()] * v_b + y[l.m_b()] * a_b)
    }

    /// Total mass of the moving parts (spring nodes, piston node, pellet and
    /// the gas), kg: what moves with the gun besides its own mass.
    pub fn moving_mass(&self, y: &[f64]) -> f64 {
        let l = self.layout;
        let c = &self.c;
        (l.n - 1) as f64 * c.m_int + c.m_last + c.m_b + y[l.m_c()] + y[l.m_b()]
    }
}
