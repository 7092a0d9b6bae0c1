//! Transfer-port flow: isentropic nozzle, subsonic or choked, in both
//! directions (EQ 19-25, MODEL.md choices 6-7).
//!
//! With upstream (higher-pressure) stagnation state `p_u, T_u` and downstream
//! pressure `p_l`, the pressure ratio is `r = p_l / p_u`, the critical ratio
//! `r* = (2/(gamma+1))^(gamma/(gamma-1))` (EQ 19) and the discharge pressure
//! `p_d = p_u max(r, r*)`. Eliminating the Mach number (EQ 20), discharge
//! temperature (EQ 21), sound speed (EQ 22) and density (EQ 25) from EQ 23
//! gives the mass flux per unit area
//!
//! `mdot = p_u sqrt(2 gamma / ((gamma-1) R T_u)) sqrt(phi(r_d))`,
//! `phi(r) = r^(2/gamma) - r^((gamma+1)/gamma)`.
//!
//! Writing `phi(r) = x g(r)` with `x = 1 - r` isolates the square-root
//! singularity at equal pressures; `sqrt(x)` is replaced by Modelica's
//! `regRoot(x, d) = x / (x^2 + d^2)^(1/4)`, with `d` the regularisation width
//! (relative pressure difference). The choked flux is taken at `x* = 1 - r*`
//! through the same expression, so the flux is continuous at the choke point.
//! The port carries `C_d A_d mdot` of mass and `C_d A_d mdot c_p T_u` of energy
//! (upstream stagnation enthalpy): the port creates or destroys no energy.

use crate::scalar::Scalar;

/// Constants of the port law for one gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PortLaw {
    /// gamma.
    pub gamma: f64,
    /// R, J/(kg K).
    pub gas_constant: f64,
    /// C_d A_d, m^2.
    pub effective_area: f64,
    /// Regularisation width d (relative pressure difference).
    pub width: f64,
    /// Critical pressure ratio r* (EQ 19).
    pub critical_ratio: f64,
}

/// Flow through the port, positive from chamber to breech.
#[derive(Clone, Copy, Debug)]
pub struct PortFlow<S> {
    /// Mass flow C_d A_d mdot, kg/s (signed).
    pub mass_flow: S,
    /// Energy flow, W (signed): mass flow times upstream c_p T_u.
    pub energy_flow: S,
    /// Discharge pressure p_d, Pa.
    pub p_d: S,
    /// Discharge temperature T_d, K (EQ 21).
    pub t_d: S,
    /// Signed discharge Mach number (EQ 20), negative for reverse flow.
    pub mach: f64,
}

impl PortLaw {
    /// Build the law for a gas and an effective port area.
    pub fn new(gamma: f64, gas_constant: f64, effective_area: f64, width: f64) -> Self {
        let critical_ratio = (2.0 / (gamma + 1.0)).powf(gamma / (gamma - 1.0));
        Self {
            gamma,
            gas_constant,
            effective_area,
            width,
            critical_ratio,
        }
    }

    /// `(sqrt(g(r)), r^a)` for `x = 1 - r` in `[0, 1)`, `a = (gamma-1)/gamma`,
    /// where `g(r) = phi(r) / (1 - r) = r^(2/gamma) (1 - r^a) / (1 - r)`.
    /// One power serves both factors: `r^(2/gamma) = r^2 / (r^a)^2`, so
    /// `sqrt(g) = (r / r^a) sqrt(q)`, `q = (1 - r^a) / (1 - r)`. Near equal
    /// pressures (`x < 1e-3`, most evaluations of a shot) no power at all:
    /// the binomial series `q = a + c_1 x + ... + c_5 x^5`,
    /// `c_k = c_(k-1) (k - a) / (k + 1)` (truncation below `x^6 < 1e-18`),
    /// gives `r^a = 1 - x q` too.
    fn sqrt_g<S: Scalar>(&self, x: S) -> (S, S) {
        let gm = self.gamma;
        let a = (gm - 1.0) / gm;
        let r = -x + 1.0;
        let (ra, q) = if x.re() < 1e-3 {
            let c1 = a * (1.0 - a) / 2.0;
            let c2 = c1 * (2.0 - a) / 3.0;
            let c3 = c2 * (3.0 - a) / 4.0;
            let c4 = c3 * (4.0 - a) / 5.0;
            let c5 = c4 * (5.0 - a) / 6.0;
            let q = ((((x * c5 + c4) * x + c3) * x + c2) * x + c1) * x + a;
            (-(x * q) + 1.0, q)
        } else {
            let ra = r.powf(a);
            (ra, (-ra + 1.0) / x)
        };
        (r / ra * q.sqrt(), ra)
    }

