//! `airgun`: internal ballistics of spring-piston airguns from the command line.

mod compare;
mod fit;
mod report;
mod sweep;
mod testset;

use airgun::solve::LinearSolverKind;
use airgun::{fire, Setup, ShotSettings};
use anyhow::{Context, Result};
use clap::builder::{PossibleValue, PossibleValuesParser};
use clap::{Parser, Subcommand, ValueEnum};

#[derive(Parser)]
#[command(
    name = "airgun",
    version,
    about = "Internal ballistics of spring-piston airguns (Tavella's model)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fire one shot (default: the paper's benchmark, RS2 with the 0.670 g JSB pellet).
    Shot(ShotArgs),
    /// List the built-in presets.
    Presets,
    /// Reproduce the paper's firing cycle and parametric studies; write
    /// REPRODUCTION.md and figures.
    Paper(PaperArgs),
    /// Run the integrator study (convergence, work-precision, cost growth,
    /// energy drift, events); write NUMERICS.md, data/ and figures/.
    Study(StudyArgs),
    /// Write commented templates of a gun file and a pellet file to start from.
    Init(InitArgs),
    /// Sweep input keys over a grid or list of values, in parallel, and write CSV
    /// (one row per point; a failed point reports its error in its row).
    Sweep(SweepArgs),
    /// Compare variants of a gun and pellet side by side (velocity, energy,
    /// peaks, event times, the energy budget, and each variant's difference
    /// from the first), with overlaid firing cycles as figures (--out).
    Compare(CompareArgs),
    /// Merge the parts of a sharded sweep (`airgun sweep --shard K/N`) into the
    /// table one run writes, checking that every grid point is present exactly
    /// once.
    Merge(MergeArgs),
    /// Fit input keys to measured muzzle velocities (weighted least squares):
    /// fitted values with standard errors and correlations, residuals,
    /// chi-squared and leave-one-out cross-validation.
    Fit(FitArgs),
    /// Validate against the paper: calibrate, predict Table 2, compare Table 6,
    /// peaks and spring models; write REPORT.md and figures.
    Validate(ValidateArgs),
    /// Robustness campaign: random valid guns, every integrator, every
    /// tolerance; write CAMPAIGN.md with the outcome counts.
    Campaign(CampaignArgs),
    /// The stiff test set (ROBER, HIRES, OREGO, VDPOL, POLLU, BEAM) with every
    /// implicit integrator at rtol 1e-4 to 1e-10 against the reference
    /// solutions; write TESTSET.md.
    Testset(testset::TestsetArgs),
}

#[derive(clap::Args)]
struct PaperArgs {
    /// Directory for REPRODUCTION.md and figures/.
    #[arg(long, default_value = "paper")]
    out: std::path::PathBuf,
}

#[derive(clap::Args)]
struct StudyArgs {
    /// Directory for NUMERICS.md, data/ and figures/.
    #[arg(long, default_value = "paper")]
    out: std::path::PathBuf,
    /// Which study: full (about 9 min), quick (about 30 s) or smoke (seconds).
    #[arg(long, value_enum, default_value = "full")]
    preset: StudyPreset,
}

#[derive(Clone, Copy, ValueEnum)]
enum StudyPreset {
    /// Every section at full size.
    Full,
    /// Fewer tolerances and element counts, one repeat.
    Quick,
    /// The smallest configuration (what the tests run).
    Smoke,
}

#[derive(clap::Args)]
struct InitArgs {
    /// Path of the gun file to write.
    #[arg(long, default_value = "gun.toml")]
    gun: std::path::PathBuf,
    /// Path of the pellet file to write.
    #[arg(long, default_value = "pellet.toml")]
    pellet: std::path::PathBuf,
    /// Overwrite existing files.
    #[arg(long)]
    force: bool,
}

