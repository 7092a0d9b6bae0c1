//! Physical parameters of gun, pellet, air and model options, all in SI units.
//!
//! Every struct has a `validate` method that names the offending field, its
//! value and the accepted range. Unit conversions (mm, g, kgf, ...) belong to
//! the input layer, never here.

use crate::error::{check, non_negative, positive, Bound, ModelError, Result};
use crate::spring::Spring;

/// Air as an ideal gas and the surrounding atmosphere (MODEL.md choice 5).
#[derive(Clone, Debug, PartialEq)]
pub struct Air {
    /// Specific gas constant R, J/(kg K). Default 287.05.
    pub gas_constant: f64,
    /// Ratio of specific heats gamma = c_p / c_v, dimensionless. Default 1.4.
    pub gamma: f64,
    /// Atmospheric pressure p_a, Pa. Default 101 325.
    pub pressure: f64,
    /// Atmospheric (and wall) temperature T_a, K. Default 293.15.
    pub temperature: f64,
}

impl Default for Air {
    /// [`Air::REFERENCE`].
    fn default() -> Self {
        Self::REFERENCE
    }
}

impl Air {
    /// The reference atmosphere and air (MODEL.md choice 5).
    pub const REFERENCE: Air = Air {
        gas_constant: 287.05,
        gamma: 1.4,
        pressure: 101_325.0,
        temperature: 293.15,
    };

    /// Specific heat at constant volume c_v = R / (gamma - 1), J/(kg K).
    pub fn cv(&self) -> f64 {
        self.gas_constant / (self.gamma - 1.0)
    }
    /// Specific heat at constant pressure c_p = gamma R / (gamma - 1), J/(kg K).
    pub fn cp(&self) -> f64 {
        self.gamma * self.cv()
    }
    /// Atmospheric density rho_a = p_a / (R T_a), kg/m^3.
    pub fn density(&self) -> f64 {
        self.pressure / (self.gas_constant * self.temperature)
    }
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        positive("air.gas_constant", self.gas_constant)?;
        check(
            "air.gamma",
            self.gamma,
            Bound::Excl(1.0),
            Bound::Incl(5.0 / 3.0),
        )?;
        positive("air.pressure", self.pressure)?;
        positive("air.temperature", self.temperature)
    }
}

/// Piston assembly: piston, cocking rod, front spacer and seal (section 2).
#[derive(Clone, Debug, PartialEq)]
pub struct Piston {
    /// Mass of the piston assembly M_p, kg (Table 1: 0.298).
    pub mass: f64,
    /// Coulomb friction force of the piston seal F_f, N (Table 3: 2.041 kgf).
    pub seal_friction: f64,
}

impl Piston {
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        positive("piston.mass", self.mass)?;
        non_negative("piston.seal_friction", self.seal_friction)
    }
}

/// How the transfer-channel volume enters the chamber balance (section 5.0).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ChannelApprox {
    /// Approximation 1 (reference): the channel volume is lumped into the
    /// chamber and its gas is at the chamber state.
    #[default]
    Lumped,
    /// Approximation 2: the channel gas is at the port-discharge state
    /// (EQ 19-21), so it holds less mass and energy than lumped chamber gas.
    Discharge,
    /// The channel's volume neglected: a flow path only, the dead volume at
    /// the end of the stroke is the seal cavity alone (a reading of section
    /// 5.0 that the reconciliation with Table 4 singles out; `MODEL.md`).
    Neglected,
}

/// Compression chamber, seal cavity and transfer port (section 5.0).
#[derive(Clone, Debug, PartialEq)]
pub struct Chamber {
    /// Bore of the compression chamber D_p (equal to the piston diameter), m.
    pub diameter: f64,
    /// Swept length L, equal to the cocking stroke, m (Table 1: 0.100).
    pub stroke: f64,
    /// Seal-cavity compensation depth delta, m (Table 1: 0.53 mm).
    pub seal_cavity_depth: f64,
    /// Transfer-port diameter D_d, m (Table 1: 3.4 mm).
    pub port_diameter: f64,
    /// Transfer-channel length, m (Table 1: 23 mm). Channel volume = A_d * length.
    pub port_length: f64,
    /// Discharge coefficient C_d of the port, dimensionless in [0, 1]. Default 1.
    /// Zero seals the chamber.
    pub discharge_coefficient: f64,
    /// Wall heat-transfer coefficient mu of EQ 30 and EQ 40, W/(m^2 K). Default 0
    /// (Table 4: adiabatic).
    pub heat_transfer: f64,
}