    /// `regRoot(x, d) = x / (x^2 + d^2)^(1/4)`, smooth version of `sqrt(x)`.
    fn reg_root<S: Scalar>(&self, x: S) -> S {
        let d = self.width;
        if d == 0.0 {
            return if x.re() == 0.0 { S::cst(0.0) } else { x.sqrt() };
        }
        x / (x * x + d * d).sqrt().sqrt()
    }

    /// Dimensionless flux `sqrt(phi)` (regularised) for `x = 1 - p_l/p_u`.
    pub fn flux_function<S: Scalar>(&self, x: S) -> S {
        self.flux_and_ratio_power(x).0
    }

    /// The flux function and `r_d^a` (`r_d = max(1 - x, r*)`,
    /// `a = (gamma-1)/gamma`), from one power.
    fn flux_and_ratio_power<S: Scalar>(&self, x: S) -> (S, S) {
        let xs = 1.0 - self.critical_ratio;
        if x.re() >= xs {
            // Choked: `r*^a = 2 / (gamma + 1)` (EQ 19).
            let (sg, _) = self.sqrt_g(S::cst(xs));
            (
                sg * self.reg_root(S::cst(xs)),
                S::cst(2.0 / (self.gamma + 1.0)),
            )
        } else {
            let (sg, ra) = self.sqrt_g(x);
            (sg * self.reg_root(x), ra)
        }
    }

    /// Discharge Mach number (EQ 20, unsigned) for pressures `p_1`, `p_2` on
    /// the two sides of the port: a function of their ratio alone, rising
    /// with it until the port chokes (Mach 1).
    pub fn mach_number(&self, p_1: f64, p_2: f64) -> f64 {
        let gm = self.gamma;
        let rd = (p_1.min(p_2) / p_1.max(p_2)).max(self.critical_ratio);
        self.mach_of(rd.powf((gm - 1.0) / gm))
    }

    /// Unsigned discharge Mach number from `r_d^a` (EQ 20):
    /// `M^2 = 2 / (gamma - 1) (r_d^-a - 1)`.
    fn mach_of(&self, rda: f64) -> f64 {
        let m2 = 2.0 / (self.gamma - 1.0) * (1.0 / rda - 1.0);
        m2.max(0.0).sqrt()
    }

