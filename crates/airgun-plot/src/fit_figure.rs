//! Measured against fitted muzzle velocity with error bars (`airgun fit
//! --plot`, and the joint fit of the validation report).

use crate::{err, fonts, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One point: model velocity (m/s), measured velocity (m/s), its standard
/// error (m/s), and, where cross-validated, the velocity predicted by a fit
/// without the row (m/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitPoint {
    /// Model velocity at the fit, m/s.
    pub model: f64,
    /// Measured velocity, m/s.
    pub measured: f64,
    /// Standard error, m/s.
    pub se: f64,
    /// Cross-validated prediction, m/s.
    pub cv_model: Option<f64>,
}

/// Write the figure to `path`: PNG if its name ends in `.png`, else SVG.
pub fn fit_figure(path: &Path, title: &str, points: &[FitPoint]) -> Result<()> {
    fonts();
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    }
    if path.extension().is_some_and(|e| e == "png") {
        draw(
            BitMapBackend::new(path, (760, 700)).into_drawing_area(),
            path,
            title,
            points,
        )
    } else {
        draw(
            SVGBackend::new(path, (760, 700)).into_drawing_area(),
            path,
            title,
            points,
        )
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    path: &Path,
    title: &str,
    points: &[FitPoint],
) -> Result<()> {
    let values = points.iter().flat_map(|p| {
        [p.model, p.measured - 2.0 * p.se, p.measured + 2.0 * p.se]
            .into_iter()
            .chain(p.cv_model)
    });
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let (lo, hi) = if lo < hi {
        (lo, hi)
    } else {
        (lo - 1.0, lo + 1.0)
    };
    let pad = 0.05 * (hi - lo);
    let range = (lo - pad)..(hi + pad);
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d(range.clone(), range.clone())
        .map_err(|e| err(path, e))?;
    ch.configure_mesh()
        .x_desc("model muzzle velocity (m/s)")
        .y_desc("measured muzzle velocity (m/s)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    let grey = RGBColor(120, 120, 120);
    ch.draw_series(LineSeries::new(
        vec![(range.start, range.start), (range.end, range.end)],
        grey.stroke_width(1),
    ))
    .map_err(|e| err(path, e))?
    .label("measured = model")
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(1)));
    ch.draw_series(points.iter().map(|p| {
        ErrorBar::new_vertical(
            p.model,
            p.measured - 2.0 * p.se,
            p.measured,
            p.measured + 2.0 * p.se,
            BLACK.filled(),
            8,
        )
    }))
    .map_err(|e| err(path, e))?;
    ch.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p.model, p.measured), 4, RED.filled())),
    )
    .map_err(|e| err(path, e))?
    .label("fitted (measured +/- 2 SE)")
    .legend(|(x, y)| Circle::new((x + 10, y), 4, RED.filled()));
    if points.iter().any(|p| p.cv_model.is_some()) {
        ch.draw_series(points.iter().filter_map(|p| {
            p.cv_model
                .map(|v| Circle::new((v, p.measured), 4, BLUE.stroke_width(1)))
        }))
        .map_err(|e| err(path, e))?
        .label("predicted by a fit without the row")
        .legend(|(x, y)| Circle::new((x + 10, y), 4, BLUE.stroke_width(1)));
    }
    ch.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(())
}
