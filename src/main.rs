//! The `granular` command line: parses arguments, calls the library, prints.

use clap::{Args, Parser, Subcommand};
use granular::{run, InputError, Scene};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::path::PathBuf;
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
    Run {
        #[command(flatten)]
        scene: SceneArgs,
        /// Worker threads (default: all cores). Results do not depend on it.
        #[arg(long)]
        threads: Option<usize>,
        /// Print the JSON report on stdout and nothing else.
        #[arg(long)]
        json: bool,
        /// Also write report.json and summary.txt into this directory (atomically).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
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
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Print the result as JSON (the rungs as a list of objects).
        #[arg(long)]
        json: bool,
    },
    /// Run the high-precision verification and write its report with figures.
    Report {
        /// Which report: `thermostat` (a2(α), crossings, balance, Haff, convergence) or
        /// `rrc` (random restitution: tails, shape against R, R*).
        #[arg(value_parser = ["thermostat", "rrc"])]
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
    /// Validate a scene without running it.
    Check {
        #[command(flatten)]
        scene: SceneArgs,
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
            ExitCode::from(2)
        }
    }
}

fn execute(command: Command) -> Result<(), InputError> {
    match command {
        Command::Check { scene } => {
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
            use granular::verification::{rrc, thermostat};
            let budget = if budget == "full" { thermostat::Budget::Full } else { thermostat::Budget::Quick };
            let progress = |step: &str| eprintln!("{step}");
            let written = if which == "rrc" {
                rrc::write_report(budget, &out, &progress).map(|_| "rrc.md")
            } else {
                thermostat::write_report(budget, &out, &progress).map(|_| "thermostat.md")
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
        Command::Converge { scene, observable, rungs, threads, json } => {
            let s = scene.load()?;
            let pool = thread_pool(threads)?;
            let c = pool.install(|| granular::converge::converge(&s, &observable, rungs, &|_| {}))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&c).expect("serialises"));
            } else {
                print!("{}", c.summary());
            }
            Ok(())
        }
        Command::Run { scene, threads, json, out } => {
            let s = scene.load()?;
            let pool = thread_pool(threads)?;
            if let Some(dir) = &out {
                std::fs::create_dir_all(dir).map_err(|e| {
                    InputError::new(dir.display().to_string(), "", format!("cannot create the output directory: {e}"))
                })?;
            }
            let total = s.replicas as f64 * (s.sampling.warmup + s.sampling.samples as f64 * s.sampling.interval);
            let bar = LateBar::new(total);
            let report = pool.install(|| run::try_run(&s, &|cpp| bar.advance(cpp)));
            let report = report?;
            bar.finish();
            let text = serde_json::to_string_pretty(&report).expect("reports serialise");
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
            Ok(())
        }
    }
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

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}
