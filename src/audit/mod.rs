//! The claims audit: each published claim of PHYSICS.md §7 is a file in
//! verification/claims/ ([`claim`]) naming its scenes, what to measure and the
//! criterion ([`measure`]); [`run`] runs every scene once, in parallel, and decides
//! each claim; [`document`] writes the report, its JSON and its figures.
//!
//! The audit drives scenes only through the public [`crate::run::try_run`], as a
//! user's program would.

pub mod claim;
pub mod document;
pub mod measure;

use crate::error::InputError;
use crate::report::Report;
use crate::scene::Scene;
use crate::verification::Budget;
use claim::{Claim, Plan};
use measure::{Criterion, Value, Verdict};
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// The whole audit: the JSON of `granular audit --json` and of audit.json.
#[derive(Clone, Debug, Serialize)]
pub struct Audit {
    pub budget: Budget,
    pub claims_dir: String,
    /// Elapsed time of the whole audit.
    pub wall_seconds: f64,
    pub threads: usize,
    pub claims: Vec<ClaimResult>,
}

#[derive(Clone, Debug, Serialize)]
pub struct ClaimResult {
    pub id: String,
    /// Item of PHYSICS.md §7.
    pub claim: u32,
    pub statement: String,
    pub source: String,
    pub file: String,
    pub verdict: Verdict,
    /// The deciding value: of the first contradicted check, else the first
    /// undecided one, else the supported value closest to its boundary.
    pub measured: Option<f64>,
    pub stderr: Option<f64>,
    pub criterion: String,
    /// Which check and point the deciding value is ("check 2, collision.alpha = 0.7").
    pub deciding: String,
    /// Sum of the wall times of the runs the claim uses (runs shared by claims
    /// count in each; they run in parallel, so the sum exceeds the elapsed time).
    pub wall_seconds: f64,
    pub checks: Vec<CheckResult>,
    /// Figure files, relative to the report directory (filled by `document`).
    pub figures: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckResult {
    pub what: String,
    pub why: String,
    pub measure: String,
    pub criterion: String,
    #[serde(skip)]
    pub criterion_spec: Criterion,
    pub verdict: Verdict,
    /// A control: run to show the check can pass; it cannot support the claim.
    pub control: bool,
    /// The missing model, for `not implemented`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missing_model: Option<String>,
    pub values: Vec<JudgedValue>,
    pub runs: Vec<RunSummary>,
}

#[derive(Clone, Debug, Serialize)]
pub struct JudgedValue {
    #[serde(flatten)]
    pub value: Value,
    pub verdict: Verdict,
    /// Distance of the confidence interval from the criterion's boundary.
    pub slack: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct RunSummary {
    pub label: String,
    /// Index into the audit's run list (shared runs have the same index).
    pub run: usize,
    pub particles: usize,
    pub replicas: usize,
    pub samples: usize,
    pub collisions: u64,
    pub wall_seconds: f64,
    pub digest: String,
    /// The run's warnings, or the reason it failed.
    pub warnings: Vec<String>,
}

/// The report (or the reason the run failed) of every distinct scene, in the
/// order first requested.
pub struct Runs {
    pub reports: Vec<Result<Report, String>>,
}

impl Runs {
    pub fn report(&self, k: usize) -> Option<&Report> {
        self.reports[k].as_ref().ok()
    }
}

/// Total collisions per particle of every replica of `scenes` (for a progress bar).
pub fn work(claims: &[Claim]) -> f64 {
    distinct_scenes(claims).0.iter().map(|s| s.replicas as f64 * (s.sampling.warmup + s.sampling.samples as f64 * s.sampling.interval)).sum()
}

/// The distinct scenes of the claims, and for each claim, check and sweep point
/// the index of its scene.
fn distinct_scenes(claims: &[Claim]) -> (Vec<Scene>, Vec<Vec<Vec<usize>>>) {
    let mut scenes: Vec<Scene> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    let mut index = Vec::new();
    for c in claims {
        let mut per_check = Vec::new();
        for p in &c.plans {
            let mut ids = Vec::new();
            if let Plan::Runs(runs) = p {
                for claim::Point { scene: s, .. } in runs {
                    let key = format!("{}|{}", serde_json::to_string(s).expect("scenes serialise"), s.base_dir.display());
                    let k = keys.iter().position(|x| *x == key).unwrap_or_else(|| {
                        keys.push(key);
                        scenes.push(s.clone());
                        scenes.len() - 1
                    });
                    ids.push(k);
                }
            }
            per_check.push(ids);
        }
        index.push(per_check);
    }
    (scenes, index)
}

/// Runs every distinct scene of the claims once (in parallel; each run's result
/// does not depend on the thread count) and decides every claim.
pub fn run(claims: &[Claim], budget: Budget, claims_dir: &str, progress: crate::run::Progress<'_>) -> (Audit, Runs) {
    let start = Instant::now();
    let (scenes, index) = distinct_scenes(claims);
    let reports: Vec<Result<Report, String>> =
        scenes.par_iter().map(|s| crate::run::try_run(s, progress).map_err(|e: InputError| e.to_string())).collect();
    let runs = Runs { reports };
    let results = claims.iter().zip(&index).map(|(c, ids)| decide(c, ids, &runs)).collect();
    let audit = Audit {
        budget,
        claims_dir: claims_dir.to_string(),
        wall_seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        claims: results,
    };
    (audit, runs)
}

fn decide(claim: &Claim, ids: &[Vec<usize>], runs: &Runs) -> ClaimResult {
    let mut checks = Vec::new();
    let mut used = Vec::new();
    for ((spec, plan), ids) in claim.spec.checks.iter().zip(&claim.plans).zip(ids) {
        let criterion = spec.criterion.describe();
        let base = CheckResult {
            what: spec.what.clone(),
            why: spec.why.clone(),
            measure: spec.measure.describe(),
            criterion: criterion.clone(),
            criterion_spec: spec.criterion.clone(),
            verdict: Verdict::NotImplemented,
            control: spec.control,
            missing_model: None,
            values: Vec::new(),
            runs: Vec::new(),
        };
        let points = match plan {
            Plan::Runs(points) => points,
            Plan::NotImplemented(model) => {
                checks.push(CheckResult { missing_model: Some(model.clone()), ..base });
                continue;
            }
        };
        let inputs: Vec<(String, Option<f64>, Option<&Report>)> =
            points.iter().zip(ids).map(|(p, &id)| (p.label.clone(), p.value, runs.report(id))).collect();
        let values: Vec<JudgedValue> = spec
            .measure
            .evaluate(&inputs)
            .into_iter()
            .map(|value| {
                let (verdict, slack) = spec.criterion.judge(value.mean, value.stderr);
                // A value with a caveat (range not reached, extrapolated, error in
                // doubt) cannot decide.
                let verdict = if value.caveat.is_some() { Verdict::Inconclusive } else { verdict };
                JudgedValue { value, verdict, slack }
            })
            .collect();
        let summaries = points
            .iter()
            .zip(ids)
            .map(|(claim::Point { label, scene, .. }, &id)| {
                used.push(id);
                let (collisions, wall_seconds, digest, warnings) = match &runs.reports[id] {
                    Ok(r) => (r.collisions, r.wall_seconds, r.digest.clone(), r.diagnostics.warnings.clone()),
                    Err(e) => (0, 0.0, String::new(), vec![format!("the run failed: {e}")]),
                };
                RunSummary {
                    label: label.clone(),
                    run: id,
                    particles: scene.particles,
                    replicas: scene.replicas,
                    samples: scene.sampling.samples,
                    collisions,
                    wall_seconds,
                    digest,
                    warnings,
                }
            })
            .collect();
        let verdict = Verdict::all(values.iter().map(|v| v.verdict));
        checks.push(CheckResult { verdict, values, runs: summaries, ..base });
    }
    used.sort_unstable();
    used.dedup();
    let wall_seconds = used.iter().filter_map(|&k| runs.report(k)).map(|r| r.wall_seconds).sum::<f64>() + 0.0;
    // Controls must pass for the other checks to mean anything.
    let control_failed = checks.iter().any(|c| c.control && c.verdict != Verdict::Supported);
    let verdict = match Verdict::all(checks.iter().filter(|c| !c.control).map(|c| c.verdict)) {
        Verdict::NotImplemented => Verdict::NotImplemented,
        _ if control_failed => Verdict::Inconclusive,
        v => v,
    };
    // The deciding value: of the failed control, else of the claim's own checks.
    let deciding = checks
        .iter()
        .filter(|c| c.control == control_failed)
        .flat_map(|c| c.values.iter().map(move |v| (c, v)))
        .min_by(|a, b| rank(a.1).partial_cmp(&rank(b.1)).unwrap_or(std::cmp::Ordering::Equal));
    let (measured, stderr, criterion, deciding) = match deciding {
        Some((c, v)) => {
            let k = 1 + checks.iter().position(|x| std::ptr::eq(x, c)).expect("a check of this claim");
            let point = if v.value.label == "—" { String::new() } else { format!(", {}", v.value.label) };
            (Some(v.value.mean).filter(|m| m.is_finite()), Some(v.value.stderr).filter(|s| s.is_finite()), c.criterion.clone(), format!("check {k}{point}"))
        }
        None => (None, None, checks.first().map(|c| c.criterion.clone()).unwrap_or_default(), String::new()),
    };
    ClaimResult {
        id: claim.spec.id.clone(),
        claim: claim.spec.claim,
        statement: claim.spec.statement.clone(),
        source: claim.spec.source.clone(),
        file: claim.file.display().to_string(),
        verdict,
        measured,
        stderr,
        criterion,
        deciding,
        wall_seconds,
        checks,
        figures: Vec::new(),
    }
}

/// Orders values for display: contradicted first (largest gap), then undecided,
/// then supported with the least slack.
fn rank(v: &JudgedValue) -> (u8, f64) {
    let slack = if v.slack.is_finite() { v.slack } else { 0.0 };
    match v.verdict {
        Verdict::Contradicted => (0, -slack),
        Verdict::Inconclusive => (1, 0.0),
        _ => (2, slack),
    }
}
