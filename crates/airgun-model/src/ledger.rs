//! The energy ledger in the form of the paper's Table 6.
//!
//! Stored energies are functions of the state; losses and exchanges with the
//! surroundings are the quadratures integrated alongside the state, so the sum
//! of all rows is conserved by the exact solution and its change (the
//! closure) measures the integration error.

use crate::events::Mode;
use crate::layout::Quad;
use crate::model::Model;

/// Declares the ledger's rows once: the [`LedgerRow`] enum, its order (Table 6),
/// its group and its name follow from the one list.
macro_rules! ledger_rows {
    ($($(#[$doc:meta])* $row:ident => ($group:ident, $name:literal),)*) => {
        /// One row of Table 6.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum LedgerRow {
            $($(#[$doc])* $row,)*
        }

        impl LedgerRow {
            /// Every row, in the order of Table 6.
            pub const ALL: [LedgerRow; LedgerRow::COUNT] = [$(LedgerRow::$row,)*];
            /// Number of rows.
            pub const COUNT: usize = [$($name,)*].len();

            /// The component the row belongs to.
            pub fn group(self) -> LedgerGroup {
                match self {
                    $(LedgerRow::$row => LedgerGroup::$group,)*
                }
            }

            /// The row's name within its group (snake_case, as in the JSON
            /// budget and the trace columns).
            pub fn name(self) -> &'static str {
                match self {
                    $(LedgerRow::$row => $name,)*
                }
            }
        }
    };
}

ledger_rows! {
    /// Spring elastic energy `sum k (Delta - (x_i - x_{i-1}))^2 / 2`.
    SpringElastic => (Spring, "elastic"),
    /// Kinetic energy of the spring (its share of the piston node included).
    SpringKinetic => (Spring, "kinetic"),
    /// Work of guide friction.
    SpringGuide => (Spring, "guide"),
    /// Piston kinetic energy `M_p v_n^2 / 2`.
    PistonKinetic => (Piston, "kinetic"),
    /// Kinetic energy destroyed in impacts.
    PistonImpact => (Piston, "impact"),
    /// Work of seal friction.
    PistonFriction => (Piston, "friction"),
    /// Minus the work of the atmosphere on the piston back (Table 6 "Outflow").
    PistonOutflow => (Piston, "outflow"),
    /// Internal energy of the swept chamber and seal cavity.
    ChamberThermal => (Chamber, "thermal"),
    /// Internal energy of the transfer channel.
    ChamberTransfer => (Chamber, "transfer"),
    /// Heat lost through the chamber walls.
    ChamberHeatLoss => (Chamber, "heat_loss"),
    /// Internal energy of the gas behind the pellet.
    BreechThermal => (Breech, "thermal"),
    /// Kinetic energy of the gas behind the pellet (EQ 39; zero unless enabled).
    BreechKinetic => (Breech, "kinetic"),
    /// Heat lost through the barrel walls.
    BreechHeatLoss => (Breech, "heat_loss"),
    /// Work of the pellet nose on the air column ahead of it (Table 6 "Muzzle outflow").
    MuzzleOutflow => (Muzzle, "outflow"),
    /// Pellet translational kinetic energy.
    PelletLinear => (Pellet, "linear_ke"),
    /// Pellet rotational kinetic energy `I_b omega^2 / 2`, `omega = 2 pi T_R v_b` (EQ 44).
    PelletRotational => (Pellet, "rotational_ke"),
    /// Work of pellet friction.
    PelletFriction => (Pellet, "friction"),
}

impl LedgerRow {
    /// The row called `name` in `group` (as [`LedgerGroup::name`] and [`LedgerRow::name`]).
    pub fn from_names(group: &str, name: &str) -> Option<LedgerRow> {
        LedgerRow::ALL
            .into_iter()
            .find(|r| r.group().name() == group && r.name() == name)
    }
}

/// The components of Table 6.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LedgerGroup {
    /// The mainspring.
    Spring,
    /// The piston.
    Piston,
    /// The compression chamber and transfer channel.
    Chamber,
    /// The gas behind the pellet.
    Breech,
    /// The air ahead of the pellet.
    Muzzle,
    /// The pellet.
    Pellet,
}

impl LedgerGroup {
    /// The group's name (lower case, as in the JSON budget).
    pub fn name(self) -> &'static str {
        match self {
            LedgerGroup::Spring => "spring",
            LedgerGroup::Piston => "piston",
            LedgerGroup::Chamber => "chamber",
            LedgerGroup::Breech => "breech",
            LedgerGroup::Muzzle => "muzzle",
            LedgerGroup::Pellet => "pellet",
        }
    }
}

/// Every row of Table 6, J, indexed by [`LedgerRow`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Ledger([f64; LedgerRow::COUNT]);

impl std::ops::Index<LedgerRow> for Ledger {
    type Output = f64;
    fn index(&self, row: LedgerRow) -> &f64 {
        &self.0[row as usize]
    }
}

impl std::ops::IndexMut<LedgerRow> for Ledger {
    fn index_mut(&mut self, row: LedgerRow) -> &mut f64 {
        &mut self.0[row as usize]
    }
}

impl Ledger {
    /// Rows with their values in the order of Table 6.
    pub fn rows(&self) -> impl Iterator<Item = (LedgerRow, f64)> + '_ {
        LedgerRow::ALL.into_iter().zip(self.0)
    }

    /// Sum of all rows, J.
    pub fn total(&self) -> f64 {
        self.0.iter().sum()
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
            elastic += self.element_energy(d);
            x_left = y[l.x(i)];
            if i < n {
                kinetic += 0.5 * c.m_int * y[l.v(i)].powi(2);
            }
        }
        // A gas ram's stored energy counts as the spring's (MODEL.md, "Gas ram").
        elastic += self.ram_energy(y[l.x(n)]);
        let v_n = y[l.v(n)];
        let mp = self.gun.piston.mass;
        kinetic += 0.5 * (c.m_last - mp) * v_n * v_n;
        let b = self.border_at(mode, y);
        let v_b = y[l.v_b()];
        let q = |k: Quad| y[l.q(k)];
        let mut e = Ledger::default();
        e[LedgerRow::SpringElastic] = elastic;
        e[LedgerRow::SpringKinetic] = kinetic;
        e[LedgerRow::SpringGuide] = q(Quad::Guide);
        e[LedgerRow::PistonKinetic] = 0.5 * mp * v_n * v_n;
        e[LedgerRow::PistonImpact] = q(Quad::Impact);
        e[LedgerRow::PistonFriction] = q(Quad::Seal);
        e[LedgerRow::PistonOutflow] = q(Quad::Atmosphere);
        e[LedgerRow::ChamberThermal] = b.thermal_chamber;
        e[LedgerRow::ChamberTransfer] = b.thermal_channel;
        e[LedgerRow::ChamberHeatLoss] = q(Quad::ChamberHeat);
        e[LedgerRow::BreechThermal] = b.u_b;
        e[LedgerRow::BreechKinetic] = b.ke_b;
        e[LedgerRow::BreechHeatLoss] = q(Quad::BreechHeat);
        e[LedgerRow::MuzzleOutflow] = q(Quad::Muzzle);
        e[LedgerRow::PelletLinear] = 0.5 * c.m_b * v_b * v_b;
        e[LedgerRow::PelletRotational] = 0.5 * c.m_rot * v_b * v_b;
        e[LedgerRow::PelletFriction] = q(Quad::PelletFriction);
        e
    }
}