#[derive(clap::Args)]
struct SweepArgs {
    #[command(flatten)]
    common: Common,
    /// A grid axis `KEY=START:STOP:COUNT`, e.g. `chamber.port_diameter_mm=2:4:21`
    /// (repeatable; several axes make a Cartesian grid).
    #[arg(long = "range", value_name = "KEY=START:STOP:COUNT")]
    ranges: Vec<String>,
    /// A list axis `KEY=V1,V2,...`, e.g. `pellet.mass_g=0.510,0.547,0.670` (repeatable).
    #[arg(long = "values", value_name = "KEY=V1,V2,...")]
    lists: Vec<String>,
    /// Write the CSV to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
    /// Print one JSON object (the points and their results) instead of CSV.
    #[arg(long)]
    json: bool,
    /// Run only part K of N of the grid (1 <= K <= N; contiguous, disjoint
    /// blocks of grid points, e.g. `--shard $SLURM_ARRAY_TASK_ID/8` in a job
    /// array `1-8`): the CSV starts with the columns point (grid index) and
    /// points (grid size); `airgun merge` joins the parts.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
}

#[derive(clap::Args)]
struct CompareArgs {
    #[command(flatten)]
    common: Common,
    /// The variants, each `[LABEL:] [gun=G] [pellet=P] [KEY=VALUE ...]` on top
    /// of --gun, --pellet and --set (quote each), e.g.
    /// `"3 mm: chamber.port_diameter_mm=3.0"` (at least two).
    #[arg(required = true, num_args = 2.., value_name = "VARIANT")]
    variants: Vec<String>,
    /// Write the table (compare.md) and the figures of the overlaid firing
    /// cycles (SVG and PNG) to this directory.
    #[arg(long, value_name = "DIR")]
    out: Option<std::path::PathBuf>,
    /// Sample interval of the figures' firing cycles, s.
    #[arg(long, default_value_t = 1e-5)]
    trace_interval: f64,
    /// Print the shots and the table as one JSON object instead.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct MergeArgs {
    /// The shard tables written by `airgun sweep --shard K/N`, in any order.
    #[arg(required = true, value_name = "FILE")]
    parts: Vec<std::path::PathBuf>,
    /// Write the merged CSV to this file instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<std::path::PathBuf>,
}

