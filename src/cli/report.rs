//! `granular report`: the high-precision studies (`granular::studies`), each
//! written as a Markdown report with figures.

use granular::studies::{extreme, rough, rrc, thermostat};
use granular::InputError;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ReportArgs {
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
}

pub fn execute(a: ReportArgs) -> Result<(), InputError> {
    let budget = super::budget_of(&a.budget);
    let progress = |step: &str| eprintln!("{step}");
    let written = match a.which.as_str() {
        "rrc" => rrc::write_report(budget, &a.out, &progress).map(|_| "rrc.md"),
        "rough" => rough::write_report(budget, &a.out, &progress).map(|_| "rough.md"),
        "extreme" => extreme::write_report(budget, &a.out, &progress).map(|_| "extreme.md"),
        _ => thermostat::write_report(budget, &a.out, &progress).map(|_| "thermostat.md"),
    };
    let file = written.map_err(|e| InputError::new("report", "", e))?;
    println!("wrote {}", a.out.join(file).display());
    Ok(())
}
