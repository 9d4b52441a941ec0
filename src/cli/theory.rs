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
    let p = run::theory(&s);
    if a.json {
        // Name → value for the valid predictions (as before), and `absent`: name → why.
        let mut map: serde_json::Map<String, serde_json::Value> = p.valid.iter().map(|(k, v, _)| (k.to_string(), serde_json::json!(v))).collect();
        if !p.absent.is_empty() {
            map.insert("absent".into(), p.absent.iter().map(|(k, why)| (k.to_string(), serde_json::json!(why))).collect::<serde_json::Map<_, _>>().into());
        }
        println!("{}", serde_json::Value::Object(map));
        return Ok(());
    }
    for (k, v, note) in &p.valid {
        println!("{k:<22} {v:>14.6e}  {note}");
    }
    for (k, why) in &p.absent {
        println!("{k:<22} {:>14}  {why}", "absent");
    }
    if s.dimension == 1 && s.collision.maxwell_frequency().is_none() && p.valid.iter().any(|(k, _, _)| *k == "a2") {
        println!("note: in d = 1 the first Sonine approximation is poor (PHYSICS.md §6): a2 is indicative only; a2_second_sonine is not");
    }
    Ok(())
}
