//! The model seen by the generic integrators: [`airgun_model::Model`] as an
//! [`airgun_solve::HybridSystem`], with its events typed
//! ([`airgun_model::EventKind`]) and its structure (the spring chain for the
//! partitioned scheme, the spring interior as the NDF's non-stiff block).

use airgun_model::{root, EventKind, Mode, Model};
use airgun_solve::{HybridSystem, Jump, LinearChain, NonStiffBlock, Partition};

/// The model seen by the generic integrators.
pub struct Hybrid<'a>(pub &'a Model);

impl HybridSystem for Hybrid<'_> {
    type Mode = Mode;
    type Event = EventKind;
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn num_roots(&self) -> usize {
        root::COUNT
    }
    fn rhs(&self, mode: &Mode, t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs(mode, t, y, dy)
    }
    fn rhs_implicit_part(&self, mode: &Mode, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs_non_mechanical(mode, y, dy)
    }
    fn roots(&self, mode: &Mode, _t: f64, y: &[f64], g: &mut [f64]) {
        self.0.roots(mode, y, g)
    }
    fn on_root(
        &self,
        mode: &Mode,
        which: usize,
        t: f64,
        y: &mut [f64],
    ) -> Result<Jump<Mode, EventKind>, String> {
        let tr = self
            .0
            .apply_root(mode, which, t, y)
            .map_err(|e| e.to_string())?;
        Ok(Jump {
            mode: tr.mode,
            event: tr.kind,
            terminal: tr.terminal,
        })
    }
    fn describe(&self, mode: &Mode, _t: f64, y: &[f64]) -> String {
        self.0.describe(mode, y)
    }
    fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        self.0.jacobian_pattern()
    }
    fn jacobian(&self, mode: &Mode, t: f64, y: &[f64], vals: &mut [f64]) {
        self.0.jacobian(mode, t, y, vals)
    }
    fn scales(&self) -> Vec<f64> {
        self.0.scales()
    }
    /// Spring nodes and pellet explicit (velocity Verlet), gas and ledger
    /// implicit; the interior spring nodes are left out of the error norm;
    /// stability limit `2 / omega_max` of the chain.
    fn partition(&self) -> Option<Partition> {
        Some(Partition {
            pairs: self.0.mechanical_pairs(),
            unmonitored: self.0.spring_interior(),
            max_step: 2.0 / self.0.spring_omega_max(),
        })
    }
    /// The spring's interior nodes (the piston node stays in the Newton
    /// matrix: the gas acts on it), bounded by the chain's `omega_max`.
    fn non_stiff_block(&self) -> Option<NonStiffBlock> {
        let components = self.0.spring_interior();
        (!components.is_empty()).then(|| NonStiffBlock {
            components,
            omega_max: self.0.spring_omega_max(),
        })
    }
    /// The spring's interior nodes `1..n` driven by the piston node `n`,
    /// when they form a linear undamped chain ([`Model::linear_spring`]).
    fn linear_chain(&self) -> Option<LinearChain> {
        let (stiffness, mass) = self.0.linear_spring()?;
        let l = self.0.layout();
        Some(LinearChain {
            pos: (1..l.n).map(|i| l.x(i)).collect(),
            vel: (1..l.n).map(|i| l.v(i)).collect(),
            mass,
            stiffness,
            end: (l.x(l.n), l.v(l.n)),
        })
    }
    /// Piston node, gas, pellet and ledger: `O(1)` without guide friction.
    fn rhs_outside_chain(&self, mode: &Mode, _t: f64, y: &[f64], dy: &mut [f64]) {
        self.0.rhs_outside_interior(mode, y, dy)
    }
    /// Chamber and breech gas masses and energies.
    fn positive_components(&self) -> Vec<usize> {
        let l = self.0.layout();
        vec![l.m_c(), l.u_c(), l.m_b(), l.e_b()]
    }
    /// A nearly empty chamber or breech left with a trace of gas, the totals
    /// kept ([`airgun_model::Model::project_into_domain`]).
    fn project(&self, mode: &Mode, t: f64, y: &mut [f64], atol: &[f64]) -> bool {
        self.0.project_into_domain(mode, t, y, atol)
    }
    fn check(&self, mode: &Mode, t: f64, y: &[f64]) -> Result<(), String> {
        self.0.check_state(mode, t, y).map_err(|e| match e {
            airgun_model::ModelError::InvalidState { what, .. } => what,
            other => other.to_string(),
        })
    }
}
