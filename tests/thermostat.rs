//! The white-noise thermostat against the analytic results of PHYSICS.md §6, in d = 2
//! at α = 0.8. Each check prints measured ± error, expectation and tolerance.
//!
//! Tolerances are k standard errors of the run (errors from the autocorrelation of
//! each replica's snapshots, cross-checked against the scatter of replicas) plus a
//! stated systematic allowance:
//! - finite N: a2 is biased by about −(1 to 1.7)/N (PHYSICS.md §8): allowance 2/N;
//! - the first Sonine approximation is a truncated theory: this project's
//!   high-precision runs put the 2D heated a2 at α = 0.8 about 12% below it
//!   (−0.0151 ± 0.0002 against −0.0135; verification/README.md), so the
//!   allowance is 20% of the Sonine value.

use granular::{run, theory, Scene};

const SCENE: &str = r#"
dimension = 2
particles = 10000
replicas = 4
seed = 2024
[collision]
rule = "constant"
alpha = 0.8
[forcing]
kind = "white-noise"
strength = 1.0
[sampling]
warmup = 20.0
samples = 200
interval = 0.5
"#;

fn check(name: &str, measured: f64, stderr: f64, expected: f64, k: f64, allowance: f64) {
    let tolerance = k * stderr + allowance;
    println!(
        "{name}: measured {measured:.6} ± {stderr:.6}, expected {expected:.6}, |Δ| = {:.6} ≤ {tolerance:.6} ({k}σ + {allowance:.6})",
        (measured - expected).abs()
    );
    assert!((measured - expected).abs() <= tolerance, "{name} fails its tolerance");
}

#[test]
fn white_noise_2d_balance_and_sonine_a2() {
    let scene = Scene::parse(SCENE, "thermostat test", &[]).unwrap();
    let report = run::run(&scene, &|_| {});
    println!("{} collisions in {:.2} s", report.collisions, report.wall_seconds);
    let n = scene.particles as f64;
    let d = scene.dimension as f64;
    let o = &report.observables;

    // Injection = dissipation exactly in the steady state. In the centre-of-mass frame
    // the centre-of-mass kinetic energy, which grows by d·D/N per particle per unit
    // time, is not available to collisions: expectation d·D(1 − 1/N).
    let diss = o["dissipation_rate"];
    check("dissipation rate", diss.mean, diss.stderr, d * 1.0 * (1.0 - 1.0 / n), 3.0, 0.0);
    assert_eq!(o["injection_rate"].mean, d * 1.0);

    let a2_theory = theory::a2_heated(0.8, 2);
    let a2 = o["a2"];
    check("a2", a2.mean, a2.stderr, a2_theory, 3.0, 0.2 * a2_theory.abs() + 2.0 / n);
    // The sign is asserted on its own: negative above 1/√2, by at least 5σ.
    assert!(a2.mean + 5.0 * a2.stderr < 0.0, "a2 must be negative at α = 0.8");

    // Kurtosis of one component = 3·a2 for an isotropic law (an identity of the
    // estimators up to O(1/N) sampling noise; both carry the same fluctuations).
    let k = o["kurtosis"];
    check("kurtosis / 3", k.mean / 3.0, k.stderr / 3.0, a2.mean, 3.0, 2.0 / n);

    // Stationary temperature from 2D = ζ(T)T with the measured a2; the truncation of
    // ζ at first Sonine order enters at O(a2²) ≈ 2e-4 relative: allowance 0.1%.
    let t_st = theory::stationary_temperature(1.0, 0.8, 2, 1.0, a2.mean);
    let t = o["temperature"];
    check("temperature", t.mean, t.stderr, t_st, 3.0, 1e-3 * t_st);
}
