//! `granular golden`: a scene at its golden budget against its golden file.

use super::SceneArgs;
use granular::{run, InputError};
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct GoldenArgs {
    #[command(flatten)]
    scene: SceneArgs,
    /// Directory of the golden files (golden/<scene stem>.snap).
    #[arg(long, default_value = "golden")]
    golden: PathBuf,
    /// Print {"exact", "p_value", "chi2", "dof", "worst"} as JSON.
    #[arg(long)]
    json: bool,
}

pub fn execute(a: GoldenArgs) -> Result<(), InputError> {
    let s = a.scene.load()?;
    let stem = a.scene.scene.file_stem().map(|x| x.to_string_lossy().into_owned()).unwrap_or_default();
    let file = a.golden.join(format!("{stem}.snap"));
    let text = std::fs::read_to_string(&file).map_err(|e| {
        InputError::new(file.display().to_string(), "", format!("cannot read the golden file ({e}); create it with INSTA_UPDATE=always cargo test --release --test golden"))
    })?;
    let stored = granular::golden::Golden::from_snapshot(&text).ok_or_else(|| InputError::new(file.display().to_string(), "", "not a golden snapshot"))?;
    let report = run::try_run(&granular::golden::golden_scene(&s), &|_| {})?;
    let c = granular::golden::compare(&report, &stored);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&c).expect("serialises"));
    } else {
        println!("exact: {}; χ² = {:.2} for {} terms, p = {:.4}; largest term: {}", c.exact, c.chi2, c.dof, c.p_value, c.worst);
    }
    Ok(())
}
