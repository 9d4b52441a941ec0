//! `granular converge`: error against run time for one observable (a ladder of
//! budgets or of integration steps); the rungs can be sharded.

use super::{thread_pool, SceneArgs, ShardArgs};
use granular::converge::{self, Convergence};
use granular::shard::{Job, StoredScene};
use granular::{run, InputError};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ConvergeArgs {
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
    /// With --shard: where the part file goes.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    shard: ShardArgs,
}

pub fn execute(a: ConvergeArgs) -> Result<(), InputError> {
    let s = a.scene.load()?;
    let plans = converge::plan(&s, &a.observable, a.rungs, &a.ladder)?;
    if let Some(shard) = a.shard.shard {
        let scenes: Vec<_> = plans.iter().map(|p| p.scene.clone()).collect();
        let job = Job::Converge { scene: StoredScene(s), observable: a.observable, rungs: a.rungs, ladder: a.ladder };
        return super::write_shard(job, &scenes, shard, a.out.as_deref(), a.threads);
    }
    if a.out.is_some() {
        return Err(InputError::new("--out", "", "is for --shard (the part file's directory); converge prints its result"));
    }
    let pool = thread_pool(a.threads)?;
    let reports = pool.install(|| plans.iter().map(|p| run::try_run(&p.scene, &|_| {})).collect::<Result<Vec<_>, _>>())?;
    print(&converge::finish(&s, &a.observable, &plans, &reports), a.json);
    Ok(())
}

pub fn print(c: &Convergence, json: bool) {
    if json {
        println!("{}", serde_json::to_string_pretty(c).expect("serialises"));
    } else {
        print!("{}", c.summary());
    }
}