impl Chamber {
    /// Chamber cross-section A_p, m^2.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * 0.25 * self.diameter * self.diameter
    }
    /// Port cross-section A_d, m^2.
    pub fn port_area(&self) -> f64 {
        std::f64::consts::PI * 0.25 * self.port_diameter * self.port_diameter
    }
    /// Transfer-channel volume, m^3.
    pub fn channel_volume(&self) -> f64 {
        self.port_area() * self.port_length
    }
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        positive("chamber.diameter", self.diameter)?;
        positive("chamber.stroke", self.stroke)?;
        non_negative("chamber.seal_cavity_depth", self.seal_cavity_depth)?;
        check(
            "chamber.port_diameter",
            self.port_diameter,
            Bound::Excl(0.0),
            Bound::Incl(self.diameter),
        )?;
        non_negative("chamber.port_length", self.port_length)?;
        check(
            "chamber.discharge_coefficient",
            self.discharge_coefficient,
            Bound::Incl(0.0),
            Bound::Incl(1.0),
        )?;
        non_negative("chamber.heat_transfer", self.heat_transfer)
    }
}

/// The gas space between transfer port and pellet base before the shot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DeadSpace {
    /// Breech gap x_0 (seating depth plus spacing), m: volume A_b x_0 (section 5.1).
    Gap(f64),
    /// A dead volume given directly, m^3.
    Volume(f64),
}

/// Barrel (section 5.1).
#[derive(Clone, Debug, PartialEq)]
pub struct Barrel {
    /// Bore diameter D_b, m (4.5 mm).
    pub bore: f64,
    /// Barrel length L_m from the pellet's seated base to the muzzle, m.
    pub length: f64,
    /// Rifling twist rate T_R = 1 / L_R, turns per metre. Zero for a smooth bore.
    /// MODEL.md choice 4: one turn in 0.4064 m.
    pub twist_rate: f64,
    /// Gas space behind the seated pellet.
    pub dead_space: DeadSpace,
}

impl Barrel {
    /// Bore cross-section A_b, m^2.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * 0.25 * self.bore * self.bore
    }
    /// Dead volume behind the seated pellet, m^3.
    pub fn dead_volume(&self) -> f64 {
        match self.dead_space {
            DeadSpace::Gap(g) => g * self.area(),
            DeadSpace::Volume(v) => v,
        }
    }
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        positive("barrel.bore", self.bore)?;
        positive("barrel.length", self.length)?;
        non_negative("barrel.twist_rate", self.twist_rate)?;
        match self.dead_space {
            DeadSpace::Gap(g) => positive("barrel.breech_gap", g),
            DeadSpace::Volume(v) => positive("barrel.dead_volume", v),
        }
    }
}

/// Which pressure loads the pellet skirt in EQ 47 (MODEL.md choice 8).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SkirtPressure {
    /// Absolute breech pressure p_b, as EQ 47 is written (reference).
    #[default]
    Absolute,
    /// Gauge pressure max(p_b - p_a, 0).
    Gauge,
}

/// Pellet (section 5.1, Tables 3-5).
#[derive(Clone, Debug, PartialEq)]
pub struct Pellet {
    /// Mass m_b, kg.
    pub mass: f64,
    /// Axial moment of inertia I_b, kg m^2 (Table 5).
    pub inertia: f64,
    /// Force A_b (p_b - p_a) needed to start the pellet, N (Table 3).
    pub breaking_force: f64,
    /// Elastic (nose) friction G_n, N (Table 3).
    pub elastic_friction: f64,
    /// Skirt bearing depth delta_s of EQ 47, m (Table 3: 1.2 mm).
    pub skirt_depth: f64,
    /// Skirt friction coefficient mu of EQ 47, dimensionless (Table 4).
    pub skirt_friction: f64,
    /// Friction coefficient against the rifling lands (EQ 49); `None` uses the
    /// skirt coefficient, as the paper does.
    pub rifling_friction: Option<f64>,
}

impl Pellet {
    /// Coefficient used in the rifling friction G_r (EQ 49).
    pub fn rifling_mu(&self) -> f64 {
        self.rifling_friction.unwrap_or(self.skirt_friction)
    }
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        positive("pellet.mass", self.mass)?;
        non_negative("pellet.inertia", self.inertia)?;
        non_negative("pellet.breaking_force", self.breaking_force)?;
        non_negative("pellet.elastic_friction", self.elastic_friction)?;
        non_negative("pellet.skirt_depth", self.skirt_depth)?;
        non_negative("pellet.skirt_friction", self.skirt_friction)?;
        if let Some(mu) = self.rifling_friction {
            non_negative("pellet.rifling_friction", mu)?;
        }
        Ok(())
    }
}

/// The gun: spring, piston, chamber, barrel.
#[derive(Clone, Debug, PartialEq)]
pub struct Gun {
    /// Main spring.
    pub spring: Spring,
    /// Piston assembly.
    pub piston: Piston,
    /// Compression chamber and transfer port.
    pub chamber: Chamber,
    /// Barrel.
    pub barrel: Barrel,
    /// A gas ram pushing on the piston (with [`Spring::none`] for a gas-ram
    /// gun; beside a coil spring, their forces add). `None`: a coil spring
    /// alone.
    pub gas_ram: Option<crate::GasRam>,
}

