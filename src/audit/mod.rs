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
use crate::studies::Budget;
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
    /// Every reading's verdict when they agree, else `depends on reading`.
    pub verdict: Verdict,
    /// The deciding value: of the first contradicted check, else the first
    /// undecided one, else the supported value closest to its boundary (when the
    /// readings disagree: of the first contradicted reading, else the first
    /// undecided one).
    pub measured: Option<f64>,
    pub stderr: Option<f64>,
    pub criterion: String,
    /// Which check and point the deciding value is ("check 2, collision.alpha = 0.7").
    pub deciding: String,
    /// Sum of the wall times of the runs the claim uses (runs shared by claims
    /// count in each; they run in parallel, so the sum exceeds the elapsed time).
    pub wall_seconds: f64,
    /// The verdict under each model the claim's words admit.
    pub readings: Vec<ReadingResult>,
    pub checks: Vec<CheckResult>,
    /// Figure files, relative to the report directory (filled by `document`).
    pub figures: Vec<String>,
}

/// A claim judged under one reading: its checks must all hold.
#[derive(Clone, Debug, Serialize)]
pub struct ReadingResult {
    pub name: String,
    pub why: String,
    pub verdict: Verdict,
    pub measured: Option<f64>,
    pub stderr: Option<f64>,
    pub criterion: String,
    pub deciding: String,
    /// The reading's checks: numbers (1-based) into the claim's `checks`.
    pub checks: Vec<usize>,
}

#[derive(Clone, Debug, Serialize)]
pub struct CheckResult {
    pub what: String,
    pub why: String,
    /// The readings that judge this check, and the overrides they apply to its scenes.
    pub readings: Vec<String>,
    pub reading_set: Vec<String>,
    /// The model its runs simulate: dimension, rule, velocity-scale convention, forcing.
    pub model: String,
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
    distinct_scenes(claims).0.iter().map(|s| s.replicas as f64 * s.collisions_per_particle()).sum()
}

