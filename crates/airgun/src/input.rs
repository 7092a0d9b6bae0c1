//! Human-readable input files (TOML). Every key carries its unit as a suffix
//! (`_mm`, `_m`, `_kg`, `_g`, `_kgf`, `_gpa`, ...); unknown keys are rejected.
//! Values are converted to SI here and nowhere else.

use crate::error::{Error, Result};
use crate::units::{GPA, GRAM, KGF, MM};
use airgun_model::{
    describe, Air, Barrel, Chamber, ChannelApprox, DeadSpace, Gun, ModelError, Options, Pellet,
    Piston, SkirtPressure, Spring, SpringModel, SpringSpec,
};
use serde::Deserialize;

/// A gun file: `[spring]`, `[piston]`, `[chamber]`, `[barrel]`, and the optional
/// `[air]` and `[model]` sections.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GunFile {
    /// Display name.
    pub name: Option<String>,
    /// Free text (source of the data).
    pub source: Option<String>,
    /// Main spring.
    pub spring: SpringIn,
    /// Piston assembly.
    pub piston: PistonIn,
    /// Chamber and transfer port.
    pub chamber: ChamberIn,
    /// Barrel.
    pub barrel: BarrelIn,
    /// Atmosphere and gas (defaults: MODEL.md choice 5).
    #[serde(default)]
    pub air: AirIn,
    /// Model options (defaults: the paper's reference choices).
    #[serde(default)]
    pub model: ModelIn,
}

/// `[spring]`: either wire geometry or catalogue rate and mass.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringIn {
    /// Free length, mm.
    pub free_length_mm: f64,
    /// Precompression including spacers, mm.
    pub precompression_mm: f64,
    /// Total guide friction, kgf. Default 0.
    #[serde(default)]
    pub guide_friction_kgf: f64,
    /// Total coils (wire geometry).
    pub total_coils: Option<f64>,
    /// Outside diameter, mm (wire geometry).
    pub outside_diameter_mm: Option<f64>,
    /// Wire diameter, mm (wire geometry).
    pub wire_diameter_mm: Option<f64>,
    /// Shear modulus, GPa (wire geometry). Default 78.08.
    pub shear_modulus_gpa: Option<f64>,
    /// Wire density, kg/m^3 (wire geometry). Default 7850.
    pub density_kg_m3: Option<f64>,
    /// Rate, N/m (catalogue).
    pub rate_n_per_m: Option<f64>,
    /// Mass of the active coils, kg (catalogue).
    pub mass_kg: Option<f64>,
    /// Solid length, mm (catalogue, optional).
    pub solid_length_mm: Option<f64>,
}

/// `[piston]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PistonIn {
    /// Piston assembly mass, kg.
    pub mass_kg: f64,
    /// Seal friction, kgf.
    pub seal_friction_kgf: f64,
}

/// `[chamber]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChamberIn {
    /// Bore, mm.
    pub diameter_mm: f64,
    /// Cocking stroke = swept length, mm.
    pub stroke_mm: f64,
    /// Seal-cavity compensation depth, mm. Default 0.
    #[serde(default)]
    pub seal_cavity_depth_mm: f64,
    /// Transfer-port diameter, mm.
    pub port_diameter_mm: f64,
    /// Transfer-channel length, mm.
    pub port_length_mm: f64,
    /// Discharge coefficient. Default 1.
    #[serde(default = "one")]
    pub discharge_coefficient: f64,
    /// Wall heat-transfer coefficient, W/(m^2 K). Default 0.
    #[serde(default)]
    pub heat_transfer_w_m2k: f64,
}

/// `[barrel]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarrelIn {
    /// Bore, mm.
    pub bore_mm: f64,
    /// Length from the seated pellet base to the muzzle, m.
    pub length_m: f64,
    /// Rifling twist, metres per turn; absent for a smooth bore.
    pub twist_m_per_turn: Option<f64>,
    /// Breech gap (seating depth plus spacing), mm.
    pub breech_gap_mm: Option<f64>,
    /// Dead volume behind the pellet, mm^3 (instead of the gap).
    pub dead_volume_mm3: Option<f64>,
}

/// `[air]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AirIn {
    /// Atmospheric pressure, Pa.
    pub pressure_pa: f64,
    /// Atmospheric temperature, K.
    pub temperature_k: f64,
    /// Gas constant, J/(kg K).
    pub gas_constant_j_kgk: f64,
    /// Ratio of specific heats.
    pub gamma: f64,
}

