//! The model: validated parameters turned into the constants of the equations.

use crate::error::{ModelError, Result};
use crate::gas_ram::Ram;
use crate::layout::{Layout, Lumped, Quad};
use crate::params::{Air, ChannelApprox, Gun, Options, Pellet, SkirtPressure, SpringModel};
use crate::port::PortLaw;
use std::f64::consts::PI;

/// The smallest gas volume the chamber may keep at the end of the stroke,
/// as a fraction of its swept volume (a compression ratio of 10^4; springers
/// have 20 to a few hundred). `MODEL.md`, reference choice 14: below it the
/// gas state is undefined as the piston arrives, and the robustness campaign
/// (`validation/CAMPAIGN.md`) found shots that no integrator finishes.
pub const MIN_CLEARANCE_RATIO: f64 = 1e-4;

/// Tavella's spring-piston airgun model for one gun, pellet and set of options.
///
/// A plain struct of constants; every method is a pure function of its
/// arguments. See the crate documentation for the equations.
#[derive(Clone, Debug)]
pub struct Model {
    /// The gun as given (read through [`Model::gun`]: the constants below
    /// are derived from it once, so it is not to be changed afterwards).
    pub(crate) gun: Gun,
    /// The pellet as given.
    pub(crate) pellet: Pellet,
    /// Air and atmosphere.
    pub(crate) air: Air,
    /// Model options.
    pub(crate) options: Options,
    /// State layout.
    pub(crate) layout: Layout,
    pub(crate) c: Consts,
}

/// Derived constants used in the hot path.
#[derive(Clone, Debug)]
pub(crate) struct Consts {
    pub cv: f64,
    pub gm1: f64,
    pub p_a: f64,
    pub t_a: f64,
    pub rho_a: f64,
    /// Segment stiffness k = n k_a (EQ 14), N/m.
    pub k_seg: f64,
    /// Interior node mass m = m_s / n (EQ 16-17), kg.
    pub m_int: f64,
    /// Piston node mass M (EQ 18; M_p + m_s/3 or M_p for lumped springs), kg.
    pub m_last: f64,
    /// Rest length of one segment Delta = h / n, m.
    pub rest: f64,
    /// Cocked position of the spring front end, m.
    pub x_s0: f64,
    /// Guide friction per node, N.
    pub guide_node: f64,
    pub fric_w: f64,
    pub seal: f64,
    pub a_p: f64,
    pub stroke: f64,
    pub delta: f64,
    pub v_ch: f64,
    pub d_p: f64,
    pub mu_h: f64,
    pub port: PortLaw,
    pub channel: ChannelApprox,
    pub a_b: f64,
    pub d_b: f64,
    pub v_dead: f64,
    pub l_m: f64,
    pub m_b: f64,
    pub f_break: f64,
    pub g_n: f64,
    /// mu pi D_b delta_s of EQ 47, m^2.
    pub c_skirt: f64,
    pub gauge_skirt: bool,
    /// Effective pellet mass m_b + 4 pi T_R I_b (pi T_R + mu / D_b) (EQ 50), kg.
    pub m_eff: f64,
    /// mu 4 pi T_R I_b / D_b of EQ 49, kg.
    pub c_rifling: f64,
    /// (2 pi T_R)^2 I_b, kg: rotational inertia seen by translation.
    pub m_rot: f64,
    pub restitution: f64,
    pub breech_ke: bool,
    pub vented: bool,
    /// The gas ram, if any.
    pub ram: Option<Ram>,
    /// Element count as a float.
    pub nf: f64,
    /// The spring's force table, if it has one (each element's law is
    /// `F(n delta)`).
    pub table: Option<crate::ForceTable>,
}

impl Model {
    /// The gun as given, SI.
    pub fn gun(&self) -> &Gun {
        &self.gun
    }
    /// The pellet as given, SI.
    pub fn pellet(&self) -> &Pellet {
        &self.pellet
    }
    /// Air and atmosphere, SI.
    pub fn air(&self) -> &Air {
        &self.air
    }
    /// Model options.
    pub fn options(&self) -> &Options {
        &self.options
    }
    /// State layout.
    pub fn layout(&self) -> Layout {
        self.layout
    }
    /// The port law's regularisation width in use, dimensionless
    /// ([`Options::flow_regularisation`]).
    pub fn flow_regularisation(&self) -> f64 {
        self.c.port.width
    }

