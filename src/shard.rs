//! Sharded jobs: a command's scenes cut into work units — one replica of one scene,
//! keyed by (scene hash, seed, replica, point) — dealt to N shards, each run as its
//! own process (a Slurm array task, a GNU parallel job), and merged into exactly the
//! result of one process.
//!
//! granular does not schedule: `--shard K/N` runs shard K's units and writes one part
//! file; `granular merge` checks that the parts belong to one job of this build,
//! overlap nowhere and miss nothing, rebuilds every scene's report from the units'
//! results ([`crate::run::report_from_results`]) and hands the reports to the
//! command. A unit draws the stream of (seed, replica) whichever shard runs it, so
//! the merged report has the single process's digests, observables, errors and
//! histograms; only wall times differ (the merged report gives the sum over shards).
//!
//! Part file layout (integers little-endian), framed as a checkpoint
//! (`checkpoint_file::frame`):
//!
//! ```text
//! "granular part\n"           magic, 14 bytes
//! u64 header length, header   JSON: format, stream and crate versions, job, shard, scene keys, units, wall times
//! u64 states length, states   bincode of Vec<UnitState>: each unit's record, counters, digest and stop (f64 as raw bits: exact)
//! u64 FNV-1a 64 of every byte before it
//! ```

use crate::engine::checkpoint::Fnv;
use crate::error::InputError;
use crate::run::{self, Progress};
use crate::scene::{ForcingSpec, Scene};
use crate::budget::Budget;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

const MAGIC: &[u8; 14] = b"granular part\n";

/// Version of the part file layout.
pub const FORMAT: u32 = 3;

/// Shard K of N (K = 0 … N − 1, as Slurm's `$SLURM_ARRAY_TASK_ID` with `--array=0-(N−1)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("`{text}`: expected K/N with 0 ≤ K < N ≤ 100000, e.g. 0/4 (K counts from 0, as $SLURM_ARRAY_TASK_ID with --array=0-3)");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if count == 0 || count > 100_000 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The part file of this shard in `dir`.
    pub fn file(&self, dir: &Path) -> PathBuf {
        dir.join(format!("part-{:05}-of-{:05}.granular", self.index, self.count))
    }
}

/// What a sharded job is: the command and the inputs its scenes come from. Parts of
/// one job have equal `Job`s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Job {
    /// `granular run`: one scene.
    Run { scene: StoredScene },
    /// `granular audit`: the claims of `claims_dir` (absolute) selected by `only`, at
    /// `budget`; `claims` is a hash of the selected claim files' text, so that parts
    /// of edited claim files are refused.
    Audit { claims_dir: PathBuf, given: String, budget: Budget, only: Vec<String>, claims: String, stages: Option<usize> },
    /// `granular plot --sweep`: labelled scenes and the figures' title.
    Sweep { title: String, labels: Vec<String>, scenes: Vec<StoredScene> },
    /// `granular converge`: the scene, the observable, the rungs and the ladder.
    Converge { scene: StoredScene, observable: String, rungs: usize, ladder: String },
    /// `granular report`: round `round` of the study `which` at `budget` (a study
    /// whose scenes depend on earlier results runs in rounds: `studies::lab`).
    Report { which: String, budget: Budget, round: usize },
}

/// A scene with the directory its own files (μ tables) are relative to, which a
/// scene's serialisation leaves out.
#[derive(Clone, Debug, PartialEq)]
pub struct StoredScene(pub Scene);

impl Serialize for StoredScene {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        // Absolute, so that a merge run from another directory finds the files.
        let base = std::fs::canonicalize(&self.0.base_dir).unwrap_or_else(|_| self.0.base_dir.clone());
        (&self.0, base.display().to_string()).serialize(s)
    }
}

impl<'de> Deserialize<'de> for StoredScene {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (mut scene, base): (Scene, String) = Deserialize::deserialize(d)?;
        scene.base_dir = base.into();
        Ok(StoredScene(scene))
    }
}

