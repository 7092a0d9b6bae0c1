//! The main spring: rate and mass from wire geometry (EQ 12-16) or from a
//! catalogue, and the geometry of the cocked spring (MODEL.md choice 3).

use crate::error::{check, non_negative, positive, Bound, ModelError, Result};
use std::f64::consts::PI;

/// How the spring is specified.
#[derive(Clone, Debug, PartialEq)]
pub enum SpringSpec {
    /// Helical compression spring with ground ends, from its wire geometry.
    Wire {
        /// Total number of coils N_t (Table 1: 43). Active coils N_a = N_t - 2 (EQ 13).
        total_coils: f64,
        /// Outside coil diameter, m (Table 1: 17.78 mm).
        outside_diameter: f64,
        /// Wire diameter D_w, m (Table 1: 3.02 mm).
        wire_diameter: f64,
        /// Shear modulus G, Pa ([`SpringSpec::STEEL_SHEAR_MODULUS`] for steel).
        shear_modulus: f64,
        /// Density of the wire rho_s, kg/m^3 ([`SpringSpec::STEEL_DENSITY`] for steel).
        density: f64,
    },
    /// No coil spring: a gas ram drives the piston ([`crate::GasRam`]).
    None,
    /// A measured force against compression ([`crate::ForceTable`]).
    Table {
        /// Force against compression from the free length.
        table: crate::ForceTable,
        /// Mass of the active coils m_s, kg.
        mass: f64,
        /// Solid length, m; `None` skips the solid-length check.
        solid_length: Option<f64>,
    },
    /// Spring given directly by catalogue values.
    Rate {
        /// Spring rate k_a, N/m.
        rate: f64,
        /// Mass of the active coils m_s, kg.
        mass: f64,
        /// Solid (fully closed) length, m; `None` skips the solid-length check.
        solid_length: Option<f64>,
    },
}

impl SpringSpec {
    /// Shear modulus of spring steel, Pa (MODEL.md choice 2).
    pub const STEEL_SHEAR_MODULUS: f64 = 78.08e9;
    /// Density of spring-steel wire, kg/m^3 (MODEL.md choice 2).
    pub const STEEL_DENSITY: f64 = 7850.0;
}

/// The main spring as installed.
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// Rate and mass specification.
    pub spec: SpringSpec,
    /// Free length h, m (Table 1: 285.75 mm).
    pub free_length: f64,
    /// Precompression at rest, spacers included, m (Table 1: 52.705 mm).
    pub precompression: f64,
    /// Total Coulomb friction of the spring on its guide, N, shared equally by
    /// the moving spring nodes (Table 1: none measurable).
    pub guide_friction: f64,
}

impl Spring {
    /// No coil spring (a gas-ram gun), for a chamber of stroke `stroke` (m):
    /// its geometry places the cocked piston at 0.
    pub fn none(stroke: f64) -> Self {
        Self {
            spec: SpringSpec::None,
            free_length: stroke,
            precompression: 0.0,
            guide_friction: 0.0,
        }
    }

    /// Whether there is a coil spring.
    pub fn is_coil(&self) -> bool {
        self.spec != SpringSpec::None
    }

    /// Active coils, mean radius, wire diameter: (N_a, R_s, D_w) for a wire spec.
    fn wire_geometry(&self) -> Option<(f64, f64, f64)> {
        match self.spec {
            SpringSpec::Wire {
                total_coils,
                outside_diameter,
                wire_diameter,
                ..
            } => Some((
                total_coils - 2.0,
                0.5 * (outside_diameter - wire_diameter),
                wire_diameter,
            )),
            SpringSpec::Rate { .. } | SpringSpec::None | SpringSpec::Table { .. } => None,
        }
    }

    /// Overall rate k_a, N/m: EQ 12, `k_a = G D_w^4 / (64 N_a R_s^3)`; for
    /// a force table its largest slope (what bounds the chain's frequency).
    pub fn rate(&self) -> f64 {
        if let SpringSpec::Table { table, .. } = &self.spec {
            return table.max_stiffness();
        }
        match self.spec {
            SpringSpec::Wire { shear_modulus, .. } => {
                let (na, rs, dw) = self.wire_geometry().expect("wire");
                shear_modulus * dw.powi(4) / (64.0 * na * rs.powi(3))
            }
            SpringSpec::Rate { rate, .. } => rate,
            SpringSpec::None | SpringSpec::Table { .. } => 0.0,
        }
    }

