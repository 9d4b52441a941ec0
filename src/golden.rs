//! Golden files: what a scene gives at a small fixed budget, stored under `golden/`
//! as insta snapshots (tests/golden.rs), and the two levels of comparison.
//!
//! - *exact*: the same digest and the same integer counts — any change of the random
//!   stream or of the arithmetic breaks it;
//! - *compatible*: a χ² of the new run's histogram counts and scalar observables
//!   against the scene's reference (`golden/<scene>.reference.json`): the values
//!   of `REFERENCE_RUNS` = n independent runs at the golden budget, with their mean
//!   m and sample variance s² per term. For a new run x of the same law,
//!   t = (x − m)/(s√(1 + 1/n)) is Student's t with n − 1 degrees of freedom (the
//!   prediction interval of a new observation); each term of the χ² is t carried
//!   to the normal deviate of the same tail, squared. The terms are correlated (the
//!   tail bins of a cooling gas move together with its shape: neighbouring bins at
//!   ρ ≈ 0.4–0.6), so the sum is not χ² with one degree of freedom per term: its
//!   p-value is Box's (Ann. Math. Stat. 25, 290, 1954, §3), the sum taken as g·χ²_h
//!   with g = tr(C²)/k and h = k²/tr(C²), C the k terms' correlation matrix,
//!   estimated from the reference runs (each off-diagonal ρ² less its noise
//!   1/(n − 1)). That matches the sum's mean and variance, which the plain χ² law
//!   did not (the variance was 2.4 times too small for free cooling, and its
//!   p-values piled up below 0.2). A change that alters bits but not physics passes
//!   it; one that changes the physics fails it.
//!
//! Why a reference of many runs, and not the golden run itself: against one fixed
//! stored run of the same budget the p-values of new seeds are not uniform (that
//! run's own noise shifts every term the same way), the variance of each term came
//! from the new run's own errors, of few degrees of freedom at this budget and
//! 12–18 % too large there (the larger of two estimates is taken when the error is
//! in doubt), and the correlation of the terms could not be had at all.

//! The rescaled c_x histogram alone is insensitive to small changes of α at this
//! budget (that is the paper's claim 1); the scalars (T, rates, a2) carry them.

use crate::observe::mean_and_stderr;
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

/// Independent runs behind a scene's reference.
pub const REFERENCE_RUNS: usize = 64;

/// The seeds of the reference runs: `REFERENCE_SEED + k`, far from the scenes' own
/// seeds and the coverage study's.
pub const REFERENCE_SEED: u64 = 1_000_001;

/// What a scene's reference file holds: every reference run's histogram counts,
/// and each scalar observable's mean and standard error.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Reference {
    pub runs: usize,
    pub first_seed: u64,
    /// The golden budget's scene the runs were made of (seed aside).
    pub scene: String,
    /// counts[run][bin], per histogram.
    pub histograms: BTreeMap<String, Vec<Vec<u64>>>,
    /// [run] (mean, stderr), per observable measured in every run.
    pub scalars: BTreeMap<String, Vec<(f64, f64)>>,
}

impl Reference {
    /// Runs `REFERENCE_RUNS` independent copies of the scene at the golden budget
    /// (seeds `REFERENCE_SEED + k`) and keeps their values. A failed run is an error.
    pub fn make(scene: &Scene, progress: &(dyn Fn(usize) + Sync)) -> Result<Self, crate::InputError> {
        use rayon::prelude::*;
        let base = golden_scene(scene);
        let reports = (0..REFERENCE_RUNS)
            .into_par_iter()
            .map(|k| {
                let r = crate::run::try_run(&Scene { seed: REFERENCE_SEED + k as u64, ..base.clone() }, &|_| {});
                progress(k);
                r
            })
            .collect::<Result<Vec<Report>, _>>()?;
        let histograms = reports[0].histograms.keys().map(|name| (name.to_string(), reports.iter().map(|r| r.histograms[name].counts.clone()).collect())).collect();
        let scalars = reports[0]
            .observables
            .iter()
            .filter(|(name, e)| e.stderr > 0.0 && reports.iter().all(|r| r.observables[*name].mean.is_finite()))
            .map(|(name, _)| (name.to_string(), reports.iter().map(|r| (r.observables[name].mean, r.observables[name].stderr)).collect()))
            .collect();
        let mut described = base;
        described.seed = 0;
        Ok(Reference { runs: REFERENCE_RUNS, first_seed: REFERENCE_SEED, scene: serde_json::to_string(&described).expect("scenes serialise"), histograms, scalars })
    }

    /// The terms of the χ² for `report`: (what, the report's value, the reference
    /// runs' values). Bins whose mean count is below `MIN_BIN_COUNT`, and scalars
    /// the report lacks, are left out.
    fn terms(&self, report: &Report) -> Vec<(String, f64, Vec<f64>)> {
        let mut terms = Vec::new();
        for (name, runs) in &self.histograms {
            let Some(h) = report.histograms.get(name.as_str()) else { continue };
            for (k, &n) in h.counts.iter().enumerate() {
                let values: Vec<f64> = runs.iter().map(|c| c.get(k).copied().unwrap_or(0) as f64).collect();
                if values.iter().sum::<f64>() >= MIN_BIN_COUNT as f64 * values.len() as f64 {
                    terms.push((format!("{name} bin {k}"), n as f64, values));
                }
            }
        }
        for (name, runs) in &self.scalars {
            if let Some(e) = report.observables.get(name.as_str()).filter(|e| e.mean.is_finite()) {
                terms.push((name.clone(), e.mean, runs.iter().map(|v| v.0).collect()));
            }
        }
        terms.retain(|(_, _, v)| mean_and_stderr(v).1 > 0.0);
        terms
    }

