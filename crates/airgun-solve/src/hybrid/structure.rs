//! What a system may tell the methods about its structure: how it splits
//! into a mechanical chain and the rest ([`Partition`], for
//! [`crate::partitioned`]), and which couplings are not stiff
//! ([`NonStiffBlock`], for [`crate::ndf`]'s partial Newton matrix).

/// How a system splits for [`crate::partitioned`].
#[derive(Clone, Debug, PartialEq)]
pub struct Partition {
    /// `(position, velocity)` index pairs with `d position / dt = velocity`,
    /// advanced explicitly.
    pub pairs: Vec<(usize, usize)>,
    /// Indices left out of the error norm.
    pub unmonitored: Vec<usize>,
    /// Largest stable step of the explicit part, s (for velocity Verlet on an
    /// undamped chain, `2 / omega_max`).
    pub max_step: f64,
}

/// State components whose couplings are not stiff at the steps an
/// integrator takes: apart from each component's own diagonal entry, the
/// Jacobian rows of the block have spectral radius at most `omega_max` (the
/// interior of a mass-spring chain, `omega_max` its highest natural angular
/// frequency; friction acting on each node's own velocity is diagonal and
/// allowed to be stiff). The bound is trusted: [`crate::ndf`] takes it as a
/// floor of Newton's contraction rate, and a bound far too low would let its
/// convergence test accept unconverged correctors.
#[derive(Clone, Debug, PartialEq)]
pub struct NonStiffBlock {
    /// Indices of the block's components.
    pub components: Vec<usize>,
    /// Bound on the spectral radius of the block's Jacobian, 1/s.
    pub omega_max: f64,
}
