//! Right-hand side `dy/dt = f(t, y)` and its analytic Jacobian.

use crate::border::{NB_IN, NB_OUT};
use crate::events::{Mode, PistonMode};
use crate::layout::Quad;
use crate::model::Model;
use crate::scalar::Dual;

impl Model {
    /// Right-hand side of the ODE system in mode `mode`.
    ///
    /// Spring nodes `i = 1..n-1` (EQ 7-9 with the friction sign of
    /// MODEL.md, Corrections): `dx_i/dt = v_i`,
    /// `m dv_i/dt = k (x_{i-1} - 2 x_i + x_{i+1}) - F_g(v_i)`, with `x_0 = 0`.
    /// The piston node and the gas and pellet equations are in
    /// [`Model::border`]. The system is autonomous; `t` is unused.
    pub fn rhs(&self, mode: &Mode, _t: f64, y: &[f64], dy: &mut [f64]) {
        let l = self.layout;
        let c = &self.c;
        let n = l.n;
        // Elastic accelerations of the interior nodes, then guide friction.
        match &c.table {
            None => {
                let kk = c.k_seg / c.m_int;
                let mut x_left = 0.0;
                for i in 1..n {
                    let xi = y[l.x(i)];
                    dy[l.x(i)] = y[l.v(i)];
                    dy[l.v(i)] = kk * (x_left - 2.0 * xi + y[l.x(i + 1)]);
                    x_left = xi;
                }
            }
            Some(t) => {
                // m dv_i/dt = F_e(delta_i) - F_e(delta_{i+1}), F_e(delta) = F(n delta),
                // delta the element compression.
                let force = |delta: f64| t.force(delta * c.nf);
                let mut f_left = if n > 1 {
                    force(c.rest - y[l.x(1)])
                } else {
                    0.0
                };
                for i in 1..n {
                    let xi = y[l.x(i)];
                    dy[l.x(i)] = y[l.v(i)];
                    let f_right = force(c.rest - (y[l.x(i + 1)] - xi));
                    dy[l.v(i)] = (f_left - f_right) / c.m_int;
                    f_left = f_right;
                }
            }
        }
        let mut guide_power = 0.0;
        if c.guide_node != 0.0 {
            for i in 1..n {
                let vi = y[l.v(i)];
                let f = self.guide_force(vi);
                dy[l.v(i)] -= f / c.m_int;
                guide_power += f * vi;
            }
        }
        self.border_rates(mode, y, guide_power, dy);
    }

    /// The entries of [`Model::rhs`] outside [`Model::mechanical_pairs`] (gas
    /// masses and energies, ledger quadratures), leaving the others untouched:
    /// `O(1)` work without guide friction (one pass over the nodes with it).
    pub fn rhs_non_mechanical(&self, mode: &Mode, y: &[f64], dy: &mut [f64]) {
        let l = self.layout;
        let mut guide_power = 0.0;
        if self.c.guide_node != 0.0 {
            let moving = matches!(mode.piston, PistonMode::Moving(_));
            for i in (1..=l.n).filter(|&i| i < l.n || moving) {
                let vi = y[l.v(i)];
                guide_power += self.guide_force(vi) * vi;
            }
        }
        self.fill_non_mechanical(&self.border_at(mode, y), guide_power, dy);
    }

    /// The entries of [`Model::rhs`] outside the spring's interior nodes
    /// `1..n` (piston node, gas, pellet, ledger quadratures), leaving those
    /// untouched: `O(1)` work without guide friction (one pass over the nodes
    /// with it).
    pub fn rhs_outside_interior(&self, mode: &Mode, y: &[f64], dy: &mut [f64]) {
        let l = self.layout;
        let mut guide_power = 0.0;
        if self.c.guide_node != 0.0 {
            for i in 1..l.n {
                let vi = y[l.v(i)];
                guide_power += self.guide_force(vi) * vi;
            }
        }
        self.border_rates(mode, y, guide_power, dy);
    }

