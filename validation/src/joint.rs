//! Comparison 6: a joint fit of all 24 cells of Table 2 (one skirt friction
//! coefficient per pellet plus gun-wide parameters chosen by what the data
//! determine) with honest cross-validation: leave one cell, one barrel or one
//! pellet out, and fit two pellets to predict the other two.

use crate::data::table2_rows;
use crate::error::Result;
use crate::PELLETS;
use airgun_fit::{fit, refit, Fit, FitOptions, FitSettings, FreeSpec, Problem};

/// A gun-wide parameter the joint fit may free: its key and bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    /// Input key.
    pub key: &'static str,
    /// Lower bound, in the key's unit.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Why it is uncertain.
    pub why: &'static str,
}

/// The gun-wide candidates: quantities the paper does not measure, or
/// measures statically while the shot is dynamic.
pub const CANDIDATES: [Candidate; 8] = [
    Candidate {
        key: "chamber.discharge_coefficient",
        lo: 0.2,
        hi: 1.0,
        why: "port discharge coefficient (the paper uses 1)",
    },
    Candidate {
        key: "piston.seal_friction_kgf",
        lo: 0.0,
        hi: 20.0,
        why: "piston seal friction (measured statically)",
    },
    Candidate {
        key: "chamber.heat_transfer_w_m2k",
        lo: 0.0,
        hi: 5000.0,
        why: "wall heat transfer (the paper fits adiabatic)",
    },
    Candidate {
        key: "model.restitution",
        lo: 0.0,
        hi: 1.0,
        why: "piston restitution at impact (MODEL-NOTES reference: 0)",
    },
    Candidate {
        key: "pellet.breaking_force_kgf",
        lo: 0.0,
        hi: 20.0,
        why: "shot-start force, one value for every pellet (measured statically)",
    },
    Candidate {
        key: "pellet.elastic_friction_kgf",
        lo: 0.0,
        hi: 5.0,
        why: "pellet elastic friction, one value for every pellet",
    },
    Candidate {
        key: "spring.shear_modulus_gpa",
        lo: 60.0,
        hi: 90.0,
        why: "spring shear modulus (not given; MODEL-NOTES 2)",
    },
    Candidate {
        key: "spring.precompression_mm",
        lo: 20.0,
        hi: 90.0,
        why: "spring precompression (spacers; MODEL-NOTES 3)",
    },
];

/// Most gun-wide parameters added to the four friction coefficients (the
/// issue's budget of six free parameters).
pub const MAX_GUN_WIDE: usize = 2;

/// The 95% point of the F distribution with 1 and `dof` degrees of freedom,
/// the square of Student's t at 0.975 by its Cornish-Fisher expansion to
/// second order in 1/dof (4.38 at 19 degrees of freedom, where the exact
/// value is 4.381).
pub fn f_critical(dof: usize) -> f64 {
    let (z, n) = (1.959_964_f64, dof.max(1) as f64);
    let t = z
        + (z.powi(3) + z) / (4.0 * n)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * n * n);
    t * t
}

/// Whether adding a parameter that lowers chi-squared from `before` to
/// `after`, leaving `dof` degrees of freedom, passes the partial F test at
/// 95%: `(before - after) / (after / dof) > F(1, dof)`. The misfit scale is
/// the larger model's chi-squared per degree of freedom, since the cells
/// scatter far beyond their standard errors.
pub fn passes_f_test(before: f64, after: f64, dof: usize) -> bool {
    dof > 0 && (before - after) / (after / dof as f64) > f_critical(dof)
}

/// One candidate tried in a selection round.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial {
    /// The candidate.
    pub candidate: Candidate,
    /// Its fitted value.
    pub value: f64,
    /// Its standard error (measurement errors only), `None` if undetermined.
    pub std_error: Option<f64>,
    /// Fitted at a bound.
    pub at_bound: bool,
    /// Chi-squared of the fit.
    pub chi2: f64,
    /// RMS residual, m/s.
    pub rms: f64,
    /// Relative standard error of the worst-determined direction.
    pub worst_direction: f64,
    /// Largest |correlation| of the candidate with another parameter.
    pub max_correlation: f64,
    /// Whether the velocity is smooth near the solution ([`Fit::smooth`]).
    pub smooth: bool,
}

/// Cross-validation of one choice of free parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CrossValidation {
    /// Leave-one-cell-out RMS, m/s.
    pub loo: f64,
    /// Leave-one-barrel-out RMS, m/s (each barrel length's four cells
    /// predicted by a fit to the other five lengths).
    pub lobo: f64,
    /// Leave-one-pellet-out RMS, m/s (each pellet's six cells predicted with
    /// its friction coefficient from a straight line in pellet mass through
    /// the other three pellets' fitted coefficients).
    pub lopo: f64,
    /// Transfer checks: (fitted pellets, predicted pellets, RMS m/s).
    pub transfer: Vec<(Vec<&'static str>, Vec<&'static str>, f64)>,
}