impl Job {
    /// What makes two parts belong to one job: the command and its inputs, without
    /// the paths they were read from (the machines of a cluster may mount the
    /// project elsewhere; the scene keys and the claims hash carry the contents).
    pub fn identity(&self) -> serde_json::Value {
        match self {
            Job::Run { scene } => serde_json::json!({ "run": scene.0 }),
            Job::Audit { budget, only, claims, stages, .. } => {
                let mut only = only.clone();
                only.sort();
                only.dedup();
                serde_json::json!({ "audit": { "budget": budget, "only": only, "claims": claims, "stages": stages } })
            }
            Job::Sweep { title, labels, scenes } => {
                serde_json::json!({ "sweep": { "title": title, "labels": labels, "scenes": scenes.iter().map(|s| &s.0).collect::<Vec<_>>() } })
            }
            Job::Converge { scene, observable, rungs, ladder } => {
                serde_json::json!({ "converge": { "scene": scene.0, "observable": observable, "rungs": rungs, "ladder": ladder } })
            }
            Job::Report { which, budget, round } => serde_json::json!({ "report": { "which": which, "budget": budget, "round": round } }),
        }
    }

    /// One line naming the job in errors.
    pub fn describe(&self) -> String {
        match self {
            Job::Run { scene } => format!("run of {:?}", scene.0.name),
            Job::Audit { claims_dir, budget, only, stages, .. } => {
                let only = if only.is_empty() { String::new() } else { format!(" --only {}", only.join(" --only ")) };
                let stages = stages.map(|k| format!(" --stages {k}")).unwrap_or_default();
                format!("audit --budget {}{only}{stages} of {}", budget.name(), claims_dir.display())
            }
            Job::Sweep { title, .. } => format!("plot --sweep of {title}"),
            Job::Converge { scene, observable, ladder, .. } => format!("converge --observable {observable} --ladder {ladder} of {:?}", scene.0.name),
            Job::Report { which, budget, round } => format!("report {which} --budget {}, round {round}", budget.name()),
        }
    }
}

/// A scene of the job as part files name it: a hash of the scene as run (overrides
/// applied, and the contents of a μ table it reads; not the directory it was read
/// from, which may differ between the machines of a cluster), its seed, replica
/// count and name.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct SceneKey {
    pub hash: String,
    pub seed: u64,
    pub replicas: usize,
    pub name: String,
}

impl SceneKey {
    pub fn of(scene: &Scene) -> Self {
        let mut h = Fnv::new();
        h.bytes(serde_json::to_string(scene).expect("scenes serialise").as_bytes());
        // A tabulated μ(α) is named by its file: its contents are part of the scene.
        if let crate::scene::CollisionSpec::Random { mu: crate::scene::MuSpec::Table { file }, .. } = &scene.collision {
            h.bytes(&std::fs::read(scene.base_dir.join(file)).unwrap_or_default());
        }
        SceneKey { hash: format!("{:016x}", h.0), seed: scene.seed, replicas: scene.replicas, name: scene.name.clone() }
    }
}

/// One unit: replica `replica` of the job's scene `point`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Unit {
    pub point: usize,
    pub replica: usize,
}

/// The expected cost of one replica of a scene, in particle updates weighted by
/// the model's cost per collision (benches/collisions.rs: multiplicative driving
/// 1 + 1.3·(0.02/step) × white noise, the sweeps costing in proportion to 1/step;
/// spins about 1.2×): what the deal balances.
pub fn unit_cost(scene: &Scene) -> f64 {
    let per_particle = scene.collisions_per_particle();
    let model = match scene.forcing {
        ForcingSpec::Multiplicative { step, .. } => 1.0 + 1.3 * 0.02 / step,
        _ if scene.collision.has_spin() => 1.2,
        _ => 1.0,
    };
    scene.particles as f64 * per_particle * model
}

/// Every unit of the job with the shard it is dealt to: longest first to the
/// least-loaded shard (ties: lower unit, lower shard), so the loads are as even as
/// the units allow and the deal depends only on the scenes and N.
pub fn deal(scenes: &[Scene], count: usize) -> Vec<(Unit, usize)> {
    let mut units: Vec<(Unit, f64)> =
        scenes.iter().enumerate().flat_map(|(point, s)| (0..s.replicas).map(move |replica| (Unit { point, replica }, unit_cost(s)))).collect();
    units.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    // The least-loaded shard, lowest index first: a min-heap of (load, shard). Loads
    // are finite and ≥ 0, so their bit patterns order as the values do.
    let mut heap: std::collections::BinaryHeap<std::cmp::Reverse<(u64, usize)>> = (0..count).map(|k| std::cmp::Reverse((0f64.to_bits(), k))).collect();
    let mut dealt: Vec<(Unit, usize)> = units
        .into_iter()
        .map(|(u, cost)| {
            let std::cmp::Reverse((load, k)) = heap.pop().expect("at least one shard");
            heap.push(std::cmp::Reverse(((f64::from_bits(load) + cost).to_bits(), k)));
            (u, k)
        })
        .collect();
    dealt.sort();
    dealt
}

