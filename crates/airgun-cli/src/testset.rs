//! `airgun testset`: the stiff test set (crate `airgun-testset`) with every
//! implicit integrator at every tolerance; writes TESTSET.md.

use airgun_testset::{markdown, problems, Method, TestsetConfig};
use anyhow::{Context, Result};

/// Arguments of `airgun testset`.
#[derive(clap::Args)]
pub struct TestsetArgs {
    /// Directory for TESTSET.md.
    #[arg(long, default_value = "paper")]
    out: std::path::PathBuf,
    /// Runs per cell (the median time is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    /// Only these problems (comma-separated names: rober, hires, orego, vdpol, pollu, beam).
    #[arg(long, value_delimiter = ',')]
    problems: Vec<String>,
    /// Only these integrators (comma-separated: ndf, ndf-stald, ndf-prop, ndf-order2,
    /// native-bdf, cvode, cvode-stald, bdf, esdirk34, trbdf2).
    #[arg(long, value_delimiter = ',')]
    only: Vec<String>,
}

/// Run the test set and write the report.
pub fn run(a: TestsetArgs) -> Result<()> {
    let mut config = TestsetConfig {
        repeats: a.repeats,
        ..TestsetConfig::default()
    };
    if !a.problems.is_empty() {
        config.problems = a
            .problems
            .iter()
            .map(|n| {
                problems::by_name(n).with_context(|| {
                    let all: Vec<&str> = problems::all().iter().map(|p| p.name).collect();
                    format!("no test problem {n:?}; the problems are {}", all.join(", "))
                })
            })
            .collect::<Result<_>>()?;
    }
    if !a.only.is_empty() {
        config.methods = a
            .only
            .iter()
            .map(|n| {
                Method::by_name(n).with_context(|| {
                    let all: Vec<&str> = Method::all().iter().map(|m| m.name()).collect();
                    format!(
                        "no test-set integrator {n:?}; they are {} (cvode needs the cvode feature)",
                        all.join(", ")
                    )
                })
            })
            .collect::<Result<_>>()?;
    }
    let start = std::time::Instant::now();
    let runs = config.run(|r| {
        let what = match &r.outcome {
            Ok(d) => format!("{d:.2} digits, {} steps", r.stats.steps),
            Err(e) => format!("failed: {e}"),
        };
        eprintln!(
            "[{:7.1} s] {} {} rtol {:e}: {what}",
            start.elapsed().as_secs_f64(),
            r.problem,
            r.method.name(),
            r.rtol
        );
    });
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let path = a.out.join("TESTSET.md");
    let command = "just testset";
    std::fs::write(&path, markdown(&config, &runs, command))
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "wrote {} in {:.1} s",
        path.display(),
        start.elapsed().as_secs_f64()
    );
    Ok(())
}