    /// Flow between chamber (`p_c, T_c`) and breech (`p_b, T_b`).
    pub fn flow<S: Scalar>(&self, p_c: S, t_c: S, p_b: S, t_b: S, cp: f64) -> PortFlow<S> {
        let forward = p_c.re() >= p_b.re();
        let (pu, tu, pl, sign) = if forward {
            (p_c, t_c, p_b, 1.0)
        } else {
            (p_b, t_b, p_c, -1.0)
        };
        let gm = self.gamma;
        let x = -(pl / pu) + 1.0;
        let k = (2.0 * gm / ((gm - 1.0) * self.gas_constant)).sqrt();
        let (phi, rda) = self.flux_and_ratio_power(x);
        let flux = pu / tu.sqrt() * phi * k;
        let mass_flow = flux * (sign * self.effective_area);
        let rd = if pl.re() / pu.re() < self.critical_ratio {
            S::cst(self.critical_ratio)
        } else {
            pl / pu
        };
        let p_d = pu * rd;
        // EQ 21 and EQ 20 with `r_d^a`.
        let t_d = tu * rda;
        PortFlow {
            mass_flow,
            energy_flow: mass_flow * tu * cp,
            p_d,
            t_d,
            mach: sign * self.mach_of(rda.re()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const R: f64 = 287.05;
    const G: f64 = 1.4;

    /// Mass flux per unit area straight from EQ 20-25 of the paper.
    fn paper_flux(pu: f64, tu: f64, pd: f64) -> f64 {
        let pstar = pu * (2.0 / (G + 1.0)).powf(G / (G - 1.0)); // EQ 19
        let pd = pd.max(pstar);
        let m2 = 2.0 / (G - 1.0) * ((pu / pd).powf((G - 1.0) / G) - 1.0); // EQ 20
        let td = tu * (pd / pu).powf((G - 1.0) / G); // EQ 21
        let c = (G * R * td).sqrt(); // EQ 22
        let rho = pd / (R * td); // EQ 25
        m2.sqrt() * c * rho // EQ 23
    }

    #[test]
    fn subsonic_flux_matches_paper_chain() {
        let law = PortLaw::new(G, R, 1.0, 0.0);
        for &(pu, tu, pl) in &[
            (2.0e6, 600.0, 1.5e6),
            (3.0e7, 1400.0, 2.9e7),
            (5e5, 300.0, 4.9e5),
        ] {
            let f = law.flow(pu, tu, pl, 300.0, 1004.0);
            assert_relative_eq!(f.mass_flow, paper_flux(pu, tu, pl), max_relative = 1e-12);
        }
    }

    /// Near equal pressures the law uses its series (`x < 1e-3`): on both
    /// sides of the switch it matches the paper's chain, whose own
    /// cancellation (`(p_u/p_d)^a - 1`) limits the comparison to about
    /// `1e-16 / x`.
    #[test]
    fn near_equal_pressures_the_series_matches_paper_chain() {
        let law = PortLaw::new(G, R, 1.0, 0.0);
        let (pu, tu) = (2.0e6, 600.0);
        for x in [1e-6, 1e-5, 1e-4, 9.99e-4, 1.001e-3, 3e-3] {
            let pl = pu * (1.0 - x);
            let f = law.flow(pu, tu, pl, 300.0, 1004.0);
            assert_relative_eq!(
                f.mass_flow,
                paper_flux(pu, tu, pl),
                max_relative = 1e-13 / x
            );
            // The discharge temperature (EQ 21) from the same power.
            assert_relative_eq!(
                f.t_d,
                tu * (pl / pu).powf((G - 1.0) / G),
                max_relative = 1e-14
            );
        }
    }

    #[test]
    fn choked_flux_matches_closed_form() {
        let (pu, tu) = (4.0e6, 900.0);
        // Closed form: p_u sqrt(gamma / (R T_u)) (2/(gamma+1))^((gamma+1)/(2(gamma-1))).
        let exact =
            pu * (G / (R * tu)).sqrt() * (2.0 / (G + 1.0)).powf((G + 1.0) / (2.0 * (G - 1.0)));
        // Unregularised: exact. Regularised with width d: low by d^2 / (4 x*^2), x* = 1 - r*.
        let xs = 1.0 - (2.0 / (G + 1.0)).powf(G / (G - 1.0));
        for (d, tol) in [(0.0, 1e-13), (1e-4, 1e-8 / (4.0 * xs * xs) + 1e-13)] {
            let law = PortLaw::new(G, R, 1.0, d);
            for pl in [1.0e5, 1.0e6, 2.0e6] {
                let f = law.flow(pu, tu, pl, 300.0, 1004.0);
                assert!(
                    ((f.mass_flow - exact) / exact).abs() <= tol,
                    "d = {d}: {} vs {exact}",
                    f.mass_flow
                );
                assert_relative_eq!(f.mach, 1.0, max_relative = 1e-12);
            }
        }
    }

    #[test]
    fn reverse_flow_is_mirror_image() {
        let law = PortLaw::new(G, R, 2.0e-6, 1e-4);
        let a = law.flow(1.2e6, 500.0, 1.0e6, 400.0, 1004.0);
        let b = law.flow(1.0e6, 400.0, 1.2e6, 500.0, 1004.0);
        assert_relative_eq!(a.mass_flow, -b.mass_flow, max_relative = 1e-14);
        assert_relative_eq!(a.energy_flow, -b.energy_flow, max_relative = 1e-14);
        assert!(b.mach < 0.0);
    }

    #[test]
    fn regularisation_only_acts_near_equal_pressures() {
        let exact = PortLaw::new(G, R, 1.0, 0.0);
        let reg = PortLaw::new(G, R, 1.0, 1e-4);
        // Far from equal pressures the relative change is about d^2 / (4 x^2).
        let x: f64 = 0.05;
        let a = exact.flux_function(x);
        let b = reg.flux_function(x);
        assert_relative_eq!(b, a, max_relative = 1e-4f64.powi(2) / (x * x));
        // At equal pressures the regularised flux has a finite slope 1/sqrt(d) * sqrt(g(1)).
        let h = 1e-9;
        let slope = reg.flux_function(h) / h;
        assert_relative_eq!(
            slope,
            ((G - 1.0) / G).sqrt() / 1e-4f64.sqrt(),
            max_relative = 1e-6
        );
    }
}
