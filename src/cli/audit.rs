//! `granular audit`: the claims audit (`granular::audit`), in one process or as
//! one shard of a sharded audit.

use super::{thread_pool, LateBar, ShardArgs};
use granular::audit::{self, claim::Claim, Audit, Runs};
use granular::shard::Job;
use granular::studies::Budget;
use granular::InputError;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct AuditArgs {
    /// quick (stages up to 8× the first; about three minutes on 2 cores) or full
    /// (up to 32×; the committed report). Both stop each check once decided.
    #[arg(long, default_value = "quick", value_parser = ["quick", "full"])]
    budget: String,
    /// Print {"claims": [{"id", "verdict", "measured", "stderr", "criterion", "wall_seconds", "readings", ...}]} on stdout.
    #[arg(long)]
    json: bool,
    /// Directory of the claim files.
    #[arg(long, default_value = "verification/claims")]
    claims: PathBuf,
    /// Only this claim, by id or number (repeatable).
    #[arg(long, value_name = "ID")]
    only: Vec<String>,
    /// Where audit.md, audit.json and figures/ go [default: verification/reports
    /// for the full budget, verification/reports/quick for the quick one]; with
    /// --shard, where the part file goes.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Cap on the audit's elapsed time: no stage starts after it; checks still
    /// undecided are inconclusive, saying so (the verdicts then depend on the machine).
    #[arg(long, value_name = "S")]
    max_seconds: Option<f64>,
    /// Run at most K stages of any check (1 … 10; the budget's cap otherwise): a
    /// shorter, deterministic audit. The looks paid for stay the full budget's.
    #[arg(long, value_name = "K")]
    stages: Option<usize>,
    #[command(flatten)]
    shard: ShardArgs,
}

pub fn execute(a: AuditArgs) -> Result<(), InputError> {
    let budget = super::budget_of(&a.budget);
    let mut selected = audit::claim::select(&a.claims, budget, &a.only)?;
    audit::claim::limit_stages(&mut selected, a.stages)?;
    if let Some(shard) = a.shard.shard {
        let job = job(&a.claims, budget, &a.only, a.stages, &selected)?;
        return super::write_shard(job, &audit::scenes(&selected), shard, a.out.as_deref(), a.threads);
    }
    let out = a.out.unwrap_or_else(|| default_out(budget));
    let pool = thread_pool(a.threads)?;
    std::fs::create_dir_all(&out).map_err(|e| InputError::new(out.display().to_string(), "", format!("cannot create the output directory: {e}")))?;
    if let Some(m) = a.max_seconds.filter(|m| !(m.is_finite() && *m > 0.0)) {
        return Err(InputError::new("--max-seconds", m.to_string(), "must be a positive number of seconds"));
    }
    let bar = LateBar::new(audit::work(&selected));
    let advance = |cpp: f64| bar.advance(cpp);
    let limits = audit::Limits { max_seconds: a.max_seconds, on_round: &|what, cpp| bar.round(what, cpp) };
    let (result, runs) = pool.install(|| audit::run_staged(&selected, budget, &a.claims.display().to_string(), &audit::Source::Here(&advance), &limits));
    bar.finish();
    write(&out, a.json, result, &selected, &runs)
}

/// Where an audit of this budget writes by default.
pub fn default_out(budget: Budget) -> PathBuf {
    PathBuf::from(if budget == Budget::Full { "verification/reports" } else { "verification/reports/quick" })
}

/// The sharded audit's identity: the claims directory (absolute), the selection,
/// the budget and a hash of the selected claim files' text.
fn job(dir: &Path, budget: Budget, only: &[String], stages: Option<usize>, selected: &[Claim]) -> Result<Job, InputError> {
    let claims_dir = std::fs::canonicalize(dir).map_err(|e| InputError::new(dir.display().to_string(), "", format!("cannot resolve the claims directory: {e}")))?;
    if claims_dir.to_str().is_none() || dir.to_str().is_none() {
        return Err(InputError::new(dir.display().to_string(), "", "a part file records the claims directory as UTF-8: rename it"));
    }
    Ok(Job::Audit { claims_dir, given: dir.display().to_string(), budget, only: only.to_vec(), claims: claims_hash(selected)?, stages })
}

/// FNV-1a of the selected claim files' names and text.
pub fn claims_hash(selected: &[Claim]) -> Result<String, InputError> {
    let mut h = granular::engine::checkpoint::Fnv::new();
    for c in selected {
        let text = std::fs::read(&c.file).map_err(|e| InputError::new(c.file.display().to_string(), "", format!("cannot read the claim file: {e}")))?;
        h.bytes(c.spec.id.as_bytes());
        h.bytes(&text);
    }
    Ok(format!("{:016x}", h.0))
}

/// Writes audit.md, audit.json and the figures into `out` (atomically), and prints
/// the table or the JSON.
pub fn write(out: &Path, json: bool, mut result: Audit, selected: &[Claim], runs: &Runs) -> Result<(), InputError> {
    let io = |e: String| InputError::new(out.display().to_string(), "", e);
    std::fs::create_dir_all(out).map_err(|e| io(format!("cannot create the output directory: {e}")))?;
    audit::document::write_figures(out, &mut result, selected, runs).map_err(io)?;
    let text = serde_json::to_string_pretty(&result).expect("the audit serialises");
    granular::output::write_all_atomic(&[
        (out.join("audit.md"), audit::document::markdown(&result).into_bytes()),
        (out.join("audit.json"), text.clone().into_bytes()),
    ])
    .map_err(|e| io(format!("cannot write: {e}")))?;
    if json {
        println!("{text}");
    } else {
        print!("{}", audit::document::table(&result));
        println!("wrote {} and audit.json", out.join("audit.md").display());
    }
    Ok(())
}
