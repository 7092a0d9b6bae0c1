//! Unit conversions at the input/output edge. The only place in the
//! workspace where non-SI units appear.

/// One millimetre in metres.
pub const MM: f64 = 1e-3;
/// One inch in metres.
pub const INCH: f64 = 0.0254;
/// One gram in kilograms.
pub const GRAM: f64 = 1e-3;
/// One grain in kilograms.
pub const GRAIN: f64 = 64.798_91e-6;
/// One pound-force in newtons.
pub const LBF: f64 = 4.448_221_615_260_5;
/// One pound (avoirdupois) in kilograms.
pub const POUND: f64 = 0.453_592_37;
/// One pound-force per square inch in pascals.
pub const PSI: f64 = LBF / (INCH * INCH);
/// One kilogram-force in newtons.
pub const KGF: f64 = 9.806_65;
/// One gigapascal in pascals.
pub const GPA: f64 = 1e9;
/// One kilopascal in pascals.
pub const KPA: f64 = 1e3;
/// One foot per second in metres per second.
pub const FPS: f64 = 0.3048;
/// One foot-pound-force in joules.
pub const FT_LBF: f64 = 1.355_817_948_331_400_4;

/// Metres per second to feet per second.
pub fn to_fps(v: f64) -> f64 {
    v / FPS
}

/// Joules to foot-pounds-force.
pub fn to_ft_lbf(e: f64) -> f64 {
    e / FT_LBF
}

/// Pascals to pounds-force per square inch.
pub fn to_psi(p: f64) -> f64 {
    p / PSI
}

/// Kilograms to grains.
pub fn to_grains(m: f64) -> f64 {
    m / GRAIN
}

/// Metres to inches.
pub fn to_inches(x: f64) -> f64 {
    x / INCH
}