impl Default for AirIn {
    fn default() -> Self {
        let a = Air::default();
        Self {
            pressure_pa: a.pressure,
            temperature_k: a.temperature,
            gas_constant_j_kgk: a.gas_constant,
            gamma: a.gamma,
        }
    }
}

/// `[model]`: options where the paper leaves a choice.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelIn {
    /// `"fe"` (finite elements), `"mass-corrected"` or `"massless"`.
    pub spring_model: String,
    /// Finite-element count (for `"fe"`).
    pub elements: i64,
    /// `"lumped"` (approximation 1) or `"discharge"` (approximation 2).
    pub channel: String,
    /// Piston restitution coefficient.
    pub restitution: f64,
    /// Include the gas kinetic energy behind the pellet.
    pub breech_kinetic_energy: bool,
    /// `"absolute"` or `"gauge"`.
    pub skirt_pressure: String,
    /// Port-law regularisation width (relative pressure difference).
    pub flow_regularisation: f64,
    /// Velocity scale of smoothed spring friction, m/s.
    pub spring_friction_velocity_m_s: f64,
    /// Vent the chamber (dry fire without barrel).
    pub vented_chamber: bool,
}

impl Default for ModelIn {
    fn default() -> Self {
        let o = Options::default();
        Self {
            spring_model: "fe".into(),
            elements: 40,
            channel: "lumped".into(),
            restitution: o.restitution,
            breech_kinetic_energy: o.breech_kinetic_energy,
            skirt_pressure: "absolute".into(),
            flow_regularisation: o.flow_regularisation,
            spring_friction_velocity_m_s: o.spring_friction_velocity,
            vented_chamber: false,
        }
    }
}

/// A pellet file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PelletFile {
    /// Display name.
    pub name: Option<String>,
    /// Free text (source of the data).
    pub source: Option<String>,
    /// Mass, g.
    pub mass_g: f64,
    /// Axial moment of inertia, kg m^2.
    pub moment_of_inertia_kg_m2: f64,
    /// Breaking (start) force, kgf.
    pub breaking_force_kgf: f64,
    /// Elastic friction, kgf.
    pub elastic_friction_kgf: f64,
    /// Skirt bearing depth, mm.
    pub skirt_depth_mm: f64,
    /// Skirt friction coefficient.
    pub skirt_friction: f64,
    /// Rifling friction coefficient (default: the skirt coefficient).
    pub rifling_friction: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// Input key and unit scale (SI per input unit) of every model field.
const KEYS: &[(&str, &str, f64)] = &[
    ("spring.free_length", "spring.free_length_mm", MM),
    ("spring.precompression", "spring.precompression_mm", MM),
    ("spring.guide_friction", "spring.guide_friction_kgf", KGF),
    ("spring.total_coils", "spring.total_coils", 1.0),
    ("spring.outside_diameter", "spring.outside_diameter_mm", MM),
    ("spring.wire_diameter", "spring.wire_diameter_mm", MM),
    ("spring.shear_modulus", "spring.shear_modulus_gpa", GPA),
    ("spring.density", "spring.density_kg_m3", 1.0),
    ("spring.rate", "spring.rate_n_per_m", 1.0),
    ("spring.mass", "spring.mass_kg", 1.0),
    ("spring.solid_length", "spring.solid_length_mm", MM),
    ("piston.mass", "piston.mass_kg", 1.0),
    ("piston.seal_friction", "piston.seal_friction_kgf", KGF),
    ("chamber.diameter", "chamber.diameter_mm", MM),
    ("chamber.stroke", "chamber.stroke_mm", MM),
    (
        "chamber.seal_cavity_depth",
        "chamber.seal_cavity_depth_mm",
        MM,
    ),
    ("chamber.port_diameter", "chamber.port_diameter_mm", MM),
    ("chamber.port_length", "chamber.port_length_mm", MM),
    (
        "chamber.discharge_coefficient",
        "chamber.discharge_coefficient",
        1.0,
    ),
    ("chamber.heat_transfer", "chamber.heat_transfer_w_m2k", 1.0),
    ("barrel.bore", "barrel.bore_mm", MM),
    ("barrel.length", "barrel.length_m", 1.0),
    ("barrel.breech_gap", "barrel.breech_gap_mm", MM),
    ("barrel.dead_volume", "barrel.dead_volume_mm3", 1e-9),
    ("pellet.mass", "mass_g", GRAM),
    ("pellet.inertia", "moment_of_inertia_kg_m2", 1.0),
    ("pellet.breaking_force", "breaking_force_kgf", KGF),
    ("pellet.elastic_friction", "elastic_friction_kgf", KGF),
    ("pellet.skirt_depth", "skirt_depth_mm", MM),
    ("pellet.skirt_friction", "skirt_friction", 1.0),
    ("pellet.rifling_friction", "rifling_friction", 1.0),
    ("air.gas_constant", "air.gas_constant_j_kgk", 1.0),
    ("air.gamma", "air.gamma", 1.0),
    ("air.pressure", "air.pressure_pa", 1.0),
    ("air.temperature", "air.temperature_k", 1.0),
    ("options.elements", "model.elements", 1.0),
    ("options.restitution", "model.restitution", 1.0),
    (
        "options.flow_regularisation",
        "model.flow_regularisation",
        1.0,
    ),
    (
        "options.spring_friction_velocity",
        "model.spring_friction_velocity_m_s",
        1.0,
    ),
];

