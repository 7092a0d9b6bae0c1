//! Parameter sweeps: a grid or list of values over any input key, fired in
//! parallel on all cores. A failed point is reported in its row; it never
//! aborts the sweep. A grid can be split into disjoint shards ([`Shard`]) run
//! anywhere (job arrays, a Dask cluster) and merged back ([`merge`]) into
//! the table one run would have written.

mod csv;
mod shard;

pub use csv::{csv, csv_rows, header, COLUMNS};
pub use shard::{merge, Shard};

use crate::error::{Error, Result};
use crate::fire::{fire, ShotSettings};
use crate::setup::Setup;
use crate::shot::Outcome;
use rayon::prelude::*;

/// One swept input key and its values (TOML literals, as for `--set`).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Input key, e.g. `chamber.port_diameter_mm`.
    pub key: String,
    /// Values in the order they are swept.
    pub values: Vec<String>,
}

impl Axis {
    /// `KEY=START:STOP:COUNT`, `COUNT >= 2` evenly spaced values including both ends.
    pub fn range(spec: &str) -> Result<Self> {
        let bad = |m: &str| Error::Invalid {
            origin: format!("--range {spec}"),
            message: m.into(),
        };
        let (key, r) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=START:STOP:COUNT"))?;
        let parts: Vec<&str> = r.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(
                "expected KEY=START:STOP:COUNT, e.g. chamber.port_diameter_mm=2:4:21",
            ));
        }
        let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
        let (a, b) = match (num(parts[0]), num(parts[1])) {
            (Some(a), Some(b)) => (a, b),
            _ => return Err(bad("START and STOP must be finite numbers")),
        };
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad("COUNT must be an integer"))?;
        if !(2..=1_000_000).contains(&n) {
            return Err(bad("COUNT must be between 2 and 1000000"));
        }
        let values = (0..n)
            .map(|i| format!("{}", a + (b - a) * i as f64 / (n - 1) as f64))
            .collect();
        Ok(Self {
            key: key.trim().into(),
            values,
        })
    }

    /// `KEY=V1,V2,...`.
    pub fn list(spec: &str) -> Result<Self> {
        let bad = |m: &str| Error::Invalid {
            origin: format!("--values {spec}"),
            message: m.into(),
        };
        let (key, r) = spec
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=V1,V2,..."))?;
        let values: Vec<String> = r.split(',').map(|v| v.trim().to_string()).collect();
        if values.iter().any(|v| v.is_empty()) {
            return Err(bad("empty value in the list"));
        }
        Ok(Self {
            key: key.trim().into(),
            values,
        })
    }
}

/// What one point of a sweep produced.
#[derive(Clone, Debug, PartialEq)]
pub struct PointResult {
    /// Outcome of the shot.
    pub outcome: Outcome,
    /// Pellet velocity at the end, m/s.
    pub muzzle_velocity: f64,
    /// Pellet kinetic energy at the end, J.
    pub muzzle_energy: f64,
    /// End time, s.
    pub exit_time: f64,
    /// Peak chamber pressure, Pa.
    pub peak_chamber_pressure: f64,
    /// Peak breech pressure, Pa.
    pub peak_breech_pressure: f64,
    /// Peak chamber temperature, K.
    pub peak_chamber_temperature: f64,
    /// Energy-budget closure, J.
    pub closure: f64,
    /// Integrator steps.
    pub steps: u64,
    /// Event kinds in order.
    pub events: Vec<airgun_model::EventKind>,
}

/// One point: its values (one per axis) and its result or error message.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    /// Its index in the grid ([`point_values`]).
    pub index: usize,
    /// The value of each axis at this point.
    pub values: Vec<String>,
    /// The shot, or why it failed.
    pub result: std::result::Result<PointResult, String>,
}

/// Every combination of the axes' values (the first axis varies slowest).
pub fn grid(axes: &[Axis]) -> Vec<Vec<String>> {
    (0..grid_size(axes))
        .map(|i| point_values(axes, i))
        .collect()
}

