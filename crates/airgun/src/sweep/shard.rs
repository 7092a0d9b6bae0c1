//! Disjoint parts of a grid for job arrays and distributed engines, and the
//! merge that checks every point came back exactly once.

use super::csv::{records, INDEX_COLUMNS};
use crate::error::{Error, Result};

/// Part `k` of `n` (1-based, `1 <= k <= n`) of a grid: the contiguous block
/// of grid indices [`Shard::range`]; the `n` parts are disjoint and cover
/// the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// Which part, 1..=n.
    pub k: usize,
    /// How many parts.
    pub n: usize,
}

impl Shard {
    /// `K/N`, e.g. `3/8` (the `SLURM_ARRAY_TASK_ID` of an array `1-8`).
    pub fn parse(spec: &str) -> Result<Self> {
        let bad = |m: String| Error::Invalid {
            origin: format!("--shard {spec}"),
            message: m,
        };
        let (k, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("expected K/N, e.g. 3/8 (part 3 of 8)".into()))?;
        let int = |s: &str| s.trim().parse::<usize>().ok();
        match (int(k), int(n)) {
            (Some(k), Some(n)) if n >= 1 && (1..=n).contains(&k) => Ok(Self { k, n }),
            (Some(_), Some(_)) => Err(bad("K must be between 1 and N, N at least 1".into())),
            _ => Err(bad("K and N must be whole numbers".into())),
        }
    }

    /// The grid indices of this part of a grid of `total` points:
    /// `(k-1)*total/n .. k*total/n`.
    pub fn range(&self, total: usize) -> std::ops::Range<usize> {
        let at = |k: usize| ((k as u128 * total as u128) / self.n as u128) as usize;
        at(self.k - 1)..at(self.k)
    }
}

/// Merge shard tables (each `(origin, text)`, as `airgun sweep --shard`
/// writes them, in any order) into the table one unsharded run writes:
/// the same header in every part, one grid size, every grid index from 0 to
/// the size present exactly once; rows in grid order without the index
/// columns. Errors name the part and the point.
pub fn merge(parts: &[(String, String)]) -> Result<String> {
    let bad = |origin: &str, message: String| Error::Invalid {
        origin: origin.to_string(),
        message,
    };
    let prefix = INDEX_COLUMNS.join(",") + ",";
    let mut header: Option<String> = None;
    let mut total: Option<usize> = None;
    let mut rows: Vec<Option<String>> = Vec::new();
    if parts.is_empty() {
        return Err(bad("merge", "no shard files given".into()));
    }
    for (origin, text) in parts {
        let recs = records(text);
        let Some(head) = recs.first() else {
            return Err(bad(origin, "empty file".into()));
        };
        let Some(head) = head.strip_prefix(&prefix) else {
            return Err(bad(
                origin,
                "not a shard table (its header does not start with point,points)".into(),
            ));
        };
        match &header {
            None => header = Some(head.to_string()),
            Some(h) if h != head => {
                return Err(bad(
                    origin,
                    format!("its columns differ from the first part's: `{head}` against `{h}`"),
                ))
            }
            _ => {}
        }
        for (line, rec) in recs.iter().enumerate().skip(1) {
            let mut f = rec.splitn(3, ',');
            let (index, size, rest) = match (f.next(), f.next(), f.next()) {
                (Some(i), Some(n), Some(rest)) => (i.parse::<usize>(), n.parse::<usize>(), rest),
                _ => return Err(bad(origin, format!("row {}: too few columns", line + 1))),
            };
            let (Ok(index), Ok(size)) = (index, size) else {
                return Err(bad(
                    origin,
                    format!("row {}: point and points must be whole numbers", line + 1),
                ));
            };
            match total {
                None => {
                    total = Some(size);
                    rows = vec![None; size];
                }
                Some(t) if t != size => {
                    return Err(bad(
                        origin,
                        format!("row {}: a grid of {size} points, not {t}", line + 1),
                    ))
                }
                _ => {}
            }
            let slot = rows.get_mut(index).ok_or_else(|| {
                bad(
                    origin,
                    format!("row {}: point {index} outside the grid of {size}", line + 1),
                )
            })?;
            if slot.is_some() {
                return Err(bad(origin, format!("point {index} is present twice")));
            }
            *slot = Some(rest.to_string());
        }
    }
    let missing: Vec<usize> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_none())
        .map(|(i, _)| i)
        .collect();
    if !missing.is_empty() || total.is_none() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(bad(
            "merge",
            format!(
                "{} of {} points missing (the first: {}); is a part absent?",
                missing.len(),
                total.unwrap_or(0),
                if shown.is_empty() {
                    "all".into()
                } else {
                    shown.join(", ")
                }
            ),
        ));
    }
    let mut out = header.expect("at least one part") + "\n";
    for r in rows.into_iter().flatten() {
        out += &r;
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_are_disjoint_and_cover_the_grid() {
        for total in [0, 1, 7, 100, 101] {
            for n in 1..=9 {
                let mut next = 0;
                for k in 1..=n {
                    let r = Shard { k, n }.range(total);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert_eq!(Shard::parse("3/8").unwrap(), Shard { k: 3, n: 8 });
        for bad in ["0/8", "9/8", "3", "a/b", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn merge_checks_each_point_once() {
        let a = "point,points,x,ok\n2,3,c,true\n0,3,a,true\n".to_string();
        let b = "point,points,x,ok\n1,3,\"b,1\",true\n".to_string();
        let merged = merge(&[("a".into(), a.clone()), ("b".into(), b.clone())]).unwrap();
        assert_eq!(merged, "x,ok\na,true\n\"b,1\",true\nc,true\n");
        let missing = merge(&[("a".into(), a.clone())]).unwrap_err().to_string();
        assert!(
            missing.contains("1 of 3 points missing (the first: 1)"),
            "{missing}"
        );
        let twice = merge(&[("a".into(), a.clone()), ("a2".into(), a)])
            .unwrap_err()
            .to_string();
        assert!(twice.contains("point 2 is present twice"), "{twice}");
        let other = "point,points,y,ok\n1,3,b,true\n".to_string();
        let e = merge(&[("b".into(), b), ("o".into(), other)]).unwrap_err();
        assert!(e.to_string().contains("columns differ"), "{e}");
    }
}
