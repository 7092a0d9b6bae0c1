//! State vector layout.
//!
//! ```text
//! [x_1, v_1, x_2, v_2, ..., x_n, v_n,      spring nodes (interleaved), node n = piston
//!  m_c, U_c, m_b, E_b,                      chamber gas mass, chamber internal energy,
//!                                           breech gas mass, breech total energy
//!  x_b, v_b,                                pellet travel and velocity
//!  q_0 .. q_7]                              energy-ledger quadratures (see `Quad`)
//! ```
//!
//! Positions of spring nodes are measured from the fixed rear end of the spring
//! (m), velocities in m/s, masses in kg, energies in J. The interleaved ordering
//! makes the spring block of the Jacobian block-tridiagonal with 2x2 blocks
//! (bandwidth 3 below and 1 above the diagonal).

/// Index of each energy-ledger quadrature within the quadrature block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quad {
    /// Work of the spring-guide (and element) friction, J.
    Guide = 0,
    /// Work of the piston-seal friction, J.
    Seal = 1,
    /// Minus the work done by the atmosphere on the back of the piston, J.
    Atmosphere = 2,
    /// Heat lost through the chamber walls (EQ 30), J.
    ChamberHeat = 3,
    /// Heat lost through the barrel walls (EQ 40), J.
    BreechHeat = 4,
    /// Work done by the pellet nose on the air ahead of it, J.
    Muzzle = 5,
    /// Work of the pellet friction forces G (EQ 46-49), J.
    PelletFriction = 6,
    /// Kinetic energy destroyed in piston impacts, J.
    Impact = 7,
}

/// Number of quadratures.
pub const NQUAD: usize = 8;

/// Index arithmetic for a model with `n` moving spring nodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Number of moving spring nodes (finite elements; 1 for lumped springs).
    pub n: usize,
}

impl Layout {
    /// Position of node `i` (1-based, `1..=n`).
    #[inline(always)]
    pub fn x(&self, i: usize) -> usize {
        2 * (i - 1)
    }
    /// Velocity of node `i` (1-based).
    #[inline(always)]
    pub fn v(&self, i: usize) -> usize {
        2 * (i - 1) + 1
    }
    /// Chamber gas mass m_c, kg.
    #[inline(always)]
    pub fn m_c(&self) -> usize {
        2 * self.n
    }
    /// Chamber (and lumped channel) internal energy U_c, J.
    #[inline(always)]
    pub fn u_c(&self) -> usize {
        2 * self.n + 1
    }
    /// Breech gas mass m_b, kg.
    #[inline(always)]
    pub fn m_b(&self) -> usize {
        2 * self.n + 2
    }
    /// Breech gas total energy E_b = U_b + KE_b, J.
    #[inline(always)]
    pub fn e_b(&self) -> usize {
        2 * self.n + 3
    }
    /// Pellet travel x_b, m.
    #[inline(always)]
    pub fn x_b(&self) -> usize {
        2 * self.n + 4
    }
    /// Pellet velocity v_b, m/s.
    #[inline(always)]
    pub fn v_b(&self) -> usize {
        2 * self.n + 5
    }
    /// A ledger quadrature, J.
    #[inline(always)]
    pub fn q(&self, q: Quad) -> usize {
        2 * self.n + 6 + q as usize
    }
    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        2 * self.n + 6 + NQUAD
    }
}
