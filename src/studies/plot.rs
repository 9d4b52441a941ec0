//! Line and point plots as SVG, written directly: the one place for the rules every
//! figure of the reports and the audit follows (CONTRIBUTING.md, "Figures").
//!
//! - Axis ranges come from the data (measured points with their error bars, and
//!   x-bands), never from theory: theory curves are clipped to the data's range, so
//!   a formula that diverges somewhere cannot squash the data into a line.
//! - Series differ by marker shape and dash as well as by colour, from the
//!   colour-blind-safe Okabe–Ito palette.
//! - Error bars (±1 standard error) are drawn; the caption says where they are
//!   smaller than the markers, and names any series drawn without them and why.
//! - Quantities spanning decades go on log axes ([`Axis::log`]; [`Axis::for_values`]
//!   decides for data not known in advance), labelled 10^k.
//! - The legend sits in a corner of the plot area that covers nothing drawn, or
//!   outside it, to the right, when no corner is free.
//!
//! The SVG names its parts so that tests/figures.rs can check them: the plot area is
//! `<rect id="plot-area">`, each measured series `<g id="markers-K">` (and
//! `<g id="error-bars-K">`), each line `<g id="curve-K">`, each band
//! `<g id="band-K">`, and the legend `<g id="legend">` with `<rect id="legend-box">`.

use std::fmt::Write as _;
use std::path::Path;

/// How an axis maps values.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// log10, ticks at decades: for quantities that span decades.
    Log,
}

/// An axis: its label and scale.
#[derive(Clone, Debug)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
}

impl Axis {
    pub fn linear(label: impl Into<String>) -> Self {
        Axis { label: label.into(), scale: Scale::Linear }
    }

    pub fn log(label: impl Into<String>) -> Self {
        Axis { label: label.into(), scale: Scale::Log }
    }

    /// Log where `values` are all positive and span two decades or more, else
    /// linear: for axes whose data are not known in advance (a swept key).
    pub fn for_values(label: impl Into<String>, values: &[f64]) -> Self {
        let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        if lo > 0.0 && hi.is_finite() && hi >= 100.0 * lo {
            Axis::log(label)
        } else {
            Axis::linear(label)
        }
    }

    /// `n + 1` points from `lo` to `hi`, evenly spaced along this axis (where a
    /// curve is evaluated).
    pub fn grid(&self, lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..=n)
            .map(|k| {
                let t = k as f64 / n as f64;
                match self.scale {
                    Scale::Linear => lo + (hi - lo) * t,
                    Scale::Log => lo * libm::pow(hi / lo, t),
                }
            })
            .collect()
    }
}

/// Line patterns of curves (distinguishable without colour).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
    DashDot,
}

/// What a series is.
#[derive(Clone, Debug)]
pub enum Kind {
    /// Measured points with ±1 standard error each.
    Measured(Vec<f64>),
    /// Measured points without error bars, and why there are none (the caption
    /// says so).
    Unbarred(String),
    /// A line (theory, a fit), clipped to the data's range.
    Curve(Dash),
    /// A vertical band lo ≤ x ≤ hi with a line at `centre` (an estimate and its
    /// interval); part of the data's range.
    XBand { centre: f64, lo: f64, hi: f64 },
}

/// One set of points, curve or band. `style` picks colour and marker: give a
/// measurement and the theory drawn for it the same style.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub kind: Kind,
    pub style: usize,
}

impl Series {
    /// Measured points with their standard errors.
    pub fn measured(label: impl Into<String>, points: Vec<(f64, f64)>, stderr: Vec<f64>, style: usize) -> Self {
        assert_eq!(points.len(), stderr.len(), "one error per point");
        Series { label: label.into(), points, kind: Kind::Measured(stderr), style }
    }

    /// Measured points that have no error bar, with the reason the caption gives.
    pub fn unbarred(label: impl Into<String>, points: Vec<(f64, f64)>, why: impl Into<String>, style: usize) -> Self {
        Series { label: label.into(), points, kind: Kind::Unbarred(why.into()), style }
    }

    /// A theory curve or fit: a line through `points`.
    pub fn curve(label: impl Into<String>, points: Vec<(f64, f64)>, style: usize, dash: Dash) -> Self {
        Series { label: label.into(), points, kind: Kind::Curve(dash), style }
    }

    /// A vertical band (an estimate `centre` and its interval [lo, hi]).
    pub fn x_band(label: impl Into<String>, centre: f64, lo: f64, hi: f64, style: usize) -> Self {
        Series { label: label.into(), points: Vec::new(), kind: Kind::XBand { centre, lo, hi }, style }
    }
}