/// Comparison 6.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Friction coefficients alone.
    pub base: Fit,
    /// Its cross-validation.
    pub base_cv: CrossValidation,
    /// The selection rounds, each every remaining candidate tried.
    pub rounds: Vec<Vec<Trial>>,
    /// The chosen gun-wide parameters.
    pub chosen: Vec<Candidate>,
    /// The joint fit with them (the base fit if none is chosen).
    pub fit: Fit,
    /// Its cross-validation.
    pub cv: CrossValidation,
    /// The joint fit's parameters' preset values (Table 4 for the
    /// coefficients, the first row's pellet file for a shared pellet key).
    pub presets: Vec<f64>,
    /// The joint fit weighted with a model-error term equal to its extra
    /// scatter (`sigma_i = sqrt(se_i^2 + s^2)`): (s m/s, the fit, its
    /// cross-validation).
    pub weighted: (f64, Fit, CrossValidation),
    /// The measured rows, in the fits' order.
    pub problem_rows: Vec<airgun_fit::MeasuredShot>,
    /// Wall time of the joint fit alone (with its leave-one-out refits), s.
    pub fit_seconds: f64,
}

fn specs(chosen: &[Candidate]) -> Result<Vec<FreeSpec>> {
    let mut s = vec![FreeSpec::grouped("pellet:pellet.skirt_friction")?];
    for c in chosen {
        s.push(FreeSpec::shared(&format!("{}={}:{}", c.key, c.lo, c.hi))?);
    }
    Ok(s)
}

fn problem(chosen: &[Candidate], start: Option<&[f64]>) -> Result<Problem> {
    problem_with(chosen, start, 0.0)
}

fn problem_with(chosen: &[Candidate], start: Option<&[f64]>, model_sd: f64) -> Result<Problem> {
    let settings = FitSettings {
        model_sd,
        ..FitSettings::default()
    };
    let mut p = Problem::new(table2_rows(), &specs(chosen)?, settings)?;
    if let Some(x) = start {
        for (q, &v) in p.parameters.iter_mut().zip(x) {
            q.start = match q.bounds {
                Some((lo, hi)) => v.clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo)),
                None => v,
            };
        }
    }
    Ok(p)
}

/// The parameters' starting values from the presets (Table 4 for the
/// coefficients, the first row's files for a shared key), without firing.
fn presets(chosen: &[Candidate]) -> Result<Vec<f64>> {
    let rows = table2_rows();
    let setups = rows
        .iter()
        .map(|r| r.setup())
        .collect::<airgun::Result<Vec<_>>>()?;
    let params = airgun_fit::free::parameters(&specs(chosen)?, &rows, |i, k| setups[i].number(k))?;
    Ok(params.into_iter().map(|p| p.start).collect())
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|r| r * r).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// Index of pellet `name`'s friction coefficient.
fn friction_index(p: &Problem, name: &str) -> usize {
    p.parameters
        .iter()
        .position(|q| q.group.as_ref().is_some_and(|(_, v)| v == name))
        .expect("one coefficient per pellet")
}

fn mass(name: &str) -> f64 {
    PELLETS
        .iter()
        .find(|p| p.0 == name)
        .expect("a JSB preset")
        .1
}

/// Fit the rows of `train` pellets (starting from `x`), set the other
/// pellets' coefficients from a least-squares line in mass through the
/// trained ones, and return the residuals of the `test` pellets' rows.
fn transfer(p: &Problem, x: &[f64], train: &[&str], test: &[&str]) -> Result<Vec<f64>> {
    let rows = |set: &[&str]| -> Vec<usize> {
        (0..p.rows.len())
            .filter(|&i| set.contains(&p.rows[i].pellet.as_str()))
            .collect()
    };
    let mut y = refit(p, &rows(train), x)?.x;
    let pts: Vec<(f64, f64)> = train
        .iter()
        .map(|n| (mass(n), y[friction_index(p, n)]))
        .collect();
    let k = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|q| q.0).sum::<f64>() / k,
        pts.iter().map(|q| q.1).sum::<f64>() / k,
    );
    let sxx: f64 = pts.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let slope = pts.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum::<f64>() / sxx;
    for n in test {
        y[friction_index(p, n)] = my + slope * (mass(n) - mx);
    }
    rows(test)
        .into_iter()
        .map(|i| Ok(p.velocity(i, &y)? - p.rows[i].velocity))
        .collect()
}

fn cross_validate(p: &Problem, f: &Fit) -> Result<CrossValidation> {
    let x: Vec<f64> = f.parameters.iter().map(|q| q.value).collect();
    let mut lobo = Vec::new();
    let mut lengths: Vec<f64> = p.rows.iter().filter_map(|r| r.barrel_length).collect();
    lengths.sort_by(f64::total_cmp);
    lengths.dedup();
    for l in lengths {
        let (test, train): (Vec<usize>, Vec<usize>) =
            (0..p.rows.len()).partition(|&i| p.rows[i].barrel_length == Some(l));
        let y = refit(p, &train, &x)?.x;
        for i in test {
            lobo.push(p.velocity(i, &y)? - p.rows[i].velocity);
        }
    }
    let names: Vec<&'static str> = PELLETS.iter().map(|q| q.0).collect();
    let mut lopo = Vec::new();
    for n in &names {
        let train: Vec<&str> = names.iter().copied().filter(|m| m != n).collect();
        lopo.extend(transfer(p, &x, &train, &[n])?);
    }
    let mut tr = Vec::new();
    for (train, test) in [
        (vec![names[0], names[3]], vec![names[1], names[2]]),
        (vec![names[0], names[1]], vec![names[2], names[3]]),
    ] {
        let r = transfer(p, &x, &train, &test)?;
        tr.push((train, test, rms(&r)));
    }
    Ok(CrossValidation {
        loo: f.cv_rms.expect("every cell can be left out"),
        lobo: rms(&lobo),
        lopo: rms(&lopo),
        transfer: tr,
    })
}

