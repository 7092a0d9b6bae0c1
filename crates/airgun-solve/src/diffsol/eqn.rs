//! A [`HybridSystem`] in its current mode seen as diffsol equations: rhs,
//! full Jacobian (supplied by the system, never probed), and root functions.
//!
//! The mode lives in a `Cell` so the driver can switch it between steps while
//! the solver keeps borrowing the equations.

use super::jac_matrix::JacMatrix;
use crate::hybrid::HybridSystem;
use ::diffsol::{
    ConstantOp, NonLinearOp, NonLinearOpJacobian, OdeEquations, OdeEquationsRef, Op,
    ParameterisedOp, UnitCallable, Vector,
};
use std::cell::{Cell, RefCell};

/// The equations of a hybrid system in a switchable mode.
pub struct HybridEqn<'s, S: HybridSystem, M: JacMatrix> {
    pub(crate) sys: &'s S,
    pub(crate) mode: Cell<S::Mode>,
    y0: M::V,
    ctx: M::C,
    p: M::V,
    pattern: Vec<(usize, usize)>,
    sparsity: Option<M::Sparsity>,
    slots: RefCell<Option<Vec<usize>>>,
    vals: RefCell<Vec<f64>>,
    pub(crate) rhs_evals: Cell<u64>,
    pub(crate) jac_evals: Cell<u64>,
}

impl<'s, S: HybridSystem, M: JacMatrix> HybridEqn<'s, S, M> {
    /// Wrap `sys` starting from `y0` in `mode`.
    pub fn new(sys: &'s S, y0: &[f64], mode: S::Mode) -> Self {
        let ctx = M::C::default();
        let pattern = sys.jacobian_pattern();
        let n = sys.dim();
        Self {
            sys,
            mode: Cell::new(mode),
            y0: M::V::from_slice(y0, ctx.clone()),
            p: M::V::zeros(0, ctx.clone()),
            sparsity: M::sparsity_of(n, &pattern),
            vals: RefCell::new(vec![0.0; pattern.len()]),
            pattern,
            slots: RefCell::new(None),
            ctx,
            rhs_evals: Cell::new(0),
            jac_evals: Cell::new(0),
        }
    }
}

/// Right-hand side operator.
pub struct HybridRhs<'a, 's, S: HybridSystem, M: JacMatrix>(&'a HybridEqn<'s, S, M>);
/// Initial condition operator.
pub struct HybridInit<'a, 's, S: HybridSystem, M: JacMatrix>(&'a HybridEqn<'s, S, M>);
/// Root-function operator.
pub struct HybridRoot<'a, 's, S: HybridSystem, M: JacMatrix>(&'a HybridEqn<'s, S, M>);