/// The Okabe–Ito palette (Okabe & Ito 2008), yellow left out (too pale on white):
/// blue, vermillion, bluish green, reddish purple, orange, sky blue, black.
pub const PALETTE: [&str; 7] = ["#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000"];

/// The style index of black (references such as the Gaussian).
pub const BLACK: usize = 6;

/// Marker shapes, in the order styles take them (then again, open).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Shape {
    Circle,
    Square,
    TriangleUp,
    Diamond,
    TriangleDown,
    Plus,
    Cross,
}

/// One shape per colour of [`PALETTE`].
const SHAPES: [Shape; 7] = [Shape::Circle, Shape::Square, Shape::TriangleUp, Shape::Diamond, Shape::TriangleDown, Shape::Plus, Shape::Cross];

/// Marker half-size in pixels.
const MARKER: f64 = 4.0;
/// The plot area in pixels.
const PLOT_W: f64 = 600.0;
const PLOT_H: f64 = 340.0;
const LEFT: f64 = 84.0;
const RIGHT_MARGIN: f64 = 24.0;
/// Rough advance of a character of the sans-serif fonts at size 1 (for the
/// legend's width and the title's wrapping; generous, so that text fits).
const CHAR_WIDTH: f64 = 0.6;
const LEGEND_FONT: f64 = 12.0;
const LEGEND_ROW: f64 = 17.0;
const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

fn colour(style: usize) -> &'static str {
    PALETTE[style % PALETTE.len()]
}

/// Maps data to pixels along one axis.
#[derive(Clone, Copy, Debug)]
struct Map {
    scale: Scale,
    /// The range in axis units (log10 for a log axis).
    lo: f64,
    hi: f64,
    /// Pixel positions of lo and hi.
    p_lo: f64,
    p_hi: f64,
}

impl Map {
    fn axis_value(&self, v: f64) -> Option<f64> {
        let u = match self.scale {
            Scale::Linear => v,
            Scale::Log if v > 0.0 => libm::log10(v),
            Scale::Log => return None,
        };
        u.is_finite().then_some(u)
    }

    /// The pixel of `v` (unclipped), or None where it has none (non-finite, ≤ 0 on a log axis).
    fn pixel(&self, v: f64) -> Option<f64> {
        self.axis_value(v).map(|u| self.p_lo + (u - self.lo) / (self.hi - self.lo) * (self.p_hi - self.p_lo))
    }
}

/// The data range of one axis (in axis units), padded; ranges of zero width are widened.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.05 * lo.abs().max(1e-12) };
    (lo - pad, hi + pad)
}

/// The fewest decimals that write `step` exactly (to rounding), at most 10.
fn decimals(step: f64) -> usize {
    (0..10).find(|&d| {
        let scaled = step * libm::pow(10.0, d as f64);
        (scaled - libm::round(scaled)).abs() < 1e-6 * scaled.max(1.0)
    })
    .unwrap_or(10)
}

/// Tick labels for `values`: all plain where every one is of moderate size (with
/// the decimals of its tick step), else all as m·10^k.
fn labels(values: &[f64], step: impl Fn(f64) -> f64) -> Vec<String> {
    let plain = values.iter().all(|&v| v == 0.0 || ((1e-3..1e5).contains(&v.abs()) && step(v) >= 1e-4));
    values
        .iter()
        .map(|&v| {
            if v == 0.0 {
                "0".into()
            } else if plain {
                let d = decimals(step(v));
                format!("{v:.d$}").replace('-', "−")
            } else {
                let k = libm::floor(libm::log10(v.abs()) + 1e-9) as i32;
                let m = format!("{:.2}", v / libm::pow(10.0, k as f64));
                match m.trim_end_matches('0').trim_end_matches('.') {
                    "1" => decade(k),
                    "-1" => format!("−{}", decade(k)),
                    m => format!("{}·10{}", m.replace('-', "−"), superscript(k)),
                }
            }
        })
        .collect()
}

/// 10^k as a label: 1, 10, else 10 with a superscript exponent.
fn decade(k: i32) -> String {
    match k {
        0 => "1".into(),
        1 => "10".into(),
        _ => format!("10{}", superscript(k)),
    }
}

