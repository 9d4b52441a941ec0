//! The claim file schema (verification/claims/*.toml) and its expansion into the
//! scenes to run. Every key is checked as for scenes: unknown keys, bad values and
//! missing files are one-line errors naming the claim file and the key.

use super::measure::{Criterion, Measure};
use crate::error::InputError;
use crate::scene::{apply_override, Scene};
use crate::budget::Budget;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Models of the paper that this build does not implement yet: a claim that needs
/// one is reported as `not implemented`, never skipped.
pub const PLANNED_RULES: &[&str] = &[];
pub const PLANNED_FORCINGS: &[&str] = &[];

/// One published claim, as written in its file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClaimSpec {
    /// Short name used by `--only`: lower-case letters, digits and dashes.
    pub id: String,
    /// The item of PHYSICS.md §7.
    pub claim: u32,
    /// The paper's words.
    pub statement: String,
    /// Where in the paper (section, figure).
    pub source: String,
    #[serde(rename = "check")]
    pub checks: Vec<CheckSpec>,
    /// The models the claim's words admit. Without any, the claim has one reading,
    /// [`AS_WORDED`], made of every check.
    #[serde(default, rename = "reading")]
    pub readings: Option<Vec<ReadingSpec>>,
}

/// The name of the one reading of a claim file that declares none.
pub const AS_WORDED: &str = "as worded";

/// One reading of a claim: a model its words allow. Its checks are those that
/// name it in `readings` (every check that names none); `set` is applied to the
/// scenes of each of them (after the check's own overrides), so one check can be
/// judged under several conventions.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReadingSpec {
    pub name: String,
    /// What this reading takes the words to mean, and why it is admissible.
    pub why: String,
    #[serde(default)]
    pub set: Vec<String>,
}

/// One measurement that the claim needs, with its own criterion. A claim is
/// supported only when every check is.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CheckSpec {
    /// What is measured, in one line.
    pub what: String,
    /// A scene file (relative to the claim file) or an inline scene table.
    pub scene: SceneRef,
    /// Overrides applied to the scene (as `--set`).
    #[serde(default)]
    pub set: Vec<String>,
    #[serde(default)]
    pub sweep: Option<Sweep>,
    /// A second scene to compare with (`difference` without `reference`).
    #[serde(default)]
    pub baseline: Option<Baseline>,
    /// A control: a case where the answer is known, run to show that the check can
    /// pass. A control that does not pass makes each reading it belongs to
    /// inconclusive, never contradicted or supported.
    #[serde(default)]
    pub control: bool,
    /// The readings (by name) this check belongs to; every reading by default.
    #[serde(default)]
    pub readings: Option<Vec<String>>,
    pub measure: Measure,
    pub criterion: Criterion,
    /// Why this criterion says what the paper says, with the numbers' sources.
    pub why: String,
    /// Overrides (particles, replicas, sampling) of the first stage; stage s runs
    /// 2^(s−1) times its replicas ([`super::stages`]).
    pub first: Vec<String>,
    /// The number of stages of the full budget (default [`super::stages::FULL_STAGES`];
    /// the quick budget stops at [`super::stages::QUICK_STAGES`] or here, if fewer).
    #[serde(default)]
    pub stages: Option<usize>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum SceneRef {
    File(String),
    Inline(toml::Table),
}

/// The scene a check compares with, with its own overrides (the budget's apply too).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Baseline {
    pub scene: SceneRef,
    #[serde(default)]
    pub set: Vec<String>,
}

/// One scene key set to each value in turn. Point k runs with seed + k, so the
/// points are independent and a fit over them has honest errors.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    pub key: String,
    pub values: Vec<f64>,
}

/// A loaded claim: its spec, each check under each distinct set of reading
/// overrides with what to run, and its readings.
#[derive(Clone, Debug)]
pub struct Claim {
    pub file: PathBuf,
    pub spec: ClaimSpec,
    /// The judged checks, in file order (a check judged under two readings with
    /// different overrides appears twice, next to each other).
    pub checks: Vec<CheckPlan>,
    pub readings: Vec<Reading>,
}

/// One check of the claim file under one set of reading overrides.
#[derive(Clone, Debug)]
pub struct CheckPlan {
    /// Index into `ClaimSpec::checks`.
    pub spec: usize,
    /// The readings that judge it.
    pub readings: Vec<String>,
    /// The reading overrides applied to its scenes.
    pub set: Vec<String>,
    pub plan: Plan,
    /// The stages this budget may run, and the looks the rule pays for (the full
    /// budget's stages, whatever the budget: [`super::stages`]).
    pub cap: usize,
    pub looks: usize,
}

/// A reading and the judged checks (indices into `Claim::checks`) it consists of.
#[derive(Clone, Debug)]
pub struct Reading {
    pub name: String,
    pub why: String,
    pub checks: Vec<usize>,
}

