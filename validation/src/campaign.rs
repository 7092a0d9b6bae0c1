//! The robustness campaign of issue 15: random valid guns over wide ranges,
//! fired with every integrator at every tolerance, each outcome counted.
//!
//! Guns are drawn with a seeded SplitMix64 generator (the same seed, the
//! same guns) around the RS2 file: chamber bore and stroke, seal cavity and
//! transfer channel (zero in part of the draws; both zero, a chamber with no
//! clearance, the model refuses: `MODEL.md` choice 14), ports up to the chamber
//! bore, wire or catalogue springs (catalogue springs up to five times
//! heavier than the piston), smooth and rifled bores, pellets and darts from
//! 0.1 to 5 g, heat loss on and off, 40 or 400 elements. A draw the model
//! refuses (a range error) is drawn again and counted.

use crate::Result;
use airgun::integrator::{self, Options};
use airgun::{fire, Integrator, Outcome, Setup, ShotSettings};
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The campaign's seed (`just campaign`, `airgun campaign --show`).
pub const SEED: u64 = 15;

/// SplitMix64: a small, fast, seeded generator (enough for drawing guns).
#[derive(Clone, Debug)]
pub struct SplitMix(u64);

impl SplitMix {
    /// A generator with seed `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform on `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform on `[lo, hi)`.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Zero with probability `p`, else uniform on `[lo, hi)`.
    pub fn zero_or_uniform(&mut self, p: f64, lo: f64, hi: f64) -> f64 {
        if self.chance(p) {
            0.0
        } else {
            self.uniform(lo, hi)
        }
    }

    /// `true` with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// One random gun and pellet.
#[derive(Clone, Debug)]
pub struct Draw {
    /// Index of the draw.
    pub index: usize,
    /// The `--set` assignments that make it from the RS2 files.
    pub sets: Vec<String>,
    /// The setup.
    pub setup: Setup,
}

/// Draw one gun (`index`, `elements`) from `rng`; `None` if the model
/// refuses it.
fn draw_one(rng: &mut SplitMix, index: usize, elements: usize) -> Option<Draw> {
    let mut sets: Vec<String> = Vec::new();
    let mut num = |k: &str, v: f64| sets.push(format!("{k}={v}"));
    let bore = rng.uniform(15.0, 40.0);
    let stroke = rng.uniform(25.0, 120.0);
    num("chamber.diameter_mm", bore);
    num("chamber.stroke_mm", stroke);
    let cavity = rng.zero_or_uniform(0.3, 0.0, 1.0);
    num("chamber.seal_cavity_depth_mm", cavity);
    num("chamber.port_diameter_mm", rng.uniform(1.0, bore));
    let channel = rng.zero_or_uniform(0.3, 0.0, 40.0);
    num("chamber.port_length_mm", channel);
    let heat = rng.zero_or_uniform(0.5, 0.0, 500.0);
    num("chamber.heat_transfer_w_m2k", heat);
    let piston = rng.log_uniform(0.05, 1.0);
    num("piston.mass_kg", piston);
    num("piston.seal_friction_kgf", rng.uniform(0.0, 5.0));
    let precompression = rng.uniform(5.0, 80.0);
    num("spring.precompression_mm", precompression);
    let catalogue = rng.chance(0.5);
    if catalogue {
        let free = stroke + precompression + rng.uniform(50.0, 200.0);
        num("spring.free_length_mm", free);
        num("spring.rate_n_per_m", rng.log_uniform(500.0, 20_000.0));
        num("spring.mass_kg", piston * rng.uniform(0.02, 5.0));
    } else {
        let coils = rng.uniform(20.0, 60.0).round();
        let wire = rng.uniform(1.5, 4.0);
        num("spring.total_coils", coils);
        num("spring.wire_diameter_mm", wire);
        num(
            "spring.outside_diameter_mm",
            rng.uniform(4.0 * wire, 0.95 * bore).max(4.0 * wire),
        );
        let free = coils * wire + stroke + precompression + rng.uniform(5.0, 60.0);
        num("spring.free_length_mm", free);
    }
    let barrel_bore = [4.5, 5.5, 6.35][(rng.unit() * 3.0) as usize % 3];
    num("barrel.bore_mm", barrel_bore);
    num("barrel.length_m", rng.uniform(0.1, 0.6));
    num("barrel.breech_gap_mm", rng.uniform(0.1, 2.0));
    let mass_g = rng.log_uniform(0.1, 5.0);
    num("pellet.mass_g", mass_g);
    let radius = 0.5e-3 * barrel_bore;
    num(
        "pellet.moment_of_inertia_kg_m2",
        0.4 * mass_g * 1e-3 * radius * radius,
    );
    num("pellet.breaking_force_kgf", rng.uniform(0.05, 5.0));
    num("pellet.elastic_friction_kgf", rng.uniform(0.0, 1.0));
    num("pellet.skirt_depth_mm", rng.uniform(0.0, 3.0));
    num("pellet.skirt_friction", rng.uniform(0.0, 0.3));
    let smooth = rng.chance(0.4);
    let twist = rng.uniform(0.2, 1.0);
    let mut setup = Setup::benchmark();
    if catalogue {
        for k in [
            "spring.total_coils",
            "spring.outside_diameter_mm",
            "spring.wire_diameter_mm",
            "spring.shear_modulus_gpa",
            "spring.density_kg_m3",
        ] {
            sets.push(format!("{k}=none"));
        }
    }
    if smooth {
        sets.push("barrel.twist_m_per_turn=none".into());
    } else {
        sets.push(format!("barrel.twist_m_per_turn={twist}"));
    }
    sets.push(format!("model.elements={elements}"));
    for s in &sets {
        setup.set(s).ok()?;
    }
    setup.model().ok()?;
    Some(Draw { index, sets, setup })
}

/// `count` valid guns at `elements` elements from seed `seed`, with the
/// number of draws the model refused.
pub fn draw(seed: u64, count: usize, elements: usize) -> (Vec<Draw>, usize) {
    let mut rng = SplitMix::new(seed);
    let mut guns = Vec::with_capacity(count);
    let mut refused = 0;
    while guns.len() < count {
        match draw_one(&mut rng, guns.len(), elements) {
            Some(d) => guns.push(d),
            None => refused += 1,
        }
    }
    (guns, refused)
}

/// How one shot ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Class {
    /// The pellet left the muzzle.
    Exit,
    /// The pellet stopped in the barrel.
    Stopped,
    /// The pellet never moved.
    NeverStarted,
    /// The time limit came first.
    TimeLimit,
    /// The integrator (or the model) returned an error.
    Failure(String),
    /// The shot panicked.
    Panic,
    /// A non-finite muzzle velocity or closure.
    NonFinite,
}

