//! Heavy tails (random restitution, PHYSICS.md §6, §8): Hill estimates of the power
//! law of P(c_x) and of the collision-weighted μ(α), the μ(α) histogram and the
//! joint (α, g̃) counts, and the stretched-exponent fit of P(c_x).
//!
//! Hill: for a density ∝ x^(−s) above a threshold t, ln(x/t) is exponential with
//! mean 1/(s − 1), so s − 1 = count / Σ ln(x/t). Each snapshot interval gives a count
//! and a sum; their ratio of totals, with the delta-method error of `stats.rs`, is
//! s − 1. Estimates at finite thresholds sit below the asymptotic exponent (PHYSICS.md
//! §8): they are reported for every threshold, and extrapolated linearly in 1/t.

use super::fit::linear_fit;
use super::stats::{estimate_with_window, ratio_estimate, Estimate};
use super::{Histogram, Recorder};
use crate::engine::restitution_log::{self as rl, RestitutionLog};
use serde::Serialize;

/// Thresholds of |c_x| (units of √(2T)) for the Hill estimates of P(c_x).
pub const VELOCITY_THRESHOLDS: [f64; 7] = [2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0];
/// Fewest values above a threshold for its Hill estimate to enter fits.
pub const MIN_TAIL_COUNT: f64 = 1000.0;

/// What a replica records for the tails at each snapshot.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize, PartialEq)]
pub struct TailRecorder {
    /// Per snapshot: counts of |c_x| > t and Σ ln(|c_x|/t), per velocity threshold.
    pub velocity_count: Vec<Vec<f64>>,
    pub velocity_log_sum: Vec<Vec<f64>>,
    /// Per snapshot: the cumulative restitution log without its joint (α, g̃)
    /// histogram (random rules only).
    pub log: Vec<RestitutionLog>,
    /// The joint histogram of the last snapshot recorded (empty for rules without
    /// it, and after a truncation): read only at the end, and 70 KB a snapshot.
    pub joint: Vec<u64>,
}

impl TailRecorder {
    pub fn record<const D: usize>(&mut self, velocity: &[[f64; D]], mean: &[f64; D], to_c: f64, log: Option<&RestitutionLog>) {
        let mut count = vec![0.0; VELOCITY_THRESHOLDS.len()];
        let mut sum = vec![0.0; VELOCITY_THRESHOLDS.len()];
        for v in velocity {
            for k in 0..D {
                let c = ((v[k] - mean[k]) * to_c).abs();
                if c > VELOCITY_THRESHOLDS[0] {
                    for (j, t) in VELOCITY_THRESHOLDS.iter().enumerate() {
                        if c > *t {
                            count[j] += 1.0;
                            sum[j] += libm::log(c / t);
                        }
                    }
                }
            }
        }
        self.velocity_count.push(count);
        self.velocity_log_sum.push(sum);
        if let Some(l) = log {
            self.log.push(RestitutionLog { alpha: l.alpha.clone(), joint: Vec::new(), hill_count: l.hill_count.clone(), hill_log_sum: l.hill_log_sum.clone() });
            self.joint.clone_from(&l.joint);
        }
    }
}

/// A Hill estimate of the exponent s of a density ∝ x^(−s) above one threshold.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Hill {
    pub threshold: f64,
    /// Values above the threshold, all replicas and snapshots.
    pub count: f64,
    pub exponent: Estimate,
}

/// Hill estimates from per-interval counts and log sums (outer index replica, inner
/// interval), at each threshold.
fn hill(thresholds: &[f64], count: &[Vec<Vec<f64>>], sum: &[Vec<Vec<f64>>], window: usize) -> Vec<Hill> {
    (0..thresholds.len())
        .map(|j| {
            let num: Vec<Vec<f64>> = count.iter().map(|r| r.iter().map(|x| x[j]).collect()).collect();
            let den: Vec<Vec<f64>> = sum.iter().map(|r| r.iter().map(|x| x[j]).collect()).collect();
            let total: f64 = num.iter().flatten().sum();
            let mut e = ratio_estimate(&num, &den, window);
            e.mean += 1.0;
            Hill { threshold: thresholds[j], count: total, exponent: e }
        })
        .filter(|h| h.count > 0.0 && h.exponent.mean.is_finite())
        .collect()
}