#[derive(Clone, Debug)]
pub enum Plan {
    /// One scene per sweep point (one scene without a sweep), labelled, with its
    /// sweep value; the baseline, if any, comes last.
    Runs(Vec<Point>),
    /// The model this build lacks (a rule or a forcing kind).
    NotImplemented(String),
}

#[derive(Clone, Debug)]
pub struct Point {
    pub label: String,
    pub value: Option<f64>,
    pub scene: Scene,
}

/// Reads and validates every `*.toml` in `dir` (sorted by file name), expanded at
/// `budget`. Nothing runs until every file has passed.
pub fn load_dir(dir: &Path, budget: Budget) -> Result<Vec<Claim>, InputError> {
    let source = dir.display().to_string();
    let entries = std::fs::read_dir(dir).map_err(|e| InputError::new(&source, "", format!("cannot read the claims directory: {e}")))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(InputError::new(&source, "", "no claim files (*.toml) in this directory"));
    }
    let claims = files.iter().map(|f| load(f, budget)).collect::<Result<Vec<_>, _>>()?;
    for (k, c) in claims.iter().enumerate() {
        if let Some(other) = claims[..k].iter().find(|o| o.spec.id == c.spec.id) {
            return Err(InputError::new(
                c.file.display().to_string(),
                "id",
                format!("`{}` is also the id of {}", c.spec.id, other.file.display()),
            ));
        }
    }
    Ok(claims)
}

/// Lowers every check's cap to `most` stages (`--stages`), keeping the looks its
/// full budget pays for.
pub fn limit_stages(claims: &mut [Claim], most: Option<usize>) -> Result<(), InputError> {
    let Some(k) = most else { return Ok(()) };
    if !(1..=super::stages::MOST_STAGES).contains(&k) {
        return Err(InputError::new("--stages", k.to_string(), format!("a check runs 1 to {} stages", super::stages::MOST_STAGES)));
    }
    for plan in claims.iter_mut().flat_map(|c| c.checks.iter_mut()) {
        plan.cap = plan.cap.min(k);
    }
    Ok(())
}

/// The claims of `dir`, all validated, then those named by `only` (ids or numbers).
pub fn select(dir: &Path, budget: Budget, only: &[String]) -> Result<Vec<Claim>, InputError> {
    let all = load_dir(dir, budget)?;
    if only.is_empty() {
        return Ok(all);
    }
    for o in only {
        if !all.iter().any(|c| c.spec.id == *o || c.spec.claim.to_string() == *o) {
            let ids: Vec<&str> = all.iter().map(|c| c.spec.id.as_str()).collect();
            return Err(InputError::new("--only", o.as_str(), format!("no such claim; the claims are: {}", ids.join(", "))));
        }
    }
    Ok(all.into_iter().filter(|c| only.iter().any(|o| c.spec.id == *o || c.spec.claim.to_string() == *o)).collect())
}