/// One shot of the campaign.
#[derive(Clone, Debug)]
pub struct Trial {
    /// The draw.
    pub gun: usize,
    /// Integrator name (the catalogue's).
    pub integrator: &'static str,
    /// rtol = atol (Euler: the step, s).
    pub tol: f64,
    /// Outcome.
    pub class: Class,
    /// Muzzle velocity, m/s (NaN unless it exited).
    pub velocity: f64,
    /// Closure over the initial energy.
    pub closure: f64,
    /// Wall time of the shot, s.
    pub wall: f64,
    /// The shot was finished by the native NDF after the named method
    /// (an explicit one) used its step limit held by stability
    /// ([`airgun::Integrator::Adaptive`]); not set for `tsit45-ndf`, which
    /// switches by design.
    pub handed_over: bool,
    /// Euler: the step the shot was fired at when it is smaller than
    /// [`Trial::tol`]: the campaign's step left the domain and the shot was
    /// fired again at the step the failure named
    /// ([`airgun::solve::SolveError::step_that_fits`]), up to
    /// [`EULER_REFIRES`] times.
    pub refired_step: Option<f64>,
}

/// How often an Euler shot that left the domain is fired again at the step
/// its failure named (the "Euler at a step it accepts").
pub const EULER_REFIRES: usize = 4;

