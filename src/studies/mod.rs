//! The studies behind `granular report thermostat|rrc|rough|extreme|coverage|exact`: the analytic
//! checks of the test suite at larger budgets, each written up as one Markdown
//! report with SVG figures in the top-level `verification/reports/` (which also
//! holds the claims audit's). The scene builders here are also what the tests use.

pub mod coverage;
pub mod exact;
pub mod extreme;
pub mod figures;
pub mod lab;
pub mod plot;
pub mod rough;
pub mod rrc;
pub mod thermostat;

use crate::scene::Scene;
use lab::{Halt, Lab};
use std::path::Path;

/// The studies `granular report` writes, by name.
pub const STUDIES: [&str; 6] = ["thermostat", "rrc", "rough", "extreme", "coverage", "exact"];

/// Runs study `which` (one of [`STUDIES`]) through `lab` and writes its report into
/// `out`; returns the report's file name.
pub fn write_report(which: &str, lab: &mut Lab, budget: Budget, out: &Path) -> Result<&'static str, Halt> {
    match which {
        "thermostat" => thermostat::write_report(lab, budget, out).map(|_| "thermostat.md"),
        "rrc" => rrc::write_report(lab, budget, out).map(|_| "rrc.md"),
        "rough" => rough::write_report(lab, budget, out).map(|_| "rough.md"),
        "extreme" => extreme::write_report(lab, budget, out).map(|_| "extreme.md"),
        "coverage" => coverage::write_report(lab, budget, out).map(|_| "coverage.md"),
        "exact" => exact::write_report(lab, budget, out).map(|_| "exact.md"),
        _ => Err(Halt::Failed(format!("unknown report `{which}`: one of {}", STUDIES.join(", ")))),
    }
}

pub use crate::budget::Budget;

/// A white-noise thermostat scene (D = 1, density 1), started at the first-Sonine T_st.
pub fn thermostat_scene(d: usize, alpha: f64, particles: usize, replicas: usize, samples: usize, seed: u64) -> Scene {
    let mut s = scene(d, alpha, particles, replicas, samples, seed, "kind = \"white-noise\"\nstrength = 1.0", 20.0);
    s.initial_temperature = None;
    s
}

/// A free-cooling scene from T0 = 1.
pub fn free_cooling_scene(d: usize, alpha: f64, particles: usize, replicas: usize, samples: usize, seed: u64, warmup: f64) -> Scene {
    scene(d, alpha, particles, replicas, samples, seed, "kind = \"none\"", warmup)
}

#[allow(clippy::too_many_arguments)]
fn scene(d: usize, alpha: f64, n: usize, r: usize, samples: usize, seed: u64, forcing: &str, warmup: f64) -> Scene {
    built_in(d, &format!("rule = \"constant\"\nalpha = {alpha}"), forcing, n, r, samples, seed, warmup)
}

/// A scene from the TOML lines of its `[collision]` and `[forcing]` tables, started
/// at T0 = 1 (snapshots 0.5 collisions per particle apart).
#[allow(clippy::too_many_arguments)]
pub fn built_in(d: usize, collision: &str, forcing: &str, n: usize, r: usize, samples: usize, seed: u64, warmup: f64) -> Scene {
    try_built_in(d, collision, forcing, n, r, samples, seed, warmup).expect("built-in scenes are valid")
}

/// As [`built_in`], for parameters that validation may refuse.
#[allow(clippy::too_many_arguments)]
pub fn try_built_in(d: usize, collision: &str, forcing: &str, n: usize, r: usize, samples: usize, seed: u64, warmup: f64) -> Result<Scene, crate::InputError> {
    let text = format!(
        "dimension = {d}\nparticles = {n}\nreplicas = {r}\nseed = {seed}\ninitial_temperature = 1.0\n\
         [collision]\n{collision}\n[forcing]\n{forcing}\n\
         [sampling]\nwarmup = {warmup}\nsamples = {samples}\ninterval = 0.5\n"
    );
    Scene::parse(&text, "built-in scene", &[])
}
