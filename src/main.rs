//! The `granular` command line: parses arguments, calls the library, prints.

use clap::{Args, Parser, Subcommand};
use granular::verification::Budget;
use granular::{audit, run, InputError, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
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
    Run {
        /// The scene file (TOML); optional with --resume (the checkpoint holds it).
        #[arg(required_unless_present = "resume")]
        scene: Option<PathBuf>,
        /// Override a key, e.g. --set collision.alpha=0.7 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Override the seed.
        #[arg(long)]
        seed: Option<u64>,
        /// Override the number of replicas.
        #[arg(long)]
        replicas: Option<usize>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Print the JSON report on stdout and nothing else.
        #[arg(long)]
        json: bool,
        /// Also write report.json and summary.txt into this directory (atomically).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Save the whole state of the run to FILE (atomically) every --every
        /// seconds and on SIGINT/SIGTERM (then exit with status 130/143).
        #[arg(long, value_name = "FILE")]
        checkpoint: Option<PathBuf>,
        /// Seconds between checkpoints.
        #[arg(long, value_name = "SECONDS", default_value_t = 60.0)]
        every: f64,
        /// Continue the run saved in FILE (and keep checkpointing into it, or into
        /// --checkpoint): the report is bit-identical to an uninterrupted run's.
        #[arg(long, value_name = "FILE")]
        resume: Option<PathBuf>,
    },
    /// Error against run time: a ladder of budgets (fewer snapshots, fewer particles)
    /// for one observable, the fitted error exponent and the N → ∞ extrapolation.
    Converge {
        #[command(flatten)]
        scene: SceneArgs,
        /// The observable, e.g. a2 or temperature.
        #[arg(long)]
        observable: String,
        /// Budgets per ladder (the scene's own budget is the largest).
        #[arg(long, default_value_t = 4)]
        rungs: usize,
        /// Which ladders: `budget` (samples and particles, the default) or `step`
        /// (halving forcing.step at the scene's budget; multiplicative driving).
        #[arg(long, default_value = "budget", value_parser = ["budget", "step"])]
        ladder: String,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print the result as JSON (the rungs as a list of objects).
        #[arg(long)]
        json: bool,
    },
    /// Run the high-precision verification and write its report with figures.
    Report {
        /// Which report: `thermostat` (a2(α), crossings, balance, Haff, convergence),
        /// `rrc` (random restitution: tails, shape against R, R*) or `rough` (rough
        /// particles: T_rot/T_tr, a2 and kurtosis over (α_n, α_t), 2D and 3D) or
        /// `extreme` (stiff, degenerate and huge cases).
        #[arg(value_parser = ["thermostat", "rrc", "rough", "extreme"])]
        which: String,
        /// quick (about a minute) or full (the committed report).
        #[arg(long, default_value = "quick", value_parser = ["quick", "full"])]
        budget: String,
        /// Output directory.
        #[arg(long, default_value = "verification/reports")]
        out: PathBuf,
    },
    /// Run a scene at the golden budget and compare it with its golden file: exact
    /// (same bits) and the χ² p-value of counts and scalars (same physics).
    Golden {
        #[command(flatten)]
        scene: SceneArgs,
        /// Directory of the golden files (golden/<scene stem>.snap).
        #[arg(long, default_value = "golden")]
        golden: PathBuf,
        /// Print {"exact", "p_value", "chi2", "dof", "worst"} as JSON.
        #[arg(long)]
        json: bool,
    },
    /// The claims audit: run every published claim of verification/claims/ and say,
    /// with measured values, errors and run times, whether each holds.
    Audit {
        /// quick (a few minutes on 2 cores) or full (the committed report).
        #[arg(long, default_value = "quick", value_parser = ["quick", "full"])]
        budget: String,
        /// Print {"claims": [{"id", "verdict", "measured", "stderr", "criterion", "wall_seconds", ...}]} on stdout.
        #[arg(long)]
        json: bool,
        /// Directory of the claim files.
        #[arg(long, default_value = "verification/claims")]
        claims: PathBuf,
        /// Only this claim, by id or number (repeatable).
        #[arg(long, value_name = "ID")]
        only: Vec<String>,
        /// Where audit.md, audit.json and figures/ go [default: verification/reports
        /// for the full budget, verification/reports/quick for the quick one].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Write the paper's figures for a scene (P(c_x) log-linear and linear with the
    /// Gaussian and ν = 3/2 references; μ(α) log-log with α⁻³ for random rules) or
    /// for a claim of the audit.
    Plot {
        /// The scene file (TOML); or use --claim.
        #[arg(required_unless_present = "claim", conflicts_with = "claim")]
        scene: Option<PathBuf>,
        /// Plot the runs of this claim (id or number) instead.
        #[arg(long, value_name = "ID")]
        claim: Option<String>,
        /// Override a scene key (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// One curve per value: KEY=V1,V2,... (point k runs with seed + k).
        #[arg(long, value_name = "KEY=V1,V2,...")]
        sweep: Option<String>,
        /// Budget of the claim's runs.
        #[arg(long, default_value = "quick", value_parser = ["quick", "full"])]
        budget: String,
        /// Directory of the claim files.
        #[arg(long, default_value = "verification/claims")]
        claims: PathBuf,
        /// Output directory.
        #[arg(long)]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a scene (or, with --claim, a claim file at both budgets) without
    /// running it.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
        /// The file is a claim file of the audit (verification/claims/*.toml).
        #[arg(long)]
        claim: bool,
    },
    /// Print the analytic predictions (PHYSICS.md §6) that apply to a scene.
    Theory {
        #[command(flatten)]
        scene: SceneArgs,
        /// Print them as a JSON object.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
struct SceneArgs {
    /// The scene file (TOML).
    scene: PathBuf,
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
        let mut overrides = self.set.clone();
        if let Some(r) = self.replicas {
            overrides.push(format!("replicas={r}"));
        }
        let mut scene = Scene::load(&self.scene, &overrides)?;
        // Set directly: TOML integers stop at 2^63 − 1, seeds do not.
        if let Some(s) = self.seed {
            scene.seed = s;
        }
        Ok(scene)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.status)
        }
    }
}

