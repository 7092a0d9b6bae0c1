//! A gas ram (gas spring, "nitro piston") driving the piston: a sealed
//! cylinder of gas whose rod pushes on the piston, compressed by cocking
//! (MODEL.md, "Gas ram"; reference choice 16).

use crate::error::{check, positive, Bound, ModelError, Result};
use crate::scalar::Scalar;

/// A gas ram, as specified.
#[derive(Clone, Debug, PartialEq)]
pub struct GasRam {
    /// Rod (or bore) diameter D_r, m: the gas pushes on `A_r = pi D_r^2 / 4`.
    pub rod_diameter: f64,
    /// Absolute charge pressure p_r at full extension of the ram, Pa.
    pub charge_pressure: f64,
    /// Volume swept by the rod over the ram's own stroke, V_s, m^3 (at least
    /// `A_r L`: the ram is fully compressed at full cock).
    pub swept_volume: f64,
    /// Gas volume left at full compression, V_d, m^3.
    pub dead_volume: f64,
    /// Polytropic exponent n of the compression (1.4: adiabatic air or
    /// nitrogen; 1: isothermal).
    pub exponent: f64,
}

impl GasRam {
    /// Rod area A_r, m^2.
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * 0.25 * self.rod_diameter * self.rod_diameter
    }

    /// Check every field and that the ram's stroke covers the piston's
    /// `stroke` (m).
    pub fn validate(&self, stroke: f64) -> Result<()> {
        positive("gas_ram.rod_diameter", self.rod_diameter)?;
        positive("gas_ram.charge_pressure", self.charge_pressure)?;
        positive("gas_ram.swept_volume", self.swept_volume)?;
        positive("gas_ram.dead_volume", self.dead_volume)?;
        check(
            "gas_ram.exponent",
            self.exponent,
            Bound::Incl(1.0),
            Bound::Incl(1.7),
        )?;
        let needed = self.area() * stroke;
        if self.swept_volume < needed * (1.0 - 1e-9) {
            return Err(ModelError::Inconsistent(format!(
                "the gas ram's swept volume {:.6e} m^3 is less than its rod area times the \
                 piston stroke ({needed:.6e} m^3): the rod would leave the ram before the piston \
                 reaches the chamber end",
                self.swept_volume
            )));
        }
        Ok(())
    }
}

/// The ram's constants on the hot path: `p(s) = p_r (V_e / (V_d + A_r s))^n`
/// at piston travel `s` (0 at full cock), `V_e = V_d + V_s`.
#[derive(Clone, Debug)]
pub(crate) struct Ram {
    a_r: f64,
    v_d: f64,
    v_e: f64,
    p_r: f64,
    n: f64,
    p_a: f64,
    /// Travel at the end of the piston's stroke, m.
    stroke: f64,
}

impl Ram {
    pub(crate) fn new(r: &GasRam, p_a: f64, stroke: f64) -> Self {
        Self {
            a_r: r.area(),
            v_d: r.dead_volume,
            v_e: r.dead_volume + r.swept_volume,
            p_r: r.charge_pressure,
            n: r.exponent,
            p_a,
            stroke,
        }
    }

    /// Gas volume at travel `s`, m^3.
    fn volume<S: Scalar>(&self, s: S) -> S {
        s * self.a_r + self.v_d
    }

    /// Force on the piston at travel `s` (m), N, forward positive:
    /// `F_r = (p_r (V_e / V(s))^n - p_a) A_r`, the rod's far end in the air.
    pub(crate) fn force<S: Scalar>(&self, s: S) -> S {
        let ratio = (self.volume(s) * (1.0 / self.v_e)).powf(-self.n);
        (ratio * self.p_r - self.p_a) * self.a_r
    }

    /// Stiffness `-dF_r/ds` at travel `s`, N/m: `n p(s) A_r^2 / V(s)`.
    pub(crate) fn stiffness(&self, s: f64) -> f64 {
        let v = self.volume(s);
        self.n * self.p_r * (self.v_e / v).powf(self.n) * self.a_r * self.a_r / v
    }

    /// Energy the ram can still give the piston from travel `s` to the end
    /// of the stroke, J: `int_s^L F_r ds = int_{V(s)}^{V(L)} (p - p_a) dV`;
    /// its rate is `-F_r v`.
    pub(crate) fn energy(&self, s: f64) -> f64 {
        let (v0, v1) = (self.volume(s), self.volume(self.stroke));
        let gas = if (self.n - 1.0).abs() < 1e-12 {
            self.p_r * self.v_e * (v1 / v0).ln()
        } else {
            self.p_r * self.v_e.powf(self.n) * (v1.powf(1.0 - self.n) - v0.powf(1.0 - self.n))
                / (1.0 - self.n)
        };
        gas - self.p_a * (v1 - v0)
    }
}
