//! Finding where a root function crosses zero inside a step.

/// Whether any root goes from positive (`g_a`, at the step's start) to zero
/// or below (`g_b`, at its end): the event test of every method.
#[inline]
pub fn crossing(g_a: &[f64], g_b: &[f64]) -> bool {
    (0..g_a.len()).any(|i| g_a[i] > 0.0 && g_b[i] <= 0.0)
}

/// The bracket width at which a root search inside the step from `t` to
/// `t_new` on an interpolant stops: 4 ulps of the larger time.
#[inline]
pub fn interpolant_root_tol(t: f64, t_new: f64) -> f64 {
    4.0 * f64::EPSILON * t_new.abs().max(t.abs()).max(f64::MIN_POSITIVE)
}

/// The root that crosses first between `g_a` and `g_b` if each varied
/// linearly: the crossing (positive to zero or below) with the smallest
/// fraction `g_a / (g_a - g_b)` of the way (the first such root on a tie),
/// with that fraction. `None` without a crossing.
pub fn first_crossing(g_a: &[f64], g_b: &[f64]) -> Option<(usize, f64)> {
    let mut first: Option<(usize, f64)> = None;
    for (i, (&a, &b)) in g_a.iter().zip(g_b).enumerate() {
        if a > 0.0 && b <= 0.0 {
            let theta = a / (a - b);
            if first.is_none_or(|(_, th)| theta < th) {
                first = Some((i, theta));
            }
        }
    }
    first
}

/// The first root crossing from positive to non-positive on `(lo, hi]`, by
/// Illinois iteration (regula falsi with the stale end's value halved) on
/// the root functions `eval(s, g)` of the parameter `s` (a time or a step
/// fraction), until the bracket is at most `tol` wide or after
/// `max_iter` evaluations. `g_lo` and `g_hi` are the root functions at the
/// ends. If another root is found to cross first, the search follows it
/// (the bracket's left end is kept: every root was still positive there).
/// Returns the root and the parameter on its far side (where it is <= 0).
pub fn locate_root<E>(
    g_lo: &[f64],
    g_hi: &[f64],
    (lo, hi): (f64, f64),
    tol: f64,
    max_iter: usize,
    mut eval: impl FnMut(f64, &mut [f64]) -> Result<(), E>,
) -> Result<(usize, f64), E> {
    let nr = g_lo.len();
    let first = |ga: &[f64], gb: &[f64]| first_crossing(ga, gb).map(|c| c.0);
    let mut which = first(g_lo, g_hi).expect("a crossing exists");
    let (mut lo, mut hi) = (lo, hi);
    let mut ga = g_lo.to_vec();
    let (mut f_lo, mut f_hi) = (g_lo[which], g_hi[which]);
    let mut g = vec![0.0; nr];
    let mut side = 0i8;
    for _ in 0..max_iter {
        if hi - lo <= tol {
            break;
        }
        let mut s = hi - f_hi * (hi - lo) / (f_hi - f_lo);
        if !(s > lo && s < hi) {
            s = 0.5 * (lo + hi);
        }
        eval(s, &mut g)?;
        if let Some(j) = first(&ga, &g).filter(|&j| j != which) {
            // Another root crosses before this one: bracket it on [lo, s].
            which = j;
            (hi, f_hi, f_lo) = (s, g[j], ga[j]);
            side = 0;
            continue;
        }
        if g[which] <= 0.0 {
            (hi, f_hi) = (s, g[which]);
            if side == -1 {
                f_lo *= 0.5;
            }
            side = -1;
        } else {
            (lo, f_lo) = (s, g[which]);
            ga.copy_from_slice(&g);
            if side == 1 {
                f_hi *= 0.5;
            }
            side = 1;
        }
    }
    Ok((which, hi))
}

#[cfg(test)]
mod tests {
    use super::first_crossing;

    #[test]
    fn the_first_crossing_is_the_smallest_linear_fraction_first_on_ties() {
        // Fractions 1/2 (root 0), 2/3 (root 1), none (root 2, stays positive).
        assert_eq!(
            first_crossing(&[1.0, 2.0, 1.0], &[-1.0, -1.0, 0.5]),
            Some((0, 0.5))
        );
        // Equal fractions: the lower index.
        assert_eq!(first_crossing(&[1.0, 2.0], &[-1.0, -2.0]), Some((0, 0.5)));
        // From below or staying put is no crossing.
        assert_eq!(first_crossing(&[-1.0, 0.0], &[-2.0, -1.0]), None);
    }
}
