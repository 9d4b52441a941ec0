//! The claims audit: each published claim of PHYSICS.md §7 is a file in
//! verification/claims/ ([`claim`]) naming its scenes, what to measure and the
//! criterion ([`measure`]); [`run`] runs the checks in sequential [`stages`] of
//! growing budget (every scene of a stage in parallel) until each is decided or at
//! its cap, and decides each claim; [`document`] writes the report, its JSON and its
//! figures.
//!
//! The audit drives scenes only through the public [`crate::run::try_run`], as a
//! user's program would.

pub mod claim;
pub mod document;
pub mod measure;
pub mod stages;

use crate::report::Report;
use crate::run::ReplicaResult;
use crate::scene::Scene;
use crate::budget::Budget;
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
    /// The wall-time cap (`--max-seconds`), if one was given, and whether it
    /// stopped checks before their cap.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_seconds: Option<f64>,
    pub stopped_by_clock: bool,
    /// The rule that pays for the repeated looks ([`stages`]).
    pub looks_rule: String,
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
    /// Sum of the wall times of the replicas the claim's verdict uses (runs shared
    /// by claims count in each; they run in parallel, so the sum exceeds the
    /// elapsed time).
    pub wall_seconds: f64,
    /// Time to verdict: the audit's elapsed seconds when the claim's last check
    /// was decided (or reached its cap), and that check's stage.
    pub decided_after_seconds: f64,
    pub stages: usize,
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
    /// Every stage it ran, the last one deciding (or the cap, or the clock).
    pub stages: Vec<stages::Stage>,
    /// The stages this budget allows, and the looks the rule pays for.
    pub cap: usize,
    pub looks: usize,
    /// Why a check is still undecided after its last stage: the interval at the cap
    /// and the budget its error suggests, or the clock.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub undecided: Option<String>,
    /// The audit's elapsed seconds when this check was decided (or stopped).
    pub decided_after_seconds: f64,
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


/// Total collisions per particle of every replica of the first stage (for a
/// progress bar).
pub fn work(claims: &[Claim]) -> f64 {
    distinct_scenes(claims).0.iter().map(|s| s.replicas as f64 * s.collisions_per_particle()).sum()
}

/// The distinct scenes of the claims at their first stage, and for each claim,
/// check and sweep point the index of its scene.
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

/// The distinct scenes of the claims with the replicas of their last possible
/// stage, in the order first requested: what a sharded audit runs (`shard.rs`),
/// every stage at once; its merge then takes the stages from them as one process
/// would ([`Source::Stored`]), so the verdicts, values and stages are the same.
pub fn scenes(claims: &[Claim]) -> Vec<Scene> {
    let (mut scenes, index) = distinct_scenes(claims);
    let mut last = vec![1; scenes.len()];
    for (c, ids) in claims.iter().zip(&index) {
        for (plan, ids) in c.checks.iter().zip(ids) {
            for &id in ids {
                last[id] = last[id].max(plan.cap);
            }
        }
    }
    for (s, stage) in scenes.iter_mut().zip(last) {
        s.replicas = stages::replicas(s.replicas, stage);
    }
    scenes
}

/// The report (or the reason the run failed) of every run a check was judged on:
/// one per scene and stage, indexed by `RunSummary::run`.
pub struct Runs {
    pub reports: Vec<Result<Report, String>>,
}

impl Runs {
    pub fn report(&self, k: usize) -> Option<&Report> {
        self.reports[k].as_ref().ok()
    }
}