    /// Mass of the active coils m_s, kg: n times EQ 16, `pi^2 D_w^2 rho_s R_s N_a / 2`.
    pub fn mass(&self) -> f64 {
        match self.spec {
            SpringSpec::Wire { density, .. } => {
                let (na, rs, dw) = self.wire_geometry().expect("wire");
                PI * PI * dw * dw * density * rs * na / 2.0
            }
            SpringSpec::Rate { mass, .. } | SpringSpec::Table { mass, .. } => mass,
            SpringSpec::None => 0.0,
        }
    }

    /// Solid length, m: `N_t D_w` for a wire spring.
    pub fn solid_length(&self) -> Option<f64> {
        match self.spec {
            SpringSpec::Wire {
                total_coils,
                wire_diameter,
                ..
            } => Some(total_coils * wire_diameter),
            SpringSpec::Rate { solid_length, .. } | SpringSpec::Table { solid_length, .. } => {
                solid_length
            }
            SpringSpec::None => None,
        }
    }

    /// Length of the cocked spring for a given stroke, m (MODEL.md choice 3).
    pub fn cocked_length(&self, stroke: f64) -> f64 {
        self.free_length - self.precompression - stroke
    }

    /// Elastic energy stored in the cocked spring, J: `k_a (x_pre + L)^2 / 2`
    /// (the table's integral for a force table).
    pub fn cocked_energy(&self, stroke: f64) -> f64 {
        let d = self.precompression + stroke;
        match &self.spec {
            SpringSpec::Table { table, .. } => table.energy(d),
            _ => 0.5 * self.rate() * d * d,
        }
    }

    /// Check every field.
    pub fn validate(&self) -> Result<()> {
        match self.spec {
            SpringSpec::Wire {
                total_coils,
                outside_diameter,
                wire_diameter,
                shear_modulus,
                density,
            } => {
                check(
                    "spring.total_coils",
                    total_coils,
                    Bound::Excl(2.0),
                    Bound::None,
                )?;
                positive("spring.wire_diameter", wire_diameter)?;
                check(
                    "spring.outside_diameter",
                    outside_diameter,
                    Bound::Excl(wire_diameter),
                    Bound::None,
                )?;
                positive("spring.shear_modulus", shear_modulus)?;
                positive("spring.density", density)?;
            }
            SpringSpec::Rate {
                rate,
                mass,
                solid_length,
            } => {
                positive("spring.rate", rate)?;
                non_negative("spring.mass", mass)?;
                if let Some(s) = solid_length {
                    non_negative("spring.solid_length", s)?;
                }
            }
            SpringSpec::Table {
                mass, solid_length, ..
            } => {
                non_negative("spring.mass", mass)?;
                if let Some(s) = solid_length {
                    non_negative("spring.solid_length", s)?;
                }
            }
            SpringSpec::None => return Ok(()),
        }
        positive("spring.free_length", self.free_length)?;
        check(
            "spring.precompression",
            self.precompression,
            Bound::Incl(0.0),
            Bound::Excl(self.free_length),
        )?;
        non_negative("spring.guide_friction", self.guide_friction)
    }

    /// The cocked spring must be longer than its solid length.
    pub fn check_stroke(&self, stroke: f64) -> Result<()> {
        if !self.is_coil() {
            return Ok(());
        }
        if let SpringSpec::Table { table, .. } = &self.spec {
            let full = self.precompression + stroke;
            if table.max_compression() < full * (1.0 - 1e-12) {
                return Err(ModelError::Inconsistent(format!(
                    "the spring's force table ends at a compression of {:.6} m, short of full cock \
                     at {full:.6} m (precompression {} m + stroke {stroke} m): extend the table",
                    table.max_compression(),
                    self.precompression
                )));
            }
        }
        let cocked = self.cocked_length(stroke);
        let solid = self.solid_length().unwrap_or(0.0);
        if cocked <= solid {
            return Err(ModelError::Inconsistent(format!(
                "the cocked spring would be {cocked:.6} m long (free length {} m - precompression {} m - \
                 stroke {stroke} m), which is not longer than its solid length {solid:.6} m; \
                 reduce spring.precompression or chamber.stroke",
                self.free_length, self.precompression
            )));
        }
        Ok(())
    }
}

