//! `granular run`: a scene (or a checkpoint) to a report, with checkpoints and a
//! clean stop on SIGINT/SIGTERM, or one shard of a sharded run.

use super::{ensure_writable_dir, thread_pool, LateBar, Overrides, SceneArgs, ShardArgs};
use granular::report::Report;
use granular::shard::{Job, StoredScene};
use granular::{run, InputError};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU8, Ordering};
use std::time::{Duration, Instant};

#[derive(clap::Args)]
pub struct RunArgs {
    /// The scene file (TOML); optional with --resume (the checkpoint holds it).
    #[arg(required_unless_present = "resume")]
    scene: Option<PathBuf>,
    #[command(flatten)]
    overrides: Overrides,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Print the JSON report on stdout and nothing else.
    #[arg(long)]
    json: bool,
    /// Also write report.json and summary.txt into this directory (atomically);
    /// with --shard, the part file.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Save the whole state of the run to FILE (atomically) every --every
    /// seconds and on SIGINT/SIGTERM (then exit with status 130/143).
    #[arg(long, value_name = "FILE", conflicts_with = "shard")]
    checkpoint: Option<PathBuf>,
    /// Seconds between checkpoints.
    #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
    every: f64,
    /// Continue the run saved in FILE (and keep checkpointing into it, or into
    /// --checkpoint): the report is bit-identical to an uninterrupted run's.
    #[arg(long, value_name = "FILE", conflicts_with = "shard")]
    resume: Option<PathBuf>,
    #[command(flatten)]
    shard: ShardArgs,
}

pub fn execute(a: RunArgs) -> Result<(), InputError> {
    let args = a.scene.map(|scene| SceneArgs { scene, overrides: a.overrides });
    if let Some(shard) = a.shard.shard {
        let scene = args.expect("clap: --shard conflicts with --resume, so a scene is given").load()?;
        return super::write_shard(Job::Run { scene: StoredScene(scene.clone()) }, &[scene], shard, a.out.as_deref(), a.threads);
    }
    run_command(args, a.threads, a.json, a.out, a.checkpoint, a.every, a.resume)
}

/// Prints the report (summary or JSON) and writes report.json and summary.txt into
/// `out`, as a pair.
pub fn write(report: &Report, out: Option<&Path>, json: bool) -> Result<(), InputError> {
    let text = serde_json::to_string_pretty(report).expect("reports serialise");
    if let Some(dir) = out {
        granular::output::write_all_atomic(&[(dir.join("report.json"), text.clone().into_bytes()), (dir.join("summary.txt"), report.summary().into_bytes())])
            .map_err(|e| InputError::new(dir.display().to_string(), "", format!("cannot write: {e}")))?;
    }
    if json {
        println!("{text}");
    } else {
        print!("{}", report.summary());
    }
    Ok(())
}

