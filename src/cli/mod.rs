//! The `granular` command line: one file per command (its arguments, what it
//! calls in the library, what it prints); this file holds the command list and what
//! the commands share (scene arguments, thread pools, the progress bar, shards).

mod audit;
mod check;
mod converge;
mod golden;
mod merge;
mod plot;
mod report;
mod run;
mod theory;

use clap::{Args, Parser, Subcommand};
use granular::shard::{self, Job, Shard};
use granular::studies::Budget;
use granular::{InputError, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

#[derive(Parser)]
#[command(name = "granular", version, about = "DSMC of driven granular gases, checked against theory")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and print its observables (or its JSON report with --json).
    Run(run::RunArgs),
    /// Error against run time: a ladder of budgets (fewer snapshots, fewer particles)
    /// for one observable, the fitted error exponent and the N → ∞ extrapolation.
    Converge(converge::ConvergeArgs),
    /// Run the high-precision verification and write its report with figures.
    Report(report::ReportArgs),
    /// Run a scene at the golden budget and compare it with its golden file: exact
    /// (same bits) and the χ² p-value of counts and scalars (same physics).
    Golden(golden::GoldenArgs),
    /// The claims audit: run every published claim of verification/claims/ and say,
    /// with measured values, errors and run times, whether each holds.
    Audit(audit::AuditArgs),
    /// Write the paper's figures for a scene (P(c_x) log-linear and linear with the
    /// Gaussian and ν = 3/2 references; μ(α) log-log with α⁻³ for random rules) or
    /// for a claim of the audit.
    Plot(plot::PlotArgs),
    /// Combine the part files of a sharded job (--shard K/N) into the result one
    /// process would have produced.
    Merge(merge::MergeArgs),
    /// Validate a scene (or, with --claim, a claim file at both budgets) without
    /// running it.
    Check(check::CheckArgs),
    /// Print the analytic predictions (PHYSICS.md §6) that apply to a scene.
    Theory(theory::TheoryArgs),
}

pub fn main() -> ExitCode {
    default_sigpipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run(a) => run::execute(a),
        Command::Converge(a) => converge::execute(a),
        Command::Report(a) => report::execute(a),
        Command::Golden(a) => golden::execute(a),
        Command::Audit(a) => audit::execute(a),
        Command::Plot(a) => plot::execute(a),
        Command::Merge(a) => merge::execute(a),
        Command::Check(a) => check::execute(a),
        Command::Theory(a) => theory::execute(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.status)
        }
    }
}

/// A scene file with its overrides.
#[derive(Args)]
struct SceneArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    overrides: Overrides,
}

/// The overrides every command that reads a scene takes.
#[derive(Args, Clone)]
struct Overrides {
    /// Override a key, e.g. --set collision.alpha=0.7 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Override the seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Override the number of replicas.
    #[arg(long)]
    replicas: Option<usize>,
}

impl SceneArgs {
    fn load(&self) -> Result<Scene, InputError> {
        let o = &self.overrides;
        let mut overrides = o.set.clone();
        if let Some(r) = o.replicas {
            overrides.push(format!("replicas={r}"));
        }
        let mut scene = Scene::load(&self.scene, &overrides)?;
        // Set directly: TOML integers stop at 2^63 − 1, seeds do not.
        if let Some(s) = o.seed {
            scene.seed = s;
        }
        Ok(scene)
    }
}

/// A reader that closes the pipe (`granular run … | head`) ends the process as it
/// ends other Unix tools, by SIGPIPE, instead of a panic on the failed print (Rust
/// ignores SIGPIPE by default). Files are written atomically, so none is left half.
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of one signal at start-up, before
    // any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// `--shard K/N`: run only shard K's units and write its part file into `--out`.
#[derive(Args, Clone)]
struct ShardArgs {
    /// Run only shard K of N (K = 0 … N−1, e.g. --shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)
    /// and write its part file into --out DIR; combine the parts with `granular merge`.
    #[arg(long, value_name = "K/N")]
    shard: Option<Shard>,
}