fn superscript(k: i32) -> String {
    k.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// Ticks of an axis: (axis-unit position, label or "" for a minor tick).
fn ticks(map: &Map) -> Vec<(f64, String)> {
    let (lo, hi) = (map.lo, map.hi);
    match map.scale {
        Scale::Linear => {
            let raw = (hi - lo) / 6.0;
            let mag = libm::pow(10.0, libm::floor(libm::log10(raw)));
            let step = [1.0, 2.0, 2.5, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
            let first = libm::ceil(lo / step - 1e-9) as i64;
            let last = libm::floor(hi / step + 1e-9) as i64;
            let values: Vec<f64> = (first..=last).map(|k| k as f64 * step).map(|v| if v.abs() < 1e-9 * step { 0.0 } else { v }).collect();
            let text = labels(&values, |_| step);
            values.into_iter().zip(text).collect()
        }
        Scale::Log => {
            let (first, last) = (libm::ceil(lo - 1e-9) as i64, libm::floor(hi + 1e-9) as i64);
            let decades = last - first + 1;
            if decades >= 2 {
                let every = ((decades + 7) / 8).max(1);
                let mut out: Vec<(f64, String)> =
                    (first..=last).map(|k| (k as f64, if (k - first) % every == 0 { decade(k as i32) } else { String::new() })).collect();
                if decades <= 6 {
                    for k in first - 1..=last {
                        for m in 2..=9 {
                            let u = k as f64 + libm::log10(m as f64);
                            if u > lo && u < hi {
                                out.push((u, String::new()));
                            }
                        }
                    }
                }
                out
            } else {
                // Less than two decades: 1-2-5 (or every digit) times the decades.
                for mantissas in [&[1.0, 2.0, 5.0][..], &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0][..]] {
                    let values: Vec<f64> =
                        (first - 1..=last).flat_map(|k| mantissas.iter().map(move |m| m * libm::pow(10.0, k as f64))).filter(|v| (lo..=hi).contains(&libm::log10(*v))).collect();
                    if values.len() >= 3 || mantissas.len() == 9 {
                        let text = labels(&values, |v| v);
                        return values.iter().map(|v| libm::log10(*v)).zip(text).collect();
                    }
                }
                unreachable!("the last mantissas return")
            }
        }
    }
}

/// XML text escaping.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Splits `text` into lines of at most `width` characters at spaces.
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    for paragraph in text.lines() {
        let mut line = String::new();
        for word in paragraph.split(' ') {
            if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
                lines.push(std::mem::take(&mut line));
            }
            if !line.is_empty() {
                line.push(' ');
            }
            line.push_str(word);
        }
        lines.push(line);
    }
    lines
}

/// Segment p–q clipped to the rectangle (Liang–Barsky), or None if outside.
fn clip(p: (f64, f64), q: (f64, f64), r: (f64, f64, f64, f64)) -> Option<((f64, f64), (f64, f64))> {
    let (x0, y0, x1, y1) = r;
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-dx, p.0 - x0), (dx, x1 - p.0), (-dy, p.1 - y0), (dy, y1 - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let t = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 <= t1).then_some(((p.0 + t0 * dx, p.1 + t0 * dy), (p.0 + t1 * dx, p.1 + t1 * dy)))
}