/// Hill estimates of the tail of P(c_x) at `VELOCITY_THRESHOLDS` (snapshots after the
/// warm-up; each snapshot is one sample of all components).
pub fn velocity_hill(recorders: &[Recorder], window: usize) -> Vec<Hill> {
    let pick = |f: &dyn Fn(&TailRecorder) -> &Vec<Vec<f64>>| -> Vec<Vec<Vec<f64>>> {
        recorders.iter().map(|r| f(r.tails.as_ref().expect("tails recorded"))[1..].to_vec()).collect()
    };
    hill(&VELOCITY_THRESHOLDS, &pick(&|t| &t.velocity_count), &pick(&|t| &t.velocity_log_sum), window)
}

/// Per-interval differences of the restitution logs of every replica.
fn log_increments(recorders: &[Recorder], f: impl Fn(&RestitutionLog) -> Vec<f64>) -> Vec<Vec<Vec<f64>>> {
    recorders
        .iter()
        .map(|r| {
            let logs = &r.tails.as_ref().expect("tails recorded").log;
            logs.windows(2).map(|w| f(&w[1]).iter().zip(f(&w[0])).map(|(a, b)| a - b).collect()).collect()
        })
        .collect()
}

/// Hill estimates of the tail of the collision-weighted μ(α).
pub fn alpha_hill(recorders: &[Recorder], window: usize) -> Vec<Hill> {
    let count = log_increments(recorders, |l| l.hill_count.iter().map(|x| *x as f64).collect());
    let sum = log_increments(recorders, |l| l.hill_log_sum.clone());
    hill(&rl::HILL_THRESHOLDS, &count, &sum, window)
}

/// The exponent at the largest threshold with at least `MIN_TAIL_COUNT` values.
pub fn deepest(h: &[Hill]) -> Option<Estimate> {
    h.iter().rev().find(|x| x.count >= MIN_TAIL_COUNT).map(|x| x.exponent)
}

/// The power-law exponent of P(c_x): Hill estimates extrapolated linearly in 1/t
/// (`extrapolate`). The estimates at different thresholds share data, so the fit's
/// error is not trusted alone: with two or more replicas the error is the larger of
/// it and the jackknife error over replicas (leave one out), which sees the
/// correlations; with one replica it is flagged unreliable.
pub fn power_law_exponent(recorders: &[Recorder], window: usize) -> Option<Estimate> {
    let mut e = extrapolate(&velocity_hill(recorders, window))?;
    let r = recorders.len();
    if r >= 2 {
        let leave_one_out: Vec<f64> = (0..r)
            .filter_map(|k| {
                let rest: Vec<Recorder> = recorders.iter().enumerate().filter(|(j, _)| *j != k).map(|(_, x)| x.clone()).collect();
                extrapolate(&velocity_hill(&rest, window)).map(|x| x.mean)
            })
            .collect();
        if leave_one_out.len() == r {
            let m = leave_one_out.iter().sum::<f64>() / r as f64;
            let jackknife = ((r as f64 - 1.0) / r as f64 * leave_one_out.iter().map(|x| (x - m) * (x - m)).sum::<f64>()).sqrt();
            e.stderr_between_replicas = Some(jackknife);
            e.stderr = e.stderr.max(jackknife);
        }
    } else {
        e.reliable = false;
    }
    Some(e)
}