/// Translate a model error into the keys and units of the input files.
pub fn localise(err: ModelError, gun_origin: &str, pellet_origin: &str) -> Error {
    match err {
        ModelError::OutOfRange {
            field,
            value,
            lo,
            hi,
        } => {
            let origin = if field.starts_with("pellet.") {
                pellet_origin
            } else {
                gun_origin
            }
            .to_string();
            match KEYS.iter().find(|k| k.0 == field) {
                Some(&(_, key, scale)) => Error::Range {
                    origin,
                    key: key.into(),
                    value: value / scale,
                    allowed: describe(lo, hi, scale),
                },
                None => Error::Model(ModelError::OutOfRange {
                    field,
                    value,
                    lo,
                    hi,
                }),
            }
        }
        ModelError::Inconsistent(m) => Error::Invalid {
            origin: gun_origin.into(),
            message: m,
        },
        other => Error::Model(other),
    }
}

fn invalid(origin: &str, message: impl Into<String>) -> Error {
    Error::Invalid {
        origin: origin.into(),
        message: message.into(),
    }
}

impl GunFile {
    /// Convert to SI model parameters (range checks happen in the model).
    pub fn to_model(&self, origin: &str) -> Result<(Gun, Air, Options)> {
        let s = &self.spring;
        let wire = [
            s.total_coils.is_some(),
            s.outside_diameter_mm.is_some(),
            s.wire_diameter_mm.is_some(),
        ];
        let spec = if let Some(rate) = s.rate_n_per_m {
            if wire.iter().any(|&w| w) || s.shear_modulus_gpa.is_some() || s.density_kg_m3.is_some()
            {
                return Err(invalid(
                    origin,
                    "[spring] gives both rate_n_per_m and wire geometry; give one or the other",
                ));
            }
            let mass = s.mass_kg.ok_or_else(|| {
                invalid(
                    origin,
                    "[spring] with rate_n_per_m also needs mass_kg (active-coil mass)",
                )
            })?;
            SpringSpec::Rate {
                rate,
                mass,
                solid_length: s.solid_length_mm.map(|v| v * MM),
            }
        } else {
            if !wire.iter().all(|&w| w) {
                return Err(invalid(
                    origin,
                    "[spring] needs either rate_n_per_m and mass_kg, or total_coils, \
                     outside_diameter_mm and wire_diameter_mm",
                ));
            }
            if s.mass_kg.is_some() || s.solid_length_mm.is_some() {
                return Err(invalid(
                    origin,
                    "[spring] mass_kg and solid_length_mm belong to a rate_n_per_m spring; \
                     a wire spring derives them",
                ));
            }
            SpringSpec::Wire {
                total_coils: s.total_coils.unwrap_or_default(),
                outside_diameter: s.outside_diameter_mm.unwrap_or_default() * MM,
                wire_diameter: s.wire_diameter_mm.unwrap_or_default() * MM,
                shear_modulus: s.shear_modulus_gpa.unwrap_or(78.08) * GPA,
                density: s.density_kg_m3.unwrap_or(7850.0),
            }
        };
        let spring = Spring {
            spec,
            free_length: s.free_length_mm * MM,
            precompression: s.precompression_mm * MM,
            guide_friction: s.guide_friction_kgf * KGF,
        };
        let piston = Piston {
            mass: self.piston.mass_kg,
            seal_friction: self.piston.seal_friction_kgf * KGF,
        };
        let c = &self.chamber;
        let chamber = Chamber {
            diameter: c.diameter_mm * MM,
            stroke: c.stroke_mm * MM,
            seal_cavity_depth: c.seal_cavity_depth_mm * MM,
            port_diameter: c.port_diameter_mm * MM,
            port_length: c.port_length_mm * MM,
            discharge_coefficient: c.discharge_coefficient,
            heat_transfer: c.heat_transfer_w_m2k,
        };
        let b = &self.barrel;
        let dead_space = match (b.breech_gap_mm, b.dead_volume_mm3) {
            (Some(g), None) => DeadSpace::Gap(g * MM),
            (None, Some(v)) => DeadSpace::Volume(v * 1e-9),
            _ => {
                return Err(invalid(
                    origin,
                    "[barrel] needs exactly one of breech_gap_mm and dead_volume_mm3",
                ))
            }
        };
        let twist_rate = match b.twist_m_per_turn {
            None => 0.0,
            Some(l) if l.is_finite() && l > 0.0 => 1.0 / l,
            Some(l) => {
                return Err(Error::Range {
                    origin: origin.into(),
                    key: "barrel.twist_m_per_turn".into(),
                    value: l,
                    allowed: "> 0 (omit the key for a smooth bore)".into(),
                })
            }
        };
        let barrel = Barrel {
            bore: b.bore_mm * MM,
            length: b.length_m,
            twist_rate,
            dead_space,
        };
        let air = Air {
            gas_constant: self.air.gas_constant_j_kgk,
            gamma: self.air.gamma,
            pressure: self.air.pressure_pa,
            temperature: self.air.temperature_k,
        };
        let options = self.model.to_options(origin)?;
        Ok((
            Gun {
                spring,
                piston,
                chamber,
                barrel,
            },
            air,
            options,
        ))
    }
}