/// Where the replicas of a stage come from.
pub enum Source<'a> {
    /// Run them here (every replica of the round in parallel), telling `progress`
    /// the collisions per particle done.
    Here(crate::run::Progress<'a>),
    /// A sharded audit's merged results: each scene of [`scenes`], every replica
    /// (in replica order) and their summed wall seconds.
    Stored(&'a [(Vec<ReplicaResult>, f64)]),
}

/// One round: the scenes (by index into the first-stage scenes) to extend, each to
/// `replicas`, from the replicas it has.
struct Extension {
    scene: usize,
    from: usize,
    to: usize,
}

impl Source<'_> {
    /// The new replicas of each extension and the wall seconds they took (summed
    /// over replicas), or why the scene cannot run.
    fn fetch(&self, first: &[Scene], round: &[Extension]) -> Vec<Result<(Vec<ReplicaResult>, f64), String>> {
        match self {
            Source::Here(progress) => {
                let units: Vec<(usize, usize)> = round.iter().enumerate().flat_map(|(k, e)| (e.from..e.to).map(move |r| (k, r))).collect();
                let done: Vec<(usize, Result<ReplicaResult, String>, f64)> = units
                    .par_iter()
                    .map(|&(k, r)| {
                        let scene = Scene { replicas: round[k].to, ..first[round[k].scene].clone() };
                        let start = Instant::now();
                        let result = crate::run::run_replicas(&scene, &[r], *progress).map(|mut v| v.remove(0)).map_err(|e| e.to_string());
                        (k, result, start.elapsed().as_secs_f64())
                    })
                    .collect();
                let mut out: Vec<Result<(Vec<ReplicaResult>, f64), String>> = round.iter().map(|_| Ok((Vec::new(), 0.0))).collect();
                for (k, result, seconds) in done {
                    out[k] = match (std::mem::replace(&mut out[k], Ok((Vec::new(), 0.0))), result) {
                        (Ok((mut v, t)), Ok(r)) => {
                            v.push(r);
                            Ok((v, t + seconds))
                        }
                        (Err(e), _) | (_, Err(e)) => Err(e),
                    };
                }
                out
            }
            Source::Stored(stored) => round
                .iter()
                .map(|e| {
                    let (results, wall) = &stored[e.scene];
                    if results.len() < e.to {
                        return Err(format!("the merged parts hold {} replicas of this scene, not {}", results.len(), e.to));
                    }
                    let share = (e.to - e.from) as f64 / results.len() as f64;
                    Ok((results[e.from..e.to].to_vec(), wall * share))
                })
                .collect(),
        }
    }
}

/// What the audit may spend: `max_seconds` caps its elapsed time (checks still
/// undecided then are inconclusive, saying so); `on_round(message, work)` is told
/// each round before it runs (the claims and stage in flight, and the collisions
/// per particle it will take).
pub struct Limits<'a> {
    pub max_seconds: Option<f64>,
    pub on_round: &'a (dyn Fn(&str, f64) + Sync),
}

/// Runs the claims in stages, in one process, and decides every claim (results do
/// not depend on the thread count).
pub fn run(claims: &[Claim], budget: Budget, claims_dir: &str, progress: crate::run::Progress<'_>) -> (Audit, Runs) {
    run_staged(claims, budget, claims_dir, &Source::Here(progress), &Limits { max_seconds: None, on_round: &|_, _| {} })
}

/// One check's progress through its stages.
struct Open {
    /// Its judgement at the last stage run.
    last: Option<CheckResult>,
    stages: Vec<stages::Stage>,
    done: bool,
}