/// The pieces of a curve inside the rectangle, in pixels (split where it leaves,
/// or where a point has no pixel).
fn clipped_polylines(points: &[(Option<f64>, Option<f64>)], r: (f64, f64, f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        let (Some(ax), Some(ay), Some(bx), Some(by)) = (w[0].0, w[0].1, w[1].0, w[1].1) else {
            if current.len() >= 2 {
                out.push(std::mem::take(&mut current));
            }
            current.clear();
            continue;
        };
        match clip((ax, ay), (bx, by), r) {
            Some((p, q)) => {
                if current.last().is_none_or(|l| (l.0 - p.0).abs() > 1e-9 || (l.1 - p.1).abs() > 1e-9) {
                    if current.len() >= 2 {
                        out.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(p);
                }
                current.push(q);
            }
            None => {
                if current.len() >= 2 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out
}

/// The SVG of a marker of `style` centred on (x, y); `open` draws it unfilled
/// (styles past the shapes are open anyway).
fn marker(style: usize, x: f64, y: f64, open: bool) -> String {
    let c = colour(style);
    let open = open || (style / SHAPES.len()) % 2 == 1;
    let paint = if open { format!("fill=\"white\" stroke=\"{c}\" stroke-width=\"1.5\"") } else { format!("fill=\"{c}\" stroke=\"{c}\" stroke-width=\"0.5\"") };
    let s = MARKER;
    match SHAPES[style % SHAPES.len()] {
        Shape::Circle => format!("<circle cx=\"{x:.2}\" cy=\"{y:.2}\" r=\"{s:.2}\" {paint}/>"),
        Shape::Square => format!("<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" {paint}/>", x - 0.85 * s, y - 0.85 * s, 1.7 * s, 1.7 * s),
        Shape::TriangleUp => format!("<polygon points=\"{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" {paint}/>", x, y - 1.15 * s, x + s, y + 0.75 * s, x - s, y + 0.75 * s),
        Shape::TriangleDown => format!("<polygon points=\"{:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" {paint}/>", x, y + 1.15 * s, x + s, y - 0.75 * s, x - s, y - 0.75 * s),
        Shape::Plus => format!("<path d=\"M{:.2},{y:.2}H{:.2}M{x:.2},{:.2}V{:.2}\" stroke=\"{c}\" stroke-width=\"2\" fill=\"none\"/>", x - 1.2 * s, x + 1.2 * s, y - 1.2 * s, y + 1.2 * s),
        Shape::Cross => format!("<path d=\"M{:.2},{:.2}L{:.2},{:.2}M{:.2},{:.2}L{:.2},{:.2}\" stroke=\"{c}\" stroke-width=\"2\" fill=\"none\"/>", x - s, y - s, x + s, y + s, x - s, y + s, x + s, y - s),
        Shape::Diamond => format!("<polygon points=\"{:.2},{:.2} {:.2},{:.2} {:.2},{:.2} {:.2},{:.2}\" {paint}/>", x, y - 1.2 * s, x + s, y, x, y + 1.2 * s, x - s, y),
    }
}

fn dash_array(d: Dash) -> &'static str {
    match d {
        Dash::Solid => "",
        Dash::Dashed => " stroke-dasharray=\"8 4\"",
        Dash::Dotted => " stroke-dasharray=\"2 3\"",
        Dash::DashDot => " stroke-dasharray=\"8 3 2 3\"",
    }
}

/// A rectangle (x0, y0, x1, y1) in pixels.
type Rect = (f64, f64, f64, f64);

fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Writes an SVG of the series to `path` (through a temporary file and a rename).
/// The title's first line is the caption; further lines (the model and reading a
/// figure shows) are printed below it in a smaller font.
pub fn plot(path: &Path, title: &str, x: Axis, y: Axis, series: &[Series]) -> Result<(), String> {
    let svg = render(title, &x, &y, series);
    crate::output::write_atomic(path, svg.as_bytes()).map_err(|e| format!("{}: {e}", path.display()))
}

/// The SVG text of a figure (see [`plot`]).
pub fn render(title: &str, x_axis: &Axis, y_axis: &Axis, series: &[Series]) -> String {
    // Ranges from the data: measured points with their bars, and bands.
    let unit = |a: &Axis, v: f64| match a.scale {
        Scale::Linear => Some(v),
        Scale::Log => (v > 0.0).then(|| libm::log10(v)),
    };
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let has_data = series.iter().any(|s| !matches!(s.kind, Kind::Curve(_)));
    for s in series {
        match &s.kind {
            Kind::Measured(err) => {
                for (&(px, py), e) in s.points.iter().zip(err) {
                    if let (Some(u), Some(v)) = (unit(x_axis, px), unit(y_axis, py)) {
                        xs.push(u);
                        ys.push(v);
                        ys.extend(unit(y_axis, py - e));
                        ys.extend(unit(y_axis, py + e));
                    }
                }
            }
            Kind::Unbarred(_) => {
                for &(px, py) in &s.points {
                    if let (Some(u), Some(v)) = (unit(x_axis, px), unit(y_axis, py)) {
                        xs.push(u);
                        ys.push(v);
                    }
                }
            }
            Kind::XBand { lo, hi, .. } => {
                xs.extend(unit(x_axis, *lo));
                xs.extend(unit(x_axis, *hi));
            }
            Kind::Curve(_) if !has_data => {
                for &(px, py) in &s.points {
                    if let (Some(u), Some(v)) = (unit(x_axis, px), unit(y_axis, py)) {
                        xs.push(u);
                        ys.push(v);
                    }
                }
            }
            Kind::Curve(_) => {}
        }
    }
    let (x_lo, x_hi) = range(xs.into_iter());
    let (y_lo, y_hi) = range(ys.into_iter());

    // Layout: title on top, the plot area, tick labels and axis labels, caption.
    let title_lines: Vec<(String, f64)> = title
        .lines()
        .enumerate()
        .flat_map(|(k, line)| {
            let size = if k == 0 { 16.0 } else { 12.0 };
            wrap(line, ((LEFT + PLOT_W) / (CHAR_WIDTH * size)) as usize).into_iter().map(move |l| (l, size))
        })
        .collect();
    let top = 14.0 + title_lines.iter().map(|(_, s)| s * 1.3).sum::<f64>();
    let (px0, py0) = (LEFT, top);
    let (px1, py1) = (LEFT + PLOT_W, top + PLOT_H);
    let xm = Map { scale: x_axis.scale, lo: x_lo, hi: x_hi, p_lo: px0, p_hi: px1 };
    let ym = Map { scale: y_axis.scale, lo: y_lo, hi: y_hi, p_lo: py1, p_hi: py0 };
    let area: Rect = (px0, py0, px1, py1);

    // Everything drawn inside, in pixels: for the legend's placement.
    let mut occupied: Vec<Rect> = Vec::new();
    let mut captions: Vec<String> = Vec::new();
    let mut bars_total = 0usize;
    let mut bars_hidden = 0usize;
    let mut not_shown = 0usize;

    // Bands.
    let mut bands = String::new();
    for (k, s) in series.iter().enumerate() {
        if let Kind::XBand { centre, lo, hi } = s.kind {
            let (Some(a), Some(b)) = (xm.pixel(lo), xm.pixel(hi)) else { continue };
            let (a, b) = (a.clamp(px0, px1), b.clamp(px0, px1));
            let c = colour(s.style);
            let _ = write!(bands, "<g id=\"band-{k}\"><rect x=\"{:.2}\" y=\"{py0:.2}\" width=\"{:.2}\" height=\"{PLOT_H:.2}\" fill=\"{c}\" fill-opacity=\"0.2\"/>", a.min(b), (b - a).abs().max(1.0));
            if let Some(m) = xm.pixel(centre).filter(|m| (px0..=px1).contains(m)) {
                let _ = write!(bands, "<line x1=\"{m:.2}\" y1=\"{py0:.2}\" x2=\"{m:.2}\" y2=\"{py1:.2}\" stroke=\"{c}\" stroke-width=\"1.5\"/>");
            }
            bands.push_str("</g>\n");
            occupied.push((a.min(b) - 1.0, py0, a.max(b) + 1.0, py1));
        }
    }

    // Curves, clipped to the plot area (those wholly outside left out of the legend).
    let mut curves = String::new();
    let mut hidden = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let Kind::Curve(dash) = s.kind else { continue };
        let pts: Vec<(Option<f64>, Option<f64>)> = s.points.iter().map(|&(a, b)| (xm.pixel(a), ym.pixel(b))).collect();
        let pieces = clipped_polylines(&pts, area);
        if pieces.is_empty() {
            captions.push(format!("{}: outside the data's range (not drawn).", s.label));
            hidden.push(k);
            continue;
        }
        let _ = write!(curves, "<g id=\"curve-{k}\">");
        for piece in pieces {
            let coords: Vec<String> = piece.iter().map(|(a, b)| format!("{a:.2},{b:.2}")).collect();
            let _ = write!(curves, "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{}/>", coords.join(" "), colour(s.style), dash_array(dash));
            for w in piece.windows(2) {
                occupied.push((w[0].0.min(w[1].0) - 1.0, w[0].1.min(w[1].1) - 1.0, w[0].0.max(w[1].0) + 1.0, w[0].1.max(w[1].1) + 1.0));
            }
        }
        curves.push_str("</g>\n");
    }

    // Measured points and their error bars; where points of different series fall
    // on each other, every marker is drawn open, so that each series stays visible.
    let pixels: Vec<(usize, f64, f64)> = series
        .iter()
        .enumerate()
        .filter(|(_, s)| matches!(s.kind, Kind::Measured(_) | Kind::Unbarred(_)))
        .flat_map(|(k, s)| s.points.iter().filter_map(move |&(a, b)| Some((k, xm.pixel(a)?, ym.pixel(b)?))))
        .collect();
    let open = pixels.iter().enumerate().any(|(i, a)| pixels[i + 1..].iter().any(|b| b.0 != a.0 && (a.1 - b.1).hypot(a.2 - b.2) < 2.0 * MARKER));
    let mut data = String::new();
    for (k, s) in series.iter().enumerate() {
        let errors = match &s.kind {
            Kind::Measured(e) => Some(e),
            Kind::Unbarred(why) => {
                captions.push(format!("{}: no error bars ({why}).", s.label));
                None
            }
            _ => continue,
        };
        let mut bars = String::new();
        let mut marks = String::new();
        for (j, &(vx, vy)) in s.points.iter().enumerate() {
            let (Some(cx), Some(cy)) = (xm.pixel(vx), ym.pixel(vy)) else {
                not_shown += 1;
                continue;
            };
            if let Some(e) = errors.map(|e| e[j]).filter(|e| e.is_finite() && *e > 0.0) {
                bars_total += 1;
                let top = ym.pixel(vy + e).unwrap_or(py0).clamp(py0, py1);
                let bottom = ym.pixel(vy - e).unwrap_or(py1).clamp(py0, py1);
                if (bottom - top) / 2.0 <= MARKER {
                    bars_hidden += 1;
                } else {
                    let _ = write!(bars, "<path d=\"M{cx:.2},{top:.2}V{bottom:.2}M{:.2},{top:.2}H{:.2}M{:.2},{bottom:.2}H{:.2}\" stroke=\"{}\" stroke-width=\"1.2\" fill=\"none\"/>", cx - 3.0, cx + 3.0, cx - 3.0, cx + 3.0, colour(s.style));
                    occupied.push((cx - 3.5, top - 1.0, cx + 3.5, bottom + 1.0));
                }
            } else if errors.is_some() {
                bars_total += 1;
                bars_hidden += 1;
            }
            marks.push_str(&marker(s.style, cx, cy, open));
            occupied.push((cx - MARKER - 2.0, cy - MARKER - 2.0, cx + MARKER + 2.0, cy + MARKER + 2.0));
        }
        if !bars.is_empty() {
            let _ = writeln!(data, "<g id=\"error-bars-{k}\">{bars}</g>");
        }
        let _ = writeln!(data, "<g id=\"markers-{k}\">{marks}</g>");
    }
    if bars_total > 0 {
        captions.insert(
            0,
            if bars_hidden == bars_total {
                "Error bars (±1 standard error) are smaller than the markers.".to_string()
            } else if bars_hidden > 0 {
                format!("Error bars: ±1 standard error; {bars_hidden} of {bars_total} are smaller than the markers.")
            } else {
                "Error bars: ±1 standard error.".to_string()
            },
        );
    }
    if not_shown > 0 {
        captions.push(format!("{not_shown} point(s) without a place on the {} axis (≤ 0 or not finite) are not drawn.", if x_axis.scale == Scale::Log || y_axis.scale == Scale::Log { "log" } else { "" }));
    }

    // Legend: a free corner of the plot area, else outside to the right.
    let entries: Vec<&Series> = series.iter().enumerate().filter(|(k, s)| !s.label.is_empty() && !hidden.contains(k)).map(|(_, s)| s).collect();
    let longest = entries.iter().map(|s| s.label.chars().count()).max().unwrap_or(0) as f64;
    let (lw, lh) = (38.0 + longest * CHAR_WIDTH * LEGEND_FONT + 10.0, 8.0 + LEGEND_ROW * entries.len() as f64);
    let inset = 8.0;
    let corners = [(px1 - inset - lw, py0 + inset), (px0 + inset, py0 + inset), (px1 - inset - lw, py1 - inset - lh), (px0 + inset, py1 - inset - lh)];
    let inside = corners.iter().copied().find(|&(lx, ly)| lx >= px0 && ly >= py0 && !occupied.iter().any(|o| overlaps(*o, (lx, ly, lx + lw, ly + lh))));
    let (legend_x, legend_y, width) = match inside {
        Some((lx, ly)) => (lx, ly, px1 + RIGHT_MARGIN),
        None => (px1 + 14.0, py0, px1 + 14.0 + lw + RIGHT_MARGIN),
    };
    let mut legend = String::new();
    if !entries.is_empty() {
        let _ = write!(legend, "<g id=\"legend\" transform=\"translate({legend_x:.2},{legend_y:.2})\"><rect id=\"legend-box\" x=\"0\" y=\"0\" width=\"{lw:.2}\" height=\"{lh:.2}\" fill=\"white\" fill-opacity=\"0.9\" stroke=\"#444\" stroke-width=\"0.8\"/>");
        for (j, s) in entries.iter().enumerate() {
            let cy = 4.0 + LEGEND_ROW * (j as f64 + 0.5);
            let c = colour(s.style);
            match s.kind {
                Kind::Curve(dash) => {
                    let _ = write!(legend, "<line x1=\"6\" y1=\"{cy:.2}\" x2=\"32\" y2=\"{cy:.2}\" stroke=\"{c}\" stroke-width=\"2\"{}/>", dash_array(dash));
                }
                Kind::XBand { .. } => {
                    let _ = write!(legend, "<rect x=\"8\" y=\"{:.2}\" width=\"22\" height=\"10\" fill=\"{c}\" fill-opacity=\"0.2\"/><line x1=\"19\" y1=\"{:.2}\" x2=\"19\" y2=\"{:.2}\" stroke=\"{c}\" stroke-width=\"1.5\"/>", cy - 5.0, cy - 5.0, cy + 5.0);
                }
                Kind::Measured(_) | Kind::Unbarred(_) => legend.push_str(&marker(s.style, 19.0, cy, open)),
            }
            let _ = write!(legend, "<text x=\"38\" y=\"{:.2}\" font-size=\"{LEGEND_FONT}\">{}</text>", cy + 4.0, esc(&s.label));
        }
        legend.push_str("</g>\n");
    }

    // Axes: frame, ticks, grid, labels.
    let mut axes = String::new();
    let _ = write!(axes, "<rect id=\"plot-area\" x=\"{px0:.2}\" y=\"{py0:.2}\" width=\"{PLOT_W:.2}\" height=\"{PLOT_H:.2}\" fill=\"none\" stroke=\"black\" stroke-width=\"1\"/>");
    for (u, label) in ticks(&xm) {
        let p = px0 + (u - x_lo) / (x_hi - x_lo) * PLOT_W;
        let len = if label.is_empty() { 3.0 } else { 6.0 };
        if !label.is_empty() {
            let _ = write!(axes, "<line x1=\"{p:.2}\" y1=\"{py0:.2}\" x2=\"{p:.2}\" y2=\"{py1:.2}\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>");
            let _ = write!(axes, "<text x=\"{p:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"middle\">{}</text>", py1 + 20.0, esc(&label));
        }
        let _ = write!(axes, "<line x1=\"{p:.2}\" y1=\"{py1:.2}\" x2=\"{p:.2}\" y2=\"{:.2}\" stroke=\"black\" stroke-width=\"1\"/>", py1 + len);
    }
    for (u, label) in ticks(&ym) {
        let p = py1 - (u - y_lo) / (y_hi - y_lo) * PLOT_H;
        let len = if label.is_empty() { 3.0 } else { 6.0 };
        if !label.is_empty() {
            let _ = write!(axes, "<line x1=\"{px0:.2}\" y1=\"{p:.2}\" x2=\"{px1:.2}\" y2=\"{p:.2}\" stroke=\"#e4e4e4\" stroke-width=\"1\"/>");
            let _ = write!(axes, "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"12\" text-anchor=\"end\">{}</text>", px0 - 9.0, p + 4.0, esc(&label));
        }
        let _ = write!(axes, "<line x1=\"{:.2}\" y1=\"{p:.2}\" x2=\"{px0:.2}\" y2=\"{p:.2}\" stroke=\"black\" stroke-width=\"1\"/>", px0 - len);
    }
    // y = 0 on a linear axis that spans it: the sign is often the point.
    if y_axis.scale == Scale::Linear && y_lo < 0.0 && y_hi > 0.0 {
        let p = py1 - (0.0 - y_lo) / (y_hi - y_lo) * PLOT_H;
        let _ = write!(axes, "<line x1=\"{px0:.2}\" y1=\"{p:.2}\" x2=\"{px1:.2}\" y2=\"{p:.2}\" stroke=\"#999\" stroke-width=\"1\"/>");
    }
    let _ = write!(axes, "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"13\" text-anchor=\"middle\">{}</text>", (px0 + px1) / 2.0, py1 + 40.0, esc(&x_axis.label));
    let _ = write!(
        axes,
        "<text x=\"{:.2}\" y=\"{:.2}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 {:.2} {:.2})\">{}</text>",
        22.0,
        (py0 + py1) / 2.0,
        22.0,
        (py0 + py1) / 2.0,
        esc(&y_axis.label)
    );

    let caption_lines: Vec<String> = captions.iter().flat_map(|c| wrap(c, ((width - 30.0) / (CHAR_WIDTH * 11.0)) as usize)).collect();
    let height = py1 + 56.0 + 15.0 * caption_lines.len() as f64 + 6.0;
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {width:.0} {height:.0}\" font-family=\"{FONT}\">"
    );
    let _ = writeln!(svg, "<title>{}</title>", esc(&title.replace('\n', " — ")));
    let _ = writeln!(svg, "<rect width=\"{width:.0}\" height=\"{height:.0}\" fill=\"white\"/>");
    let _ = write!(svg, "<g id=\"title\">");
    let mut ty = 6.0;
    for (line, size) in &title_lines {
        ty += size * 1.3;
        let _ = write!(svg, "<text x=\"{:.2}\" y=\"{ty:.2}\" font-size=\"{size}\" text-anchor=\"middle\">{}</text>", (LEFT + PLOT_W) / 2.0 + 10.0, esc(line));
    }
    svg.push_str("</g>\n");
    let _ = writeln!(svg, "<g id=\"axes\">{axes}</g>");
    // Curves over the data: a line stays visible through dense markers.
    let _ = write!(svg, "<g id=\"bands\">\n{bands}</g>\n<g id=\"data\">\n{data}</g>\n<g id=\"curves\">\n{curves}</g>\n{legend}");
    let _ = write!(svg, "<g id=\"caption\">");
    for (j, line) in caption_lines.iter().enumerate() {
        let _ = write!(svg, "<text x=\"16\" y=\"{:.2}\" font-size=\"11\">{}</text>", py1 + 62.0 + 15.0 * j as f64, esc(line));
    }
    svg.push_str("</g>\n</svg>\n");
    svg
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_the_inside_and_splits_where_a_curve_leaves() {
        let r = (0.0, 0.0, 10.0, 10.0);
        assert_eq!(clip((-5.0, 5.0), (5.0, 5.0), r), Some(((0.0, 5.0), (5.0, 5.0))));
        assert_eq!(clip((-5.0, -5.0), (-1.0, 20.0), r), None);
        let pts: Vec<(Option<f64>, Option<f64>)> = [(1.0, 1.0), (5.0, 20.0), (9.0, 1.0), (9.5, 2.0)].iter().map(|&(a, b)| (Some(a), Some(b))).collect();
        let pieces = clipped_polylines(&pts, r);
        assert_eq!(pieces.len(), 2, "{pieces:?}");
        for p in pieces.iter().flatten() {
            assert!((0.0..=10.0).contains(&p.0) && (0.0..=10.0).contains(&p.1));
        }
    }

    #[test]
    fn axes_go_log_where_the_data_span_decades() {
        assert_eq!(Axis::for_values("D", &[0.01, 1.0, 100.0]).scale, Scale::Log);
        assert_eq!(Axis::for_values("α", &[0.6, 0.7, 0.8]).scale, Scale::Linear);
        assert_eq!(Axis::for_values("rate", &[-1.0, 100.0]).scale, Scale::Linear);
        assert_eq!(Axis::for_values("none", &[]).scale, Scale::Linear);
        let g = Axis::log("D").grid(0.01, 100.0, 4);
        assert!(g.iter().zip([0.01, 0.1, 1.0, 10.0, 100.0]).all(|(a, b)| (a - b).abs() < 1e-12 * b), "{g:?}");
        let g = Axis::linear("α").grid(0.6, 1.0, 2);
        assert!(g.iter().zip([0.6, 0.8, 1.0]).all(|(a, b)| (a - b).abs() < 1e-12), "{g:?}");
    }

    #[test]
    fn ticks_are_round_and_inside() {
        let m = Map { scale: Scale::Linear, lo: 0.655, hi: 0.745, p_lo: 0.0, p_hi: 1.0 };
        let t = ticks(&m);
        assert!(t.len() >= 4 && t.iter().all(|(u, _)| (0.655..=0.745).contains(u)), "{t:?}");
        assert_eq!(t[0].1, "0.66");
        let m = Map { scale: Scale::Log, lo: -7.3, hi: 0.2, p_lo: 0.0, p_hi: 1.0 };
        let decades: Vec<String> = ticks(&m).into_iter().map(|t| t.1).filter(|l| !l.is_empty()).collect();
        assert_eq!(decades.first().map(String::as_str), Some("10⁻⁷"));
        assert_eq!(decades.last().map(String::as_str), Some("1"));
        assert_eq!(labels(&[2.5e-5, 5e-5], |_| 2.5e-5), ["2.5·10⁻⁵", "5·10⁻⁵"]);
        assert_eq!(labels(&[0.0005, 0.001], |_| 5e-4), ["5·10⁻⁴", "10⁻³"]);
        assert_eq!(labels(&[0.5, 1.0], |_| 0.5), ["0.5", "1.0"]);
    }
}
