//! Free parameters: `--free KEY[=LO:HI]` (one value shared by every row) and
//! `--free-by COLUMN:KEY[=LO:HI]` (one value per distinct value of a column),
//! and the bound transformation the optimiser works in.

use crate::data::{MeasuredShot, GROUP_COLUMNS};
use crate::error::{FitError, Result};

/// A free parameter as the user wrote it.
#[derive(Clone, Debug, PartialEq)]
pub struct FreeSpec {
    /// Input key, in the unit its name states (`pellet.skirt_friction`).
    pub key: String,
    /// Grouping column, for one value per distinct value of it.
    pub by: Option<String>,
    /// Bounds (in the key's unit), inclusive.
    pub bounds: Option<(f64, f64)>,
}

impl FreeSpec {
    /// `KEY` or `KEY=LO:HI` (the argument of `--free`).
    pub fn shared(spec: &str) -> Result<Self> {
        let (key, bounds) = key_and_bounds(spec, spec)?;
        Ok(Self {
            key,
            by: None,
            bounds,
        })
    }

    /// `COLUMN:KEY` or `COLUMN:KEY=LO:HI` (the argument of `--free-by`).
    pub fn grouped(spec: &str) -> Result<Self> {
        let bad = |m: String| FitError::Spec {
            spec: format!("--free-by {spec}"),
            message: m,
        };
        let (column, rest) = spec.split_once(':').ok_or_else(|| {
            bad("expected COLUMN:KEY[=LO:HI], e.g. pellet:pellet.skirt_friction".into())
        })?;
        let column = column.trim();
        if !GROUP_COLUMNS.contains(&column) {
            return Err(bad(format!(
                "`{column}` is not a column to group by; use one of {}",
                GROUP_COLUMNS.join(", ")
            )));
        }
        let (key, bounds) = key_and_bounds(rest, &format!("--free-by {spec}"))?;
        Ok(Self {
            key,
            by: Some(column.into()),
            bounds,
        })
    }
}

fn key_and_bounds(spec: &str, origin: &str) -> Result<(String, Option<(f64, f64)>)> {
    let bad = |m: &str| FitError::Spec {
        spec: origin.into(),
        message: m.into(),
    };
    let (key, bounds) = match spec.split_once('=') {
        None => (spec.trim(), None),
        Some((k, b)) => {
            let (lo, hi) = b
                .split_once(':')
                .ok_or_else(|| bad("bounds are LO:HI, e.g. model.restitution=0:1"))?;
            let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            match (num(lo), num(hi)) {
                (Some(lo), Some(hi)) if lo < hi => (k.trim(), Some((lo, hi))),
                (Some(_), Some(_)) => return Err(bad("the lower bound must be below the upper")),
                _ => return Err(bad("bounds must be finite numbers")),
            }
        }
    };
    if key.is_empty() || key.contains(char::is_whitespace) {
        return Err(bad("expected an input key such as pellet.skirt_friction"));
    }
    Ok((key.to_string(), bounds))
}

/// One fitted number: a key, for the rows of its group.
#[derive(Clone, Debug, PartialEq)]
pub struct Parameter {
    /// Input key.
    pub key: String,
    /// `(column, value)` of its group, `None` for a value shared by all rows.
    pub group: Option<(String, String)>,
    /// Bounds, inclusive.
    pub bounds: Option<(f64, f64)>,
    /// Starting value (in the key's unit).
    pub start: f64,
}

impl Parameter {
    /// Whether the parameter applies to `row`.
    pub fn applies(&self, row: &MeasuredShot) -> bool {
        match &self.group {
            None => true,
            Some((c, v)) => row.group_value(c).as_deref() == Some(v.as_str()),
        }
    }

    /// `key` or `key[column=value]`.
    pub fn name(&self) -> String {
        match &self.group {
            None => self.key.clone(),
            Some((c, v)) => format!("{}[{c}={v}]", self.key),
        }
    }

    /// Typical magnitude, for difference steps and scaled sensitivities.
    pub fn scale(&self) -> f64 {
        let width = self.bounds.map_or(0.0, |(lo, hi)| 0.1 * (hi - lo));
        let s = self.start.abs().max(width);
        if s > 0.0 {
            s
        } else {
            1.0
        }
    }

    /// The value for the optimiser's internal coordinate `q`: `scale q`
    /// without bounds, `lo + (hi - lo)(1 + sin q)/2` with them (the transformation
    /// of MINUIT), so that every `q` is inside the bounds. (The internal
    /// coordinates are of order one, which the optimiser's first trust region
    /// is sized from.)
    pub fn value(&self, q: f64) -> f64 {
        match self.bounds {
            None => self.scale() * q,
            Some((lo, hi)) => lo + (hi - lo) * 0.5 * (1.0 + q.sin()),
        }
    }