/// Runs every check in stages from `source` (see [`stages`]) and decides every
/// claim. Round s runs stage s of every check still undecided whose cap allows it;
/// the plan of each round depends only on the claim files, the budget and the
/// verdicts of earlier rounds (and on the clock, when `max_seconds` is given).
pub fn run_staged(claims: &[Claim], budget: Budget, claims_dir: &str, source: &Source<'_>, limits: &Limits<'_>) -> (Audit, Runs) {
    let start = Instant::now();
    let (first, index) = distinct_scenes(claims);
    let mut have: Vec<Vec<ReplicaResult>> = vec![Vec::new(); first.len()];
    let mut seconds = vec![0.0; first.len()];
    let mut failed: Vec<Option<String>> = vec![None; first.len()];
    let mut runs = Runs { reports: Vec::new() };
    let mut open: Vec<Vec<Open>> = claims.iter().map(|c| c.checks.iter().map(|_| Open { last: None, stages: Vec::new(), done: false }).collect()).collect();
    let mut stopped_by_clock = false;
    for stage in 1..=stages::MOST_STAGES {
        let live: Vec<(usize, usize)> = (0..claims.len())
            .flat_map(|c| (0..claims[c].checks.len()).map(move |i| (c, i)))
            .filter(|&(c, i)| !open[c][i].done && stage <= claims[c].checks[i].cap)
            .collect();
        if live.is_empty() {
            break;
        }
        if limits.max_seconds.is_some_and(|m| start.elapsed().as_secs_f64() > m) {
            stopped_by_clock = true;
            break;
        }
        let mut target = vec![0usize; first.len()];
        for &(c, i) in &live {
            for &id in &index[c][i] {
                target[id] = target[id].max(stages::replicas(first[id].replicas, stage));
            }
        }
        let round: Vec<Extension> =
            (0..first.len()).filter(|&id| failed[id].is_none() && target[id] > have[id].len()).map(|id| Extension { scene: id, from: have[id].len(), to: target[id] }).collect();
        let work: f64 = round.iter().map(|e| (e.to - e.from) as f64 * first[e.scene].collisions_per_particle()).sum();
        let mut names: Vec<&str> = live.iter().map(|&(c, _)| claims[c].spec.id.as_str()).collect();
        names.dedup();
        (limits.on_round)(&format!("stage {stage}: {}", names.join(", ")), work);
        for (e, got) in round.iter().zip(source.fetch(&first, &round)) {
            match got {
                Ok((results, t)) => {
                    have[e.scene].extend(results);
                    seconds[e.scene] += t;
                }
                Err(why) => failed[e.scene] = Some(why),
            }
        }
        // This stage's report of every scene a live check reads.
        let mut run_of = vec![usize::MAX; first.len()];
        let wanted: Vec<usize> = (0..first.len()).filter(|&id| target[id] > 0).collect();
        let reports: Vec<Result<Report, String>> = wanted
            .par_iter()
            .map(|&id| {
                if let Some(why) = &failed[id] {
                    return Err(why.clone());
                }
                let scene = Scene { replicas: target[id], ..first[id].clone() };
                match crate::run::report_from_results(&scene, have[id][..target[id]].to_vec(), seconds_of(&have[id][..target[id]], &have[id], seconds[id])) {
                    Ok(o) => match (o.stopped, o.report) {
                        (Some(e), _) => Err(e.to_string()),
                        (None, Some(r)) => Ok(r),
                        (None, None) => Err("the run left no report".into()),
                    },
                    Err(e) => Err(e.to_string()),
                }
            })
            .collect();
        for (id, r) in wanted.into_iter().zip(reports) {
            run_of[id] = runs.reports.len();
            runs.reports.push(r);
        }
        let elapsed = start.elapsed().as_secs_f64();
        for (c, i) in live {
            let plan = &claims[c].checks[i];
            let ids: Vec<usize> = index[c][i].iter().map(|&id| run_of[id]).collect();
            let mut result = judge_check(&claims[c], i, &ids, &runs);
            let (measured, stderr) = deciding_value(&result);
            let check_seconds: f64 = result.runs.iter().map(|r| r.wall_seconds).sum();
            let state = &mut open[c][i];
            state.stages.push(stages::Stage { stage, replicas: result.runs.first().map_or(0, |r| r.replicas), measured, stderr, verdict: result.verdict, seconds: check_seconds });
            let decided = !matches!(result.verdict, Verdict::Inconclusive);
            let any_failed = index[c][i].iter().any(|&id| failed[id].is_some());
            if decided || stage == plan.cap || any_failed {
                state.done = true;
                result.decided_after_seconds = elapsed;
                if !decided {
                    result.undecided = Some(if any_failed { "a run failed (see its warnings)".into() } else { undecided_reason(&result, stage) });
                }
            }
            state.last = Some(result);
        }
        // A check whose readings the others have decided stops: more of it cannot
        // change a verdict (the claim's readings are judged as before).
        for (claim, states) in claims.iter().zip(open.iter_mut()) {
            for i in 0..states.len() {
                if !states[i].done && states[i].last.is_some() && moot(claim, i, states) {
                    states[i].done = true;
                    if let Some(r) = states[i].last.as_mut() {
                        r.undecided = Some(format!("not needed after stage {stage}: the other checks of its readings decide them"));
                        r.decided_after_seconds = elapsed;
                    }
                }
            }
        }
    }
    let elapsed = start.elapsed().as_secs_f64();
    let claims_out = claims
        .iter()
        .zip(open)
        .map(|(claim, states)| {
            let checks: Vec<CheckResult> = claim
                .checks
                .iter()
                .zip(states)
                .enumerate()
                .map(|(i, (plan, state))| {
                    let mut r = state.last.unwrap_or_else(|| judge_check(claim, i, &[], &runs));
                    if !state.done && matches!(plan.plan, Plan::Runs(_)) {
                        r.undecided = Some(format!("stopped by --max-seconds after stage {} of {}", state.stages.len(), plan.cap));
                        r.decided_after_seconds = elapsed;
                    }
                    r.stages = state.stages;
                    r
                })
                .collect();
            assemble(claim, checks)
        })
        .collect();
    let audit = Audit {
        budget,
        claims_dir: claims_dir.to_string(),
        wall_seconds: elapsed,
        threads: rayon::current_num_threads(),
        max_seconds: limits.max_seconds,
        stopped_by_clock,
        looks_rule: LOOKS_RULE.into(),
        claims: claims_out,
    };
    (audit, runs)
}