    /// The same model with the port law regularised over `d` (pinned:
    /// [`Options::flow_regularisation`] becomes `Some(d)`); `d` in `[0, 0.1]`.
    pub fn with_flow_regularisation(&self, d: f64) -> Result<Self> {
        crate::params::check_flow_regularisation(d)?;
        let mut m = self.clone();
        m.options.flow_regularisation = Some(d);
        m.c.port.width = d;
        Ok(m)
    }

    /// Validate the inputs and build the model.
    pub fn new(gun: Gun, pellet: Pellet, air: Air, options: Options) -> Result<Self> {
        gun.validate()?;
        pellet.validate()?;
        air.validate()?;
        options.validate()?;
        let spring = &gun.spring;
        let ka = spring.rate();
        let ms = spring.mass();
        let mp = gun.piston.mass;
        let (n, m_last) = match options.spring_model {
            // Without a coil spring there is one node, the piston.
            _ if !spring.is_coil() => (1, mp),
            SpringModel::Massless => (1, mp),
            SpringModel::MassCorrected => (1, mp + ms / 3.0),
            SpringModel::FiniteElement(n) => (n, mp + 0.5 * ms / n as f64),
        };
        let nf = n as f64;
        let ch = &gun.chamber;
        let v_ch = if options.channel == ChannelApprox::Neglected {
            0.0
        } else {
            ch.channel_volume()
        };
        // MODEL.md choice 14: a chamber with (almost) no clearance is refused.
        let swept = ch.area() * ch.stroke;
        let clearance = ch.area() * ch.seal_cavity_depth + v_ch;
        if clearance < MIN_CLEARANCE_RATIO * swept {
            return Err(ModelError::NoClearance {
                volume: clearance,
                swept,
                ratio: MIN_CLEARANCE_RATIO,
                min_depth: (MIN_CLEARANCE_RATIO * swept - v_ch) / ch.area(),
            });
        }
        let br = &gun.barrel;
        let tr = br.twist_rate;
        let i_b = pellet.inertia;
        let mu_r = pellet.rifling_mu();
        let c = Consts {
            cv: air.cv(),
            gm1: air.gamma - 1.0,
            p_a: air.pressure,
            t_a: air.temperature,
            rho_a: air.density(),
            k_seg: nf * ka,
            m_int: ms / nf,
            m_last,
            rest: spring.free_length / nf,
            x_s0: spring.cocked_length(ch.stroke),
            guide_node: spring.guide_friction / nf,
            fric_w: options.spring_friction_velocity,
            seal: gun.piston.seal_friction,
            a_p: ch.area(),
            stroke: ch.stroke,
            delta: ch.seal_cavity_depth,
            v_ch,
            d_p: ch.diameter,
            mu_h: ch.heat_transfer,
            port: PortLaw::new(
                air.gamma,
                air.gas_constant,
                ch.discharge_coefficient * ch.port_area(),
                options
                    .flow_regularisation
                    .unwrap_or(crate::DEFAULT_FLOW_REGULARISATION),
            ),
            channel: options.channel,
            a_b: br.area(),
            d_b: br.bore,
            v_dead: br.dead_volume(),
            l_m: br.length,
            m_b: pellet.mass,
            f_break: pellet.breaking_force,
            g_n: pellet.elastic_friction,
            c_skirt: pellet.skirt_friction * PI * br.bore * pellet.skirt_depth,
            gauge_skirt: options.skirt_pressure == SkirtPressure::Gauge,
            m_eff: pellet.mass + 4.0 * PI * tr * i_b * (PI * tr + mu_r / br.bore),
            c_rifling: mu_r * 4.0 * PI * tr * i_b / br.bore,
            m_rot: (2.0 * PI * tr).powi(2) * i_b,
            restitution: options.restitution,
            breech_ke: options.breech_kinetic_energy,
            vented: options.vented_chamber,
            ram: gun
                .gas_ram
                .as_ref()
                .map(|r| Ram::new(r, air.pressure, ch.stroke)),
            nf,
            table: match &spring.spec {
                crate::SpringSpec::Table { table, .. } => Some(table.clone()),
                _ => None,
            },
        };
        Ok(Self {
            gun,
            pellet,
            air,
            options,
            layout: Layout { n },
            c,
        })
    }

