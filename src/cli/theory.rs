//! `granular theory`: the analytic predictions that apply to a scene.

use super::SceneArgs;
use granular::{run, InputError};

#[derive(clap::Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Print them as a JSON object.
    #[arg(long)]
    json: bool,
}

pub fn execute(a: TheoryArgs) -> Result<(), InputError> {
    let s = a.scene.load()?;
    let p = run::predictions(&s);
    if a.json {
        let map: serde_json::Map<String, serde_json::Value> = p.iter().map(|(k, v, _)| (k.to_string(), serde_json::json!(v))).collect();
        println!("{}", serde_json::Value::Object(map));
        return Ok(());
    }
    for (k, v, note) in &p {
        println!("{k:<22} {v:>14.6e}  {note}");
    }
    if s.dimension == 1 && s.collision.maxwell_frequency().is_none() {
        println!("note: in d = 1 the first Sonine approximation is poor (PHYSICS.md §6): a2 is indicative only; a2_second_sonine is not");
    }
    Ok(())
}
