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

/// A uniform, undamped mass-spring chain inside the system, for
/// [`crate::modal`]: nodes `i = 1..N` (state indices `pos[i-1]`,
/// `vel[i-1]`) of mass `m`, elements of stiffness `k`, the base `x_0 = 0`
/// fixed and the end `x_{N+1} = y[end.0]` (velocity `y[end.1]`) moving with
/// the rest of the system:
/// `dx_i/dt = v_i`, `m dv_i/dt = k (x_{i-1} - 2 x_i + x_{i+1})` in every
/// mode. The rest of the system's right-hand side reads the chain only
/// through the last node (`pos[N-1]`, `vel[N-1]`), and its Jacobian has no
/// other entry in the chain's columns.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearChain {
    /// Position indices of the nodes, base first.
    pub pos: Vec<usize>,
    /// Velocity indices of the nodes, base first.
    pub vel: Vec<usize>,
    /// Node mass `m`, kg.
    pub mass: f64,
    /// Element stiffness `k`, N/m.
    pub stiffness: f64,
    /// Position and velocity indices of the driven end.
    pub end: (usize, usize),
}

impl LinearChain {
    /// The chain's highest natural frequency with both ends held,
    /// `omega_N = 2 sqrt(k / m) sin(pi N / (2 (N + 1)))`, rad/s.
    pub fn omega_max(&self) -> f64 {
        let n = self.pos.len() as f64;
        2.0 * (self.stiffness / self.mass).sqrt()
            * (std::f64::consts::PI * n / (2.0 * (n + 1.0))).sin()
    }
}
