//! The problem interface every integrator works on.

use super::structure::{LinearChain, NonStiffBlock, Partition};
use std::fmt::Debug;

/// What a system does when one of its roots fires.
#[derive(Clone, Debug, PartialEq)]
pub struct Jump<M, E> {
    /// The mode after the event.
    pub mode: M,
    /// What happened (the system's own event type).
    pub event: E,
    /// The integration stops here.
    pub terminal: bool,
}

/// A hybrid ODE system: continuous dynamics in a discrete mode, with root
/// functions that trigger mode changes and state edits.
///
/// Root functions are positive while their event has not happened; an event
/// fires when one goes from positive to zero or below.
pub trait HybridSystem {
    /// The discrete mode.
    type Mode: Copy + Debug + PartialEq;
    /// What an event is (returned by [`HybridSystem::on_root`], recorded in
    /// [`crate::Solution::events`] and [`crate::StopReason::Terminal`]).
    type Event: Copy + Debug + PartialEq;

    /// Length of the state vector.
    fn dim(&self) -> usize;
    /// Number of root functions (the same in every mode).
    fn num_roots(&self) -> usize;
    /// Right-hand side `dy = f(mode, t, y)`.
    fn rhs(&self, mode: &Self::Mode, t: f64, y: &[f64], dy: &mut [f64]);
    /// Root functions `g(mode, t, y)`.
    fn roots(&self, mode: &Self::Mode, t: f64, y: &[f64], g: &mut [f64]);
    /// Handle root `which` at `t`: edit `y` in place and return the new mode.
    fn on_root(
        &self,
        mode: &Self::Mode,
        which: usize,
        t: f64,
        y: &mut [f64],
    ) -> Result<Jump<Self::Mode, Self::Event>, String>;
    /// Reject states the system cannot represent (checked after every step).
    fn check(&self, mode: &Self::Mode, t: f64, y: &[f64]) -> Result<(), String>;
    /// Sparsity pattern of `df/dy` as `(row, col)` pairs, valid in every mode.
    fn jacobian_pattern(&self) -> Vec<(usize, usize)>;
    /// Values of `df/dy` in the order of [`HybridSystem::jacobian_pattern`].
    fn jacobian(&self, mode: &Self::Mode, t: f64, y: &[f64], vals: &mut [f64]);
    /// Describe a mode and state for error messages (phase, key quantities).
    /// Default: the mode's `Debug` form.
    fn describe(&self, mode: &Self::Mode, _t: f64, _y: &[f64]) -> String {
        format!("mode {mode:?}")
    }
    /// Typical magnitude of each state component; absolute tolerances are
    /// given in these units. Default: all ones.
    fn scales(&self) -> Vec<f64> {
        vec![1.0; self.dim()]
    }
    /// The entries of `dy = f(mode, t, y)` outside [`Partition::pairs`] (the
    /// implicit set of [`crate::partitioned`], evaluated in its Newton
    /// iterations); the pair entries may be left as they are. Default: the
    /// whole [`HybridSystem::rhs`]. Systems whose implicit part is small
    /// should compute only it.
    ///
    /// [`Partition::pairs`]: crate::Partition::pairs
    fn rhs_implicit_part(&self, mode: &Self::Mode, t: f64, y: &[f64], dy: &mut [f64]) {
        self.rhs(mode, t, y, dy)
    }
    /// How the state splits for [`crate::partitioned`]; `None` (the default)
    /// if the system does not support it.
    fn partition(&self) -> Option<Partition> {
        None
    }
    /// Components whose mutual couplings are not stiff, with a bound on their
    /// frequency: [`crate::ndf`] leaves their couplings out of its Newton
    /// matrices while `c omega_max` is small. `None` (the default): none.
    fn non_stiff_block(&self) -> Option<NonStiffBlock> {
        None
    }
    /// A uniform linear chain inside the system that [`crate::modal`]
    /// advances in its normal modes; `None` (the default): none.
    fn linear_chain(&self) -> Option<LinearChain> {
        None
    }
    /// The entries of `dy = f(mode, t, y)` outside [`LinearChain::pos`] and
    /// [`LinearChain::vel`] (evaluated in [`crate::modal`]'s Newton
    /// iterations); the chain's entries may be left as they are. Default: the
    /// whole [`HybridSystem::rhs`]. Systems with a long chain should compute
    /// only the rest.
    fn rhs_outside_chain(&self, mode: &Self::Mode, t: f64, y: &[f64], dy: &mut [f64]) {
        self.rhs(mode, t, y, dy)
    }
    /// Components that are positive in every state the system can
    /// represent (gas masses and energies), which [`crate::LogPositive`]
    /// can integrate as logarithms. Default: none.
    fn positive_components(&self) -> Vec<usize> {
        Vec::new()
    }
    /// Move a state [`HybridSystem::check`] refused back into the domain by
    /// a change of no component larger than its absolute tolerance `atol`
    /// (the integrator cannot tell the two states apart), where the system
    /// knows a change that keeps what it conserves (a gas volume holding
    /// less than its tolerance). Returns whether `y` was changed into a
    /// state `check` accepts; a method that checks its states tries this
    /// before it retries the step smaller ([`crate::REFUSED_STEP_FACTOR`]).
    /// Default: `false`, `y` untouched.
    fn project(&self, _mode: &Self::Mode, _t: f64, _y: &mut [f64], _atol: &[f64]) -> bool {
        false
    }
}