/// `granular run`: a scene (or a checkpoint to resume) to a report, with optional
/// periodic checkpoints and a clean stop on SIGINT/SIGTERM.
fn run_command(
    args: Option<SceneArgs>,
    threads: Option<usize>,
    json: bool,
    out: Option<PathBuf>,
    checkpoint: Option<PathBuf>,
    every: f64,
    resume: Option<PathBuf>,
) -> Result<(), InputError> {
    use granular::checkpoint_file::RunCheckpoint;
    use std::sync::Mutex;
    if !(every > 0.0 && every <= 1e7) {
        return Err(InputError::new("--every", every.to_string(), "must be a number of seconds in (0, 1e7]"));
    }
    let resumed = resume.as_deref().map(RunCheckpoint::read).transpose()?;
    let s = match (&args, &resumed) {
        (Some(a), Some(r)) => {
            let s = a.load()?;
            let same = serde_json::to_string(&s).ok() == serde_json::to_string(&r.scene).ok();
            if !same {
                return Err(InputError::new(
                    resume.as_ref().expect("resuming").display().to_string(),
                    "",
                    format!("the checkpoint is of another scene ({:?}), not of {} with these overrides", r.scene.name, a.scene.display()),
                ));
            }
            s
        }
        (Some(a), None) => a.load()?,
        (None, Some(r)) => r.scene.clone(),
        (None, None) => unreachable!("clap requires a scene or --resume"),
    };
    let pool = thread_pool(threads)?;
    if let Some(dir) = &out {
        ensure_writable_dir(dir)?;
    }
    // A fresh run never overwrites a checkpoint: it may be the only copy of a long run.
    if let (Some(path), None) = (&checkpoint, &resume) {
        if path.exists() {
            return Err(InputError::new(
                path.display().to_string(),
                "",
                "the checkpoint file exists: continue it with --resume, or remove it to start again",
            ));
        }
    }
    let checkpoint = checkpoint.or_else(|| resume.clone());
    let states: Vec<Option<run::ReplicaState>> = {
        let mut v = vec![None; s.replicas];
        for r in resumed.map(|r| r.replicas).unwrap_or_default() {
            let slot = r.replica;
            v[slot] = Some(r);
        }
        v
    };
    let done_cpp: f64 = states.iter().flatten().map(|r| 2.0 * r.engine.counters.collisions as f64 / s.particles as f64).sum();
    let resume_states: Vec<run::ReplicaState> = states.iter().flatten().cloned().collect();
    let shared = Mutex::new((states, Instant::now()));
    let write_checkpoint = |states: &[Option<run::ReplicaState>]| -> Result<(), InputError> {
        let Some(path) = &checkpoint else { return Ok(()) };
        let file = RunCheckpoint { scene: s.clone(), replicas: states.iter().flatten().cloned().collect() };
        file.write(path).map_err(|e| InputError::new(path.display().to_string(), "", format!("cannot write the checkpoint: {e}")))
    };
    // A checkpoint that cannot be written fails now, not after an hour.
    write_checkpoint(&shared.lock().expect("not poisoned").0)?;
    let write_error: Mutex<Option<InputError>> = Mutex::new(None);
    let save = |state: run::ReplicaState| {
        let mut guard = shared.lock().expect("not poisoned");
        let slot = state.replica;
        guard.0[slot] = Some(state);
        if guard.1.elapsed().as_secs_f64() >= 0.5 * every {
            if let Err(e) = write_checkpoint(&guard.0) {
                write_error.lock().expect("not poisoned").get_or_insert(e);
            }
            guard.1 = Instant::now();
        }
    };
    if checkpoint.is_some() {
        install_stop_handlers();
    }
    let control = run::Control {
        every: Duration::from_secs_f64(0.5 * every),
        stop: &STOP,
        save: &save,
        resume: resume_states,
        replicas: None,
    };
    let total = super::work(&s);
    let bar = LateBar::new(total);
    bar.advance_silently(done_cpp);
    let outcome = pool.install(|| run::execute(&s, &|cpp| bar.advance(cpp), checkpoint.is_some().then_some(&control)));
    bar.finish();
    let outcome = outcome?;
    // A checkpoint that could not be written (a full disk) fails the command, after
    // the report, which does not depend on it.
    let mut checkpoint_error = write_error.into_inner().expect("not poisoned");
    if checkpoint.is_some() {
        if let Err(e) = write_checkpoint(&shared.lock().expect("not poisoned").0) {
            checkpoint_error.get_or_insert(e);
        }
    }
    let interrupted = outcome.stopped.as_ref().is_some_and(|e| e.status == 130 || e.status == 143);
    if let (Some(report), false) = (&outcome.report, interrupted) {
        write(report, out.as_deref(), json)?;
    }
    match (outcome.stopped, checkpoint_error) {
        // Interrupted, but the state could not be saved: that is what the user must know.
        (Some(e), Some(c)) if e.status == 130 || e.status == 143 => Err(c),
        (Some(e), _) | (None, Some(e)) => Err(e),
        (None, None) => Ok(()),
    }
}

/// The exit status a signal asked for (130 SIGINT, 143 SIGTERM; 0: none yet), once
/// `install_stop_handlers` has run.
static STOP: AtomicU8 = AtomicU8::new(0);

/// SIGINT and SIGTERM ask every replica to save its state and stop (exit status
/// 130 and 143); without a checkpoint the default handlers stay (the run dies).
fn install_stop_handlers() {
    #[cfg(unix)]
    for (signal, status) in [(signal_hook::consts::SIGINT, 130u8), (signal_hook::consts::SIGTERM, 143u8)] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe.
        let registered = unsafe { signal_hook::low_level::register(signal, move || STOP.store(status, Ordering::Relaxed)) };
        if let Err(e) = registered {
            eprintln!("warning: cannot install the handler of signal {signal}: {e}; an interruption will lose the run since the last checkpoint");
        }
    }
}