/// Whether more stages of open check `i` can no longer change any reading it
/// belongs to ([`judge_reading`]): each is settled by its decided checks — a
/// missing model, a control that did not pass (inconclusive whatever follows), or,
/// with every control passed, a contradicted check (`Verdict::all`: one
/// contradiction decides).
fn moot(claim: &Claim, i: usize, states: &[Open]) -> bool {
    // Check j's (control, verdict) once it is done; None while it runs on.
    let done = |j: usize| states[j].done.then(|| states[j].last.as_ref().map(|r| (r.control, r.verdict))).flatten();
    let is_control = |j: usize| states[j].last.as_ref().is_some_and(|r| r.control);
    let settled = |members: &[usize]| {
        let (mut controls_passed, mut contradicted) = (true, false);
        for &j in members.iter().filter(|&&j| j != i) {
            match done(j) {
                Some((_, Verdict::NotImplemented)) => return true,
                Some((true, v)) if v != Verdict::Supported => return true,
                Some((false, Verdict::Contradicted)) => contradicted = true,
                Some(_) => {}
                None => controls_passed &= !is_control(j),
            }
        }
        contradicted && controls_passed && !is_control(i)
    };
    let mut readings = claim.readings.iter().filter(|r| r.checks.contains(&i)).peekable();
    readings.peek().is_some() && readings.all(|r| settled(&r.checks))
}

/// The rule of [`stages`], as every report states it.
pub const LOOKS_RULE: &str = "sequential stages: each check is judged after each stage (replicas doubling) and stops once decided, or once the other checks of its readings decide them; the L looks of its full budget are paid for by Bonferroni's inequality, each look judged at k_L = Φ⁻¹(1 − Φ(−k)/L) standard errors (k_L = 3.51 for k = 3, L = 6; as a Student-t quantile of the error's degrees of freedom, 3.76 at 50, 4.47 at 15), so that all looks together decide wrongly no more often than one look at k";

/// The wall seconds of `part` of a scene's replicas: its share of the scene's
/// seconds so far (each replica is timed alone, so the share is by count).
fn seconds_of(part: &[ReplicaResult], all: &[ReplicaResult], seconds: f64) -> f64 {
    if all.is_empty() {
        0.0
    } else {
        seconds * part.len() as f64 / all.len() as f64
    }
}

/// The value a check shows for its stage: its least decided value (as a reading
/// shows it).
fn deciding_value(c: &CheckResult) -> (Option<f64>, Option<f64>) {
    c.values
        .iter()
        .min_by(|a, b| rank(a).partial_cmp(&rank(b)).unwrap_or(std::cmp::Ordering::Equal))
        .map_or((None, None), |v| (Some(v.value.mean).filter(|m| m.is_finite()), Some(v.value.stderr).filter(|s| s.is_finite())))
}

/// Why a check is undecided at its cap: a caveat, or the interval still straddling
/// the boundary, with the budget its error suggests.
fn undecided_reason(c: &CheckResult, stage: usize) -> String {
    let worst = c.values.iter().filter(|v| v.verdict == Verdict::Inconclusive).max_by(|a, b| {
        let need = |v: &JudgedValue| c.criterion_spec.gap(v.value.mean).and_then(|g| stages::budget_factor(g, v.value.stderr, stages::per_look_k(c.criterion_spec.k, c.looks, v.value.dof), c.criterion_spec.allowance)).unwrap_or(f64::INFINITY);
        need(a).partial_cmp(&need(b)).unwrap_or(std::cmp::Ordering::Equal)
    });
    let Some(v) = worst else { return format!("undecided at stage {stage}, its cap") };
    if let Some(why) = &v.value.caveat {
        return format!("undecided at stage {stage}, its cap: {why}");
    }
    match c.criterion_spec.gap(v.value.mean).map(|g| stages::budget_factor(g, v.value.stderr, stages::per_look_k(c.criterion_spec.k, c.looks, v.value.dof), c.criterion_spec.allowance)) {
        Some(Some(f)) => format!("undecided at stage {stage}, its cap: the interval still straddles the boundary; if the error falls as 1/√budget, deciding takes about {f:.1}× the replicas of stage {stage} (its stages list their seconds)"),
        _ => format!("undecided at stage {stage}, its cap: the value is within the allowance of the boundary, which no budget decides"),
    }
}