/// Fire `setup` with `integrator`.
fn trial(
    d: &Draw,
    name: &'static str,
    integrator: Integrator,
    tol: f64,
    max_steps: Option<u64>,
) -> Trial {
    let mut settings = ShotSettings {
        integrator,
        max_steps,
        ..ShotSettings::default()
    };
    let switches_by_design = matches!(
        settings.integrator,
        Integrator::Switching { .. } | Integrator::NdfModal { .. }
    );
    let start = std::time::Instant::now();
    let mut refired_step = None;
    let mut result;
    let mut refires = 0;
    loop {
        result = catch_unwind(AssertUnwindSafe(|| {
            let model = d.setup.model()?;
            fire(&model, &settings)
        }));
        let fits = match &result {
            Ok(Err(airgun::Error::Solve(e))) => e.step_that_fits(),
            _ => None,
        };
        match (fits, &mut settings.integrator) {
            (Some(h), Integrator::Euler { dt }) if refires < EULER_REFIRES => {
                // The same span at the smaller step takes more steps.
                settings.max_steps = settings
                    .max_steps
                    .map(|m| (m as f64 * *dt / h).ceil() as u64);
                *dt = h;
                refired_step = Some(h);
                refires += 1;
            }
            _ => break,
        }
    }
    let handed_over = matches!(&result, Ok(Ok(s)) if s.stats.switches > 0 && !switches_by_design);
    let (class, velocity, closure) = match result {
        Err(_) => (Class::Panic, f64::NAN, f64::NAN),
        Ok(Err(e)) => (Class::Failure(e.to_string()), f64::NAN, f64::NAN),
        Ok(Ok(s)) => {
            let e0 = s.energy.start_total;
            let closure = s.energy.closure / e0;
            if !(s.muzzle_velocity.is_finite() && closure.is_finite()) {
                (Class::NonFinite, f64::NAN, f64::NAN)
            } else {
                let class = match s.outcome {
                    Outcome::MuzzleExit => Class::Exit,
                    Outcome::PelletStopped => Class::Stopped,
                    Outcome::PelletNeverStarted => Class::NeverStarted,
                    Outcome::TimeLimit => Class::TimeLimit,
                };
                let v = if class == Class::Exit {
                    s.muzzle_velocity
                } else {
                    f64::NAN
                };
                (class, v, closure)
            }
        }
    };
    Trial {
        gun: d.index,
        integrator: name,
        tol,
        class,
        velocity,
        closure,
        wall: start.elapsed().as_secs_f64(),
        handed_over,
        refired_step,
    }
}

/// What the campaign fires.
#[derive(Clone, Debug)]
pub struct Plan {
    /// Seed of the draws.
    pub seed: u64,
    /// Per integrator (catalogue name): the guns at each element count of
    /// [`Plan::elements`], in that order.
    pub integrators: Vec<(&'static str, Vec<usize>)>,
    /// Tolerances (rtol = atol).
    pub tolerances: Vec<f64>,
    /// Element counts.
    pub elements: Vec<usize>,
    /// Step limit of every shot (`None`: the methods' own, 10^7): explicit
    /// methods on the stiffest guns need 10^7 steps and minutes a shot.
    pub max_steps: Option<u64>,
}

impl Plan {
    /// A small version (`airgun campaign --small`, about half a minute): a
    /// few guns, the native NDF and diffsol's BDF.
    pub fn small() -> Self {
        Self {
            seed: SEED,
            integrators: vec![("ndf", vec![8]), ("bdf", vec![4])],
            tolerances: vec![1e-3, 1e-5, 1e-7],
            elements: vec![40],
            max_steps: None,
        }
    }

    /// The full campaign at `guns` guns: the native NDF and BDF and diffsol's
    /// BDF at `guns` guns with 40 elements and a tenth at 400; the partitioned
    /// and modal schemes, TR-BDF2, ESDIRK34, Tsit45 and Tsit45 switching to
    /// the NDF at a tenth and a hundredth;
    /// every tolerance from 1e-2 to 1e-9; at most 10^6 steps a shot.
    pub fn full(guns: usize) -> Self {
        let tenth = (guns / 10).max(1);
        let hundredth = (guns / 100).max(1);
        let fast = vec![guns, tenth];
        let slow = vec![tenth, hundredth];
        Self {
            seed: SEED,
            integrators: vec![
                ("ndf", fast.clone()),
                ("native-bdf", fast.clone()),
                ("bdf", fast.clone()),
                // With the cargo feature `cvode` (`--only cvode` fires it alone).
                #[cfg(feature = "cvode")]
                ("cvode", fast),
            ]
            .into_iter()
            .chain(SLOW.iter().map(|&name| (name, slow.clone())))
            .collect(),
            tolerances: vec![1e-2, 1e-3, 1e-5, 1e-7, 1e-9],
            elements: vec![40, 400],
            max_steps: Some(1_000_000),
        }
    }