    /// The piston node, pellet, gas and quadrature entries, with the guide
    /// friction power of the interior nodes `interior_guide_power` (W).
    fn border_rates(&self, mode: &Mode, y: &[f64], interior_guide_power: f64, dy: &mut [f64]) {
        let l = self.layout;
        let n = l.n;
        let mut guide_power = interior_guide_power;
        let b = self.border_at(mode, y);
        let moving = matches!(mode.piston, PistonMode::Moving(_));
        let v_n = y[l.v(n)];
        dy[l.x(n)] = if moving { v_n } else { 0.0 };
        dy[l.v(n)] = b.a_n;
        if moving {
            guide_power += self.guide_force(v_n) * v_n;
        }
        dy[l.x_b()] = y[l.v_b()];
        dy[l.v_b()] = b.a_b;
        self.fill_non_mechanical(&b, guide_power, dy);
    }

    /// Write the gas rates and the quadrature integrands (guide-friction
    /// power already summed by the caller).
    fn fill_non_mechanical(&self, b: &crate::Border<f64>, guide_power: f64, dy: &mut [f64]) {
        let l = self.layout;
        dy[l.m_c()] = b.dm_c;
        dy[l.u_c()] = b.du_c;
        dy[l.m_b()] = b.dm_b;
        dy[l.e_b()] = b.de_b;
        dy[l.q(Quad::Guide)] = guide_power;
        dy[l.q(Quad::Seal)] = b.q_seal;
        dy[l.q(Quad::Atmosphere)] = b.q_atm;
        dy[l.q(Quad::ChamberHeat)] = b.q_heat_c;
        dy[l.q(Quad::BreechHeat)] = b.q_heat_b;
        dy[l.q(Quad::Muzzle)] = b.q_muzzle;
        dy[l.q(Quad::PelletFriction)] = b.q_pfric;
        dy[l.q(Quad::Impact)] = 0.0;
    }

    /// Border columns of the state vector (`None` for x_0 when n = 1).
    fn border_cols(&self) -> [Option<usize>; NB_IN] {
        let l = self.layout;
        let n = l.n;
        [
            if n > 1 { Some(l.x(n - 1)) } else { None },
            Some(l.x(n)),
            Some(l.v(n)),
            Some(l.m_c()),
            Some(l.u_c()),
            Some(l.m_b()),
            Some(l.e_b()),
            Some(l.x_b()),
            Some(l.v_b()),
        ]
    }

    /// Border rows of the state vector, in the order of [`crate::Border::rates`].
    fn border_rows(&self) -> [usize; NB_OUT] {
        let l = self.layout;
        [
            l.v(l.n),
            l.m_c(),
            l.u_c(),
            l.m_b(),
            l.e_b(),
            l.v_b(),
            l.q(Quad::Seal),
            l.q(Quad::Atmosphere),
            l.q(Quad::ChamberHeat),
            l.q(Quad::BreechHeat),
            l.q(Quad::Muzzle),
            l.q(Quad::PelletFriction),
        ]
    }

    /// Sparsity pattern of the Jacobian `df/dy` as `(row, col)` pairs, the same
    /// in every mode (entries that vanish in a mode are stored as zeros).
    ///
    /// Order (one walk over the entries gives both this and the values):
    /// spring block (per interior node: `dx_i/dv_i`, then `dv_i/dx_{i-1}`,
    /// `dv_i/dx_i`, `dv_i/dv_i`, `dv_i/dx_{i+1}`), `dx_n/dv_n`, the dense
    /// border block (rows of [`crate::Border::rates`] times border columns),
    /// `dx_b/dv_b`, then the guide-friction quadrature row.
    pub fn jacobian_pattern(&self) -> Vec<(usize, usize)> {
        let y = self.initial_state();
        let mode = self.initial_mode(&y);
        let n = self.layout.n;
        let mut p = Vec::with_capacity(5 * n + NB_IN * NB_OUT + n + 2);
        self.jacobian_entries(&mode, &y, |r, c, _| p.push((r, c)));
        p
    }

