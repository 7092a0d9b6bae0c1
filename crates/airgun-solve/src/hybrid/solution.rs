//! What an integration returns: the events, why it stopped, the final state
//! and the work counters.

/// One event on the timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Event<E> {
    /// What happened ([`crate::HybridSystem::Event`]).
    pub kind: E,
    /// Index of the root function that fired.
    pub root: usize,
    /// Time, s.
    pub t: f64,
}

/// Why the integration ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason<E> {
    /// A terminal event fired (which one).
    Terminal(E),
    /// The final time was reached.
    TimeLimit,
}

/// Work counters of one integration.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (always 0 for fixed-step methods).
    pub rejected_steps: u64,
    /// Right-hand-side evaluations (for [`crate::partitioned`] including
    /// the partial ones of its Newton iterations,
    /// [`crate::HybridSystem::rhs_implicit_part`]).
    pub rhs_evals: u64,
    /// Jacobian evaluations.
    pub jacobian_evals: u64,
    /// Matrix factorisations.
    pub factorisations: u64,
    /// Newton iterations.
    pub newton_iterations: u64,
    /// Failed Newton iterations.
    pub newton_failures: u64,
    /// Root-function evaluations.
    pub root_evals: u64,
    /// Refused step ends moved back into the domain
    /// ([`crate::HybridSystem::project`]) instead of being retried smaller.
    pub projections: u64,
    /// Accepted steps taken by the stiff method of a switching integrator
    /// ([`crate::tsit45_ndf`]); 0 for every other method.
    pub stiff_steps: u64,
    /// Changes of method inside the run of a switching integrator, in
    /// either direction ([`crate::tsit45_ndf`]); 0 for every other method.
    pub switches: u64,
    /// Wall-clock time of the integration, s.
    pub wall_time_s: f64,
}

impl Stats {
    /// The counters of two methods' work together (the wall time is the
    /// executor's, left 0).
    pub fn plus(&self, o: &Stats) -> Stats {
        Stats {
            steps: self.steps + o.steps,
            rejected_steps: self.rejected_steps + o.rejected_steps,
            rhs_evals: self.rhs_evals + o.rhs_evals,
            jacobian_evals: self.jacobian_evals + o.jacobian_evals,
            factorisations: self.factorisations + o.factorisations,
            newton_iterations: self.newton_iterations + o.newton_iterations,
            newton_failures: self.newton_failures + o.newton_failures,
            root_evals: self.root_evals + o.root_evals,
            projections: self.projections + o.projections,
            stiff_steps: self.stiff_steps + o.stiff_steps,
            switches: self.switches + o.switches,
            wall_time_s: 0.0,
        }
    }
}

/// The end of an integration.
#[derive(Clone, Debug)]
pub struct Solution<M, E> {
    /// Final time, s.
    pub t: f64,
    /// Final state.
    pub y: Vec<f64>,
    /// Final mode.
    pub mode: M,
    /// Events in the order they happened.
    pub events: Vec<Event<E>>,
    /// Why the integration stopped.
    pub stop: StopReason<E>,
    /// Work counters.
    pub stats: Stats,
}

/// The [`Solution`] of a system `S`.
pub type SolutionOf<S> =
    Solution<<S as crate::HybridSystem>::Mode, <S as crate::HybridSystem>::Event>;
