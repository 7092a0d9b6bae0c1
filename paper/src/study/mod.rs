//! The integrator study of `paper/NUMERICS.md`: convergence in the step, the
//! tolerance and the element count, work-precision, cost growth, energy drift
//! and events, for every integrator of the workspace (run by `just study`).

mod figures;
pub mod measure;
mod report;
mod sections;

pub use figures::write_figures;
use measure::{
    Scheme, BDF_BORDERED, BDF_DENSE, BDF_SPARSE, ESDIRK34_BORDERED, MODAL, NDF, NDF_MODAL,
    PARTITIONED, TRBDF2_BORDERED, TSIT45,
};
pub use report::{markdown, write_data};
pub use sections::{run, Study};

/// Which integrators at which tolerances.
pub type Plan = Vec<(Scheme, Vec<f64>)>;

/// What the study computes (element counts, tolerances, repeats). The
/// presets are [`StudyConfig::full`] (`just study`), [`StudyConfig::quick`]
/// (`just study-quick`) and [`StudyConfig::smoke`] (the test suite).
#[derive(Clone, Debug)]
pub struct StudyConfig {
    /// Name written into the report.
    pub label: &'static str,
    /// Element count of the benchmark in sections 1, 2, 6 and 7.
    pub base_n: usize,
    /// Euler steps of section 1, s (at least ten).
    pub euler_dts: Vec<f64>,
    /// Tolerance sweeps of sections 2 and 4 at `base_n`.
    pub tolerances: Plan,
    /// Further work-precision sweeps: `(n, plan)`.
    pub work_precision: Vec<(usize, Plan)>,
    /// Element counts of section 3 (a doubling sequence).
    pub element_counts: Vec<usize>,
    /// Scheme and tolerance of section 3.
    pub element_scheme: (Scheme, f64),
    /// Element counts of section 5.
    pub cost_counts: Vec<usize>,
    /// Schemes of section 5 (each at the loosest tolerance of its section-2
    /// sweep that reaches `cost_accuracy`).
    pub cost_schemes: Vec<Scheme>,
    /// Target relative muzzle-velocity error of section 5.
    pub cost_accuracy: f64,
    /// Section 5: schemes also timed at the largest of `cost_counts` at
    /// these tolerances, against the reference there (whether they keep the
    /// accuracy at that n, and at what cost).
    pub cost_check: Vec<(Scheme, Vec<f64>)>,
    /// Element counts for the Euler stability measurement of section 5.
    pub euler_counts: Vec<usize>,
    /// Element counts of the surge measurement (spring interior in or out of
    /// the error norm of the partitioned scheme).
    pub surge_counts: Vec<usize>,
    /// Element count and tolerances of the dry-fire measurement (vented
    /// chamber, the chain and piston alone until just before the impact).
    pub dry: (usize, Vec<f64>),
    /// Stability safety factors of the partitioned scheme to compare:
    /// `(n, tolerance, factors)`.
    pub safety: (usize, f64, Vec<f64>),
    /// Tolerance of sections 6 and 7.
    pub drift_tol: f64,
    /// Runs per timed point.
    pub repeats: usize,
    /// A point whose first run takes longer than this (s) is run only once.
    pub slow: f64,
}

fn tols(from: i32, to: i32) -> Vec<f64> {
    (from..=to).map(|k| 10f64.powi(-k)).collect()
}