#[derive(clap::Args)]
struct FitArgs {
    /// Measurement CSV (one row per configuration: gun, pellet, optional
    /// barrel_length_m and set, velocity_m_s with se_m_s, or sd_m_s with shots,
    /// or string_m_s; the _fps forms too). See `validation/data/table2.csv`.
    #[arg(long, value_name = "FILE")]
    data: std::path::PathBuf,
    /// A key with one value for all rows, optionally bounded:
    /// `chamber.discharge_coefficient=0.5:1` (repeatable).
    #[arg(long = "free", value_name = "KEY[=LO:HI]")]
    free: Vec<String>,
    /// A key with one value per distinct value of a column (gun, pellet,
    /// barrel_length_m, set, label): `pellet:pellet.skirt_friction` (repeatable).
    #[arg(long = "free-by", value_name = "COLUMN:KEY[=LO:HI]")]
    free_by: Vec<String>,
    /// Relative tolerance of the shots (native NDF).
    #[arg(long, default_value_t = 1e-8)]
    rtol: f64,
    /// Absolute tolerance of the shots, in units of each state's scale.
    #[arg(long, default_value_t = 1e-8)]
    atol: f64,
    /// A model-error term, m/s, added in quadrature to every row's standard
    /// error in the weights (0: weights from the measurements alone).
    #[arg(long, default_value_t = 0.0, value_name = "M_S")]
    model_sd: f64,
    /// Skip the leave-one-out cross-validation (one refit per row).
    #[arg(long)]
    no_cv: bool,
    /// Write measured against fitted velocity with error bars: SVG, or PNG
    /// if the name ends in `.png`.
    #[arg(long, value_name = "FILE")]
    plot: Option<std::path::PathBuf>,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct CampaignArgs {
    /// Directory for CAMPAIGN.md.
    #[arg(long, default_value = "validation")]
    out: std::path::PathBuf,
    /// Guns per integrator at 40 elements for the native NDF, native BDF and
    /// diffsol's BDF; a tenth at 400 elements, and a tenth and a hundredth
    /// for the methods that take longer a shot.
    #[arg(long, default_value_t = 1000)]
    guns: usize,
    /// The small version CI runs (a few guns; ignores --guns).
    #[arg(long)]
    small: bool,
    /// The slow methods' campaign (partitioned, modal, trbdf2, esdirk34,
    /// tsit45, tsit45-ndf): --guns guns at 40 elements.
    #[arg(long, conflicts_with = "small")]
    slow: bool,
    /// Print the `--set` arguments of gun GUN (as numbered in the campaign's
    /// failure list) at --elements elements, to replay it with `airgun shot`,
    /// and fire nothing.
    #[arg(long, value_name = "GUN")]
    show: Option<usize>,
    /// Element count of the gun --show prints (40 or 400 in the campaign).
    #[arg(long, default_value_t = 40)]
    elements: usize,
    /// Fire only these integrators (catalogue names, comma-separated; the
    /// summary then covers only them). One the campaign does not fire by
    /// default (ndf-stald, ndf-prop, euler, cvode) gets the guns of its fast
    /// methods; euler takes each tolerance as its step, s.
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
    /// Fire only at these tolerances (rtol = atol, comma-separated; default
    /// 1e-2, 1e-3, 1e-5, 1e-7, 1e-9).
    #[arg(long, value_delimiter = ',')]
    tolerances: Vec<f64>,
    /// Step limit of every shot (default 10^6 steps; 10000000 is the
    /// methods' own).
    #[arg(long)]
    step_limit: Option<u64>,
}

#[derive(clap::Args)]
struct ValidateArgs {
    /// Directory for REPORT.md and figures/.
    #[arg(long, default_value = "validation")]
    out: std::path::PathBuf,
    /// Print one JSON object (calibrated coefficients, RMS, wall time) to stdout.
    #[arg(long)]
    json: bool,
}

#[derive(Clone, Copy, ValueEnum)]
enum SpringArg {
    /// Finite-element spring (EQ 3-18).
    Fe,
    /// Mass-corrected spring (EQ 2).
    MassCorrected,
    /// Massless spring (EQ 1).
    Massless,
}

/// `--integrator`'s values: the names and summaries of the catalogue.
fn integrator_names() -> PossibleValuesParser {
    PossibleValuesParser::new(
        airgun::integrator::CATALOGUE
            .iter()
            .map(|e| PossibleValue::new(e.name).help(e.summary)),
    )
}

#[derive(Clone, Copy, ValueEnum)]
enum LinearArg {
    /// Dense nalgebra LU.
    Dense,
    /// faer sparse LU.
    Sparse,
    /// Banded LU of the spring block with a dense Schur complement for the border.
    Bordered,
}

/// Options shared by `shot` and `sweep`: what to fire and how to integrate it.
#[derive(clap::Args)]
struct Common {
    /// Gun: preset name or path to a TOML file.
    #[arg(long, default_value = "rs2")]
    gun: String,
    /// Pellet: preset name or path to a TOML file.
    #[arg(long, default_value = "jsb-0.670")]
    pellet: String,
    /// Barrel length, m (overrides barrel.length_m).
    #[arg(long)]
    barrel_length: Option<f64>,
    /// Finite-element count of the spring (overrides model.elements).
    #[arg(long)]
    elements: Option<i64>,
    /// Spring model (overrides model.spring_model).
    #[arg(long, value_enum)]
    spring: Option<SpringArg>,
    /// Integrator.
    #[arg(long, default_value = "ndf", value_parser = integrator_names())]
    integrator: String,
    /// Euler step, s.
    #[arg(long, default_value_t = airgun::DEFAULT_EULER_DT)]
    dt: f64,
    /// Relative tolerance of the adaptive integrators.
    #[arg(long, default_value_t = airgun::DEFAULT_RTOL)]
    rtol: f64,
    /// Absolute tolerance of the adaptive integrators, in units of each state
    /// component's scale (see the model documentation).
    #[arg(long, default_value_t = airgun::DEFAULT_ATOL)]
    atol: f64,
    /// Linear solver of the implicit integrators.
    #[arg(long, value_enum, default_value = "bordered")]
    linear_solver: LinearArg,
    /// Native NDF/BDF: keep the spring interior in every Newton matrix
    /// (by default it is left out while the steps are short against the
    /// spring's period).
    #[arg(long)]
    full_newton: bool,
    /// Time limit of the shot, s.
    #[arg(long, default_value_t = 0.05)]
    t_end: f64,
    /// Integrate the gas masses and energies as logarithms (positive by
    /// construction; the mass and energy balances are then not kept
    /// exactly: for numerical studies).
    #[arg(long)]
    log_gas: bool,
    /// Override any input field, e.g. `--set chamber.port_diameter_mm=3.0` or
    /// `--set pellet.mass_g=0.6` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

#[derive(clap::Args)]
struct ShotArgs {
    #[command(flatten)]
    common: Common,
    /// Write the firing cycle (piston, pellet, pressures, temperatures, Mach,
    /// energy ledger) to this file: CSV, or JSON if the name ends in `.json`.
    #[arg(long, value_name = "FILE")]
    trace: Option<std::path::PathBuf>,
    /// Add every state component to the --trace CSV.
    #[arg(long)]
    trace_state: bool,
    /// Sample interval of --trace, s.
    #[arg(long, default_value_t = 1e-5)]
    trace_interval: f64,
    /// Print one JSON object instead of the report.
    #[arg(long)]
    json: bool,
    /// Report the gun's recoil for a gun of this mass (kg, without its moving
    /// parts): velocity and displacement, peak acceleration, the impulse of
    /// the piston's impact, and a momentum check; adds gun_* columns to
    /// --trace and a `recoil` object to --json.
    #[arg(long, value_name = "KG")]
    gun_mass_kg: Option<f64>,
    /// Recoil: stiffness of the hold (shoulder) to ground, N/m (default 0: a
    /// free gun).
    #[arg(long, default_value_t = 0.0, value_name = "N_PER_M")]
    hold_stiffness_n_per_m: f64,
    /// Recoil: damping of the hold, N s/m (default 0).
    #[arg(long, default_value_t = 0.0, value_name = "N_S_PER_M")]
    hold_damping_n_s_per_m: f64,
    /// Recoil: write the gun's velocity and displacement against time to
    /// STEM-velocity and STEM-displacement (SVG and PNG).
    #[arg(long, value_name = "STEM")]
    recoil_figure: Option<std::path::PathBuf>,
    /// Units of the text report: `si` (m/s, J, kPa, m) or `imperial` (fps,
    /// ft-lbf, psi, grains, inches). JSON is always SI.
    #[arg(long, value_enum, default_value = "si")]
    units: UnitsArg,
}

#[derive(Clone, Copy, ValueEnum)]
enum UnitsArg {
    Si,
    Imperial,
}

fn main() {
    // Output piped into `head` and the like ends quietly when the reader
    // closes (the default action of SIGPIPE), instead of panicking in print!.
    #[cfg(unix)]
    // SAFETY: restoring a signal's default disposition at startup, before
    // any thread is spawned.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Shot(args) => shot(args),
        Command::Presets => {
            report::presets();
            Ok(())
        }
        Command::Validate(args) => validate(args),
        Command::Campaign(args) => campaign(args),
        Command::Fit(args) => fit::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Merge(args) => sweep::merge(args),
        Command::Compare(args) => compare::run(args),
        Command::Init(args) => init(args),
        Command::Paper(args) => paper(args),
        Command::Study(args) => study(args),
        Command::Testset(args) => testset::run(args),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn paper(a: PaperArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let r = airgun_paper::run()?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let path = a.out.join("REPRODUCTION.md");
    std::fs::write(&path, airgun_paper::markdown(&r))
        .with_context(|| format!("cannot write {}", path.display()))?;
    airgun_paper::write_figures(&r, &a.out.join("figures"))?;
    println!(
        "wrote {} in {:.2} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn study(a: StudyArgs) -> Result<()> {
    use airgun_paper::study;
    let config = match a.preset {
        StudyPreset::Full => study::StudyConfig::full(),
        StudyPreset::Quick => study::StudyConfig::quick(),
        StudyPreset::Smoke => study::StudyConfig::smoke(),
    };
    let start = std::time::Instant::now();
    let s = study::run(&config, |line| {
        eprintln!("[{:7.1} s] {line}", start.elapsed().as_secs_f64())
    })?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let path = a.out.join("NUMERICS.md");
    std::fs::write(&path, study::markdown(&s))
        .with_context(|| format!("cannot write {}", path.display()))?;
    study::write_data(&s, &a.out.join("data"))?;
    study::write_figures(&s, &a.out.join("figures"))?;
    println!(
        "wrote {} in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}

fn init(a: InitArgs) -> Result<()> {
    for (path, text) in [
        (&a.gun, airgun::GUN_TEMPLATE),
        (&a.pellet, airgun::PELLET_TEMPLATE),
    ] {
        if path.exists() && !a.force {
            anyhow::bail!("{} exists; use --force to overwrite it", path.display());
        }
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    println!(
        "edit them, then: airgun shot --gun {} --pellet {}",
        a.gun.display(),
        a.pellet.display()
    );
    Ok(())
}

fn campaign(a: CampaignArgs) -> Result<()> {
    use airgun_validation::campaign::{draw, run, Plan, SEED};
    if let Some(gun) = a.show {
        let (guns, _) = draw(SEED ^ a.elements as u64, gun + 1, a.elements);
        let sets: Vec<String> = guns[gun]
            .sets
            .iter()
            .map(|s| format!("--set {s}"))
            .collect();
        println!("{}", sets.join(" "));
        return Ok(());
    }
    let plan = if a.small {
        Plan::small()
    } else if a.slow {
        Plan::slow(a.guns)
    } else {
        Plan::full(a.guns)
    };
    let mut plan = plan;
    if !a.only.is_empty() {
        for name in &a.only {
            if airgun::integrator::entry(name).is_none() {
                anyhow::bail!("--only: no integrator named '{name}'");
            }
        }
        plan = plan.only(&a.only);
    }
    if !a.tolerances.is_empty() {
        if let Some(t) = a
            .tolerances
            .iter()
            .find(|t| !(t.is_finite() && **t > 0.0 && **t < 1.0))
        {
            anyhow::bail!("--tolerances: {t} is not a tolerance (> 0 and < 1)");
        }
        plan.tolerances = a.tolerances.clone();
    }
    if let Some(n) = a.step_limit {
        if n == 0 {
            anyhow::bail!("--step-limit: 0 steps (at least 1)");
        }
        plan.max_steps = Some(n);
    }
    let c = run(&plan)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let path = a.out.join("CAMPAIGN.md");
    std::fs::write(&path, airgun_validation::campaign_markdown(&c))
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "{} shots in {:.0} s; summary written to {}",
        c.trials.len(),
        c.wall,
        path.display()
    );
    Ok(())
}

fn validate(a: ValidateArgs) -> Result<()> {
    let start = std::time::Instant::now();
    let v = airgun_validation::run()?;
    let wall = start.elapsed().as_secs_f64();
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let report = a.out.join("REPORT.md");
    std::fs::write(&report, airgun_validation::markdown(&v))
        .with_context(|| format!("cannot write {}", report.display()))?;
    airgun_validation::write_figures(&v, &a.out.join("figures"))?;
    let c = &v.calibrations[0];
    if a.json {
        let pellets: Vec<serde_json::Value> = c
            .fits
            .iter()
            .map(|f| {
                serde_json::json!({
                    "mass_g": f.mass_g,
                    "coefficient": f.coefficient,
                    "paper_coefficient": f.paper_coefficient,
                    "rms": f.rms(),
                })
            })
            .collect();
        let out = serde_json::json!({
            "pellets": pellets,
            "rms": c.rms(),
            "table4_rms": v.table4_rms,
            "report": report.display().to_string(),
            "wall_time_s": wall,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        for f in &c.fits {
            println!(
                "JSB {:.3} g: skirt friction {:.4} (Table 4: {:.3}), prediction RMS {:.2} m/s",
                f.mass_g,
                f.coefficient,
                f.paper_coefficient,
                f.rms()
            );
        }
        println!(
            "overall prediction RMS {:.2} m/s; report written to {} in {wall:.2} s",
            c.rms(),
            report.display()
        );
    }
    Ok(())
}

/// The setup and shot settings the common options describe.
fn build(a: &Common, sample_interval: Option<f64>) -> Result<(Setup, ShotSettings)> {
    let request = request(a);
    Ok((request.setup()?, request.settings(sample_interval)?))
}

/// The shot request the common options describe.
fn request(a: &Common) -> airgun::Request {
    let mut sets = Vec::new();
    if let Some(l) = a.barrel_length {
        sets.push(format!("barrel.length_m={l}"));
    }
    if let Some(s) = a.spring {
        let name = match s {
            SpringArg::Fe => "fe",
            SpringArg::MassCorrected => "mass-corrected",
            SpringArg::Massless => "massless",
        };
        sets.push(format!("model.spring_model=\"{name}\""));
    }
    if let Some(n) = a.elements {
        sets.push(format!("model.elements={n}"));
    }
    sets.extend(a.set.iter().cloned());
    airgun::Request {
        gun: a.gun.clone(),
        pellet: a.pellet.clone(),
        sets,
        integrator: a.integrator.clone(),
        options: airgun::integrator::Options {
            rtol: a.rtol,
            atol: a.atol,
            dt: a.dt,
            linear_solver: match a.linear_solver {
                LinearArg::Dense => LinearSolverKind::Dense,
                LinearArg::Sparse => LinearSolverKind::Sparse,
                LinearArg::Bordered => LinearSolverKind::Bordered,
            },
            partial_newton: !a.full_newton,
        },
        t_end: a.t_end,
        formulation: if a.log_gas {
            airgun::Formulation::LogGas
        } else {
            airgun::Formulation::Conservative
        },
    }
}

fn shot(a: ShotArgs) -> Result<()> {
    if a.trace.is_some() && !(a.trace_interval.is_finite() && a.trace_interval > 0.0) {
        anyhow::bail!(
            "--trace-interval = {} is out of range: must be > 0 s",
            a.trace_interval
        );
    }
    let hold = a
        .gun_mass_kg
        .map(|m| airgun::recoil::Hold::new(m, a.hold_stiffness_n_per_m, a.hold_damping_n_s_per_m))
        .transpose()?;
    if hold.is_none() && a.recoil_figure.is_some() {
        anyhow::bail!("--recoil-figure needs --gun-mass-kg");
    }
    // Recoil samples every accepted step unless a trace interval is asked for.
    let sample = match (&a.trace, hold) {
        (Some(_), _) => Some(a.trace_interval),
        (None, Some(_)) => Some(1e-9),
        (None, None) => None,
    };
    let (setup, settings) = build(&a.common, sample)?;
    let model = setup.model()?;
    let shot = match fire(&model, &settings) {
        Ok(shot) => shot,
        Err(e) => {
            return Err(anyhow::Error::new(e).context(airgun::failure_context(&model, &settings)))
        }
    };
    let recoil = match &hold {
        Some(h) => {
            let events: Vec<f64> = shot.events.iter().map(|e| e.time).collect();
            Some(airgun::recoil::recoil(&model, &shot.trace, &events, h)?)
        }
        None => None,
    };
    if let Some(path) = &a.trace {
        let (mut header, mut data) = airgun::trace_table(&model, &shot.trace, a.trace_state);
        if let Some(r) = &recoil {
            header.extend(
                [
                    "gun_displacement_m",
                    "gun_velocity_m_s",
                    "gun_acceleration_m_s2",
                ]
                .map(String::from),
            );
            for (row, g) in data.iter_mut().zip(&r.samples) {
                row.extend([g.x, g.v, g.a]);
            }
        }
        let text = if path.extension().is_some_and(|e| e == "json") {
            airgun::table_json(&header, &data)
        } else {
            airgun::table_csv(&header, &data)
        };
        std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let (Some(stem), Some(r)) = (&a.recoil_figure, &recoil) {
        report::recoil_figures(stem, r)?;
    }
    if a.json {
        let mut v = airgun::report::shot_json(&setup, &model, &settings, &shot)?;
        if let (Some(r), Some(h)) = (&recoil, &hold) {
            v["recoil"] = report::recoil_json(r, h);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        let imperial = matches!(a.units, UnitsArg::Imperial);
        print!(
            "{}",
            report::text(&setup, &model, &settings, &shot, imperial)
        );
        print!("{}", report::stress_text(&model));
        if let (Some(r), Some(h)) = (&recoil, &hold) {
            print!("{}", report::recoil_text(r, h));
        }
    }
    Ok(())
}