/// The units of `shard`, in unit order.
pub fn units_of(scenes: &[Scene], shard: Shard) -> Vec<Unit> {
    deal(scenes, shard.count).into_iter().filter(|&(_, k)| k == shard.index).map(|(u, _)| u).collect()
}

/// What one unit left: its replica's result (record, counters, digest, and why it
/// stopped early if it did; not the particles, which the report does not need).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct UnitState {
    pub unit: Unit,
    pub result: run::ReplicaResult,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Header {
    pub format: u32,
    pub stream_version: u32,
    pub crate_version: String,
    pub job: Job,
    pub shard: Shard,
    /// Every scene of the job (not only this shard's), by point.
    pub scenes: Vec<SceneKey>,
    /// The units this part holds.
    pub units: Vec<Unit>,
    /// This shard's wall time on each scene (0 where it ran none of its units).
    pub wall_seconds: Vec<f64>,
    /// The shard's elapsed time.
    pub elapsed_seconds: f64,
}

/// One shard's results.
#[derive(Clone, Debug)]
pub struct Part {
    pub header: Header,
    pub states: Vec<UnitState>,
}

/// Runs shard `shard`'s units of `scenes` (scenes in parallel, and their replicas)
/// and returns its part. `progress` as for a run.
pub fn run_shard(job: Job, scenes: &[Scene], shard: Shard, progress: Progress<'_>) -> Result<Part, InputError> {
    let start = Instant::now();
    let units = units_of(scenes, shard);
    let per_scene: Vec<(usize, Vec<usize>)> = (0..scenes.len())
        .map(|p| (p, units.iter().filter(|u| u.point == p).map(|u| u.replica).collect::<Vec<_>>()))
        .filter(|(_, r)| !r.is_empty())
        .collect();
    // (point, wall seconds, the units' states) of each scene this shard runs.
    type SceneShare = (usize, f64, Vec<UnitState>);
    let results: Vec<Result<SceneShare, InputError>> = per_scene
        .par_iter()
        .map(|(point, replicas)| {
            let start = Instant::now();
            let states = run::run_replicas(&scenes[*point], replicas, progress)?;
            let states = states.into_iter().map(|r| UnitState { unit: Unit { point: *point, replica: r.replica }, result: r }).collect();
            Ok((*point, start.elapsed().as_secs_f64(), states))
        })
        .collect();
    let results = results.into_iter().collect::<Result<Vec<_>, _>>()?;
    let mut wall_seconds = vec![0.0; scenes.len()];
    let mut states = Vec::new();
    for (point, wall, s) in results {
        wall_seconds[point] = wall;
        states.extend(s);
    }
    let header = Header {
        format: FORMAT,
        stream_version: crate::rng::STREAM_VERSION,
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        job,
        shard,
        scenes: scenes.iter().map(SceneKey::of).collect(),
        units,
        wall_seconds,
        elapsed_seconds: start.elapsed().as_secs_f64(),
    };
    Ok(Part { header, states })
}

impl Part {
    /// This part's file in `dir`: named after its shard, and its round for a report.
    pub fn file_in(&self, dir: &Path) -> PathBuf {
        let Shard { index, count } = self.header.shard;
        match self.header.job {
            Job::Report { round, .. } => dir.join(format!("part-round-{round:03}-{index:05}-of-{count:05}.granular")),
            _ => self.header.shard.file(dir),
        }
    }

    /// Whether the parts hold every unit of their job's scenes (the parts of one
    /// job of this build; `merge_read` says what is wrong otherwise).
    pub fn complete(parts: &[(String, Part)]) -> bool {
        let Some((_, first)) = parts.first() else { return false };
        let mut held: Vec<Vec<bool>> = first.header.scenes.iter().map(|k| vec![false; k.replicas]).collect();
        for (_, p) in parts {
            for u in &p.header.units {
                if let Some(x) = held.get_mut(u.point).and_then(|v| v.get_mut(u.replica)) {
                    *x = true;
                }
            }
        }
        held.iter().flatten().all(|x| *x)
    }