    /// Length of the state vector.
    pub fn dim(&self) -> usize {
        self.layout.dim()
    }

    /// Number of moving spring nodes.
    pub fn nodes(&self) -> usize {
        self.layout.n
    }

    /// Mass of the piston node (piston plus its share of spring mass), kg.
    pub fn piston_node_mass(&self) -> f64 {
        self.c.m_last
    }

    /// Piston travel x_p from the cocked position, m, given the piston-node position.
    pub fn piston_travel(&self, x_n: f64) -> f64 {
        x_n - self.c.x_s0
    }

    /// Upper bound on the highest natural angular frequency of the spring
    /// chain with the piston, rad/s, by Gershgorin's theorem on `M^-1 K`
    /// (EQ 7-10): `omega_max^2 <= max(4 k / m, 2 k / m_n)` with `k` the
    /// segment stiffness, `m` the interior node mass and `m_n` the piston node
    /// mass (`k / m_n` for a single node), plus a gas ram's largest
    /// stiffness (at full cock) on the piston. Chamber gas forces on the
    /// piston are not included.
    pub fn spring_omega_max(&self) -> f64 {
        let c = &self.c;
        let n = self.layout.n;
        let interior = if n > 1 { 4.0 * c.k_seg / c.m_int } else { 0.0 };
        let ram = c.ram.as_ref().map_or(0.0, |r| r.stiffness(0.0));
        let piston = (if n > 1 { 2.0 } else { 1.0 } * c.k_seg + ram) / c.m_last;
        interior.max(piston).sqrt()
    }

    /// Segment stiffness `k` (N/m) and interior node mass `m` (kg) of the
    /// spring when its interior nodes `1..n` obey the linear, undamped chain
    /// `m dv_i/dt = k (x_{i-1} - 2 x_i + x_{i+1})` (EQ 7, 9) in every mode: a
    /// finite-element spring of `n >= 2` nodes given by rate or wire
    /// geometry, without guide friction. `None` for a force table (nonlinear
    /// elements), guide friction, lumped springs and gas rams.
    pub fn linear_spring(&self) -> Option<(f64, f64)> {
        let c = &self.c;
        (self.layout.n >= 2 && c.table.is_none() && c.guide_node == 0.0 && c.ram.is_none())
            .then_some((c.k_seg, c.m_int))
    }

    /// Force of a spring element compressed by `delta` (m), N: `k delta`
    /// (EQ 14), or for a force table `F(n delta)` (MODEL.md, "Spring from a
    /// force table"; generic for the Jacobian).
    #[inline(always)]
    pub(crate) fn element_force<S: crate::scalar::Scalar>(&self, delta: S) -> S {
        match &self.c.table {
            Some(t) => t.force(delta * self.c.nf),
            None => delta * self.c.k_seg,
        }
    }

    /// `d element_force / d delta` at `delta`, N/m.
    #[inline(always)]
    pub(crate) fn element_stiffness(&self, delta: f64) -> f64 {
        match &self.c.table {
            Some(t) => self.c.nf * t.stiffness(self.c.nf * delta),
            None => self.c.k_seg,
        }
    }

    /// Energy stored in a spring element compressed by `delta`, J.
    #[inline(always)]
    pub(crate) fn element_energy(&self, delta: f64) -> f64 {
        match &self.c.table {
            Some(t) => t.energy(self.c.nf * delta) / self.c.nf,
            None => 0.5 * self.c.k_seg * delta * delta,
        }
    }

    /// The gas ram's force on the piston at piston-node position `x_n`
    /// (generic for the Jacobian), N; zero without a ram.
    pub(crate) fn ram_force<S: crate::scalar::Scalar>(&self, x_n: S) -> S {
        match &self.c.ram {
            Some(r) => r.force(x_n - self.c.x_s0),
            None => S::cst(0.0),
        }
    }

