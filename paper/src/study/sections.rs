//! The computations of the study, section by section.

use super::measure::{
    benchmark, loglog_fit, measure, rel, Richardson, Run, Scheme, BDF_BORDERED, BDF_DENSE,
    BDF_SPARSE, ESDIRK34_BORDERED, EULER, EULER_PAPER_DT, MODAL, NDF, PARTITIONED, TRBDF2_BORDERED,
    TSIT45,
};
use super::StudyConfig;
use crate::Result;
use airgun::model::LedgerRow;
use airgun::solve::PartitionedSettings;
use airgun::{fire, trace_table, Integrator, Shot, ShotSettings};

/// Section 1: one Euler step size.
#[derive(Clone, Debug)]
pub struct EulerPoint {
    /// Step, s.
    pub dt: f64,
    /// Muzzle velocity, m/s.
    pub v: f64,
    /// Exit time, s.
    pub exit: f64,
    /// Budget closure, J.
    pub closure: f64,
    /// Median wall time, s.
    pub time: f64,
}

/// Section 3: one element count.
#[derive(Clone, Debug)]
pub struct ElementPoint {
    /// Element count.
    pub n: usize,
    /// Muzzle velocity, m/s.
    pub v: f64,
    /// Exit time, s.
    pub exit: f64,
    /// Spring elastic energy at exit, J.
    pub spring_elastic: f64,
    /// Spring kinetic energy at exit, J.
    pub spring_kinetic: f64,
    /// Root-mean-square difference of the piston velocity history from the
    /// finest count's, m/s (linear interpolation onto a common 10 us grid up
    /// to the finest count's muzzle exit).
    pub piston_history_diff: f64,
    /// Steps and wall time of the run.
    pub steps: u64,
    /// Wall time, s.
    pub time: f64,
}

/// Section 6: the budget residual along the shot for one scheme.
#[derive(Clone, Debug)]
pub struct Drift {
    /// Scheme name.
    pub scheme: &'static str,
    /// `(t s, residual J)`.
    pub residual: Vec<(f64, f64)>,
    /// Event times of the shot, s.
    pub events: Vec<f64>,
}

/// Section 7: steps around one event.
#[derive(Clone, Debug)]
pub struct Restart {
    /// Scheme name.
    pub scheme: &'static str,
    /// The event.
    pub event: airgun::model::EventKind,
    /// Event time, s.
    pub t: f64,
    /// Last step before the event, s.
    pub h_before: f64,
    /// First step after it, s.
    pub h_after: f64,
    /// Accepted steps in the 20 us before and after the event.
    pub steps_before: usize,
    /// See `steps_before`.
    pub steps_after: usize,
}

