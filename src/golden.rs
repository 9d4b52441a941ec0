//! Golden files: what a scene gives at a small fixed budget, stored under `golden/`
//! as insta snapshots (tests/golden.rs), and the two levels of comparison.
//!
//! - *exact*: the same digest and the same integer counts — any change of the random
//!   stream or of the arithmetic breaks it;
//! - *compatible*: a χ² of the new histogram counts against the stored ones (each bin's
//!   variance is twice the autocorrelation-corrected variance of the new run's count,
//!   the golden run having the same budget), plus the scalar observables against
//!   theirs (variance twice the new run's stderr²), with its p-value. A change that
//!   alters bits but not physics passes it; one that changes the physics fails it.
//!
//! The rescaled c_x histogram alone is insensitive to small changes of α at this
//! budget (that is the paper's claim 1); the scalars (T, rates, a2) carry them.

use crate::report::Report;
use crate::scene::Scene;
use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::collections::BTreeMap;

/// What a golden file holds.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Golden {
    pub digest: String,
    /// Integer counts per histogram (c_x, and μ(α) for the random rules).
    pub histograms: BTreeMap<String, Vec<u64>>,
    /// Means of the measured observables.
    pub scalars: BTreeMap<String, f64>,
}

/// Bins with fewer golden counts than this are left out of the χ².
pub const MIN_BIN_COUNT: u64 = 20;

/// The scene at the golden budget: at most 5000 particles, 4 replicas, a warm-up of
/// at most 20 and 100 snapshots 0.5 collisions per particle apart.
pub fn golden_scene(scene: &Scene) -> Scene {
    let mut s = scene.clone();
    s.particles = s.particles.min(5_000);
    s.replicas = 4;
    s.sampling.warmup = s.sampling.warmup.min(20.0);
    s.sampling.samples = 100;
    s.sampling.interval = 0.5;
    s
}

impl Golden {
    pub fn of(report: &Report) -> Self {
        Golden {
            digest: report.digest.clone(),
            histograms: report.histograms.iter().map(|(k, h)| (k.to_string(), h.counts.clone())).collect(),
            scalars: report.observables.iter().filter(|(_, e)| e.mean.is_finite()).map(|(k, e)| (k.to_string(), e.mean)).collect(),
        }
    }

    /// Reads the body of an insta snapshot file (the JSON after the header).
    pub fn from_snapshot(text: &str) -> Option<Self> {
        let body = text.rsplit("\n---\n").next()?;
        serde_json::from_str(body).ok()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub exact: bool,
    pub chi2: f64,
    pub dof: usize,
    pub p_value: f64,
    /// The term that contributes most to χ², for the message of a failure.
    pub worst: String,
}

/// Compares a report (run at the golden budget) with a golden file.
pub fn compare(report: &Report, golden: &Golden) -> Comparison {
    let new = Golden::of(report);
    let exact = new == *golden;
    let (mut chi2, mut dof) = (0.0, 0usize);
    let mut worst = (0.0, String::new());
    let mut add = |term: f64, what: String| {
        chi2 += term;
        dof += 1;
        if term > worst.0 {
            worst = (term, what);
        }
    };
    for (name, counts) in &golden.histograms {
        let Some(h) = report.histograms.get(name.as_str()) else { continue };
        for (k, (g, n)) in counts.iter().zip(&h.counts).enumerate() {
            let se = h.count_stderr[k];
            if *g >= MIN_BIN_COUNT && se > 0.0 {
                add((*n as f64 - *g as f64).powi(2) / (2.0 * se * se), format!("{name} bin {k}: {n} against {g}"));
            }
        }
    }
    for (name, g) in &golden.scalars {
        if let Some(e) = report.observables.get(name.as_str()) {
            if e.stderr > 0.0 && e.mean.is_finite() {
                add((e.mean - g).powi(2) / (2.0 * e.stderr * e.stderr), format!("{name}: {:.6} ± {:.6} against {g:.6}", e.mean, e.stderr));
            }
        }
    }
    let p_value = if dof == 0 { 1.0 } else { 1.0 - ChiSquared::new(dof as f64).expect("dof > 0").cdf(chi2) };
    Comparison { exact, chi2, dof, p_value, worst: worst.1 }
}
