//! Shared by the tests: scenes built from parameters, the one way a statistical
//! check is stated, printed and asserted, and the command line as a user runs it.
#![allow(dead_code)]

use granular::{run, Report, Scene};

#[allow(unused_imports)]
pub use granular::studies::{free_cooling_scene as free_cooling, thermostat_scene as thermostat};

pub fn run(scene: &Scene) -> Report {
    run::run(scene, &|_| {})
}

/// Asserts |measured − expected| ≤ k·stderr + allowance, printing every number.
pub fn check(name: &str, measured: f64, stderr: f64, expected: f64, k: f64, allowance: f64) {
    let tolerance = k * stderr + allowance;
    assert!(compare(name, measured, stderr, expected, k, allowance, ("PASS", "FAIL")), "{name}: |{measured} − {expected}| > {tolerance}");
}

/// As [`check`], returning whether it passed instead of asserting (mutation checks).
pub fn within(name: &str, measured: f64, stderr: f64, expected: f64, k: f64, allowance: f64) -> bool {
    compare(name, measured, stderr, expected, k, allowance, ("within", "outside"))
}

/// The comparison of [`check`] and [`within`], printed with `words` (passed, not).
fn compare(name: &str, measured: f64, stderr: f64, expected: f64, k: f64, allowance: f64, words: (&str, &str)) -> bool {
    let tolerance = k * stderr + allowance;
    let pass = (measured - expected).abs() <= tolerance;
    println!(
        "{} {name}: measured {measured:.6} ± {stderr:.6}, expected {expected:.6}, |Δ| = {:.6} ({:.1}σ), tolerance {tolerance:.6} = {k}σ + {allowance:.6}",
        if pass { words.0 } else { words.1 },
        (measured - expected).abs(),
        (measured - expected).abs() / stderr.max(f64::MIN_POSITIVE),
    );
    pass
}

/// Runs the `granular` binary with `args`.
pub fn granular(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_granular")).args(args).output().expect("binary runs")
}

/// A fresh, empty scratch directory for one test of one test file.
pub fn scratch(file: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("granular-{file}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