    /// Values of the Jacobian in the order of [`Model::jacobian_pattern`].
    pub fn jacobian(&self, mode: &Mode, _t: f64, y: &[f64], vals: &mut [f64]) {
        let mut k = 0;
        self.jacobian_entries(mode, y, |_, _, v| {
            vals[k] = v;
            k += 1;
        });
        debug_assert_eq!(k, vals.len());
    }

    /// Every entry of the Jacobian `df/dy` at `y` in `mode` as `put(row,
    /// column, value)`, in the one order of [`Model::jacobian_pattern`] that
    /// the pattern and the values both follow.
    ///
    /// The spring block is linear apart from the smoothed guide friction and is
    /// written out by hand; the border block is differentiated exactly with
    /// forward-mode dual numbers through the same code as [`Model::rhs`].
    #[inline(always)]
    fn jacobian_entries(&self, mode: &Mode, y: &[f64], mut put: impl FnMut(usize, usize, f64)) {
        let l = self.layout;
        let c = &self.c;
        let n = l.n;
        let kk = c.k_seg / c.m_int;
        let dguide = |v: f64| {
            if c.guide_node == 0.0 {
                0.0
            } else {
                let w2 = c.fric_w * c.fric_w;
                c.guide_node * w2 / (v * v + w2).powf(1.5)
            }
        };
        let mut x_left = 0.0;
        let table = c.table.is_some();
        for i in 1..n {
            // Element stiffnesses left and right of node i (k for a linear spring).
            let (kl, kr) = if table {
                let (xi, x_right) = (y[l.x(i)], y[l.x(i + 1)]);
                let kl = self.element_stiffness(c.rest - (xi - x_left)) / c.m_int;
                let kr = self.element_stiffness(c.rest - (x_right - xi)) / c.m_int;
                x_left = xi;
                (kl, kr)
            } else {
                (kk, kk)
            };
            put(l.x(i), l.v(i), 1.0);
            if i > 1 {
                put(l.v(i), l.x(i - 1), kl);
            }
            put(l.v(i), l.x(i), -(kl + kr));
            put(l.v(i), l.v(i), -dguide(y[l.v(i)]) / c.m_int);
            put(l.v(i), l.x(i + 1), kr);
        }
        let moving = matches!(mode.piston, PistonMode::Moving(_));
        put(l.x(n), l.v(n), if moving { 1.0 } else { 0.0 });
        let z = self.border_inputs(y);
        let mut zd = [Dual::<NB_IN>::var(0.0, 0); NB_IN];
        for (j, zj) in zd.iter_mut().enumerate() {
            *zj = Dual::var(z[j], j);
        }
        let rates = self.border(mode, &zd).rates();
        let cols = self.border_cols();
        for (row, r) in self.border_rows().into_iter().zip(rates) {
            for (j, col) in cols.iter().enumerate() {
                if let Some(col) = *col {
                    put(row, col, r.d[j]);
                }
            }
        }
        put(l.x_b(), l.v_b(), 1.0);
        for i in 1..=n {
            let v = y[l.v(i)];
            let active = i < n || moving;
            // d(F_g(v) v)/dv = F_g'(v) v + F_g(v)
            let d = if active {
                dguide(v) * v + self.guide_force(v)
            } else {
                0.0
            };
            put(l.q(Quad::Guide), l.v(i), d);
        }
    }

    /// Dense Jacobian (row-major `dim x dim`), for tests and small systems.
    pub fn jacobian_dense(&self, mode: &Mode, t: f64, y: &[f64]) -> Vec<f64> {
        let d = self.dim();
        let pat = self.jacobian_pattern();
        let mut vals = vec![0.0; pat.len()];
        self.jacobian(mode, t, y, &mut vals);
        let mut j = vec![0.0; d * d];
        for ((r, c), v) in pat.into_iter().zip(vals) {
            j[r * d + c] += v;
        }
        j
    }
}
