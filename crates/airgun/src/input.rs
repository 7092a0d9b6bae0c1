//! The input files (TOML, decoded against [`crate::keys`]) converted to the
//! model's SI parameters: the spring's two forms, the barrel's dead space,
//! the model choices; and the model's range errors put back into the keys
//! and units of the files ([`localise`]).

use crate::error::{Error, Result};
use crate::keys::{by_field, DefaultValue, Key, Kind, Values, GUN_KEYS};
use crate::units::MM;
use airgun_model::{
    describe, Air, Barrel, Chamber, ChannelApprox, DeadSpace, ForceTable, GasRam, Gun, ModelError,
    Options, Pellet, Piston, SkirtPressure, Spring, SpringModel, SpringSpec,
};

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
            match by_field(&field) {
                Some(Key { key, kind, .. }) => {
                    let si = match kind {
                        Kind::Number { si } => *si,
                        _ => 1.0,
                    };
                    Error::Range {
                        origin,
                        key: (*key).into(),
                        value: value / si,
                        allowed: describe(lo, hi, si),
                    }
                }
                None => Error::Model(ModelError::OutOfRange {
                    field,
                    value,
                    lo,
                    hi,
                }),
            }
        }
        ModelError::NoClearance {
            volume,
            swept,
            ratio,
            min_depth,
        } => {
            // Rounded up to two significant digits, so that the value named
            // is accepted.
            let mm = min_depth / MM;
            let digits = 1 - mm.log10().floor() as i32;
            let step = 10f64.powi(-digits);
            let mm = format!("{:.*}", digits.max(0) as usize, (mm / step).ceil() * step);
            let left = volume / 1e-9;
            let left = if left == 0.0 {
                "0".to_string()
            } else if left >= 1e-3 {
                format!("{left:.3}")
            } else {
                format!("{left:.1e}")
            };
            Error::Invalid {
                origin: gun_origin.into(),
                message: format!(
                    "the chamber keeps {left} mm^3 of gas volume at the end of the stroke (seal \
                     cavity plus transfer channel), below {ratio:e} of its swept volume {:.0} mm^3: \
                     with no clearance the remaining gas has no volume to be in as the piston \
                     arrives, and the model's gas state is undefined (MODEL.md, reference choice \
                     14); set chamber.seal_cavity_depth_mm >= {mm} (or a longer \
                     chamber.port_length_mm)",
                    swept / 1e-9,
                ),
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

/// A decoded gun file as SI model parameters (range checks happen in the
/// model).
pub fn gun(v: &Values) -> Result<(Gun, Air, Options)> {
    let origin = v.origin();
    let given = |key: &str| v.raw(key).is_some();
    let wire = [
        given("spring.total_coils"),
        given("spring.outside_diameter_mm"),
        given("spring.wire_diameter_mm"),
    ];
    let ram = gas_ram(v)?;
    let table = force_table(v)?;
    // A coil spring is given by any of its keys that have no default (the
    // guide friction defaults to 0 for a gas ram too).
    let coil = GUN_KEYS.iter().any(|k| {
        k.key.starts_with("spring.") && k.default == DefaultValue::Optional && given(k.key)
    });
    let spec = if !coil {
        if ram.is_none() {
            return Err(invalid(
                origin,
                "the gun needs a [spring] (free_length_mm, precompression_mm, and rate_n_per_m \
                 with mass_kg or the wire geometry) or a [gas_ram]",
            ));
        }
        SpringSpec::None
    } else if let Some(table) = table {
        if given("spring.rate_n_per_m") || wire.iter().any(|&w| w) {
            return Err(invalid(
                origin,
                "[spring] gives a force table and a rate or wire geometry; give one of them",
            ));
        }
        let mass = v.si("spring.mass_kg").ok_or_else(|| {
            invalid(
                origin,
                "[spring] with a force table also needs mass_kg (active-coil mass)",
            )
        })?;
        SpringSpec::Table {
            table,
            mass,
            solid_length: v.si("spring.solid_length_mm"),
        }
    } else if let Some(rate) = v.si("spring.rate_n_per_m") {
        if wire.iter().any(|&w| w)
            || given("spring.shear_modulus_gpa")
            || given("spring.density_kg_m3")
        {
            return Err(invalid(
                origin,
                "[spring] gives both rate_n_per_m and wire geometry; give one or the other",
            ));
        }
        let mass = v.si("spring.mass_kg").ok_or_else(|| {
            invalid(
                origin,
                "[spring] with rate_n_per_m also needs mass_kg (active-coil mass)",
            )
        })?;
        SpringSpec::Rate {
            rate,
            mass,
            solid_length: v.si("spring.solid_length_mm"),
        }
    } else {
        if !wire.iter().all(|&w| w) {
            return Err(invalid(
                origin,
                "[spring] needs either rate_n_per_m and mass_kg, or total_coils, \
                 outside_diameter_mm and wire_diameter_mm",
            ));
        }
        if given("spring.mass_kg") || given("spring.solid_length_mm") {
            return Err(invalid(
                origin,
                "[spring] mass_kg and solid_length_mm belong to a rate_n_per_m spring; \
                 a wire spring derives them",
            ));
        }
        let si = |key: &str| v.si(key).unwrap_or_default();
        SpringSpec::Wire {
            total_coils: si("spring.total_coils"),
            outside_diameter: si("spring.outside_diameter_mm"),
            wire_diameter: si("spring.wire_diameter_mm"),
            shear_modulus: v
                .si("spring.shear_modulus_gpa")
                .unwrap_or(SpringSpec::STEEL_SHEAR_MODULUS),
            density: v
                .si("spring.density_kg_m3")
                .unwrap_or(SpringSpec::STEEL_DENSITY),
        }
    };
    // Every key below has a default or is required (crate::keys).
    let si = |key: &str| v.si(key).expect("a required key or one with a default");
    let spring = if spec == SpringSpec::None {
        Spring::none(si("chamber.stroke_mm"))
    } else {
        let required = |key: &str| {
            v.si(key)
                .ok_or_else(|| invalid(origin, format!("missing field `{key}`")))
        };
        Spring {
            spec,
            free_length: required("spring.free_length_mm")?,
            precompression: required("spring.precompression_mm")?,
            guide_friction: si("spring.guide_friction_kgf"),
        }
    };
    let piston = Piston {
        mass: si("piston.mass_kg"),
        seal_friction: si("piston.seal_friction_kgf"),
    };
    let chamber = Chamber {
        diameter: si("chamber.diameter_mm"),
        stroke: si("chamber.stroke_mm"),
        seal_cavity_depth: si("chamber.seal_cavity_depth_mm"),
        port_diameter: si("chamber.port_diameter_mm"),
        port_length: si("chamber.port_length_mm"),
        discharge_coefficient: si("chamber.discharge_coefficient"),
        heat_transfer: si("chamber.heat_transfer_w_m2k"),
    };
    let dead_space = match (v.si("barrel.breech_gap_mm"), v.si("barrel.dead_volume_mm3")) {
        (Some(g), None) => DeadSpace::Gap(g),
        (None, Some(vol)) => DeadSpace::Volume(vol),
        _ => {
            return Err(invalid(
                origin,
                "[barrel] needs exactly one of breech_gap_mm and dead_volume_mm3",
            ))
        }
    };
    let twist_rate = match v.si("barrel.twist_m_per_turn") {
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
        bore: si("barrel.bore_mm"),
        length: si("barrel.length_m"),
        twist_rate,
        dead_space,
    };
    let air = Air {
        gas_constant: si("air.gas_constant_j_kgk"),
        gamma: si("air.gamma"),
        pressure: si("air.pressure_pa"),
        temperature: si("air.temperature_k"),
    };
    let options = options(v)?;
    Ok((
        Gun {
            spring,
            piston,
            chamber,
            barrel,
            gas_ram: ram,
        },
        air,
        options,
    ))
}

/// The spring's force table, if given: `table_compression_mm` (or `_in`)
/// and `table_force_n` (or `_kgf`, `_lbf`), one of each, as long as each
/// other; rows that break monotonicity are named.
fn force_table(v: &Values) -> Result<Option<ForceTable>> {
    let origin = v.origin();
    let one = |keys: &[&str]| -> Result<Option<Vec<f64>>> {
        let given: Vec<&str> = keys
            .iter()
            .copied()
            .filter(|k| v.list_si(k).is_some())
            .collect();
        match given.as_slice() {
            [] => Ok(None),
            [k] => Ok(v.list_si(k)),
            _ => Err(invalid(
                origin,
                format!(
                    "`{}` give the same table in two units: give one",
                    given.join("` and `")
                ),
            )),
        }
    };
    let c = one(&["spring.table_compression_mm", "spring.table_compression_in"])?;
    let f = one(&[
        "spring.table_force_n",
        "spring.table_force_kgf",
        "spring.table_force_lbf",
    ])?;
    match (c, f) {
        (None, None) => Ok(None),
        (Some(c), Some(f)) => ForceTable::new(c, f)
            .map(Some)
            .map_err(|e| invalid(origin, e.to_string())),
        _ => Err(invalid(
            origin,
            "[spring] force table: give both table_compression_mm and table_force_n \
             (compression from the free length, and the force there)",
        )),
    }
}

/// The `[gas_ram]` section, if any: all of rod diameter, charge pressure
/// (gauge, made absolute with the air's pressure), swept and dead volume;
/// the exponent defaults to 1.4.
fn gas_ram(v: &Values) -> Result<Option<GasRam>> {
    let keys = [
        "gas_ram.rod_diameter_mm",
        "gas_ram.charge_pressure_bar",
        "gas_ram.swept_volume_cm3",
        "gas_ram.dead_volume_cm3",
    ];
    let given: Vec<Option<f64>> = keys.iter().map(|k| v.si(k)).collect();
    if given.iter().all(Option::is_none) && v.raw("gas_ram.exponent").is_none() {
        return Ok(None);
    }
    if let Some(i) = given.iter().position(Option::is_none) {
        return Err(invalid(
            v.origin(),
            format!(
                "[gas_ram] needs rod_diameter_mm, charge_pressure_bar, swept_volume_cm3 and \
                 dead_volume_cm3; `{}` is missing",
                keys[i]
            ),
        ));
    }
    let p_air = v.si("air.pressure_pa").expect("a key with a default");
    Ok(Some(GasRam {
        rod_diameter: given[0].expect("given"),
        charge_pressure: given[1].expect("given") + p_air,
        swept_volume: given[2].expect("given"),
        dead_volume: given[3].expect("given"),
        exponent: v.si("gas_ram.exponent").unwrap_or(1.4),
    }))
}

fn options(v: &Values) -> Result<Options> {
    let origin = v.origin();
    let text = |key: &str| v.text(key).expect("a choice with a default").to_string();
    let elements = v.integer("model.elements");
    let spring_model = match text("model.spring_model").as_str() {
        "fe" | "finite-element" => {
            if elements < 1 || elements > airgun_model::MAX_ELEMENTS as i64 {
                return Err(Error::Range {
                    origin: origin.into(),
                    key: "model.elements".into(),
                    value: elements as f64,
                    allowed: format!(">= 1 and <= {}", airgun_model::MAX_ELEMENTS),
                });
            }
            SpringModel::FiniteElement(elements as usize)
        }
        "mass-corrected" => SpringModel::MassCorrected,
        "massless" => SpringModel::Massless,
        other => unreachable!("keys::decode checked the choice {other}"),
    };
    let channel = match text("model.channel").as_str() {
        "lumped" => ChannelApprox::Lumped,
        "discharge" => ChannelApprox::Discharge,
        "neglected" => ChannelApprox::Neglected,
        other => unreachable!("keys::decode checked the choice {other}"),
    };
    let skirt_pressure = match text("model.skirt_pressure").as_str() {
        "absolute" => SkirtPressure::Absolute,
        "gauge" => SkirtPressure::Gauge,
        other => unreachable!("keys::decode checked the choice {other}"),
    };
    let si = |key: &str| v.si(key).expect("a key with a default");
    Ok(Options {
        spring_model,
        channel,
        restitution: si("model.restitution"),
        breech_kinetic_energy: v.flag("model.breech_kinetic_energy"),
        skirt_pressure,
        flow_regularisation: v.si("model.flow_regularisation"),
        spring_friction_velocity: si("model.spring_friction_velocity_m_s"),
        vented_chamber: v.flag("model.vented_chamber"),
    })
}

/// A decoded pellet file in SI.
pub fn pellet(v: &Values) -> Pellet {
    let si = |key: &str| v.si(key).expect("a required pellet key");
    Pellet {
        mass: si("mass_g"),
        inertia: si("moment_of_inertia_kg_m2"),
        breaking_force: si("breaking_force_kgf"),
        elastic_friction: si("elastic_friction_kgf"),
        skirt_depth: si("skirt_depth_mm"),
        skirt_friction: si("skirt_friction"),
        rifling_friction: v.si("rifling_friction"),
    }
}