/// Linear extrapolation of Hill estimates in 1/threshold to 1/t → 0, over the
/// thresholds with at least `MIN_TAIL_COUNT` values (at least three).
pub fn extrapolate(h: &[Hill]) -> Option<Estimate> {
    let good: Vec<&Hill> = h.iter().filter(|x| x.count >= MIN_TAIL_COUNT && x.exponent.stderr > 0.0).collect();
    if good.len() < 3 {
        return None;
    }
    let x: Vec<f64> = good.iter().map(|h| 1.0 / h.threshold).collect();
    let y: Vec<f64> = good.iter().map(|h| h.exponent.mean).collect();
    let s: Vec<f64> = good.iter().map(|h| h.exponent.stderr).collect();
    let f = linear_fit(&x, &y, &s, 0.0);
    // Estimates at different thresholds share data (nested tails): the fit error
    // treats them as independent and is scaled by √(χ²/ν) when that exceeds 1.
    let inflate = (f.chi2 / f.dof.max(1) as f64).sqrt().max(1.0);
    Some(Estimate {
        mean: f.c0,
        stderr: f.var_c0.sqrt() * inflate,
        tau_int: f64::NAN,
        window: 0,
        stderr_between_replicas: None,
        reliable: good.iter().all(|h| h.exponent.reliable),
    })
}

/// The collision-weighted μ(α) on logarithmic bins: density per unit α, with errors.
pub fn alpha_histogram(recorders: &[Recorder], window: usize) -> Histogram {
    let counts = log_increments(recorders, |l| l.alpha.iter().map(|x| *x as f64).collect());
    let bins = rl::ALPHA_BINS;
    let edges: Vec<f64> = (1..=bins + 1).map(rl::RestitutionLog::alpha_edge).collect();
    let mut density = Vec::new();
    let mut stderr = Vec::new();
    let mut total_counts = Vec::new();
    let mut count_stderr = Vec::new();
    let collisions: f64 = counts.iter().flatten().map(|c| c.iter().sum::<f64>()).sum();
    for k in 1..=bins {
        let width = edges[k] - edges[k - 1];
        // Fraction of each interval's collisions in bin k, per unit α.
        let series: Vec<Vec<f64>> = counts
            .iter()
            .map(|r| r.iter().map(|c| c[k] / c.iter().sum::<f64>().max(1.0) / width).collect())
            .collect();
        let e = estimate_with_window(&series, window);
        density.push(e.mean);
        stderr.push(e.stderr);
        total_counts.push(counts.iter().flatten().map(|c| c[k]).sum::<f64>() as u64);
        // Total = Σ fraction × collisions per interval ≈ mean fraction × all collisions.
        count_stderr.push(e.stderr * width * collisions);
    }
    let outside = {
        let all: f64 = counts.iter().flatten().map(|c| c.iter().sum::<f64>()).sum();
        let out: f64 = counts.iter().flatten().map(|c| c[0] + c[bins + 1]).sum();
        out / all.max(1.0)
    };
    Histogram { edges, density, stderr, outside, counts: total_counts, count_stderr }
}

/// Collision counts per (α, g̃) bin, all replicas, at the end of the run (the inset of
/// the paper's Fig. 1), with the bin edges.
#[derive(Clone, Debug, Serialize)]
pub struct Joint {
    pub alpha_edges: Vec<f64>,
    pub speed_edges: Vec<f64>,
    /// counts[a][g] for the inner bins (under- and overflow dropped).
    pub counts: Vec<Vec<u64>>,
}

pub fn joint(recorders: &[Recorder]) -> Option<Joint> {
    let last: Vec<&Vec<u64>> = recorders.iter().filter_map(|r| r.tails.as_ref().map(|t| &t.joint)).collect();
    if last.is_empty() || last.iter().any(|j| j.is_empty()) {
        return None;
    }
    let width = rl::SPEED_BINS + 2;
    let counts = (1..=rl::ALPHA_BINS)
        .map(|a| (1..=rl::SPEED_BINS).map(|g| last.iter().map(|j| j[a * width + g]).sum()).collect())
        .collect();
    Some(Joint {
        alpha_edges: (1..=rl::ALPHA_BINS + 1).map(rl::RestitutionLog::alpha_edge).collect(),
        speed_edges: (1..=rl::SPEED_BINS + 1).map(rl::RestitutionLog::speed_edge).collect(),
        counts,
    })
}

