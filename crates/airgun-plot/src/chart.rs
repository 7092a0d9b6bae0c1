//! Scatter-and-line charts with optional logarithmic axes, written as SVG and
//! PNG from the same drawing code (for the numerics study).

use crate::{err, fonts, Result, Series};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Colours of the series (index modulo 8); indices 8-15 repeat them with
/// thin lines and open markers.
const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 87, 196),
    RGBColor(214, 39, 40),
    RGBColor(0, 140, 0),
    RGBColor(190, 0, 190),
    RGBColor(230, 140, 0),
    RGBColor(0, 0, 0),
    RGBColor(0, 170, 190),
    RGBColor(140, 86, 75),
    RGBColor(128, 128, 0),
];

/// How an axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// Linear.
    Linear,
    /// Decimal logarithm (non-positive values are dropped).
    Log,
}

impl Axis {
    fn map(self, v: f64) -> Option<f64> {
        match self {
            Axis::Linear => v.is_finite().then_some(v),
            Axis::Log => (v > 0.0 && v.is_finite()).then(|| v.log10()),
        }
    }
    fn label(self, v: f64) -> String {
        match self {
            Axis::Linear => format!("{v}"),
            Axis::Log if (v - v.round()).abs() < 1e-9 => format!("1e{}", v.round()),
            Axis::Log => String::new(),
        }
    }
}

/// A chart: title, axis labels and kinds, series (drawn as lines with markers).
pub struct Chart<'a> {
    /// Title.
    pub title: &'a str,
    /// x-axis label, with unit.
    pub x_label: &'a str,
    /// y-axis label, with unit.
    pub y_label: &'a str,
    /// x-axis mapping.
    pub x_axis: Axis,
    /// y-axis mapping.
    pub y_axis: Axis,
    /// Curves.
    pub series: &'a [Series],
}

impl<'a> Chart<'a> {
    /// A firing-cycle chart: time in ms along a linear x axis, `y_label`
    /// on a linear y axis.
    pub fn over_time(title: &'a str, y_label: &'a str, series: &'a [Series]) -> Self {
        Self {
            title,
            x_label: "time (ms)",
            y_label,
            x_axis: Axis::Linear,
            y_axis: Axis::Linear,
            series,
        }
    }
}

/// Write `chart` to `<stem>.svg` and `<stem>.png` (directories created),
/// each point marked.
pub fn chart(stem: &Path, c: &Chart) -> Result<()> {
    write(stem, c, true)
}

/// Write `chart` to `<stem>.svg` and `<stem>.png` as lines only (for
/// densely sampled curves such as firing cycles).
pub fn line_figure(stem: &Path, c: &Chart) -> Result<()> {
    write(stem, c, false)
}

fn write(stem: &Path, c: &Chart, markers: bool) -> Result<()> {
    fonts();
    if let Some(dir) = stem.parent() {
        std::fs::create_dir_all(dir).map_err(|e| err(dir, e))?;
    }
    let svg = stem.with_extension("svg");
    draw(
        SVGBackend::new(&svg, (900, 560)).into_drawing_area(),
        c,
        &svg,
        markers,
    )?;
    let png = stem.with_extension("png");
    draw(
        BitMapBackend::new(&png, (900, 560)).into_drawing_area(),
        c,
        &png,
        markers,
    )?;
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    c: &Chart,
    path: &Path,
    markers: bool,
) -> Result<()> {
    let series: Vec<Series> = c
        .series
        .iter()
        .map(|(name, col, pts)| {
            let p = pts
                .iter()
                .filter_map(|&(x, y)| Some((c.x_axis.map(x)?, c.y_axis.map(y)?)))
                .collect();
            (name.clone(), *col, p)
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in series.iter().flat_map(|s| s.2.iter()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    let px = 0.04 * (x1 - x0).max(1e-9);
    let py = 0.06 * (y1 - y0).max(1e-9);
    root.fill(&WHITE).map_err(|e| err(path, e))?;
    let mut ch = ChartBuilder::on(&root)
        .caption(c.title, ("sans-serif", 19))
        .margin(14)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(|e| err(path, e))?;
    let (xa, ya) = (c.x_axis, c.y_axis);
    let xfmt = move |v: &f64| xa.label(*v);
    let yfmt = move |v: &f64| ya.label(*v);
    let mut mesh = ch.configure_mesh();
    mesh.x_desc(c.x_label)
        .y_desc(c.y_label)
        .label_style(("sans-serif", 14));
    if xa == Axis::Log {
        mesh.x_label_formatter(&xfmt)
            .x_labels(((x1 - x0) * 4.0) as usize + 2);
    }
    if ya == Axis::Log {
        mesh.y_label_formatter(&yfmt)
            .y_labels(((y1 - y0) * 4.0) as usize + 2);
    }
    mesh.draw().map_err(|e| err(path, e))?;
    for (name, colour, pts) in &series {
        let col = PALETTE[colour % PALETTE.len()];
        let dashed = (colour / PALETTE.len()) % 2 == 1;
        let style = col.stroke_width(if dashed { 1 } else { 2 });
        ch.draw_series(LineSeries::new(pts.iter().copied(), style))
            .map_err(|e| err(path, e))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        if !markers {
            continue;
        }
        let filled = !dashed;
        ch.draw_series(pts.iter().map(|&p| {
            if filled {
                Circle::new(p, 3, col.filled())
            } else {
                Circle::new(p, 3, col.stroke_width(1))
            }
        }))
        .map_err(|e| err(path, e))?;
    }
    ch.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 12))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(path, e))?;
    root.present().map_err(|e| err(path, e))?;
    Ok(())
}
