//! A shot described by names and numbers, as the command line and the Python
//! package take it: gun and pellet (preset or file), `KEY=VALUE` overrides,
//! the integrator by its catalogue name and its options.

use crate::error::{Error, Result};
use crate::fire::ShotSettings;
use crate::integrator::{entry, Formulation, Options, CATALOGUE};
use crate::setup::Setup;

/// A shot request. Defaults: the benchmark (`rs2`, `jsb-0.670`), no
/// overrides, the native NDF (`ndf`) at the default options, 0.05 s.
#[derive(Clone, Debug, PartialEq)]
pub struct Request {
    /// Gun: preset name or path to a TOML file.
    pub gun: String,
    /// Pellet: preset name or path to a TOML file.
    pub pellet: String,
    /// Overrides `KEY=VALUE`, applied in order ([`Setup::set`]).
    pub sets: Vec<String>,
    /// Integrator name of [`CATALOGUE`] (`ndf`, `bdf`, `euler`, ...).
    pub integrator: String,
    /// Tolerances, Euler step, linear solver, Newton variant.
    pub options: Options,
    /// Time limit, s.
    pub t_end: f64,
    /// The variables integrated.
    pub formulation: Formulation,
}

impl Default for Request {
    fn default() -> Self {
        Self {
            gun: "rs2".into(),
            pellet: "jsb-0.670".into(),
            sets: Vec::new(),
            integrator: "ndf".into(),
            options: Options::default(),
            t_end: ShotSettings::default().t_end,
            formulation: Formulation::Conservative,
        }
    }
}

impl Request {
    /// The gun and pellet with the overrides applied.
    pub fn setup(&self) -> Result<Setup> {
        let mut setup = Setup::load(&self.gun, &self.pellet)?;
        for s in &self.sets {
            setup.set(s)?;
        }
        Ok(setup)
    }

    /// The shot settings, sampling a trace every `sample_interval` s if
    /// given; an unknown integrator name is an error listing the known ones.
    pub fn settings(&self, sample_interval: Option<f64>) -> Result<ShotSettings> {
        let e = entry(&self.integrator).ok_or_else(|| Error::Invalid {
            origin: format!("integrator `{}`", self.integrator),
            message: format!(
                "unknown integrator; known: {}",
                CATALOGUE
                    .iter()
                    .map(|e| e.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
        if let Some(dt) = sample_interval {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(Error::Invalid {
                    origin: "trace interval".into(),
                    message: format!("{dt} is out of range: must be > 0 s"),
                });
            }
        }
        Ok(ShotSettings {
            integrator: (e.build)(&self.options),
            t_end: self.t_end,
            sample_interval,
            max_steps: None,
            formulation: self.formulation,
        })
    }
}