/// Bins precise enough for the tail fits: relative error below 10 % (about 100
/// effective counts), so that the selection by value does not pick up noise.
fn precise(h: &Histogram, k: usize) -> bool {
    h.density[k] > 0.0 && h.stderr[k] > 0.0 && h.stderr[k] < 0.1 * h.density[k]
}

/// P(0) from a weighted straight line of ln P against c² through the bins with
/// |c| < 0.5 (the two central bins alone are low by a relative w²/4).
pub fn central_density(h: &Histogram) -> f64 {
    let (mut x, mut y, mut s) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..h.density.len() {
        let c = 0.5 * (h.edges[k] + h.edges[k + 1]);
        if c.abs() < 0.5 && precise(h, k) {
            x.push(c * c);
            y.push(libm::log(h.density[k]));
            s.push(h.stderr[k] / h.density[k]);
        }
    }
    let n = h.density.len();
    if x.len() < 3 {
        // The two bins beside c = 0 (the one bin of a one-bin histogram).
        return if n < 2 { h.density.first().copied().unwrap_or(0.0) } else { 0.5 * (h.density[n / 2 - 1] + h.density[n / 2]) };
    }
    libm::exp(linear_fit(&x, &y, &s, 0.0).c0)
}

/// Largest |log10(P/P_ref)| over the precise bins with `lo` ≤ P/P0 ≤ `hi`, where P_ref is the
/// normalised stretched exponential A exp(−β|c|^1.5) with ⟨c²⟩ = 1/2 (PHYSICS.md §6,
/// the experiments' law): how many decades the histogram strays from it.
pub fn stretched_reference_distance(h: &Histogram, lo: f64, hi: f64) -> f64 {
    let (a, beta) = crate::theory::stretched_exponential(1.5);
    let p0 = central_density(h);
    let mut worst: f64 = 0.0;
    for k in 0..h.density.len() {
        let c = 0.5 * (h.edges[k] + h.edges[k + 1]);
        let p = h.density[k];
        if precise(h, k) && (lo..=hi).contains(&(p / p0)) {
            let reference = a * libm::exp(-beta * libm::pow(c.abs(), 1.5));
            worst = worst.max(libm::log10(p / reference).abs());
        }
    }
    worst
}

/// Fit of ln(−ln(P/P0)) = ln β + ν ln|c| over the precise c_x histogram bins with
/// `lo` ≤ P/P0 ≤ `hi` (both sides of c = 0 pooled by symmetry; P0 from
/// `central_density`). Returns ν with its error, the number of bins used and the
/// smallest P/P0 among them (how deep the fit reached). The
/// error of P0, common to all points, is not propagated.
pub fn stretched_exponent(h: &Histogram, lo: f64, hi: f64) -> Option<(Estimate, usize, f64)> {
    let p0 = central_density(h);
    let (mut x, mut y, mut s) = (Vec::new(), Vec::new(), Vec::new());
    let mut deepest = f64::INFINITY;
    for k in 0..h.density.len() {
        let c = 0.5 * (h.edges[k] + h.edges[k + 1]);
        let p = h.density[k];
        let r = p / p0;
        if c.abs() < 0.25 || !(lo..=hi).contains(&r) || !precise(h, k) {
            continue;
        }
        deepest = deepest.min(r);
        let l = -libm::log(r);
        x.push(libm::log(c.abs()));
        y.push(libm::log(l));
        s.push(h.stderr[k] / (p * l));
    }
    if x.len() < 3 {
        return None;
    }
    let f = linear_fit(&x, &y, &s, 0.0);
    let inflate = (f.chi2 / f.dof.max(1) as f64).sqrt().max(1.0);
    let e = Estimate { mean: f.c1, stderr: f.var_c1.sqrt() * inflate, tau_int: f64::NAN, window: 0, stderr_between_replicas: None, reliable: true };
    Some((e, x.len(), deepest))
}
