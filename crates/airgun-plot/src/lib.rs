//! The figures the validation report, the paper reproduction and the CLI
//! share, drawn with plotters on SVG or PNG with a bundled font (no system
//! font library): line charts with event markers ([`line_chart`]), regime
//! maps ([`regime_map`]), scatter-and-line charts with logarithmic axes
//! ([`chart`]) and measured-against-fitted plots ([`fit_figure`]).

#![warn(missing_docs)]

mod chart;
mod fit_figure;

pub use chart::{chart, line_figure, Axis, Chart};
pub use fit_figure::{fit_figure, FitPoint};

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};
use std::path::Path;
use std::sync::Once;
use thiserror::Error;

/// A figure that could not be written.
#[derive(Debug, Error)]
#[error("cannot write {path}: {message}")]
pub struct PlotError {
    /// The file or directory.
    pub path: String,
    /// The cause.
    pub message: String,
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, PlotError>;

/// DejaVu Sans, shipped with its licence, so no system font library is needed.
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

/// Register the bundled font as `sans-serif` (once; every figure calls it).
pub fn fonts() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// The error of writing `path`.
pub fn err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// One curve of a [`line_chart`]: label, colour index, points.
pub type Series = (String, usize, Vec<(f64, f64)>);

const COLOURS: [RGBColor; 6] = [
    BLUE,
    RED,
    RGBColor(0, 140, 0),
    MAGENTA,
    RGBColor(230, 140, 0),
    BLACK,
];

/// A line chart as SVG with optional labelled vertical markers (events).
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    markers: &[(f64, String)],
) -> Result<()> {
    fonts();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    }
    let pts = series.iter().flat_map(|s| s.2.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
        x1 = x0 + 1.0;
    }
    let pad = 0.05 * (y1 - y0).max(1e-12);
    let root = SVGBackend::new(path, (900, 520)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    for (x, label) in markers {
        let c = RGBColor(120, 120, 120);
        chart
            .draw_series(LineSeries::new(
                vec![(*x, y0 - pad), (*x, y1 + pad)],
                c.stroke_width(1),
            ))
            .map_err(|e| err(path, e))?;
        chart
            .draw_series(std::iter::once(Text::new(
                label.clone(),
                (*x, y1),
                ("sans-serif", 12).into_font().color(&c),
            )))
            .map_err(|e| err(path, e))?;
    }
    for (name, colour, points) in series {
        let c = COLOURS[colour % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
            .map_err(|e| err(path, e))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(())
}

/// A map of categories over a grid of (x, y) cells with a number in each:
/// `(x, y, category index, category name, value)`.
pub fn regime_map(path: &Path, cells: &[(f64, f64, usize, &str, f64)]) -> Result<()> {
    fonts();
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    }
    let mut xs: Vec<f64> = cells.iter().map(|c| c.0).collect();
    let mut ys: Vec<f64> = cells.iter().map(|c| c.1).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    let step = |v: &[f64]| if v.len() > 1 { v[1] - v[0] } else { 1.0 };
    let (dx, dy) = (step(&xs), step(&ys));
    let root = SVGBackend::new(path, (900, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Piston regime; muzzle energy (J) in each cell and as contours",
            ("sans-serif", 20),
        )
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(
            (xs[0] - dx / 2.0)..(xs[xs.len() - 1] + dx / 2.0),
            (ys[0] - dy / 2.0)..(ys[ys.len() - 1] + dy / 2.0),
        )
        .map_err(|e| err(path, e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("spring precompression (mm)")
        .y_desc("pellet mass (g)")
        .label_style(("sans-serif", 14))
        .draw()
        .map_err(|e| err(path, e))?;
    let fill = [
        RGBColor(170, 200, 255),
        RGBColor(255, 200, 150),
        RGBColor(190, 240, 190),
        RGBColor(220, 220, 220),
    ];
    let mut seen = [false; 4];
    for &(x, y, k, name, v) in cells {
        let c = fill[k % 4];
        let r = Rectangle::new(
            [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
            c.filled(),
        );
        let s = chart
            .draw_series(std::iter::once(r))
            .map_err(|e| err(path, e))?;
        if !seen[k % 4] {
            seen[k % 4] = true;
            s.label(name.to_string()).legend(move |(lx, ly)| {
                Rectangle::new([(lx, ly - 5), (lx + 14, ly + 5)], c.filled())
            });
        }
        chart
            .draw_series(std::iter::once(Text::new(
                format!("{v:.1}"),
                (x - dx / 3.0, y),
                ("sans-serif", 11),
            )))
            .map_err(|e| err(path, e))?;
    }
    // Contours of the value by marching squares on the grid of cell centres.
    let at = |i: usize, j: usize| -> Option<f64> {
        cells
            .iter()
            .find(|c| c.0 == xs[i] && c.1 == ys[j])
            .map(|c| c.4)
    };
    let (lo, hi) = cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, c| {
            (a.0.min(c.4), a.1.max(c.4))
        });
    let levels: Vec<f64> = {
        let step = ((hi - lo) / 6.0).max(1e-9);
        let step = [0.5, 1.0, 2.0, 5.0, 10.0]
            .into_iter()
            .find(|s| *s >= step)
            .unwrap_or(step);
        let mut l = (lo / step).ceil() * step;
        let mut v = Vec::new();
        while l < hi {
            v.push(l);
            l += step;
        }
        v
    };
    for level in &levels {
        let mut segs: Vec<[(f64, f64); 2]> = Vec::new();
        for i in 0..xs.len().saturating_sub(1) {
            for j in 0..ys.len().saturating_sub(1) {
                let (Some(a), Some(b), Some(c), Some(d)) =
                    (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1))
                else {
                    continue;
                };
                // Corners counter-clockwise from (i, j); edges between consecutive corners.
                let corners = [
                    (xs[i], ys[j], a),
                    (xs[i + 1], ys[j], b),
                    (xs[i + 1], ys[j + 1], c),
                    (xs[i], ys[j + 1], d),
                ];
                let mut cross = Vec::new();
                for k in 0..4 {
                    let (p, q) = (corners[k], corners[(k + 1) % 4]);
                    if (p.2 - level) * (q.2 - level) < 0.0 {
                        let f = (level - p.2) / (q.2 - p.2);
                        cross.push((p.0 + f * (q.0 - p.0), p.1 + f * (q.1 - p.1)));
                    }
                }
                for pair in cross.chunks(2) {
                    if let [p, q] = pair {
                        segs.push([*p, *q]);
                    }
                }
            }
        }
        for seg in segs {
            chart
                .draw_series(LineSeries::new(seg.to_vec(), BLACK.stroke_width(1)))
                .map_err(|e| err(path, e))?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 13))
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(())
}