fn trial(chosen: &[Candidate], c: Candidate, start: &[f64]) -> Result<Trial> {
    let mut set = chosen.to_vec();
    set.push(c);
    let mut x = start.to_vec();
    x.push(*presets(&set)?.last().expect("the candidate"));
    let p = problem(&set, Some(&x))?;
    let f = fit(
        &p,
        FitOptions {
            cross_validate: false,
        },
    )?;
    let j = f.parameters.len() - 1;
    let q = &f.parameters[j];
    Ok(Trial {
        candidate: c,
        value: q.value,
        std_error: q.std_error,
        at_bound: q.at_bound,
        chi2: f.chi2,
        rms: f.rms,
        worst_direction: f
            .undetermined
            .iter()
            .chain(&f.determined)
            .map(|d| d.relative_std_error)
            .fold(0.0, f64::max),
        max_correlation: f.correlation[j]
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != j)
            .map(|(_, c)| c.map_or(1.0, f64::abs))
            .fold(0.0, f64::max),
        smooth: f.smooth(),
    })
}

/// The extra scatter `s` (m/s) with `sum r^2 / (se^2 + s^2) = dof`: how far
/// the cells scatter about the fit beyond their standard errors (0 if chi2
/// is already at most dof).
pub fn extra_scatter(f: &Fit) -> f64 {
    let dof = f.dof as f64;
    let chi = |s: f64| -> f64 {
        f.rows
            .iter()
            .map(|r| r.residual.powi(2) / (r.se.powi(2) + s * s))
            .sum()
    };
    if chi(0.0) <= dof {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, 100.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chi(mid) > dof {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Run comparison 6.
pub fn joint() -> Result<Joint> {
    let p0 = problem(&[], None)?;
    let base = fit(&p0, FitOptions::default())?;
    let base_cv = cross_validate(&p0, &base)?;
    let mut chosen: Vec<Candidate> = Vec::new();
    let mut current = base.clone();
    let mut rounds = Vec::new();
    while chosen.len() < MAX_GUN_WIDE {
        let start: Vec<f64> = current.parameters.iter().map(|q| q.value).collect();
        let trials: Vec<Trial> = CANDIDATES
            .iter()
            .filter(|c| !chosen.contains(c))
            .map(|&c| trial(&chosen, c, &start))
            .collect::<Result<_>>()?;
        let dof = current.dof - 1;
        let best = trials
            .iter()
            .filter(|t| {
                t.std_error.is_some()
                    && !t.at_bound
                    && t.smooth
                    && passes_f_test(current.chi2, t.chi2, dof)
            })
            .min_by(|a, b| a.chi2.total_cmp(&b.chi2))
            .map(|t| t.candidate);
        rounds.push(trials);
        let Some(c) = best else { break };
        chosen.push(c);
        let mut x = start;
        x.push(
            rounds
                .last()
                .expect("a round")
                .iter()
                .find(|t| t.candidate == c)
                .expect("tried")
                .value,
        );
        current = fit(
            &problem(&chosen, Some(&x))?,
            FitOptions {
                cross_validate: false,
            },
        )?;
    }
    let start: Vec<f64> = current.parameters.iter().map(|q| q.value).collect();
    let presets = presets(&chosen)?;
    let p = problem(&chosen, Some(&start))?;
    let t = std::time::Instant::now();
    let f = fit(&p, FitOptions::default())?;
    let fit_seconds = t.elapsed().as_secs_f64();
    let cv = cross_validate(&p, &f)?;
    let sd = extra_scatter(&f);
    let pw = problem_with(&chosen, Some(&start), sd)?;
    let fw = fit(&pw, FitOptions::default())?;
    let cvw = cross_validate(&pw, &fw)?;
    Ok(Joint {
        weighted: (sd, fw, cvw),
        problem_rows: p.rows.clone(),
        presets,
        base,
        base_cv,
        rounds,
        chosen,
        fit: f,
        cv,
        fit_seconds,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_f_test_threshold_matches_tables() {
        // F(1, n) at 95%: 4.4139 (18), 4.3807 (19), 4.3512 (20), 4.1709 (30).
        for (n, f) in [(18, 4.4139), (19, 4.3807), (20, 4.3512), (30, 4.1709)] {
            assert!((f_critical(n) - f).abs() < 2e-3, "{n}: {}", f_critical(n));
        }
        assert!(passes_f_test(2321.9, 1793.8, 19));
        assert!(!passes_f_test(1793.8, 1612.0, 18));
    }
}