impl StudyConfig {
    /// The full study (about 9 minutes in release mode on the 2-core machine).
    pub fn full() -> Self {
        Self {
            label: "full",
            base_n: 40,
            euler_dts: (0..12)
                .map(|k| 1.6e-7 * 0.5f64.powf(k as f64 / 2.0))
                .collect(),
            tolerances: vec![
                (BDF_BORDERED, tols(3, 10)),
                (BDF_SPARSE, tols(3, 10)),
                (BDF_DENSE, tols(3, 10)),
                (TRBDF2_BORDERED, tols(3, 10)),
                (ESDIRK34_BORDERED, tols(3, 10)),
                (TSIT45, tols(3, 10)),
                (PARTITIONED, tols(3, 9)),
                (NDF, tols(3, 10)),
                (MODAL, tols(3, 10)),
                (NDF_MODAL, tols(3, 10)),
                #[cfg(feature = "cvode")]
                (measure::CVODE, tols(3, 10)),
            ],
            work_precision: vec![
                (
                    640,
                    vec![
                        (BDF_BORDERED, tols(3, 9)),
                        (BDF_SPARSE, tols(4, 6)),
                        (TRBDF2_BORDERED, tols(4, 8)),
                        (ESDIRK34_BORDERED, tols(4, 8)),
                        (TSIT45, tols(4, 7)),
                        (PARTITIONED, tols(4, 8)),
                        (NDF, tols(3, 9)),
                        (MODAL, tols(4, 9)),
                        (NDF_MODAL, tols(4, 9)),
                        #[cfg(feature = "cvode")]
                        (measure::CVODE, tols(3, 9)),
                    ],
                ),
                (
                    4096,
                    vec![
                        (BDF_BORDERED, tols(5, 8)),
                        (ESDIRK34_BORDERED, tols(5, 6)),
                        (TSIT45, tols(5, 6)),
                        (PARTITIONED, tols(5, 8)),
                        (NDF, tols(5, 8)),
                        (MODAL, tols(5, 8)),
                        (NDF_MODAL, tols(5, 8)),
                        #[cfg(feature = "cvode")]
                        (measure::CVODE, tols(5, 8)),
                    ],
                ),
            ],
            element_counts: (0..=12).map(|k| 1usize << k).collect(),
            element_scheme: (PARTITIONED, 1e-8),
            cost_counts: vec![10, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096, 10_000],
            cost_schemes: vec![
                BDF_BORDERED,
                TRBDF2_BORDERED,
                ESDIRK34_BORDERED,
                TSIT45,
                PARTITIONED,
                NDF,
                MODAL,
                NDF_MODAL,
            ],
            cost_accuracy: 1e-6,
            cost_check: vec![
                (MODAL, tols(5, 7)),
                (NDF_MODAL, tols(6, 7)),
                (PARTITIONED, tols(6, 7)),
            ],
            euler_counts: vec![10, 20, 40, 80, 160, 320, 640],
            surge_counts: vec![64, 256, 1024],
            dry: (160, tols(3, 7)),
            safety: (320, 1e-4, vec![0.5, 0.7, 0.9, 1.0]),
            drift_tol: 1e-6,
            repeats: 3,
            slow: 4.0,
        }
    }

    /// A reduced study (about 30 seconds): fewer tolerances, element counts
    /// up to 256, one repeat.
    pub fn quick() -> Self {
        let mut c = Self::full();
        c.label = "quick";
        c.euler_dts = (0..10)
            .map(|k| 1.6e-7 * 0.5f64.powf(k as f64 / 2.0))
            .collect();
        c.tolerances = c
            .tolerances
            .into_iter()
            .map(|(s, _)| (s, tols(4, 8)))
            .collect();
        c.work_precision = vec![(
            256,
            vec![
                (BDF_BORDERED, tols(5, 7)),
                (PARTITIONED, tols(5, 7)),
                (NDF, tols(5, 7)),
            ],
        )];
        c.element_counts = (0..=8).map(|k| 1usize << k).collect();
        c.cost_counts = vec![16, 32, 64, 128, 256];
        c.cost_check = vec![(MODAL, tols(5, 6))];
        c.surge_counts = vec![64, 256];
        c.repeats = 1;
        c
    }

    /// The smallest study that exercises every section (for tests, in debug
    /// builds): a 4-element spring, three tolerances per scheme.
    pub fn smoke() -> Self {
        Self {
            label: "smoke",
            base_n: 4,
            euler_dts: (0..10).map(|k| 1.6e-7 * 0.7f64.powi(k)).collect(),
            tolerances: vec![
                (BDF_BORDERED, tols(5, 7)),
                (TRBDF2_BORDERED, tols(5, 7)),
                (PARTITIONED, tols(5, 7)),
                (NDF, tols(5, 7)),
            ],
            work_precision: vec![(8, vec![(BDF_BORDERED, tols(5, 6))])],
            element_counts: vec![1, 2, 4, 8],
            element_scheme: (BDF_BORDERED, 1e-8),
            cost_counts: vec![2, 4, 8],
            cost_schemes: vec![BDF_BORDERED, PARTITIONED, NDF],
            cost_accuracy: 1e-5,
            cost_check: vec![(NDF, tols(5, 6))],
            euler_counts: vec![2, 4],
            surge_counts: vec![8],
            dry: (8, tols(4, 5)),
            safety: (8, 1e-4, vec![0.5, 0.9]),
            drift_tol: 1e-6,
            repeats: 1,
            slow: 1.0,
        }
    }
}
