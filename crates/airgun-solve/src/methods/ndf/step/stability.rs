//! Stability-limit detection for the NDF (opt-in,
//! [`crate::NdfSettings::stability_limit_detection`]).
//!
//! BDF orders 3-5 are not stable near the imaginary axis: on undamped
//! oscillatory modes (a mechanical chain, the BEAM problem) their step is
//! held by stability, not accuracy, and the error test keeps cutting steps
//! that grew. CVODE detects this from the ratios of derivative estimates;
//! this detector tests it directly instead. When error-test rejections at
//! order 3 or more recur (more than [`TRIGGER`] in an exponentially
//! weighted window of about [`1 / (1 - DECAY)`](DECAY) steps), the order is
//! capped at 2 (A-stable) for a trial of [`TRIAL_STEPS`] steps. If the step
//! at the end of the trial is more than [`GAIN`] times the one before it,
//! the step was stability-limited: the cap is kept for a hold that doubles
//! with every confirmation. Otherwise the cap is lifted and the next trial
//! waits twice as long. Accuracy-limited problems therefore pay at most
//! occasional short trials.

/// Weight of the past in the rejection count, per accepted step.
const DECAY: f64 = 0.99;
/// Weighted rejections at order >= 3 that start a trial.
const TRIGGER: f64 = 1.5;
/// Steps of a trial at order <= 2.
const TRIAL_STEPS: u32 = 100;
/// Step growth over a trial that confirms a stability limit.
const GAIN: f64 = 2.0;
/// First hold of a confirmed cap and first wait before a new trial, steps.
const FIRST_HOLD: u64 = 200;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// No cap; counting rejections.
    Watching,
    /// Capped at order 2 to compare the step with `h_before`.
    Trial { left: u32, h_before: f64 },
    /// Capped at order 2 for `left` more steps.
    Capped { left: u64 },
}

/// The detector's state.
#[derive(Clone, Debug)]
pub(crate) struct StabilityLimit {
    enabled: bool,
    rejections: f64,
    phase: Phase,
    hold: u64,
    wait: u64,
    since_trial: u64,
    /// Trials run and caps confirmed (for reports).
    pub trials: u64,
    pub confirmed: u64,
}

impl StabilityLimit {
    pub fn new(enabled: bool) -> Self {
        Self {
            enabled,
            rejections: 0.0,
            phase: Phase::Watching,
            hold: FIRST_HOLD,
            wait: 0,
            since_trial: 0,
            trials: 0,
            confirmed: 0,
        }
    }

    /// The highest order allowed now, of `max_order`.
    #[inline(always)]
    pub fn order_limit(&self, max_order: usize) -> usize {
        match self.phase {
            Phase::Watching => max_order,
            _ => max_order.min(2),
        }
    }

    /// An error-test rejection at `order`.
    #[inline(always)]
    pub fn rejected(&mut self, order: usize) {
        if self.enabled && order >= 3 {
            self.rejections += 1.0;
        }
    }

    /// An accepted step of size `h`; the step the method will take next is
    /// `h_next`. Returns true when the order must drop to the cap now.
    pub fn accepted(&mut self, h_next: f64) -> bool {
        if !self.enabled {
            return false;
        }
        self.rejections *= DECAY;
        self.since_trial += 1;
        match self.phase {
            Phase::Watching => {
                if self.rejections > TRIGGER && self.since_trial >= self.wait {
                    self.trials += 1;
                    self.phase = Phase::Trial {
                        left: TRIAL_STEPS,
                        h_before: h_next,
                    };
                    return true;
                }
            }
            Phase::Trial { left, h_before } => {
                if left > 1 {
                    self.phase = Phase::Trial {
                        left: left - 1,
                        h_before,
                    };
                } else if h_next > GAIN * h_before {
                    self.confirmed += 1;
                    self.phase = Phase::Capped { left: self.hold };
                    self.hold *= 2;
                } else {
                    self.phase = Phase::Watching;
                    self.rejections = 0.0;
                    self.since_trial = 0;
                    self.wait = (2 * self.wait).max(FIRST_HOLD);
                }
            }
            Phase::Capped { left } => {
                self.phase = if left > 1 {
                    Phase::Capped { left: left - 1 }
                } else {
                    self.rejections = 0.0;
                    self.since_trial = 0;
                    Phase::Watching
                };
            }
        }
        false
    }
}