/// Runs shard `shard` of a job and writes its part file into `out`.
fn write_shard(job: Job, scenes: &[Scene], shard: Shard, out: Option<&Path>, threads: Option<usize>) -> Result<(), InputError> {
    let out = out.ok_or_else(|| InputError::new("--shard", shard.to_string(), "needs --out DIR: the directory the part file goes into"))?;
    ensure_writable_dir(out)?;
    let pool = thread_pool(threads)?;
    let units = shard::units_of(scenes, shard);
    let total: f64 = units.iter().map(|u| scenes[u.point].collisions_per_particle()).sum();
    let bar = LateBar::new(total);
    let part = pool.install(|| shard::run_shard(job, scenes, shard, &|cpp| bar.advance(cpp)));
    bar.finish();
    let part = part?;
    let file = part.file_in(out);
    part.write(&file)?;
    let failed = part.states.iter().filter(|s| s.result.stop.is_some()).count();
    let wall = part.header.elapsed_seconds;
    println!(
        "wrote {}: shard {shard}, {} of {} units ({} scenes){}, {wall:.1} s",
        file.display(),
        units.len(),
        scenes.iter().map(|s| s.replicas).sum::<usize>(),
        scenes.len(),
        if failed > 0 { format!(", {failed} stopped early (the merge reports why)") } else { String::new() }
    );
    Ok(())
}

/// Collisions per particle of every replica of a scene (for a progress bar).
fn work(s: &Scene) -> f64 {
    s.replicas as f64 * s.collisions_per_particle()
}

/// A pool of `threads` workers (all cores by default). Results do not depend on it.
fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, InputError> {
    if threads == Some(0) {
        return Err(InputError::new("--threads", "", "must be at least 1"));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| InputError::new("--threads", "", e.to_string()))
}

/// Creates `dir` if needed and checks that a file can be written in it, before any
/// run starts.
fn ensure_writable_dir(dir: &Path) -> Result<(), InputError> {
    let err = |e: std::io::Error| InputError::new(dir.display().to_string(), "", format!("the output directory is not writable: {e}"));
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(format!(".granular-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)?;
    Ok(())
}

fn budget_of(name: &str) -> Budget {
    if name == "full" {
        Budget::Full
    } else {
        Budget::Quick
    }
}

/// A progress bar on stderr that appears only once a run has lasted a second, and
/// never when stderr is not a terminal.
struct LateBar {
    bar: ProgressBar,
    start: Instant,
    shown: AtomicBool,
}

impl LateBar {
    fn new(total_cpp: f64) -> Self {
        let bar = ProgressBar::with_draw_target(Some((total_cpp * 100.0) as u64), ProgressDrawTarget::hidden());
        bar.set_style(
            ProgressStyle::with_template("{bar:40} {percent:>3}% collisions per particle, eta {eta}")
                .expect("valid template"),
        );
        LateBar { bar, start: Instant::now(), shown: AtomicBool::new(false) }
    }

    fn advance(&self, cpp: f64) {
        self.bar.inc((cpp * 100.0) as u64);
        if !self.shown.load(Ordering::Relaxed) && self.start.elapsed() > Duration::from_secs(1) {
            self.shown.store(true, Ordering::Relaxed);
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    /// Starts a new round of `total_cpp` collisions per particle, named `what`
    /// (the audit's stages: the work of the next is known only after this one).
    fn round(&self, what: &str, total_cpp: f64) {
        self.bar.set_style(ProgressStyle::with_template("{msg}: {bar:30} {percent:>3}%, eta {eta}").expect("valid template"));
        self.bar.set_message(what.to_string());
        self.bar.set_length((total_cpp * 100.0) as u64);
        self.bar.set_position(0);
        self.bar.reset_eta();
    }

    /// Counts work already done (a resumed run) without showing the bar.
    fn advance_silently(&self, cpp: f64) {
        self.bar.inc((cpp * 100.0) as u64);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