/// The distinct scenes of the claims, and for each claim, check and sweep point
/// the index of its scene.
fn distinct_scenes(claims: &[Claim]) -> (Vec<Scene>, Vec<Vec<Vec<usize>>>) {
    let mut scenes: Vec<Scene> = Vec::new();
    let mut keys: Vec<String> = Vec::new();
    let mut index = Vec::new();
    for c in claims {
        let mut per_check = Vec::new();
        for p in &c.checks {
            let mut ids = Vec::new();
            if let Plan::Runs(runs) = &p.plan {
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
    let reports: Vec<Result<Report, String>> =
        scenes(claims).par_iter().map(|s| crate::run::try_run(s, progress).map_err(|e: InputError| e.to_string())).collect();
    let runs = Runs { reports };
    (judge(claims, budget, claims_dir, &runs, start.elapsed().as_secs_f64()), runs)
}

/// The distinct scenes of the claims, in the order first requested: the audit's
/// runs (and a sharded audit's, `shard.rs`).
pub fn scenes(claims: &[Claim]) -> Vec<Scene> {
    distinct_scenes(claims).0
}

/// Decides every claim from the runs of [`scenes`] (in that order), however they
/// were run; `wall_seconds` is the audit's elapsed time.
pub fn judge(claims: &[Claim], budget: Budget, claims_dir: &str, runs: &Runs, wall_seconds: f64) -> Audit {
    let (_, index) = distinct_scenes(claims);
    Audit {
        budget,
        claims_dir: claims_dir.to_string(),
        wall_seconds,
        threads: rayon::current_num_threads(),
        claims: claims.iter().zip(&index).map(|(c, ids)| decide(c, ids, runs)).collect(),
    }
}

fn decide(claim: &Claim, ids: &[Vec<usize>], runs: &Runs) -> ClaimResult {
    let mut checks = Vec::new();
    for (check, ids) in claim.checks.iter().zip(ids) {
        let spec = &claim.spec.checks[check.spec];
        let base = CheckResult {
            what: spec.what.clone(),
            why: spec.why.clone(),
            readings: check.readings.clone(),
            reading_set: check.set.clone(),
            model: String::new(),
            measure: spec.measure.describe(),
            criterion: spec.criterion.describe(),
            criterion_spec: spec.criterion.clone(),
            verdict: Verdict::NotImplemented,
            control: spec.control,
            missing_model: None,
            values: Vec::new(),
            runs: Vec::new(),
        };
        let points = match &check.plan {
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
        let model = points.first().map(|p| describe_model(&p.scene)).unwrap_or_default();
        checks.push(CheckResult { verdict, values, runs: summaries, model, ..base });
    }
    let mut used: Vec<usize> = ids.iter().flatten().copied().collect();
    used.sort_unstable();
    used.dedup();
    let wall_seconds = used.iter().filter_map(|&k| runs.report(k)).map(|r| r.wall_seconds).sum::<f64>() + 0.0;
    let readings: Vec<ReadingResult> = claim.readings.iter().map(|r| judge_reading(&r.name, &r.why, &r.checks, &checks)).collect();
    let verdict = Verdict::of_readings(readings.iter().map(|r| r.verdict));
    // The claim's deciding value: the first reading with the claim's verdict when
    // they agree; when they disagree, the first contradicted one, else the first
    // undecided, else the first lacking its model.
    let order = [Verdict::Contradicted, Verdict::Inconclusive, Verdict::NotImplemented, Verdict::Supported];
    let shown = readings
        .iter()
        .find(|r| r.verdict == verdict)
        .or_else(|| order.iter().find_map(|v| readings.iter().find(|r| r.verdict == *v)))
        .unwrap_or(&readings[0]);
    let deciding = if readings.len() > 1 { format!("reading \"{}\": {}", shown.name, shown.deciding) } else { shown.deciding.clone() };
    ClaimResult {
        id: claim.spec.id.clone(),
        claim: claim.spec.claim,
        statement: claim.spec.statement.clone(),
        source: claim.spec.source.clone(),
        file: claim.file.display().to_string(),
        verdict,
        measured: shown.measured,
        stderr: shown.stderr,
        criterion: shown.criterion.clone(),
        deciding,
        wall_seconds,
        readings,
        checks,
        figures: Vec::new(),
    }
}

/// The verdict of one reading: every check of it must hold, and its controls must
/// pass for the others to mean anything.
fn judge_reading(name: &str, why: &str, members: &[usize], checks: &[CheckResult]) -> ReadingResult {
    let own: Vec<(usize, &CheckResult)> = members.iter().map(|&k| (k, &checks[k])).collect();
    let control_failed = own.iter().any(|(_, c)| c.control && c.verdict != Verdict::Supported);
    // A missing model, in a check or a control, leaves the reading not implemented.
    let missing = own.iter().any(|(_, c)| c.verdict == Verdict::NotImplemented);
    let verdict = match Verdict::all(own.iter().filter(|(_, c)| !c.control).map(|(_, c)| c.verdict)) {
        _ if missing => Verdict::NotImplemented,
        _ if control_failed => Verdict::Inconclusive,
        v => v,
    };
    // The deciding value: of the failed control, else of the reading's own checks.
    let deciding = own
        .iter()
        .filter(|(_, c)| c.control == control_failed)
        .flat_map(|&(k, c)| c.values.iter().map(move |v| (k, c, v)))
        .min_by(|a, b| rank(a.2).partial_cmp(&rank(b.2)).unwrap_or(std::cmp::Ordering::Equal));
    let (measured, stderr, criterion, deciding) = match deciding {
        Some((k, c, v)) => {
            let point = if v.value.label == "—" { String::new() } else { format!(", {}", v.value.label) };
            (Some(v.value.mean).filter(|m| m.is_finite()), Some(v.value.stderr).filter(|s| s.is_finite()), c.criterion.clone(), format!("check {}{point}", k + 1))
        }
        None => (None, None, own.first().map(|(_, c)| c.criterion.clone()).unwrap_or_default(), String::new()),
    };
    ReadingResult { name: name.to_string(), why: why.to_string(), verdict, measured, stderr, criterion, deciding, checks: members.iter().map(|k| k + 1).collect() }
}

/// The model a scene simulates, as a table or figure must name it: dimension,
/// rule (with the correlated rule's velocity scale) and forcing.
pub fn describe_model(scene: &Scene) -> String {
    use crate::scene::{CollisionSpec, ForcingSpec};
    let rule = match &scene.collision {
        CollisionSpec::Correlated { v0: Some(v0), .. } => format!("correlated, fixed v0 = {v0}"),
        CollisionSpec::Correlated { scale, .. } => format!("correlated, instantaneous v0, {}", scale.describe()),
        CollisionSpec::Constant { .. } => "smooth, constant α".into(),
        CollisionSpec::Random { .. } => "random α, uncorrelated".into(),
        CollisionSpec::Rough { .. } => "rough".into(),
        CollisionSpec::Walton { .. } => "Walton (Coulomb friction)".into(),
    };
    let forcing = match scene.forcing {
        ForcingSpec::None {} => "no forcing",
        ForcingSpec::WhiteNoise { .. } => "white noise",
        ForcingSpec::Multiplicative { .. } => "multiplicative driving",
    };
    format!("d = {}, {rule}, {forcing}", scene.dimension)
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