/// The shear stress in a wire spring at a deflection, with Wahl's curvature
/// correction (stress check of `airgun shot`; MODEL.md, "Spring stress").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpringStress {
    /// Spring index `C = D / D_w` (mean coil diameter over wire diameter).
    pub index: f64,
    /// Wahl factor `K_W = (4C - 1) / (4C - 4) + 0.615 / C`.
    pub wahl_factor: f64,
    /// Force at the deflection, N.
    pub force: f64,
    /// Corrected shear stress `tau = K_W 8 F D / (pi D_w^3)`, Pa.
    pub stress: f64,
    /// Minimum tensile strength of music wire (ASTM A228) of this diameter,
    /// `S_ut = 2211 MPa (D_w / 1 mm)^-0.145`, Pa.
    pub tensile_strength: f64,
    /// Torsional stress allowed without set in a spring not set-removed:
    /// 45 % of `S_ut` (music and oil-tempered wire, static service), Pa.
    pub limit: f64,
    /// The same for a set-removed (pre-set) spring: 65 % of `S_ut`, Pa.
    pub limit_set_removed: f64,
}

impl Spring {
    /// The shear stress at a total deflection `deflection` (m, from the free
    /// length) for a wire spring; `None` for a catalogue spring.
    pub fn stress_at(&self, deflection: f64) -> Option<SpringStress> {
        let (_, rs, dw) = self.wire_geometry()?;
        let d = 2.0 * rs;
        let index = d / dw;
        let wahl_factor = (4.0 * index - 1.0) / (4.0 * index - 4.0) + 0.615 / index;
        let force = self.rate() * deflection;
        let stress = wahl_factor * 8.0 * force * d / (PI * dw.powi(3));
        let tensile_strength = 2211e6 * (dw / 1e-3).powf(-0.145);
        Some(SpringStress {
            index,
            wahl_factor,
            force,
            stress,
            tensile_strength,
            limit: 0.45 * tensile_strength,
            limit_set_removed: 0.65 * tensile_strength,
        })
    }
}

#[cfg(test)]
mod stress_tests {
    use super::*;

    #[test]
    fn wahl_stress_of_the_benchmark_spring_by_hand() {
        // Table 1: 43 coils, 17.78 mm outside, 3.02 mm wire; full cock is
        // 52.705 + 100 mm of deflection.
        let s = Spring {
            spec: SpringSpec::Wire {
                total_coils: 43.0,
                outside_diameter: 17.78e-3,
                wire_diameter: 3.02e-3,
                shear_modulus: SpringSpec::STEEL_SHEAR_MODULUS,
                density: SpringSpec::STEEL_DENSITY,
            },
            free_length: 285.75e-3,
            precompression: 52.705e-3,
            guide_friction: 0.0,
        };
        let st = s.stress_at(152.705e-3).unwrap();
        // C = 14.76 / 3.02 = 4.8874; K_W = 18.5497 / 15.5497 + 0.615 / 4.8874.
        assert!((st.index - 4.887_417).abs() < 1e-5, "{}", st.index);
        assert!(
            (st.wahl_factor - 1.318_763_5).abs() < 1e-6,
            "{}",
            st.wahl_factor
        );
        // F = k delta; tau = K_W 8 F D / (pi D_w^3).
        let f = s.rate() * 152.705e-3;
        let tau = 1.318_763 * 8.0 * f * 14.76e-3 / (PI * 3.02e-3_f64.powi(3));
        assert!((st.stress / tau - 1.0).abs() < 1e-5);
        // S_ut = 2211 MPa * 3.02^-0.145.
        assert!((st.tensile_strength / 1e6 - 2211.0 * 3.02_f64.powf(-0.145)).abs() < 1e-6);
        assert!(
            st.stress > st.limit_set_removed,
            "the RS2 spring takes a set"
        );
        let catalogue = Spring {
            spec: SpringSpec::Rate {
                rate: 6158.0,
                mass: 0.107,
                solid_length: None,
            },
            ..s
        };
        assert!(catalogue.stress_at(0.1).is_none());
    }
}
