//! `granular merge`: the parts of a sharded job into the result one process would
//! have produced (`granular::shard`), printed and written as that command would.

use super::thread_pool;
use granular::audit;
use granular::shard::{self, Job, StoredScene};
use granular::studies::{self, lab, lab::Lab, Budget};
use granular::{converge, InputError};
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Part files, or directories of part files (part-*.granular).
    #[arg(required = true, value_name = "PART_OR_DIR")]
    parts: Vec<PathBuf>,
    /// Print the JSON the command prints with --json.
    #[arg(long)]
    json: bool,
    /// Where the command's files go: report.json and summary.txt of a run (none by
    /// default), audit.md, audit.json and figures/ of an audit (default as for
    /// `granular audit`), the figures of a sweep (required).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
}

pub fn execute(a: MergeArgs) -> Result<(), InputError> {
    let start = Instant::now();
    let files = shard::part_files(&a.parts)?;
    let parts = shard::read_parts(&files)?;
    let pool = thread_pool(a.threads)?;
    if let Job::Report { which, budget, .. } = &parts[0].1.header.job {
        let (which, budget) = (which.clone(), *budget);
        return pool.install(|| merge_report(parts, &which, budget, a.out.unwrap_or_else(|| PathBuf::from("verification/reports"))));
    }
    let merged = shard::merge_read(parts)?;
    match merged.job.clone() {
        Job::Run { scene: StoredScene(scene) } => {
            // As `granular run`: the report (partial after an early stop), then the stop.
            let outcome = pool.install(|| merged.outcomes(std::slice::from_ref(&scene)))?.remove(0);
            if let Some(dir) = &a.out {
                super::ensure_writable_dir(dir)?;
            }
            if let Some(report) = &outcome.report {
                super::run::write(report, a.out.as_deref(), a.json)?;
            }
            outcome.stopped.map_or(Ok(()), Err)
        }
        Job::Audit { claims_dir, given, budget, only, claims, stages } => {
            // Read the claims by the path the shards were given when it still leads
            // there (file names in the report then read as in one process).
            let dir = if std::fs::canonicalize(&given).is_ok_and(|d| d == claims_dir) { PathBuf::from(&given) } else { claims_dir.clone() };
            let mut selected = granular::audit::claim::select(&dir, budget, &only)?;
            granular::audit::claim::limit_stages(&mut selected, stages)?;
            if super::audit::claims_hash(&selected)? != claims {
                return Err(InputError::new(claims_dir.display().to_string(), "", "the claim files changed since the parts were written: rerun the shards"));
            }
            let elapsed = merged.elapsed_seconds;
            merged.check_scenes(&audit::scenes(&selected))?;
            // Every stage's replicas ran: the stages are taken from them as one
            // process takes them, stopping each check where it is decided.
            let stored: Vec<_> = merged.states.into_iter().zip(merged.wall_seconds).collect();
            let limits = audit::Limits { max_seconds: None, on_round: &|_, _| {} };
            let (mut result, runs) = pool.install(|| audit::run_staged(&selected, budget, &given, &audit::Source::Stored(&stored), &limits));
            // The audit's time: the shards' elapsed times summed, plus the merge's.
            result.wall_seconds = elapsed + start.elapsed().as_secs_f64();
            let out = a.out.unwrap_or_else(|| super::audit::default_out(budget));
            super::audit::write(&out, a.json, result, &selected, &runs)
        }
        Job::Sweep { title, labels, scenes } => {
            let out = a.out.ok_or_else(|| InputError::new("--out", "", "a sweep's merge writes figures: give --out DIR"))?;
            let scenes: Vec<_> = scenes.into_iter().map(|s| s.0).collect();
            let reports = pool.install(|| merged.reports(&scenes))?;
            let reports = reports.into_iter().collect::<Result<Vec<_>, _>>()?;
            super::plot::write_figures(&out, &title, &labels, &reports)
        }
        Job::Report { .. } => unreachable!("merged above"),
        Job::Converge { scene: StoredScene(scene), observable, rungs, ladder } => {
            let plans = converge::plan(&scene, &observable, rungs, &ladder)?;
            let scenes: Vec<_> = plans.iter().map(|p| p.scene.clone()).collect();
            let reports = pool.install(|| merged.reports(&scenes))?;
            let reports = reports.into_iter().collect::<Result<Vec<_>, _>>()?;
            super::converge::print(&converge::finish(&scene, &observable, &plans, &reports), a.json);
            Ok(())
        }
    }
}

/// A sharded report: every round complete, replayed in order; then the study
/// written from the rounds' results (its local work done here), or, if the rounds
/// so far leave scenes to run, exit 2 saying so.
fn merge_report(parts: Vec<(String, shard::Part)>, which: &str, budget: Budget, out: PathBuf) -> Result<(), InputError> {
    let rounds = shard::report_rounds(parts, which, budget)?;
    let count = rounds.len();
    let merged = rounds.into_iter().map(shard::merge_read).collect::<Result<Vec<_>, _>>()?;
    let study = |lab: &mut Lab| studies::write_report(which, lab, budget, &out).map(|_| ());
    let (known, wanted) = lab::replay_rounds(merged, &study)?;
    if !wanted.is_empty() {
        return Err(InputError::new(
            "merge",
            "",
            format!(
                "report {which}: rounds 0 … {} have run, and round {count} ({} scenes, which depend on their results) is still to run: run the shards again (the same `granular report {which} --budget {} --shard K/N --out DIR`), then merge",
                count - 1,
                wanted.len(),
                budget.name()
            ),
        ));
    }
    let mut lab = Lab::replay(&known, false);
    let file = studies::write_report(which, &mut lab, budget, &out).map_err(|e| InputError::new("report", which, e.to_string()))?;
    println!("wrote {}", out.join(file).display());
    Ok(())
}