macro_rules! impl_op {
    ($name:ident, $nout:expr) => {
        impl<S: HybridSystem, M: JacMatrix> Op for $name<'_, '_, S, M> {
            type T = f64;
            type V = M::V;
            type M = M;
            type C = M::C;
            fn context(&self) -> &M::C {
                &self.0.ctx
            }
            fn nstates(&self) -> usize {
                self.0.sys.dim()
            }
            fn nout(&self) -> usize {
                let f: fn(&HybridEqn<'_, S, M>) -> usize = $nout;
                f(self.0)
            }
            fn nparams(&self) -> usize {
                0
            }
        }
    };
}

impl_op!(HybridRhs, |e| e.sys.dim());
impl_op!(HybridInit, |e| e.sys.dim());
impl_op!(HybridRoot, |e| e.sys.num_roots());

impl<S: HybridSystem, M: JacMatrix> NonLinearOp for HybridRhs<'_, '_, S, M> {
    fn call_inplace(&self, x: &M::V, t: f64, y: &mut M::V) {
        let e = self.0;
        e.rhs_evals.set(e.rhs_evals.get() + 1);
        let mode = e.mode.get();
        y.for_each_batch_host([x], |y, [x], _| e.sys.rhs(&mode, t, x, y));
    }
}

impl<S: HybridSystem, M: JacMatrix> NonLinearOpJacobian for HybridRhs<'_, '_, S, M> {
    fn jac_mul_inplace(&self, x: &M::V, t: f64, v: &M::V, y: &mut M::V) {
        let e = self.0;
        let mode = e.mode.get();
        let mut vals = e.vals.borrow_mut();
        y.for_each_batch_host([x, v], |y, [x, v], _| {
            e.sys.jacobian(&mode, t, x, &mut vals);
            y.fill(0.0);
            for (&(r, c), &a) in e.pattern.iter().zip(vals.iter()) {
                y[r] += a * v[c];
            }
        });
    }
    fn jacobian_inplace(&self, x: &M::V, t: f64, y: &mut M) {
        let e = self.0;
        e.jac_evals.set(e.jac_evals.get() + 1);
        let mode = e.mode.get();
        let xs = x.clone_as_vec();
        let mut vals = e.vals.borrow_mut();
        e.sys.jacobian(&mode, t, &xs, &mut vals);
        let mut slots = e.slots.borrow_mut();
        let slots = slots.get_or_insert_with(|| y.slots(&e.pattern));
        y.write(slots, &vals);
    }
    fn jacobian_sparsity(&self) -> Option<M::Sparsity> {
        self.0.sparsity.clone()
    }
}

impl<S: HybridSystem, M: JacMatrix> NonLinearOp for HybridRoot<'_, '_, S, M> {
    fn call_inplace(&self, x: &M::V, t: f64, g: &mut M::V) {
        let e = self.0;
        let mode = e.mode.get();
        g.for_each_batch_host([x], |g, [x], _| e.sys.roots(&mode, t, x, g));
    }
}

impl<S: HybridSystem, M: JacMatrix> ConstantOp for HybridInit<'_, '_, S, M> {
    fn call_inplace(&self, _t: f64, y: &mut M::V) {
        y.copy_from(&self.0.y0);
    }
}

impl<S: HybridSystem, M: JacMatrix> Op for HybridEqn<'_, S, M> {
    type T = f64;
    type V = M::V;
    type M = M;
    type C = M::C;
    fn context(&self) -> &M::C {
        &self.ctx
    }
    fn nstates(&self) -> usize {
        self.sys.dim()
    }
    fn nout(&self) -> usize {
        self.sys.dim()
    }
    fn nparams(&self) -> usize {
        0
    }
}

impl<'a, 's, S: HybridSystem, M: JacMatrix> OdeEquationsRef<'a> for HybridEqn<'s, S, M> {
    type Rhs = HybridRhs<'a, 's, S, M>;
    type Init = HybridInit<'a, 's, S, M>;
    type Root = HybridRoot<'a, 's, S, M>;
    type Mass = ParameterisedOp<'a, UnitCallable<M>>;
    type Out = ParameterisedOp<'a, UnitCallable<M>>;
    type Reset = ParameterisedOp<'a, UnitCallable<M>>;
}

impl<'s, S: HybridSystem, M: JacMatrix> OdeEquations for HybridEqn<'s, S, M> {
    fn rhs(&self) -> HybridRhs<'_, 's, S, M> {
        HybridRhs(self)
    }
    fn init(&self) -> HybridInit<'_, 's, S, M> {
        HybridInit(self)
    }
    fn mass(&self) -> Option<<Self as OdeEquationsRef<'_>>::Mass> {
        None
    }
    fn root(&self) -> Option<HybridRoot<'_, 's, S, M>> {
        Some(HybridRoot(self))
    }
    fn out(&self) -> Option<<Self as OdeEquationsRef<'_>>::Out> {
        None
    }
    fn set_params(&mut self, _p: &M::V) {}
    fn get_params(&self, p: &mut M::V) {
        let _ = &self.p;
        let _ = p;
    }
}
