//! Moving a state with a (nearly) empty gas volume back into the domain,
//! with the gas totals kept (MODEL.md, "Gas volumes below the tolerance").

use crate::events::Mode;
use crate::model::Model;

/// The trace of gas a projected volume is left with, as a fraction of its
/// mass tolerance: far below what the integrator resolves, far above zero.
pub const TRACE_OF_TOLERANCE: f64 = 1e-3;

impl Model {
    /// Project a state that [`Model::check_state`] refuses only because the
    /// chamber or the breech holds a gas mass or energy at or below zero by
    /// no more than the absolute tolerance `atol` of that component (an
    /// integrator cannot tell such a volume from an empty one): that volume
    /// is left with a trace, `m' = TRACE_OF_TOLERANCE atol_m` at the other
    /// volume's specific energy `u' = m' E_o / m_o`, and what it gains is
    /// taken from the other volume, so the total gas mass and energy
    /// (everything the port moves between them) are unchanged:
    ///
    /// ```text
    /// m_o' = m_o - (m' - m),   E_o' = E_o - (u' - u)
    /// ```
    ///
    /// Returns whether `y` was changed into a state `check_state` accepts;
    /// `false` (and `y` untouched) for any other refusal, or a change larger
    /// than the tolerances. `atol` has one absolute tolerance per component.
    pub fn project_into_domain(&self, mode: &Mode, t: f64, y: &mut [f64], atol: &[f64]) -> bool {
        let l = self.layout;
        let pairs = [
            ((l.m_c(), l.u_c()), (l.m_b(), l.e_b())),
            ((l.m_b(), l.e_b()), (l.m_c(), l.u_c())),
        ];
        let mut z = y.to_vec();
        let mut changed = false;
        for ((m, u), (m_o, u_o)) in pairs {
            if z[m] > 0.0 && z[u] > 0.0 {
                continue;
            }
            let within = |i: usize| z[i] > 0.0 || -z[i] <= atol[i];
            if !(within(m) && within(u)) || z[m_o] <= 0.0 || z[u_o] <= 0.0 {
                return false;
            }
            let m_new = TRACE_OF_TOLERANCE * atol[m];
            let u_new = m_new * z[u_o] / z[m_o];
            let (dm, du) = (m_new - z[m], u_new - z[u]);
            if dm.abs() > atol[m] || du.abs() > atol[u] || dm >= z[m_o] || du >= z[u_o] {
                return false;
            }
            (z[m], z[u]) = (m_new, u_new);
            z[m_o] -= dm;
            z[u_o] -= du;
            changed = true;
        }
        if !changed || self.check_state(mode, t, &z).is_err() {
            return false;
        }
        y.copy_from_slice(&z);
        true
    }
}