    /// Energy the gas ram can still give the piston from `x_n` on, J.
    pub(crate) fn ram_energy(&self, x_n: f64) -> f64 {
        self.c
            .ram
            .as_ref()
            .map_or(0.0, |r| r.energy(self.piston_travel(x_n)))
    }

    /// State indices of the spring's interior nodes `1..n` (positions and
    /// velocities, interleaved; the piston node `n` excluded).
    pub fn spring_interior(&self) -> Vec<usize> {
        let l = self.layout;
        (1..l.n).flat_map(|i| [l.x(i), l.v(i)]).collect()
    }

    /// Mechanical `(position, velocity)` index pairs of the state: the spring
    /// nodes `1..=n` (the last is the piston) and the pellet.
    pub fn mechanical_pairs(&self) -> Vec<(usize, usize)> {
        let l = self.layout;
        let mut p: Vec<(usize, usize)> = (1..=l.n).map(|i| (l.x(i), l.v(i))).collect();
        p.push((l.x_b(), l.v_b()));
        p
    }

    /// Typical magnitude of every state component, in the component's unit:
    /// spring positions the stroke (m), spring velocities the speed of the
    /// piston node carrying all the spring energy (m/s), gas masses and
    /// energies their initial values (kg, J; the breech starts tiny and its
    /// tolerance must protect that), pellet travel the barrel
    /// length (m), pellet velocity the speed carrying a quarter of the spring
    /// energy (m/s), ledger quadratures the spring energy (J). Integrators scale
    /// absolute tolerances by these.
    pub fn scales(&self) -> Vec<f64> {
        let l = self.layout;
        let c = &self.c;
        let y0 = self.initial_state();
        let e0 = self.gun.spring.cocked_energy(c.stroke) + self.ram_energy(c.x_s0);
        let v_spring = (2.0 * e0 / c.m_last).sqrt();
        let v_pellet = (0.5 * e0 / c.m_b).sqrt();
        let mut s = vec![e0; l.dim()];
        for i in 1..=l.n {
            s[l.x(i)] = c.stroke;
            s[l.v(i)] = v_spring;
        }
        s[l.m_c()] = y0[l.m_c()];
        s[l.u_c()] = y0[l.u_c()];
        s[l.m_b()] = y0[l.m_b()];
        s[l.e_b()] = y0[l.e_b()];
        s[l.x_b()] = c.l_m;
        s[l.v_b()] = v_pellet;
        s
    }

    /// Stable names of the state components with their units, in layout order:
    /// `x_1_m, v_1_m_s, ..., m_c_kg, u_c_j, m_b_kg, e_b_j, x_b_m, v_b_m_s` and the
    /// quadratures `q_guide_j, q_seal_j, q_atmosphere_j, q_chamber_heat_j,
    /// q_breech_heat_j, q_muzzle_j, q_pellet_friction_j, q_impact_j`.
    pub fn state_names(&self) -> Vec<String> {
        let mut v = Vec::with_capacity(self.dim());
        for i in 1..=self.layout.n {
            v.push(format!("x_{i}_m"));
            v.push(format!("v_{i}_m_s"));
        }
        v.extend(Lumped::ALL.iter().map(|s| s.state_name().to_string()));
        v.extend(Quad::ALL.iter().map(|q| q.state_name().to_string()));
        v
    }

    /// The cocked, resting state at t = 0: uniformly compressed spring, all
    /// velocities zero, chamber and breech gas at atmospheric conditions.
    pub fn initial_state(&self) -> Vec<f64> {
        let l = self.layout;
        let c = &self.c;
        let mut y = vec![0.0; l.dim()];
        for i in 1..=l.n {
            y[l.x(i)] = c.x_s0 * i as f64 / l.n as f64;
        }
        let v_c = c.a_p * (c.stroke + c.delta) + c.v_ch;
        y[l.m_c()] = c.rho_a * v_c;
        y[l.u_c()] = y[l.m_c()] * c.cv * c.t_a;
        y[l.m_b()] = c.rho_a * c.v_dead;
        y[l.e_b()] = y[l.m_b()] * c.cv * c.t_a;
        y
    }
}