impl ModelIn {
    fn to_options(&self, origin: &str) -> Result<Options> {
        let choice = |key: &str, v: &str, allowed: &str| {
            invalid(
                origin,
                format!("model.{key} = \"{v}\" is not one of {allowed}"),
            )
        };
        let spring_model = match self.spring_model.as_str() {
            "fe" | "finite-element" => {
                if self.elements < 1 || self.elements > airgun_model::MAX_ELEMENTS as i64 {
                    return Err(Error::Range {
                        origin: origin.into(),
                        key: "model.elements".into(),
                        value: self.elements as f64,
                        allowed: format!(">= 1 and <= {}", airgun_model::MAX_ELEMENTS),
                    });
                }
                SpringModel::FiniteElement(self.elements as usize)
            }
            "mass-corrected" => SpringModel::MassCorrected,
            "massless" => SpringModel::Massless,
            v => {
                return Err(choice(
                    "spring_model",
                    v,
                    "\"fe\", \"mass-corrected\", \"massless\"",
                ))
            }
        };
        let channel = match self.channel.as_str() {
            "lumped" => ChannelApprox::Lumped,
            "discharge" => ChannelApprox::Discharge,
            "neglected" => ChannelApprox::Neglected,
            v => {
                return Err(choice(
                    "channel",
                    v,
                    "\"lumped\", \"discharge\", \"neglected\"",
                ))
            }
        };
        let skirt_pressure = match self.skirt_pressure.as_str() {
            "absolute" => SkirtPressure::Absolute,
            "gauge" => SkirtPressure::Gauge,
            v => return Err(choice("skirt_pressure", v, "\"absolute\", \"gauge\"")),
        };
        Ok(Options {
            spring_model,
            channel,
            restitution: self.restitution,
            breech_kinetic_energy: self.breech_kinetic_energy,
            skirt_pressure,
            flow_regularisation: self.flow_regularisation,
            spring_friction_velocity: self.spring_friction_velocity_m_s,
            vented_chamber: self.vented_chamber,
        })
    }
}

impl PelletFile {
    /// Convert to SI.
    pub fn to_model(&self) -> Pellet {
        Pellet {
            mass: self.mass_g * GRAM,
            inertia: self.moment_of_inertia_kg_m2,
            breaking_force: self.breaking_force_kgf * KGF,
            elastic_friction: self.elastic_friction_kgf * KGF,
            skirt_depth: self.skirt_depth_mm * MM,
            skirt_friction: self.skirt_friction,
            rifling_friction: self.rifling_friction,
        }
    }
}
