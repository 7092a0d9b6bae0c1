//! Stability-limit detection of the NDF at orders 3-5, by trial.
//!
//! The formulas of orders 3-5 are not A-stable: on undamped oscillatory
//! modes (the finite-element spring, the test set's BEAM) a step in the
//! part of the imaginary axis their stability regions leave out amplifies
//! the mode, the error test cuts the step, and the integration settles at
//! a nearly constant step set by stability rather than accuracy (BEAM at
//! rtol 1e-4: 48,043 steps at order 5, 196 at order 2). CVODE's answer
//! (`CVodeSetStabLimDet`) estimates the dominant characteristic root from
//! the scaled derivatives of the last steps. This one does not diagnose:
//! when the step has stagnated at order `>= 3` for `patience` steps it
//! *tries* order 2 (A-stable, so the modes are damped rather than grown)
//! for [`PROBE_STEPS`] steps and keeps the cap only if the step then is at
//! least [`PROBE_GAIN`] times the stagnant one (it holds: the higher orders'
//! step was itself falling); otherwise the order is freed and `patience`
//! doubles, so a problem that is accuracy-limited pays for a geometrically
//! thinning sequence of probes. A probe that held its step without that
//! gain is remembered for [`RECALL_STEPS`] steps, and the cap is taken
//! after all if the higher orders' step falls below its step over
//! [`RECALL_FALL`]. A kept cap is held for `hold` steps (doubling at every
//! renewal), then freed, so that a stability limit that has ended (a
//! transient) does not keep the order low.

/// Steps of stagnation before the first probe (it doubles after each failed
/// probe).
const FIRST_PATIENCE: u64 = 40;
/// A window counts as stagnant while the step stays below this multiple of
/// the step it began with.
const STAGNANT_GROWTH: f64 = 2.0;
/// Steps at order 2 a probe takes before it is judged.
const PROBE_STEPS: u64 = 30;
/// The step a probe must reach, as a multiple of the stagnant one, for the
/// cap to be kept.
const PROBE_GAIN: f64 = 1.0;
/// A probe whose step falls below this fraction of the stagnant one is
/// abandoned at once.
const PROBE_ABANDON: f64 = 0.5;
/// A probe that held its step at order 2 without the gain is remembered for
/// this many steps ...
const RECALL_STEPS: u64 = 4 * PROBE_STEPS;
/// ... and the cap is taken after all if the higher orders' step falls below
/// its order-2 step divided by this.
const RECALL_FALL: f64 = 2.0;
/// Steps a kept cap is first held (it doubles at every renewal).
const FIRST_HOLD: u64 = 200;
/// The order a probe and a kept cap allow.
const CAPPED_ORDER: usize = 2;

#[derive(Clone, Copy, Debug)]
enum Phase {
    /// Counting stagnant steps at order >= 3 since `h_start`.
    Watching { steps: u64, h_start: f64 },
    /// Trying order 2 from the stagnant step `h_before`.
    Probing { steps: u64, h_before: f64 },
    /// Order capped after a successful probe, for `steps` more steps.
    Capped { steps: u64 },
}

/// The detector's state (one per integration; kept across event restarts,
/// where the order restarts at 1 anyway).
#[derive(Clone, Debug)]
pub(crate) struct StabilityProbe {
    phase: Phase,
    patience: u64,
    hold: u64,
    /// After a probe that held its step but did not gain: the order-2 step
    /// it ended on (s), and for how many more steps it is remembered.
    recall: (f64, u64),
    /// Probes taken and probes that kept the cap (read by the tests).
    probes: u64,
    kept: u64,
}

impl StabilityProbe {
    pub fn new() -> Self {
        Self {
            phase: Phase::Watching {
                steps: 0,
                h_start: 0.0,
            },
            patience: FIRST_PATIENCE,
            hold: FIRST_HOLD,
            recall: (0.0, 0),
            probes: 0,
            kept: 0,
        }
    }

    /// The highest order the next step may take (`max_order` outside a
    /// probe or a cap).
    pub fn order_cap(&self, max_order: usize) -> usize {
        match self.phase {
            Phase::Watching { .. } => max_order,
            Phase::Probing { .. } | Phase::Capped { .. } => CAPPED_ORDER.min(max_order),
        }
    }