    pub fn to_bytes(&self) -> Vec<u8> {
        let header = serde_json::to_vec(&self.header).expect("a header serialises");
        let states = bincode::serialize(&self.states).expect("unit states serialise");
        crate::checkpoint_file::frame(MAGIC, &header, &states)
    }

    /// Parses a part file; `source` names it in errors.
    pub fn from_bytes(bytes: &[u8], source: &str) -> Result<Self, InputError> {
        let bad = |why: String| InputError::new(source, "", why);
        let (header, states) = crate::checkpoint_file::unframe(bytes, MAGIC, source, "part file", "rerun its shard")?;
        let header: Header = serde_json::from_slice(header).map_err(|e| bad(format!("unreadable header: {e}")))?;
        if header.format != FORMAT || header.stream_version != crate::rng::STREAM_VERSION || header.crate_version != env!("CARGO_PKG_VERSION") {
            return Err(bad(format!(
                "written by another build (part format {}, random-stream version {}, granular {}; this build: {FORMAT}, {}, {}): rerun its shard with this build",
                header.format,
                header.stream_version,
                header.crate_version,
                crate::rng::STREAM_VERSION,
                env!("CARGO_PKG_VERSION")
            )));
        }
        let states: Vec<UnitState> = bincode::deserialize(states).map_err(|e| bad(format!("unreadable unit states: {e}")))?;
        let listed: Vec<Unit> = states.iter().map(|s| s.unit).collect();
        let consistent = listed == header.units
            && header.wall_seconds.len() == header.scenes.len()
            && states.iter().all(|s| s.result.replica == s.unit.replica)
            && header.scenes.iter().all(|k| k.replicas <= crate::scene::MAX_REPLICAS)
            && header.units.iter().all(|u| u.point < header.scenes.len() && u.replica < header.scenes[u.point].replicas);
        if !consistent {
            return Err(bad("the unit states do not match the header's unit list".into()));
        }
        Ok(Part { header, states })
    }

    pub fn read(path: &Path) -> Result<Self, InputError> {
        let source = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| InputError::new(&source, "", format!("cannot read the part file: {e}")))?;
        Self::from_bytes(&bytes, &source)
    }

    /// Writes the part atomically (a temporary and a rename).
    pub fn write(&self, path: &Path) -> Result<(), InputError> {
        crate::output::write_atomic(path, &self.to_bytes())
            .map_err(|e| InputError::new(path.display().to_string(), "", format!("cannot write the part file: {e}")))
    }
}

/// The part files named on the command line: files as given, directories by their
/// `part-*.granular` files (sorted).
pub fn part_files(args: &[PathBuf]) -> Result<Vec<PathBuf>, InputError> {
    let mut files = Vec::new();
    for a in args {
        if a.is_dir() {
            let entries = std::fs::read_dir(a).map_err(|e| InputError::new(a.display().to_string(), "", format!("cannot read the directory: {e}")))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("part-") && n.ends_with(".granular")))
                .collect();
            if found.is_empty() {
                return Err(InputError::new(a.display().to_string(), "", "no part files (part-*.granular) in this directory"));
            }
            found.sort();
            files.extend(found);
        } else {
            files.push(a.clone());
        }
    }
    if files.is_empty() {
        return Err(InputError::new("merge", "", "no part files given"));
    }
    Ok(files)
}

/// The part files in `dir` (`part-*.granular`, sorted; none if `dir` does not exist).
pub fn parts_in(dir: &Path) -> Result<Vec<PathBuf>, InputError> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(Vec::new()) };
    let mut found: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("part-") && n.ends_with(".granular")))
        .collect();
    found.sort();
    Ok(found)
}

