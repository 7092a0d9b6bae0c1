//! Firing a shot: the model through the chosen integrator, with the
//! observer that collects peaks and the trace.

use crate::error::Result;
use crate::hybrid::Hybrid;
use crate::integrator::{Formulation, Integrator};
use crate::shot::{Budget, EventRecord, Outcome, Peaks, Shot, ShotStats};
use crate::trace::Sample;
use airgun_model::{EventKind, Mode, Model, PelletMode, DEFAULT_FLOW_REGULARISATION};
use airgun_solve::StopReason;

/// Shot settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ShotSettings {
    /// Integrator.
    pub integrator: Integrator,
    /// Time limit, s. Default 0.05 (the firing cycle lasts about 10 ms).
    pub t_end: f64,
    /// Record a [`Sample`] at most this often, s (and at every mode change);
    /// `None` records nothing. Default `None`.
    pub sample_interval: Option<f64>,
    /// Step limit; `None` (the default) is the method's own, 10^7. Reaching
    /// it is an error naming the time reached.
    pub max_steps: Option<u64>,
    /// The variables integrated. Default [`Formulation::Conservative`].
    pub formulation: Formulation,
}

impl Default for ShotSettings {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            t_end: 0.05,
            sample_interval: None,
            max_steps: None,
            formulation: Formulation::Conservative,
        }
    }
}

/// The port law's regularisation width a shot at relative tolerance `rtol`
/// uses when the model leaves it open (`Options::flow_regularisation` is
/// `None`): `rtol / 10`, between [`DEFAULT_FLOW_REGULARISATION`] (1e-6, so
/// unchanged at rtol <= 1e-5) and 1e-3 (MODEL.md choice 7). Measured against
/// the width 1e-6 (the NDF at 1e-10): the muzzle velocity moves by 2e-6 (the
/// benchmark), 4e-6 and 1.3e-5 (campaign guns 222 and 0) relative at width
/// 1e-4, the width at rtol 1e-3; by 3.5e-5 to 8.9e-5 at 1e-3 (rtol 1e-2):
/// about a hundredth of the tolerance. What it buys: near equal pressures
/// the narrow law's slope is `1/sqrt(d)`, on which implicit methods' Newton
/// iterations jump across the kink; diffsol's TR-BDF2 at rtol 1e-3 on
/// campaign guns whose pellet never starts (the gas sloshing between
/// chamber and breech for 50 ms) took 10^6 steps and more, and takes 274 to
/// 4302 with the width 1e-4.
pub fn flow_regularisation_for(rtol: f64) -> f64 {
    if rtol <= 1e-5 {
        DEFAULT_FLOW_REGULARISATION
    } else {
        (rtol / 10.0).min(1e-3)
    }
}

/// Fire one shot. A model that leaves the port law's regularisation open
/// (`Options::flow_regularisation` is `None`) is fired with the width
/// [`flow_regularisation_for`] the integrator's relative tolerance (Euler,
/// which has none: the default 1e-6).
pub fn fire(model: &Model, settings: &ShotSettings) -> Result<Shot> {
    let widened;
    let model = match settings.integrator.tolerances() {
        Some((rtol, _)) if model.options().flow_regularisation.is_none() => {
            widened = model.with_flow_regularisation(flow_regularisation_for(rtol))?;
            &widened
        }
        _ => model,
    };
    let y0 = model.initial_state();
    let mode0 = model.initial_mode(&y0);
    let start_ledger = model.energies(&mode0, &y0);
    let mut peaks = Peaks::default();
    let mut trace = Vec::new();
    let mut next_sample = 0.0;
    let mut last_mode = mode0;
    // Largest pressure ratio across the port so far.
    let mut port_ratio = 0.0;
    let observe = |t: f64, y: &[f64], m: &Mode| {
        if let Some(dt) = settings.sample_interval {
            if t >= next_sample || *m != last_mode {
                next_sample = t + dt;
                last_mode = *m;
                trace.push(Sample::of(model, t, y, m, &model.border_at(m, y)));
            }
        }
        let [p_c, t_c, p_b, t_b] = model.gas_state_at(m, y);
        peaks.chamber_pressure.update(p_c, t);
        peaks.chamber_temperature.update(t_c, t);
        peaks.breech_pressure.update(p_b, t);
        peaks.breech_temperature.update(t_b, t);
        // The port Mach number rises with the pressure ratio alone: it can
        // only peak where the ratio does.
        let ratio = p_c.max(p_b) / p_c.min(p_b);
        if ratio > port_ratio {
            port_ratio = ratio;
            peaks.port_mach.update(model.port_mach(p_c, p_b), t);
        }
    };
    let sol = settings.integrator.run(
        &Hybrid(model),
        (&y0, mode0),
        (settings.t_end, settings.max_steps),
        settings.formulation,
        observe,
    )?;
    let outcome = match sol.stop {
        StopReason::Terminal(EventKind::MuzzleExit) => Outcome::MuzzleExit,
        StopReason::Terminal(_) => Outcome::PelletStopped,
        StopReason::TimeLimit if sol.mode.pellet == PelletMode::Seated => {
            Outcome::PelletNeverStarted
        }
        StopReason::TimeLimit => Outcome::TimeLimit,
    };
    if settings.sample_interval.is_some() && trace.last().is_none_or(|s| s.t < sol.t) {
        let b = model.border_at(&sol.mode, &sol.y);
        trace.push(Sample::of(model, sol.t, &sol.y, &sol.mode, &b));
    }
    let l = model.layout();
    let end_ledger = model.energies(&sol.mode, &sol.y);
    let v = sol.y[l.v_b()];
    Ok(Shot {
        outcome,
        muzzle_velocity: v,
        muzzle_energy: 0.5 * model.pellet().mass * v * v,
        exit_time: sol.t,
        pellet_travel: sol.y[l.x_b()],
        piston_travel: model.piston_travel(sol.y[l.x(l.n)]),
        events: sol
            .events
            .iter()
            .map(|e| EventRecord {
                kind: e.kind,
                time: e.t,
            })
            .collect(),
        peaks,
        energy: Budget::new(&start_ledger, &end_ledger),
        stats: ShotStats::from(&sol.stats),
        flow_regularisation: model.flow_regularisation(),
        trace,
        final_state: sol.y,
    })
}