    /// Account for an accepted step of `order` and size `h` (s).
    pub fn observe(&mut self, order: usize, h: f64) {
        self.phase = match self.phase {
            Phase::Watching { steps, h_start } => {
                let (h2, left) = self.recall;
                self.recall = (h2, left.saturating_sub(1));
                if left > 0 && order > CAPPED_ORDER && h * RECALL_FALL < h2 {
                    // The higher orders have fallen well below the step the
                    // last probe held at order 2: it was right after all.
                    self.recall = (0.0, 0);
                    self.keep()
                } else if order <= CAPPED_ORDER || h > STAGNANT_GROWTH * h_start {
                    Phase::Watching {
                        steps: 0,
                        h_start: h,
                    }
                } else if steps + 1 >= self.patience {
                    self.probes += 1;
                    Phase::Probing {
                        steps: 0,
                        h_before: h,
                    }
                } else {
                    Phase::Watching {
                        steps: steps + 1,
                        h_start,
                    }
                }
            }
            Phase::Probing { steps, h_before } => {
                if h < PROBE_ABANDON * h_before {
                    self.fail(h)
                } else if steps + 1 < PROBE_STEPS {
                    Phase::Probing {
                        steps: steps + 1,
                        h_before,
                    }
                } else if h >= PROBE_GAIN * h_before {
                    self.keep()
                } else {
                    self.recall = (h, RECALL_STEPS);
                    self.fail(h)
                }
            }
            Phase::Capped { steps } => {
                if steps <= 1 {
                    Phase::Watching {
                        steps: 0,
                        h_start: h,
                    }
                } else {
                    Phase::Capped { steps: steps - 1 }
                }
            }
        };
    }

    fn keep(&mut self) -> Phase {
        self.kept += 1;
        let steps = self.hold;
        self.hold = self.hold.saturating_mul(2);
        Phase::Capped { steps }
    }

    fn fail(&mut self, h: f64) -> Phase {
        self.patience = self.patience.saturating_mul(2);
        Phase::Watching {
            steps: 0,
            h_start: h,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stagnant_step_at_high_order_starts_a_probe_and_a_grown_step_keeps_its_cap() {
        let mut p = StabilityProbe::new();
        // The first step opens the window.
        p.observe(5, 1e-4);
        for _ in 0..FIRST_PATIENCE {
            assert_eq!(p.order_cap(5), 5);
            p.observe(5, 1e-4);
        }
        assert_eq!(p.order_cap(5), CAPPED_ORDER);
        assert_eq!(p.probes, 1);
        for i in 0..PROBE_STEPS {
            assert_eq!(p.order_cap(5), CAPPED_ORDER);
            p.observe(2, 1e-4 * (1.0 + i as f64));
        }
        assert_eq!(p.kept, 1);
        for _ in 0..FIRST_HOLD {
            assert_eq!(p.order_cap(5), CAPPED_ORDER);
            p.observe(2, 1e-2);
        }
        assert_eq!(p.order_cap(5), 5);
    }

    /// A detector whose first probe, from a stagnant 1e-4 s at order 5,
    /// ended on 0.8e-4 s at order 2.
    fn after_a_probe_that_held_without_gain() -> StabilityProbe {
        let mut p = StabilityProbe::new();
        // The first step opens the window.
        p.observe(5, 1e-4);
        for _ in 0..FIRST_PATIENCE {
            p.observe(5, 1e-4);
        }
        for _ in 0..PROBE_STEPS {
            p.observe(2, 0.8e-4);
        }
        p
    }

    #[test]
    fn a_probe_whose_step_falls_frees_the_order_and_doubles_the_patience() {
        let mut p = after_a_probe_that_held_without_gain();
        assert_eq!((p.probes, p.kept), (1, 0));
        assert_eq!(p.order_cap(5), 5);
        for _ in 0..2 * FIRST_PATIENCE - 1 {
            p.observe(5, 1e-4);
            assert_eq!(p.order_cap(5), 5);
        }
        p.observe(5, 1e-4);
        assert_eq!(p.order_cap(5), CAPPED_ORDER);
        // A probe whose step collapses is abandoned at once.
        p.observe(2, 1e-5);
        assert_eq!(p.order_cap(5), 5);
        assert_eq!((p.probes, p.kept), (2, 0));
    }

    #[test]
    fn higher_orders_falling_below_a_failed_probes_step_take_the_cap_after_all() {
        let mut p = after_a_probe_that_held_without_gain();
        assert_eq!(p.order_cap(5), 5);
        p.observe(5, 0.6e-4);
        assert_eq!(p.order_cap(5), 5);
        p.observe(5, 0.3e-4);
        assert_eq!(p.order_cap(5), CAPPED_ORDER);
        assert_eq!((p.probes, p.kept), (1, 1));
    }

    #[test]
    fn a_growing_step_or_a_low_order_is_not_stagnation() {
        let mut p = StabilityProbe::new();
        let mut h = 1e-6;
        for _ in 0..10 * FIRST_PATIENCE {
            h *= 1.05;
            p.observe(5, h);
        }
        for _ in 0..10 * FIRST_PATIENCE {
            p.observe(2, 1e-4);
        }
        assert_eq!(p.probes, 0);
    }
}
