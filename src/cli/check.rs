//! `granular check`: validate a scene, or a claim file at both budgets.

use super::SceneArgs;
use granular::studies::Budget;
use granular::{audit, InputError};

#[derive(clap::Args)]
pub struct CheckArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// The file is a claim file of the audit (verification/claims/*.toml).
    #[arg(long)]
    claim: bool,
}

pub fn execute(a: CheckArgs) -> Result<(), InputError> {
    if a.claim {
        for budget in [Budget::Quick, Budget::Full] {
            audit::claim::load(&a.scene.scene, budget)?;
        }
        println!("ok: {}: a valid claim file at both budgets", a.scene.scene.display());
        return Ok(());
    }
    let s = a.scene.load()?;
    println!(
        "ok: {}: d = {}, N = {}, {} replicas, {} collisions per replica",
        a.scene.scene.display(),
        s.dimension,
        s.particles,
        s.replicas,
        s.total_collisions()
    );
    Ok(())
}