/// Everything the study measured.
#[derive(Clone, Debug)]
pub struct Study {
    /// The configuration it ran with.
    pub config: StudyConfig,
    /// Reference shots per element count `(n, scheme, tol, shot)`.
    pub references: Vec<(usize, &'static str, f64, Shot)>,
    /// Section 1.
    pub euler: Vec<EulerPoint>,
    /// Sections 2 and 4: every timed run.
    pub runs: Vec<Run>,
    /// Section 3.
    pub elements: Vec<ElementPoint>,
    /// Section 3: mass-corrected and massless spring `(name, v)`.
    pub lumped: Vec<(&'static str, f64)>,
    /// Section 5: timed runs per scheme at its fixed tolerance.
    pub cost: Vec<Run>,
    /// Section 5: the section-3 scheme's muzzle velocity (m/s) at the cost
    /// counts section 3 does not run `(n, v)`, the reference of the runs
    /// there.
    pub cost_references: Vec<(usize, f64)>,
    /// Section 5: the runs of [`StudyConfig::cost_check`].
    pub cost_check: Vec<Run>,
    /// Section 5: Euler at the paper's closure step for growing n `(n, v, closure)`.
    pub euler_growth: Vec<(usize, f64, f64)>,
    /// Section 5: partitioned steps with and without the spring interior in
    /// the error norm `(n, steps blind, steps monitored, v blind, v monitored)`.
    pub surge: Vec<(usize, u64, u64, f64, f64)>,
    /// Section 5: dry fire `(scheme, tol, closure J, steps)`.
    pub dry: Vec<(&'static str, f64, f64, u64)>,
    /// Partitioned scheme against its stability safety factor
    /// `(factor, closure J, steps, muzzle velocity m/s)` (NaN on failure).
    pub safety: Vec<(f64, f64, u64, f64)>,
    /// Section 6.
    pub drift: Vec<Drift>,
    /// Section 7.
    pub restarts: Vec<Restart>,
    /// Total wall time of the study, s.
    pub wall: f64,
}

impl Study {
    /// The reference shot at `n`.
    pub fn reference(&self, n: usize) -> &Shot {
        &self
            .references
            .iter()
            .find(|r| r.0 == n)
            .expect("reference")
            .3
    }
    /// Section 5's reference muzzle velocity at `n`, m/s: section 3's run
    /// there, else the one section 5 ran for its own counts.
    pub fn cost_reference(&self, n: usize) -> Option<f64> {
        self.elements
            .iter()
            .map(|p| (p.n, p.v))
            .chain(self.cost_references.iter().copied())
            .find(|p| p.0 == n)
            .map(|p| p.1)
    }
    /// Timed runs at `n` of `scheme`.
    pub fn runs_of(&self, n: usize, scheme: Scheme) -> Vec<&Run> {
        self.runs
            .iter()
            .filter(|r| r.n == n && r.scheme == scheme)
            .collect()
    }
    /// Element counts of the work-precision sweeps.
    pub fn wp_counts(&self) -> Vec<usize> {
        let mut v = vec![self.config.base_n];
        v.extend(self.config.work_precision.iter().map(|w| w.0));
        v
    }
    /// Section 1 fits over all steps: (order of v error, of exit-time
    /// error, of closure).
    pub fn euler_orders(&self) -> (f64, f64, f64) {
        self.euler_orders_from(0)
    }
    /// Section 1 fits over the steps from index `first` on (smallest last).
    pub fn euler_orders_from(&self, first: usize) -> (f64, f64, f64) {
        let r = self.reference(self.config.base_n);
        let pts = &self.euler[first.min(self.euler.len())..];
        let fit = |f: &dyn Fn(&EulerPoint) -> f64| {
            loglog_fit(&pts.iter().map(|p| (p.dt, f(p))).collect::<Vec<_>>()).0
        };
        (
            fit(&|p| (p.v - r.muzzle_velocity).abs()),
            fit(&|p| (p.exit - r.exit_time).abs()),
            fit(&|p| p.closure.abs()),
        )
    }
    /// Section 1: Richardson extrapolation of the two smallest steps with
    /// the theoretical order 1: `v_f + (v_f - v_c) / (r - 1)`.
    pub fn euler_richardson_first_order(&self) -> f64 {
        let k = self.euler.len();
        let (f, c) = (&self.euler[k - 1], &self.euler[k - 2]);
        f.v + (f.v - c.v) / (c.dt / f.dt - 1.0)
    }
    /// Section 1: Richardson estimate of the Euler limit from the three
    /// smallest steps with the observed order.
    pub fn euler_richardson(&self) -> Richardson {
        let k = self.euler.len();
        let r = self.euler[k - 2].dt / self.euler[k - 1].dt;
        Richardson::of(
            self.euler[k - 1].v,
            self.euler[k - 2].v,
            self.euler[k - 3].v,
            r,
        )
    }
    /// Section 3: Richardson/GCI from the three largest element counts.
    pub fn element_richardson(&self) -> Richardson {
        let e = &self.elements;
        let k = e.len();
        Richardson::of(e[k - 1].v, e[k - 2].v, e[k - 3].v, 2.0)
    }
    /// Relative muzzle-velocity error of a run against the reference at its n
    /// (NaN without a reference there).
    pub fn error(&self, r: &Run) -> f64 {
        let reference = self.references.iter().find(|x| x.0 == r.n);
        match (&r.shot, reference) {
            (Ok(s), Some(x)) => rel(s.muzzle_velocity, x.3.muzzle_velocity),
            _ => f64::NAN,
        }
    }
    /// Section 5: the tolerance of `scheme` used for the cost growth: the
    /// fastest of its section-2 runs that reached the cost accuracy.
    pub fn cost_tol(&self, scheme: Scheme) -> Option<f64> {
        self.runs_of(self.config.base_n, scheme)
            .into_iter()
            .filter(|r| self.error(r) <= self.config.cost_accuracy)
            .min_by(|a, b| a.time.total_cmp(&b.time))
            .map(|r| r.tol)
    }
}

/// End of the dry fire, s: before the piston reaches the chamber end (about
/// 9.1 ms), so no event interrupts the chain.
pub const DRY_END: f64 = 9.0e-3;

fn shot_at(n: usize, integrator: Integrator, sample: Option<f64>) -> Result<Shot> {
    let settings = ShotSettings {
        integrator,
        sample_interval: sample,
        ..ShotSettings::default()
    };
    Ok(fire(&benchmark(n)?.model()?, &settings)?)
}

fn reference(n: usize, tightest: f64) -> Result<(usize, &'static str, f64, Shot)> {
    let tol = (tightest * 0.1).max(1e-11);
    let s = shot_at(n, BDF_BORDERED.make(tol), None)?;
    Ok((n, BDF_BORDERED.name, tol, s))
}

/// Run the study. `progress` receives a line per stage.
pub fn run(config: &StudyConfig, mut progress: impl FnMut(&str)) -> Result<Study> {
    let start = std::time::Instant::now();
    let c = config;
    progress("references");
    let references = references(c)?;
    progress("1: Euler step convergence");
    let euler = euler_convergence(c)?;
    progress("2 and 4: tolerance sweeps and work-precision");
    let runs = tolerance_sweeps(c, &mut progress)?;
    progress("3: element count");
    let elements = element_convergence(c, &mut progress)?;
    let lumped = lumped_springs()?;
    let mut study = Study {
        config: c.clone(),
        references,
        euler,
        runs,
        elements,
        lumped,
        cost: Vec::new(),
        cost_references: Vec::new(),
        cost_check: Vec::new(),
        euler_growth: Vec::new(),
        surge: Vec::new(),
        dry: Vec::new(),
        safety: Vec::new(),
        drift: Vec::new(),
        restarts: Vec::new(),
        wall: 0.0,
    };
    progress("5: cost growth");
    cost_growth(c, &mut study, &mut progress)?;
    stability(c, &mut study)?;
    progress("6 and 7: energy drift and events");
    drift_and_events(c, &mut study)?;
    study.wall = start.elapsed().as_secs_f64();
    Ok(study)
}

/// The reference shots: at the base element count and at every count of
/// the work-precision plan, each at the tightest tolerance it plans.
fn references(c: &StudyConfig) -> Result<Vec<(usize, &'static str, f64, Shot)>> {
    let mut references = Vec::new();
    let tightest = |plan: &super::Plan| {
        plan.iter()
            .flat_map(|p| p.1.iter().copied())
            .fold(1.0, f64::min)
    };
    references.push(reference(c.base_n, tightest(&c.tolerances))?);
    for (n, plan) in &c.work_precision {
        references.push(reference(*n, tightest(plan))?);
    }
    Ok(references)
}

/// Section 1: Euler at every step of the plan.
fn euler_convergence(c: &StudyConfig) -> Result<Vec<EulerPoint>> {
    let base = benchmark(c.base_n)?;
    let mut euler = Vec::new();
    for &dt in &c.euler_dts {
        let r = measure(&base, c.base_n, EULER, dt, c.repeats, c.slow, None)?;
        if let Ok(s) = &r.shot {
            euler.push(EulerPoint {
                dt,
                v: s.muzzle_velocity,
                exit: s.exit_time,
                closure: s.energy.closure,
                time: r.time,
            });
        }
    }
    Ok(euler)
}

/// Sections 2 and 4: every scheme at every tolerance of the plans.
fn tolerance_sweeps(c: &StudyConfig, progress: &mut dyn FnMut(&str)) -> Result<Vec<Run>> {
    let mut runs = Vec::new();
    let mut plans = vec![(c.base_n, c.tolerances.clone())];
    plans.extend(c.work_precision.iter().cloned());
    for (n, plan) in &plans {
        let setup = benchmark(*n)?;
        for (name, tols) in plan {
            progress(&format!("   n = {n}, {name}"));
            for &tol in tols {
                runs.push(measure(&setup, *n, *name, tol, c.repeats, c.slow, None)?);
            }
        }
    }
    Ok(runs)
}

/// Section 3: the element-count sequence, with the piston-velocity history
/// against the finest.
fn element_convergence(
    c: &StudyConfig,
    progress: &mut dyn FnMut(&str),
) -> Result<Vec<ElementPoint>> {
    let (ename, etol) = c.element_scheme;
    let mut shots = Vec::new();
    for &n in &c.element_counts {
        progress(&format!("   n = {n}"));
        shots.push((n, shot_at(n, ename.make(etol), Some(1e-6))?));
    }
    let finest = &shots.last().expect("element counts").1;
    let grid: Vec<f64> = (0..)
        .map(|k| k as f64 * 1e-5)
        .take_while(|t| *t < finest.exit_time)
        .collect();
    // Piston velocity interpolated linearly between recorded samples.
    let history = |s: &Shot| -> Vec<f64> {
        grid.iter()
            .map(|&t| {
                let tr = &s.trace;
                let i = tr.partition_point(|p| p.t < t).clamp(1, tr.len() - 1);
                let (a, b) = (&tr[i - 1], &tr[i]);
                let w = if b.t > a.t {
                    ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                a.piston_velocity + w * (b.piston_velocity - a.piston_velocity)
            })
            .collect()
    };
    let h_fine = history(finest);
    let elements = shots
        .iter()
        .map(|(n, s)| {
            let h = history(s);
            let sq: f64 = h.iter().zip(&h_fine).map(|(a, b)| (a - b).powi(2)).sum();
            let d = (sq / h.len().max(1) as f64).sqrt();
            ElementPoint {
                n: *n,
                v: s.muzzle_velocity,
                exit: s.exit_time,
                spring_elastic: s.energy.end(LedgerRow::SpringElastic),
                spring_kinetic: s.energy.end(LedgerRow::SpringKinetic),
                piston_history_diff: d,
                steps: s.stats.steps,
                time: s.stats.wall_time_s,
            }
        })
        .collect();
    Ok(elements)
}

/// The lumped spring models of section 3.
fn lumped_springs() -> Result<Vec<(&'static str, f64)>> {
    let mut lumped = Vec::new();
    for (name, model) in [
        ("mass-corrected", "mass-corrected"),
        ("massless", "massless"),
    ] {
        let mut s = benchmark(1)?;
        s.set(&format!("model.spring_model=\"{model}\""))?;
        let settings = ShotSettings {
            integrator: BDF_BORDERED.make(1e-10),
            ..ShotSettings::default()
        };
        lumped.push((name, fire(&s.model()?, &settings)?.muzzle_velocity));
    }
    Ok(lumped)
}

/// Section 5: cost against the element count, Euler's growth and the
/// partitioned scheme's surge.
fn cost_growth(c: &StudyConfig, study: &mut Study, progress: &mut dyn FnMut(&str)) -> Result<()> {
    let (ename, etol) = c.element_scheme;
    for &n in &c.cost_counts {
        if !c.element_counts.contains(&n) {
            progress(&format!("   reference {ename} at {etol:.0e}, n = {n}"));
            let v = shot_at(n, ename.make(etol), None)?.muzzle_velocity;
            study.cost_references.push((n, v));
        }
    }
    for &sch in &c.cost_schemes {
        let Some(tol) = study.cost_tol(sch) else {
            continue;
        };
        for &n in &c.cost_counts {
            progress(&format!("   {sch}, n = {n}"));
            let run = measure(&benchmark(n)?, n, sch, tol, c.repeats, c.slow, None)?;
            study.cost.push(run);
        }
    }
    if let Some(&n) = c.cost_counts.iter().max() {
        for (sch, tols) in &c.cost_check {
            for &tol in tols {
                progress(&format!("   check: {sch} at {tol:.0e}, n = {n}"));
                let run = measure(&benchmark(n)?, n, *sch, tol, c.repeats, c.slow, None)?;
                study.cost_check.push(run);
            }
        }
    }
    for &n in &c.euler_counts {
        let s = shot_at(n, Integrator::Euler { dt: EULER_PAPER_DT }, None)
            .map(|s| (s.muzzle_velocity, s.energy.closure))
            .unwrap_or((f64::NAN, f64::NAN));
        study.euler_growth.push((n, s.0, s.1));
    }
    for &n in &c.surge_counts {
        let p = |monitor_spring| Integrator::Partitioned {
            rtol: 1e-6,
            atol: 1e-6,
            monitor_spring,
            stability_safety: PartitionedSettings::default().stability_safety,
        };
        let blind = shot_at(n, p(false), None)?;
        let watched = shot_at(n, p(true), None)?;
        study.surge.push((
            n,
            blind.stats.steps,
            watched.stats.steps,
            blind.muzzle_velocity,
            watched.muzzle_velocity,
        ));
    }
    Ok(())
}

/// Section 5, continued: the dry fire's closure and the partitioned
/// scheme's step cap.
fn stability(c: &StudyConfig, study: &mut Study) -> Result<()> {
    let (dry_n, dry_tols) = &c.dry;
    let mut dry_setup = benchmark(*dry_n)?;
    dry_setup.set("model.vented_chamber=true")?;
    let dry_model = dry_setup.model()?;
    for sch in [
        BDF_BORDERED,
        TRBDF2_BORDERED,
        ESDIRK34_BORDERED,
        TSIT45,
        PARTITIONED,
        NDF,
        MODAL,
    ] {
        let name = sch.name;
        for &tol in dry_tols {
            let settings = ShotSettings {
                integrator: sch.make(tol),
                t_end: DRY_END,
                ..ShotSettings::default()
            };
            if let Ok(sh) = fire(&dry_model, &settings) {
                study
                    .dry
                    .push((name, tol, sh.energy.closure, sh.stats.steps));
            }
        }
    }
    let (sn, stol, factors) = &c.safety;
    for &f in factors {
        let integrator = Integrator::Partitioned {
            rtol: *stol,
            atol: *stol,
            monitor_spring: false,
            stability_safety: f,
        };
        study.safety.push(match shot_at(*sn, integrator, None) {
            Ok(sh) => (f, sh.energy.closure, sh.stats.steps, sh.muzzle_velocity),
            Err(_) => (f, f64::NAN, 0, f64::NAN),
        });
    }
    Ok(())
}

/// Sections 6 and 7: energy drift along the shot and the steps around
/// events.
fn drift_and_events(c: &StudyConfig, study: &mut Study) -> Result<()> {
    let drift_schemes: Vec<(Scheme, f64)> = c
        .tolerances
        .iter()
        .map(|p| (p.0, c.drift_tol))
        .filter(|p| p.0 != BDF_DENSE && p.0 != BDF_SPARSE)
        .chain(std::iter::once((EULER, 2e-8)))
        .collect();
    let model = benchmark(c.base_n)?.model()?;
    for (sch, tol) in drift_schemes {
        let name = sch.name;
        // A sample at every accepted step: the step sizes around events.
        let s = shot_at(c.base_n, sch.make(tol), Some(1e-15))?;
        let (header, rows) = trace_table(&model, &s.trace, false);
        let e0 = header
            .iter()
            .position(|h| h.starts_with("energy_"))
            .expect("energy columns");
        let total = |r: &Vec<f64>| r[e0..].iter().sum::<f64>();
        let t0 = total(&rows[0]);
        let stride = (rows.len() / 2000).max(1);
        let residual = rows
            .iter()
            .step_by(stride)
            .map(|r| (r[0], total(r) - t0))
            .collect();
        study.drift.push(Drift {
            scheme: name,
            residual,
            events: s.events.iter().map(|e| e.time).collect(),
        });
        let times: Vec<f64> = s.trace.iter().map(|p| p.t).collect();
        for e in &s.events {
            let i = times.partition_point(|&t| t < e.time);
            let before = times[..i].iter().filter(|&&t| t > e.time - 2e-5).count();
            let after = times[i..]
                .iter()
                .filter(|&&t| t <= e.time + 2e-5 && t > e.time)
                .count();
            let h_before = if i >= 2 {
                times[i - 1] - times[i - 2]
            } else {
                f64::NAN
            };
            let j = times[i..].iter().position(|&t| t > e.time).map(|k| i + k);
            let h_after = j.map_or(f64::NAN, |j| times[j] - times[j - 1]);
            study.restarts.push(Restart {
                scheme: name,
                event: e.kind,
                t: e.time,
                h_before,
                h_after,
                steps_before: before,
                steps_after: after,
            });
        }
    }
    Ok(())
}