    /// The campaign of the methods that take longer a shot (the partitioned
    /// and modal schemes, TR-BDF2, ESDIRK34, Tsit45, Tsit45 switching to the
    /// NDF) at `guns` guns with 40
    /// elements (`airgun campaign --slow`); the tolerances and step limit of
    /// [`Plan::full`]. Not at 400 elements, where TR-BDF2 takes up to 160 s a
    /// shot ([`Plan::full`] fires them there at a hundredth of its guns).
    pub fn slow(guns: usize) -> Self {
        Self {
            integrators: SLOW.iter().map(|&name| (name, vec![guns])).collect(),
            elements: vec![40],
            ..Self::full(guns)
        }
    }

    /// Only the integrators `names` (catalogue names): those of the plan
    /// with their guns, in the plan's order, then any other catalogue
    /// integrator with the guns of the plan's first (in [`Plan::full`] the
    /// fast methods', `guns` at 40 elements and a tenth at 400), in the order
    /// given. Names not in the catalogue are left out (the CLI refuses them
    /// first). Euler takes each tolerance as its step, s.
    pub fn only(mut self, names: &[String]) -> Self {
        let first = self
            .integrators
            .first()
            .map(|(_, c)| c.clone())
            .unwrap_or_default();
        let mut kept: Vec<(&'static str, Vec<usize>)> = self
            .integrators
            .iter()
            .filter(|(name, _)| names.iter().any(|n| n == name))
            .cloned()
            .collect();
        for n in names {
            if let Some(e) = integrator::entry(n) {
                if !kept.iter().any(|(name, _)| *name == e.name) {
                    kept.push((e.name, first.clone()));
                }
            }
        }
        self.integrators = kept;
        self
    }
}

/// The methods [`Plan::full`] fires at a tenth and a hundredth of its guns.
pub const SLOW: [&str; 6] = [
    "partitioned",
    "modal",
    "trbdf2",
    "esdirk34",
    "tsit45",
    "tsit45-ndf",
];

/// The campaign's results: every trial, with the reference shot of each gun
/// (native NDF at 1e-10).
#[derive(Clone, Debug)]
pub struct Campaign {
    /// The plan.
    pub plan: Plan,
    /// Draws the model refused, per element count.
    pub refused: Vec<(usize, usize)>,
    /// Per element count: the reference shot of each gun.
    pub references: Vec<(usize, Vec<Trial>)>,
    /// Every shot, with its element count.
    pub trials: Vec<(usize, Trial)>,
    /// Wall time, s.
    pub wall: f64,
}

/// Run `plan`.
pub fn run(plan: &Plan) -> Result<Campaign> {
    let start = std::time::Instant::now();
    let mut refused = Vec::new();
    let mut references = Vec::new();
    let mut trials = Vec::new();
    for (k, &n) in plan.elements.iter().enumerate() {
        let count = |guns: &Vec<usize>| guns.get(k).copied().unwrap_or(0);
        let most = plan
            .integrators
            .iter()
            .map(|p| count(&p.1))
            .max()
            .unwrap_or(0);
        let (guns, r) = draw(plan.seed ^ n as u64, most, n);
        refused.push((n, r));
        let reference: Vec<Trial> = guns
            .par_iter()
            .with_max_len(1)
            .map(|d| trial(d, "ndf", Integrator::ndf(1e-10), 1e-10, None))
            .collect();
        references.push((n, reference));
        let jobs: Vec<(&Draw, &'static str, f64)> = plan
            .integrators
            .iter()
            .flat_map(|(name, counts)| {
                let guns = &guns[..count(counts)];
                plan.tolerances
                    .iter()
                    .flat_map(move |&tol| guns.iter().map(move |d| (d, *name, tol)))
            })
            .collect();
        // One shot per task: shots differ in cost by 10^4 (a Tsit45 shot at
        // its step limit against an NDF shot), and rayon's default chunks
        // left the last chunk's shots to one core while the other idled.
        let done: Vec<Trial> = jobs
            .par_iter()
            .with_max_len(1)
            .map(|&(d, name, tol)| {
                let entry = integrator::entry(name).expect("a catalogue name");
                trial(
                    d,
                    name,
                    (entry.build)(&Options::at(tol)),
                    tol,
                    plan.max_steps,
                )
            })
            .collect();
        trials.extend(done.into_iter().map(|t| (n, t)));
    }
    Ok(Campaign {
        plan: plan.clone(),
        refused,
        references,
        trials,
        wall: start.elapsed().as_secs_f64(),
    })
}
