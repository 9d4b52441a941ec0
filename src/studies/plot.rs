//! Line and point plots as SVG (plotters, no font library needed): the few kinds
//! the reports use.

use plotters::prelude::*;
use std::path::Path;

/// One curve or set of points; `error` bars where given.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub error: Option<Vec<f64>>,
    /// Draw as a line (theory) rather than as markers (measurements).
    pub line: bool,
    pub color: RGBColor,
}

impl Series {
    /// A theory curve: a line through `points`, without error bars.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series { label: label.into(), points, error: None, line: true, color }
    }
}

/// Blue, red, green, black, orange, purple, brown.
pub const PALETTE: [RGBColor; 7] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(0, 0, 0),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Writes an SVG of the series to `path` (through a temporary file and a rename).
/// The title's first line is the caption; further lines (the model and reading a
/// figure shows) are printed below it in a smaller font.
pub fn plot(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<(), String> {
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| {
            s.points.iter().enumerate().flat_map(move |(k, &(x, y))| {
                let e = s.error.as_ref().map_or(0.0, |e| e[k]);
                [(x, y - e), (x, y + e)]
            })
        })
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for (x, y) in &all {
        x0 = x0.min(*x);
        x1 = x1.max(*x);
        y0 = y0.min(*y);
        y1 = y1.max(*y);
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a { 0.05 * (b - a) } else { 0.05 * a.abs().max(1e-12) };
        (a - d, b + d)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let tmp = path.with_extension("svg.tmp");
    {
        let root = SVGBackend::new(&tmp, (720, 480)).into_drawing_area();
        let e = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let mut area = root.clone();
        for (k, line) in title.lines().enumerate() {
            area = area.titled(line, ("sans-serif", if k == 0 { 18 } else { 13 })).map_err(|x| e(&x))?;
        }
        let mut chart = ChartBuilder::on(&area)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|x| e(&x))?;
        chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw().map_err(|x| e(&x))?;
        for s in series {
            let c = s.color;
            if s.line {
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                    .map_err(|x| e(&x))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
            } else {
                if let Some(err) = &s.error {
                    chart
                        .draw_series(s.points.iter().zip(err).map(|(&(x, y), &d)| ErrorBar::new_vertical(x, y - d, y, y + d, c, 6)))
                        .map_err(|x| e(&x))?;
                }
                chart
                    .draw_series(s.points.iter().map(|&(x, y)| Circle::new((x, y), 3, c.filled())))
                    .map_err(|x| e(&x))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| Circle::new((x + 10, y), 3, c.filled()));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.8)).border_style(BLACK).draw().map_err(|x| e(&x))?;
        root.present().map_err(|x| e(&x))?;
    }
    std::fs::rename(&tmp, path).map_err(|e| e.to_string())
}