/// Reads and validates one claim file.
pub fn load(file: &Path, budget: Budget) -> Result<Claim, InputError> {
    let source = file.display().to_string();
    let text = std::fs::read_to_string(file).map_err(|e| InputError::new(&source, "", format!("cannot read the claim file: {e}")))?;
    let table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        let line = e.span().map(|s| 1 + text.as_bytes()[..s.start.min(text.len())].iter().filter(|&&b| b == b'\n').count());
        InputError::new(&source, line.map(|l| format!("line {l}")).unwrap_or_default(), format!("TOML syntax error: {}", e.message()))
    })?;
    let spec: ClaimSpec = serde_path_to_error::deserialize(toml::Value::Table(table)).map_err(|e| {
        let key = e.path().to_string();
        InputError::new(&source, if key == "." { String::new() } else { key }, e.into_inner().message().to_string())
    })?;
    let bad = |key: &str, message: String| InputError::new(&source, key, message);
    if spec.id.is_empty() || !spec.id.chars().all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '-') {
        return Err(bad("id", format!("`{}`: use lower-case letters, digits and dashes", spec.id)));
    }
    if spec.claim == 0 {
        return Err(bad("claim", "the item number of PHYSICS.md §7 starts at 1".into()));
    }
    if spec.checks.iter().all(|c| c.control) {
        return Err(bad("check", "a claim needs at least one [[check]] that is not a control".into()));
    }
    let readings = reading_specs(&spec).map_err(|(k, m)| bad(&k, m))?;
    let base = file.parent().unwrap_or(Path::new("."));
    let mut checks: Vec<CheckPlan> = Vec::new();
    for (i, check) in spec.checks.iter().enumerate() {
        let key = |k: &str| format!("check[{i}].{k}");
        check.criterion.validate().map_err(|(k, m)| bad(&key(if k.is_empty() { "criterion".into() } else { format!("criterion.{k}") }.as_str()), m))?;
        let values: &[f64] = check.sweep.as_ref().map_or(&[], |s| &s.values);
        check.measure.validate(values, check.baseline.is_some()).map_err(|(k, m)| bad(&key(k), m))?;
        if let Some(n) = check.stages.filter(|n| !(1..=super::stages::MOST_STAGES).contains(n)) {
            return Err(bad(&key("stages"), format!("{n}: a check runs 1 to {} stages", super::stages::MOST_STAGES)));
        }
        if let Some(s) = &check.sweep {
            if s.values.is_empty() {
                return Err(bad(&key("sweep.values"), "a sweep needs at least one value".into()));
            }
            if let Some(v) = s.values.iter().find(|v| !v.is_finite()) {
                return Err(bad(&key("sweep.values"), format!("{v} is not a finite number")));
            }
            if (1..s.values.len()).any(|k| s.values[..k].contains(&s.values[k])) {
                return Err(bad(&key("sweep.values"), "the values must be distinct".into()));
            }
        }
        // One plan per distinct set of reading overrides, shared by the readings
        // that apply the same overrides.
        for r in readings.iter().filter(|r| check.readings.as_ref().is_none_or(|names| names.contains(&r.name))) {
            // A reading cannot set what the check sets, sweeps or budgets: one of the
            // two would silently win.
            let key_of = |o: &String| o.split_once('=').map(|(k, _)| k.trim().to_string()).unwrap_or_default();
            if let Some(s) = &check.sweep {
                if let Some(o) = r.set.iter().find(|o| key_of(o) == s.key) {
                    return Err(bad(&key("sweep.key"), format!("reading `{}` sets `{o}`, which this check sweeps", r.name)));
                }
            }
            let own = check.set.iter().chain(check.baseline.iter().flat_map(|b| &b.set)).chain(&check.first);
            if let Some(o) = own.map(key_of).find(|k| r.set.iter().any(|x| key_of(x) == *k)) {
                return Err(bad(&key("set"), format!("reading `{}` sets `{o}`, which this check (its set, baseline or first stage) sets too", r.name)));
            }
            match checks.iter_mut().find(|c| c.spec == i && c.set == r.set) {
                Some(c) => c.readings.push(r.name.clone()),
                None => {
                    let plan = plan(check, i, &r.set, base, &source)?;
                    let looks = check.stages.unwrap_or(super::stages::FULL_STAGES);
                    let cap = super::stages::cap(budget, looks);
                    checks.push(CheckPlan { spec: i, readings: vec![r.name.clone()], set: r.set.clone(), plan, cap, looks });
                }
            }
        }
    }
    let readings = readings
        .into_iter()
        .map(|r| Reading { checks: (0..checks.len()).filter(|&k| checks[k].readings.contains(&r.name)).collect(), name: r.name, why: r.why })
        .collect();
    Ok(Claim { file: file.to_path_buf(), spec, checks, readings })
}

/// The claim's readings, validated against its checks: named, distinct, each with
/// a check that is not a control; every reading a check names exists.
fn reading_specs(spec: &ClaimSpec) -> Result<Vec<ReadingSpec>, (String, String)> {
    let readings = match &spec.readings {
        None => {
            if let Some(i) = spec.checks.iter().position(|c| c.readings.is_some()) {
                return Err((format!("check[{i}].readings"), "the claim file declares no [[reading]]".into()));
            }
            return Ok(vec![ReadingSpec { name: AS_WORDED.into(), why: String::new(), set: Vec::new() }]);
        }
        Some(r) if r.is_empty() => return Err(("reading".into(), "an empty list: declare at least one [[reading]] or none".into())),
        Some(r) => r.clone(),
    };
    for (k, r) in readings.iter().enumerate() {
        if r.name.trim().is_empty() {
            return Err((format!("reading[{k}].name"), "a reading needs a name".into()));
        }
        if readings[..k].iter().any(|o| o.name == r.name) {
            return Err((format!("reading[{k}].name"), format!("`{}` names two readings", r.name)));
        }
        if r.why.trim().is_empty() {
            return Err((format!("reading[{k}].why"), "say what this reading takes the words to mean".into()));
        }
    }
    for (i, c) in spec.checks.iter().enumerate() {
        let Some(names) = &c.readings else { continue };
        if names.is_empty() {
            return Err((format!("check[{i}].readings"), "an empty list: name at least one reading, or omit the key for every reading".into()));
        }
        if let Some(n) = names.iter().find(|n| !readings.iter().any(|r| r.name == **n)) {
            let all: Vec<&str> = readings.iter().map(|r| r.name.as_str()).collect();
            return Err((format!("check[{i}].readings"), format!("no reading `{n}`; the readings are: {}", all.join(", "))));
        }
    }
    for (k, r) in readings.iter().enumerate() {
        let own = |c: &CheckSpec| c.readings.as_ref().is_none_or(|n| n.contains(&r.name));
        if !spec.checks.iter().any(|c| own(c) && !c.control) {
            return Err((format!("reading[{k}]"), format!("reading `{}` has no check that is not a control", r.name)));
        }
    }
    Ok(readings)
}