fn execute(command: Command) -> Result<(), InputError> {
    match command {
        Command::Check { scene, claim: true } => {
            for budget in [Budget::Quick, Budget::Full] {
                audit::claim::load(&scene.scene, budget)?;
            }
            println!("ok: {}: a valid claim file at both budgets", scene.scene.display());
            Ok(())
        }
        Command::Check { scene, claim: false } => {
            let s = scene.load()?;
            println!(
                "ok: {}: d = {}, N = {}, {} replicas, {} collisions per replica",
                scene.scene.display(),
                s.dimension,
                s.particles,
                s.replicas,
                s.total_collisions()
            );
            Ok(())
        }
        Command::Theory { scene, json } => {
            let s = scene.load()?;
            let p = run::predictions(&s);
            if json {
                let map: serde_json::Map<String, serde_json::Value> =
                    p.iter().map(|(k, v, _)| (k.to_string(), serde_json::json!(v))).collect();
                println!("{}", serde_json::Value::Object(map));
            } else {
                for (k, v, note) in &p {
                    println!("{k:<22} {v:>14.6e}  {note}");
                }
                if s.dimension == 1 {
                    println!("note: in d = 1 the first Sonine approximation is poor (PHYSICS.md §6): a2 is indicative only");
                }
            }
            Ok(())
        }
        Command::Report { which, budget, out } => {
            use granular::verification::{extreme, rough, rrc, thermostat};
            let budget = budget_of(&budget);
            let progress = |step: &str| eprintln!("{step}");
            let written = match which.as_str() {
                "rrc" => rrc::write_report(budget, &out, &progress).map(|_| "rrc.md"),
                "rough" => rough::write_report(budget, &out, &progress).map(|_| "rough.md"),
                "extreme" => extreme::write_report(budget, &out, &progress).map(|_| "extreme.md"),
                _ => thermostat::write_report(budget, &out, &progress).map(|_| "thermostat.md"),
            };
            let file = written.map_err(|e| InputError::new("report", "", e))?;
            println!("wrote {}", out.join(file).display());
            Ok(())
        }
        Command::Golden { scene, golden, json } => {
            let s = scene.load()?;
            let stem = scene.scene.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default();
            let file = golden.join(format!("{stem}.snap"));
            let text = std::fs::read_to_string(&file).map_err(|e| {
                InputError::new(file.display().to_string(), "", format!("cannot read the golden file ({e}); create it with INSTA_UPDATE=always cargo test --release --test golden"))
            })?;
            let stored = granular::golden::Golden::from_snapshot(&text)
                .ok_or_else(|| InputError::new(file.display().to_string(), "", "not a golden snapshot"))?;
            let report = run::try_run(&granular::golden::golden_scene(&s), &|_| {})?;
            let c = granular::golden::compare(&report, &stored);
            if json {
                println!("{}", serde_json::to_string_pretty(&c).expect("serialises"));
            } else {
                println!("exact: {}; χ² = {:.2} for {} terms, p = {:.4}; largest term: {}", c.exact, c.chi2, c.dof, c.p_value, c.worst);
            }
            Ok(())
        }
        Command::Audit { budget, json, claims, only, out, threads } => {
            let budget = budget_of(&budget);
            let out = out.unwrap_or_else(|| {
                PathBuf::from(if budget == Budget::Full { "verification/reports" } else { "verification/reports/quick" })
            });
            let selected = select_claims(&claims, budget, &only)?;
            let pool = thread_pool(threads)?;
            std::fs::create_dir_all(&out)
                .map_err(|e| InputError::new(out.display().to_string(), "", format!("cannot create the output directory: {e}")))?;
            let bar = LateBar::new(audit::work(&selected));
            let (mut result, runs) = pool.install(|| audit::run(&selected, budget, &claims.display().to_string(), &|cpp| bar.advance(cpp)));
            bar.finish();
            let io = |e: String| InputError::new(out.display().to_string(), "", e);
            audit::document::write_figures(&out, &mut result, &selected, &runs).map_err(io)?;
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
        Command::Plot { scene, claim, set, sweep, budget, claims, out, threads } => {
            let pool = thread_pool(threads)?;
            std::fs::create_dir_all(&out)
                .map_err(|e| InputError::new(out.display().to_string(), "", format!("cannot create the output directory: {e}")))?;
            let io = |e: String| InputError::new(out.display().to_string(), "", e);
            if let Some(id) = claim {
                let selected = select_claims(&claims, budget_of(&budget), &[id])?;
                let bar = LateBar::new(audit::work(&selected));
                let (mut result, runs) = pool.install(|| audit::run(&selected, budget_of(&budget), &claims.display().to_string(), &|cpp| bar.advance(cpp)));
                bar.finish();
                audit::document::write_figures(&out, &mut result, &selected, &runs).map_err(io)?;
                for f in &result.claims[0].figures {
                    println!("wrote {}", out.join(f).display());
                }
                return Ok(());
            }
            let path = scene.expect("clap requires a scene without --claim");
            let points: Vec<(String, Vec<String>)> = match &sweep {
                None => vec![(String::new(), set.clone())],
                Some(spec) => {
                    let (key, values) = spec.split_once('=').ok_or_else(|| InputError::new("--sweep", spec.as_str(), "expected KEY=V1,V2,..."))?;
                    values
                        .split(',')
                        .map(|v| (format!("{key} = {}", v.trim()), set.iter().cloned().chain([format!("{key}={}", v.trim())]).collect()))
                        .collect()
                }
            };
            let mut scenes = Vec::new();
            for (k, (label, overrides)) in points.iter().enumerate() {
                let mut s = Scene::load(&path, overrides)?;
                s.seed = s.seed.wrapping_add(k as u64);
                let label = if label.is_empty() { s.name.clone() } else { label.clone() };
                scenes.push((label, s));
            }
            let total: f64 = scenes.iter().map(|(_, s)| s.replicas as f64 * (s.sampling.warmup + s.sampling.samples as f64 * s.sampling.interval)).sum();
            let bar = LateBar::new(total);
            let reports = pool.install(|| {
                use rayon::prelude::*;
                scenes.par_iter().map(|(_, s)| run::try_run(s, &|cpp| bar.advance(cpp))).collect::<Vec<_>>()
            });
            bar.finish();
            let mut labelled = Vec::new();
            for ((label, _), r) in scenes.iter().zip(reports) {
                labelled.push((label.clone(), r?));
            }
            // The file and its overrides (the scene's own name may state a value the sweep changes).
            let stem = path.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default();
            let title = if set.is_empty() { stem } else { format!("{stem} ({})", set.join(", ")) };
            let hist = |name: &str| -> Vec<(String, &granular::observe::Histogram)> {
                labelled.iter().filter_map(|(l, r)| r.histograms.get(name).map(|h| (l.clone(), h))).collect()
            };
            let mut written = vec![out.join("pcx-log.svg"), out.join("pcx-linear.svg")];
            granular::verification::figures::pcx_log(&written[0], &format!("{title}: P(c_x)"), &hist("c_x")).map_err(io)?;
            granular::verification::figures::pcx_linear(&written[1], &format!("{title}: P(c_x)"), &hist("c_x")).map_err(io)?;
            if !hist("alpha").is_empty() {
                written.push(out.join("mu.svg"));
                granular::verification::figures::mu_loglog(&written[2], &format!("{title}: μ(α)"), &hist("alpha")).map_err(io)?;
            }
            for w in written {
                println!("wrote {}", w.display());
            }
            Ok(())
        }
        Command::Converge { scene, observable, rungs, ladder, threads, json } => {
            let s = scene.load()?;
            let pool = thread_pool(threads)?;
            let c = if ladder == "step" {
                pool.install(|| granular::converge::converge_step(&s, &observable, rungs, &|_| {}))?
            } else {
                pool.install(|| granular::converge::converge(&s, &observable, rungs, &|_| {}))?
            };
            if json {
                println!("{}", serde_json::to_string_pretty(&c).expect("serialises"));
            } else {
                print!("{}", c.summary());
            }
            Ok(())
        }
        Command::Run { scene, set, seed, replicas, threads, json, out, checkpoint, every, resume } => {
            let args = scene.map(|scene| SceneArgs { scene, set, seed, replicas });
            run_command(args, threads, json, out, checkpoint, every, resume)
        }
    }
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
    };
    let total = s.replicas as f64 * (s.sampling.warmup + s.sampling.samples as f64 * s.sampling.interval);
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
        let text = serde_json::to_string_pretty(report).expect("reports serialise");
        if let Some(dir) = &out {
            granular::output::write_all_atomic(&[
                (dir.join("report.json"), text.clone().into_bytes()),
                (dir.join("summary.txt"), report.summary().into_bytes()),
            ])
            .map_err(|e| InputError::new(dir.display().to_string(), "", format!("cannot write: {e}")))?;
        }
        if json {
            println!("{text}");
        } else {
            print!("{}", report.summary());
        }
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

/// Creates `dir` if needed and checks that a file can be written in it, before any
/// run starts.
fn ensure_writable_dir(dir: &std::path::Path) -> Result<(), InputError> {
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

/// The claims of `dir`, all validated, then those named by `only` (ids or numbers).
fn select_claims(dir: &std::path::Path, budget: Budget, only: &[String]) -> Result<Vec<audit::claim::Claim>, InputError> {
    let all = audit::claim::load_dir(dir, budget)?;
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

    /// Counts work already done (a resumed run) without showing the bar.
    fn advance_silently(&self, cpp: f64) {
        self.bar.inc((cpp * 100.0) as u64);
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