/// Judges check `i` of the claim from its runs (`ids` into `runs`, in plan order;
/// empty for a check that has not run).
fn judge_check(claim: &Claim, i: usize, ids: &[usize], runs: &Runs) -> CheckResult {
    let check = &claim.checks[i];
    let spec = &claim.spec.checks[check.spec];
    let base = CheckResult {
        what: spec.what.clone(),
        why: spec.why.clone(),
        readings: check.readings.clone(),
        reading_set: check.set.clone(),
        model: String::new(),
        measure: spec.measure.describe(),
        criterion: spec.criterion.describe_looks(check.looks),
        criterion_spec: spec.criterion.clone(),
        verdict: Verdict::NotImplemented,
        control: spec.control,
        missing_model: None,
        values: Vec::new(),
        runs: Vec::new(),
        stages: Vec::new(),
        cap: check.cap,
        looks: check.looks,
        undecided: None,
        decided_after_seconds: 0.0,
    };
    let points = match &check.plan {
        Plan::Runs(points) => points,
        Plan::NotImplemented(model) => return CheckResult { missing_model: Some(model.clone()), ..base },
    };
    if ids.is_empty() {
        return CheckResult { verdict: Verdict::Inconclusive, ..base };
    }
    let inputs: Vec<(String, Option<f64>, Option<&Report>)> = points.iter().zip(ids).map(|(p, &id)| (p.label.clone(), p.value, runs.report(id))).collect();
    let values: Vec<JudgedValue> = spec
        .measure
        .evaluate(&inputs)
        .into_iter()
        .map(|value| {
            let (verdict, slack) = spec.criterion.judge_looks(value.mean, value.stderr, value.dof, check.looks);
            // A value with a caveat (range not reached, extrapolated, error in
            // doubt) cannot decide.
            let verdict = if value.caveat.is_some() { Verdict::Inconclusive } else { verdict };
            JudgedValue { value, verdict, slack }
        })
        .collect();
    let summaries = points
        .iter()
        .zip(ids)
        .map(|(claim::Point { label, .. }, &id)| {
            let (particles, replicas, samples, collisions, wall_seconds, digest, warnings) = match &runs.reports[id] {
                Ok(r) => (r.particles, r.replicas, r.scene.sampling.samples, r.collisions, r.wall_seconds, r.digest.clone(), r.diagnostics.warnings.clone()),
                Err(e) => (0, 0, 0, 0, 0.0, String::new(), vec![format!("the run failed: {e}")]),
            };
            RunSummary { label: label.clone(), run: id, particles, replicas, samples, collisions, wall_seconds, digest, warnings }
        })
        .collect();
    let verdict = Verdict::all(values.iter().map(|v| v.verdict));
    let model = points.first().map(|p| describe_model(&p.scene)).unwrap_or_default();
    CheckResult { verdict, values, runs: summaries, model, ..base }
}

/// A claim's result from its judged checks: each reading's verdict, and the claim's.
fn assemble(claim: &Claim, checks: Vec<CheckResult>) -> ClaimResult {
    let wall_seconds = checks.iter().flat_map(|c| c.runs.iter().map(|r| (r.run, r.wall_seconds))).fold(Vec::<(usize, f64)>::new(), |mut acc, (k, t)| {
        if !acc.iter().any(|(j, _)| *j == k) {
            acc.push((k, t));
        }
        acc
    });
    let wall_seconds: f64 = wall_seconds.iter().map(|(_, t)| t).sum();
    let decided_after_seconds = checks.iter().map(|c| c.decided_after_seconds).fold(0.0, f64::max);
    let stages = checks.iter().map(|c| c.stages.len()).max().unwrap_or(0);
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
        decided_after_seconds,
        stages,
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
