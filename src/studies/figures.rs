//! The paper's figures from measured histograms: P(c_x) on log-linear and linear
//! scales with the Gaussian and the stretched-exponential (ν = 3/2) references of
//! PHYSICS.md §6 (Figs. 2 and 3 of Barrat & Trizac), and the collision-weighted
//! μ(α) on log-log scales with the α⁻³ line (Fig. 1).

use super::plot::{plot, Series, PALETTE};
use crate::observe::Histogram;
use crate::theory;
use std::path::Path;

/// Colours of measured series (black and orange are the references').
fn run_color(k: usize) -> plotters::style::RGBColor {
    [PALETTE[0], PALETTE[1], PALETTE[2], PALETTE[5], PALETTE[6]][k % 5]
}

/// The centre of bin k.
fn centre(h: &Histogram, k: usize) -> f64 {
    0.5 * (h.edges[k] + h.edges[k + 1])
}

/// The references on a grid over the plotted range.
fn references(c_max: f64, f: &dyn Fn(f64) -> f64) -> [Series; 2] {
    let grid: Vec<f64> = (-200..=200).map(|k| k as f64 * c_max / 200.0).collect();
    let (a, beta) = theory::stretched_exponential(1.5);
    let stretched = |c: f64| a * libm::exp(-beta * libm::pow(c.abs(), 1.5));
    [
        Series::line("Gaussian", grid.iter().map(|&c| (c, f(theory::gaussian_marginal(c)))).filter(|p| p.1.is_finite()).collect(), PALETTE[3]),
        Series::line("stretched exponential, ν = 3/2", grid.iter().map(|&c| (c, f(stretched(c)))).filter(|p| p.1.is_finite()).collect(), PALETTE[4]),
    ]
}

/// P(c_x) of each labelled run, log10 against c_x (bins known to 30 % or better;
/// the fits use only those known to 10 %),
/// with both references; `floor` is the smallest density drawn for the references.
pub fn pcx_log(path: &Path, title: &str, runs: &[(String, &Histogram)]) -> Result<(), String> {
    let mut series = Vec::new();
    let mut floor = f64::INFINITY;
    let mut c_max: f64 = 0.0;
    for (k, (label, h)) in runs.iter().enumerate() {
        let keep: Vec<usize> = (0..h.density.len()).filter(|&b| h.density[b] > 0.0 && h.stderr[b] < 0.3 * h.density[b]).collect();
        for &b in &keep {
            floor = floor.min(h.density[b]);
            c_max = c_max.max(centre(h, b).abs());
        }
        series.push(Series {
            label: label.clone(),
            points: keep.iter().map(|&b| (centre(h, b), libm::log10(h.density[b]))).collect(),
            error: Some(keep.iter().map(|&b| h.stderr[b] / (h.density[b] * std::f64::consts::LN_10)).collect()),
            line: false,
            color: run_color(k),
        });
    }
    let lowest = libm::log10(floor) - 0.5;
    let log = |p: f64| {
        let l = libm::log10(p);
        if l >= lowest {
            l
        } else {
            f64::NAN
        }
    };
    series.extend(references(c_max.max(1.0) + 0.2, &log));
    plot(path, title, "c_x = v_x/√(2T)", "log10 P(c_x)", &series)
}

/// P(c_x) of each labelled run on a linear scale, |c_x| ≤ 3, with both references.
pub fn pcx_linear(path: &Path, title: &str, runs: &[(String, &Histogram)]) -> Result<(), String> {
    let mut series: Vec<Series> = runs
        .iter()
        .enumerate()
        .map(|(k, (label, h))| {
            let keep: Vec<usize> = (0..h.density.len()).filter(|&b| centre(h, b).abs() <= 3.0).collect();
            Series {
                label: label.clone(),
                points: keep.iter().map(|&b| (centre(h, b), h.density[b])).collect(),
                error: Some(keep.iter().map(|&b| h.stderr[b]).collect()),
                line: false,
                color: run_color(k),
            }
        })
        .collect();
    series.extend(references(3.0, &|p| p));
    plot(path, title, "c_x = v_x/√(2T)", "P(c_x)", &series)
}

/// μ(α) of each labelled run, log10 against log10 α, with the α⁻³ line through the
/// first run's first bin at α ≥ 10 (Fig. 1).
pub fn mu_loglog(path: &Path, title: &str, runs: &[(String, &Histogram)]) -> Result<(), String> {
    let mut series = Vec::new();
    let mut anchor = None;
    for (k, (label, h)) in runs.iter().enumerate() {
        let points: Vec<(f64, f64)> = (0..h.density.len())
            .filter(|&b| h.density[b] > 0.0 && h.stderr[b] < 0.3 * h.density[b])
            .map(|b| (libm::log10(libm::sqrt(h.edges[b] * h.edges[b + 1])), libm::log10(h.density[b])))
            .collect();
        if anchor.is_none() {
            anchor = points.iter().find(|p| p.0 >= 1.0).copied();
        }
        series.push(Series { label: label.clone(), points, error: None, line: false, color: run_color(k) });
    }
    if let Some((x0, y0)) = anchor {
        series.push(Series::line("α^(−3)", [0.0, x0 + 1.0].iter().map(|x| (*x, y0 - 3.0 * (x - x0))).collect(), PALETTE[3]));
    }
    plot(path, title, "log10 α", "log10 μ(α)", &series)
}