/// The parts of one sharded report (study `which` at `budget`) by round, rounds
/// 0 … m − 1 each non-empty. Errors name a part of another job, or a missing round.
pub fn report_rounds(parts: Vec<(String, Part)>, which: &str, budget: Budget) -> Result<Vec<Vec<(String, Part)>>, InputError> {
    let mut rounds: Vec<Vec<(String, Part)>> = Vec::new();
    for (name, part) in parts {
        let round = match &part.header.job {
            Job::Report { which: w, budget: b, round } if w == which && *b == budget => *round,
            other => {
                return Err(InputError::new(
                    name.as_str(),
                    "",
                    format!("a part of another job ({}), not of report {which} --budget {}: give each job a directory of its own", other.describe(), budget.name()),
                ))
            }
        };
        if rounds.len() <= round {
            rounds.resize_with(round + 1, Vec::new);
        }
        rounds[round].push((name, part));
    }
    if let Some(r) = rounds.iter().position(|x| x.is_empty()) {
        return Err(InputError::new("merge", "", format!("no part of round {r} of report {which}, but parts of round {}: rerun round {r}'s shards", rounds.len() - 1)));
    }
    Ok(rounds)
}

/// A merged job: its description and, for each scene, its final replica states
/// (in replica order) and the summed wall time, or the reason it failed.
pub struct Merged {
    pub job: Job,
    pub scenes: Vec<SceneKey>,
    pub states: Vec<Vec<run::ReplicaResult>>,
    pub wall_seconds: Vec<f64>,
    /// The sum of the shards' elapsed times.
    pub elapsed_seconds: f64,
}

/// Reads the parts and checks that they make one whole job of this build: the
/// same job and scenes, no unit twice, none missing. Errors name the files.
pub fn merge_parts(files: &[PathBuf]) -> Result<Merged, InputError> {
    merge_read(read_parts(files)?)
}

/// Reads part files, each with its name.
pub fn read_parts(files: &[PathBuf]) -> Result<Vec<(String, Part)>, InputError> {
    files.iter().map(|f| Part::read(f).map(|p| (f.display().to_string(), p))).collect()
}

/// As [`merge_parts`], of parts already read (at least one).
pub fn merge_read(parts: Vec<(String, Part)>) -> Result<Merged, InputError> {
    let (first_name, first) = &parts[0];
    for (name, p) in &parts[1..] {
        if p.header.job.identity() != first.header.job.identity() || p.header.scenes != first.header.scenes {
            return Err(InputError::new(
                "merge",
                "",
                format!("{name} is a part of another job ({}) than {first_name} ({})", p.header.job.describe(), first.header.job.describe()),
            ));
        }
    }
    let scenes = first.header.scenes.clone();
    let mut owner: Vec<Vec<Option<(usize, UnitState)>>> = scenes.iter().map(|s| vec![None; s.replicas]).collect();
    let mut wall_seconds = vec![0.0; scenes.len()];
    for (k, (name, p)) in parts.iter().enumerate() {
        for (w, x) in wall_seconds.iter_mut().zip(&p.header.wall_seconds) {
            *w += x;
        }
        for s in &p.states {
            let slot = owner
                .get_mut(s.unit.point)
                .and_then(|v| v.get_mut(s.unit.replica))
                .ok_or_else(|| InputError::new(name.as_str(), "", format!("unit (point {}, replica {}) is not in the job", s.unit.point, s.unit.replica)))?;
            if let Some((other, _)) = slot {
                return Err(InputError::new(
                    "merge",
                    "",
                    format!(
                        "overlapping parts: {name} and {} both hold replica {} of scene {} ({:?}); merge the parts of one sharding",
                        parts[*other].0, s.unit.replica, s.unit.point, scenes[s.unit.point].name
                    ),
                ));
            }
            *slot = Some((k, s.clone()));
        }
    }
    let missing: Vec<String> = owner
        .iter()
        .enumerate()
        .filter_map(|(point, v)| {
            let r: Vec<String> = v.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(r, _)| r.to_string()).collect();
            (!r.is_empty()).then(|| format!("scene {point} ({:?}) replicas {}", scenes[point].name, r.join(", ")))
        })
        .collect();
    if !missing.is_empty() {
        let have: Vec<String> = parts.iter().map(|(_, p)| p.header.shard.to_string()).collect();
        let count = first.header.shard.count;
        let rerun = if parts.iter().all(|(_, p)| p.header.shard.count == count) {
            let absent: Vec<String> = (0..count).filter(|k| !parts.iter().any(|(_, p)| p.header.shard.index == *k)).map(|k| format!("--shard {k}/{count}")).collect();
            format!("rerun {}", absent.join(", "))
        } else {
            "rerun the missing shards".to_string()
        };
        return Err(InputError::new(
            "merge",
            "",
            format!("missing units: {}; the parts given are shards {} of the job: {rerun}", missing.join("; "), have.join(", ")),
        ));
    }
    let states = owner.into_iter().map(|v| v.into_iter().flatten().map(|(_, u)| u.result).collect()).collect();
    let elapsed_seconds = parts.iter().map(|(_, p)| p.header.elapsed_seconds).sum();
    Ok(Merged { job: first.header.job.clone(), scenes, states, wall_seconds, elapsed_seconds })
}

