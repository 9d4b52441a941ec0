//! Shared by the verification tests: scenes built from parameters, and the one
//! way a statistical check is stated, printed and asserted.
#![allow(dead_code)]

use granular::{run, Report, Scene};

/// A white-noise thermostat scene (D = 1, density 1).
pub fn thermostat(d: usize, alpha: f64, particles: usize, replicas: usize, samples: usize, seed: u64) -> Scene {
    scene(d, alpha, particles, replicas, samples, seed, "kind = \"white-noise\"\nstrength = 1.0", 20.0)
}

/// A free-cooling scene from T0 = 1.
pub fn free_cooling(d: usize, alpha: f64, particles: usize, replicas: usize, samples: usize, seed: u64, warmup: f64) -> Scene {
    scene(d, alpha, particles, replicas, samples, seed, "kind = \"none\"", warmup)
}

fn scene(d: usize, alpha: f64, n: usize, r: usize, samples: usize, seed: u64, forcing: &str, warmup: f64) -> Scene {
    let text = format!(
        "dimension = {d}\nparticles = {n}\nreplicas = {r}\nseed = {seed}\ninitial_temperature = 1.0\n\
         [collision]\nrule = \"constant\"\nalpha = {alpha}\n[forcing]\n{forcing}\n\
         [sampling]\nwarmup = {warmup}\nsamples = {samples}\ninterval = 0.5\n"
    );
    let mut s = Scene::parse(&text, "test scene", &[]).expect("test scenes are valid");
    if forcing.contains("white") {
        s.initial_temperature = None; // start at the first-Sonine T_st: shorter warm-up
    }
    s
}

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