/// The scenes of one check at its first stage: the scene with its overrides, the
/// reading's, the first stage's, then each sweep value and its seed offset; then the
/// baseline, seeded after the sweep.
fn plan(check: &CheckSpec, i: usize, reading_set: &[String], base: &Path, source: &str) -> Result<Plan, InputError> {
    let budget_overrides = &check.first;
    let (table, scene_source, scene_base) = scene_table(&check.scene, &format!("check[{i}].scene"), base, source)?;
    let mut table = table;
    for o in check.set.iter().chain(reading_set).chain(budget_overrides) {
        apply_override(&mut table, o).map_err(|e| InputError::new(source, format!("check[{i}]"), e.to_string()))?;
    }
    if let Some(model) = planned_model(&table) {
        return Ok(Plan::NotImplemented(model));
    }
    let values: Vec<Option<f64>> = match &check.sweep {
        Some(s) => s.values.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut runs = Vec::new();
    for (k, value) in values.into_iter().enumerate() {
        let mut t = table.clone();
        let label = match (value, &check.sweep) {
            (Some(v), Some(s)) => {
                apply_override(&mut t, &format!("{}={}", s.key, toml_number(v)))
                    .map_err(|e| InputError::new(source, format!("check[{i}].sweep.key"), e.to_string()))?;
                format!("{} = {}", s.key, v)
            }
            _ => "—".to_string(),
        };
        let mut scene = Scene::from_table(t, &scene_source, &scene_base)?;
        scene.seed = scene.seed.wrapping_add(k as u64);
        check.measure.validate_for(&scene).map_err(|(key, m)| InputError::new(source, format!("check[{i}].{key}"), m))?;
        runs.push(Point { label, value, scene });
    }
    if let Some(b) = &check.baseline {
        let (mut t, b_source, b_base) = scene_table(&b.scene, &format!("check[{i}].baseline.scene"), base, source)?;
        for o in b.set.iter().chain(reading_set).chain(budget_overrides) {
            apply_override(&mut t, o).map_err(|e| InputError::new(source, format!("check[{i}].baseline"), e.to_string()))?;
        }
        if let Some(model) = planned_model(&t) {
            return Ok(Plan::NotImplemented(model));
        }
        let mut scene = Scene::from_table(t, &b_source, &b_base)?;
        scene.seed = scene.seed.wrapping_add(runs.len() as u64);
        check.measure.validate_for(&scene).map_err(|(key, m)| InputError::new(source, format!("check[{i}].baseline.{key}"), m))?;
        runs.push(Point { label: super::measure::BASELINE.into(), value: None, scene });
    }
    Ok(Plan::Runs(runs))
}

/// The scene table of a check (read from its file, or inline), the name to give it
/// in errors, and the directory its own files are relative to.
fn scene_table(scene: &SceneRef, key: &str, base: &Path, source: &str) -> Result<(toml::Table, String, PathBuf), InputError> {
    match scene {
        SceneRef::Inline(t) => Ok((t.clone(), format!("{source} {key}"), base.to_path_buf())),
        SceneRef::File(f) => {
            let path = base.join(f);
            let text = std::fs::read_to_string(&path)
                .map_err(|e| InputError::new(source, key, format!("cannot read the scene file {}: {e}", path.display())))?;
            let t: toml::Table = text
                .parse()
                .map_err(|e: toml::de::Error| InputError::new(path.display().to_string(), "", format!("TOML syntax error: {}", e.message())))?;
            let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
            Ok((t, format!("{source} {key} ({})", path.display()), dir))
        }
    }
}

/// The planned model a scene table names, if any.
fn planned_model(table: &toml::Table) -> Option<String> {
    let named = |section: &str, tag: &str| table.get(section).and_then(|s| s.get(tag)).and_then(|v| v.as_str()).map(str::to_string);
    if let Some(rule) = named("collision", "rule").filter(|r| PLANNED_RULES.contains(&r.as_str())) {
        return Some(format!("collision rule `{rule}`"));
    }
    named("forcing", "kind").filter(|k| PLANNED_FORCINGS.contains(&k.as_str())).map(|k| format!("forcing `{k}`"))
}

/// A sweep value as a TOML number literal.
fn toml_number(v: f64) -> String {
    // Integral values are written as integers, so that integer keys (particles) can
    // be swept too; float keys accept integers.
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else {
        format!("{v:?}")
    }
}
