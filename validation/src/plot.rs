//! The figure of comparison 1, in the manner of the paper's Figure 9:
//! measured velocity (with error bars of two standard errors) and the
//! calibrated model against barrel length, one panel per pellet.

use crate::error::Result;
use crate::Validation;
use airgun_plot::{err, fit_figure, fonts, FitPoint};
use plotters::prelude::*;
use std::path::Path;

/// Write the figures into `dir` (created if missing).
pub fn write_figures(v: &Validation, dir: &Path) -> Result<()> {
    fonts();
    std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    let points: Vec<FitPoint> = v
        .joint
        .fit
        .rows
        .iter()
        .map(|r| FitPoint {
            model: r.model,
            measured: r.measured,
            se: r.se,
            cv_model: r.cv_model,
        })
        .collect();
    fit_figure(
        &dir.join("joint-fit.svg"),
        "Table 2, joint fit: measured against fitted",
        &points,
    )?;
    let path = dir.join("velocity-vs-barrel.svg");
    let root = SVGBackend::new(&path, (1000, 760)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&path, e))?;
    let panels = root.split_evenly((2, 2));
    let fits = &v.calibrations[0].fits;
    for ((panel, fit), (_, curve)) in panels.iter().zip(fits).zip(&v.curves) {
        let meas: Vec<_> = fit.predictions.iter().map(|p| p.measured).collect();
        let lo = meas
            .iter()
            .map(|m| m.velocity)
            .fold(f64::INFINITY, f64::min)
            .min(curve.iter().map(|c| c.1).fold(f64::INFINITY, f64::min));
        let hi = meas
            .iter()
            .map(|m| m.velocity)
            .fold(0.0, f64::max)
            .max(curve.iter().map(|c| c.1).fold(0.0, f64::max));
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "JSB {:.3} g, calibrated coefficient {:.4}",
                    fit.mass_g, fit.coefficient
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(0.08..0.40, (lo - 8.0)..(hi + 8.0))
            .map_err(|e| err(&path, e))?;
        chart
            .configure_mesh()
            .x_desc("barrel length (m)")
            .y_desc("muzzle velocity (m/s)")
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| err(&path, e))?;
        chart
            .draw_series(LineSeries::new(curve.iter().copied(), BLUE.stroke_width(2)))
            .map_err(|e| err(&path, e))?
            .label("model")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE.stroke_width(2)));
        chart
            .draw_series(meas.iter().map(|m| {
                ErrorBar::new_vertical(
                    m.barrel_length,
                    m.velocity - 2.0 * m.standard_error,
                    m.velocity,
                    m.velocity + 2.0 * m.standard_error,
                    BLACK.filled(),
                    8,
                )
            }))
            .map_err(|e| err(&path, e))?;
        chart
            .draw_series(
                meas.iter()
                    .map(|m| Circle::new((m.barrel_length, m.velocity), 4, RED.filled())),
            )
            .map_err(|e| err(&path, e))?
            .label("measured (Table 2, +/- 2 SE)")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, RED.filled()));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font(("sans-serif", 13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(|e| err(&path, e))?;
    }
    root.present().map_err(|e| err(&path, e))?;
    Ok(())
}