    /// Over the reference's scalars, the root mean square of the runs' scatter over
    /// their own standard errors: 1 when those errors are calibrated at this budget.
    pub fn scatter_over_errors(&self) -> f64 {
        let mut ratios = Vec::new();
        for runs in self.scalars.values() {
            let values: Vec<f64> = runs.iter().map(|v| v.0).collect();
            let errors = runs.iter().map(|v| v.1 * v.1).sum::<f64>() / runs.len() as f64;
            let (_, se) = mean_and_stderr(&values);
            ratios.push(se * se * values.len() as f64 / errors);
        }
        (ratios.iter().sum::<f64>() / ratios.len().max(1) as f64).sqrt()
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    pub exact: bool,
    pub chi2: f64,
    /// The number of terms.
    pub dof: usize,
    /// Box's h: the degrees of freedom of the scaled χ² law of the correlated sum.
    pub effective_dof: f64,
    pub p_value: f64,
    /// The term that contributes most to χ², for the message of a failure.
    pub worst: String,
}

/// Compares a report (run at the golden budget) with a golden file (exact) and
/// with the scene's reference (χ² with Box's p-value; see the module comment).
pub fn compare(report: &Report, golden: &Golden, reference: &Reference) -> Comparison {
    let exact = Golden::of(report) == *golden;
    let terms = reference.terms(report);
    let n = reference.runs as f64;
    // Each reference run's terms, standardised, for their correlation.
    let mut standard: Vec<Vec<f64>> = Vec::new();
    let (mut chi2, mut worst) = (0.0, (0.0, String::new()));
    for (what, x, values) in &terms {
        let (m, se) = mean_and_stderr(values);
        let s = se * n.sqrt();
        let term = student_term((x - m).abs() / (s * (1.0 + 1.0 / n).sqrt()), n - 1.0);
        chi2 += term;
        if term > worst.0 {
            worst = (term, format!("{what}: {x:.6} against {m:.6} ± {s:.6}"));
        }
        standard.push(values.iter().map(|v| (v - m) / s).collect());
    }
    let (effective, p_value) = box_p_value(chi2, &standard);
    Comparison { exact, chi2, dof: terms.len(), effective_dof: effective, p_value, worst: worst.1 }
}

/// A Student t with `dof` degrees of freedom carried to the normal deviate of the
/// same upper tail, squared (a χ²₁ term); where the tail underflows, t² itself
/// (both are huge there).
pub fn student_term(t: f64, dof: f64) -> f64 {
    use statrs::distribution::{Normal, StudentsT};
    let tail = StudentsT::new(0.0, 1.0, dof).expect("dof > 0").sf(t.abs());
    if tail > 0.0 {
        Normal::new(0.0, 1.0).expect("the standard normal").inverse_cdf(tail).powi(2)
    } else {
        t * t
    }
}

/// Box's law of a sum `chi2` of k correlated χ²₁ terms (see the module comment),
/// the correlations estimated from `standard`: each term's n runs, standardised.
/// Returns (h, the p-value of `chi2`).
pub fn box_p_value(chi2: f64, standard: &[Vec<f64>]) -> (f64, f64) {
    let k = standard.len() as f64;
    let n = standard.first().map_or(0, Vec::len) as f64;
    // tr(C²) = Σ ρ_ab²: k on the diagonal, and each off-diagonal ρ̂² less its noise.
    let mut trace = k;
    for a in 0..standard.len() {
        for b in 0..a {
            let rho = standard[a].iter().zip(&standard[b]).map(|(x, y)| x * y).sum::<f64>() / (n - 1.0);
            trace += 2.0 * (rho * rho - 1.0 / (n - 1.0));
        }
    }
    let trace = trace.max(k);
    let (scale, effective) = (trace / k.max(1.0), k * k / trace);
    let p_value = if standard.is_empty() { 1.0 } else { 1.0 - ChiSquared::new(effective).expect("h > 0").cdf(chi2 / scale) };
    (effective, p_value)
}

/// Whether `scene` (at the golden budget) is the scene the reference was made of,
/// seed aside.
pub fn same_scene(scene: &Scene, reference: &Reference) -> bool {
    let mut s = scene.clone();
    s.seed = 0;
    serde_json::to_string(&s).expect("scenes serialise") == reference.scene
}

/// The golden file of a scene stem in `dir`, and its reference.
pub fn load(dir: &std::path::Path, stem: &str) -> Result<(Golden, Reference), crate::InputError> {
    let read = |file: std::path::PathBuf, how: &str| {
        std::fs::read_to_string(&file).map_err(|e| crate::InputError::new(file.display().to_string(), "", format!("cannot read it ({e}); {how}")))
            .map(|t| (file, t))
    };
    let (file, text) = read(dir.join(format!("{stem}.snap")), "create it with INSTA_UPDATE=always cargo test --release --test golden")?;
    let golden = Golden::from_snapshot(&text).ok_or_else(|| crate::InputError::new(file.display().to_string(), "", "not a golden snapshot"))?;
    let (file, text) = read(dir.join(format!("{stem}.reference.json")), &format!("create it with granular golden scenes/{stem}.toml --write-reference"))?;
    let reference = serde_json::from_str(&text).map_err(|e| crate::InputError::new(file.display().to_string(), "", format!("not a golden reference: {e}")))?;
    Ok((golden, reference))
}