    /// `d value / d q`.
    pub fn dvalue(&self, q: f64) -> f64 {
        match self.bounds {
            None => self.scale(),
            Some((lo, hi)) => (hi - lo) * 0.5 * q.cos(),
        }
    }

    /// The internal coordinate of `value` (clamped into the bounds).
    pub fn internal(&self, value: f64) -> f64 {
        match self.bounds {
            None => value / self.scale(),
            Some((lo, hi)) => (2.0 * (value.clamp(lo, hi) - lo) / (hi - lo) - 1.0).asin(),
        }
    }
}

/// The parameters `specs` make over `rows`: one per shared spec, one per
/// distinct value (in order of first appearance) of a grouped spec's column.
/// Starting values are the rows' own values of the key (`start_of(row
/// index, key)` for the first row of the
/// group; moved 1% of the bounds' width inside them if it is on or outside
/// one), else the middle of the bounds.
pub fn parameters(
    specs: &[FreeSpec],
    rows: &[MeasuredShot],
    start_of: impl Fn(usize, &str) -> Option<f64>,
) -> Result<Vec<Parameter>> {
    let mut out: Vec<Parameter> = Vec::new();
    for s in specs {
        let groups: Vec<Option<(String, String)>> = match &s.by {
            None => vec![None],
            Some(c) => {
                let mut vals: Vec<String> = Vec::new();
                for r in rows {
                    let v = r.group_value(c).ok_or_else(|| FitError::Spec {
                        spec: format!("--free-by {c}:{}", s.key),
                        message: format!("row at line {} has no `{c}`", r.line),
                    })?;
                    if !vals.contains(&v) {
                        vals.push(v);
                    }
                }
                vals.into_iter().map(|v| Some((c.clone(), v))).collect()
            }
        };
        for group in groups {
            let mut p = Parameter {
                key: s.key.clone(),
                group,
                bounds: s.bounds,
                start: f64::NAN,
            };
            let first = rows
                .iter()
                .position(|r| p.applies(r))
                .expect("a group has a row");
            p.start = match (start_of(first, &s.key), s.bounds) {
                // Not on a bound, where the bound transformation is flat.
                (Some(v), Some((lo, hi))) => v.clamp(lo + 0.01 * (hi - lo), hi - 0.01 * (hi - lo)),
                (Some(v), None) => v,
                (None, Some((lo, hi))) => 0.5 * (lo + hi),
                (None, None) => {
                    return Err(FitError::Spec {
                        spec: s.key.clone(),
                        message: format!(
                            "the gun and pellet of line {} do not give `{}`, so there is no \
                             value to start from: set it in the row's `set` column or give \
                             bounds as {}=LO:HI",
                            rows[first].line, s.key, s.key
                        ),
                    })
                }
            };
            if out.iter().any(|q| q.name() == p.name()) {
                return Err(FitError::Spec {
                    spec: p.name(),
                    message: "is freed twice".into(),
                });
            }
            out.push(p);
        }
    }
    if let Some(shared) = out.iter().find(|p| p.group.is_none()) {
        if let Some(g) = out
            .iter()
            .find(|p| p.group.is_some() && p.key == shared.key)
        {
            return Err(FitError::Spec {
                spec: g.name(),
                message: format!("`{}` is also freed as one shared value", shared.key),
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn specs_parse_and_refuse() {
        let s = FreeSpec::shared("model.restitution=0:1").unwrap();
        assert_eq!(s.bounds, Some((0.0, 1.0)));
        let g = FreeSpec::grouped("pellet:pellet.skirt_friction").unwrap();
        assert_eq!(g.by.as_deref(), Some("pellet"));
        assert!(FreeSpec::shared("a=1:0").is_err());
        assert!(FreeSpec::shared("a=x:1").is_err());
        assert!(FreeSpec::grouped("colour:pellet.mass_g").is_err());
        assert!(FreeSpec::grouped("pellet.mass_g").is_err());
    }

    #[test]
    fn the_bound_transformation_stays_inside_and_inverts() {
        let p = Parameter {
            key: "k".into(),
            group: None,
            bounds: Some((0.1, 0.9)),
            start: 0.3,
        };
        for v in [0.1, 0.3, 0.5, 0.899] {
            assert_relative_eq!(p.value(p.internal(v)), v, epsilon = 1e-12);
        }
        for q in [-10.0, -1.0, 0.0, 2.0, 50.0] {
            assert!((0.1..=0.9).contains(&p.value(q)));
            let h = 1e-6;
            let fd = (p.value(q + h) - p.value(q - h)) / (2.0 * h);
            assert_relative_eq!(p.dvalue(q), fd, epsilon = 1e-8);
        }
    }
}
