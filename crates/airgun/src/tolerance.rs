//! The tolerance the explicit Tsitouras 5(4) is run at on a gun
//! ([`tsit45_tolerance`]).

/// The tolerance above which [`tsit45_tolerance`] tightens the one asked
/// for: 1e-6.
pub const TSIT45_CEILING: f64 = 1e-6;

/// The tolerance plain Tsitouras 5(4) (`tsit45`) is run at, rtol and atol
/// alike, for a requested tolerance `tol`: `C (tol / C)^(1/4)` above `C` =
/// [`TSIT45_CEILING`] (1e-5 at 1e-2, 5.6e-6 at 1e-3, 1.8e-6 at 1e-5),
/// `tol` from there down. The native NDF that finishes a shot handed over
/// at the step limit runs at the same tolerance.
///
/// Why: on a stiff gun the explicit method's controller holds its step at
/// the edge of its stability region, where the stiff gas modes are not
/// damped but kept at an amplitude of the tolerance, and the port law
/// turns that oscillation into spurious flow, a bias that does not shrink
/// with the tolerance until the step is set by accuracy instead. Measured
/// with the tolerance passed unchanged, on the benchmark at 1e-3: port Mach
/// number peak 0.70 (0.35 in the reference), breech 1544 K (1475 K),
/// muzzle velocity 0.93% low; on campaign gun 0 at 400 elements
/// (`airgun campaign --show 0 --elements 400`) at 1e-5: port Mach 0.45
/// (0.17), error 1.6e-4. Median muzzle-velocity errors over the 10^3 guns
/// of `validation/campaign-slowest` at 1e-2 / 1e-3 / 1e-5: 2.6e-2 / 1.2e-2
/// / 1.6e-4 unmapped, 4.3e-3 / 2.5e-3 / 1.6e-4 with the ceiling at 1e-4,
/// and with this map 2.3e-4 / 6.2e-5 / 1.2e-5 (gun 0 at 400 elements:
/// 1.4e-4 / 1.3e-4 / 4.1e-5). The cost: the benchmark takes 51,156 /
/// 75,650 / 130,674 steps at 1e-2 / 1e-3 / 1e-5 (2265 / 6508 / 56,264
/// unmapped), since below the ceiling the explicit method's step is held
/// by stability for most of the shot anyway.
///
/// Left as it is: the bias is not a smooth function of the tolerance. Gun
/// 0 at 400 elements, error against the NDF at 1e-9 by requested tolerance
/// (given to Tsit45 in brackets where mapped): 1e-7: 4.5e-7; 2e-7: 2.2e-6;
/// 4e-7: 2.6e-6; 6e-7: 4.7e-5; 8e-7: 1.5e-5; 1e-6: 3.2e-5; 1.2e-6
/// (1.05e-6): 1.0e-7; 1.5e-6 (1.11e-6): 4.1e-5; 2e-6 (1.19e-6): 2.1e-5;
/// 3e-6 (1.32e-6): 3.1e-6; 1e-5 (1.78e-6): 4.1e-5. So from 2e-7 to 2e-6
/// that gun errs up to 78 times rtol (at 6e-7), and a lower ceiling would
/// move that band, not remove it. A stiff gun is `tsit45-ndf`'s.
pub fn tsit45_tolerance(tol: f64) -> f64 {
    if tol > TSIT45_CEILING {
        TSIT45_CEILING * (tol / TSIT45_CEILING).powf(0.25)
    } else {
        tol
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn tightened_by_the_power_one_quarter_above_the_ceiling_and_only_there() {
        // C (tol / C)^(1/4) with C = 1e-6: 10^(-6 + 4/4), 10^(-6 + 3/4), ...
        assert_relative_eq!(tsit45_tolerance(1e-2), 1e-5, max_relative = 1e-12);
        assert_relative_eq!(
            tsit45_tolerance(1e-3),
            10f64.powf(-5.25),
            max_relative = 1e-12
        );
        assert_relative_eq!(
            tsit45_tolerance(1e-5),
            10f64.powf(-5.75),
            max_relative = 1e-12
        );
        assert_eq!(tsit45_tolerance(TSIT45_CEILING), TSIT45_CEILING);
        for tol in [1e-7, 1e-9, 1e-12] {
            assert_eq!(tsit45_tolerance(tol), tol);
        }
        // Non-decreasing and never looser than asked, 1e-15 to 1e-1.
        let mut last = 0.0;
        for k in 0..=140 {
            let tol = 10f64.powf(-15.0 + 0.1 * k as f64);
            let l = tsit45_tolerance(tol);
            assert!(l >= last && l <= tol, "{tol:e} -> {l:e}");
            last = l;
        }
    }
}
