//! Shared by the verification tests: scenes built from parameters, and the one
//! way a statistical check is stated, printed and asserted.
#![allow(dead_code)]

use granular::{run, Report, Scene};

#[allow(unused_imports)]
pub use granular::verification::{free_cooling_scene as free_cooling, thermostat_scene as thermostat};

pub fn run(scene: &Scene) -> Report {
    run::run(scene, &|_| {})
}

/// Asserts |measured − expected| ≤ k·stderr + allowance, printing every number.
pub fn check(name: &str, measured: f64, stderr: f64, expected: f64, k: f64, allowance: f64) {
    let tolerance = k * stderr + allowance;
    let pass = (measured - expected).abs() <= tolerance;
    println!(
        "{} {name}: measured {measured:.6} ± {stderr:.6}, expected {expected:.6}, |Δ| = {:.6} ({:.1}σ), tolerance {tolerance:.6} = {k}σ + {allowance:.6}",
        if pass { "PASS" } else { "FAIL" },
        (measured - expected).abs(),
        (measured - expected).abs() / stderr.max(f64::MIN_POSITIVE),
    );
    assert!(pass, "{name}: |{measured} − {expected}| > {tolerance}");
}