impl Gun {
    /// Check every field and the cross-field constraints.
    pub fn validate(&self) -> Result<()> {
        self.spring.validate()?;
        if let Some(r) = &self.gas_ram {
            r.validate(self.chamber.stroke)?;
        } else if !self.spring.is_coil() {
            return Err(crate::ModelError::Inconsistent(
                "the gun has neither a coil spring nor a gas ram".into(),
            ));
        }
        self.piston.validate()?;
        self.chamber.validate()?;
        self.barrel.validate()?;
        self.spring.check_stroke(self.chamber.stroke)
    }
}

/// Spring representation (section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpringModel {
    /// Massless spring, piston mass M_p (EQ 1).
    Massless,
    /// Mass-corrected spring, moving mass M_p + m_s / 3 (EQ 2).
    MassCorrected,
    /// Finite-element spring with `n >= 1` segments (EQ 3-18).
    FiniteElement(usize),
}

impl SpringModel {
    /// Element count of the reference spring model (section 6.1).
    pub const REFERENCE_ELEMENTS: usize = 40;
    /// [`SpringModel::REFERENCE_ELEMENTS`] finite elements.
    pub const REFERENCE: SpringModel = SpringModel::FiniteElement(Self::REFERENCE_ELEMENTS);
}

impl Default for SpringModel {
    /// [`SpringModel::REFERENCE`].
    fn default() -> Self {
        Self::REFERENCE
    }
}

/// Modelling options where the paper leaves a choice (MODEL.md, Reference choices).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Spring representation. Default: 40 finite elements (section 6.1).
    pub spring_model: SpringModel,
    /// Transfer-channel approximation. Default: approximation 1 (lumped).
    pub channel: ChannelApprox,
    /// Piston restitution coefficient at the chamber end, in [0, 1]. Default 0.
    pub restitution: f64,
    /// Include the kinetic energy of the gas behind the pellet (EQ 36-39).
    /// Default false (MODEL.md choice 11).
    pub breech_kinetic_energy: bool,
    /// Which pressure loads the skirt (EQ 47). Default absolute.
    pub skirt_pressure: SkirtPressure,
    /// Relative pressure difference below which the square-root port law is
    /// regularised, dimensionless (MODEL.md choice 7). `None` (the default):
    /// [`DEFAULT_FLOW_REGULARISATION`] in the model, and a shot fired with a
    /// relative tolerance widens it to follow that tolerance (`airgun::fire`;
    /// MODEL.md choice 7 states the rule and its measured effect). `Some(d)`
    /// pins the width at `d`, in `[0, 0.1]`.
    pub flow_regularisation: Option<f64>,
    /// Velocity scale of the smoothed Coulomb friction of spring elements and
    /// guide, m/s. Default 1e-3. (Piston seal friction is exact Coulomb.)
    pub spring_friction_velocity: f64,
    /// Vent the chamber to the atmosphere (p_c = p_a, no port flow): a dry
    /// fire with the barrel removed; used by the closed-form tests.
    pub vented_chamber: bool,
}

impl Default for Options {
    /// [`Options::REFERENCE`].
    fn default() -> Self {
        Self::REFERENCE
    }
}

impl Options {
    /// The reference choices (MODEL.md, Reference choices).
    pub const REFERENCE: Options = Options {
        spring_model: SpringModel::REFERENCE,
        channel: ChannelApprox::Lumped,
        restitution: 0.0,
        breech_kinetic_energy: false,
        skirt_pressure: SkirtPressure::Absolute,
        flow_regularisation: None,
        spring_friction_velocity: 1e-3,
        vented_chamber: false,
    };
}

/// The port law's regularisation width when none is given, dimensionless:
/// the benchmark muzzle velocity changes by about 1e-8 relative between it
/// and the unregularised law (see the integrator tests).
pub const DEFAULT_FLOW_REGULARISATION: f64 = 1e-6;

/// A regularisation width is in `[0, 0.1]`.
pub(crate) fn check_flow_regularisation(d: f64) -> Result<()> {
    check(
        "options.flow_regularisation",
        d,
        Bound::Incl(0.0),
        Bound::Incl(0.1),
    )
}

/// Largest finite-element count accepted.
pub const MAX_ELEMENTS: usize = 1_000_000;

impl Options {
    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        if let SpringModel::FiniteElement(n) = self.spring_model {
            if n == 0 || n > MAX_ELEMENTS {
                return Err(ModelError::OutOfRange {
                    field: "options.elements".into(),
                    value: n as f64,
                    lo: Bound::Incl(1.0),
                    hi: Bound::Incl(MAX_ELEMENTS as f64),
                });
            }
        }
        check(
            "options.restitution",
            self.restitution,
            Bound::Incl(0.0),
            Bound::Incl(1.0),
        )?;
        if let Some(d) = self.flow_regularisation {
            check_flow_regularisation(d)?;
        }
        positive(
            "options.spring_friction_velocity",
            self.spring_friction_velocity,
        )
    }
}