impl Merged {
    /// Checks that `scenes` (rebuilt from the job's inputs) are the scenes the parts
    /// ran, and returns each one's outcome (its report and, if a replica stopped
    /// early, the stop one process reports), in order.
    pub fn outcomes(self, scenes: &[Scene]) -> Result<Vec<run::Outcome>, InputError> {
        self.check_scenes(scenes)?;
        scenes
            .par_iter()
            .zip(self.states.into_par_iter())
            .zip(self.wall_seconds.into_par_iter())
            .map(|((scene, results), wall)| run::report_from_results(scene, results, wall))
            .collect()
    }

    /// Whether the parts ran exactly `scenes` (the job's inputs, as they are now).
    pub fn check_scenes(&self, scenes: &[Scene]) -> Result<(), InputError> {
        let keys: Vec<SceneKey> = scenes.iter().map(SceneKey::of).collect();
        if keys != self.scenes {
            let k = keys.iter().zip(&self.scenes).position(|(a, b)| a != b).unwrap_or(keys.len().min(self.scenes.len()));
            return Err(InputError::new(
                "merge",
                "",
                format!(
                    "the job's inputs changed since its parts were written (scene {k} differs: {} scenes now, {} in the parts); rerun the shards",
                    keys.len(),
                    self.scenes.len()
                ),
            ));
        }
        Ok(())
    }

    /// As [`Merged::outcomes`], each as `run::try_run` gives it: the report, or the
    /// stop as an error.
    pub fn reports(self, scenes: &[Scene]) -> Result<Vec<Result<crate::report::Report, InputError>>, InputError> {
        Ok(self
            .outcomes(scenes)?
            .into_iter()
            .map(|o| match o.stopped {
                Some(e) => Err(e),
                None => Ok(o.report.expect("a run that did not stop has a report")),
            })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(particles: usize, replicas: usize) -> Scene {
        let text = format!(
            "dimension = 2\nparticles = {particles}\nreplicas = {replicas}\n[collision]\nrule = \"constant\"\nalpha = 0.8\n[forcing]\nkind = \"white-noise\"\nstrength = 1.0\n[sampling]\nwarmup = 1.0\nsamples = 10\n"
        );
        Scene::parse(&text, "shard test", &[]).expect("a valid scene")
    }

    #[test]
    fn shard_syntax() {
        assert_eq!("3/4".parse::<Shard>(), Ok(Shard { index: 3, count: 4 }));
        for bad in ["4/4", "0/0", "-1/4", "1", "a/b", "1/4/5", ""] {
            assert!(bad.parse::<Shard>().is_err(), "{bad}");
        }
    }

    /// Every unit is dealt exactly once, deterministically, and the loads are as
    /// even as longest-first allows (within the largest unit).
    #[test]
    fn deal_is_a_partition_and_balanced() {
        let scenes = vec![scene(1000, 5), scene(4000, 2), scene(200, 7)];
        for n in 1..=6 {
            let d = deal(&scenes, n);
            assert_eq!(d, deal(&scenes, n));
            assert_eq!(d.len(), 14);
            let mut load = vec![0.0; n];
            for (u, k) in &d {
                load[*k] += unit_cost(&scenes[u.point]);
            }
            let largest = scenes.iter().map(unit_cost).fold(0.0, f64::max);
            let (lo, hi) = (load.iter().cloned().fold(f64::MAX, f64::min), load.iter().cloned().fold(0.0, f64::max));
            assert!(hi - lo <= largest, "n = {n}: loads {load:?}");
            let all: usize = (0..n).map(|k| units_of(&scenes, Shard { index: k, count: n }).len()).sum();
            assert_eq!(all, 14);
        }
    }
}