/// Number of points in the grid of `axes` (the product of their lengths).
pub fn grid_size(axes: &[Axis]) -> usize {
    axes.iter().map(|a| a.values.len()).product()
}

/// The values of grid point `index` (`0 <= index < grid_size(axes)`), one per
/// axis, the first axis varying slowest: the `index`-th entry of [`grid`],
/// without building the grid.
pub fn point_values(axes: &[Axis], index: usize) -> Vec<String> {
    let mut rest = index;
    let mut values = vec![String::new(); axes.len()];
    for (a, v) in axes.iter().zip(values.iter_mut()).rev() {
        let n = a.values.len();
        *v = a.values[rest % n].clone();
        rest /= n;
    }
    values
}

fn one(
    base: &Setup,
    axes: &[Axis],
    values: &[String],
    settings: &ShotSettings,
) -> std::result::Result<PointResult, String> {
    let mut s = base.clone();
    for (a, v) in axes.iter().zip(values) {
        s.set(&format!("{}={v}", a.key))
            .map_err(|e| e.to_string())?;
    }
    let model = s.model().map_err(|e| e.to_string())?;
    let shot = fire(&model, settings).map_err(|e| e.to_string())?;
    Ok(PointResult {
        outcome: shot.outcome,
        muzzle_velocity: shot.muzzle_velocity,
        muzzle_energy: shot.muzzle_energy,
        exit_time: shot.exit_time,
        peak_chamber_pressure: shot.peaks.chamber_pressure.value,
        peak_breech_pressure: shot.peaks.breech_pressure.value,
        peak_chamber_temperature: shot.peaks.chamber_temperature.value,
        closure: shot.energy.closure,
        steps: shot.stats.steps,
        events: shot.events.iter().map(|e| e.kind).collect(),
    })
}

/// Fire every point of the grid of `axes` on `base`, in parallel; `progress`
/// is called once per finished point. Results are in grid order.
pub fn sweep(
    base: &Setup,
    axes: &[Axis],
    settings: &ShotSettings,
    progress: impl Fn() + Sync,
) -> Vec<Point> {
    sweep_range(base, axes, settings, 0..grid_size(axes), progress)
}

/// Fire the grid points with indices in `range` (clipped to the grid), in
/// parallel on the threads of the current rayon pool; results in grid order.
pub fn sweep_range(
    base: &Setup,
    axes: &[Axis],
    settings: &ShotSettings,
    range: std::ops::Range<usize>,
    progress: impl Fn() + Sync,
) -> Vec<Point> {
    let n = grid_size(axes);
    (range.start.min(n)..range.end.min(n))
        .into_par_iter()
        .map(|index| {
            let values = point_values(axes, index);
            let result = one(base, axes, &values, settings);
            progress();
            Point {
                index,
                values,
                result,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axes_parse_and_grid_is_cartesian() {
        let a = Axis::range("chamber.port_diameter_mm=2:4:3").unwrap();
        assert_eq!(a.values, ["2", "3", "4"]);
        let b = Axis::list("pellet.mass_g=0.5, 0.6").unwrap();
        let g = grid(&[a, b]);
        assert_eq!(g.len(), 6);
        assert_eq!(g[1], ["2", "0.6"]);
        assert!(Axis::range("x=1:2").is_err());
        assert!(Axis::range("x=1:2:1").is_err());
        assert!(Axis::list("x=1,,2").is_err());
    }

    #[test]
    fn point_values_index_the_grid_without_building_it() {
        let axes = [
            Axis::list("a=1,2").unwrap(),
            Axis::list("b=x,y,z").unwrap(),
            Axis::list("c=p,q").unwrap(),
        ];
        let g = grid(&axes);
        assert_eq!(g.len(), grid_size(&axes));
        assert_eq!(g.len(), 12);
        assert_eq!(g[0], ["1", "x", "p"]);
        assert_eq!(g[1], ["1", "x", "q"]);
        assert_eq!(g[2], ["1", "y", "p"]);
        assert_eq!(g[11], ["2", "z", "q"]);
        let mut unique = g.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), 12);
    }
}
