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

/// Declares a block of named state components once: the enum (in state
/// order), every member, the count and each member's column name.
macro_rules! state_block {
    ($(#[$edoc:meta])* $enum:ident, $count:ident;
     $($(#[$doc:meta])* $v:ident => $name:literal,)*) => {
        $(#[$edoc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $enum {
            $($(#[$doc])* $v,)*
        }

        /// Number of members of the block.
        pub const $count: usize = [$($name,)*].len();

        impl $enum {
            /// Every member, in state order.
            pub const ALL: [$enum; $count] = [$($enum::$v,)*];

            /// Column name with unit (trace files, [`crate::Model::state_names`]).
            pub fn state_name(self) -> &'static str {
                match self {
                    $($enum::$v => $name,)*
                }
            }
        }
    };
}

state_block! {
    /// The lumped states after the spring nodes, in state order.
    Lumped, NLUMPED;
    /// Chamber gas mass m_c, kg.
    ChamberMass => "m_c_kg",
    /// Chamber (and lumped channel) internal energy U_c, J.
    ChamberEnergy => "u_c_j",
    /// Breech gas mass m_b, kg.
    BreechMass => "m_b_kg",
    /// Breech gas total energy E_b = U_b + KE_b, J.
    BreechEnergy => "e_b_j",
    /// Pellet travel x_b, m.
    PelletTravel => "x_b_m",
    /// Pellet velocity v_b, m/s.
    PelletVelocity => "v_b_m_s",
}

state_block! {
    /// Index of each energy-ledger quadrature within the quadrature block.
    Quad, NQUAD;
    /// Work of the spring-guide (and element) friction, J.
    Guide => "q_guide_j",
    /// Work of the piston-seal friction, J.
    Seal => "q_seal_j",
    /// Minus the work done by the atmosphere on the back of the piston, J.
    Atmosphere => "q_atmosphere_j",
    /// Heat lost through the chamber walls (EQ 30), J.
    ChamberHeat => "q_chamber_heat_j",
    /// Heat lost through the barrel walls (EQ 40), J.
    BreechHeat => "q_breech_heat_j",
    /// Work done by the pellet nose on the air ahead of it, J.
    Muzzle => "q_muzzle_j",
    /// Work of the pellet friction forces G (EQ 46-49), J.
    PelletFriction => "q_pellet_friction_j",
    /// Kinetic energy destroyed in piston impacts, J.
    Impact => "q_impact_j",
}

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
        self.lumped(Lumped::ChamberMass)
    }
    /// Chamber (and lumped channel) internal energy U_c, J.
    #[inline(always)]
    pub fn u_c(&self) -> usize {
        self.lumped(Lumped::ChamberEnergy)
    }
    /// Breech gas mass m_b, kg.
    #[inline(always)]
    pub fn m_b(&self) -> usize {
        self.lumped(Lumped::BreechMass)
    }
    /// Breech gas total energy E_b = U_b + KE_b, J.
    #[inline(always)]
    pub fn e_b(&self) -> usize {
        self.lumped(Lumped::BreechEnergy)
    }
    /// Pellet travel x_b, m.
    #[inline(always)]
    pub fn x_b(&self) -> usize {
        self.lumped(Lumped::PelletTravel)
    }
    /// Pellet velocity v_b, m/s.
    #[inline(always)]
    pub fn v_b(&self) -> usize {
        self.lumped(Lumped::PelletVelocity)
    }
    /// A lumped state.
    #[inline(always)]
    pub fn lumped(&self, s: Lumped) -> usize {
        2 * self.n + s as usize
    }
    /// A ledger quadrature, J.
    #[inline(always)]
    pub fn q(&self, q: Quad) -> usize {
        2 * self.n + NLUMPED + q as usize
    }
    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        2 * self.n + NLUMPED + NQUAD
    }
}
